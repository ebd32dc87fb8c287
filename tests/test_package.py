"""What ``import somrl`` does: the environments registered with Gymnasium in either import order,
and nothing heavy imported, so that ``somrl --help`` starts without NumPy, numba or Gymnasium."""

from __future__ import annotations

import subprocess
import sys

import pytest

HEAVY = ("numpy", "numba", "gymnasium", "scipy", "matplotlib", "importlib.metadata")


def _run(code: str) -> str:
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    return out.stdout.strip()


def test_import_somrl_imports_nothing_heavy():
    loaded = _run(f"import sys, somrl; print([m for m in {HEAVY!r} if m in sys.modules])")
    assert loaded == "[]"


def test_the_top_level_help_imports_nothing_heavy():
    code = ("import sys, contextlib, io\nfrom somrl.cli import main\n"
            "with contextlib.redirect_stdout(io.StringIO()) as buf:\n"
            "    rc = main(['--help'])\n"
            f"assert 'train' in buf.getvalue(), buf.getvalue()\nprint([m for m in {HEAVY!r}[:4] if m in sys.modules])")
    assert _run(code) == "[]"


@pytest.mark.parametrize("first", ["somrl", "gymnasium", "gymnasium.envs.registration", "gymnasium.spaces"])
def test_the_environments_are_registered_in_either_import_order(first):
    # somrl before gymnasium (the finder registers them when gymnasium has run), or after it (at once)
    other = "gymnasium" if first == "somrl" else "somrl"
    code = (f"import {first}\nimport {other}\nimport gymnasium as gym\n"
            "print(sorted(k for k in gym.registry if k.startswith('somrl/')))\n"
            "env = gym.make('somrl/TruckBacking-v0')\nprint(env.reset(seed=0)[0].shape)")
    assert _run(code).splitlines() == ["['somrl/CartPole1983-v0', 'somrl/Task-v0', 'somrl/TruckBacking-v0']", "(2,)"]


def test_gymnasium_imported_through_the_finder_is_gymnasium_as_usual():
    # the wrapped loader hands everything but exec_module to Gymnasium's own (resources, source)
    code = ("import somrl, importlib.resources, inspect, sys\nimport gymnasium\n"
            "print(importlib.resources.files('gymnasium').joinpath('__init__.py').is_file())\n"
            "print('Env' in inspect.getsource(gymnasium))\n"
            "print(sum(type(f).__name__ == '_GymnasiumFinder' for f in sys.meta_path))")
    assert _run(code).splitlines() == ["True", "True", "0"]


def test_the_version_is_the_installed_package_s():
    from importlib.metadata import version

    import somrl
    from somrl.package import version as package_version

    assert somrl.__version__ == package_version() == version("somrl")
