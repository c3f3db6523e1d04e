"""p07: the T_t argument of Eq. (25)-(26) (time spent in zone 4 under mode 4).

Claim (Section IV-B): "every time the unstable dynamics are activated, the
activation time is finite"; with mu the minimum distance, zone 4 is left after
T_t with ``e^{a + alpha^+ T_t} mu <= r_m``, i.e. Eq. (26)
``0 < T_t <= (log(r_m/mu) - a)/alpha^+``.

Method: exact sympy on the mode-4 flow ``z'' = k_zeta z - k_d z'`` (z = xi - zeta,
Eq. 8, 12), its stable manifold, and energy functions of modes 1-3.

Verdicts:
* Eq. (26) is Eq. (25) solved for T_t: reproduced (algebra).
* The logic is reversed: ``||z(t)|| <= e^{a + alpha^+ t} ||z(0)||`` is an *upper*
  bound on growth, so reaching ``||z|| = r_m`` from ``mu`` takes *at least*
  ``(log(r_m/mu) - a)/alpha^+``: Eq. (26) is a lower bound on the exit time.
* Not every activation is finite: a radial entry at speed ``r_m |lambda_-|``
  (21.487 m/s at the paper's gains) is ``z(t) = r_m e^{lambda_- t}``, which never
  leaves zone 4. Exit times grow without bound near that speed (numbers in
  ``mapof_hybrid.bounds.dwell.mode4_passage``; 2.33 s for the entry that comes within
  mu = 5 cm, not 0.5 s).
* A speed bound: the energies ``|xi'|^2/2 + k |xi - c|^2/2`` of modes 1-3 decrease
  (``E' = -k_d |xi'|^2``). From Scenario 1's start at rest, the mode-1 energy allows
  ``sqrt(k_eta) ||xi_0 - eta||`` = 45 m/s, above the critical 21.49 m/s, so the
  energy argument does not exclude the stable-manifold entry; the exact mode-1
  maximum from rest (15.29 m/s) is below it, but one avoidance mode adds up to
  ``k_g (r_d + 4.5)^2`` to v^2 and the bound (23.0 m/s) is above it again.
"""

from __future__ import annotations

import sympy as sp

from mapof_hybrid import paper
from mapof_hybrid.model.symbolic import gain_values, k_d, k_eta, k_g, k_zeta

a, ap, mu, r_m, T = sp.symbols("a alpha_p mu r_m T", positive=True)
t = sp.Symbol("t", nonnegative=True)
lam_m = -k_d / 2 - sp.sqrt(k_d**2 / 4 + k_zeta)
VALS = gain_values(paper.GAINS)


def test_eq26_is_eq25_solved():
    bound = (sp.log(r_m / mu) - a) / ap
    # e^{a + ap T} mu = r_m exactly at T = bound; the map T -> e^{a + ap T} mu increases
    assert sp.simplify(sp.exp(a + ap * bound) * mu - r_m) == 0
    assert sp.diff(sp.exp(a + ap * T) * mu, T).is_positive is True


def test_upper_growth_bound_gives_a_lower_bound_on_exit_time():
    # at exit ||z(T)|| = r_m, and ||z(T)|| <= e^{a + ap T} mu: so r_m <= e^{a + ap T} mu,
    # i.e. T >= (log(r_m/mu) - a)/ap: the reverse of Eq. (26)'s "<=".
    lhs = sp.log(r_m) - sp.log(sp.exp(a + ap * T) * mu)  # <= 0 at exit
    solved = sp.solve(sp.Eq(sp.expand_log(lhs, force=True), 0), T)[0]
    assert sp.simplify(solved - (sp.log(r_m / mu) - a) / ap) == 0
    assert sp.diff(sp.expand_log(lhs, force=True), T) == -ap  # lhs <= 0 <=> T >= solved


def test_stable_manifold_entry_never_leaves():
    z = r_m * sp.exp(lam_m * t)
    assert sp.simplify(z.diff(t, 2) - (k_zeta * z - k_d * z.diff(t))) == 0  # mode 4 flow
    assert sp.simplify(z.diff(t).subs(t, 0) + r_m * (-lam_m)) == 0  # entry speed r_m|lam_-|
    assert lam_m.is_negative is True  # so z(t) < r_m for every t > 0: no exit


def test_critical_speed_at_paper_gains():
    vc = (3 * (-lam_m)).subs(VALS)
    assert sp.Rational(2148, 100) < vc < sp.Rational(2149, 100)
    assert sp.simplify((-lam_m).subs(VALS) - (sp.Rational(437, 200) +
                                             sp.sqrt(sp.Rational(437, 200) ** 2 + 20))) == 0


def test_energy_decreases_in_stable_modes():
    x, y, vx, vy, cx, cy, k = sp.symbols("x y v_x v_y c_x c_y k", real=True)
    E = (vx**2 + vy**2) / 2 + k * ((x - cx) ** 2 + (y - cy) ** 2) / 2
    ax, ay = -k * (x - cx) - k_d * vx, -k * (y - cy) - k_d * vy  # Eq. (8), (12)
    dE = sp.diff(E, x) * vx + sp.diff(E, y) * vy + sp.diff(E, vx) * ax + sp.diff(E, vy) * ay
    assert sp.simplify(dE + k_d * (vx**2 + vy**2)) == 0


def test_energy_bound_does_not_exclude_the_critical_entry():
    vc = (3 * (-lam_m)).subs(VALS)
    d0_sq = (18 - (-5)) ** 2 + (-1 - 2) ** 2  # Scenario 1: ||xi_0 - eta||^2 = 538
    v_energy = sp.sqrt(k_eta * d0_sq).subs(VALS)
    assert v_energy > vc
    # exact mode-1 maximum from rest: k_eta d0 g(t*), g(t) = (e^{l1 t} - e^{l2 t})/(l1 - l2)
    h = k_d / 2
    l1, l2 = -h + sp.sqrt(h**2 - k_eta), -h - sp.sqrt(h**2 - k_eta)
    ts = sp.log(l2 / l1) / (l1 - l2)
    g = (sp.exp(l1 * ts) - sp.exp(l2 * ts)) / (l1 - l2)
    v1 = (k_eta * sp.sqrt(d0_sq) * g).subs(VALS)
    assert v1 < vc
    R = 8 + sp.Rational(9, 2)  # r_d + goal offset bounds |xi - g| inside detection
    v_after = sp.sqrt(v1**2 + (k_g * R**2).subs(VALS))
    assert v_after > vc
