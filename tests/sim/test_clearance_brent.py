"""Issue 21, item 1: the exact clearance on a run whose local minimum falls in a step
where ``g'`` is monotone (Brent's branch).

The layout, gains and dwell times are the issue's (found among 1620 random layouts).
Before the fix ``brentq`` was called with ``rtol=4e-16`` (below scipy's minimum,
``4 eps``) and every route to the exact clearance raised ``ValueError: rtol too small``.
Independent values: the batch engine's own clearance (its numba kernel brackets the
minimum separately, no fallback) and dense sampling of the exact trajectory.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from mapof_hybrid.cli import main
from mapof_hybrid.model import paper
from mapof_hybrid.model.params import DwellTimes, Gains, Scenario
from mapof_hybrid.model.partition import Partition
from mapof_hybrid.sim.batch import simulate_batch
from mapof_hybrid.sim.clearance import trajectory_clearance
from mapof_hybrid.sim.exact import simulate

SC = Scenario(start=(-9.070985783634528, -9.820379643474439),
              target=(30.85950134024172, 11.86267046389151),
              obstacles=[(21.99901358976615, 7.007780089937983),
                         (2.0797308128851597, 1.646164833730884)], name="issue21")
G = Gains(3.180007517961655, 12.857990717596323, 4.7325445865270535, 0.6400458589361658)
DW = DwellTimes(0.13487786618405218, 2.9631409784628957)
KW = {"rules": "theorem", "horizon": 30.0}


@pytest.fixture(scope="module")
def kernel_clearance() -> tuple[float, ...]:
    (r,) = simulate_batch([SC], G, paper.GEOMETRY, DW, **KW)
    assert not r.fallback  # the kernel's own bracketing, not the reference's
    return r.clearance


def _sampled_min(tr, zeta) -> float:  # type: ignore[no-untyped-def]
    best = np.inf
    for s in tr.segments:
        t = np.linspace(s.t0, s.t1, max(2, int((s.t1 - s.t0) / 1e-4)))
        xi, _ = s.state(t)
        best = min(best, float(np.min(np.hypot(*(xi - zeta).T))))
    return best


def test_trajectory_clearance_and_min_distance(kernel_clearance: tuple[float, ...]) -> None:
    tr = simulate(SC, G, paper.GEOMETRY, DW, **KW)
    c = trajectory_clearance(tr)
    assert c.distance == pytest.approx(3.0305, abs=5e-5)  # the figure
    for j, zeta in enumerate(SC.zetas):
        assert c.per_obstacle[j] == pytest.approx(kernel_clearance[j], rel=1e-12, abs=1e-12)
        sampled = _sampled_min(tr, zeta)
        # exact minimum: never above a sample, and a 1e-4 s grid comes within
        # (max speed * 5e-5 s)^2-ish of it
        assert c.per_obstacle[j] <= sampled + 1e-12
        assert sampled - c.per_obstacle[j] < 1e-6
    assert [d for d, _ in tr.min_distance] == list(c.per_obstacle)


def test_batch_fallback(kernel_clearance: tuple[float, ...]) -> None:
    # a Partition as reading hands the run to the reference simulator + exact clearance
    (r,) = simulate_batch([SC], G, paper.GEOMETRY, DW, reading=Partition.preset("corrected"), **KW)
    assert r.fallback
    assert r.clearance == pytest.approx(kernel_clearance, rel=1e-12)


def test_cli_simulate_scenario_file(tmp_path, capsys) -> None:  # type: ignore[no-untyped-def]
    f = tmp_path / "sc.json"
    f.write_text(json.dumps({"start": list(SC.start), "target": list(SC.target),
                             "obstacles": [list(z) for z in SC.obstacles]}))
    argv = ["simulate", "--scenario", str(f), "--rules", "theorem", "--horizon", "30",
            "--k-eta", repr(G.k_eta), "--k-zeta", repr(G.k_zeta), "--k-d", repr(G.k_d),
            "--k-g", repr(G.k_g)]
    assert main(argv) == 0
    out = capsys.readouterr().out
    (line,) = [x for x in out.splitlines() if "min distance" in x]
    # the CLI runs Section V's dwell times; its own batch value is the reference here
    (r,) = simulate_batch([SC], G, paper.GEOMETRY, paper.DWELL, **KW)
    assert f"min distance [{r.clearance[0]:.3f}, {r.clearance[1]:.3f}]" in line
