"""Benchmarks of the hand/arm: the max-manipulability model (build and
cache-load times) and the closed-loop simulation (real-time factor).

Prints figures; asserts nothing (speed goals are not tests).

    python analysis/bench_hand.py [--objects irregular_pentagon square] [--fingers 2 4]
"""

from __future__ import annotations

import argparse
import tempfile
import time
import sys
from pathlib import Path

try:  # the package installed, or this source tree
    import drake_grasp  # noqa: F401
except ImportError:  # pragma: no cover
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))


def bench_models() -> None:
    from drake_grasp.hand.kinematics import DigitKinematics
    from drake_grasp.hand.manipulability import load_or_build_max_manipulability_model
    from drake_grasp.hand.parameters import default_parameters

    hand = default_parameters().hand
    digits = {"finger": DigitKinematics.from_finger_parameters(hand.finger),
              "thumb": DigitKinematics.from_thumb_parameters(hand.thumb)}
    with tempfile.TemporaryDirectory() as directory:
        for name, digit in digits.items():
            start = time.perf_counter()
            model = load_or_build_max_manipulability_model(digit, directory=Path(directory))
            built = time.perf_counter() - start
            start = time.perf_counter()
            load_or_build_max_manipulability_model(digit, directory=Path(directory))
            loaded = time.perf_counter() - start
            cells = int((model.index == model.index).sum())
            print(f"max-manipulability model, {name:6s}: build {built:6.2f} s (goal <= 30 s), "
                  f"load from cache {loaded * 1000:6.1f} ms (goal <= 1 s), {cells} cells reached")


def bench_loop(objects, fingers) -> None:
    from drake_grasp.hand.grasp import run_grasp

    for name in objects:
        for n in fingers:
            start = time.perf_counter()
            estimation = run_grasp(name, n, test_hold=False)
            full = run_grasp(name, n, test_hold=True)
            print(f"closed loop {name:20s} {n} fingers: estimation phase {estimation.simulated_time:5.2f} s "
                  f"simulated in {estimation.wall_time:5.2f} s -> real-time factor {estimation.real_time_factor:5.2f}; "
                  f"with squeeze, hold and perturbations {full.simulated_time:5.2f} s in {full.wall_time:5.2f} s "
                  f"-> {full.real_time_factor:5.2f} (goal >= 1); total {time.perf_counter() - start:5.1f} s")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--objects", nargs="+", default=["irregular_pentagon", "square"])
    parser.add_argument("--fingers", nargs="+", type=int, default=[2, 3, 4])
    parser.add_argument("--skip-loop", action="store_true")
    args = parser.parse_args()
    bench_models()
    if not args.skip_loop:
        bench_loop(args.objects, args.fingers)


if __name__ == "__main__":
    main()
