"""The batch experiment of §3.1.4 ("Wrench Closure Performance"): every catalog
object, n = 2, 3, 4 contacts, 100 trials each from uniformly random initial
contact configurations, run to convergence (Table 1, Fig 9, Fig 10).

The estimator is :func:`drake_grasp.estimator.loop.estimate`, the batched float
loop over the behaviour functions the Drake systems call; one call runs the
100 trials of one (object, n) *chunk*. Each trial is then judged by the
standard measures of :mod:`drake_grasp.model.evaluation` and the same initial
configurations are handed to the baselines of
:mod:`drake_grasp.experiments.baselines`.

Determinism: the initial configurations of a chunk depend only on the seed,
the object's name and n (``numpy.random.SeedSequence``), so a run over a
subset of the objects, in any order, gives the same trials.

Files: every finished chunk is written atomically to
``OUT/chunks/<key>/<object>-<n>.json`` (``key`` hashes every setting that
changes results); an interrupted run resumes from those chunks when run again
with the same settings. ``results.json`` is written only when every chunk is
done, and says so (``"complete": true``).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from drake_grasp.geometry.catalog import catalog_names, get_object
from drake_grasp.experiments.batch import (
    BatchExperimentConfig,
    chunk_record,
    estimate_variants,
    initial_contact_configurations,
    run_chunks,
)
from drake_grasp.experiments.grasp_types import canonical_grasp_type, canonical_grasp_types, grasp_type_label

RESULTS_FORMAT = "drake_grasp.experiment/1"

#: The measures of a trial (item names in results and tables).
MEASURES = ("equilibrium", "force_closure", "best_residual", "best_type")


@dataclass(frozen=True)
class ExperimentConfig(BatchExperimentConfig):
    """Settings of a batch experiment on the planar catalog: the attributes of
    :class:`~drake_grasp.experiments.batch.BatchExperimentConfig`, with ``objects``
    the paper's ten by default; ``measures`` judges the grasps with the standard measures and runs the
    baselines.
    """

    RESULTS_FORMAT: ClassVar[str] = RESULTS_FORMAT
    CHUNK_FOLDER: ClassVar[str] = "chunks"
    TABLE_FILES: ClassVar[tuple] = ("table1.csv", "table1.md", "grasp_types.csv", "grasp_types.md", "measures.csv",
                                    "measures.md", "regrasp.md")
    get_object = staticmethod(get_object)

    objects: tuple = tuple(catalog_names())

    def check(self) -> None:
        """Planar objects only, those whose contacts lie in a plane (``plane_normal``): a solid's
        contacts have two coordinates (``ValueError`` naming it)."""
        solids = [name for name in self.objects if self.get_object(name).plane_normal is None]
        if solids:
            raise ValueError(f"objects: {', '.join(solids)} not planar; the planar experiment takes polygons and "
                             "the circle (SpatialExperimentConfig / run_spatial_experiment take solids)")


def initial_configurations(obj, num_contacts: int, trials: int, seed: int) -> np.ndarray:
    """The (trials, n) uniformly random initial angles of one chunk (deterministic)."""
    return initial_contact_configurations(obj, num_contacts, trials, seed)[..., 0]


# ----------------------------------------------------------------------------
# One chunk.


def _grasp_measures(obj, theta, friction):
    """Item 5 for one final configuration: a dict of the measures."""
    from drake_grasp.model.evaluation import force_closure_quality, frictionless_equilibrium
    from drake_grasp.base.wrench import exact_wrench

    theta = np.asarray(theta, dtype=float)
    wrenches = exact_wrench(obj, theta[None, :, None]).w[0]
    equilibrium = frictionless_equilibrium(wrenches)
    closure = force_closure_quality(obj.contact_point(theta), obj.inward_normal(theta), obj.centroid,
                                    obj.moment_arm, friction)
    return {
        "equilibrium": equilibrium.equilibrium,
        "equilibrium_net_wrench": equilibrium.net_wrench,
        "force_closure": closure.force_closure,
        "ferrari_canny": closure.quality,
    }


def _best_flags(epsilon, grasp_type, best):
    from drake_grasp.model.evaluation import reaches_best_residual

    return {"best_residual": reaches_best_residual(epsilon, best["residual"]),
            "best_type": grasp_type_label(grasp_type) in best["types"]}


def best_for(obj, num_contacts: int) -> dict:
    """The exhaustive best residual of ``obj`` with n contacts and its grasp types (canonical)."""
    from drake_grasp.model.evaluation import best_residual

    best = best_residual(obj, num_contacts)
    types = sorted({grasp_type_label(canonical_grasp_type(obj, faces)) for faces in best.assignments})
    return {
        "residual": best.residual,
        "types": types,
        "theta": None if best.theta is None else [float(x) for x in best.theta],
    }


def run_chunk(config: ExperimentConfig, object_name: str, num_contacts: int) -> dict:
    """Run every variant (and, with ``config.measures``, the measures and baselines) on one chunk."""
    from drake_grasp.experiments.baselines import BASELINE_METHODS, run_baseline

    obj = get_object(object_name)
    theta0 = initial_configurations(obj, num_contacts, config.trials, config.seed)
    started = time.perf_counter()
    best = best_for(obj, num_contacts) if config.measures else None
    trials = []
    timings = {}
    measured = {}  # final angles -> measures: variants that end alike are judged once
    # (trials, n, 1): one contact is a configuration too, not n = trials contacts
    for variant, result, types in estimate_variants(config, obj, theta0[..., None], timings):
        for index in range(config.trials):
            record = result.record(index)
            record["variant"] = variant
            record["trial"] = index
            record["grasp_type"] = grasp_type_label(types[index])
            if best is not None:
                key = tuple(record["theta_final"])
                if key not in measured:
                    clock = time.perf_counter()
                    measured[key] = _grasp_measures(obj, record["theta_final"], config.friction)
                    timings["measures"] = timings.get("measures", 0.0) + time.perf_counter() - clock
                record.update(measured[key])
                record.update(_best_flags(record["epsilon"], types[index], best))
            trials.append(record)
    baselines = []
    if config.measures:
        for method in BASELINE_METHODS:
            clock = time.perf_counter()
            outcome = run_baseline(obj, theta0, method, config.estimator)
            timings[method] = time.perf_counter() - clock
            types = canonical_grasp_types(obj, obj.contact_faces(obj.configuration(outcome.theta_final)))
            for index in range(config.trials):
                record = {
                    "object": obj.name,
                    "contacts": num_contacts,
                    "method": method,
                    "trial": index,
                    "theta_initial": [float(x) for x in np.mod(theta0[index], 2 * math.pi)],
                    "theta_final": [float(x) for x in outcome.theta_final[index]],
                    "epsilon": float(outcome.epsilon[index]),
                    "evaluations": int(outcome.evaluations[index]),
                    "converged": bool(outcome.converged[index]),
                    "grasp_type": grasp_type_label(types[index]),
                }
                record.update(_best_flags(record["epsilon"], types[index], best))
                baselines.append(record)
    return chunk_record(obj, num_contacts, started, timings, best=best, trials=trials, baselines=baselines)


# ----------------------------------------------------------------------------
# The whole run, with resume.


def object_record(obj) -> dict:
    """What anyone needs to rebuild the object: name and vertices (or radius) and more."""
    return obj.to_dict()


def run_experiment(config: ExperimentConfig, out_dir=None, progress=None, jobs: int = 1, scheduler: str | None = None,
                   execution=None) -> dict:
    """Run every (object, n) chunk, resuming finished chunks from ``out_dir``.

    Chunks are independent (each seeds its own trials), so they may run in
    ``jobs`` worker processes or on a Dask cluster; the results do not depend on
    where or in which order they run. A chunk's file is written (atomically) as
    soon as it arrives.

    Args:
        config: the settings.
        out_dir: folder for chunk files (None: keep everything in memory).
        progress: optional callable ``progress(done_chunk_label)`` after each chunk.
        jobs: worker processes (1: run in this process).
        scheduler: None, ``"local"`` (a Dask ``LocalCluster`` of ``jobs`` workers) or a Dask
            scheduler's address (:class:`~drake_grasp.experiments.execution.Execution`).
        execution: an open :class:`~drake_grasp.experiments.execution.Execution` (instead
            of ``jobs`` and ``scheduler``).

    Returns:
        The results dictionary (see :func:`assemble_results`).
    """
    chunks, resumed = run_chunks(config, run_chunk, out_dir, progress, jobs, scheduler, execution)
    results = assemble_results(config, chunks)
    results["resumed_chunks"] = resumed
    return results


def assemble_results(config: ExperimentConfig, chunks) -> dict:
    """The complete results: config, objects, parameters, best residuals, trials, summaries."""
    from drake_grasp.experiments.tables import summarize

    objects = [object_record(get_object(name)) for name in config.objects]
    trials = [record for chunk in chunks for record in chunk["trials"]]
    baselines = [record for chunk in chunks for record in chunk["baselines"]]
    best = {}
    for chunk in chunks:
        if chunk["best"] is not None:
            best.setdefault(chunk["object"], {})[str(chunk["contacts"])] = chunk["best"]
    results = {
        "format": RESULTS_FORMAT,
        "complete": True,
        "config": config.to_dict(),
        "parameters": config.parameters_record(),
        "seed": config.seed,
        "objects": objects,
        "best": best,
        "timings": {f"{chunk['object']}-{chunk['contacts']}": chunk["timings"] for chunk in chunks},
        "trials": trials,
        "baselines": baselines,
    }
    results["summary"] = summarize(results)
    return results


def write_outputs(results, out_dir, figures: bool = True, quiet: bool = True, execution=None) -> dict:
    """Write the tables (Table 1, grasp types and, when measured, the measures), the figures
    (with ``figures``: :func:`~drake_grasp.experiments.figure_makers.model_figures` and
    :func:`~drake_grasp.experiments.figure_makers.result_figures`; drawn by the workers of
    ``execution`` when given) and last ``results.json``; returns ``{file name: path}``."""
    from drake_grasp.experiments.batch import write_files
    from drake_grasp.experiments.tables import (
        grasp_types_csv,
        grasp_types_markdown,
        measures_csv,
        measures_markdown,
        table1_csv,
        table1_markdown,
    )

    tables = {"table1.csv": table1_csv(results), "table1.md": table1_markdown(results),
              "grasp_types.csv": grasp_types_csv(results), "grasp_types.md": grasp_types_markdown(results)}
    if results["config"]["measures"]:
        tables.update({"measures.csv": measures_csv(results), "measures.md": measures_markdown(results)})
        if any("relocations_mean" in entry for entry in results["summary"]["estimator"]):
            from drake_grasp.experiments.tables import regrasp_markdown

            tables["regrasp.md"] = regrasp_markdown(results)
    from drake_grasp.experiments.figure_makers import GRASP_TYPES_FIGURE, STEP_HISTOGRAMS_FIGURE, figure_files, model_figures, result_figures

    makers, reusable = {}, ()
    if figures:
        reusable = tuple(model_figures())
        makers = {**model_figures(), **result_figures(results)}
    run_files = (*ExperimentConfig.TABLE_FILES, *figure_files(*model_figures(), GRASP_TYPES_FIGURE,
                                                              STEP_HISTOGRAMS_FIGURE))
    return write_files(out_dir, tables, makers, ExperimentConfig.RESULTS_FILE, results, quiet, execution=execution,
                       reusable=reusable, run_files=run_files)
