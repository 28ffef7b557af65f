"""Rows of the committed results recomputed from scratch, and how closely each quantity of them
is reproducible: the one statement of both, for the tests (``tests/test_docs_results.py``,
``tests/test_claims_report.py``) and for ``analysis/reproducibility_spread.py``, which measures
the spread that the tolerances below come from (docs/design.md, "Reproducibility").

Run as a script it recomputes rows here and prints what differs beyond its tolerance::

    .venv/bin/python analysis/recomputed_rows.py                    # every row but the claims
    .venv/bin/python analysis/recomputed_rows.py reflex_inclined_plane claims

A quantity is compared by its kind:

* **discrete** -- outcomes: faces, types, steps, converged, held, verdicts, counts of trials, and
  the rates and means made of them (:data:`DISCRETE_KEYS`). Integers, booleans and strings are
  compared exactly; a float made of discrete outcomes (a mean of steps, a rate) to
  :data:`SUMMATION_TOLERANCE` relative, which the order of a floating-point sum can move but a
  single changed outcome among 10^4 trials cannot.
* **continuous** -- everything else: the simulated and optimized values (ε_S, angles, forces,
  qualities, drifts). Each agrees within :data:`SPREAD_FACTOR` times the relative spread that
  ``analysis/reproducibility_spread.py`` measured for that very quantity over OpenBLAS kernels,
  numpy's CPU dispatch, the lowest and highest dependency versions of ``pyproject.toml`` and the
  summaries of another machine (``docs/results/data/spread.json``), and never closer than
  :data:`SUMMATION_TOLERANCE`.
* the metric-evaluation counts of scipy's local searches (:data:`SOLVER_COUNTS`) are integers but
  are compared as continuous: Nelder–Mead's stopping test compares floats against ``fatol`` and
  ``xatol``, and on another CPU one trial of 100 stopped one evaluation later (9,488 against
  9,487 for the square with two contacts), with every outcome of the trial the same.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
for _path in (ROOT, ROOT / "analysis"):
    if str(_path) not in sys.path:
        sys.path.insert(0, str(_path))

import docs_results  # noqa: E402
from docs_results import analysis_script  # noqa: E402  (the one loader of the analysis scripts)
from drake_grasp.reports.experiment_tables import summarize_experiment  # noqa: E402
from drake_grasp.reports.hand_grasps import SUMMARY_KEYS, summary_rows  # noqa: E402
from drake_grasp.reports.reflex import reflex_row  # noqa: E402

SPREAD = ROOT / "docs" / "results" / "data" / "spread.json"
#: A continuous quantity agrees within this many times its measured relative spread.
SPREAD_FACTOR = 10.0
#: The closest any float is compared: a thousand ulps, the reordering of a sum.
SUMMATION_TOLERANCE = 1e-12
#: Keys (the last name of a quantity's path) that are outcomes or made of outcomes.
DISCRETE_KEYS = frozenset({
    "object", "contacts", "variant", "method", "fingers", "squeeze_direction", "run", "ascent", "all_arm_joints",
    "trials", "steps", "steps_mean", "steps_std", "steps_median", "steps_max", "converged", "settled",
    "best_residual", "best_type", "equilibrium", "force_closure", "sufficient", "at_force_bound", "grasp_types",
    "types", "frictionless_force_closure", "rank_max", "descent", "relocations_mean", "relocations_max",
    "moved_contacts_mean", "candidates_mean", "held", "lost", "faces", "multistart_reached_best",
    "plane_angle_deg", "palm_plane_angle_before_deg", "verdict", "evidence_class", "id",
})
#: Integer counts of scipy's optimizers, compared as continuous (see the module docstring).
SOLVER_COUNTS = frozenset({"evaluations_mean", "evaluations_total"})


# ----------------------------------------------------------------------------
# The rows: each is a source, what of its committed summary the row compares (``select``), and
# how to recompute that from scratch (``compute``, with the settings of the committed summary).


def _square_2(entries) -> dict:
    return {e.get("variant", e.get("method")): e for e in entries if (e["object"], e["contacts"]) == ("square", 2)}


def select_experiment_square_2(data) -> dict:
    return {"estimator": _square_2(data["summary"]["estimator"]), "baselines": _square_2(data["summary"]["baselines"]),
            "best": data["best"]["square"]["2"]}


def compute_experiment_square_2(data) -> dict:
    """The square with two contacts of Table 1 and of the measures: every estimator variant and
    baseline entry and the best residual."""
    from drake_grasp.experiments.runner import ExperimentConfig, assemble_results, run_chunk

    config = ExperimentConfig.from_dict({**data["config"], "objects": ["square"], "contacts": [2]})
    return select_experiment_square_2(
        summarize_experiment(assemble_results(config, [run_chunk(config, "square", 2)])))


SPATIAL_COLUMNS = ("trials", "steps_mean", "steps_std", "converged", "epsilon_median", "sufficient", "force_bound",
                   "at_force_bound", "grasp_types")


def select_spatial_sphere_3(data) -> dict:
    row = next(r for r in data["summary"] if (r["object"], r["contacts"], r["variant"]) == ("sphere", 3, "published"))
    return {c: row[c] for c in SPATIAL_COLUMNS}


def compute_spatial_sphere_3(data) -> dict:
    """The estimator columns of the sphere with three contacts, published, of the solids' experiment."""
    from drake_grasp.experiments.spatial import SpatialExperimentConfig, run_chunk
    from drake_grasp.experiments.tables import summarize_spatial_chunk

    config = SpatialExperimentConfig.from_dict({**data["config"], "objects": ["sphere"], "contacts": [3],
                                                "variants": ["published"], "measures": False})
    fresh = summarize_spatial_chunk(run_chunk(config, "sphere", 3), "published")
    return {c: fresh[c] for c in SPATIAL_COLUMNS}


def select_reflex_inclined_plane(data) -> dict:
    row = data["rows"][0]
    assert (row["ascent"], row["all_arm_joints"]) == ("newton", False)
    return row


def compute_reflex_inclined_plane(data) -> dict:
    """The inclined-plane reflex (Fig 12-13), Newton ascent, the first row of the reflex table."""
    from drake_grasp.hand.scenarios import run_inclined_plane

    report = run_inclined_plane(math.radians(select_reflex_inclined_plane(data)["plane_angle_deg"])).to_dict()
    report["ascent"] = "newton"  # what `drake-grasp reflex --json` adds
    return reflex_row("newton", report)


REGRASP_COLUMNS = ("trials", "steps_mean", "steps_std", "converged", "best_residual", "relocations_mean",
                   "relocations_max", "moved_contacts_mean", "candidates_mean")


def _trapezoid_2(planar) -> dict:
    row = next(e for e in planar["summary"]["estimator"]
               if (e["variant"], e["object"], e["contacts"]) == ("regrasp", "trapezoid", 2))
    return {c: row[c] for c in REGRASP_COLUMNS}


def select_regrasp_trapezoid_2(data) -> dict:
    return _trapezoid_2(data["planar"])


def compute_regrasp_trapezoid_2(data) -> dict:
    """The trapezoid with two contacts under the regrasp supervisor."""
    from drake_grasp.experiments.runner import ExperimentConfig, assemble_results, run_chunk

    config = ExperimentConfig.from_dict({**data["planar"]["config"], "objects": ["trapezoid"], "contacts": [2],
                                         "variants": ["regrasp"], "measures": True})
    return _trapezoid_2(summarize_experiment(
        assemble_results(config, [run_chunk(config, "trapezoid", 2)])))


def _grasp_keys() -> list:
    return [k for k in SUMMARY_KEYS if k != "cpu_real_time_factor"]


def select_spatial_grasp_cube_3(rows) -> dict:
    row = next(r for r in rows if (r["object"], r["fingers"], r["squeeze_direction"]) == ("cube", 3, "normal"))
    return {k: row[k] for k in _grasp_keys()}


def compute_spatial_grasp_cube_3(rows) -> dict:
    """The cube with three fingers and the normal squeeze in the 3-D loop (all but the real-time factor)."""
    report = analysis_script("hand_grasp_report")
    return select_spatial_grasp_cube_3(summary_rows([report.grasp_row("cube", 3, "normal", None)]))


def select_claims(data) -> list:
    return data


def compute_claims(data, analysis=None) -> list:
    """The whole claims analysis (``analysis/claims.json``); ``analysis`` a
    :class:`~drake_grasp.claims.report.ClaimsAnalysis` already run, or None to run it."""
    from drake_grasp.claims.report import run_analysis

    analysis = analysis if analysis is not None else run_analysis()
    return json.loads(json.dumps(analysis.to_json()))


#: ``{row: (source, select, compute)}``.
ROWS = {
    "experiment_square_2": ("experiment", select_experiment_square_2, compute_experiment_square_2),
    "spatial_sphere_3": ("spatial", select_spatial_sphere_3, compute_spatial_sphere_3),
    "reflex_inclined_plane": ("reflex", select_reflex_inclined_plane, compute_reflex_inclined_plane),
    "regrasp_trapezoid_2": ("regrasp", select_regrasp_trapezoid_2, compute_regrasp_trapezoid_2),
    "spatial_grasp_cube_3": ("spatial_grasps", select_spatial_grasp_cube_3, compute_spatial_grasp_cube_3),
    "claims": ("claims", select_claims, compute_claims),
}


def committed_data(source: str):
    """The committed summary of ``source`` (the claims': ``analysis/claims.json``)."""
    if source == "claims":
        return json.loads((ROOT / "analysis" / "claims.json").read_text())
    data = docs_results.load_data(source)
    if data is None:
        raise FileNotFoundError(f"no docs/results/data/{source}.json")
    return data


def recompute(row: str, **options) -> tuple:
    """``(recomputed, committed)`` of ``row``: two trees of the same shape."""
    source, select, compute = ROWS[row]
    data = committed_data(source)
    return compute(data, **options), select(data)


# ----------------------------------------------------------------------------
# Comparing.


def leaves(tree, path: str = "") -> dict:
    """``{path: value}`` of every leaf of a JSON-like tree (dict keys sorted; lists by index)."""
    if isinstance(tree, dict):
        out = {}
        for key in sorted(tree, key=str):
            out.update(leaves(tree[key], f"{path}.{key}"))
        return out
    if isinstance(tree, list):
        out = {f"{path}#len": len(tree)}
        for i, value in enumerate(tree):
            out.update(leaves(value, f"{path}[{i}]"))
        return out
    return {path: tree}


def key_of(path: str) -> str:
    """The last name of a leaf's path (``.a.b[2]`` -> ``b``)."""
    name = path.rsplit(".", 1)[-1]
    return name.split("[", 1)[0].split("#", 1)[0]


def kind(path: str, value) -> str:
    """``"discrete"`` or ``"continuous"`` (see the module docstring)."""
    if path.endswith("#len"):
        return "discrete"
    key = key_of(path)
    if key in SOLVER_COUNTS:
        return "continuous"
    if key in DISCRETE_KEYS or isinstance(value, (bool, str, int)) or value is None:
        return "discrete"
    return "continuous"


def relative_difference(a, b) -> float:
    """|a - b| relative to the larger magnitude (0 where both are 0; inf where one is not a number)."""
    if a == b:
        return 0.0
    if not (isinstance(a, (int, float)) and isinstance(b, (int, float))) or isinstance(a, bool) or isinstance(b, bool):
        return math.inf
    if not (math.isfinite(a) and math.isfinite(b)):
        return math.inf
    return abs(a - b) / max(abs(a), abs(b))


def load_spread() -> dict:
    """The measured spreads: ``{row: {path: relative spread}}``."""
    if not SPREAD.is_file():
        return {}
    return {row: data["spread"] for row, data in json.loads(SPREAD.read_text())["rows"].items()}


def tolerance(path: str, value, spread: dict) -> float:
    """The relative tolerance of one leaf: 0 for discrete integers, booleans and strings;
    :data:`SUMMATION_TOLERANCE` for discrete floats; :data:`SPREAD_FACTOR` times the measured
    spread for continuous ones."""
    if kind(path, value) == "discrete" and not isinstance(value, float):
        return 0.0
    if kind(path, value) == "discrete":
        return SUMMATION_TOLERANCE
    return max(SUMMATION_TOLERANCE, SPREAD_FACTOR * spread.get(path, 0.0))


def differences(row: str, recomputed, committed, spread: dict | None = None) -> list:
    """The leaves where ``recomputed`` and ``committed`` differ beyond their tolerance, each as
    ``"path: recomputed against committed (relative d, tolerance t)"``."""
    spread = load_spread().get(row, {}) if spread is None else spread
    fresh, stored = leaves(recomputed), leaves(committed)
    out = [f"{p}: only in one of them" for p in sorted(set(fresh) ^ set(stored))]
    for path in sorted(set(fresh) & set(stored)):
        a, b = fresh[path], stored[path]
        allowed = tolerance(path, b, spread)
        d = relative_difference(a, b)
        if d > allowed:
            out.append(f"{path}: {a!r} against {b!r} (relative {d:.2g}, tolerance {allowed:.2g})")
    return out


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("rows", nargs="*", metavar="ROW",
                        help=f"rows to recompute (default every one but the claims): {', '.join(ROWS)}")
    return parser


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    unknown = [row for row in args.rows if row not in ROWS]
    if unknown:
        parser.error(f"unknown row {unknown[0]!r}; choose from {', '.join(ROWS)}")
    failed = 0
    for row in args.rows or [r for r in ROWS if r != "claims"]:
        recomputed, committed = recompute(row)
        differ = differences(row, recomputed, committed)
        failed += bool(differ)
        print(f"{row}: {len(leaves(committed))} quantities, "
              + (f"{len(differ)} differ beyond their tolerance:" if differ else "all within their tolerance"))
        for line in differ:
            print(f"  {line}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
