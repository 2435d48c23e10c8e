"""The examples in the docstrings of the main classes run as written."""

import doctest
import importlib

import pytest

DOCUMENTED = [
    ("skfem_efg.model", "Model"),
    ("skfem_efg.bases.efg", "EFGBasis"),
    ("skfem_efg.solvers.explicit", "Explicit"),
    ("skfem_efg.fracture.growth", "CrackGrowth"),
]


@pytest.mark.parametrize("module, name", DOCUMENTED)
def test_docstring_example_runs(module, name):
    obj = getattr(importlib.import_module(module), name)
    tests = [t for t in doctest.DocTestFinder(recurse=False).find(obj, name)
             if t.examples]
    assert tests, f"{module}.{name} has no docstring example"
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    for t in tests:
        runner.run(t)
    result = runner.summarize(verbose=False)
    assert result.failed == 0, f"{result.failed} of {result.attempted} examples of {name} fail"
