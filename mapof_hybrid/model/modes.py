"""The closed loop as switched affine modes x' = A_p x + b_p (Eq. 14-19).

State ordering (Eq. 14, 16): ``x = [x_1; x_2]`` with ``x_1 = eta - xi`` (position
error, m) and ``x_2 = -xi'`` (minus the velocity, m/s), so ``x`` has shape (4,)
and ``A_p = [[0, 1], [-k, -k_d]] (x) I_2`` as in Eq. (17).

References
----------
Archila, Vande Wouwer, Schiffer, Eq. (14)-(19).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import ParameterError
from .params import Gains, Mode

if TYPE_CHECKING:  # pragma: no cover
    import control

__all__ = [
    "AffineMode",
    "block_matrix",
    "closed_loop_modes",
    "equilibrium",
    "is_hurwitz",
    "mode_matrices",
    "mode_offsets",
    "state_from_position",
    "position_from_state",
    "to_statespace",
]

_I2 = np.eye(2)


def block_matrix(gains: Gains, mode: Mode | int) -> NDArray[np.float64]:
    """The 2x2 companion block of mode ``p`` (Eq. 17 before the Kronecker product).

    Parameters
    ----------
    gains : Gains
    mode : Mode or int in 1..4

    Returns
    -------
    (2, 2) ndarray
        ``[[0, 1], [-k_eta, -k_d]]`` (mode 1), ``[[0, 1], [-k_g, -k_d]]``
        (modes 2, 3), ``[[0, 1], [k_zeta, -k_d]]`` (mode 4).
    """
    m = _mode(mode)
    stiffness = {
        Mode.ATTRACTION: -gains.k_eta,
        Mode.AVOID_1: -gains.k_g,
        Mode.AVOID_2: -gains.k_g,
        Mode.REPULSION: gains.k_zeta,
    }[m]
    return np.array([[0.0, 1.0], [stiffness, -gains.k_d]])


def mode_matrices(gains: Gains) -> dict[Mode, NDArray[np.float64]]:
    """The four 4x4 matrices A_1..A_4 of Eq. (17), ``block (x) I_2``.

    Examples
    --------
    >>> from mapof_hybrid.model.paper import GAINS
    >>> float(mode_matrices(GAINS)[Mode.REPULSION][2, 0])
    20.0
    """
    return {m: A.copy() for m, (A, _) in _modes_of(gains).items()}


@lru_cache(maxsize=256)
def _modes_of(gains: Gains) -> dict[Mode, tuple[NDArray[np.float64], bool]]:
    """A_p of Eq. (17) and its Hurwitz flag per mode, once per gains (campaigns rebuild the
    modes for every run and every obstacle); callers get copies."""
    out = {}
    for m in Mode:
        A = np.asarray(np.kron(block_matrix(gains, m), _I2), dtype=np.float64)
        out[m] = (A, is_hurwitz(A))
    return out


def _mode(mode: Mode | int) -> Mode:
    try:
        return Mode(int(mode))
    except (ValueError, TypeError):
        raise ParameterError(f"mode must be one of 1, 2, 3, 4, got {mode!r}") from None


def _pt(name: str, p: ArrayLike) -> NDArray[np.float64]:
    a = np.asarray(p, dtype=float)
    if a.shape != (2,) or not np.all(np.isfinite(a)):
        raise ParameterError(f"{name} must be a finite point of shape (2,), got {p!r}")
    return a


def mode_offsets(
    gains: Gains,
    eta: ArrayLike,
    zeta: ArrayLike,
    g_1: ArrayLike,
    g_2: ArrayLike,
) -> dict[Mode, NDArray[np.float64]]:
    """The affine terms b_1..b_4 of Eq. (18).

    Parameters
    ----------
    gains : Gains
    eta, zeta, g_1, g_2 : (2,) array_like
        Target, obstacle, and the virtual goals g_1*, g_2* (m).

    Returns
    -------
    dict of Mode -> (4,) ndarray
        ``b_1 = 0``, ``b_2 = [0; -k_g (g_1 - eta)]``, ``b_3 = [0; -k_g (g_2 - eta)]``,
        ``b_4 = [0; k_zeta (zeta - eta)]``.
    """
    eta_ = _pt("eta", eta)
    zeta_ = _pt("zeta", zeta)
    g1 = _pt("g_1", g_1)
    g2 = _pt("g_2", g_2)
    z = np.zeros(2)
    return {
        Mode.ATTRACTION: np.zeros(4),
        Mode.AVOID_1: np.concatenate([z, -gains.k_g * (g1 - eta_)]),
        Mode.AVOID_2: np.concatenate([z, -gains.k_g * (g2 - eta_)]),
        Mode.REPULSION: np.concatenate([z, gains.k_zeta * (zeta_ - eta_)]),
    }


def equilibrium(A: ArrayLike, b: ArrayLike) -> NDArray[np.float64]:
    """The equilibrium ``x_p = -A_p^{-1} b_p`` of one affine mode (Eq. 19, 29).

    Raises
    ------
    ParameterError
        If ``A`` is singular (no unique equilibrium).
    """
    A_ = np.asarray(A, dtype=float)
    b_ = np.asarray(b, dtype=float)
    if A_.ndim != 2 or A_.shape[0] != A_.shape[1] or b_.shape != (A_.shape[0],):
        raise ParameterError(
            f"A must be square and b a matching vector, got shapes {A_.shape}, {b_.shape}"
        )
    try:
        return -np.linalg.solve(A_, b_)
    except np.linalg.LinAlgError:
        raise ParameterError("A is singular: the affine mode has no unique equilibrium") from None


def is_hurwitz(A: ArrayLike) -> bool:
    """True if every eigenvalue of ``A`` has a negative real part."""
    return bool(np.max(np.linalg.eigvals(np.asarray(A, dtype=float)).real) < 0.0)


def state_from_position(
    xi: ArrayLike, xi_dot: ArrayLike, eta: ArrayLike
) -> NDArray[np.float64]:
    """Error state ``x = [eta - xi; -xi']`` of Eq. (14); vectorised over leading axes."""
    xi_ = np.asarray(xi, dtype=float)
    v = np.asarray(xi_dot, dtype=float)
    return np.concatenate([np.asarray(eta, dtype=float) - xi_, -v], axis=-1)


def position_from_state(
    x: ArrayLike, eta: ArrayLike
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Inverse of :func:`state_from_position`: ``(xi, xi')`` from ``x``."""
    x_ = np.asarray(x, dtype=float)
    return np.asarray(eta, dtype=float) - x_[..., :2], -x_[..., 2:]


@dataclass(frozen=True)
class AffineMode:
    """One mode of Eq. (16): ``x' = A x + b`` with its equilibrium.

    Attributes
    ----------
    mode : Mode
    A : (4, 4) ndarray
    b : (4,) ndarray
    x_eq : (4,) ndarray
        ``-A^{-1} b`` (Eq. 19); in positions, the target (mode 1), a virtual
        goal (modes 2, 3) or the obstacle (mode 4), at zero velocity.
    hurwitz : bool
    """

    mode: Mode
    A: NDArray[np.float64]
    b: NDArray[np.float64]
    x_eq: NDArray[np.float64]
    hurwitz: bool


def closed_loop_modes(
    gains: Gains,
    eta: ArrayLike,
    zeta: ArrayLike,
    g_1: ArrayLike,
    g_2: ArrayLike,
) -> dict[Mode, AffineMode]:
    """All four affine modes for one obstacle (Eq. 16-19)."""
    modes = _modes_of(gains)
    bs = mode_offsets(gains, eta, zeta, g_1, g_2)
    out = {}
    for m in Mode:
        A, hurwitz = modes[m]
        out[m] = AffineMode(m, A.copy(), bs[m], equilibrium(A, bs[m]), hurwitz)
    return out


def to_statespace(A: ArrayLike, b: ArrayLike) -> control.StateSpace:
    """One affine mode as a ``control.StateSpace`` (python-control imported lazily).

    The affine term becomes the input column: ``x' = A x + b w``, ``y = x``, so
    the mode's own flow from ``x(0)`` is the response to ``w = 1`` (a unit step).

    Parameters
    ----------
    A : (n, n) array_like
    b : (n,) array_like

    Returns
    -------
    control.StateSpace
        With ``B = b[:, None]``, ``C = I_n``, ``D = 0``.
    """
    import control

    A_ = np.asarray(A, dtype=float)
    b_ = np.asarray(b, dtype=float)
    n = A_.shape[0]
    sys: Any = control.ss(A_, b_.reshape(n, 1), np.eye(n), np.zeros((n, 1)))
    return sys
