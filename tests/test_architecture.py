"""The house rules of docs/architecture.md, checked on the source.

Imports go down the layers (never up, never in a circle), no module uses
another module's private names, modules and functions stay short. Each
check reads the source with ``ast``: nothing is imported or run.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "skfem_efg"

#: layer of each part of the package; a module may import its own layer and
#: the ones below it (a higher number is a higher layer)
LAYERS = {
    "skfem_efg.materials": 0, "skfem_efg.files": 0, "skfem_efg.threads": 0,
    "skfem_efg.geometry": 0, "skfem_efg.checks": 0,
    "skfem_efg.mls": 1, "skfem_efg.partition": 1,
    "skfem_efg.bases": 2, "skfem_efg.assembly": 2, "skfem_efg.forms": 2, "skfem_efg.kernels": 2,
    "skfem_efg.selective": 2, "skfem_efg.boundary": 2,
    # a static solve works on assembled matrices and conditions, not on models
    "skfem_efg.solvers.static": 2,
    "skfem_efg.model": 3,
    "skfem_efg.solvers": 4,
    "skfem_efg.fracture": 5,
    "skfem_efg.output": 6,
    "skfem_efg.scenes": 7, "skfem_efg.problems": 7,
    "skfem_efg.studies": 8,
    "skfem_efg.cli": 9, "skfem_efg.__main__": 9,
    # the package's lazy façade (``skfem_efg.Model`` ...) names every layer
    "skfem_efg": 9,
}
#: the declarative scene schema is one long table
LONG_MODULES = {"skfem_efg.scenes.schema"}
MAX_MODULE_LINES = 520
MAX_FUNCTION_LINES = 85


def _modules() -> dict[str, Path]:
    out = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = path
    return out


MODULES = _modules()


def _resolve(module: str, path: Path, node: ast.ImportFrom) -> str:
    if not node.level:
        return node.module or ""
    base = module.split(".")
    if path.name != "__init__.py":
        base = base[:-1]
    base = base[: len(base) - (node.level - 1)]
    return ".".join(base + ([node.module] if node.module else []))


def _type_checking_only(tree: ast.Module) -> set[int]:
    """ids of the import nodes under ``if TYPE_CHECKING:`` (never run)."""
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and getattr(node.test, "id", "") == "TYPE_CHECKING":
            out |= {id(n) for n in ast.walk(node)}
    return out


def _imports(module: str) -> list[tuple[str, str, int]]:
    """(imported module, imported name or "", line) of every import that
    runs in a module of the package, module-level or not."""
    path = MODULES[module]
    out = []
    tree = ast.parse(path.read_text())
    skip = _type_checking_only(tree)
    for node in ast.walk(tree):
        if id(node) in skip:
            continue
        if isinstance(node, ast.Import):
            out += [(a.name, "", node.lineno) for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            target = _resolve(module, path, node)
            for a in node.names:
                sub = f"{target}.{a.name}"
                out.append((sub, "", node.lineno) if sub in MODULES
                           else (target, a.name, node.lineno))
    return [(m, n, line) for m, n, line in out if m == "skfem_efg" or m.startswith("skfem_efg.")]


def _layer(module: str) -> int | None:
    best = None
    for prefix, layer in LAYERS.items():
        if module == prefix or module.startswith(prefix + "."):
            if best is None or len(prefix) > len(best[0]):
                best = (prefix, layer)
    return None if best is None else best[1]


def test_every_module_has_a_layer():
    missing = [m for m in MODULES if _layer(m) is None]
    assert not missing, f"modules without a layer in LAYERS: {missing}"


def test_no_upward_import():
    bad = []
    for module in MODULES:
        for target, _, line in _imports(module):
            if _layer(target) > _layer(module):
                bad.append(f"{module}:{line} imports {target} (a higher layer)")
    assert not bad, "\n".join(bad)


def test_no_import_circle():
    graph = {m: {t for t, _, _ in _imports(m) if t in MODULES and t != m} for m in MODULES}
    # a package's __init__ re-exporting its own modules is no circle
    for m in graph:
        graph[m] = {t for t in graph[m] if not (MODULES[m].name == "__init__.py"
                                                and t.startswith(m + "."))}
    state: dict[str, int] = {}
    cycles = []

    def visit(m, stack):
        state[m] = 1
        for t in sorted(graph[m]):
            if state.get(t) == 1:
                cycles.append(" -> ".join(stack[stack.index(t):] + [t]))
            elif t not in state:
                visit(t, stack + [t])
        state[m] = 2

    for m in sorted(graph):
        if m not in state:
            visit(m, [m])
    assert not cycles, "import circles:\n" + "\n".join(cycles)


def test_no_private_name_of_another_module():
    bad = []
    for module in MODULES:
        for target, name, line in _imports(module):
            if name.startswith("_") and not name.startswith("__"):
                bad.append(f"{module}:{line} imports {target}.{name}")
    # attribute access such as ``other._name`` on an imported module
    for module, path in MODULES.items():
        tree = ast.parse(path.read_text())
        aliases = {}
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom):
                target = _resolve(module, path, node)
                for a in node.names:
                    if f"{target}.{a.name}" in MODULES:
                        aliases[a.asname or a.name] = f"{target}.{a.name}"
            elif isinstance(node, ast.Import):
                for a in node.names:
                    if a.name.startswith("skfem_efg"):
                        aliases[a.asname or a.name] = a.name
        for node in ast.walk(tree):
            if (isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name)
                    and node.value.id in aliases and node.attr.startswith("_")
                    and not node.attr.startswith("__")):
                bad.append(f"{module}:{node.lineno} uses {aliases[node.value.id]}.{node.attr}")
    assert not bad, "\n".join(bad)


@pytest.mark.parametrize("module", sorted(MODULES))
def test_module_and_functions_are_short(module):
    path = MODULES[module]
    src = path.read_text()
    lines = src.count("\n") + 1
    if module not in LONG_MODULES:
        assert lines <= MAX_MODULE_LINES, f"{module} has {lines} lines"
    long = [f"{n.name} ({n.end_lineno - n.lineno + 1} lines, line {n.lineno})"
            for n in ast.walk(ast.parse(src))
            if isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef))
            and n.end_lineno - n.lineno + 1 > MAX_FUNCTION_LINES]
    assert not long, f"{module}: functions over {MAX_FUNCTION_LINES} lines: {long}"


#: private names of other libraries that have no public twin
FOREIGN_PRIVATE = {
    "_exit",  # os._exit: leave a forked worker without running atexit handlers
    "_mapping",  # scikit-fem's cached mesh mapping (Mesh.mapping() builds a new one)
}


def _owned_private(tree: ast.Module) -> set[str]:
    """Private names a module defines: its functions, classes and the
    attributes it sets on ``self``."""
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            out.add(node.name)
        elif (isinstance(node, ast.Attribute) and isinstance(node.ctx, ast.Store)
              and isinstance(node.value, ast.Name) and node.value.id in ("self", "cls")):
            out.add(node.attr)
        elif isinstance(node, ast.Name) and isinstance(node.ctx, ast.Store):
            out.add(node.id)
    return {n for n in out if n.startswith("_")}


def test_no_private_attribute_of_another_module():
    """``obj._name`` only where the module itself defines ``_name``."""
    bad = []
    for module, path in MODULES.items():
        tree = ast.parse(path.read_text())
        owned = _owned_private(tree) | FOREIGN_PRIVATE
        for node in ast.walk(tree):
            if (isinstance(node, ast.Attribute) and node.attr.startswith("_")
                    and not node.attr.startswith("__") and node.attr not in owned
                    and not (isinstance(node.value, ast.Name)
                             and node.value.id in ("self", "cls", "super"))):
                bad.append(f"{module}:{node.lineno} uses .{node.attr}")
    assert not bad, "\n".join(bad)
