"""The headline: the README's results (``docs/results/headline.md``), one row per source, every
number and count read from the sources' summaries."""

from __future__ import annotations

import statistics

from drake_grasp.experiments.baselines import BASELINES
from drake_grasp.experiments.tables import markdown_table, overall_rates
from drake_grasp.reports.cells import geometric_mean, pct, pct1, pooled, power
from drake_grasp.reports.experiment_tables import starts, table1_ratios
from drake_grasp.reports.hand_grasps import held_counts
from drake_grasp.reports.regrasp import REGRASP_VARIANTS

#: The least fingers of the grasps in 3-D the headline counts apart (more than two).
MANY_FINGERS = 3


def _range(values) -> str:
    """``low–high`` of integers (one number when they agree)."""
    low, high = min(values), max(values)
    return f"{low}" if low == high else f"{low}–{high}"


def _experiment_rows(experiment: dict) -> list:
    variants = experiment["config"]["variants"]
    rates = overall_rates(experiment)
    ratio = ", ".join(f"{v} {geometric_mean(table1_ratios(experiment, v)):.2f}×" for v in variants)
    link = "[experiments](docs/experiments.md#measures-baselines-and-the-two-compositions)"
    return [[f"Table 1: our steps / the paper's (geometric mean of {len(table1_ratios(experiment, variants[0]))} "
             "rows)", ratio, "[experiments](docs/experiments.md#table-1-side-by-side)"],
            [f"trials that reach the best residual ({starts(experiment)} starts)",
             ", ".join(f"{v} {pct(rates[v]['best_residual'])}" for v in variants) + "; "
             + ", ".join(f"{label} {pct(rates[m]['best_residual'])}" for m, (label, _) in BASELINES.items()
                         if m in rates), link],
            [f"final grasps in force closure with friction μ = {experiment['config']['friction']:g}",
             ", ".join(f"{v} {pct(rates[v]['force_closure'])}" for v in variants), link]]


def _claims_row(claims: dict) -> list:
    counts = claims["verdicts"]
    return [f"the paper's claims (error surfaces, composition, reflex), checked one by one ({claims['claims']})",
            f"{counts['holds']} hold, {counts['holds_with_correction']} with a correction, "
            f"{counts['holds_on_region']} on a region, {counts['fails']} fail", "[claims](docs/claims.md)"]


def _reflex_row(reflex: dict) -> list:
    row = reflex["rows"][0]
    registered = abs(row["registration_angle_after_deg"]) < 1.0
    return [f"manipulability reflex, plane at {row['plane_angle_deg']:g}° (Fig 12–13): does it bring the "
            "plane into registration with the hand's model plane?",
            f"{'yes' if registered else '**no**'}: {row['registration_angle_before_deg']:+.1f}° → "
            f"{row['registration_angle_after_deg']:+.1f}° from it in {row['steps']} steps, M_sys "
            f"{power(row['m_sys_before'])} → {power(row['m_sys_after'])}; palm–plane angle "
            f"{row['palm_plane_angle_before_deg']:.1f}° → {row['palm_plane_angle_after_deg']:.1f}°",
            "[reflex](docs/reflex.md#verdict)"]


def _hand_row(hand: dict) -> list:
    grasps, held = len(hand["rows"]), held_counts(hand)
    return [f"grasp in the loop, {len({e['object'] for e in hand['rows']})} objects × "
            f"{_range([e['fingers'] for e in hand['rows']])} fingers (Fig 14–15)",
            f"held {held['normal']} / {grasps} (normal squeeze), {held['internal']} / {grasps} (internal)",
            "[hand and arm](docs/hand.md#fig-1415-the-grasp-in-the-loop)"]


def _spatial_grasps_row(grasps: list) -> list:
    runs = {squeeze: [r for r in grasps if r["squeeze_direction"] == squeeze] for squeeze in ("normal", "internal")}
    many = [r for r in grasps if r["fingers"] >= MANY_FINGERS]
    fingers = " and ".join(str(n) for n in sorted({r["fingers"] for r in many}))
    return [f"grasp in the loop in 3-D, {len({r['object'] for r in grasps})} solids × "
            f"{_range([r['fingers'] for r in grasps])} fingers",
            f"held {sum(r['held'] for r in runs['normal'])} / {len(runs['normal'])} (normal squeeze), "
            f"{sum(r['held'] for r in runs['internal'])} / {len(runs['internal'])} (internal); with {fingers} "
            f"fingers {sum(r['held'] for r in many)} / {len(many)}",
            "[spatial grasps in the loop](docs/spatial-grasps.md#results)"]


def _regrasp_row(regrasp: dict) -> list:
    planar = regrasp["planar"]["summary"]["estimator"]
    rate = {v: pooled([e for e in planar if e["variant"] == v], "best_residual") for v in REGRASP_VARIANTS}
    solids = regrasp["solids"]["summary"]
    facet = {v: statistics.fmean(e["facet_best"] for e in solids if e["variant"] == v) for v in REGRASP_VARIANTS}
    return ["regrasp supervisor (beyond the paper): trials that reach the best residual, planar / the "
            "solids' facet-model best",
            ", ".join(f"{v} {pct1(rate[v])} / {pct1(facet[v])}" for v in reversed(REGRASP_VARIANTS)),
            "[regrasp](docs/regrasp.md#results)"]


def _spatial_rows(spatial: dict) -> list:
    rows_3d = [row for row in spatial["summary"] if row["variant"] == "published"]
    counts = spatial["counts"]["published"]
    contacts = ", ".join(str(n) for n in sorted({r["contacts"] for r in rows_3d}))
    return [[f"3-D, {len({r['object'] for r in rows_3d})} solids × n = {contacts}: trials that reach the "
             "force bound, the estimator (published) / descent on the exact metric",
             f"{pct(statistics.fmean(r['at_force_bound'] for r in rows_3d))} / "
             f"{pct(statistics.fmean(r['descent']['at_force_bound'] for r in rows_3d))}",
             "[spatial grasps](docs/spatial.md#the-3-d-experiment)"],
            ["3-D: grasps with ε_S ≤ 1e-4 in force closure with friction / without",
             f"{counts['sufficient_force_closure']} / {counts['sufficient_frictionless_force_closure']} "
             f"of {counts['sufficient']}", "[spatial grasps](docs/spatial.md#findings)"]]


def render_headline(everything: dict) -> str:
    """The README's results from the summaries ``{source: summary or None}`` (a source without a
    summary gives no row)."""
    rows = []
    for source, make in (("experiment", _experiment_rows), ("claims", lambda d: [_claims_row(d)]),
                         ("reflex", lambda d: [_reflex_row(d)]), ("hand", lambda d: [_hand_row(d)]),
                         ("spatial_grasps", lambda d: [_spatial_grasps_row(d)]),
                         ("regrasp", lambda d: [_regrasp_row(d)]), ("spatial", _spatial_rows)):
        if everything.get(source):
            rows += make(everything[source])
    return markdown_table(["result", "measured", "details"], rows)
