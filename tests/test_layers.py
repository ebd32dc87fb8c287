"""The layers: what importing a module loads, and the doctests of every module."""

import doctest
import importlib
import pkgutil
import subprocess
import sys

import pytest

import somrl

MODULES = sorted(m.name for m in pkgutil.walk_packages(somrl.__path__, "somrl.") if m.name != "somrl.__main__")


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
    ("somrl.learner.config", ("numba",)),
    ("somrl.tasks", ("numba",)),  # `somrl tasks` lists the tasks without loading compiled kernels
])
def test_importing_a_layer_does_not_load_the_layers_it_must_not_use(module, forbidden):
    loaded = _loaded_after(module)
    for name in forbidden:
        assert name not in loaded, f"import {module} loads {name}"


@pytest.mark.parametrize("name", MODULES)
def test_doctests(name):
    result = doctest.testmod(importlib.import_module(name), optionflags=doctest.ELLIPSIS)
    assert result.failed == 0
