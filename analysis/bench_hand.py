"""Benchmarks of the hand/arm: the max-manipulability model (build and
cache-load times), the inclined-plane reflex (Fig 12-13) and the closed-loop
simulation of the grasp in the loop (real-time factor), in the plane and in
space (--spatial: solids, contacts (theta, phi), perturbations along and
about every axis).

The real-time factor is simulated time over the time the run took, both
wall-clock and the process's CPU time (one core; the CPU figure does not
count time the process spent waiting for other processes on a busy
machine). Prints figures and, for the loop, the smallest and the median CPU
real-time factor of the full runs; asserts nothing (speed goals are not
tests).

    python analysis/bench_hand.py [--objects irregular_pentagon square] [--fingers 2 3 4] [--skip-loop]
    python analysis/bench_hand.py --spatial [--objects cube octahedron ...] --skip-reflex --skip-models
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import tempfile
import time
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


def bench_reflex() -> None:
    from drake_grasp.hand.scenarios import INCLINED_PLANE_REFLEX, run_inclined_plane

    for ascent in ("newton", "gradient"):
        start, cpu = time.perf_counter(), time.process_time()
        result = run_inclined_plane(reflex=dataclasses.replace(INCLINED_PLANE_REFLEX, ascent=ascent),
                                    max_duration=60.0)
        report = result.to_dict()
        print(f"inclined plane, {ascent:8s} ascent: {report['steps']:4d} steps "
              f"({'settled' if report['settled'] else 'budget spent'}) in {time.perf_counter() - start:5.2f} s "
              f"(CPU {time.process_time() - cpu:5.2f} s); palm-plane angle {report['palm_plane_angle_before_deg']:.1f} "
              f"-> {report['palm_plane_angle_after_deg']:.2f} deg, M_sys {report['m_sys_before']:.4e} -> "
              f"{report['m_sys_after']:.4e}, drift {report['fingertip_drift_mm']:.1e} mm")


def bench_loop(objects, fingers, formation: bool = True) -> list:
    """Run each object with each number of fingers, formation only (unless ``formation`` is
    False) and with the squeeze, the hold and the perturbations; print the real-time factors.

    Returns:
        the CPU real-time factors of the full runs.
    """
    from drake_grasp.hand.grasp import run_grasp
    from drake_grasp.hand.grasp_parameters import GraspParameters

    grasp = GraspParameters()
    plant = grasp.plant_config
    print(f"closed loop: plant time step {plant.time_step * 1000:g} ms, {plant.contact_model}, "
          f"{plant.discrete_contact_approximation}; estimator and reflex every {grasp.control_period * 1000:g} ms")
    factors = []
    for name in objects:
        for n in fingers:
            shown = ""
            if formation:
                formed = run_grasp(name, n, test_hold=False)
                shown = (f"formation {formed.timing.simulated_time:5.2f} s simulated, real-time factor "
                         f"{formed.timing.real_time_factor:5.2f} (CPU {formed.timing.cpu_real_time_factor:5.2f}); ")
            full = run_grasp(name, n, test_hold=True)
            factors.append(full.timing.cpu_real_time_factor)
            print(f"  {name:24s} {n} fingers: {shown}with squeeze, hold and perturbations "
                  f"{full.timing.simulated_time:5.2f} s, {full.timing.real_time_factor:5.2f} (CPU {full.timing.cpu_real_time_factor:5.2f}) "
                  f"(goal >= 1)", flush=True)
    if factors:
        print(f"CPU real-time factor of the full runs: min {min(factors):.2f}, median "
              f"{sorted(factors)[len(factors) // 2]:.2f} over {len(factors)} runs")
    return factors


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--objects", nargs="+", default=None,
                        help="objects of the loop (default: irregular_pentagon square; with --spatial: cube "
                             "octahedron sphere prism_irregular_pentagon)")
    parser.add_argument("--fingers", nargs="+", type=int, default=[2, 3, 4])
    parser.add_argument("--spatial", action="store_true", help="the 3-D loop on solids, full runs only")
    parser.add_argument("--skip-loop", action="store_true")
    parser.add_argument("--skip-reflex", action="store_true")
    parser.add_argument("--skip-models", action="store_true")
    return parser


def main(argv=None) -> None:
    args = build_parser().parse_args(argv)
    if not args.skip_models:
        bench_models()
    if not args.skip_reflex:
        bench_reflex()
    if not args.skip_loop:
        objects = args.objects or (["cube", "octahedron", "sphere", "prism_irregular_pentagon"] if args.spatial
                                   else ["irregular_pentagon", "square"])
        bench_loop(objects, args.fingers, formation=not args.spatial)


if __name__ == "__main__":
    main()
