"""The docstring examples of the package are executed (they are documentation that must not rot)."""

from __future__ import annotations

import doctest
import importlib
import pathlib

import pytest

MODULES = [
    "kinestat",
    "kinestat.errors",
    "kinestat.examples",
    "kinestat.synthesis",
    "kinestat.cli",
    "kinestat.plot",
    "kinestat.testing",
    "kinestat.loaded",
    "kinestat.preload",
    "kinestat.sweep",
    "kinestat.redundant",
    "kinestat.panda_study",
    "kinestat.identify",
]


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    if name == "kinestat.plot":
        pytest.importorskip("matplotlib")
    if name == "kinestat.testing":
        pytest.importorskip("hypothesis")
    if name == "kinestat.sweep":
        pytest.importorskip("xarray")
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


# The extension's own items owned by the screw-core / isocomp bindings (other areas test theirs).
NATIVE_CLASSES = ["SerialChain", "Screw"]
NATIVE_FUNCTIONS = [
    "screw_of_wrench", "screw_of_twist", "skew", "twist_shift", "wrench_shift", "twist_at", "wrench_at",
    "compliance_at", "stiffness_at", "adjoint", "adjoint_dual", "reciprocal_product",
    "se3_exp", "se3_log", "so3_exp", "so3_log", "_example",
]


def native_doctests():
    import kinestat._native as native

    parser = doctest.DocTestParser()
    items = [(name, getattr(native, name)) for name in NATIVE_FUNCTIONS]
    for cls in NATIVE_CLASSES:
        c = getattr(native, cls)
        items.append((cls, c))
        # Staticmethods of pyo3 classes are not found by DocTestFinder: walk the attributes explicitly.
        items += [(f"{cls}.{a}", getattr(c, a)) for a in vars(c) if not a.startswith("_")]
    for name, obj in items:
        doc = getattr(obj, "__doc__", None) or ""
        if ">>>" in doc:
            yield name, parser.get_doctest(doc, {}, f"kinestat._native.{name}", None, 0)


def test_native_docstring_examples():
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    names = []
    for name, t in native_doctests():
        names.append(name)
        runner.run(t)
    result = runner.summarize(verbose=False)
    assert "SerialChain.from_dh" in names and "screw_of_wrench" in names
    assert result.attempted >= 50
    assert result.failed == 0, f"{result.failed} of {result.attempted} examples failed"


def test_native_functions_are_documented():
    import kinestat._native as native

    missing = [
        name
        for name in dir(native)
        if not name.startswith("__") and callable(getattr(native, name)) and not getattr(native, name).__doc__
    ]
    assert missing == []


# The documentation site's pages (docs/site): their ``>>>`` examples are part of the tutorials, and run here.
DOCS = pathlib.Path(__file__).resolve().parents[2] / "docs" / "site"
PAGES = sorted(p.relative_to(DOCS).as_posix() for p in DOCS.rglob("*.md"))


@pytest.mark.parametrize("page", PAGES)
def test_documentation_site_examples(page):
    text = (DOCS / page).read_text(encoding="utf-8")
    if ">>>" not in text:
        pytest.skip("no examples on this page")
    if "kinestat.sim" in text:
        pytest.importorskip("mujoco")
    t = doctest.DocTestParser().get_doctest(text, {}, page, str(DOCS / page), 0)
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    runner.run(t)
    result = runner.summarize(verbose=False)
    assert result.attempted > 0
    assert result.failed == 0, f"{result.failed} of {result.attempted} examples failed in {page}"


def test_documentation_site_has_the_three_tutorials():
    assert {"tutorials/isotropic_compliance.md", "tutorials/spatial_impedance.md",
            "tutorials/hybrid_control.md"} <= set(PAGES)
