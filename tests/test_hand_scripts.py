"""The hand's analysis scripts run with tiny budgets and print their figures."""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _script(name, *args, cache=None):
    env = dict(os.environ, MPLBACKEND="Agg")
    if cache is not None:
        env["DRAKE_GRASP_CACHE"] = str(cache)
    done = subprocess.run([sys.executable, str(ROOT / "analysis" / name), *args], capture_output=True, text=True,
                          env=env, timeout=300)
    assert done.returncode == 0, done.stderr
    return done.stdout


def test_bench_hand_prints_the_model_build_and_load_times():
    out = _script("bench_hand.py", "--skip-loop", "--skip-reflex")
    lines = [line for line in out.splitlines() if line.startswith("max-manipulability model")]
    assert len(lines) == 2 and all("build" in line and "load from cache" in line for line in lines)


def test_hand_grasp_report_writes_a_row_per_run_and_resumes(tmp_path):
    out_file = tmp_path / "hand.json"
    arguments = ["--objects", "square", "--fingers", "2", "--squeeze", "internal", "--out", str(out_file)]
    out = _script("hand_grasp_report.py", *arguments)
    rows = json.loads(out_file.read_text())
    assert len(rows) == 1 and rows[0]["object"] == "square" and rows[0]["squeeze_direction"] == "internal"
    assert "held 1/1" in out or "held 0/1" in out
    # Resumed, the run is not repeated.
    again = _script("hand_grasp_report.py", *arguments, "--resume")
    assert json.loads(out_file.read_text()) == rows
    assert again.count("square") == 1


def test_reflex_registration_prints_the_final_angles_and_the_gradient(tmp_path):
    out_file = tmp_path / "registration.json"
    out = _script("reflex_registration.py", "--sections", "scenario", "gradient", "--angles", "0", "--ascents",
                  "newton", "--json", str(out_file))
    tables = json.loads(out_file.read_text())
    rows = tables["scenario"]
    assert [(row["angle_deg"], row["label"]) for row in rows] == [(0.0, "this hand/arm"),
                                                                    (0.0, "this hand/arm, waist free")]
    for row in rows:
        assert row["settled"] and row["m_sys_after"] > row["m_sys_before"]
        assert row["registration_angle_after_deg"] == pytest.approx(
            row["palm_plane_pitch_after_deg"] - row["model_plane_tilt_deg"])
    assert len(tables["gradient"]["digits"]) == 4 and "turns the palm by" in out
