"""Structure checks from STYLE.md: layers point one way, light top-level import, size.

The package is layered (docs/architecture.md)::

    errors -> model -> engines {bounds, certify, sim, baselines, runtime}
           -> studies {claims, validate, safety, studies} -> report -> cli

A module may import from its own subpackage and from any lower layer. An import
between two subpackages of the same layer must be listed in :data:`SAME_LAYER`.
"""

import ast
import subprocess
import sys
from pathlib import Path

import pytest

PKG = Path(__file__).resolve().parents[1] / "mapof_hybrid"

#: Layer of each top-level module or subpackage of mapof_hybrid.
LAYER = {
    "errors": 0,
    "model": 1,
    "bounds": 2,
    "certify": 2,
    "sim": 2,
    "reach": 2,
    "spec": 2,
    "baselines": 2,
    "runtime": 2,
    "claims": 3,
    "validate": 3,
    "safety": 3,
    "studies": 3,
    "report": 4,
    "cli": 5,
    "__main__": 6,
}

#: Allowed imports between two subpackages of one layer (importer, imported).
SAME_LAYER = {
    ("certify", "bounds"),  # certificates start from the closed-form bounds
    ("reach", "sim"),  # set propagation reuses the closed-form flows and boundaries
    ("baselines", "sim"),  # baselines reuse the result types and scenarios of sim
    ("spec", "sim"),  # STL robustness reads the exact runs' closed-form arcs
    ("safety", "validate"),  # the mode-4 passage checks of a run
    ("studies", "claims"),  # studies orchestrate the other studies
    ("studies", "validate"),
    ("studies", "safety"),
    ("claims", "safety"),  # the collision_avoidance claim's verdict comes from the falsifier
}


def _owner(path: Path) -> str:
    rel = path.relative_to(PKG).parts
    return rel[0][:-3] if len(rel) == 1 else rel[0]


def _internal_imports(path: Path) -> set[str]:
    """Top-level modules / subpackages of mapof_hybrid that ``path`` imports."""
    rel = path.relative_to(PKG).parts
    depth = len(rel) - 1  # 0 for mapof_hybrid/x.py, 1 for mapof_hybrid/sub/x.py
    tree = ast.parse(path.read_text())
    out: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            if node.level == 0:
                if node.module and node.module.startswith("mapof_hybrid."):
                    out.add(node.module.split(".")[1])
                continue
            if node.level <= depth:  # inside its own subpackage
                continue
            if node.module:
                out.add(node.module.split(".")[0])
            else:
                out.update(a.name for a in node.names)
        elif isinstance(node, ast.Import):
            for a in node.names:
                if a.name.startswith("mapof_hybrid."):
                    out.add(a.name.split(".")[1])
    return out - {_owner(path), "__version__"}


def modules():
    return sorted(p for p in PKG.rglob("*.py"))


def test_every_part_has_a_layer():
    parts = {_owner(p) for p in modules()} - {"__init__"}
    missing = sorted(parts - set(LAYER))
    assert not missing, f"add these to LAYER in {__file__}: {missing}"


def test_same_layer_table_is_acyclic_and_within_a_layer():
    for a, b in SAME_LAYER:
        assert LAYER[a] == LAYER[b], (a, b)
    graph = {a: {b for x, b in SAME_LAYER if x == a} for a, _ in SAME_LAYER}

    def reach(a, seen):
        for b in graph.get(a, ()):
            assert b not in seen, f"cycle through {a} -> {b}"
            reach(b, seen | {b})

    for a in graph:
        reach(a, {a})


@pytest.mark.parametrize("path", modules(), ids=lambda p: str(p.relative_to(PKG)))
def test_dependencies_point_one_way(path):
    me = _owner(path)
    if me == "__init__":
        return  # the curated top-level API may re-export from any layer
    for dep in _internal_imports(path):
        assert dep in LAYER, f"{path} imports unknown part {dep}"
        ok = LAYER[dep] < LAYER[me] or (me, dep) in SAME_LAYER
        assert ok, (
            f"{path.relative_to(PKG)} imports {dep} (layer {LAYER[dep]}) from layer "
            f"{LAYER[me]}: points backwards or sideways; see SAME_LAYER in {__file__}"
        )


def test_symbolic_needs_only_params():
    path = PKG / "model" / "symbolic.py"
    tree = ast.parse(path.read_text())
    inner = {n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom) and n.level}
    assert inner <= {"params", "errors"}, inner


@pytest.mark.parametrize("path", modules(), ids=lambda p: str(p.relative_to(PKG)))
def test_module_size(path):
    assert len(path.read_text().splitlines()) < 800, "split the module by idea"


def test_each_subpackage_says_its_role():
    for init in PKG.glob("*/__init__.py"):
        doc = ast.get_docstring(ast.parse(init.read_text()))
        assert doc and len(doc.split()) >= 15, f"{init} needs a paragraph on its role"


def test_no_star_imports():
    for path in modules():
        tree = ast.parse(path.read_text())
        stars = [n for n in ast.walk(tree)
                 if isinstance(n, ast.ImportFrom) and any(a.name == "*" for a in n.names)]
        assert not stars, f"{path} uses a star import"


def test_import_is_light():
    code = (
        "import sys, mapof_hybrid; "
        "heavy = [m for m in ('sympy', 'cvxpy', 'matplotlib', 'control', 'dask', 'numba', "
        "'flint', 'cma', 'tqdm') if m in sys.modules]; "
        "print(heavy); sys.exit(1 if heavy else 0)"
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr


def test_print_only_in_cli():
    for path in modules():
        if _owner(path) in ("cli", "__main__"):
            continue
        tree = ast.parse(path.read_text())
        calls = [
            n for n in ast.walk(tree)
            if isinstance(n, ast.Call) and isinstance(n.func, ast.Name) and n.func.id == "print"
        ]
        assert not calls, f"{path} prints; only the cli package may"


# ------------------------------------------------------------------ file import graph
#
# The rule. Every ``import`` / ``from ... import`` statement of a module, wherever it
# stands (top level, inside a function, under ``if TYPE_CHECKING:``), is an edge from
# its file to the file(s) it names, relative imports resolved against the importer's
# package:
#
# * ``from .x import y`` is an edge to ``x`` (its ``__init__.py`` if ``x`` is a
#   package), or to ``x/y.py`` when ``y`` is a submodule; ``from . import y`` likewise
#   (to ``y.py``, or to the package's ``__init__.py`` for a name defined there);
# * ``import a.b.c`` is an edge to ``a/b/c.py`` (or ``a/b/c/__init__.py``);
# * the parent packages that Python initialises on the way (``a/__init__.py`` and
#   ``a/b/__init__.py`` for ``a.b.c``) are not edges: so a package ``__init__`` that
#   re-exports its children has edges to them and none back, while a child that takes a
#   *name* from its own package's ``__init__`` makes a cycle and is reported;
# * ``importlib.import_module`` (the claim plugins, the CLI command modules) loads by
#   name at run time and is no edge.
#
# The files of the package must form a directed acyclic graph under these edges.


def _module_files(root: Path) -> dict[str, Path]:
    """Dotted module name -> file, for every .py under the package directory ``root``."""
    out = {}
    for p in sorted(root.rglob("*.py")):
        parts = (root.name, *p.relative_to(root).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = p
    return out


def import_graph(root: Path) -> dict[str, dict[str, list[int]]]:
    """Edges ``importer -> imported -> [line numbers]`` between the modules under ``root``.

    Raises AssertionError for an import inside the package that names no file of it.
    """
    files = _module_files(root)
    graph: dict[str, dict[str, list[int]]] = {m: {} for m in files}
    for me, path in files.items():
        pkg = me if path.name == "__init__.py" else me.rpartition(".")[0]
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            targets: list[str] = []
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                if node.level:
                    base = pkg.split(".")
                    base = base[: len(base) - (node.level - 1)]
                    mod = ".".join(base + ([node.module] if node.module else []))
                else:
                    mod = node.module or ""
                subs = [f"{mod}.{a.name}" for a in node.names]
                targets = [s if s in files else mod for s in subs]
            for t in targets:
                if t.split(".")[0] != root.name:
                    continue  # outside the package
                assert t in files, f"{path}:{node.lineno} imports {t}, no file of {root}"
                lines = graph[me].setdefault(t, []) if t != me else []
                if node.lineno not in lines:
                    lines.append(node.lineno)
    return graph


def import_cycles(graph: dict[str, dict[str, list[int]]]) -> list[list[str]]:
    """One cycle (``[a, b, ..., a]``) through each strongly connected component of size > 1.

    Tarjan's algorithm, then a shortest path back to the start inside the component.
    """
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    comps: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                comps.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    cycles = []
    for comp in comps:
        start, inside = comp[0], set(comp)
        prev: dict[str, str] = {}
        frontier, seen = [start], {start}
        while frontier and start not in prev:  # breadth first, back to start
            nxt = []
            for v in frontier:
                for w in sorted(graph[v]):
                    if w in inside and w == start and start not in prev:
                        prev[start] = v
                    elif w in inside and w not in seen:
                        seen.add(w)
                        prev[w] = v
                        nxt.append(w)
            frontier = nxt
        path, v = [start], prev[start]
        while v != start:
            path.append(v)
            v = prev[v]
        cycles.append([start, *reversed(path[1:]), start])
    return sorted(cycles)


def _describe(cycle: list[str], graph: dict[str, dict[str, list[int]]]) -> str:
    return " -> ".join(cycle) + ": " + "; ".join(
        f"{a} imports {b} (line {', '.join(map(str, sorted(graph[a][b])))})"
        for a, b in zip(cycle[:-1], cycle[1:], strict=True))


def test_no_import_cycle_between_files():
    graph = import_graph(PKG)
    cycles = import_cycles(graph)
    assert not cycles, "import cycles between files (docs/architecture.md):\n" + "\n".join(
        _describe(c, graph) for c in cycles)


def test_import_graph_rule_on_a_made_up_package(tmp_path):
    # the rule above, on a package whose edges are known by construction
    root = tmp_path / "pkg"
    (root / "sub").mkdir(parents=True)
    files = {
        "__init__.py": "from .a import f\nfrom .sub import g\n",  # re-exports: no cycle
        "a.py": "import os\nfrom . import b\n",  # `from . import b`: an edge to b.py
        "b.py": "def h():\n    from .sub.c import k\n",  # function level, one down
        "sub/__init__.py": "from .c import g, k\n",
        "sub/c.py": (
            "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from ..a import f\n"
            "def g(): pass\ndef k(): pass\n"
        ),
        "d.py": "from . import f\n",  # a name of pkg/__init__.py: an edge to it
        "e.py": "import pkg.sub.c\nfrom pkg.sub import c\n",
    }
    for name, text in files.items():
        (root / name).write_text(text)
    graph = import_graph(root)
    assert {m: sorted(t) for m, t in graph.items()} == {
        "pkg": ["pkg.a", "pkg.sub"],
        "pkg.a": ["pkg.b"],
        "pkg.b": ["pkg.sub.c"],
        "pkg.sub": ["pkg.sub.c"],
        "pkg.sub.c": ["pkg.a"],
        "pkg.d": ["pkg"],
        "pkg.e": ["pkg.sub.c"],
    }
    assert import_cycles(graph) == [["pkg.a", "pkg.b", "pkg.sub.c", "pkg.a"]]
    assert "pkg.b imports pkg.sub.c (line 2)" in _describe(import_cycles(graph)[0], graph)
    # a child taking a name from its own package's __init__ closes a cycle through it
    (root / "sub" / "c.py").write_text("from . import g\ndef k(): pass\n")
    (root / "sub" / "__init__.py").write_text("from .c import k\ng = 1\n")
    assert import_cycles(import_graph(root)) == [["pkg.sub", "pkg.sub.c", "pkg.sub"]]
