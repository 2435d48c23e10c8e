"""Overrides of scene keys, ``KEY=VALUE`` as ``skfem-efg run --set`` takes
them (and :func:`skfem_efg.scenes.run.load_scene`), and the error for bad
command-line input.
"""

from __future__ import annotations

import re

from .schema import SceneError
from .tomlfile import loads


class UserError(Exception):
    """Bad command-line input (an unreadable ``--set``, an unknown built-in
    scene, a file that exists): reported as one message, exit code 2."""


_PART = re.compile(r"^([A-Za-z_][A-Za-z0-9_-]*)((?:\[\d+\])*)$")


def apply_override(data: dict, text: str) -> None:
    """Set ``a.b[0].c=VALUE`` (VALUE in TOML syntax; a bare word is a
    string) in a parsed scene."""
    if "=" not in text:
        raise UserError(f"--set {text!r}: expected KEY=VALUE")
    key, raw = (s.strip() for s in text.split("=", 1))
    try:
        value = loads(f"v = {raw}")["v"]
    except SceneError:
        value = raw
    parts = key.split(".")
    node = data
    for k, part in enumerate(parts):
        m = _PART.match(part)
        if not m:
            raise UserError(f"--set {text!r}: cannot read the key {key!r}")
        name, idx = m.group(1), [int(i) for i in re.findall(r"\d+", m.group(2))]
        last = k == len(parts) - 1
        if not idx:
            if last:
                node[name] = value
                return
            node = node.setdefault(name, {})
            if not isinstance(node, dict):
                raise UserError(f"--set {text!r}: {name!r} is not a table")
            continue
        seq = node.get(name)
        for j, i in enumerate(idx):
            if not isinstance(seq, list) or i >= len(seq):
                have = len(seq) if isinstance(seq, list) else 0
                raise UserError(f"--set {text!r}: {name} has {have} entries, no [{i}]")
            if last and j == len(idx) - 1:
                seq[i] = value
                return
            seq = seq[i]
        node = seq
        if not isinstance(node, dict):
            raise UserError(f"--set {text!r}: {part} is not a table")
