"""Imports sit at the top of a module; an import inside a function must have one of the allowed reasons.

The allowed reasons (:func:`reason`), each checked from the package's own import graph:

* ``heavy``: the import is of a heavy or optional library (:data:`HEAVY`: numba, NumPy, SciPy,
  matplotlib, Gymnasium, stable-baselines3 and torch, Dask, Optuna, rich's displays), loaded only by
  the code that needs it;
* ``keeps light``: the imported somrl module loads such a library when it is imported, and the
  importing module does not, so importing it at the top would load that library with the module
  (the numba-free layers -- report, store, stats, thesis, the task definitions, the configuration --
  and the CLI, whose ``--help`` loads nothing heavy);
* ``command``: in the CLI, the library module one command runs, which the CLI's top does not load, so
  that ``somrl --help`` and the other commands do not load it (the calibration, the tuning, the C
  export, the figures: measured, at the top they made ``somrl --help`` 14 % slower);
* ``cycle``: the imported module imports the importing one at its top, so the import cannot be there;
* ``platform``: a module not on every platform (``fcntl``).

Any other import inside a function fails the test, naming its file and line. Run this file as a script
(``python tests/test_lazy_imports.py``) for the count of each reason and the full list.
"""

from __future__ import annotations

import ast
import sys
from collections import Counter
from functools import cache
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src" / "somrl"

HEAVY = ("numba", "numpy", "scipy", "matplotlib", "gymnasium", "stable_baselines3", "torch", "distributed", "dask",
         "optuna", "rich", "importlib.metadata")
"""The libraries a module may import inside a function, and whose loading a lazy import of a somrl module
may avoid (``importlib.metadata``: the installed version, looked up when asked, as ``somrl --version``)."""

PLATFORM = ("fcntl",)
"""Modules not on every platform (the journals' file locks: POSIX only)."""


def _modules() -> dict[str, tuple[Path, bool]]:
    out = {}
    for path in sorted(SRC.rglob("*.py")):
        if "__pycache__" in path.parts:
            continue
        parts = ["somrl", *path.relative_to(SRC).with_suffix("").parts]
        is_package = parts[-1] == "__init__"
        out[".".join(parts[:-1] if is_package else parts)] = (path, is_package)
    return out


MODULES = _modules()


def _targets(node: ast.Import | ast.ImportFrom, module: str, is_package: bool) -> list[str]:
    if isinstance(node, ast.Import):
        return [a.name for a in node.names]
    if node.level:
        base = module.split(".") if is_package else module.split(".")[:-1]
        base = base[:len(base) - (node.level - 1)]
        source = ".".join(base + ([node.module] if node.module else []))
    else:
        source = node.module or ""
    out = []
    for a in node.names:
        if f"{source}.{a.name}" in MODULES:
            out.append(f"{source}.{a.name}")
        elif a.name in _lazy_names(source):  # a package's name its __getattr__ imports on first use
            out += [source, *_lazy_names(source)[a.name]]
        else:
            out.append(source)
    return out


@cache
def _lazy_names(package: str) -> dict[str, tuple[str, ...]]:
    """``{name: modules}`` of the names a module gives through a module-level ``__getattr__`` and does
    not bind at its top (``from somrl.learner import Agent`` loads the agent, and numba)."""
    if package not in MODULES:
        return {}
    path, is_package = MODULES[package]
    tree = ast.parse(path.read_text(), str(path))
    getattr_fn = next((n for n in tree.body if isinstance(n, ast.FunctionDef) and n.name == "__getattr__"), None)
    if getattr_fn is None:
        return {}
    bound = set()
    for node in tree.body:
        if isinstance(node, (ast.Import, ast.ImportFrom)):
            bound |= {a.asname or a.name for a in node.names}
        elif isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            bound.add(node.name)
        elif isinstance(node, ast.Assign):
            bound |= {t.id for t in node.targets if isinstance(t, ast.Name)}
    loaded = tuple(t for n in ast.walk(getattr_fn) if isinstance(n, (ast.Import, ast.ImportFrom))
                   for t in _targets(n, package, is_package))
    names = {c.value for n in ast.walk(getattr_fn) for c in ast.walk(n)
             if isinstance(c, ast.Constant) and isinstance(c.value, str)}
    names |= {e.value for n in ast.walk(tree) if isinstance(n, ast.Assign)
              for t in n.targets if isinstance(t, ast.Name) and t.id.startswith("_")
              for e in ast.walk(n.value) if isinstance(e, ast.Constant) and isinstance(e.value, str)}
    return {name: loaded for name in names - bound if name.isidentifier()}


@cache
def imports_of(module: str):
    """``(top, lazy)``: the modules ``module`` imports at its top (not under ``if TYPE_CHECKING``), each
    with its line, and those of each import statement inside a function, with the statement's line."""
    path, is_package = MODULES[module]
    top: list[tuple[str, int]] = []
    lazy: list[tuple[tuple[str, ...], int]] = []

    def walk(node: ast.AST, in_function: bool) -> None:
        for child in ast.iter_child_nodes(node):
            if isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda)):
                walk(child, True)
            elif isinstance(child, ast.If) and "TYPE_CHECKING" in ast.unparse(child.test):
                continue  # annotations only
            elif isinstance(child, (ast.Import, ast.ImportFrom)):
                targets = _targets(child, module, is_package)
                if in_function:
                    lazy.append((tuple(targets), child.lineno))
                else:
                    top.extend((target, child.lineno) for target in targets)
            else:
                walk(child, in_function)

    walk(ast.parse(path.read_text(), str(path)), False)
    return tuple(top), tuple(lazy)


def _prefixes(name: str) -> list[str]:
    parts = name.split(".")
    return [".".join(parts[:i]) for i in range(1, len(parts) + 1)]


def loads(module: str) -> frozenset[str]:
    """Every module an ``import module`` loads, by the package's top-level imports (its packages'
    ``__init__`` included): the somrl modules and the outside ones as named."""
    seen: set[str] = set()
    todo = [p for p in _prefixes(module)]
    while todo:
        m = todo.pop()
        if m in seen:
            continue
        seen.add(m)
        if m in MODULES:
            for target, _ in imports_of(m)[0]:
                todo += [p for p in _prefixes(target) if p not in seen]
    return frozenset(seen)


def _heavy(names) -> set[str]:
    return {h for h in HEAVY if any(n == h or n.startswith(h + ".") for n in names)}


def reason(module: str, target: str) -> str | None:
    """Why ``module`` may import ``target`` inside a function (see the module docstring), or None."""
    if _heavy([target]):
        return "heavy"
    if target.split(".")[0] in PLATFORM:
        return "platform"
    if target.split(".")[0] != "somrl" or target not in MODULES:
        return None
    own, theirs = loads(module), loads(target)
    if _heavy(theirs) - _heavy(own):
        return "keeps light"
    if module.startswith("somrl.cli.") and not target.startswith("somrl.cli") and target not in loads("somrl.cli"):
        return "command"
    if module in theirs:
        return "cycle"
    return None


def lazy_imports() -> list[tuple[str, int, str, str | None]]:
    """``(module, line, target, reason)`` of every import statement inside a function: the module it
    imports and the reason of the first of the modules it loads that has one."""
    out = []
    for module in MODULES:
        for targets, line in imports_of(module)[1]:
            why = next((r for r in (reason(module, t) for t in targets) if r), None)
            out.append((module, line, targets[-1], why))
    return out


def test_every_lazy_import_has_an_allowed_reason():
    bad = [f"{MODULES[m][0].relative_to(SRC.parent)}:{line} imports {t} inside a function; move it to the top"
           for m, line, t, why in lazy_imports() if why is None]
    assert not bad, "\n".join(bad)


def test_the_reasons_are_read_from_the_graph():
    # the CLI keeps numba out (somrl --help), the tasks' kernels load it, the report never needs it
    assert "numba" not in loads("somrl.cli") and "numba" in loads("somrl.tasks.kernels")
    assert reason("somrl.tasks", "somrl.tasks.kernels") == "keeps light"
    assert reason("somrl.cli.learn", "time") is None  # the standard library goes at the top
    assert reason("somrl.plots.curves", "matplotlib.pyplot") == "heavy"
    assert reason("somrl.calibrate.journal", "fcntl") == "platform"
    assert reason("somrl.cli.tune", "somrl.calibrate.tuning") == "command"  # loaded by `somrl tune` alone
    assert reason("somrl.cli.learn", "somrl.thesis") is None  # the CLI's top loads it anyway
    # a package's lazy name is what its __getattr__ imports (somrl.learner's Agent: the compiled agent)
    assert "somrl.learner.agent" in _lazy_names("somrl.learner")["Agent"] and "numba" in loads("somrl.learner.agent")


if __name__ == "__main__":
    found = lazy_imports()
    print(Counter(why or "not allowed" for *_, why in found))
    if "-v" in sys.argv:
        for m, line, t, why in found:
            print(f"{m}:{line} {t} [{why or 'NOT ALLOWED'}]")
