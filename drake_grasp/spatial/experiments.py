"""Batch experiments on solids: 3 and 4 contacts (or any n), seeded random starts, the
estimator to convergence, the standard measures in 6-D and descent on the exact metric.

Per (solid, n) *chunk*, from the same initial configurations (uniform on the sphere of
directions, deterministic in the seed, the solid's name and n):

* the estimator (:func:`drake_grasp.estimator.estimate`, the batched loop over the
  behaviour functions the Drake systems call) for each composition variant;
* every final grasp judged by the standard measures of :mod:`drake_grasp.evaluation`
  on the exact 6-D wrenches (Eq 6): frictionless equilibrium (an LP), force closure
  with Coulomb friction ``mu`` and its Ferrari--Canny L1 quality (point contacts with
  friction, polyhedral cones), the same without friction, and the rank of the grasp
  matrix (Eq 7--9);
* the *force bound*: the smallest ``epsilon_S`` that the facet normals alone allow,
  ``min |(1/n) sum_i n_i|^2`` over the multisets of n facets (moments can only add to
  it), a lower bound on the best residual (0 on the sphere and the cylinder);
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
import json
import math
import time
from dataclasses import dataclass
from pathlib import Path
from typing import ClassVar

import numpy as np

from ..experiments.baselines import GRADIENT_DESCENT_GAIN, DescentResult, exact_metric_descent  # noqa: F401
from ..experiments.batch import (  # noqa: F401 - chunk_path: part of this module's interface
    BatchExperimentConfig,
    chunk_path,
    estimate_variants,
    initial_contact_configurations,
    remove_stale_results,
    run_chunks,
)
from ..solids import ConvexPolyhedron, canonical_coordinates
from ..catalog import get_solid, solid_names
from ..wrench import analyze_grasp_matrix, exact_wrench, grasp_matrix

RESULTS_FORMAT = "drake_grasp.spatial_experiment/1"

#: ``epsilon_S`` at or below this counts as a null space reached (sufficient, Eq 10).
SUFFICIENT_RESIDUAL = 1e-4

#: Gain of gradient descent on the exact metric: the exact gradient ``(2/n) G^T rho``
#: is small near a minimum where the regulators' slopes are not (the planar baseline's).
DESCENT_GAIN = GRADIENT_DESCENT_GAIN


@dataclass(frozen=True)
class SpatialExperimentConfig(BatchExperimentConfig):
    """Settings of a batch experiment on solids: the attributes of
    :class:`~drake_grasp.experiments.batch.BatchExperimentConfig` (by default the
    whole solids catalog, 3 and 4 contacts, the published composition), and
    ``descent_gain``, the gain of the exact-metric descent that ``measures`` runs
    beside the measures of the grasps.
    """

    RESULTS_FORMAT: ClassVar[str] = RESULTS_FORMAT
    CHUNK_FOLDER: ClassVar[str] = "spatial-chunks"
    OBJECT_KIND: ClassVar[str] = "solids"
    get_object = staticmethod(get_solid)

    objects: tuple = tuple(solid_names())
    contacts: tuple = (3, 4)
    variants: tuple = ("published",)
    descent_gain: float = DESCENT_GAIN

    def check(self) -> None:
        value = self.descent_gain
        if not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
            raise ValueError(f"descent gain must be a positive number, got {value!r}")


def initial_configurations(obj, num_contacts: int, trials: int, seed: int) -> np.ndarray:
    """The (trials, n, 2) random initial contact coordinates of one chunk (deterministic).

    Directions uniform on the sphere (:func:`~drake_grasp.estimator.random_contact_configuration`),
    seeded by ``(seed, crc32(name), n)`` so that a run over any subset of the solids, in
    any order, has the same trials (:func:`~drake_grasp.experiments.batch.initial_contact_configurations`).
    """
    return initial_contact_configurations(obj, num_contacts, trials, seed)


# ----------------------------------------------------------------------------
# The force bound.


def force_residual_bound(obj, num_contacts: int, tolerance: float = 1e-9):
    """The smallest ``epsilon_S`` (t = 0) the facet normals allow, and the facet multisets reaching it.

    With ``t = 0`` the force rows of the residual (Eq 10) are ``(1/n) sum_i n_i`` (outward
    normals), whatever the contacts' positions on their facets, and the moment rows only add
    to ``epsilon_S``: ``min |(1/n) sum n_i|^2`` over the multisets of facets is a lower bound
    of the best residual. Curved solids (sphere, cylinder side) have opposite normals: 0.

    Returns:
        ``(bound, multisets)``; ``multisets`` is empty for curved solids.
    """
    if num_contacts < 1:
        raise ValueError(f"the number of contacts must be at least 1, got {num_contacts}")
    if not isinstance(obj, ConvexPolyhedron):
        return (0.0 if num_contacts >= 2 else 1.0), []
    normals = obj.face_normals
    best, reached = math.inf, []
    for multiset in itertools.combinations_with_replacement(range(obj.num_faces), num_contacts):
        value = float(np.sum(normals[list(multiset)].mean(axis=0) ** 2))
        if value < best - tolerance:
            best, reached = value, [multiset]
        elif value <= best + tolerance:
            reached.append(multiset)
    return best, reached


# ----------------------------------------------------------------------------
# Measures of one grasp (6-D).


def grasp_measures(obj, psi, friction: float) -> dict:
    """The standard measures of one final grasp ``psi`` (n, 2) on a solid (6-D wrenches)."""
    from ..evaluation import force_closure_quality, frictionless_equilibrium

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


def _trial_record(obj, n, index, psi0, psi, epsilon, faces, grasp_type, bound, measures, friction):
    from ..experiments.grasp_types import grasp_type_label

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
        "at_force_bound": bool(epsilon <= bound + SUFFICIENT_RESIDUAL),
    }
    if measures:
        record.update(grasp_measures(obj, psi, friction))
    return record


def run_chunk(config: SpatialExperimentConfig, object_name: str, num_contacts: int) -> dict:
    """Every variant, the measures and the exact-metric descent on one (solid, n) chunk."""
    from ..experiments.grasp_types import canonical_grasp_types, grasp_type_label

    obj = get_solid(object_name)
    psi0 = initial_configurations(obj, num_contacts, config.trials, config.seed)
    bound, bound_sets = force_residual_bound(obj, num_contacts)
    bound_types = sorted({grasp_type_label(t) for t in canonical_grasp_types(obj, bound_sets)}) \
        if bound_sets else []
    started = time.perf_counter()
    trials, timings = [], {}
    for variant, result, types in estimate_variants(config, obj, psi0, timings):
        for index in range(config.trials):
            record = _trial_record(obj, num_contacts, index, psi0[index], result.psi_final[index],
                                   result.epsilon[index], result.faces[index], types[index], bound,
                                   config.measures, config.friction)
            record.update(variant=variant, steps=int(result.steps[index]),
                          converged=bool(result.converged[index]),
                          epsilon_fc=float(result.epsilon_fc[index]),
                          epsilon_mc=float(result.epsilon_mc[index]),
                          activation_fc=float(result.activation_fc[index]))
            trials.append(record)
    descent = []
    if config.measures:
        clock = time.perf_counter()
        outcome = exact_metric_descent(obj, psi0, config.descent_gain, config.tolerance, config.max_steps)
        timings["exact_descent"] = time.perf_counter() - clock
        faces = obj.face_index(outcome.psi_final)
        types = canonical_grasp_types(obj, faces)
        for index in range(config.trials):
            record = _trial_record(obj, num_contacts, index, psi0[index], outcome.psi_final[index],
                                   outcome.epsilon[index], faces[index], types[index], bound, True,
                                   config.friction)
            record.update(method="exact_descent", steps=int(outcome.steps[index]),
                          converged=bool(outcome.converged[index]))
            descent.append(record)
    return {
        "object": obj.name,
        "contacts": int(num_contacts),
        "force_bound": {"residual": bound, "types": bound_types},
        "trials": trials,
        "descent": descent,
        "seconds": time.perf_counter() - started,
        "timings": timings,
    }


# ----------------------------------------------------------------------------
# Summaries and tables.


def _rate(records, key):
    values = [bool(r[key]) for r in records if key in r]
    return float(np.mean(values)) if values else None


def _mean(records, key):
    values = [float(r[key]) for r in records if key in r]
    return float(np.mean(values)) if values else None


def grasp_type_table(records) -> list:
    """Grasp types of a set of trials: label, fraction, mean and max residual, sorted by fraction."""
    groups = {}
    for record in records:
        groups.setdefault(record["grasp_type"], []).append(record["epsilon"])
    total = len(records)
    rows = [{"type": label, "fraction": len(values) / total, "epsilon_mean": float(np.mean(values)),
             "epsilon_max": float(np.max(values))} for label, values in groups.items()]
    return sorted(rows, key=lambda row: (-row["fraction"], row["type"]))


def summarize_chunk(chunk: dict, variant: str) -> dict:
    """The statistics of one (solid, n, variant) row of the tables."""
    records = [r for r in chunk["trials"] if r["variant"] == variant]
    steps = np.array([r["steps"] for r in records], dtype=float)
    epsilon = np.array([r["epsilon"] for r in records])
    summary = {
        "object": chunk["object"],
        "contacts": chunk["contacts"],
        "variant": variant,
        "trials": len(records),
        "steps_mean": float(steps.mean()),
        "steps_std": float(steps.std()),
        "converged": _rate(records, "converged"),
        "epsilon_median": float(np.median(epsilon)),
        "sufficient": _rate(records, "sufficient"),
        "force_bound": chunk["force_bound"]["residual"],
        "at_force_bound": _rate(records, "at_force_bound"),
        "grasp_types": grasp_type_table(records),
        "equilibrium": _rate(records, "equilibrium"),
        "force_closure": _rate(records, "force_closure"),
        "ferrari_canny_mean": _mean(records, "ferrari_canny"),
        "frictionless_force_closure": _rate(records, "frictionless_force_closure"),
        "rank_max": max((r["rank"] for r in records if "rank" in r), default=None),
    }
    descent = chunk["descent"]
    if descent:
        summary["descent"] = {
            "steps_mean": float(np.mean([r["steps"] for r in descent])),
            "converged": _rate(descent, "converged"),
            "epsilon_median": float(np.median([r["epsilon"] for r in descent])),
            "sufficient": _rate(descent, "sufficient"),
            "at_force_bound": _rate(descent, "at_force_bound"),
            "equilibrium": _rate(descent, "equilibrium"),
            "force_closure": _rate(descent, "force_closure"),
            "ferrari_canny_mean": _mean(descent, "ferrari_canny"),
            "grasp_types": len(grasp_type_table(descent)),
        }
    return summary


def _pct(value):
    return "–" if value is None else f"{100 * value:.0f}%"


def _short(value):
    if value is None:
        return "–"
    if value < 1e-12:  # rounding of an exact zero
        return "0"
    return f"{value:.2f}" if value >= 0.01 else f"{value:.0e}"


TABLE_COLUMNS = ("solid", "n", "variant", "steps", "converged", "eps_median", "sufficient",
                 "force_bound", "at_bound", "types", "top_type", "equilibrium", "force_closure",
                 "ferrari_canny", "frictionless_fc", "descent_steps", "descent_sufficient",
                 "descent_at_bound", "descent_force_closure")


def _table_values(row, display):
    top = row["grasp_types"][0]
    d = row.get("descent", {})
    return [display.get(row["object"], row["object"]), row["contacts"], row["variant"],
            f"{row['steps_mean']:.0f} ± {row['steps_std']:.0f}", _pct(row["converged"]),
            f"{row['epsilon_median']:.1e}", _pct(row["sufficient"]), _short(row["force_bound"]),
            _pct(row["at_force_bound"]), len(row["grasp_types"]),
            f"{top['type']} ({100 * top['fraction']:.0f}%, ε {top['epsilon_mean']:.1e})",
            _pct(row["equilibrium"]), _pct(row["force_closure"]),
            "–" if row["ferrari_canny_mean"] is None else f"{row['ferrari_canny_mean']:.3f}",
            _pct(row["frictionless_force_closure"]),
            "–" if not d else f"{d['steps_mean']:.0f}", _pct(d.get("sufficient")),
            _pct(d.get("at_force_bound")), _pct(d.get("force_closure"))]


def table_markdown(results) -> str:
    """The 3-D experiment table (Markdown), one row per (solid, n, variant)."""
    display = {o["name"]: o["display_name"] for o in results["objects"]}
    friction = results["config"]["friction"]
    header = ["Solid", "n", "variant", "steps (mean ± sd)", "conv.", "median ε_S", "ε_S ≤ 1e-4",
              "force bound", "at bound", "types", "top type (share, mean ε_S)", "equilibrium",
              f"FC μ={friction:g}", "Ferrari–Canny", "FC μ=0", "descent steps", "descent ε_S ≤ 1e-4",
              "descent at bound", f"descent FC μ={friction:g}"]
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for row in results["summary"]:
        lines.append("| " + " | ".join(str(v) for v in _table_values(row, display)) + " |")
    return "\n".join(lines) + "\n"


def compact_table_markdown(results, variant: str = "published") -> str:
    """The 3-D table of one variant with the columns that vary (frictionless force
    closure, always 0 for n <= 6, is left out)."""
    display = {o["name"]: o["display_name"] for o in results["objects"]}
    friction = results["config"]["friction"]
    header = ["Solid", "n", "steps", "conv.", "ε_S ≤ 1e-4", "bound", "at bound", "types",
              "top type (share, mean ε_S)", "equil.", f"FC μ={friction:g}", "F–C", "descent: ε_S ≤ 1e-4",
              "at bound", f"FC μ={friction:g}"]
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for row in results["summary"]:
        if row["variant"] != variant:
            continue
        v = _table_values(row, display)
        lines.append("| " + " | ".join(str(x) for x in (v[0], v[1], v[3], v[4], v[6], v[7], v[8], v[9], v[10],
                                                          v[11], v[12], v[13], v[16], v[17], v[18])) + " |")
    return "\n".join(lines) + "\n"


def table_csv(results) -> str:
    display = {}
    lines = [",".join(TABLE_COLUMNS)]
    for row in results["summary"]:
        values = _table_values(row, display)
        lines.append(",".join(f'"{v}"' if "," in str(v) or "±" in str(v) else str(v) for v in values))
    return "\n".join(lines) + "\n"


def grasp_types_markdown(results) -> str:
    """Every grasp type per (solid, n, variant): faces (canonical), share, residual."""
    display = {o["name"]: o["display_name"] for o in results["objects"]}
    lines = ["| Solid | n | variant | grasp type (faces) | share | mean ε_S | max ε_S |", "|---|---|---|---|---|---|---|"]
    for row in results["summary"]:
        for entry in row["grasp_types"]:
            lines.append(f"| {display.get(row['object'], row['object'])} | {row['contacts']} | {row['variant']} | "
                         f"{entry['type']} | {100 * entry['fraction']:.0f}% | {entry['epsilon_mean']:.1e} | "
                         f"{entry['epsilon_max']:.1e} |")
    return "\n".join(lines) + "\n"


# ----------------------------------------------------------------------------
# The whole run, with resume.


def run_spatial_experiment(config: SpatialExperimentConfig, out_dir=None, progress=None, jobs: int = 1) -> dict:
    """Run (or resume from ``out_dir``) every (solid, n) chunk; returns the results dictionary.

    Args:
        config: the settings.
        out_dir: folder of the chunk files (None: in memory only).
        progress: optional callable ``progress(label)`` after each chunk.
        jobs: worker processes (1: run in this process; the results do not depend on it).
    """
    chunks, resumed = run_chunks(config, run_chunk, out_dir, progress, jobs)
    summary = [summarize_chunk(chunk, variant) for chunk in chunks for variant in config.variants]
    return {
        "format": RESULTS_FORMAT,
        "complete": True,
        "config": config.to_dict(),
        "parameters": config.parameters_record(),
        "objects": [get_solid(name).to_dict() for name in config.objects],
        "force_bounds": {f"{c['object']}-{c['contacts']}": c["force_bound"] for c in chunks},
        "timings": {f"{c['object']}-{c['contacts']}": c["timings"] for c in chunks},
        "resumed_chunks": resumed,
        "trials": [r for c in chunks for r in c["trials"]],
        "descent": [r for c in chunks for r in c["descent"]],
        "summary": summary,
    }


def write_spatial_outputs(results, out_dir, figures: bool = False) -> dict:
    """Write the tables (and, with ``figures``, ``spatial_grasp_types_<variant>_n<n>.png``),
    then ``spatial_results.json`` (last); returns ``{name: path}``."""
    from ..io import atomic_save_figure, atomic_write_json, atomic_write_text

    out_dir = Path(out_dir)
    paths = {}
    for name, text in (("spatial_table.md", table_markdown(results)), ("spatial_table.csv", table_csv(results)),
                       ("spatial_grasp_types.md", grasp_types_markdown(results))):
        paths[name] = str(atomic_write_text(out_dir / name, text))
    if figures:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        from .figures import spatial_grasp_types_figure

        for variant in results["config"]["variants"]:
            for n in results["config"]["contacts"]:
                name = f"spatial_grasp_types_{variant}_n{n}.png"
                figure = spatial_grasp_types_figure(results, n, variant)
                with np.errstate(over="ignore", invalid="ignore"):  # mplot3d's projection of far points
                    paths[name] = str(atomic_save_figure(figure, out_dir / name, dpi=100))
                plt.close(figure)
    paths["spatial_results.json"] = str(atomic_write_json(out_dir / "spatial_results.json", results))
    return paths


# ----------------------------------------------------------------------------
# Command line (called by ``drake-grasp experiment`` for solids).


def split_object_names(names):
    """``(planar, solids)`` names among ``names`` (commas also separate names; ``solids``
    stands for the whole solids catalog); None -> ([], [])."""
    from ..catalog import get_object

    planar, solids = [], []
    for item in names or ():
        for name in str(item).split(","):
            if not name.strip():
                continue
            if name.strip().lower() == "solids":
                solids.extend(n for n in solid_names() if n not in solids)
                continue
            obj = get_object(name)  # ValueError naming an unknown object
            (planar if obj.is_planar else solids).append(obj.name)
    return planar, solids


def config_from_arguments(args, solids) -> SpatialExperimentConfig:
    """Settings from the ``experiment`` command's options (missing options take the defaults)."""
    from ..commands.common import luce_parameters, stopping_settings

    defaults = SpatialExperimentConfig(objects=tuple(solids))
    get = lambda name, default: default if getattr(args, name, None) is None else getattr(args, name)
    variants = get("variant", list(defaults.variants))
    return SpatialExperimentConfig(
        objects=tuple(solids), contacts=tuple(get("contacts", defaults.contacts)),
        trials=get("trials", defaults.trials), seed=get("seed", defaults.seed),
        variants=tuple([variants] if isinstance(variants, str) else variants),
        **stopping_settings(args), luce=luce_parameters(args),
        measures=not getattr(args, "skip_measures", False), friction=get("friction", defaults.friction))


def run_solids_command(args, solids, planar=()) -> int:
    """``drake-grasp experiment`` on solids: run, write the outputs into ``--out``, print a summary."""
    from ..experiments.progress import progress_bar
    from ..io import ensure_directory

    if planar:
        raise ValueError("run planar objects and solids in separate experiments "
                         f"(planar: {', '.join(planar)}; solids: {', '.join(solids)})")
    config = config_from_arguments(args, solids)
    out_dir = ensure_directory(getattr(args, "out", None) or getattr(args, "out_default", None)
                               or "experiment-results")
    remove_stale_results(out_dir / "spatial_results.json", config)
    started = time.perf_counter()
    total = len(config.objects) * len(config.contacts)
    with progress_bar(total, "experiment (solids)", getattr(args, "quiet", False)) as bar:
        def advance(label):
            bar.set_postfix_str(label)
            bar.update()

        results = run_spatial_experiment(config, out_dir, progress=advance)
    results["seconds"] = time.perf_counter() - started
    paths = write_spatial_outputs(results, out_dir, figures=not getattr(args, "skip_figures", False))
    if getattr(args, "json", False):
        print(json.dumps({"complete": True, "out": str(out_dir), "files": paths, "seconds": results["seconds"],
                          "resumed_chunks": results["resumed_chunks"], "trials": len(results["trials"]),
                          "summary": [{k: v for k, v in row.items() if k != "grasp_types"}
                                      | {"grasp_types": len(row["grasp_types"])} for row in results["summary"]]}))
        return 0
    print(f"{len(results['trials'])} trials on {len(config.objects)} solids, n = "
          f"{' '.join(map(str, config.contacts))}, in {results['seconds']:.1f} s "
          f"({results['resumed_chunks']} of {total} chunks resumed)\n")
    print(table_markdown(results))
    print(f"results: {paths['spatial_results.json']}")
    return 0
