"""compare_dwell_times: brackets consistent, certificates verify, formulas as printed."""

import math

import pytest

from mapof_hybrid import Gains, paper
from mapof_hybrid.certify.verify import DwellCertificate
from mapof_hybrid.studies.compare import compare_dwell_times


@pytest.fixture(scope="module")
def cmp():
    return compare_dwell_times(paper.GAINS, segments=4)


def test_brackets_are_consistent(cmp):
    for key in ("T_D1", "T_D2"):
        v = getattr(cmp, key)
        assert v["lower_bound"] is None or v["lower_bound"] <= v["certified"] + 1e-9


def test_certificates_verify_from_their_serialisation(cmp):
    for d in cmp.certificates.values():
        DwellCertificate.from_dict(d).verify()


def test_paper_formula_values(cmp):
    # Eq. (27) typed from the paper, with alpha^- the slowest stable rate (Eq. 21):
    # alpha_2 = (k_d - sqrt(k_d^2 - 4 k_g)) / 2 for the paper's gains.
    k = paper.GAINS
    alpha_minus = (k.k_d - math.sqrt(k.k_d**2 - 4 * k.k_g)) / 2
    from mapof_hybrid.bounds.dwell import dwell_report

    a = dwell_report(k, paper.GEOMETRY, paper.RHO, paper.MU_MIN, T_t=paper.T_T).by_label["paper"].a
    assert cmp.T_D1["paper"] == pytest.approx((a + paper.RHO) / alpha_minus)
    assert cmp.T_D1["paper_printed"] == 1.60 and cmp.T_D2["paper_printed"] == 6.25
    assert cmp.T_D2["formula"] == "Eq. (37)"


def test_json_record_keys(cmp):
    d = cmp.as_dict()
    for key in ("T_D1", "T_D2"):
        assert {"certified", "lower_bound", "method", "paper", "theorem_tight"} <= set(d[key])
    assert set(d["certificates"]) == {"T_D1", "T_D1_pwl", "T_D2"}


def test_other_gains():
    c = compare_dwell_times(Gains(k_eta=3.0, k_zeta=15.0, k_d=4.0, k_g=2.5), segments=4)
    assert c.T_D2["certified"] >= c.T_D2["lower_bound"]
