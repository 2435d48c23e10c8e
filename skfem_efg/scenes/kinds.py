"""The value kinds and table specs of the scene schema
(:mod:`.schema`): each kind returns (value, None) or (None, why); a
:class:`Table` holds :class:`Key` entries, nested tables and
:class:`Many` arrays of tables."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

# --------------------------------------------------------------------------
# value kinds: each returns (value, None) or (None, why)
# --------------------------------------------------------------------------

#: what a value kind returns: (value, None) or (None, why)
Checked = tuple[Any, str | None]
#: a value kind
Check = Callable[[Any], Checked]


def is_number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def number(v: Any) -> Checked:
    if not is_number(v):
        return None, f"must be a number, got {show(v)}"
    if not math.isfinite(v):
        return None, f"must be finite, got {v}"
    return float(v), None


def positive(v: Any) -> Checked:
    x, why = number(v)
    if why:
        return None, why
    return (x, None) if x > 0 else (None, f"must be positive, got {v}")


def nonneg(v: Any) -> Checked:
    x, why = number(v)
    if why:
        return None, why
    return (x, None) if x >= 0 else (None, f"must be zero or positive, got {v}")


def integer(lo: int = 1, hi: int | None = None) -> Check:
    def check(v):
        if isinstance(v, bool) or not isinstance(v, int):
            return None, f"must be an integer, got {show(v)}"
        if hi is not None and v > hi:
            return None, f"must be at most {hi}, got {v}"
        return (v, None) if v >= lo else (None, f"must be at least {lo}, got {v}")

    check.__name__ = f"integer ≥ {lo}"
    return check


def string(v: Any) -> Checked:
    return (v, None) if isinstance(v, str) else (None, f"must be a string, got {show(v)}")


def boolean(v: Any) -> Checked:
    return (v, None) if isinstance(v, bool) else (None, f"must be true or false, got {show(v)}")


def one_of(*choices: str) -> Check:
    def check(v):
        if not isinstance(v, str):
            return None, f"must be one of {list(choices)}, got {show(v)}"
        return (v, None) if v in choices else (None, f"must be one of {list(choices)}, got {v!r}")

    return check


def numbers(n: int | None = None, min_len: int = 1, increasing: bool = False) -> Check:
    def check(v):
        if not isinstance(v, list) or not all(is_number(x) for x in v):
            return None, f"must be an array of numbers, got {show(v)}"
        if not all(math.isfinite(x) for x in v):
            return None, "must hold finite numbers"
        if n is not None and len(v) != n:
            return None, f"must have {n} numbers, got {len(v)}"
        if len(v) < min_len:
            return None, f"must have at least {min_len} numbers, got {len(v)}"
        if increasing and any(b <= a for a, b in zip(v, v[1:])):
            return None, "must increase strictly"
        return [float(x) for x in v], None

    return check


def points(min_len: int = 1) -> Check:
    def check(v):
        if not (isinstance(v, list) and v and all(
                isinstance(p, list) and len(p) == 2 and all(is_number(x) for x in p)
                for p in v)):
            return None, f"must be an array of [x, y] pairs, got {show(v)}"
        if len(v) < min_len:
            return None, f"must have at least {min_len} points, got {len(v)}"
        if not all(math.isfinite(x) for p in v for x in p):
            return None, "must hold finite numbers"
        return [[float(x) for x in p] for p in v], None

    return check


def strings(choices: tuple | None = None) -> Check:
    def check(v):
        if isinstance(v, str):
            v = [v]
        if not (isinstance(v, list) and v and all(isinstance(x, str) for x in v)):
            return None, f"must be a string or an array of strings, got {show(v)}"
        if choices is not None:
            bad = [x for x in v if x not in choices]
            if bad:
                return None, f"unknown {bad}; choose from {list(choices)}"
        return list(v), None

    return check


def show(v) -> str:
    name = {bool: "a boolean", int: "an integer", float: "a number", str: "a string",
            list: "an array", dict: "a table"}.get(type(v), type(v).__name__)
    text = repr(v)
    return f"{name} ({text if len(text) <= 40 else text[:37] + '...'})"


# --------------------------------------------------------------------------
# tables
# --------------------------------------------------------------------------


@dataclass
class Key:
    """One key of a table: a check (value kind), a default (None:
    optional without default; REQUIRED: must be given) and a doc line."""

    check: Callable
    default: Any = None
    doc: str = ""


REQUIRED = object()


@dataclass
class Table:
    """A TOML table: keys (Key or nested Table/Many), a doc line and an
    extra check on the whole (validated) table returning (key, why) pairs."""

    keys: dict
    doc: str = ""
    extra: Callable | None = None
    optional: bool = True  # as a nested table: may be left out
    absent_none: bool = False  # left out: None (not a table of defaults)


@dataclass
class Many:
    """An array of tables (``[[name]]``)."""

    table: Table
    doc: str = ""
    min_len: int = 0


@dataclass
class Unsupported:
    """A table reserved for a later feature: present → a clear error."""

    message: str
    doc: str = ""
    handler: Callable | None = field(default=None, repr=False)
