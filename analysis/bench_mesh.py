"""Benchmark: loading a solid from a mesh file and starting its estimate.

For meshes of about 1k, 3k and 10k vertices it prints the median time (over ``--repeats``
runs, in this process) of

* **load**: reading the OBJ file (trimesh) and building the solid: the hull, its facets
  (coplanar triangles merged, narrow facets dropped), the volume, the moment arm and the
  symmetry search (:class:`drake_grasp.geometry.meshes.MeshPolyhedron`);
* **first step**: building the estimator Diagram on it and advancing Drake's Simulator by
  one control step (what ``drake-grasp estimate --mesh FILE`` does before its first step);
* **surface**: the nearest surface points of four fingertips and the rounded normals there,
  what the hand loop asks of the object at every step;

for two families: a *noisy ellipsoid* (points of a Fibonacci lattice on an ellipsoid of
semi-axes 60, 40 and 30 mm moved radially by 0.001 % noise, triangulated by their hull: no
symmetry) and an *icosphere* (trimesh's, radius 40 mm: 642, 2562 and 10242 vertices and
icosahedral symmetry, 120 symmetries to find). The goal: under 1 s for load plus first step
at a few thousand vertices. ``--keep DIR`` keeps the OBJ files (to time the command line
as a whole: ``drake-grasp estimate --mesh DIR/ellipsoid_3000.obj --max-steps 1``).
"""

from __future__ import annotations

import argparse
import math
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np


def noisy_ellipsoid(count: int, seed: int = 0):
    """``(vertices, faces)`` of ``count`` points on an ellipsoid with radial noise, triangulated by their hull."""
    import trimesh

    k = np.arange(count) + 0.5
    z = 1.0 - 2.0 * k / count
    azimuth = math.pi * (1.0 + math.sqrt(5.0)) * k
    directions = np.column_stack([np.sqrt(1 - z * z) * np.cos(azimuth), np.sqrt(1 - z * z) * np.sin(azimuth), z])
    noise = 1.0 + 1e-5 * np.random.default_rng(seed).standard_normal((count, 1))
    hull = trimesh.convex.convex_hull(directions * (0.06, 0.04, 0.03) * noise)
    return hull.vertices, hull.faces


def icosphere(count: int):
    """``(vertices, faces)`` of trimesh's icosphere with the vertex count nearest ``count``."""
    import trimesh

    subdivisions = min(range(7), key=lambda s: abs(10 * 4**s + 2 - count))
    mesh = trimesh.creation.icosphere(subdivisions=subdivisions, radius=0.04)
    return mesh.vertices, mesh.faces


def write_obj(path: Path, vertices, faces) -> Path:
    import trimesh

    trimesh.Trimesh(vertices, faces, process=False).export(path, digits=12)
    return path


def load_seconds(path: Path):
    from drake_grasp.geometry.meshes import MeshPolyhedron, read_mesh

    started = time.perf_counter()
    solid = MeshPolyhedron(read_mesh(path))
    return time.perf_counter() - started, solid


def first_step_seconds(solid, contacts: int = 3) -> float:
    from pydrake.systems.analysis import Simulator

    from drake_grasp.systems.diagrams import build_estimator_diagram
    from drake_grasp.model.estimation_types import EstimatorParameters, random_contact_configuration

    psi0 = random_contact_configuration(solid, contacts, np.random.default_rng(0))
    started = time.perf_counter()
    handles = build_estimator_diagram(solid, psi0, EstimatorParameters())
    simulator = Simulator(handles.diagram)
    simulator.Initialize()
    simulator.AdvanceTo(1.0)
    return time.perf_counter() - started


def surface_query_seconds(solid, repeats: int = 20) -> float:
    """Median time of what the hand loop asks of the object for four fingertips: their nearest
    surface points and the rounded normals there (rounding width a tenth of the nearest
    facet's distance; the rounded solid is built once, before the timing)."""
    points = solid.centroid + 1.2 * solid.moment_arm * np.random.default_rng(1).normal(size=(4, 3))
    width = 0.1 * float(solid.face_distances.min())
    _, psi = solid.nearest_surface_point(points)
    solid.rounded_normals(psi, width)
    times = []
    for _ in range(repeats):
        started = time.perf_counter()
        _, psi = solid.nearest_surface_point(points)
        solid.rounded_normals(psi, width)
        times.append(time.perf_counter() - started)
    return statistics.median(times)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--sizes", type=int, nargs="+", default=[1000, 3000, 10000], help="vertex counts")
    parser.add_argument("--repeats", type=int, default=3, help="runs per measurement (median)")
    parser.add_argument("--keep", type=Path, default=None, metavar="DIR", help="write the OBJ files into DIR")
    return parser


def main(argv=None):
    args = build_parser().parse_args(argv)
    started = time.perf_counter()
    import trimesh  # noqa: F401 - its import is paid once per process

    print(f"importing trimesh: {time.perf_counter() - started:.3f} s (once per process)")
    folder = args.keep or Path(tempfile.mkdtemp(prefix="bench_mesh_"))
    folder.mkdir(parents=True, exist_ok=True)
    first_step_seconds(load_seconds(write_obj(folder / "warm.obj", *icosphere(42)))[1])  # imports, warm caches
    print(f"median of {args.repeats} runs; load = read + hull + facets + symmetry; "
          "first step = estimator Diagram built + one step")
    print(f"{'mesh':>18s} {'vertices':>8s} {'hull v.':>7s} {'facets':>6s} {'dropped':>7s} {'sym.':>4s} "
          f"{'load':>8s} {'1st step':>8s} {'total':>8s} {'surface':>9s}")
    for kind, make in (("noisy ellipsoid", noisy_ellipsoid), ("icosphere", icosphere)):
        for count in args.sizes:
            vertices, faces = make(count)
            path = write_obj(folder / f"{kind.split()[-1]}_{count}.obj", vertices, faces)
            loads, steps = [], []
            for _ in range(args.repeats):
                seconds, solid = load_seconds(path)
                loads.append(seconds)
                steps.append(first_step_seconds(solid))
            load, step = statistics.median(loads), statistics.median(steps)
            symmetries = len(solid.symmetry.face_permutations)
            surface = surface_query_seconds(solid) * 1e3
            print(f"{kind:>18s} {len(vertices):8d} {len(solid.vertices):7d} {solid.num_faces:6d} "
                  f"{solid.hull_report.dropped:7d} {symmetries:4d} {load:6.3f} s {step:6.3f} s {load + step:6.3f} s "
                  f"{surface:6.1f} ms")
    print("goal: load + first step under 1 s at a few thousand vertices; surface: nearest points and rounded "
          "normals of 4 fingertips (the hand loop's query per step)")


if __name__ == "__main__":
    main()
