"""Benchmark: the time of one control step of the grasp estimator.

Prints, for 2, 3 and 4 contacts, the median time of one control step
(a) through the estimator Diagram advanced by Drake's Simulator (one periodic
update = one step, loggers attached), (b) calling the math core directly
(one ``wrench_closure_step`` and the update), and (c) a batched float call
over 1000 configurations (time per configuration). The paper reports 1.8 ms
per 4-contact step on a SPARCstation 2.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

from drake_grasp.model.behaviours import wrench_closure_step
from drake_grasp.systems.diagrams import build_estimator_diagram
from drake_grasp.model.estimation_types import EstimatorParameters, random_contact_configuration
from drake_grasp.geometry.catalog import get_object

PAPER_MS_PER_4_CONTACT_STEP = 1.8
#: The targets of one 4-contact control step, us: the Diagram, the math core, batched per configuration.
TARGETS_US = {"Diagram": 60.0, "math core": 20.0, "batched": 0.5}


def diagram_step_times(obj, theta0, steps):
    from pydrake.systems.analysis import Simulator

    # A tolerance of zero never triggers convergence: every step does the full work.
    parameters = EstimatorParameters(tolerance=1e-300, max_steps=steps + 10)
    handles = build_estimator_diagram(obj, theta0, parameters)
    simulator = Simulator(handles.diagram)
    simulator.Initialize()
    times = []
    for k in range(steps):
        start = time.perf_counter()
        simulator.AdvanceTo(float(k + 1))
        times.append(time.perf_counter() - start)
    return times


def core_step_times(obj, psi, steps):
    """Times of ``steps`` successive control steps of the math core from ``psi`` ((n, 1) or (batch, n, 1))."""
    parameters = EstimatorParameters()
    composition = parameters.composition()
    task = parameters.task_wrench_for(obj)
    times = []
    for _ in range(steps):
        start = time.perf_counter()
        result = wrench_closure_step(obj, psi, task, parameters.gain, composition, parameters.floor)
        psi = psi + result.step
        times.append(time.perf_counter() - start)
    return times


def direct_step_times(obj, theta0, steps):
    return core_step_times(obj, np.asarray(theta0, dtype=float)[:, None], steps)


def batched_time_per_configuration(obj, n, batch, repeats, rng):
    psi = random_contact_configuration(obj, n, rng, batch)
    return statistics.median(core_step_times(obj, psi, repeats)) / batch


def target_report(measured: dict) -> list:
    """One phrase per target of :data:`TARGETS_US`: the target, the time measured, met or missed."""
    return [f"{name} <= {target:g} us: {measured[name]:.3g} us, {'met' if measured[name] <= target else 'missed'}"
            for name, target in TARGETS_US.items()]


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--object", default="irregular_pentagon")
    parser.add_argument("--steps", type=int, default=2000, help="steps timed per measurement")
    parser.add_argument("--batch", type=int, default=1000)
    return parser


def main(argv=None):
    args = build_parser().parse_args(argv)
    obj = get_object(args.object)
    rng = np.random.default_rng(0)
    print(f"one control step of the grasp estimator on {obj.display_name} (median over {args.steps} steps)")
    print(f"{'contacts':>8s} {'Diagram+Simulator':>18s} {'math core':>10s} {'batched/config':>15s}")
    for n in (2, 3, 4):
        theta0 = random_contact_configuration(obj, n, rng)[:, 0]
        diagram = statistics.median(diagram_step_times(obj, theta0, args.steps)) * 1e6
        direct = statistics.median(direct_step_times(obj, theta0, args.steps)) * 1e6
        batched = batched_time_per_configuration(obj, n, args.batch, 50, rng) * 1e6
        print(f"{n:8d} {diagram:15.1f} us {direct:7.1f} us {batched:12.3f} us")
    measured = {"Diagram": diagram, "math core": direct, "batched": batched}  # the 4 contacts' row
    print("targets (4 contacts): " + "; ".join(target_report(measured)))
    print(f"paper: {PAPER_MS_PER_4_CONTACT_STEP} ms per 4-contact step (SPARCstation 2) = "
          f"{PAPER_MS_PER_4_CONTACT_STEP * 1000:.0f} us")


if __name__ == "__main__":
    main()
