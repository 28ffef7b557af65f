"""Benchmark: the force bound of the experiment on solids on fine hulls.

For a torus (trimesh's, radii 50 and 20 mm: a 514-facet hull, not convex), icospheres of 320 and
1 280 facets and a noisy ellipsoid of 1 000 vertices (1 989 facets, no symmetry) it prints, per
number of contacts n, the median seconds (over ``--repeats`` runs, in this process) of
:func:`drake_grasp.experiments.spatial.force_residual_bound` -- the search that meets in the
middle -- with the bound, how many facet multisets reach it, how many multisets of half the
contacts it searched and how many multisets of n a scan of every one would have visited (the
former code: about 2.4 million a second). "not computed" is a search over its limit
(:data:`~drake_grasp.experiments.spatial.FORCE_BOUND_HALVES`).
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path[:0] = [str(HERE.parent), str(HERE)]  # this tree's package, and bench_mesh beside this script

from bench_mesh import icosphere, noisy_ellipsoid, write_obj  # noqa: E402


def meshes(folder: Path) -> dict:
    """The benchmarked mesh files, by label."""
    import trimesh

    torus = trimesh.creation.torus(0.05, 0.02)
    return {
        "torus": write_obj(folder / "torus.obj", torus.vertices, torus.faces),
        "icosphere 320": write_obj(folder / "ico320.obj", *icosphere(162)),
        "icosphere 1280": write_obj(folder / "ico1280.obj", *icosphere(642)),
        "ellipsoid 1000": write_obj(folder / "ellipsoid.obj", *noisy_ellipsoid(1000)),
    }


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeats", type=int, default=3, help="runs per measurement (median)")
    parser.add_argument("--contacts", type=int, nargs="+", default=[3, 4, 5], help="numbers of contacts")
    parser.add_argument("--meshes", nargs="+", default=None, metavar="LABEL",
                        help="the meshes: torus, 'icosphere 320', 'icosphere 1280', 'ellipsoid 1000' (default: all)")
    return parser


def main(argv=None) -> list:
    from drake_grasp.experiments.spatial import _halves, force_bound_unknown, force_residual_bound
    from drake_grasp.geometry.meshes import load_mesh_object

    args = build_parser().parse_args(argv)
    rows = []
    with tempfile.TemporaryDirectory() as folder:
        files = meshes(Path(folder))
        print("| mesh | facets | n | seconds (median) | bound | multisets at it | searched | a scan of all |")
        print("|---|---|---|---|---|---|---|---|")
        for label, path in files.items():
            if args.meshes and label not in args.meshes:
                continue
            solid = load_mesh_object(path, name=path.stem)
            for n in args.contacts:
                times = []
                for _ in range(args.repeats):
                    started = time.perf_counter()
                    bound, reached = force_residual_bound(solid, n)
                    times.append(time.perf_counter() - started)
                _, _, searched = _halves(solid.num_faces, n)
                everything = math.comb(solid.num_faces + n - 1, n)
                shown = "not computed" if bound is None else f"{bound:.3g}"
                row = {"mesh": label, "facets": solid.num_faces, "contacts": n, "seconds": statistics.median(times),
                       "bound": bound, "reached": len(reached), "searched": searched, "all": everything,
                       "reason": force_bound_unknown(solid, n)}
                rows.append(row)
                print(f"| {label} | {solid.num_faces} | {n} | {row['seconds']:.3g} | {shown} | {len(reached):,} | "
                      f"{searched:,} | {everything:,} |", flush=True)
    return rows


if __name__ == "__main__":
    main()
