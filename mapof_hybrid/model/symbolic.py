"""The MAPOF modes and the formulas of Section IV in sympy, with symbolic positive gains.

State ordering as in :mod:`mapof_hybrid.model.modes` (Eq. 14, 16): ``x = [x_1; x_2]``,
``x_1 = eta - xi``, ``x_2 = -xi'``; each of ``x_1, x_2`` has two components, so
``A_p = B_p (x) I_2`` (Eq. 17).

This module needs sympy and is never imported by ``mapof_hybrid/__init__``. It
depends only on :mod:`mapof_hybrid.model.params`. It is used by ``proofs/`` and tests.

References
----------
Archila, Vande Wouwer, Schiffer, Eq. (8), (12), (14)-(19), (20)-(24).
"""

from __future__ import annotations

from fractions import Fraction

import sympy as sp

from ..errors import ParameterError
from .params import Gains, Mode

__all__ = [
    "GAIN_SYMBOLS",
    "derive_error_dynamics",
    "expm_companion",
    "forces",
    "gain_values",
    "k_d",
    "k_eta",
    "k_g",
    "k_zeta",
    "point",
    "symbolic_blocks",
    "symbolic_equilibria",
    "symbolic_mode_matrices",
    "symbolic_offsets",
]

k_eta, k_zeta, k_d, k_g = sp.symbols("k_eta k_zeta k_d k_g", positive=True)

#: The four gains of Eq. (8), (12), as positive sympy symbols.
GAIN_SYMBOLS = (k_eta, k_zeta, k_d, k_g)


def point(name: str) -> sp.Matrix:
    """A symbolic point ``[name_x, name_y]^T`` of real symbols (metres)."""
    x, y = sp.symbols(f"{name}_x {name}_y", real=True)
    return sp.Matrix([x, y])


def gain_values(gains: Gains) -> dict[sp.Symbol, sp.Rational]:
    """``{k_eta: 377/100, ...}``: exact rationals of the decimal gains (for ``subs``)."""
    return {
        s: sp.Rational(str(Fraction(repr(v))))
        for s, v in zip(GAIN_SYMBOLS, (gains.k_eta, gains.k_zeta, gains.k_d, gains.k_g),
                        strict=True)
    }


def symbolic_blocks() -> dict[Mode, sp.Matrix]:
    """The 2x2 companion blocks of Eq. (17), before the Kronecker product."""
    def blk(k: sp.Expr) -> sp.Matrix:
        return sp.Matrix([[0, 1], [k, -k_d]])

    return {
        Mode.ATTRACTION: blk(-k_eta),
        Mode.AVOID_1: blk(-k_g),
        Mode.AVOID_2: blk(-k_g),
        Mode.REPULSION: blk(k_zeta),
    }


def symbolic_mode_matrices() -> dict[Mode, sp.Matrix]:
    """``A_p = B_p (x) I_2`` of Eq. (17), 4x4."""
    return {m: sp.kronecker_product(B, sp.eye(2)) for m, B in symbolic_blocks().items()}


def symbolic_offsets(
    eta: sp.Matrix, zeta: sp.Matrix, g1: sp.Matrix, g2: sp.Matrix
) -> dict[Mode, sp.Matrix]:
    """The affine terms b_1..b_4 of Eq. (18) as printed, 4x1."""
    z = sp.zeros(2, 1)
    return {
        Mode.ATTRACTION: sp.zeros(4, 1),
        Mode.AVOID_1: sp.Matrix.vstack(z, -k_g * (g1 - eta)),
        Mode.AVOID_2: sp.Matrix.vstack(z, -k_g * (g2 - eta)),
        Mode.REPULSION: sp.Matrix.vstack(z, k_zeta * (zeta - eta)),
    }


def forces(
    xi: sp.Matrix, eta: sp.Matrix, zeta: sp.Matrix, g1: sp.Matrix, g2: sp.Matrix
) -> dict[Mode, sp.Matrix]:
    """The four artificial forces of Eq. (8), typed from the paper."""
    return {
        Mode.ATTRACTION: k_eta * (eta - xi),
        Mode.AVOID_1: k_g * (g1 - xi),
        Mode.AVOID_2: k_g * (g2 - xi),
        Mode.REPULSION: -k_zeta * (zeta - xi),
    }


def derive_error_dynamics(
    eta: sp.Matrix, zeta: sp.Matrix, g1: sp.Matrix, g2: sp.Matrix
) -> dict[Mode, tuple[sp.Matrix, sp.Matrix]]:
    """``(A_p, b_p)`` derived from the forces, not copied from Eq. (17)-(18).

    ``xi'' = u = F_p(xi) - k_d xi'`` (Eq. 1, 12) and the change of variables
    ``x_1 = eta - xi``, ``x_2 = -xi'`` (Eq. 14) give ``x_1' = x_2`` and
    ``x_2' = -u``; ``A_p`` is the Jacobian of that right-hand side in ``x`` and
    ``b_p`` its value at ``x = 0``.
    """
    x1 = sp.Matrix(sp.symbols("x_11 x_12", real=True))
    x2 = sp.Matrix(sp.symbols("x_21 x_22", real=True))
    x = sp.Matrix.vstack(x1, x2)
    xi = eta - x1  # Eq. (14)
    xi_dot = -x2
    out: dict[Mode, tuple[sp.Matrix, sp.Matrix]] = {}
    for m, F in forces(xi, eta, zeta, g1, g2).items():
        u = F - k_d * xi_dot  # Eq. (12)
        rhs = sp.Matrix.vstack(-xi_dot, -u)  # x_1' = -xi' , x_2' = -xi'' = -u
        rhs = sp.expand(rhs)
        A = rhs.jacobian(x)
        b = rhs.subs(dict.fromkeys(list(x), 0))
        out[m] = (sp.simplify(A), sp.simplify(b))
    return out


def symbolic_equilibria(
    eta: sp.Matrix, zeta: sp.Matrix, g1: sp.Matrix, g2: sp.Matrix
) -> dict[Mode, sp.Matrix]:
    """``x_p = -A_p^{-1} b_p`` for each mode (Eq. 19 before its printed form)."""
    As = symbolic_mode_matrices()
    bs = symbolic_offsets(eta, zeta, g1, g2)
    return {m: sp.simplify(-As[m].LUsolve(bs[m])) for m in Mode}


def expm_companion(B: sp.Matrix, t: sp.Symbol, case: str) -> sp.Matrix:
    """Closed form of ``e^{B t}`` for a 2x2 ``B``: ``e^{tau t} (phi_0 I + phi_1 N)``.

    Parameters
    ----------
    B : 2x2 sympy Matrix
    t : sympy Symbol
    case : {"real", "complex", "repeated"}
        Sign of ``delta = tau^2 - det B`` (> 0, < 0, = 0), which sympy cannot
        decide for symbolic gains: ``phi_0, phi_1 = cosh(w t), sinh(w t)/w`` with
        ``w = sqrt(delta)``; ``cos(w t), sin(w t)/w`` with ``w = sqrt(-delta)``;
        ``1, t``.

    Raises
    ------
    ParameterError
        Unknown case or non-2x2 matrix.
    """
    if B.shape != (2, 2):
        raise ParameterError(f"B must be 2x2, got shape {B.shape}")
    tau = B.trace() / 2
    N = B - tau * sp.eye(2)
    delta = sp.expand(tau**2 - B.det())
    if case == "real":
        w = sp.sqrt(delta)
        phi0, phi1 = sp.cosh(w * t), sp.sinh(w * t) / w
    elif case == "complex":
        w = sp.sqrt(-delta)
        phi0, phi1 = sp.cos(w * t), sp.sin(w * t) / w
    elif case == "repeated":
        phi0, phi1 = sp.Integer(1), t
    else:
        raise ParameterError(f"case must be 'real', 'complex' or 'repeated', got {case!r}")
    return sp.exp(tau * t) * (phi0 * sp.eye(2) + phi1 * N)
