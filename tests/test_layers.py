"""The layers: what importing a module loads, and the doctests of every module that has examples."""

import doctest
import importlib
import pkgutil
import subprocess
import sys

import pytest

import somrl

MODULES = sorted(m.name for m in pkgutil.walk_packages(somrl.__path__, "somrl.") if m.name != "somrl.__main__")


def _has_examples(name: str) -> bool:
    """Whether ``name`` holds at least one doctest example (as doctest.testmod finds them: in the
    module's own docstrings, not in names it imports). A module that fails to import is kept, so
    that its test shows the error instead of the module silently losing its doctests."""
    try:
        module = importlib.import_module(name)
    except ImportError:
        return True
    return any(t.examples for t in doctest.DocTestFinder().find(module))


DOCTEST_MODULES = [name for name in MODULES if _has_examples(name)]


def _loaded_after(module: str) -> set[str]:
    code = f"import sys, {module}; print(' '.join(sorted(sys.modules)))"
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    return set(r.stdout.split())


@pytest.mark.parametrize("module, forbidden", [
    ("somrl.report", ("numba", "matplotlib", "somrl.plots")),  # a report on a laptop compiles nothing
    ("somrl.thesis", ("numba", "matplotlib")),
    ("somrl.env", ("somrl.plots",)),
    ("somrl.plots.curves", ("somrl.report",)),
    ("somrl.cli", ("numba",)),  # `somrl --help` compiles and loads nothing
    ("somrl.learner.config", ("numba", "numpy")),  # the config is plain data: the CLI's help reads its fields
    ("somrl.learner.presets", ("numba",)),
    ("somrl.learner.packing", ("numba",)),
    ("somrl.tasks", ("numba",)),  # `somrl tasks` lists the tasks without loading compiled kernels
])
def test_importing_a_layer_does_not_load_the_layers_it_must_not_use(module, forbidden):
    loaded = _loaded_after(module)
    for name in forbidden:
        assert name not in loaded, f"import {module} loads {name}"


def test_the_doctest_modules_are_found():
    # the examples of somrl.learner.presets, somrl.stats, ... must be found; an empty list would
    # leave test_doctests with no case at all
    assert {"somrl.learner.presets", "somrl.stats", "somrl.thesis"} <= set(DOCTEST_MODULES)


@pytest.mark.parametrize("name", DOCTEST_MODULES)
def test_doctests(name):
    result = doctest.testmod(importlib.import_module(name), optionflags=doctest.ELLIPSIS)
    assert result.attempted > 0 and result.failed == 0, result
