"""Structure checks from STYLE.md: import direction, light top-level import, size."""

import ast
import subprocess
import sys
from pathlib import Path

import pytest

PKG = Path(__file__).resolve().parents[1] / "mapof_hybrid"

#: errors -> params -> geometry -> forces -> supervisor -> modes ->
#: {expbounds, dwell, lmi, simulate} -> claims -> {plotting, cli}; symbolic needs only params.
LEVEL = {
    "errors": 0,
    "markdown": 0,
    "params": 1,
    "paper": 2,
    "symbolic": 2,
    "geometry": 3,
    "forces": 4,
    "supervisor": 5,
    "modes": 6,
    "expbounds": 7,
    "lmi_verify": 8,
    "switching_graph": 7,
    "flow": 7,
    "dwell": 8,
    "trajectory": 8,
    "lmi": 9,
    "lmi_affine": 9,
    "simulate": 9,
    "scenarios": 10,
    "compare": 10,
    "sweep": 11,
    "claims": 11,
    "scenario_claims": 12,
    "validate": 13,
    "validate_campaign": 14,
    "plotting": 15,
    "report_scenarios": 16,
    "report": 17,
    "cli": 18,
    "__main__": 19,
}


def _internal_imports(path: Path) -> set[str]:
    tree = ast.parse(path.read_text())
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            if node.level == 1 and node.module:
                out.add(node.module.split(".")[0])
            elif node.level == 1:
                out.update(a.name for a in node.names)
            elif node.module and node.module.startswith("mapof_hybrid."):
                out.add(node.module.split(".")[1])
        elif isinstance(node, ast.Import):
            for a in node.names:
                if a.name.startswith("mapof_hybrid."):
                    out.add(a.name.split(".")[1])
    return out


def modules():
    return sorted(p for p in PKG.glob("*.py") if p.stem != "__init__")


def test_every_module_has_a_level():
    missing = [p.stem for p in modules() if p.stem not in LEVEL]
    assert not missing, f"add these modules to LEVEL in {__file__}: {missing}"


@pytest.mark.parametrize("path", modules(), ids=lambda p: p.stem)
def test_dependencies_point_one_way(path):
    if path.stem not in LEVEL:
        pytest.skip("unknown module (reported by test_every_module_has_a_level)")
    me = LEVEL[path.stem]
    for dep in _internal_imports(path):
        if dep == "__version__" or dep not in LEVEL:
            continue
        assert LEVEL[dep] < me, f"{path.stem} imports {dep}, which points backwards"
    if path.stem == "symbolic":
        assert _internal_imports(path) <= {"params", "errors"}


@pytest.mark.parametrize("path", modules(), ids=lambda p: p.stem)
def test_module_size(path):
    assert len(path.read_text().splitlines()) < 800, "split the module by idea"


def test_import_is_light():
    code = (
        "import sys, mapof_hybrid; "
        "heavy = [m for m in ('sympy', 'cvxpy', 'matplotlib', 'control') if m in sys.modules]; "
        "print(heavy); sys.exit(1 if heavy else 0)"
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr


def test_print_only_in_cli():
    for path in modules():
        if path.stem in ("cli", "__main__"):
            continue
        tree = ast.parse(path.read_text())
        calls = [
            n for n in ast.walk(tree)
            if isinstance(n, ast.Call) and isinstance(n.func, ast.Name) and n.func.id == "print"
        ]
        assert not calls, f"{path.stem} prints; only cli.py may"
