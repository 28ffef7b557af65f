"""Benchmark of the Table 1 experiment: wall time and memory of the full run
(10 objects x n = 2, 3, 4 x 100 trials, published composition, no measures),
the time per trial-step beside the paper's 1.8 ms per 4-contact step, the
time of the measures and baselines for all 3000 trials and, with ``--solids``,
the experiment on solids (15 solids x n = 3, 4, published and improved, measures
and exact-metric descent).

Prints the figures; asserts nothing (speed goals are not tests).
"""

from __future__ import annotations

import argparse
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))


def _peak_rss_mb() -> float:
    own = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    children = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    return max(own, children) / 1024.0


def time_estimator_run(jobs: int, repeat: int, trials: int):
    from drake_grasp.experiments.runner import ExperimentConfig, run_experiment

    config = ExperimentConfig(variants=("published",), measures=False, trials=trials)
    best = None
    for _ in range(repeat):
        started = time.perf_counter()
        results = run_experiment(config, jobs=jobs)
        elapsed = time.perf_counter() - started
        best = elapsed if best is None else min(best, elapsed)
    steps = sum(record["steps"] for record in results["trials"])
    return best, steps, len(results["trials"])


def time_single_step(repeat: int = 2000) -> float:
    """Median time of one control step of one 4-contact trial (unbatched), seconds."""
    import numpy as np

    from drake_grasp.model.composition import make_composition
    from drake_grasp.model.behaviours import wrench_closure_step
    from drake_grasp.geometry.catalog import get_object

    obj = get_object("irregular_pentagon")
    psi = np.array([[[0.3], [1.9], [3.4], [5.0]]])
    composition = make_composition("published")
    samples = []
    for _ in range(repeat):
        started = time.perf_counter()
        wrench_closure_step(obj, psi, np.zeros(3), 0.1, composition)
        samples.append(time.perf_counter() - started)
    return float(np.median(samples))


def time_cli(jobs: int, trials: int) -> float:
    with tempfile.TemporaryDirectory() as folder:
        env = dict(os.environ, PYTHONPATH=str(ROOT), MPLBACKEND="Agg")
        started = time.perf_counter()
        subprocess.run([sys.executable, "-m", "drake_grasp.cli", "experiment", "--variant", "published",
                        "--skip-measures", "--skip-figures", "--quiet", "--jobs", str(jobs), "--trials",
                        str(trials), "--out", folder],
                       check=True, env=env, stdout=subprocess.DEVNULL)
        return time.perf_counter() - started


def time_measures(jobs: int, variants, trials: int):
    from drake_grasp.experiments.runner import ExperimentConfig, run_experiment

    config = ExperimentConfig(variants=tuple(variants), measures=True, trials=trials)
    started = time.perf_counter()
    results = run_experiment(config, jobs=jobs)
    elapsed = time.perf_counter() - started
    stages = {}
    for timing in results["timings"].values():
        for stage, seconds in timing.items():
            stages[stage] = stages.get(stage, 0.0) + seconds
    return elapsed, stages


def time_solids(jobs: int, trials: int):
    from drake_grasp.experiments.spatial import SpatialExperimentConfig, run_spatial_experiment

    config = SpatialExperimentConfig(variants=("published", "improved"), trials=trials)
    started = time.perf_counter()
    results = run_spatial_experiment(config, jobs=jobs)
    return time.perf_counter() - started, len(results["trials"])


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeat", type=int, default=3, help="repeats of the estimator run (best is kept)")
    parser.add_argument("--skip-measures", action="store_true", help="do not time the measures and baselines")
    parser.add_argument("--trials", type=int, default=100, help="trials per object and n (100: Table 1)")
    parser.add_argument("--solids", action="store_true", help="also time the experiment on solids")
    return parser


def main(argv=None):
    args = build_parser().parse_args(argv)

    print(f"machine: {os.cpu_count()} cores, load average {os.getloadavg()[0]:.2f}")
    for jobs in (1, 2):
        seconds, steps, trials = time_estimator_run(jobs, args.repeat, args.trials)
        print(f"Table 1 run, published, no measures, {jobs} process(es): {seconds:.3f} s wall for {trials} trials, "
              f"{steps} trial-steps -> {1e6 * seconds / steps:.2f} us per trial-step (batched over {args.trials} trials)")
    print(f"peak memory so far: {_peak_rss_mb():.0f} MB")
    single = time_single_step()
    print(f"one control step of one 4-contact trial (unbatched, math core): {1e3 * single:.3f} ms "
          f"(paper: 1.8 ms on a SPARCstation 2)")
    for jobs in (1, 2):
        print(f"drake-grasp experiment --variant published --skip-measures --skip-figures --jobs {jobs}: "
              f"{time_cli(jobs, args.trials):.2f} s wall (process start, imports and results.json included)")
    if not args.skip_measures:
        for variants in (("published",), ("published", "improved")):
            seconds, stages = time_measures(2, variants, args.trials)
            estimator = sum(stages.get(v, 0.0) for v in variants)
            detail = ", ".join(f"{k} {v:.1f} s" for k, v in stages.items())
            print(f"measures + baselines, {30 * args.trials} starts, variants {'+'.join(variants)}, 2 processes: "
                  f"{seconds:.1f} s wall, of which the estimator runs {estimator:.1f} s of the "
                  f"{sum(stages.values()):.1f} s summed over the stages ({detail})")
    if args.solids:
        seconds, trials = time_solids(2, args.trials)
        print(f"experiment on solids (published + improved, measures and descent, n = 3 4), 2 processes: "
              f"{seconds:.1f} s wall for {trials} trials")
    print(f"peak memory: {_peak_rss_mb():.0f} MB (largest of this process and its workers)")


if __name__ == "__main__":
    main()
