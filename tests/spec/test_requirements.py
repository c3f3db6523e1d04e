"""The registry of named requirements: each formula parses and carries the paper's numbers."""

import pytest

from mapof_hybrid import paper
from mapof_hybrid.errors import ParameterError
from mapof_hybrid.model.params import DwellTimes
from mapof_hybrid.spec import REQUIREMENT_NAMES, get_requirement, parse, requirements


def test_every_requirement_parses_and_is_named():
    reg = requirements()
    assert tuple(reg) == REQUIREMENT_NAMES
    for r in reg.values():
        assert parse(str(r.formula)) == r.formula
        assert r.where and r.claim and r.unit in ("m", "s", "boolean")


def test_the_printed_constants_are_in_the_formulas():
    reg = requirements()
    assert reg["clearance"].text == f"G (dist_obstacle >= {paper.MU_MIN!r})"  # Section V
    assert f"<= {paper.T_T!r}" in reg["mode4_time"].text                       # Eq. (25)
    assert repr(paper.DWELL.T_D1 * (1 - 1e-9)) in reg["dwell_T_D1"].text       # Eq. (11)
    assert repr(paper.DWELL.T_D2 * (1 - 1e-9)) in reg["dwell_T_D2"].text
    nar = reg["scenario1_narrative"].text                                      # Section V-A
    for t in ("0.325", "0.335", "1.705", "1.715", "1.925", "1.935"):
        assert t in nar


def test_constants_can_change():
    r = requirements(mu=0.1, dwell=DwellTimes(2.0, 7.0))
    assert "0.1)" in r["clearance"].text and "1.999999998" in r["dwell_T_D1"].text


def test_unknown_name():
    with pytest.raises(ParameterError, match="unknown requirement 'nope'"):
        get_requirement("nope")
