"""Benchmark of the figures of a default ``experiment`` run: the whole command with its
figures against the same command with ``--skip-figures`` (the goal: at most 1.5 times),
each run a new process writing into a new folder, medians of ``--repeat`` runs.

The figures that depend on the code alone (Fig 2-4, 6, 7, 18-20) are drawn once per version
of the code and reused (the figure cache): "first run" draws them all (an empty cache),
"later runs" reuse them (a cache filled by a first run).

    python analysis/bench_figures.py [--repeat 5] [--jobs 2] [-- EXTRA EXPERIMENT OPTIONS]
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
COMMAND = ["experiment", "--variant", "published", "--skip-measures", "--quiet"]


def time_command(arguments, cache: Path | None) -> float:
    """Seconds of one ``drake-grasp`` process into a new folder (``cache``: the figure cache, None: empty)."""
    with tempfile.TemporaryDirectory() as folder:
        env = dict(os.environ, PYTHONPATH=str(ROOT), MPLBACKEND="Agg",
                   DRAKE_GRASP_FIGURE_CACHE=str(cache if cache is not None else Path(folder) / "cache"))
        started = time.perf_counter()
        subprocess.run([sys.executable, "-m", "drake_grasp.cli", *arguments, "--out", str(Path(folder) / "out")],
                       env=env, cwd=folder, check=True, stdout=subprocess.DEVNULL, timeout=600)
        return time.perf_counter() - started


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeat", type=int, default=5, help="runs of each command (default 5)")
    parser.add_argument("--jobs", type=int, default=2, help="worker processes (default 2)")
    parser.add_argument("extra", nargs="*", help="more options of the experiment command (after --)")
    return parser


def main(argv=None) -> None:
    args = build_parser().parse_args(argv)
    command = [*COMMAND, "--jobs", str(args.jobs), *args.extra]
    with tempfile.TemporaryDirectory() as cache_folder:
        cache = Path(cache_folder)
        time_command(command, cache)  # warm-up (fills the cache)
        runs = {"skip": [], "first": [], "later": []}
        for _ in range(args.repeat):  # interleaved, so that a drift of the machine's speed hits all alike
            runs["skip"].append(time_command([*command, "--skip-figures"], cache))
            runs["first"].append(time_command(command, None))
            runs["later"].append(time_command(command, cache))
    median = {name: statistics.median(values) for name, values in runs.items()}
    print(f"drake-grasp {' '.join(command)}: medians of {args.repeat} runs")
    print(f"  --skip-figures:               {median['skip']:6.2f} s")
    print(f"  with figures, first run:      {median['first']:6.2f} s  ({median['first'] / median['skip']:.2f} x)")
    print(f"  with figures, later runs:     {median['later']:6.2f} s  ({median['later'] / median['skip']:.2f} x)")
    print("  goal: at most 1.5 x")


if __name__ == "__main__":
    main()
