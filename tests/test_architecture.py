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
