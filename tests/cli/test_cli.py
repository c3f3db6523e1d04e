"""The `mapof-hybrid` command line: modes subcommand, version, errors."""

import json
import subprocess
import sys

import numpy as np
import pytest

from mapof_hybrid import __version__
from mapof_hybrid.cli import main


def test_version(capsys):
    with pytest.raises(SystemExit) as e:
        main(["--version"])
    assert e.value.code == 0
    assert __version__ in capsys.readouterr().out


def test_modes_paper_json(tmp_path, capsys):
    out = tmp_path / "m.json"
    assert main(["modes", "--gains", "paper", "--json", str(out)]) == 0
    text = capsys.readouterr().out
    assert "Hurwitz=False" in text and text.count("Hurwitz=True") == 3
    data = json.loads(out.read_text())
    assert set(data) >= {"gains", "A", "eigenvalues", "hurwitz"}
    assert set(data["A"]) == {"1", "2", "3", "4"}
    assert data["hurwitz"] == {"1": True, "2": True, "3": True, "4": False}
    # eigenvalues of A_1 from the quadratic s^2 + k_d s + k_eta = 0 (Eq. 21)
    re = sorted(z["re"] if isinstance(z, dict) else z for z in data["eigenvalues"]["1"])
    disc = np.sqrt(4.37**2 - 4 * 3.77)
    np.testing.assert_allclose(re, sorted([(-4.37 - disc) / 2] * 2 + [(-4.37 + disc) / 2] * 2))


def test_modes_custom_gains_complex(tmp_path):
    out = tmp_path / "m.json"
    assert main(["modes", "--k-eta", "10", "--k-d", "1", "--json", str(out)]) == 0
    data = json.loads(out.read_text())
    assert data["gains"]["k_eta"] == 10.0 and data["gains"]["k_g"] == 1.9
    z = data["eigenvalues"]["1"][0]
    assert z["re"] == pytest.approx(-0.5) and abs(z["im"]) == pytest.approx(np.sqrt(39) / 2)


@pytest.mark.parametrize("argv", [["modes", "--k-d", "-1"], ["modes", "--k-eta", "nan"]])
def test_bad_gains_one_line_exit_2(argv, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "must be" in err[0]


def test_console_script_runs():
    r = subprocess.run(
        [sys.executable, "-m", "mapof_hybrid", "modes", "--gains", "paper"],
        capture_output=True, text=True,
    )
    assert r.returncode == 0 and "mode 4" in r.stdout
