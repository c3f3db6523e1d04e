"""``mapof-hybrid certify``: progress on stderr only, ``--verify`` of saved certificates."""

from __future__ import annotations

import json

import pytest

from mapof_hybrid.certify.lmi import min_recovery_dwell
from mapof_hybrid.cli import main
from mapof_hybrid.model.paper import GAINS


@pytest.fixture(scope="module")
def cert_file(tmp_path_factory):
    c = min_recovery_dwell(GAINS, T_D1=1.6, T_t=0.5, segments=4, tol=0.05)
    path = tmp_path_factory.mktemp("cert") / "td2.json"
    path.write_text(c.to_json())
    return path


def test_verify_saved_certificate(cert_file, capsys):
    assert main(["certify", "--verify", str(cert_file)]) == 0
    out = capsys.readouterr().out
    assert "verified" in out and "corollary1" in out
    assert main(["certify", "--verify", str(cert_file), "--gains", "paper"]) == 0
    assert "matrices checked against the gains k_eta=3.77" in capsys.readouterr().out


def test_verify_rejects_other_gains_and_tampering(cert_file, tmp_path, capsys):
    assert main(["certify", "--verify", str(cert_file), "--k-eta", "3.0"]) == 2
    err = capsys.readouterr().err
    assert "against" in err and "Traceback" not in err
    d = json.loads(cert_file.read_text())
    d["value"] = 0.0
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(d))
    assert main(["certify", "--verify", str(bad)]) == 2
    assert "value" in capsys.readouterr().err
    bad.write_text("{not json")
    assert main(["certify", "--verify", str(bad)]) == 2
    assert main(["certify", "--verify", str(tmp_path / "missing.json")]) == 2
    assert "does not exist" in capsys.readouterr().err


@pytest.mark.slow
def test_certify_progress_goes_to_stderr_only(tmp_path, capsys):
    path = tmp_path / "c.json"
    assert main(["certify", "--gains", "paper", "--segments", "4", "--json", str(path)]) == 0
    cap = capsys.readouterr()
    assert "[mapof-hybrid] T_D2: T_D2 =" in cap.err and "step" in cap.err
    assert "[mapof-hybrid]" not in cap.out
    assert main(["certify", "--verify", str(path), "--gains", "paper"]) == 0
    assert "T_D1_pwl: verified" in capsys.readouterr().out
    assert main(["certify", "--gains", "paper", "--segments", "4", "--quiet"]) == 0
    assert "[mapof-hybrid]" not in capsys.readouterr().err
