"""reach.branch.straddle_score: a box straddling a zone boundary is halved across it.

Independent reference: geometry. A circle's distance function moves along the radius
and not along the tangent, a line's offset along its normal; so a set whose positions
straddle a circle at a point where the radius is the x axis is best halved in x, one
straddling a line of normal (0, 1) in y, whatever the cuts that re-parameterise the
starts (``Starts.M``).
"""

import numpy as np
import pytest

from mapof_hybrid.model import paper
from mapof_hybrid.model.geometry import Reading
from mapof_hybrid.model.params import Mode
from mapof_hybrid.reach.boxbound import box_bound
from mapof_hybrid.reach.branch import Ctx, Starts, straddle_score
from mapof_hybrid.reach.events import Enclosure
from mapof_hybrid.reach.phase import Phase
from mapof_hybrid.reach.zonetable import rows_of
from mapof_hybrid.sim.flow import mode_flow

SC, GEO = paper.SCENARIO_2, paper.GEOMETRY


def _ctx_phase(c: np.ndarray, half: float = 0.01, M: np.ndarray | None = None):
    """A mode-1 phase from the box ``c +- half`` (x, y), its factors ``w`` with
    ``u = M w`` (the box offsets ``u``), at rest."""
    rows = rows_of(SC, GEO, Reading.CORRECTED)
    flow = mode_flow(paper.GAINS, Mode.ATTRACTION, SC.eta)
    X = np.zeros((4, 2))
    X[0, 0] = X[1, 1] = half
    X = X @ (np.eye(2) if M is None else M)
    enc = Enclosure(c, X, np.full(4, 1e-12), 0.0, np.zeros(2), 0.0)
    dz = {1: np.inf, 2: 0.0, 3: 0.0, 4: 0.0}
    ph = Phase(rows, flow, enc, 1, dz, SC.zetas, SC.eta, 0.05)
    ctx = Ctx(None, rows, {}, SC.zetas, SC.eta, c - half, c + half, [0, 1], [0])  # type: ignore[arg-type]
    return ctx, ph, rows


def _row(rows, pred):
    return next(k for k, lab in enumerate(rows.labels) if pred(k, lab))


@pytest.mark.parametrize("M", [np.eye(2), np.array([[0.0, 1.0], [1.0, 0.0]]),
                               np.array([[0.5, 0.2], [0.0, 0.5]])])
def test_circle_straddled_on_the_x_axis_is_halved_in_x(M):
    # on obstacle 0's r_d circle (8 m round (6, 0)) where the radius is the -x axis
    zeta = SC.zetas[0]
    c = np.array([zeta[0] - GEO.r_d, zeta[1], 0.0, 0.0])
    ctx, ph, rows = _ctx_phase(c, M=M)
    sc = straddle_score(ctx, ph, 0.0, 1e-3, Starts(np.zeros(2), M))
    assert sc is not None
    k = _row(rows, lambda k, lab: not rows.is_line[k] and abs(rows.r[k] - GEO.r_d) < 1e-12
             and np.allclose(rows.c[k], zeta))
    assert k is not None
    assert sc[0] > 10 * sc[1]


def test_line_straddled_is_halved_along_its_normal():
    rows = rows_of(SC, GEO, Reading.CORRECTED)
    # a wedge line of obstacle 0, at a point 5 m from the obstacle along it
    k = _row(rows, lambda k, lab: bool(rows.is_line[k]) and "obstacle 0" in lab)
    n = rows.n[k] / np.hypot(*rows.n[k])
    p0 = n * (rows.k[k] / np.hypot(*rows.n[k]))  # the foot of the normal from the origin
    t = np.array([-n[1], n[0]])
    zeta = SC.zetas[0]
    p = p0 + t * (float(t @ (zeta - p0)) + 5.0)
    ctx, ph, _ = _ctx_phase(np.array([p[0], p[1], 0.0, 0.0]))
    sc = straddle_score(ctx, ph, 0.0, 1e-3, Starts(np.zeros(2), np.eye(2)))
    assert sc is not None
    # the score of each axis is the share |n_i| / (|n_x| + |n_y|) of the line's row
    # (other rows straddled at the point add their own shares)
    want = int(np.argmax(np.abs(n)))
    assert int(np.argmax(sc)) == want


def test_no_row_straddled_gives_no_score():
    ctx, ph, _ = _ctx_phase(np.array([-5.0, 6.0, 0.0, 0.0]))  # far from every boundary
    assert straddle_score(ctx, ph, 0.0, 1e-3, Starts(np.zeros(2), np.eye(2))) is None


def test_hint_prefers_the_straddle_score_then_the_enclosure():
    from mapof_hybrid.reach.boxbound import _hint

    X = np.zeros((4, 2))
    X[0, 0], X[1, 1] = 0.5, 0.1  # the enclosure is widest in the first column
    enc = Enclosure(np.zeros(4), X, np.zeros(4), 0.0, np.zeros(2), 0.0)
    cols = [0, 1]
    assert _hint(enc, cols) == 0
    assert _hint(enc, cols, np.array([0.01, 0.2])) == 1  # across the straddled row
    assert _hint(enc, cols, np.array([0.2])) == 0  # a score of the wrong length is not used
    assert _hint(None, [1]) == 1 and _hint(None, []) is None


def test_undecided_box_at_a_window_hints_an_axis_of_the_box():
    # a box left undecided at a window (a short visit's exit with a wedge line across)
    b = box_bound(SC, paper.GAINS, GEO, paper.DWELL, [-5.8, -4.0, 0, 0], [-5.6, -3.8, 0, 0],
                  rules="corollary")
    assert b.clearance_lower_bound is None and "window" in b.reason
    assert b.split_hint in (0, 1)
