"""Benchmark of the execution layer: the Luce sweep at 1,000 trials per point on a Dask
``LocalCluster`` of this machine (``--scheduler local``, ``--jobs`` workers) and in ``--jobs``
local worker processes against one process, with the speed-ups (the goal is at least 1.8 on
2 cores).

The default is the sweep's whole grid (120 points x 10 objects x n = 2, 3, 4); ``--r``,
``--theta`` and ``--sigma`` take a smaller one. The runs must score every point alike
(checked). Prints the figures and the load average; asserts nothing (speed goals are not tests).

    python analysis/bench_cluster.py [--trials 1000] [--jobs 2] [--r 0 0.01 ...] [--theta 0 ...] [--sigma 500 ...]
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))


def time_sweep(config, **where) -> tuple:
    """``(seconds, sweep)`` of one whole sweep (nothing resumed), run where ``where`` says."""
    from drake_grasp.experiments.sweep import run_sweep

    started = time.perf_counter()
    sweep = run_sweep(config, **where)
    return time.perf_counter() - started, sweep


def build_parser() -> argparse.ArgumentParser:
    from drake_grasp.experiments.sweep import DEFAULT_R, DEFAULT_SIGMA, DEFAULT_THETA

    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--trials", type=int, default=1000, help="trials per object and n (default 1000)")
    parser.add_argument("--jobs", type=int, default=2, help="workers of the local cluster (default 2)")
    parser.add_argument("--r", nargs="+", type=float, default=list(DEFAULT_R))
    parser.add_argument("--theta", nargs="+", type=float, default=list(DEFAULT_THETA))
    parser.add_argument("--sigma", nargs="+", type=float, default=list(DEFAULT_SIGMA))
    parser.add_argument("--objects", nargs="+", default=None, help="default: the catalog")
    return parser


def main(argv=None) -> None:
    from drake_grasp.experiments.sweep import SweepConfig

    args = build_parser().parse_args(argv)
    options = {"r_values": tuple(args.r), "theta_values": tuple(args.theta), "sigma_values": tuple(args.sigma),
               "trials": args.trials}
    if args.objects:
        options["objects"] = tuple(args.objects)
    config = SweepConfig(**options)
    points = len(config.points())
    print(f"Luce sweep: {points} points x {len(config.objects)} objects x n = "
          f"{' '.join(map(str, config.contacts))} x {config.trials} trials; {os.cpu_count()} cores")
    one, reference = time_sweep(config, jobs=1)
    print(f"one process:                  {one:8.1f} s")
    cluster, sweep = time_sweep(config, jobs=args.jobs, scheduler="local")
    print(f"--scheduler local, {args.jobs} workers: {cluster:8.1f} s")
    processes, local = time_sweep(config, jobs=args.jobs)
    print(f"--jobs {args.jobs} (worker processes): {processes:8.1f} s")
    same = sweep["points"] == reference["points"] == local["points"]
    print(f"speed-up {one / cluster:.2f} with --scheduler local, {one / processes:.2f} with --jobs {args.jobs} "
          f"(goal >= 1.8 on 2 cores); every point scored alike: {same}; load average "
          + " ".join(f"{x:.2f}" for x in os.getloadavg()))


if __name__ == "__main__":
    main()
