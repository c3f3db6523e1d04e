"""transient_bound far from unit scale (issue 15: entries near 1e86 overflowed).

Independent expectation: ``e^{(s A) t} = e^{A (s t)}``, so ``a(s A, s c) = a(A, c)`` and
``t*(s A, s c) = t*(A, c) / s`` for every ``s > 0``; the unscaled values are checked
against mpmath in ``test_expbounds.py``.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from mapof_hybrid.bounds.expbounds import transient_bound, transient_constant

CASES = [
    (np.array([[0.0, 1.0], [-2.0, -3.0]]), -0.5),  # real eigenvalues, interior sup
    (np.array([[0.0, 1.0], [-2.0, -3.0]]), -1.0),  # rate on the abscissa
    (np.array([[0.0, 1.0], [-10.0, -1.0]]), -0.2),  # complex pair
    (np.array([[-1.0, 3.0], [0.0, -1.0]]), -0.5),  # Jordan block
    (np.array([[0.0, 1.0], [20.0, -4.37]]), 3.0),  # mode 4 of the paper, growth
]


@pytest.mark.parametrize("scale", [1e-200, 1e-30, 1e30, 1e86, 1e200])
@pytest.mark.parametrize("A, c", CASES)
def test_transient_bound_is_scale_invariant(A: np.ndarray, c: float, scale: float) -> None:
    ref = transient_bound(A, c)
    got = transient_bound(A * scale, c * scale)
    assert math.isfinite(got.a)
    assert got.a == pytest.approx(ref.a, rel=1e-12, abs=1e-14)
    assert got.c == c * scale
    if ref.t_star is not None and math.isfinite(ref.t_star):
        assert got.t_star == pytest.approx(ref.t_star / scale, rel=1e-12, abs=0.0)


def test_entries_near_1e86() -> None:
    # the reproducer: a stiff block with entries 1e86 at a rate 1e80 gave a = nan
    A = np.array([[0.0, 1.0], [-1e86, -1e86]])
    a = transient_constant(A, 1e80)
    # fast mode ~ -1e86 relaxes x2 to -x1 within ~1e-86 s: ||e^{At}|| reaches sqrt(2)
    # while c t is still ~1e-5, so a = ln sqrt(2) to about 1e-4
    assert a == pytest.approx(0.5 * math.log(2.0), abs=1e-4)
