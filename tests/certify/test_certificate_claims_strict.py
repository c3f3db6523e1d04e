"""Issue 21, item 5 and 7: a certificate states only what it proves, ``certify --verify``
says what the matrices were checked against, old files are refused for their format,
and ``certify --segments`` out of range is refused before any stage runs."""

from __future__ import annotations

import json
import time

import pytest

from mapof_hybrid.certify.certifier import SEGMENTS_RANGE
from mapof_hybrid.certify.lmi import min_dwell_time
from mapof_hybrid.certify.verify import DwellCertificate
from mapof_hybrid.cli import main
from mapof_hybrid.errors import CertificateError, ParameterError
from mapof_hybrid.model.modes import block_matrix
from mapof_hybrid.model.paper import GAINS
from mapof_hybrid.model.params import Gains
from mapof_hybrid.studies.compare import compare_dwell_times

OTHER = Gains(1.0, GAINS.k_zeta, GAINS.k_d, GAINS.k_g)  # k_eta = 1: another mode 1


@pytest.fixture(scope="module")
def td1_other() -> DwellCertificate:
    # T_D1 on modes 1-3 for k_eta = 1: mode 1 of Eq. (17) is not the paper's
    return min_dwell_time({m: block_matrix(OTHER, m) for m in (1, 2, 3)}, tol=0.05,
                          lower_bound=False)


def test_unused_parameter_is_refused(td1_other: DwellCertificate, tmp_path, capsys) -> None:
    td1_other.verify()  # as computed: verifies
    d = json.loads(td1_other.to_json())
    assert d["rules"] == "dwell" and d["params"] == {}
    d["params"] = {"T_t": "5"}
    with pytest.raises(CertificateError, match=r"\['T_t'\] are not used") as e:
        DwellCertificate.from_dict(d).verify()
    assert e.value.condition == "params"
    f = tmp_path / "td1.json"
    f.write_text(json.dumps(d))
    assert main(["certify", "--verify", str(f)]) == 2
    cap = capsys.readouterr()
    assert "T_t" in cap.err and "not used" in cap.err and "Traceback" not in cap.err
    assert "verified" not in cap.out and "T_t = 5" not in cap.out


def test_verify_names_what_the_matrices_were_checked_against(td1_other, tmp_path, capsys):
    f = tmp_path / "td1.json"
    f.write_text(td1_other.to_json())
    assert main(["certify", "--verify", str(f)]) == 0
    out = capsys.readouterr().out
    assert "verified" in out and "not checked against any gains" in out
    # the same file against the paper's gains: its mode 1 is not the paper's
    assert main(["certify", "--verify", str(f), "--gains", "paper"]) == 2
    assert "against" in capsys.readouterr().err
    flags = [f"--k-eta={OTHER.k_eta}", f"--k-zeta={OTHER.k_zeta}", f"--k-d={OTHER.k_d}",
             f"--k-g={OTHER.k_g}"]
    assert main(["certify", "--verify", str(f), *flags]) == 0
    out = capsys.readouterr().out
    assert "checked against the gains k_eta=1.0 k_zeta=20.0" in out
    assert "not checked" not in out


def test_format_1_is_refused_for_its_format(td1_other) -> None:
    d = json.loads(td1_other.to_json())
    d["format"] = "mapof_hybrid.DwellCertificate/1"
    with pytest.raises(CertificateError, match="format .*DwellCertificate/1.* no longer") as e:
        DwellCertificate.from_dict(d)
    assert e.value.condition == "format" and "rules" not in str(e.value).split(":")[0]
    d["format"] = "something/9"
    with pytest.raises(CertificateError, match="unknown certificate format"):
        DwellCertificate.from_dict(d)


@pytest.mark.parametrize("segments", [0, 100000, SEGMENTS_RANGE[1] + 1, True, 2.5])
def test_segments_refused_before_the_first_stage(segments, capsys) -> None:
    calls: list[str] = []
    t = time.perf_counter()
    with pytest.raises(ParameterError, match=r"segments must be an integer in \[1, 512\]"):
        compare_dwell_times(GAINS, segments=segments, progress=calls.append)
    assert calls == []  # no bisection step ran
    if isinstance(segments, int) and not isinstance(segments, bool) and segments > 0:
        assert main(["certify", "--gains", "paper", "--segments", str(segments)]) == 2
        cap = capsys.readouterr()
        assert "[1, 512]" in cap.err and "[mapof-hybrid]" not in cap.err
    assert time.perf_counter() - t < 60  # generous: the first stage alone takes ~10 s


def test_compare_dwell_times_wrong_types() -> None:
    with pytest.raises(ParameterError, match="geometry must be a .*Geometry, got str"):
        compare_dwell_times(GAINS, geometry="x")  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match="gains must be a .*Gains"):
        compare_dwell_times(None)  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match="rules must be"):
        compare_dwell_times(GAINS, rules="x")
    with pytest.raises(ParameterError, match="rho must be a finite length"):
        compare_dwell_times(GAINS, rho=float("nan"))
