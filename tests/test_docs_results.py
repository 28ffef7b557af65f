"""The generated result tables of the docs (analysis/docs_results.py, docs/design.md "Generated
results"): every table and every copy embedded in a page is what rendering its committed summary
gives, and rows recomputed from scratch are the committed ones. When a test here fails because a
result moved, regenerate with ``.venv/bin/python analysis/docs_results.py --run SOURCE --jobs 2``."""

from __future__ import annotations

import importlib.util
import math
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
REGENERATE = "regenerate with: .venv/bin/python analysis/docs_results.py --run {} --jobs 2"


def _docs_results():
    name = "docs_results"
    if name not in sys.modules:
        spec = importlib.util.spec_from_file_location(name, ROOT / "analysis" / "docs_results.py")
        module = importlib.util.module_from_spec(spec)
        sys.modules[name] = module
        spec.loader.exec_module(module)
    return sys.modules[name]


docs_results = _docs_results()


def committed(source: str):
    data = docs_results.load_data(source)
    assert data is not None, f"no docs/results/data/{source}.json; " + REGENERATE.format(source)
    return data


def same(recomputed, stored, path="") -> list:
    """Where ``recomputed`` and ``stored`` differ (floats to 1e-9 relative), as paths."""
    if isinstance(stored, dict):
        keys = set(stored) | set(recomputed)
        return [p for k in sorted(keys, key=str)
                for p in (same(recomputed.get(k), stored.get(k), f"{path}.{k}") if k in stored and k in recomputed
                          else [f"{path}.{k}"])]
    if isinstance(stored, list):
        if not isinstance(recomputed, list) or len(recomputed) != len(stored):
            return [path]
        return [p for i, (a, b) in enumerate(zip(recomputed, stored)) for p in same(a, b, f"{path}[{i}]")]
    if isinstance(stored, float) and isinstance(recomputed, (int, float)) and not isinstance(recomputed, bool):
        return [] if math.isclose(recomputed, stored, rel_tol=1e-9, abs_tol=1e-15) else [path]
    return [] if recomputed == stored else [path]


# ----------------------------------------------------------------------------
# (a) The committed tables and pages are what their summaries render.


def test_every_table_and_every_embedded_copy_renders_from_its_summary():
    stale = docs_results.stale_files()
    assert not stale, ("stale: " + ", ".join(str(p.relative_to(ROOT)) for p in stale)
                       + "; re-render with: .venv/bin/python analysis/docs_results.py")


def test_every_source_has_its_summary_and_every_table_is_shown():
    tables = docs_results.rendered_tables()
    assert set(tables) == {table for _, _, renders in docs_results.SOURCES.values() for table in renders} | {
        "headline"}
    pages = " ".join((ROOT / page).read_text() for page in docs_results.PAGES)
    for table in tables:
        assert f"<!-- BEGIN generated {table} -->" in pages, table
        assert (docs_results.RESULTS / f"{table}.md").is_file(), table


def test_a_stale_block_is_found_and_rewritten(tmp_path):
    body = {"claims": "fresh\n"}
    text = "a\n<!-- BEGIN generated claims -->\nold\n<!-- END generated claims -->\nb\n"
    assert docs_results.embed(text, body) == (
        "a\n<!-- BEGIN generated claims -->\n\nfresh\n\n<!-- END generated claims -->\nb\n")
    assert docs_results.embed("<!-- BEGIN generated other -->\nx\n<!-- END generated other -->", body).count("x") == 1


# ----------------------------------------------------------------------------
# (b) Rows recomputed from scratch are the committed ones.


def test_the_square_with_two_contacts_of_table1_and_of_the_measures_recomputed():
    from drake_grasp.experiments.runner import ExperimentConfig, assemble_results, run_chunk

    data = committed("experiment")
    config = ExperimentConfig.from_dict({**data["config"], "objects": ["square"], "contacts": [2]})
    fresh = docs_results.summarize_experiment(assemble_results(config, [run_chunk(config, "square", 2)]))
    key = lambda entry: (entry.get("variant", entry.get("method")), entry["object"], entry["contacts"])  # noqa: E731
    for part in ("estimator", "baselines"):
        stored = {key(e): e for e in data["summary"][part] if (e["object"], e["contacts"]) == ("square", 2)}
        recomputed = {key(e): e for e in fresh["summary"][part]}
        assert set(recomputed) == set(stored) and stored
        differ = [d for k in stored for d in same(recomputed[k], stored[k], str(k))]
        assert not differ, f"{differ}; " + REGENERATE.format("experiment")
    assert fresh["best"]["square"]["2"] == data["best"]["square"]["2"]


def test_the_estimator_columns_of_a_row_of_the_solids_recomputed():
    from drake_grasp.experiments.spatial import SpatialExperimentConfig, run_chunk
    from drake_grasp.experiments.tables import summarize_spatial_chunk

    data = committed("spatial")
    config = SpatialExperimentConfig.from_dict({**data["config"], "objects": ["sphere"], "contacts": [3],
                                                "variants": ["published"], "measures": False})
    fresh = summarize_spatial_chunk(run_chunk(config, "sphere", 3), "published")
    stored = next(row for row in data["summary"]
                  if (row["object"], row["contacts"], row["variant"]) == ("sphere", 3, "published"))
    columns = ("trials", "steps_mean", "steps_std", "converged", "epsilon_median", "sufficient", "force_bound",
               "at_force_bound", "grasp_types")
    differ = [d for c in columns for d in same(fresh[c], stored[c], c)]
    assert not differ, f"{differ}; " + REGENERATE.format("spatial")


def test_the_inclined_plane_reflex_recomputed():
    from drake_grasp.hand.scenarios import run_inclined_plane

    stored = committed("reflex")["rows"][0]
    assert (stored["ascent"], stored["all_arm_joints"]) == ("newton", False)
    report = run_inclined_plane(math.radians(stored["plane_angle_deg"])).to_dict()
    report["ascent"] = "newton"  # what `drake-grasp reflex --json` adds
    fresh = docs_results.reflex_row("newton", report)
    differ = same(fresh, stored)
    assert not differ, f"{differ}; " + REGENERATE.format("reflex")


def test_the_summaries_agree_with_each_other():
    """The sensitivity's default row is Table 1's published run; the sweep's published point is the
    experiment's rate of reaching the best residual, for each composition."""
    from drake_grasp.experiments.tables import overall_rates, table1_rows

    experiment, sensitivity, sweep = committed("experiment"), committed("sensitivity"), committed("sweep")
    rows = table1_rows(experiment)
    default = next(r for r in sensitivity["rows"] if (r["gain"], r["tolerance"]) == (experiment["config"]["gain"],
                                                                                     experiment["config"]["tolerance"]))
    for n, mean in zip((2, 3, 4), default["steps_mean_per_n"]):
        assert mean == pytest.approx(sum(r["published_mean"] for r in rows if r["contacts"] == n) / 10, rel=1e-12)
    assert default["ratio_geometric_mean"] == pytest.approx(
        docs_results.geometric_mean(docs_results.table1_ratios(experiment, "published")), rel=1e-12)
    rates = overall_rates(experiment)
    for variant, run in sweep.items():
        assert run["published"]["average_score"] == pytest.approx(rates[variant]["best_residual"], rel=1e-12)
        assert run["published"]["steps_mean"] == pytest.approx(rates[variant]["steps_mean"], rel=1e-12)
    assert default["reach_best"] == pytest.approx(rates["published"]["best_residual"], rel=1e-12)


def test_the_regrasp_runs_published_rows_are_the_experiments():
    """The regrasp source's published variant is the planar experiment's and the solids' run, row by
    row (the same seeds and settings)."""
    regrasp, experiment, spatial = committed("regrasp"), committed("experiment"), committed("spatial")
    mine = {(e["object"], e["contacts"]): e for e in regrasp["planar"]["summary"]["estimator"]
            if e["variant"] == "published"}
    theirs = {(e["object"], e["contacts"]): e for e in experiment["summary"]["estimator"] if e["variant"] == "published"}
    assert set(mine) == set(theirs) and len(mine) == 30
    differ = [d for k in theirs for d in same(mine[k], theirs[k], str(k))]
    assert not differ, f"{differ}; " + REGENERATE.format("regrasp")
    columns = ("trials", "steps_mean", "converged", "sufficient", "at_force_bound", "equilibrium", "force_closure")
    mine = {(e["object"], e["contacts"]): e for e in regrasp["solids"]["summary"] if e["variant"] == "published"}
    theirs = {(e["object"], e["contacts"]): e for e in spatial["summary"] if e["variant"] == "published"}
    assert set(mine) == set(theirs) and len(mine) == 30
    differ = [d for k in theirs for c in columns for d in same(mine[k][c], theirs[k][c], f"{k}.{c}")]
    assert not differ, f"{differ}; " + REGENERATE.format("regrasp")


def test_a_regrasp_row_recomputed():
    """The trapezoid with two contacts under the supervisor: rate of reaching the best residual,
    steps and relocations, from scratch."""
    from drake_grasp.experiments.runner import ExperimentConfig, assemble_results, run_chunk

    data = committed("regrasp")["planar"]
    config = ExperimentConfig.from_dict({**data["config"], "objects": ["trapezoid"], "contacts": [2],
                                         "variants": ["regrasp"], "measures": True})
    fresh = docs_results.summarize_experiment(assemble_results(config, [run_chunk(config, "trapezoid", 2)]))
    stored = next(e for e in data["summary"]["estimator"]
                  if (e["variant"], e["object"], e["contacts"]) == ("regrasp", "trapezoid", 2))
    recomputed = fresh["summary"]["estimator"][0]
    columns = ("trials", "steps_mean", "steps_std", "converged", "best_residual", "relocations_mean",
               "relocations_max", "moved_contacts_mean", "candidates_mean")
    differ = [d for c in columns for d in same(recomputed[c], stored[c], c)]
    assert not differ, f"{differ}; " + REGENERATE.format("regrasp")


def test_a_grasp_of_the_spatial_grasps_table_recomputed():
    """The cube with three fingers and the normal squeeze, in the loop from scratch (the hand
    report's task), gives the committed row (all but the real-time factor)."""
    report = docs_results.analysis_script("hand_grasp_report")
    stored = next(r for r in committed("spatial_grasps")
                  if (r["object"], r["fingers"], r["squeeze_direction"]) == ("cube", 3, "normal"))
    fresh = report.summary_rows([report.grasp_row("cube", 3, "normal", None)])[0]
    keys = [k for k in report.SUMMARY_KEYS if k != "cpu_real_time_factor"]
    differ = [d for k in keys for d in same(fresh[k], stored[k], k)]
    assert not differ, f"{differ}; " + REGENERATE.format("spatial_grasps")
