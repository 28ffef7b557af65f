"""Benchmark of the documented commands, end to end: the wall-clock time of each
``drake-grasp`` command and analysis script as the README and docs/ write it
(interpreter start, imports, figures and result files included), each run in a
fresh output folder (nothing resumed), repeated and reported as the median (with
min and max).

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

#: Each command as documented: a ``drake-grasp`` subcommand or an ``analysis/`` script and its
#: options, ``OUT`` standing for a fresh output folder.
COMMANDS = {
    "objects": ("objects", "--solids"),
    "estimate": ("estimate", "--object", "irregular_pentagon", "--contacts", "3", "--seed", "1", "--out", "OUT"),
    "estimate-square": ("estimate", "--object", "square", "--contacts", "2", "--seed", "1"),
    "estimate-regrasp": ("estimate", "--object", "trapezoid", "--contacts", "4", "--variant", "regrasp"),
    "experiment-estimator": ("experiment", "--variant", "published", "--skip-measures", "--out", "OUT"),
    "experiment-estimator-no-figures": ("experiment", "--variant", "published", "--skip-measures",
                                        "--skip-figures", "--out", "OUT"),
    "experiment": ("experiment", "--out", "OUT"),
    "figures": ("figures", "--out", "OUT"),
    "convexity": ("convexity", "--out", "OUT"),
    "reflex": ("reflex", "--out", "OUT"),
    "simulate": ("simulate", "--object", "irregular_pentagon", "--fingers", "2", "--out", "OUT"),
    "simulate-cube": ("simulate", "--object", "cube", "--fingers", "3"),
    "sweep": ("sweep", "--trials", "100", "--out", "OUT"),
    "spatial": ("experiment", "--objects", "solids", "--contacts", "3", "4", "--variant", "published", "improved",
                "--out", "OUT"),
    "hand-report": ("analysis/hand_grasp_report.py", "--out", "OUT/hand_grasp.json"),
    "sensitivity": ("analysis/convergence_sensitivity.py",),
    "docs-check": ("analysis/docs_results.py", "--check"),
}
#: What runs without naming commands: the ones of a minute or less.
QUICK = ("objects", "estimate", "estimate-square", "estimate-regrasp", "experiment-estimator", "experiment-estimator-no-figures",
         "convexity", "reflex", "simulate", "simulate-cube", "docs-check")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("commands", nargs="*", metavar="COMMAND",
                        help=f"commands to time (default: {' '.join(QUICK)}); all: {' '.join(COMMANDS)}")
    parser.add_argument("--repeat", type=int, default=3, help="runs of each command (default 3)")
    return parser


def time_command(arguments) -> float:
    """Seconds of wall-clock time of one run of ``ARGUMENTS`` (a subcommand of ``drake-grasp`` or
    an ``analysis/`` script and its options) in a fresh output folder."""
    with tempfile.TemporaryDirectory() as folder:
        out = str(Path(folder) / "out")
        arguments = [a.replace("OUT", out) if a.startswith("OUT") else a for a in arguments]
        if arguments[0].startswith("analysis/"):
            command = [sys.executable, str(ROOT / arguments[0]), *arguments[1:]]
        else:
            command = [sys.executable, "-m", "drake_grasp.cli", *arguments]
        env = dict(os.environ, PYTHONPATH=str(ROOT), MPLBACKEND="Agg")
        started = time.perf_counter()
        subprocess.run(command, check=True, env=env, cwd=ROOT, stdout=subprocess.DEVNULL,
                       stderr=subprocess.DEVNULL)
        return time.perf_counter() - started


def shown(arguments) -> str:
    """The command as the docs write it (without its output folder)."""
    words = [a for a in arguments if not a.startswith("OUT") and a != "--out"]
    program = ".venv/bin/python" if words[0].startswith("analysis/") else ".venv/bin/drake-grasp"
    return " ".join([program, *words])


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
        print(f"{shown(COMMANDS[name])}: median {medians[name]:.1f} s wall of {args.repeat} run(s) "
              f"(min {min(seconds):.1f}, max {max(seconds):.1f})", flush=True)
    return medians


if __name__ == "__main__":
    main()
