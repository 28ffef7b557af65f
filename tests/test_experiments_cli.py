"""The experiment, sweep and figures commands: files, JSON, one-line errors."""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from cluster_helpers import run_command as _run

ROOT = Path(__file__).resolve().parents[1]


def test_experiment_writes_results_tables_and_figures(tmp_path, capsys):
    status, out, err = _run(["experiment", "--objects", "regular_pentagon", "--contacts", "2", "--trials", "3",
                             "--out", str(tmp_path), "--json", "--quiet"], capsys)
    assert status == 0, err
    summary = json.loads(out)
    assert summary["complete"] and summary["trials"] == 6
    for name in ("results.json", "table1.csv", "table1.md", "measures.csv", "measures.md", "grasp_types.md",
                 "fig02_square_force_model.png", "fig09_grasp_types_published.png",
                 "fig09_grasp_types_improved.png", "fig10_step_histograms.png", "fig20_luce_sigma.png"):
        assert (tmp_path / name).stat().st_size > 0, name
    results = json.loads((tmp_path / "results.json").read_text())
    assert results["objects"][0]["name"] == "regular_pentagon" and len(results["objects"][0]["vertices"]) == 5
    record = results["trials"][0]
    for key in ("object", "contacts", "theta_initial", "theta_final", "steps", "converged", "epsilon"):
        assert key in record
    assert {r["variant"] for r in results["trials"]} == {"published", "improved"}
    assert not list(tmp_path.glob(".*.tmp"))  # no temporary files left


def test_experiment_skip_measures_runs_the_estimator_alone(tmp_path, capsys):
    status, out, err = _run(["experiment", "--objects", "square", "--contacts", "2", "3", "--trials", "2",
                             "--variant", "published", "--skip-measures", "--skip-figures", "--out",
                             str(tmp_path), "--quiet"], capsys)
    assert status == 0, err
    assert "| Square | 2 |" in out and "| Square | 3 |" in out
    results = json.loads((tmp_path / "results.json").read_text())
    assert results["baselines"] == [] and "equilibrium" not in results["trials"][0]
    assert not (tmp_path / "measures.md").exists()
    assert not list(tmp_path.glob("*.png"))


def test_a_stale_results_file_of_other_settings_is_removed(tmp_path, capsys):
    (tmp_path / "results.json").write_text(json.dumps({"complete": True, "config": {"seed": 99}}))
    status, _, err = _run(["experiment", "--objects", "square", "--contacts", "2", "--trials", "1",
                           "--skip-measures", "--skip-figures", "--out", str(tmp_path), "--quiet"], capsys)
    assert status == 0, err
    assert json.loads((tmp_path / "results.json").read_text())["config"]["seed"] == 0


@pytest.mark.parametrize("args,needle", [
    (["--objects", "dodecagon"], "unknown object"),
    (["--contacts", "0"], "contacts"),
    (["--trials", "0"], "trials"),
    (["--variant", "bogus"], "variant"),
    (["--jobs", "0"], "jobs"),
    (["--contacts", "two"], "invalid int"),
])
def test_bad_experiment_arguments_get_one_line(args, needle, tmp_path, capsys):
    status, out, err = _run(["experiment", *args, "--out", str(tmp_path), "--quiet"], capsys)
    assert status == 2
    assert err.count("\n") == 1 and needle in err and "Traceback" not in err


def test_an_unwritable_output_folder_gets_one_line(tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    status, _, err = _run(["experiment", "--objects", "square", "--trials", "1", "--out", str(blocker / "sub"),
                           "--quiet"], capsys)
    assert status == 2 and err.count("\n") == 1 and "output folder" in err


def test_sweep_scores_each_point_and_resumes(tmp_path, capsys):
    args = ["sweep", "--objects", "square", "circle", "--contacts", "2", "--trials", "3", "--r", "0.01", "0",
            "--theta", "0", "-0.7853981633974483", "--sigma", "500", "--out", str(tmp_path), "--json", "--quiet"]
    status, out, err = _run(args, capsys)
    assert status == 0, err
    summary = json.loads(out)
    assert summary["points"] == 4 and summary["published_rank"] >= 1
    sweep = json.loads((tmp_path / "sweep.json").read_text())
    for point in sweep["points"]:
        assert 0 <= point["worst_score"] <= point["average_score"] <= 1
        assert point["worst_score"] == min(point["scores"].values())
    published = sweep["published"]
    assert published["scores"]["circle"] == 0.0  # the published surface stalls on the circle
    assert (tmp_path / "luce_sweep.png").stat().st_size > 0
    status, out, _ = _run(args, capsys)
    assert status == 0 and json.loads((tmp_path / "sweep.json").read_text())["resumed_points"] == 4


def test_sweep_rejects_a_bad_angle(tmp_path, capsys):
    status, _, err = _run(["sweep", "--theta", "north", "--out", str(tmp_path)], capsys)
    assert status == 2 and "angle" in err and err.count("\n") == 1


def test_figures_regenerates_from_results(tmp_path, capsys):
    status, _, err = _run(["experiment", "--objects", "irregular_pentagon", "--contacts", "2", "--trials", "2",
                           "--skip-measures", "--skip-figures", "--out", str(tmp_path), "--quiet"], capsys)
    assert status == 0, err
    status, out, err = _run(["figures", "--out", str(tmp_path), "--json", "--quiet"], capsys)
    assert status == 0, err
    figures = json.loads(out)["figures"]
    assert {"fig02_square_force_model", "fig03_square_first_harmonic", "fig04_circle_three_contacts",
            "fig06_decision_surface", "fig07_square_dynamics", "fig09_grasp_types_published",
            "fig10_step_histograms", "fig18_luce_theta", "fig19_luce_r", "fig20_luce_sigma"} <= set(figures)
    for path in figures.values():
        assert Path(path).stat().st_size > 10000


def test_figures_rejects_an_incomplete_results_file(tmp_path, capsys):
    (tmp_path / "partial.json").write_text(json.dumps({"complete": False}))
    status, _, err = _run(["figures", "--out", str(tmp_path), "--results", str(tmp_path / "partial.json")], capsys)
    assert status == 2 and "complete" in err


def test_the_progress_bar_stays_off_when_stderr_is_not_a_terminal(tmp_path):
    env = dict(os.environ, PYTHONPATH=str(ROOT), MPLBACKEND="Agg")
    done = subprocess.run([sys.executable, "-m", "drake_grasp.cli", "experiment", "--objects", "square",
                           "--contacts", "2", "--trials", "2", "--skip-measures", "--skip-figures", "--out",
                           str(tmp_path)], capture_output=True, text=True, env=env, timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stderr == ""
