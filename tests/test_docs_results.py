"""The generated result tables of the docs (analysis/docs_results.py, docs/design.md "Generated
results"): every table and every copy embedded in a page is what rendering its committed summary
gives, and rows recomputed from scratch are the committed ones. When a test here fails because a
result moved, regenerate with ``.venv/bin/python analysis/docs_results.py --run SOURCE --jobs 2``."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest
from analysis_scripts import analysis_script

from drake_grasp.reports.cells import geometric_mean
from drake_grasp.reports.experiment_tables import table1_ratios
from drake_grasp.reports.sources import SOURCES

ROOT = Path(__file__).resolve().parents[1]
REGENERATE = "regenerate with: .venv/bin/python analysis/docs_results.py --run {} --jobs 2"


docs_results = analysis_script("docs_results")
rows = docs_results.analysis_script("recomputed_rows")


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
    tables = docs_results.committed_tables()
    assert set(tables) == {table for _, renders in SOURCES.values() for table in renders} | {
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
# (b) Rows recomputed from scratch are the committed ones: discrete quantities exactly, continuous
# ones within ten times the spread measured over CPUs and versions (analysis/recomputed_rows.py).


def recomputed_differences(row: str) -> list:
    recomputed, committed = rows.recompute(row)
    return rows.differences(row, recomputed, committed)


@pytest.mark.parametrize("row", [r for r, (source, _, _) in rows.ROWS.items() if source != "claims"])
def test_a_row_of_the_committed_results_recomputed(row):
    """The square with two contacts of Table 1 and of the measures; the estimator's columns of the
    sphere with three contacts of the solids; the inclined-plane reflex; the trapezoid with two
    contacts under the regrasp supervisor; the cube grasped with three fingers in the 3-D loop."""
    differ = recomputed_differences(row)
    assert not differ, f"{differ}; " + REGENERATE.format(rows.ROWS[row][0])


def test_every_continuous_tolerance_comes_from_a_measured_spread():
    """spread.json was measured on the committed summaries' environment, over several kernels;
    every quantity it lists is a continuous one of a row (no discrete quantity gets a spread)."""
    spread = json.loads(rows.SPREAD.read_text())
    assert set(spread["rows"]) == set(rows.ROWS)
    for row, measured in spread["rows"].items():
        environments = [spread["environments"][label] for label in measured["environments"]]
        assert len({e.get("blas_kernel") for e in environments} - {None}) >= 3, row
        assert len({e.get("numpy") for e in environments} - {None}) >= 2, row  # the lowest and the locked
        committed = rows.leaves(rows.ROWS[row][1](rows.committed_data(rows.ROWS[row][0])))
        for path in measured["spread"]:
            assert path in committed and rows.kind(path, committed[path]) == "continuous", (row, path)


def test_a_discrete_difference_is_never_within_tolerance():
    """One more step, one grasp lost, one face moved: each is a difference however small the
    spread (the tolerances of discrete quantities do not come from the spread)."""
    committed = rows.select_spatial_grasp_cube_3(rows.committed_data("spatial_grasps"))
    huge = {path: 1.0 for path in rows.leaves(committed)}
    for key, changed in (("steps", committed["steps"] + 1), ("held", not committed["held"]),
                         ("faces", [committed["faces"][0] + 1, *committed["faces"][1:]])):
        assert rows.differences("spatial_grasp_cube_3", {**committed, key: changed}, committed, huge), key
    assert not rows.differences("spatial_grasp_cube_3", committed, committed, {})
    moved = {**committed, "displacement_mm": committed["displacement_mm"] * (1 + 1e-6)}
    assert rows.differences("spatial_grasp_cube_3", moved, committed, {})
    assert not rows.differences("spatial_grasp_cube_3", moved, committed, {".displacement_mm": 1e-6})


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
        geometric_mean(table1_ratios(experiment, "published")), rel=1e-12)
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


