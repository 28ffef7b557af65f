"""Benchmark of the documented commands, end to end: the wall-clock time of each
``drake-grasp`` command as the README and docs/ write it (interpreter start,
imports, figures and result files included), each run in a fresh output folder
(nothing resumed), repeated and reported as the median (with min and max).

    .venv/bin/python analysis/bench_commands.py                      # the quick commands, 3 runs each
    .venv/bin/python analysis/bench_commands.py experiment sweep --repeat 1

Prints figures; asserts nothing (speed goals are not tests).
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

#: Each command as documented, ``OUT`` standing for a fresh output folder.
COMMANDS = {
    "objects": ("objects",),
    "estimate": ("estimate", "--object", "irregular_pentagon", "--contacts", "3", "--seed", "1", "--out", "OUT"),
    "experiment-estimator": ("experiment", "--variant", "published", "--skip-measures", "--out", "OUT"),
    "experiment-estimator-no-figures": ("experiment", "--variant", "published", "--skip-measures",
                                        "--skip-figures", "--out", "OUT"),
    "experiment": ("experiment", "--out", "OUT"),
    "figures": ("figures", "--out", "OUT"),
    "convexity": ("convexity", "--out", "OUT"),
    "reflex": ("reflex", "--out", "OUT"),
    "simulate": ("simulate", "--object", "irregular_pentagon", "--fingers", "2", "--out", "OUT", "--quiet"),
    "sweep": ("sweep", "--trials", "100", "--out", "OUT"),
    "spatial": ("experiment", "--objects", "solids", "--contacts", "3", "4", "--variant", "published", "improved",
                "--out", "OUT"),
}
#: What runs without naming commands: the ones of a minute or less.
QUICK = ("objects", "estimate", "experiment-estimator", "experiment-estimator-no-figures", "convexity", "reflex",
         "simulate")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("commands", nargs="*", metavar="COMMAND",
                        help=f"commands to time (default: {' '.join(QUICK)}); all: {' '.join(COMMANDS)}")
    parser.add_argument("--repeat", type=int, default=3, help="runs of each command (default 3)")
    return parser


def time_command(arguments) -> float:
    """Seconds of wall-clock time of one ``drake-grasp ARGUMENTS`` in a fresh output folder."""
    with tempfile.TemporaryDirectory() as folder:
        command = [sys.executable, "-m", "drake_grasp.cli",
                   *(str(Path(folder) / "out") if a == "OUT" else a for a in arguments)]
        env = dict(os.environ, PYTHONPATH=str(ROOT), MPLBACKEND="Agg")
        started = time.perf_counter()
        subprocess.run(command, check=True, env=env, cwd=folder, stdout=subprocess.DEVNULL,
                       stderr=subprocess.DEVNULL)
        return time.perf_counter() - started


def main(argv=None) -> dict:
    parser = build_parser()
    args = parser.parse_args(argv)
    unknown = [name for name in args.commands if name not in COMMANDS]
    if unknown:
        parser.error(f"unknown command {unknown[0]!r}; choose from {', '.join(COMMANDS)}")
    if args.repeat < 1:
        parser.error("--repeat must be at least 1")
    print(f"machine: {os.cpu_count()} cores, load average {os.getloadavg()[0]:.2f}")
    medians = {}
    for name in args.commands or QUICK:
        seconds = [time_command(COMMANDS[name]) for _ in range(args.repeat)]
        medians[name] = statistics.median(seconds)
        shown = " ".join(a for a in COMMANDS[name] if a not in ("--out", "OUT"))
        print(f"drake-grasp {shown}: median {medians[name]:.1f} s wall of {args.repeat} run(s) "
              f"(min {min(seconds):.1f}, max {max(seconds):.1f})", flush=True)
    return medians


if __name__ == "__main__":
    main()
