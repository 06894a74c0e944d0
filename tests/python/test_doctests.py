"""The docstring examples of the package are executed (they are documentation that must not rot)."""

from __future__ import annotations

import doctest
import importlib

import pytest

MODULES = [
    "kinestat",
    "kinestat.errors",
    "kinestat.examples",
    "kinestat.synthesis",
    "kinestat.cli",
    "kinestat.plot",
]


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    if name == "kinestat.plot":
        pytest.importorskip("matplotlib")
    module = importlib.import_module(name)
    finder = doctest.DocTestFinder(exclude_empty=True)
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    tests = finder.find(module, name)
    examples = sum(len(t.examples) for t in tests)
    assert examples > 0, f"{name} has no docstring examples"
    for t in tests:
        runner.run(t)
    result = runner.summarize(verbose=False)
    assert result.failed == 0, f"{result.failed} of {result.attempted} examples failed in {name}"


def test_native_functions_are_documented():
    import kinestat._native as native

    missing = [
        name
        for name in dir(native)
        if not name.startswith("__") and callable(getattr(native, name)) and not getattr(native, name).__doc__
    ]
    assert missing == []
