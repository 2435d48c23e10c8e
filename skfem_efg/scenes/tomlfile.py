"""Reading and writing scene files (TOML).

Reading uses ``tomllib`` (Python ≥ 3.11) or the ``tomli`` backport;
writing is a small serializer for what scenes contain (tables, arrays of
tables, strings, numbers, booleans and arrays of those).
"""

from __future__ import annotations

import math
from pathlib import Path

from .schema import SceneError

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10
    import tomli as tomllib


def loads(text: str, source: str = "scene") -> dict:
    """Parse TOML text; SceneError naming the line on a syntax error."""
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise SceneError([("", f"not valid TOML: {err}")], source) from None


def load(path: str | Path) -> dict:
    """Parse a scene file; SceneError if it is missing or not TOML."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise SceneError([("", "no such file")], str(path)) from None
    except (OSError, UnicodeDecodeError) as err:
        raise SceneError([("", f"cannot read it: {err}")], str(path)) from None
    return loads(text, str(path))


# --------------------------------------------------------------------------
# writing
# --------------------------------------------------------------------------


def _key(k: str) -> str:
    if k and all(c.isalnum() or c in "-_" for c in k):
        return k
    return _string(k)


def _string(s: str) -> str:
    out = s.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n").replace("\t", "\\t")
    return f'"{out}"'


def _value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if not math.isfinite(v):
            raise ValueError(f"TOML scenes hold finite numbers, got {v}")
        r = repr(v)
        return r if ("." in r or "e" in r or "inf" in r or "nan" in r) else r + ".0"
    if isinstance(v, str):
        return _string(v)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{_key(k)} = {_value(x)}" for k, x in v.items()) + "}"
    raise TypeError(f"cannot write {type(v).__name__} to TOML")


def _is_table_array(v) -> bool:
    return isinstance(v, list) and bool(v) and all(isinstance(x, dict) for x in v)


def _emit(data: dict, prefix: str, lines: list, inline_tables: set) -> None:
    plain = {k: v for k, v in data.items() if v is not None
             and not (isinstance(v, dict) and k not in inline_tables)
             and not _is_table_array(v)}
    for k, v in plain.items():
        lines.append(f"{_key(k)} = {_value(v)}")
    for k, v in data.items():
        name = f"{prefix}.{_key(k)}" if prefix else _key(k)
        if isinstance(v, dict) and k not in inline_tables:
            lines.append("")
            lines.append(f"[{name}]")
            _emit(v, name, lines, inline_tables)
        elif _is_table_array(v):
            for item in v:
                lines.append("")
                lines.append(f"[[{name}]]")
                _emit(item, name, lines, inline_tables)


INLINE = {"time", "box", "region", "efg"}  # small tables written inline


def dumps(data: dict, header: str = "") -> str:
    """TOML text of a scene (None values left out); ``header`` becomes
    leading comment lines."""
    lines = [f"# {h}" if h else "#" for h in header.splitlines()] if header else []
    _emit(data, "", lines, INLINE)
    text = "\n".join(lines).lstrip("\n") + "\n"
    loads(text)  # what we write must read back
    return text
