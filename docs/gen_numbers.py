"""Write the measured tables of README.md and docs/ from runs, so none can
drift from the code (the tables are declared in ``docs/tables/``).

    python docs/gen_numbers.py               # re-run the fast tables, rewrite them
    python docs/gen_numbers.py --slow        # ... and the slow ones (minutes)
    python docs/gen_numbers.py NAME [NAME]   # just these tables
    python docs/gen_numbers.py --list        # every table: page, fast/slow, what
    python docs/gen_numbers.py --check       # CI: fast tables re-run and compared,
                                             # slow ones present with their header

``--check`` compares every cell except the run-time columns: text must be
equal and each number within one unit of its last digit shown (a rounding
flip on another machine), so a change that moves a documented number by
more than its stated precision fails.
"""

from __future__ import annotations

import argparse
import datetime
import importlib
import os
import platform
import re
import sys
from pathlib import Path

DOCS = Path(__file__).resolve().parent
ROOT = DOCS.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(DOCS))

from tables import Block, Table  # noqa: E402

NUMBER = re.compile(r"[−+-]?\d+(?:\.\d+)?(?:e[−+-]?\d+)?")


def all_tables() -> list[Table]:
    """Every `Table` of every module in docs/tables/, names unique."""
    found: list[Table] = []
    for path in sorted((DOCS / "tables").glob("*.py")):
        if path.stem.startswith("_"):
            continue
        found.extend(importlib.import_module(f"tables.{path.stem}").TABLES)
    names = [t.name for t in found]
    dup = {n for n in names if names.count(n) > 1}
    if dup:
        raise SystemExit(f"docs/tables: table names used twice: {sorted(dup)}")
    return found


def _row(cells) -> str:
    return "| " + " | ".join(str(c) for c in cells) + " |"


def stamp() -> str:
    """Date, machine and library versions of a measurement."""
    import numpy
    import scipy
    import skfem

    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    return (f"*Measured {datetime.date.today().isoformat()} on {platform.machine()}, "
            f"{os.cpu_count()} cores (load {load:.1f}); Python {platform.python_version()}, "
            f"NumPy {numpy.__version__}, SciPy {scipy.__version__}, "
            f"scikit-fem {skfem.__version__}.*")


def render(table: Table, block: Block) -> str:
    """The markdown between a table's markers."""
    width = len(table.header)
    for i, r in enumerate(block.rows):
        if len(r) != width:
            raise ValueError(f"table {table.name}: row {i} has {len(r)} cells, "
                             f"the header {width}")
    lines = [_row(table.header), _row(["---"] * width)]
    lines += [_row(r) for r in block.rows]
    notes = [*block.notes, *block.timed_notes]
    for note in notes:
        if "\n" in note:
            raise ValueError(f"table {table.name}: a note spans lines: {note!r}")
    if notes:
        lines += [""] + [*notes]
    lines += ["", stamp()]
    return "\n".join(lines)


def _markers(name: str) -> tuple[re.Pattern, str, str]:
    begin = f"<!-- table:{name} (python docs/gen_numbers.py {name}) -->"
    end = f"<!-- /table:{name} -->"
    pattern = re.compile(re.escape(f"<!-- table:{name} ") + r"\(.*?\) -->\n?(.*?)\n?"
                         + re.escape(end), re.S)
    return pattern, begin, end


def committed(table: Table) -> str:
    """The block committed in the table's page; SystemExit when absent."""
    page = ROOT / table.page
    pattern, begin, end = _markers(table.name)
    m = pattern.search(page.read_text(encoding="utf-8"))
    if m is None:
        raise SystemExit(f"{table.page}: no block for table {table.name!r}; add the two "
                         f"lines\n  {begin}\n  {end}\nwhere it goes")
    return m.group(1)


def page_rows(page: str, name: str) -> list[list[str]]:
    """The body rows (lists of cell texts) of table ``name`` as committed in
    ``page`` (a path from the repository root): what the tests hold."""
    m = _markers(name)[0].search((ROOT / page).read_text(encoding="utf-8"))
    if m is None:
        raise ValueError(f"{page}: no block for table {name!r}")
    lines = [ln for ln in m.group(1).splitlines() if ln.startswith("|")]
    return [_cells(ln) for ln in lines[2:]]


def write(table: Table, text: str) -> None:
    page = ROOT / table.page
    committed(table)  # the markers must be there
    pattern, begin, end = _markers(table.name)
    new = pattern.sub(lambda _: f"{begin}\n{text}\n{end}", page.read_text(encoding="utf-8"))
    tmp = page.with_suffix(page.suffix + ".tmp")
    tmp.write_text(new, encoding="utf-8")
    os.replace(tmp, page)


def _cells(line: str) -> list[str]:
    return [c.strip() for c in line.strip().strip("|").split(" | ")]


def _same_numbers(a: str, b: str) -> bool:
    """Equal text; numbers within one unit of the last digit shown."""
    if NUMBER.sub("#", a) != NUMBER.sub("#", b):
        return False
    for x, y in zip(NUMBER.findall(a), NUMBER.findall(b)):
        fx, fy = (float(s.replace("−", "-")) for s in (x, y))
        mant = x.split("e")[0]
        digits = len(mant.split(".")[1]) if "." in mant else 0
        exp = int(x.split("e")[1].replace("−", "-")) if "e" in x else 0
        if abs(fx - fy) > 1.01 * 10.0 ** (exp - digits):
            return False
    return True


def compare(table: Table, old: str, new: str, timed_notes: int = 0) -> list[str]:
    """Differences between a committed and a fresh block: run-time columns and
    the last ``timed_notes`` note lines (timed notes) are skipped."""
    problems = []
    o_lines = [ln for ln in old.splitlines() if not ln.startswith("*Measured")]
    n_lines = [ln for ln in new.splitlines() if not ln.startswith("*Measured")]
    skip = set(table.timing_columns)
    if len(o_lines) != len(n_lines):
        return [f"{len(o_lines)} lines committed, {len(n_lines)} now"]
    # the lines end: ..., notes, timed notes, "" (the stamp's blank line)
    timed = set(range(len(n_lines) - 1 - timed_notes, len(n_lines) - 1))
    for k, (a, b) in enumerate(zip(o_lines, n_lines)):
        if a.startswith("|") and b.startswith("|"):
            ca, cb = _cells(a), _cells(b)
            if len(ca) != len(cb):
                problems.append(f"line {k + 1}: {len(ca)} cells committed, {len(cb)} now")
                continue
            for j, (x, y) in enumerate(zip(ca, cb)):
                if j not in skip and not _same_numbers(x, y):
                    problems.append(f"line {k + 1}, column {table.header[j]!r}: "
                                    f"committed {x!r}, now {y!r}")
        elif k not in timed and not _same_numbers(a, b):
            problems.append(f"line {k + 1}: committed {a!r}\n{'':10}now {b!r}")
    return problems


def check_slow(table: Table) -> list[str]:
    text = committed(table)
    first = text.splitlines()[0] if text else ""
    problems = []
    if _cells(first) != [str(h) for h in table.header]:
        problems.append(f"header is {first!r}, the table declares {_row(table.header)!r}")
    if "*Measured " not in text:
        problems.append("no measurement stamp")
    return problems


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("names", nargs="*", help="tables to regenerate (default: the fast ones)")
    ap.add_argument("--slow", action="store_true", help="the slow tables too")
    ap.add_argument("--check", action="store_true", help="compare, write nothing")
    ap.add_argument("--list", action="store_true", help="list the tables")
    args = ap.parse_args(argv)
    tables = all_tables()
    if args.list:
        for t in tables:
            print(f"{t.name:32} {'fast' if t.fast else 'slow'}  {t.page:22} {t.what}")
        return 0
    by_name = {t.name: t for t in tables}
    unknown = [n for n in args.names if n not in by_name]
    if unknown:
        raise SystemExit(f"unknown tables {unknown}; --list shows them")
    chosen = ([by_name[n] for n in args.names] if args.names
              else [t for t in tables if t.fast or args.slow])
    failed = 0
    for t in chosen if not args.check else tables:
        if args.check and not t.fast:
            problems = check_slow(t)
        else:
            block = t.build()
            text = render(t, block)
            if not args.check:
                write(t, text)
                print(f"wrote {t.name} in {t.page}")
                continue
            problems = compare(t, committed(t), text, len(block.timed_notes))
        if problems:
            failed += 1
            print(f"{t.page}: table {t.name} is stale "
                  f"(python docs/gen_numbers.py {t.name}):")
            for p in problems:
                print("    " + p)
    if args.check:
        print(f"{len(tables) - failed} of {len(tables)} tables match")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
