"""The batch experiment on solids: 3 and 4 contacts (or any n), seeded random starts, the
estimator to convergence, the standard measures in 6-D and descent on the exact metric.
It shares the settings, the seeding, the chunk files and the resumable run
(:mod:`~drake_grasp.experiments.batch`), the grasp types
(:mod:`~drake_grasp.experiments.grasp_types`), the summaries and tables
(:mod:`~drake_grasp.experiments.tables`) and the figures
(:mod:`~drake_grasp.experiments.figure_makers`) with the planar experiment
(:mod:`~drake_grasp.experiments.runner`).

Per (solid, n) *chunk*, from the same initial configurations (uniform on the sphere of
directions, deterministic in the seed, the solid's name and n):

* the estimator (:func:`drake_grasp.estimator.loop.estimate`, the batched loop over the
  behaviour functions the Drake systems call) for each composition variant;
* every final grasp judged by the standard measures of :mod:`drake_grasp.model.evaluation`
  on the exact 6-D wrenches (Eq 6): frictionless equilibrium (an LP), force closure
  with Coulomb friction ``mu`` and its Ferrari--Canny L1 quality (point contacts with
  friction, polyhedral cones), the same without friction, and the rank of the grasp
  matrix (Eq 7--9);
* the *force bound*: the smallest ``epsilon_S`` that the facet normals alone allow,
  ``min |(1/n) sum_i n_i|^2`` over the multisets of n facets (moments can only add to
  it), a lower bound on the best residual (0 on the sphere and the cylinder), searched
  in the middle (:func:`force_residual_bound`; ``None`` with a ``reason``, and no
  ``at_force_bound`` in the trials, where the search would exceed
  :data:`FORCE_BOUND_HALVES`); it is a property of the solid and n, computed with or
  without ``measures``;
* gradient descent on the exact metric (Eq 10--12), ``Delta psi = -K grad epsilon_S``,
  with the estimator's stopping rule, from the same starts.

Principle 3.1 in space: n frictionless point contacts span at most n - 1 < 6 wrench
directions once their wrenches are in equilibrium, so no null-space grasp of 3 or 4
contacts is force closure without friction; the measures say which become force
closure with friction (point contacts with friction, "3 or more").

Files (under ``OUT``): every chunk is written atomically to
``spatial-chunks/<key>/<solid>-<n>.json`` and reused by a run with the same settings
(resume); ``spatial_results.json`` is written last, with ``"complete": true``, beside
``spatial_table.md`` / ``.csv``, ``spatial_grasp_types.md`` and the figures of the most
frequent grasp type per solid (``spatial_grasp_types_<variant>_n<n>.png``).
"""

from __future__ import annotations

import itertools
import math
import time
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from drake_grasp.geometry.catalog import get_solid, solid_names
from drake_grasp.geometry.meshes import mesh_from_record
from drake_grasp.geometry.solids import canonical_coordinates
from drake_grasp.base.wrench import analyze_grasp_matrix, exact_wrench, grasp_matrix
from drake_grasp.experiments.baselines import GRADIENT_DESCENT_GAIN, exact_metric_descent
from drake_grasp.experiments.batch import BatchExperimentConfig, chunk_record, estimate_variants, initial_contact_configurations, run_chunks
from drake_grasp.experiments.grasp_types import canonical_grasp_types, grasp_type_label

RESULTS_FORMAT = "drake_grasp.spatial_experiment/1"

#: ``epsilon_S`` at or below this counts as a null space reached (sufficient, Eq 10).
SUFFICIENT_RESIDUAL = 1e-4


@dataclass(frozen=True)
class SpatialExperimentConfig(BatchExperimentConfig):
    """Settings of a batch experiment on solids: the attributes of
    :class:`~drake_grasp.experiments.batch.BatchExperimentConfig` (by default the
    whole solids catalog, 3 and 4 contacts, the published composition), and
    ``descent_gain``, the gain of the exact-metric descent that ``measures`` runs
    beside the measures of the grasps (by default the planar baseline's: the exact
    gradient ``(2/n) G^T rho`` is small near a minimum where the regulators' slopes are not).
    """

    RESULTS_FORMAT: ClassVar[str] = RESULTS_FORMAT
    CHUNK_FOLDER: ClassVar[str] = "spatial-chunks"
    RESULTS_FILE: ClassVar[str] = "spatial_results.json"
    TABLE_FILES: ClassVar[tuple] = ("spatial_table.md", "spatial_table.csv", "spatial_grasp_types.md",
                                    "spatial_regrasp.md")
    OBJECT_KIND: ClassVar[str] = "solids"
    get_object = staticmethod(get_solid)

    objects: tuple = tuple(solid_names())
    contacts: tuple = (3, 4)
    variants: tuple = ("published",)
    descent_gain: float = GRADIENT_DESCENT_GAIN
    #: Solids from mesh files: their :meth:`~drake_grasp.geometry.meshes.MeshPolyhedron.source_record`
    #: dicts (name, file, scale, density, sha256); ``objects`` names them beside the catalog's.
    meshes: tuple = ()

    def __post_init__(self):
        object.__setattr__(self, "meshes", mesh_sources(self.meshes))
        super().__post_init__()

    def get_object(self, name):
        """The solid called ``name``: one of ``meshes``, or of the catalog."""
        for record in self.meshes:
            if record["name"] == name:
                return mesh_from_record(record)
        return get_solid(name)

    def check(self) -> None:
        value = self.descent_gain
        if not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
            raise ValueError(f"descent gain must be a positive number, got {value!r}")

    def to_dict(self) -> dict:
        data = super().to_dict()
        if not data["meshes"]:  # the record (and chunk key) of a run on the catalog alone
            del data["meshes"]
        else:
            data["meshes"] = [dict(record) for record in data["meshes"]]
        return data


def mesh_sources(records) -> tuple:
    """The mesh records of :class:`SpatialExperimentConfig` as dicts with the keys of
    :meth:`~drake_grasp.geometry.meshes.MeshPolyhedron.source_record`, each name once and none a catalog
    solid's (ValueError)."""
    keys = ("name", "display_name", "mesh", "scale", "density", "sha256")
    out, names = [], set()
    for record in records:
        if not isinstance(record, dict) or not {"name", "mesh"} <= set(record):
            raise ValueError(f"a mesh of the experiment needs a name and a file, got {record!r}")
        record = {key: record[key] for key in keys if key in record}
        if record["name"] in names:
            raise ValueError(f"two meshes are named {record['name']!r}: give them names (--mesh-name)")
        try:
            get_solid(record["name"])
        except ValueError:
            pass
        else:
            raise ValueError(f"the mesh name {record['name']!r} is a catalog solid's: give it another (--mesh-name)")
        names.add(record["name"])
        out.append(record)
    return tuple(out)


# ----------------------------------------------------------------------------
# The force bound.

#: The most facet multisets of half the contacts (``C(F + a - 1, a)``, ``a = ceil(n / 2)``, on a
#: polyhedron of F facets) :func:`force_residual_bound` searches: beyond it (a hull of more than 706
#: facets with 3 or 4 contacts, of more than 112 with 5 or 6) the bound is not computed (None,
#: :func:`force_bound_unknown`). It bounds the search to seconds (analysis/bench_force_bound.py).
FORCE_BOUND_HALVES = 250_000


def _halves(num_faces: int, num_contacts: int) -> tuple:
    """The sizes ``(a, b)``, ``a + b = n``, ``a >= b``, that the force bound's search splits the
    contacts into, and the number of facet multisets of ``a`` facets."""
    larger = (num_contacts + 1) // 2
    return larger, num_contacts - larger, math.comb(num_faces + larger - 1, larger)


def force_bound_unknown(obj, num_contacts: int):
    """Why :func:`force_residual_bound` gives no bound for ``obj`` with ``num_contacts`` contacts (its
    search would exceed :data:`FORCE_BOUND_HALVES`), or None when it gives one."""
    if obj.facet_normals() is None:
        return None
    larger, _, count = _halves(obj.num_faces, num_contacts)
    if count <= FORCE_BOUND_HALVES:
        return None
    return (f"not computed: {obj.num_faces} facets have {count:,} multisets of {larger} facets "
            f"(at most {FORCE_BOUND_HALVES:,} searched)")


def _multisets(num_faces: int, size: int) -> np.ndarray:
    """Every multiset of ``size`` facet indices, increasing, in lexicographic order: (count, size)."""
    count = math.comb(num_faces + size - 1, size)
    flat = itertools.chain.from_iterable(itertools.combinations_with_replacement(range(num_faces), size))
    return np.fromiter(flat, dtype=np.int64, count=count * size).reshape(count, size)


def force_residual_bound(obj, num_contacts: int, tolerance: float = 1e-9):
    """The smallest ``epsilon_S`` (t = 0) the facet normals allow, and the facet multisets reaching it.

    With ``t = 0`` the force rows of the residual (Eq 10) are ``(1/n) sum_i n_i`` (outward
    normals), whatever the contacts' positions on their facets, and the moment rows only add
    to ``epsilon_S``: ``min |(1/n) sum n_i|^2`` over the multisets of facets is a lower bound
    of the best residual. A curved facet (sphere, cylinder side: no
    :meth:`~drake_grasp.geometry.convex_object.ConvexObject.facet_normals`) has opposite normals: 0.

    The search meets in the middle: the sums of ``a = ceil(n/2)`` normals against a k-d tree of
    the sums of the other ``n - a``, so it visits ``C(F + a - 1, a)`` multisets, not the
    ``C(F + n - 1, n)`` of all n (F facets); over :data:`FORCE_BOUND_HALVES` it gives up
    (:func:`force_bound_unknown`). Of the multisets within ``3 tolerance`` of the least value it
    then scans, in lexicographic order, as a scan of all of them would: the first value below
    the best so far by more than ``tolerance`` is the new best, the values within ``tolerance``
    of the best reach it. (Where no value lies between ``tolerance`` and ``3 tolerance`` above
    the least, the scan of all multisets gives exactly the same; otherwise a bound within
    ``tolerance`` of it.)

    Returns:
        ``(bound, multisets)``; ``multisets`` (tuples of facet indices, increasing) is empty for
        curved solids; ``(None, [])`` over the limit.
    """
    from scipy.spatial import cKDTree

    if num_contacts < 1:
        raise ValueError(f"the number of contacts must be at least 1, got {num_contacts}")
    normals = obj.facet_normals()
    if normals is None:
        return (0.0 if num_contacts >= 2 else 1.0), []
    if force_bound_unknown(obj, num_contacts) is not None:
        return None, []
    larger, smaller, _ = _halves(obj.num_faces, num_contacts)
    normals = np.asarray(normals, dtype=float)
    first = _multisets(obj.num_faces, larger)
    first_sums = normals[first].sum(axis=1)
    if smaller:
        second = _multisets(obj.num_faces, smaller)
        tree = cKDTree(-normals[second].sum(axis=1))
        nearest, _ = tree.query(first_sums)
        # |sum| <= n sqrt(least + 3 tolerance), with room for the rounding of the sums.
        radius = num_contacts * math.sqrt(float(np.min(nearest)) ** 2 / num_contacts ** 2 + 3.0 * tolerance)
        radius += 1e-12 * num_contacts
        rows = np.flatnonzero(nearest <= radius)
        found = tree.query_ball_point(first_sums[rows], radius)
        counts = np.fromiter((len(columns) for columns in found), dtype=np.int64, count=len(rows))
        columns = np.fromiter(itertools.chain.from_iterable(found), dtype=np.int64, count=int(counts.sum()))
        candidates = np.concatenate([first[np.repeat(rows, counts)], second[columns]], axis=1)
    else:
        candidates = first
    candidates = np.unique(np.sort(candidates, axis=1), axis=0)  # each multiset once, in lexicographic order
    values = multiset_values(normals, candidates)
    least = float(values.min())
    best, reached = math.inf, []
    near = values <= least + 3.0 * tolerance
    for multiset, value in zip(candidates[near].tolist(), values[near].tolist()):
        if value < best - tolerance:
            best, reached = value, [tuple(multiset)]
        elif value <= best + tolerance:
            reached.append(tuple(multiset))
    return best, reached


def multiset_values(normals, multisets) -> np.ndarray:
    """``|(1/n) sum n_i|^2`` of each row of facet indices ``multisets`` (k, n): the mean of the rows of
    ``normals`` and the sum of its squares, as ``float(np.sum(normals[m].mean(axis=0) ** 2))`` of each
    row computes it (the same sums in the same order)."""
    return np.sum(np.asarray(normals, dtype=float)[multisets].mean(axis=1) ** 2, axis=-1)


# ----------------------------------------------------------------------------
# Measures of one grasp (6-D).


def grasp_measures(obj, psi, friction: float) -> dict:
    """The standard measures of one final grasp ``psi`` (n, 2) on a solid (6-D wrenches)."""
    from drake_grasp.model.evaluation import force_closure_quality, frictionless_equilibrium

    psi = np.asarray(psi, dtype=float)
    wrenches = exact_wrench(obj, psi[None]).w[0]
    equilibrium = frictionless_equilibrium(wrenches)
    points, normals = obj.contact_point(psi), obj.inward_normal(psi)
    with_friction = force_closure_quality(points, normals, obj.centroid, obj.moment_arm, friction)
    frictionless = force_closure_quality(points, normals, obj.centroid, obj.moment_arm, 0.0)
    return {
        "equilibrium": equilibrium.equilibrium,
        "equilibrium_net_wrench": equilibrium.net_wrench,
        "rank": analyze_grasp_matrix(grasp_matrix(wrenches)).rank,
        "force_closure": with_friction.force_closure,
        "ferrari_canny": with_friction.quality,
        "frictionless_force_closure": frictionless.force_closure,
    }


def _trial_record(obj, n, index, psi0, psi, epsilon, faces, grasp_type, bound, measures, friction, measured=None):
    start, final = canonical_coordinates(psi0), canonical_coordinates(psi)
    record = {
        "object": obj.name,
        "contacts": int(n),
        "trial": int(index),
        "theta_initial": start[:, 0].tolist(),
        "phi_initial": start[:, 1].tolist(),
        "theta_final": final[:, 0].tolist(),
        "phi_final": final[:, 1].tolist(),
        "epsilon": float(epsilon),
        "faces": [int(f) for f in faces],
        "grasp_type": grasp_type_label(grasp_type),
        "sufficient": bool(epsilon <= SUFFICIENT_RESIDUAL),
    }
    if bound is not None:  # not computed on a fine hull with many contacts (force_bound_unknown)
        record["at_force_bound"] = bool(epsilon <= bound + SUFFICIENT_RESIDUAL)
    if measures:
        key = np.asarray(psi, dtype=float).tobytes()  # exact: only identical final grasps share them
        if measured is None or key not in measured:  # variants that end alike are judged once
            found = grasp_measures(obj, psi, friction)
            if measured is None:
                return record | found
            measured[key] = found
        record.update(measured[key])
    return record


def run_chunk(config: SpatialExperimentConfig, object_name: str, num_contacts: int) -> dict:
    """Every variant, the measures and the exact-metric descent on one (solid, n) chunk."""
    obj = config.get_object(object_name)
    psi0 = initial_contact_configurations(obj, num_contacts, config.trials, config.seed)
    bound, bound_sets = force_residual_bound(obj, num_contacts)
    bound_types = sorted({grasp_type_label(t) for t in canonical_grasp_types(obj, bound_sets)}) \
        if bound_sets else []
    force_bound = {"residual": bound, "types": bound_types}
    if bound is None:
        force_bound["reason"] = force_bound_unknown(obj, num_contacts)
    started = time.perf_counter()
    trials, timings, measured = [], {}, {}
    for variant, result, types in estimate_variants(config, obj, psi0, timings):
        for index in range(config.trials):
            record = _trial_record(obj, num_contacts, index, psi0[index], result.psi_final[index],
                                   result.epsilon[index], result.faces[index], types[index], bound,
                                   config.measures, config.friction, measured)
            record.update(variant=variant, steps=int(result.steps[index]),
                          converged=bool(result.converged[index]),
                          epsilon_fc=float(result.epsilon_fc[index]),
                          epsilon_mc=float(result.epsilon_mc[index]),
                          activation_fc=float(result.activation_fc[index]))
            if result.regrasp is not None:  # the regrasp supervisor's tally
                record.update(result.regrasp.record(lambda a: a[index]))
            trials.append(record)
    descent = []
    if config.measures:
        clock = time.perf_counter()
        outcome = exact_metric_descent(obj, psi0, config.descent_gain, config.estimator.tolerance,
                                       config.estimator.max_steps, config.estimator.task_wrench_for(obj))
        timings["exact_descent"] = time.perf_counter() - clock
        faces = obj.contact_faces(outcome.psi_final)
        types = canonical_grasp_types(obj, faces)
        for index in range(config.trials):
            record = _trial_record(obj, num_contacts, index, psi0[index], outcome.psi_final[index],
                                   outcome.epsilon[index], faces[index], types[index], bound, True,
                                   config.friction)
            record.update(method="exact_descent", steps=int(outcome.steps[index]),
                          converged=bool(outcome.converged[index]))
            descent.append(record)
    return chunk_record(obj, num_contacts, started, timings,
                        force_bound=force_bound, trials=trials, descent=descent)


# ----------------------------------------------------------------------------
# The whole run, with resume, and its files.


def run_spatial_experiment(config: SpatialExperimentConfig, out_dir=None, progress=None, jobs: int = 1,
                           scheduler: str | None = None, execution=None) -> dict:
    """Run (or resume from ``out_dir``) every (solid, n) chunk; returns the results dictionary.

    Args:
        config: the settings.
        out_dir: folder of the chunk files (None: in memory only).
        progress: optional callable ``progress(label)`` after each chunk.
        jobs: worker processes (1: run in this process; the results do not depend on it).
        scheduler: None, ``"local"`` or a Dask scheduler's address
            (:class:`~drake_grasp.experiments.execution.Execution`).
        execution: an open :class:`~drake_grasp.experiments.execution.Execution` (instead
            of ``jobs`` and ``scheduler``).
    """
    from drake_grasp.experiments.tables import summarize_spatial_chunk

    chunks, resumed = run_chunks(config, run_chunk, out_dir, progress, jobs, scheduler, execution)
    summary = [summarize_spatial_chunk(chunk, variant) for chunk in chunks for variant in config.variants]
    return {
        "format": RESULTS_FORMAT,
        "complete": True,
        "config": config.to_dict(),
        "parameters": config.parameters_record(),
        "objects": [config.get_object(name).to_dict() for name in config.objects],
        "force_bounds": {f"{c['object']}-{c['contacts']}": c["force_bound"] for c in chunks},
        "timings": {f"{c['object']}-{c['contacts']}": c["timings"] for c in chunks},
        "resumed_chunks": resumed,
        "trials": [r for c in chunks for r in c["trials"]],
        "descent": [r for c in chunks for r in c["descent"]],
        "summary": summary,
    }


def write_spatial_outputs(results, out_dir, figures: bool = False, quiet: bool = True, execution=None) -> dict:
    """Write the tables (and, with ``figures``, ``spatial_grasp_types_<variant>_n<n>.png``:
    :func:`~drake_grasp.experiments.figure_makers.spatial_result_figures`, drawn by the workers of
    ``execution`` when given), then ``spatial_results.json`` (last); returns ``{file name: path}``."""
    from drake_grasp.experiments.batch import write_files
    from drake_grasp.experiments.tables import spatial_grasp_types_markdown, spatial_table_csv, spatial_table_markdown

    tables = {"spatial_table.md": spatial_table_markdown(results), "spatial_table.csv": spatial_table_csv(results),
              "spatial_grasp_types.md": spatial_grasp_types_markdown(results)}
    if any("relocations_mean" in row for row in results["summary"]):
        from drake_grasp.experiments.tables import spatial_regrasp_markdown

        tables["spatial_regrasp.md"] = spatial_regrasp_markdown(results)
    from drake_grasp.experiments.figure_makers import SPATIAL_GRASP_TYPES_FIGURE, figure_files, spatial_result_figures

    makers = spatial_result_figures(results) if figures else {}
    # mplot3d's projection of far points overflows while a figure is saved.
    return write_files(out_dir, tables, makers, SpatialExperimentConfig.RESULTS_FILE, results, quiet, dpi=100,
                       float_errors={"over": "ignore", "invalid": "ignore"}, execution=execution,
                       run_files=(*SpatialExperimentConfig.TABLE_FILES, *figure_files(SPATIAL_GRASP_TYPES_FIGURE)))
