"""The import contract: somrl's layers import one another without a cycle, and without the edges the design forbids.

Every import statement in the package's source is read with ``ast``: at module level and inside
functions (lazy imports count: they run), ``import x`` and ``from x import y`` (relative ones
resolved), ``from somrl.a import b`` counted as an import of the module ``somrl.a.b`` when that is a
module, and of the module a package re-exports ``b`` from when it does (``from somrl.runner import
run_many`` is an import of ``somrl.runner.engines``). A *layer* is a module or subpackage directly
under ``somrl`` (``somrl.runner.batch`` is in layer ``runner``). The root package (``somrl/__init__.py``,
``somrl/__main__.py``) re-exports lazily and registers the environment: it is no layer, its own imports
are no edges, and importing it (``import somrl``, ``from somrl import __version__``) is no edge either,
which :func:`test_the_layers_take_from_the_root_only_what_it_defines` keeps honest. Dynamic imports
(``importlib.import_module`` of a name in a table, as :mod:`somrl.peers` does) are not imports here.

The layers run from the foundation (``thesis``, ``fields``, ``files``, ``arithmetic``, ``lattice``,
``views``, ``stats``, ``seeds``, ``codes``) through the plant and the learner (``rig``, ``tasks``, ``env``,
``partition``, ``response``, ``learner``), the peers and the store, the runner, to what reads results
(``report``, ``plots``, ``calibrate``, ``export``) and the command (``cli``). A failure names the
cycle or the edge, and the file and line of each import that makes it.
"""

from __future__ import annotations

import ast
import importlib
import importlib.util
import itertools
from collections import defaultdict
from pathlib import Path

import pytest

import somrl

PACKAGE_DIR = Path(somrl.__path__[0])

LAYERS = ("thesis", "fields", "files", "arithmetic", "lattice", "views", "stats", "seeds", "rig", "tasks", "env",
          "partition", "response", "learner", "peers", "store", "runner", "report", "plots", "calibrate", "export",
          "cli")
"""The layers the contract names (others may join them: every module or subpackage under somrl is one)."""

FORBIDDEN = [
    ("learner", "runner", "the configuration is plain data; the runner runs it (somrl.method.Method)"),
    ("runner", "report", "results are data; the report writes them"),
    ("runner", "plots", "results are data; the plots draw them"),
    ("peers", "runner", "the peers and the runner share the seeding of somrl.seeds, not each other's modules"),
]


# ---- the checker (it takes any package folder, so that it can be tested on a synthetic one)

def module_files(package_dir: Path, package: str) -> dict[str, tuple[Path, bool]]:
    """``{module name: (file, is a package)}`` of every module under ``package_dir``."""
    out = {}
    for path in sorted(package_dir.rglob("*.py")):
        if "__pycache__" in path.parts:
            continue
        parts = [package, *path.relative_to(package_dir).with_suffix("").parts]
        is_package = parts[-1] == "__init__"
        if is_package:
            parts = parts[:-1]
        out[".".join(parts)] = (path, is_package)
    return out


def _imports(tree: ast.AST, module: str, is_package: bool):
    """``(line, imported module, names)`` of every import in ``tree`` (``names``: those of a ``from``)."""
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield node.lineno, alias.name, ()
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = module.split(".") if is_package else module.split(".")[:-1]
                base = base[:len(base) - (node.level - 1)]
                source = ".".join(base + ([node.module] if node.module else []))
            else:
                source = node.module
            yield node.lineno, source, tuple(alias.name for alias in node.names)


def _reexports(modules: dict[str, tuple[Path, bool]]) -> dict[str, dict[str, str]]:
    """``{package: {name: module}}``: the names each package's ``__init__`` imports at module level
    from a module of the package tree (``from somrl.runner.engines import run_many``)."""
    out: dict[str, dict[str, str]] = {}
    for name, (path, is_package) in modules.items():
        if not is_package:
            continue
        tree = ast.parse(path.read_text(), str(path))
        names = {}
        for node in tree.body:
            if isinstance(node, ast.ImportFrom):
                for _, source, _ in _imports(node, name, True):
                    if source in modules:
                        names.update({alias.asname or alias.name: source for alias in node.names})
        out[name] = names
    return out


def import_edges(package_dir: Path, package: str):
    """``(edges, unresolved)``: ``edges[(a, b)]`` lists ``(file, line)`` of each import of module ``b``
    in module ``a``; ``unresolved`` the imports of the package's names that name no module."""
    modules = module_files(package_dir, package)
    reexports = _reexports(modules)
    edges: dict[tuple[str, str], list[tuple[str, int]]] = defaultdict(list)
    unresolved = []

    def target(source: str, name: str | None, seen=()) -> list[str]:
        """The modules an import of ``name`` from ``source`` (or of ``source`` itself) loads."""
        if name is None:
            return [source]
        if f"{source}.{name}" in modules:
            return [source, f"{source}.{name}"]
        via = reexports.get(source, {}).get(name)
        if via is not None and via not in seen:
            return [source, *target(via, name if f"{via}.{name}" in modules else None, (*seen, source))]
        return [source]

    for module, (path, is_package) in modules.items():
        tree = ast.parse(path.read_text(), str(path))
        where = str(path.relative_to(package_dir.parent))
        for line, source, names in _imports(tree, module, is_package):
            if source is None or not (source == package or source.startswith(package + ".")):
                continue
            if source not in modules:
                unresolved.append(f"{where}:{line}: {source}")
                continue
            for name in names or (None,):
                for b in target(source, name):
                    if b != module and (where, line) not in edges[(module, b)]:
                        edges[(module, b)].append((where, line))
    return edges, unresolved


def layer_of(module: str) -> str | None:
    """The layer of a module: the name directly under the root package (``None``: the root itself)."""
    parts = module.split(".")
    if len(parts) == 1 or parts[1] in ("__init__", "__main__"):
        return None
    return parts[1]


def layer_graph(edges) -> dict[str, dict[str, list[str]]]:
    """``graph[a][b]``: the imports (``file:line imports module``) by which layer ``a`` imports layer ``b``."""
    graph: dict[str, dict[str, list[str]]] = defaultdict(lambda: defaultdict(list))
    for (a, b), where in sorted(edges.items()):
        la, lb = layer_of(a), layer_of(b)
        if la is None or lb is None or la == lb:
            continue
        graph[la][lb] += [f"{file}:{line} imports {b}" for file, line in where]
    return graph


def find_cycle(graph) -> list[str] | None:
    """A cycle of ``graph`` (``{node: iterable of nodes}``) as its path ``[a, b, ..., a]``, or ``None``."""
    state: dict[str, int] = {}  # 1: on the current path, 2: done
    path: list[str] = []

    def visit(node) -> list[str] | None:
        state[node] = 1
        path.append(node)
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == 1:
                return path[path.index(nxt):] + [nxt]
            if nxt not in state:
                found = visit(nxt)
                if found:
                    return found
        path.pop()
        state[node] = 2
        return None

    for node in sorted(graph):
        if node not in state:
            found = visit(node)
            if found:
                return found
    return None


def _describe(graph, cycle: list[str]) -> str:
    lines = [" -> ".join(cycle)]
    for a, b in itertools.pairwise(cycle):
        lines.append(f"  {a} -> {b}: " + "; ".join(graph[a][b][:3]))
    return "\n".join(lines)


EDGES, UNRESOLVED = import_edges(PACKAGE_DIR, "somrl")
GRAPH = layer_graph(EDGES)


# ---- the contract

def test_the_checker_reads_the_whole_package():
    found = {layer_of(m) for m in module_files(PACKAGE_DIR, "somrl")} - {None}
    assert set(LAYERS) <= found, f"layers not found under {PACKAGE_DIR}: {sorted(set(LAYERS) - found)}"
    assert len(EDGES) > 100 and {"runner", "learner", "tasks"} <= set(GRAPH)
    # a function-level import is read, and `from pkg import module` resolves to the module
    assert ("somrl.runner.grid", "somrl.runner.engines") in EDGES  # inside compute_batches
    assert ("somrl.tasks", "somrl.tasks.kernels") in EDGES  # from somrl.tasks import kernels


def test_every_import_of_somrl_names_a_module():
    assert not UNRESOLVED, "imports of modules that do not exist:\n" + "\n".join(UNRESOLVED)


def test_the_layer_graph_has_no_cycle():
    cycle = find_cycle(GRAPH)
    assert cycle is None, "the layers import each other in a cycle:\n" + _describe(GRAPH, cycle)


@pytest.mark.parametrize("a, b, why", FORBIDDEN, ids=[f"{a}-not-{b}" for a, b, _ in FORBIDDEN])
def test_a_forbidden_edge_is_absent(a, b, why):
    where = GRAPH.get(a, {}).get(b)
    assert not where, f"{a} imports {b} ({why}):\n  " + "\n  ".join(where)


def test_the_batch_runner_and_the_engines_import_one_way():
    """run_batch is a call of the engines' one path (LocalEngine), so the engines must not need it."""
    batch, engines = "somrl.runner.batch", "somrl.runner.engines"
    down, up = EDGES.get((engines, batch)), EDGES.get((batch, engines))
    assert not (down and up), (f"{batch} and {engines} import each other: {batch} -> {engines} at "
                               f"{up}; {engines} -> {batch} at {down}")
    assert not down, f"{engines} imports {batch} (run_batch runs on the engines, not the other way): {down}"
    assert up, f"{batch} no longer runs on {engines}"


def test_the_layers_take_from_the_root_only_what_it_defines():
    # the root re-exports a few names of the learner and the runner lazily (``somrl.Agent``): taken
    # from the root inside the package they would be edges this test cannot see
    def assigned(nodes):  # the names the root's module-level code binds (not inside a function)
        for node in nodes:
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
                continue
            if isinstance(node, (ast.Assign, ast.AnnAssign)):
                for target in node.targets if isinstance(node, ast.Assign) else [node.target]:
                    if isinstance(target, ast.Name):
                        yield target.id
            yield from assigned(ast.iter_child_nodes(node))

    defined = set(assigned(ast.parse((PACKAGE_DIR / "__init__.py").read_text()).body))
    bad = []
    for module, (path, is_package) in module_files(PACKAGE_DIR, "somrl").items():
        if layer_of(module) is None:
            continue
        for line, source, names in _imports(ast.parse(path.read_text()), module, is_package):
            for name in names if source == "somrl" else ():
                if name not in defined and importlib.util.find_spec(f"somrl.{name}") is None:
                    bad.append(f"{path.relative_to(PACKAGE_DIR.parent)}:{line}: from somrl import {name}")
    assert not bad, "imports of the root's lazy re-exports (import them from their layer):\n" + "\n".join(bad)


def test_the_seeding_contract_is_in_one_place():
    import somrl.runner
    import somrl.seeds

    assert importlib.util.find_spec("somrl.runner.seeds") is None  # no second copy under the runner
    assert somrl.runner.run_seeds is somrl.seeds.run_seeds and somrl.runner.generators is somrl.seeds.generators


# ---- the checker itself: it finds a cycle where there is one (so the contract cannot pass vacuously)

def test_find_cycle_on_tiny_graphs():
    assert find_cycle({"a": ["b"], "b": ["c"], "c": []}) is None
    assert find_cycle({}) is None
    assert find_cycle({"a": ["b"], "b": ["c"], "c": ["a"]}) == ["a", "b", "c", "a"]
    assert find_cycle({"x": ["a"], "a": ["b"], "b": ["a"]}) == ["a", "b", "a"]
    assert find_cycle({"a": ["a"]}) == ["a", "a"]


def test_the_checker_finds_a_cycle_in_a_synthetic_package(tmp_path):
    pkg = tmp_path / "toy"
    for rel, text in {
        "__init__.py": "",
        "low.py": "import os\n\n\ndef f():\n    from toy.high import sub  # a lazy import, of a submodule\n",
        "high/__init__.py": "from toy.high.sub import g\n",
        "high/sub.py": "from .. import mid\n\n\ndef g():\n    pass\n",  # relative: toy.mid
        "mid.py": "from toy.high import g  # re-exported by toy.high from toy.high.sub\nimport toy.nothing\n",
    }.items():
        (pkg / rel).parent.mkdir(parents=True, exist_ok=True)
        (pkg / rel).write_text(text)
    edges, unresolved = import_edges(pkg, "toy")
    assert ("toy.low", "toy.high.sub") in edges and ("toy.low", "toy.high") in edges
    assert ("toy.high.sub", "toy.mid") in edges and ("toy.mid", "toy.high.sub") in edges
    assert unresolved == ["toy/mid.py:2: toy.nothing"]
    graph = layer_graph(edges)
    assert set(graph["low"]) == {"high"} and set(graph["high"]) == {"mid"} and set(graph["mid"]) == {"high"}
    cycle = find_cycle(graph)
    assert cycle == ["high", "mid", "high"]
    assert "toy/high/sub.py:1 imports toy.mid" in _describe(graph, cycle)
    # without the edge back, no cycle
    (pkg / "mid.py").write_text("import os\n")
    assert find_cycle(layer_graph(import_edges(pkg, "toy")[0])) is None


def test_no_module_imports_itself_through_others():
    # module by module, imports inside functions counted; a package's __init__ that only hands names on is
    # not a module of its own here (an import of a package's name goes to the module it comes from)
    graph: dict[str, set[str]] = defaultdict(set)
    for (a, b) in EDGES:
        if b.count(".") and not _is_face(b):
            graph[a].add(b)
    cycle = find_cycle(graph)
    assert cycle is None, " -> ".join(cycle or [])


def _is_face(module: str) -> bool:
    _, is_package = module_files(PACKAGE_DIR, "somrl")[module]
    return is_package
