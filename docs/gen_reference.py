"""Generate docs/api.md (from docstrings) and docs/scenes.md (from the
scene schema), so neither can drift from the code.

    python docs/gen_reference.py          # rewrite both
    python docs/gen_reference.py --check  # exit 1 if either is stale (CI)
"""

from __future__ import annotations

import argparse
import importlib
import inspect
import sys
from pathlib import Path

DOCS = Path(__file__).resolve().parent
ROOT = DOCS.parent
sys.path.insert(0, str(ROOT))

MODULES = [
    ("Materials", "skfem_efg.materials"),
    ("Models (FE, EFG and interface cells)", "skfem_efg.model"),
    ("Partitions and regions", "skfem_efg.partition"),
    ("EFG bases", "skfem_efg.bases.efg"),
    ("Interface bases", "skfem_efg.bases.interface"),
    ("Cut-cell surgery (crack updates)", "skfem_efg.bases.subsets"),
    ("scikit-fem's methods on EFG bases", "skfem_efg.bases.toolbox"),
    ("Assembly", "skfem_efg.assembly"),
    ("Any form, fast (scikit-fem's asm)", "skfem_efg.forms"),
    ("Essential conditions on EFG edges", "skfem_efg.boundary"),
    ("Static solves", "skfem_efg.solvers.static"),
    ("Explicit dynamics", "skfem_efg.solvers.explicit"),
    ("Recorders", "skfem_efg.solvers.recorders"),
    ("Time functions", "skfem_efg.solvers.timefunctions"),
    ("Cracks and cavities", "skfem_efg.geometry"),
    ("Visibility and diffraction", "skfem_efg.bases.visibility"),
    ("Fracture", "skfem_efg.fracture"),
    ("VTK output", "skfem_efg.output.vtk"),
    ("Renders", "skfem_efg.output.render"),
    ("Plots", "skfem_efg.output.plots"),
    ("Scene schema", "skfem_efg.scenes.schema"),
    ("Scene value kinds", "skfem_efg.scenes.kinds"),
    ("Scene runs", "skfem_efg.scenes.run"),
    ("Scene overrides", "skfem_efg.scenes.overrides"),
    ("Built-in scenes", "skfem_efg.scenes.builtin"),
    ("Study problems", "skfem_efg.problems"),
    ("Timoshenko problem", "skfem_efg.problems.timoshenko"),
    ("Edge-crack problem", "skfem_efg.problems.edge_crack"),
    ("Command line", "skfem_efg.cli"),
    ("Files", "skfem_efg.files"),
]


def _doc(obj) -> str:
    d = inspect.getdoc(obj)
    return f"```text\n{d}\n```\n" if d else ""


def _sig(name: str, obj) -> str:
    try:
        sig = inspect.signature(obj)
    except (TypeError, ValueError):
        return f"{name}(...)"
    parts, star = [], False
    for p in sig.parameters.values():
        if p.kind == p.KEYWORD_ONLY and not star:
            parts.append("*")
            star = True
        text = {p.VAR_POSITIONAL: "*", p.VAR_KEYWORD: "**"}.get(p.kind, "") + p.name
        if p.kind == p.VAR_POSITIONAL:
            star = True
        if p.annotation is not p.empty:
            ann = p.annotation if isinstance(p.annotation, str) else repr(p.annotation)
            text += f": {ann}"
        if p.default is not p.empty:
            d = repr(p.default)
            text += f" = {d if len(d) < 40 else '...'}"
        parts.append(text)
    out = f"{name}({', '.join(parts)})"
    r = sig.return_annotation
    if r is not sig.empty and r not in (None, "None"):
        out += f" -> {r}"
    return out


def _members(mod):
    names = getattr(mod, "__all__", None)
    out = []
    for name, obj in vars(mod).items():
        if name.startswith("_") or not (inspect.isclass(obj) or inspect.isfunction(obj)):
            continue
        home = getattr(obj, "__module__", "")
        if names is not None:
            if name not in names:
                continue
        elif home != mod.__name__:
            continue
        out.append((name, obj))
    return out


def api() -> str:
    lines = ["# API reference", "",
             "Generated from the docstrings by `python docs/gen_reference.py` (do not edit).",
             "Public names of `skfem_efg` load lazily: `from skfem_efg import Model` "
             "imports `skfem_efg.model` on first use.", ""]
    for title, modname in MODULES:
        mod = importlib.import_module(modname)
        lines += [f"## {title} — `{modname}`", "", _doc(mod)]
        for name, obj in _members(mod):
            if inspect.isclass(obj):
                lines += [f"### class `{_sig(name, obj)}`", "", _doc(obj)]
                for mname, m in vars(obj).items():
                    if mname.startswith("_"):
                        continue
                    if isinstance(m, property) or type(m).__name__ == "cached_property":
                        f = m.fget if isinstance(m, property) else m.func
                        doc = inspect.getdoc(f)
                        if doc:
                            lines += [f"- `{name}.{mname}` (property): {doc.splitlines()[0]}"]
                        continue
                    if isinstance(m, (staticmethod, classmethod)):
                        m = m.__func__
                    if inspect.isfunction(m) and inspect.getdoc(m):
                        lines += [f"#### `{name}.{_sig(mname, m)}`", "", _doc(m)]
                lines.append("")
            else:
                lines += [f"### `{_sig(name, obj)}`", "", _doc(obj)]
    return "\n".join(lines).rstrip() + "\n"


def _kind(key) -> str:
    from skfem_efg.scenes import schema as s

    check = key.check
    name = getattr(check, "__name__", "")
    table = {"number": "number", "positive": "number > 0", "nonneg": "number ≥ 0",
             "string": "string", "boolean": "boolean", "efg_region": "\"all\", \"none\" or box",
             "number_or_pair": "number or [x, y]", "<lambda>": "box table"}
    if name in table:
        return table[name]
    if name.startswith("integer"):
        return name.replace("integer", "integer")
    clo = getattr(check, "__closure__", None) or ()
    vals = [c.cell_contents for c in clo]
    q = getattr(check, "__qualname__", "")
    if q.startswith("one_of"):
        return " \\| ".join(f"`{v}`" for v in vals[0])
    if q.startswith("numbers"):
        return "array of numbers"
    if q.startswith("points"):
        return "array of [x, y]"
    if q.startswith("strings"):
        return "string or array of strings" + (f" ({', '.join(vals[0])})" if vals and vals[0]
                                                else "")
    del s
    return name


def _default(key) -> str:
    from skfem_efg.scenes.kinds import REQUIRED

    if key.default is REQUIRED:
        return "**required**"
    if key.default is None:
        return ""
    v = key.default
    if isinstance(v, str):
        return f'`"{v}"`'
    if isinstance(v, bool):
        return f"`{str(v).lower()}`"
    return f"`{v}`"


def scenes() -> str:
    from skfem_efg.scenes import builtin
    from skfem_efg.scenes.kinds import Key, Many, Table, Unsupported
    from skfem_efg.scenes.schema import SCHEMA

    lines = ["# Scene files", "",
             "Generated from the schema by `python docs/gen_reference.py` (do not edit).", "",
             "A scene file (TOML) describes a whole run: the body and its cells, the FE / EFG "
             "partition, materials, loads, supports and motions, cracks and cavities, the "
             "solver and the outputs. Run one with", "",
             "```bash", "skfem-efg run scene.toml            # or: python -m skfem_efg run ...",
             "skfem-efg run scene.toml --set geometry.nx=40 -o out/fine",
             "skfem-efg run scene.toml --check    # validate and estimate only", "```", "",
             "and start from a built-in one:", "", "```bash",
             "skfem-efg scenes                    # list them",
             "skfem-efg scenes sent -o sent.toml  # write one as TOML",
             "skfem-efg scenes beam --quick -o beam_quick.toml  # its quick variant",
             "skfem-efg run kalthoff --quick      # run a built-in scene by name", "```", "",
             "The seed's fracture scenes (beam, Kalthoff, shear wall, Freund) mirror "
             "their `skfem_efg.problems` module number for number: a scene run "
             "reproduces the example script's SIF histories, paths and reactions to the "
             "last bit (`tests/test_seed_scenes.py`). Their runs also write "
             "`summary.json` (steps, peak reactions, per tip the growth, its chord angle "
             "and why it stopped, or when K_I first reached `output.history.K_Ic`).", "",
             "| built-in scene | what | quick variant |", "|---|---|---|"]
    for n in builtin.names():
        desc = builtin.scene(n)["scene"]["description"].replace("|", "\\|")
        quick = ""
        if builtin.has_quick(n):
            full, fast = builtin.scene(n), builtin.scene(n, quick=True)
            quick = (f"{fast['geometry']['nx']} × {fast['geometry']['ny']} cells to "
                     f"{fast['solver']['t_end']:.3g} s (full: {full['geometry']['nx']} × "
                     f"{full['geometry']['ny']} to {full['solver']['t_end']:.3g} s)")
        lines.append(f"| `{n}` | {desc} | {quick} |")
    lines += ["", "Every key is checked: an unknown key (a typo), a wrong type or a value "
              "out of range stops the run before any work with a message naming the key "
              "path and why, and exit code 2, for example:", "", "```text",
              "skfem-efg: error: plate.toml: 2 error(s)",
              "  geometry.nxx: unknown key in geometry (did you mean 'nx'?); allowed: [...]",
              "  materials[0].E: must be a number, got a string ('stiff')", "```", "",
              "Edges are named `left`, `right`, `bottom`, `top`. A *box* is an inline table "
              "`{x0 = ..., x1 = ..., y0 = ..., y1 = ...}`; leave out a side for an open box. "
              "Cells belong to a box when their centroid is inside; facets when their "
              "midpoint is; nodes when they are.", "",
              "Static runs take constant loads and displacement motions; explicit runs "
              "multiply each load and motion by its `time` function. Supports and motions act "
              "on FE nodes: where the EFG region reaches an edge, set `partition.fe_edges` so "
              "the edge gets a row of interface cells with FE nodes.", "",
              "Before the build (and with `--check`) the scene's cost is estimated from "
              "the grid alone: the memory of the model (nodes, support size and Gauss "
              "points; `skfem_efg.model.resources`), refused, naming the grid keys, "
              "when it exceeds the machine's available memory; report, history and "
              "point-load points outside the body; for explicit runs the step count "
              "(refused above `solver.max_steps`) and the volume of VTU and PNG frames. "
              "Once the stable time step is known the exact step count, an ETA and the "
              "output volume are printed, with a warning above 10⁷ steps, 2 hours or "
              "5 GB. A run that fails after writing files leaves `FAILED.txt` in the "
              "output folder, naming the error and those files (each complete, the set "
              "not); a complete run removes it.", ""]

    def table(name: str, t: Table, many: bool = False):
        head = f"[[{name}]]" if many else f"[{name}]"
        lines.extend([f"## `{head}`", "", (t.doc[0].upper() + t.doc[1:] + ".") if t.doc
                      else "", "", "| key | type | default | meaning |", "|---|---|---|---|"])
        subs = []
        for k, key in t.keys.items():
            if isinstance(key, Key):
                doc = key.doc.replace("|", "\\|")
                lines.append(f"| `{k}` | {_kind(key)} | {_default(key)} | {doc} |")
            elif isinstance(key, Table):
                lines.append(f"| `{k}` | table | | {key.doc} (below) |")
                subs.append((f"{name}.{k}", key, False))
            elif isinstance(key, Many):
                lines.append(f"| `{k}` | array of tables | | {key.table.doc} (below) |")
                subs.append((f"{name}.{k}", key.table, True))
        lines.append("")
        for sub in subs:
            table(*sub)

    for k, v in SCHEMA.keys.items():
        if isinstance(v, Table):
            table(k, v)
        elif isinstance(v, Many):
            table(k, v.table, True)
        elif isinstance(v, Unsupported):
            lines += [f"## `[{k}]`", "", f"Reserved: {v.message}.", ""]
    from skfem_efg.scenes.schema import BOX

    lines += ["## Box tables", "", "`partition.efg`, `materials[].region`, `loads[].box`, "
              "`supports[].box` and `motions[].box`: " + BOX.doc + ".", "",
              "| key | type | meaning |", "|---|---|---|"]
    lines += [f"| `{k}` | number | {key.doc} |" for k, key in BOX.keys.items()]
    lines.append("")
    lines += ["## Example: the SENT scene", "", "```toml", builtin.toml("sent").rstrip(),
              "```", ""]
    return "\n".join(lines).rstrip() + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--check", action="store_true", help="fail if a page is stale")
    args = ap.parse_args(argv)
    stale = []
    for name, text in (("api.md", api()), ("scenes.md", scenes())):
        path = DOCS / name
        if args.check:
            if not path.exists() or path.read_text() != text:
                stale.append(name)
        else:
            path.write_text(text)
            print(f"wrote {path}")
    if stale:
        print(f"stale: {stale}; run python docs/gen_reference.py", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
