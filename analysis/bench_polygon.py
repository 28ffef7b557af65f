"""Benchmark: how long a polygon of many vertices takes before its estimate's first step.

For polygons of N vertices -- the regular N-gon (every rotation and reflection is a
symmetry: the worst case of the symmetry search, whose 2N face permutations are its
output) and an irregular N-gon (vertices on an ellipse at jittered angles: no symmetry)
-- prints the seconds to parse the ``--vertices`` text and build the
:class:`~drake_grasp.geometry.polygons.ConvexPolygon` (validation, facets, symmetry), the share of
that spent in the symmetry search, and the seconds from the text to the end of the first
control step of the estimator Diagram (what ``drake-grasp estimate --vertices ...``
does after Python and pydrake are loaded, which takes the same time for every N).

    PYTHONPATH=. python analysis/bench_polygon.py            # N = 100, 200, 500, 1000, 2000
    PYTHONPATH=. python analysis/bench_polygon.py --sizes 1000 --contacts 3
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

from drake_grasp.systems.diagrams import simulate_estimator
from drake_grasp.model.estimation_types import EstimatorParameters, random_contact_configuration
from drake_grasp.geometry.polygons import ConvexPolygon, _polygon_symmetry, parse_vertices

#: The figure the command line is held to: a 1,000-vertex polygon's estimate starts within it.
START_BUDGET_SECONDS = 1.0


def polygon_text(kind: str, size: int, seed: int = 0) -> str:
    """The ``--vertices`` text of a regular or an irregular polygon of ``size`` vertices (m)."""
    if kind == "regular":
        angles = 2.0 * math.pi * np.arange(size) / size
        x, y = 0.05 * np.cos(angles), 0.05 * np.sin(angles)
    else:
        jitter = np.random.default_rng(seed).uniform(-0.3, 0.3, size)
        angles = 2.0 * math.pi * (np.arange(size) + jitter) / size
        x, y = 0.06 * np.cos(angles), 0.035 * np.sin(angles)
    return " ".join(f"{a!r},{b!r}" for a, b in zip(x.tolist(), y.tolist()))


def seconds(function, repeat: int):
    """The smallest wall time of ``repeat`` calls of ``function`` and its last result."""
    best, result = math.inf, None
    for _ in range(repeat):
        start = time.perf_counter()
        result = function()
        best = min(best, time.perf_counter() - start)
    return best, result


def measure(kind: str, size: int, contacts: int, repeat: int) -> dict:
    text = polygon_text(kind, size)
    build, polygon = seconds(lambda: ConvexPolygon(parse_vertices(text), name="custom"), repeat)
    symmetry, _ = seconds(lambda: _polygon_symmetry(polygon._centered), repeat)
    theta0 = random_contact_configuration(polygon, contacts, np.random.default_rng(2))[:, 0]
    parameters = EstimatorParameters(max_steps=1)

    def first_step():
        obj = ConvexPolygon(parse_vertices(text), name="custom")
        return simulate_estimator(obj, theta0, parameters)

    start, result = seconds(first_step, repeat)
    return {"kind": kind, "vertices": size, "build": build, "symmetry": symmetry, "first_step": start,
            "rotations": polygon.symmetry.rotation_order, "steps": int(result.steps)}


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--sizes", type=int, nargs="+", default=[100, 200, 500, 1000, 2000])
    parser.add_argument("--contacts", type=int, default=3)
    parser.add_argument("--repeat", type=int, default=3, help="best of this many runs (default 3)")
    return parser


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    simulate_estimator(ConvexPolygon(parse_vertices(polygon_text("regular", 8))), [0.1, 2.0, 4.0],
                       EstimatorParameters(max_steps=1))  # load pydrake and warm up once
    print(f"{'polygon':>9s} {'N':>6s} {'build (s)':>10s} {'symmetry (s)':>13s} {'to first step (s)':>18s} "
          f"{'rotations':>9s}")
    worst = 0.0
    for size in args.sizes:
        for kind in ("regular", "irregular"):
            row = measure(kind, size, args.contacts, args.repeat)
            print(f"{kind:>9s} {size:6d} {row['build']:10.4f} {row['symmetry']:13.4f} "
                  f"{row['first_step']:18.4f} {row['rotations']:9d}")
            if size == 1000:
                worst = max(worst, row["first_step"])
    if 1000 in args.sizes:
        verdict = "within" if worst < START_BUDGET_SECONDS else "OVER"
        print(f"1000-vertex polygon: first step after {worst:.3f} s ({verdict} the {START_BUDGET_SECONDS:g} s budget)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
