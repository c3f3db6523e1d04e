"""compare_dwell_times with extreme times (issue 15: LinAlgError, OverflowError)."""

from __future__ import annotations

import pytest

from mapof_hybrid.errors import ParameterError
from mapof_hybrid.model import paper
from mapof_hybrid.model.params import Gains
from mapof_hybrid.studies.compare import compare_dwell_times


@pytest.mark.parametrize("T_t", [1e308, 1e3])
def test_T_t_whose_mode4_growth_overflows(T_t: float) -> None:
    with pytest.raises(ParameterError, match=r"T_t = .* too long.*T_t must be <= 214.9 s"):
        compare_dwell_times(paper.GAINS, T_t=T_t, segments=2)


@pytest.mark.parametrize("kw", [dict(T_t="0.5"), dict(T_t=True), dict(T_D1=-1.0),
                                dict(T_D1=float("inf")), dict(T_t=0.0)], ids=repr)
def test_bad_times(kw: dict[str, object]) -> None:
    with pytest.raises(ParameterError, match=next(iter(kw))):
        compare_dwell_times(paper.GAINS, segments=2, **kw)  # type: ignore[arg-type]


def test_k_d_1e308_is_refused_by_the_gains() -> None:
    with pytest.raises(ParameterError, match="k_d = 1e\\+308 is outside the supported range"):
        compare_dwell_times(Gains(3.77, 20.0, 1e308, 1.9), segments=2)
