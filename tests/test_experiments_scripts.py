"""The analysis scripts run (tiny budgets) and print their figures."""

import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _script(name, *args):
    env = dict(os.environ, MPLBACKEND="Agg")
    done = subprocess.run([sys.executable, str(ROOT / "analysis" / name), *args], capture_output=True, text=True,
                          env=env, timeout=300)
    assert done.returncode == 0, done.stderr
    return done.stdout


def test_bench_experiment_prints_the_time_per_trial_step():
    out = _script("bench_experiment.py", "--trials", "2", "--repeat", "1", "--skip-measures")
    assert "us per trial-step" in out and "paper: 1.8 ms" in out and "peak memory" in out
    assert "(batched over 2 trials)" in out and "100 trials" not in out


def test_bench_step_says_which_targets_it_met_and_which_it_missed():
    import importlib.util

    spec = importlib.util.spec_from_file_location("bench_step", ROOT / "analysis" / "bench_step.py")
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    report = bench.target_report({"Diagram": 168.0, "math core": 20.0, "batched": 0.31})
    assert report == ["Diagram <= 60 us: 168 us, missed", "math core <= 20 us: 20 us, met",
                      "batched <= 0.5 us: 0.31 us, met"]


def test_convergence_sensitivity_prints_a_row_per_setting():
    out = _script("convergence_sensitivity.py", "--trials", "2", "--gains", "0.1", "0.2", "--tolerances", "1e-3")
    rows = [line for line in out.splitlines() if line.startswith("| 0.")]
    assert len(rows) == 2


def test_bench_regrasp_prints_rates_steps_relocations_and_the_wall_time():
    out = _script("bench_regrasp.py", "--trials", "2", "--objects", "square", "--solids", "cube",
                  "--planar-contacts", "2", "--solid-contacts", "4", "--jobs", "1", "--skip-figures")
    assert "whole run:" in out and "CPU seconds" in out and "relocations per trial" in out
    assert "| square | 2 |" in out and "| cube | 4 |" in out
