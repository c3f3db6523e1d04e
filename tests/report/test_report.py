"""reproduce / analyze: promised files and JSON keys, bad input, markdown tables."""

import json
from pathlib import Path

import pytest

from mapof_hybrid.cli import main
from mapof_hybrid.report.markdown import md_table

PROMISED_FIGURES = {
    "scenario1_trajectory", "scenario1_modes", "scenario2_trajectories", "scenario2_modes",
    "force_map_corrected", "force_map_literal", "expm_bounds",
}


def test_md_table_escapes_and_formats():
    t = md_table(["a", "b"], [(1.23456, "x|y"), (float("inf"), None)])
    assert t.splitlines() == ["| a | b |", "|---|---|", "| 1.2346 | x\\|y |", "| inf | - |"]


@pytest.mark.slow
def test_reproduce_quick_writes_every_promised_file(tmp_path, capsys):
    out = tmp_path / "rep"
    assert main(["reproduce", "--quick", "--out", str(out)]) == 0
    files = {p.name for p in out.iterdir()}
    assert {"report.md", "report.json"} <= files
    assert {f"{n}.png" for n in PROMISED_FIGURES} <= files
    for n in PROMISED_FIGURES:
        assert (out / f"{n}.png").stat().st_size > 10_000  # a real picture, not an empty file
    data = json.loads((out / "report.json").read_text())
    assert {"version", "parameters", "claims", "bounds", "certificates", "scenarios"} <= set(data)
    ids = {c["id"] for c in data["claims"]}
    assert {"alpha_4", "T_t", "T_D1", "T_D2", "lemma1_equilibrium", "modes_hurwitz",
            "scenario1_t_avoid", "scenario2_eight_switches"} <= ids
    for c in data["claims"]:
        assert {"id", "paper_value", "recomputed", "status", "equation", "explanation"} <= set(c)
        assert c["status"] in {"reproduced", "not_reproduced", "ambiguous", "not_checkable"}
    for key in ("T_D1", "T_D2"):
        v = data["certificates"][key]
        assert v["lower_bound"] <= v["certified"]
    assert len(data["scenarios"]["scenario2"]) == 8
    md = (out / "report.md").read_text()
    for n in PROMISED_FIGURES:
        assert f"({n}.png)" in md
    err = capsys.readouterr().err
    assert "[mapof-hybrid] claims" in err and "[mapof-hybrid] certificates" in err


@pytest.mark.parametrize(
    "argv",
    [
        ["analyze", "--k-eta", "-1", "--k-zeta", "20", "--k-d", "4", "--k-g", "2"],
        ["analyze", "--k-eta", "3", "--k-zeta", "nan", "--k-d", "4", "--k-g", "2"],
        ["analyze", "--k-eta", "3", "--k-zeta", "20", "--k-d", "4", "--k-g", "2", "--r-m", "9"],
    ],
)
def test_analyze_bad_input_one_line_exit_2(argv, capsys, tmp_path):
    assert main(argv + ["--out", str(tmp_path / "a")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("mapof-hybrid analyze: error:")
    assert not (tmp_path / "a").exists()


def test_analyze_bad_scenario_file(tmp_path, capsys):
    bad = tmp_path / "s.json"
    bad.write_text('{"start": [0, 0]}')
    argv = ["analyze", "--k-eta", "3", "--k-zeta", "20", "--k-d", "4", "--k-g", "2",
            "--scenario", str(bad), "--out", str(tmp_path / "a")]
    assert main(argv) == 2
    assert "missing key(s) ['target']" in capsys.readouterr().err
    bad.write_text("{not json")
    assert main(argv) == 2
    assert "cannot read scenario file" in capsys.readouterr().err


@pytest.mark.slow
def test_analyze_user_gains_and_scenario(tmp_path):
    sc = tmp_path / "s.json"
    sc.write_text(json.dumps({"start": [-10, 1], "target": [20, 0], "obstacles": [[5, 0]],
                              "name": "mine"}))
    out = tmp_path / "a"
    argv = ["analyze", "--k-eta", "3", "--k-zeta", "15", "--k-d", "4", "--k-g", "2.5",
            "--scenario", str(sc), "--quick", "--out", str(out)]
    assert main(argv) == 0
    data = json.loads((out / "report.json").read_text())
    assert "claims" not in data  # no paper comparison for user gains
    assert data["parameters"]["gains"]["k_zeta"] == 15.0
    assert data["scenarios"]["scenario"]["name"] == "mine"
    assert Path(out / "scenario_trajectory.png").exists()
