"""The regrasp report: the planar experiment and the experiment on the solids with the published,
normalized and regrasp variants (as ``analysis/bench_regrasp.py`` runs them), their summary
(``docs/results/data/regrasp.json``, with the rates of reaching the facet model's best residual)
and the tables of ``docs/regrasp.md``: the planar rows, the solids' rows and the multistart
comparison with the baselines."""

from __future__ import annotations

import statistics

from drake_grasp.experiments.baselines import BASELINES
from drake_grasp.experiments.tables import (markdown_table, overall_rates, regrasp_rows, result_solids,
                                            solid_best_residual)
from drake_grasp.model.evaluation import reaches_best_residual
from drake_grasp.reports.cells import by_key, display, fraction, pct, pct1, pooled, span
from drake_grasp.reports.experiment_tables import summarize_experiment

#: The normalized variant and the regrasp supervisor beside the published variant, in the tables' order.
REGRASP_VARIANTS = ("published", "normalized", "regrasp")


def facet_best_rate(trials: list, solid, n: int):
    """The fraction of ``trials`` that reach the facet model's best residual of ``solid`` with ``n``
    contacts (``experiments.tables.solid_best_residual``; None without one)."""
    best = solid_best_residual(solid, n)
    if best is None or not trials:
        return None
    return float(statistics.fmean(reaches_best_residual([t["epsilon"] for t in trials], best)))


def summarize_regrasp(runs: dict) -> dict:
    """The planar run as :func:`summarize_experiment` with each variant's parameters; of the solids'
    run every (solid, n, variant) row without grasp types, with the rate of reaching the facet
    model's best residual, and the exact-metric descent's rate per (solid, n)."""
    planar = {**summarize_experiment(runs["planar"]), "parameters": runs["planar"]["parameters"]}
    solids = runs["solids"]
    objects = result_solids(solids)
    trials, descents = {}, {}
    for trial in solids["trials"]:
        trials.setdefault((trial["object"], trial["contacts"], trial["variant"]), []).append(trial)
    for trial in solids.get("descent", []):
        descents.setdefault((trial["object"], trial["contacts"]), []).append(trial)
    rows = []
    for row in solids["summary"]:
        name, n = row["object"], row["contacts"]
        rows.append({**{k: v for k, v in row.items() if k != "grasp_types"},
                     "descent": {k: v for k, v in row["descent"].items() if k != "grasp_types"},
                     "facet_best": facet_best_rate(trials.get((name, n, row["variant"]), []), objects[name], n),
                     "descent_facet_best": facet_best_rate(descents.get((name, n), []), objects[name], n)})
    best = {f"{name}/{n}": solid_best_residual(objects[name], n) for name in solids["config"]["objects"]
            for n in solids["config"]["contacts"]}
    return {"planar": planar,
            "solids": {"config": solids["config"], "parameters": solids["parameters"],
                       "objects": [{"name": o["name"], "display_name": o["display_name"]} for o in solids["objects"]],
                       "summary": rows, "facet_model_best": best}}


def planar_steps_per_n(planar: dict) -> dict:
    """The published variant's mean steps per n, averaged over the objects (the planar reference)."""
    rows = [e for e in planar["summary"]["estimator"] if e["variant"] == "published"]
    return {n: statistics.fmean(e["steps_mean"] for e in rows if e["contacts"] == n)
            for n in sorted({e["contacts"] for e in rows})}


def render_regrasp_planar(data: dict) -> str:
    planar = data["planar"]
    entries = by_key(planar["summary"]["estimator"], "variant", "object", "contacts")
    keys = [(o, n) for o in planar["config"]["objects"] for n in planar["config"]["contacts"]]
    rows = []
    for name, n in keys:
        p, q, r = (entries[(v, name, n)] for v in REGRASP_VARIANTS)
        rows.append([display(name), n, f"{fraction(p['best_residual'])}, {p['steps_mean']:.0f}",
                     f"{fraction(q['best_residual'])}, {q['steps_mean']:.0f}",
                     f"{fraction(r['best_residual'])}, {r['steps_mean']:.0f}, {r['relocations_mean']:.2f} "
                     f"({r['relocations_max']})"])
    per = {v: [entries[(v, name, n)] for name, n in keys] for v in REGRASP_VARIANTS}
    steps = {v: sum(e["steps_mean"] * e["trials"] for e in per[v]) for v in REGRASP_VARIANTS}
    ratios = {key: entries[("normalized",) + key]["steps_mean"] / entries[("published",) + key]["steps_mean"]
              for key in keys}
    low, high = min(ratios, key=ratios.get), max(ratios, key=ratios.get)
    config = planar["config"]
    text = (f"{config['trials']} seeded trials per row (seed {config['seed']}), `K_WC = {config['gain']:g}`, stop at "
            f"`max |Δθ| < {config['tolerance']:g}` (cap {config['max_steps']}); regrasp budget "
            f"K = {planar['parameters']['regrasp']['relocation_budget']}. Each cell: the rate of reaching the best "
            "residual (the exhaustive search, within 1e-4), mean steps; for regrasp also the mean relocations per "
            "trial (the largest).\n\n")
    text += markdown_table(["object", "n", "published: best, steps", "normalized: best, steps",
                            "regrasp: best, steps, relocations (max)"], rows)
    worst = min(per["regrasp"], key=lambda e: e["best_residual"])
    worst_row = ("every row 100 %" if worst["best_residual"] == 1.0 else
                 f"the worst row {pct1(worst['best_residual'])} ({display(worst['object'])}, n = {worst['contacts']})")
    text += (f"\nRegrasp: {pct1(pooled(per['regrasp'], 'best_residual'))} of all trials reach the best residual, "
             f"{worst_row}; "
             f"{pooled(per['regrasp'], 'relocations_mean'):.2f} relocations per trial "
             f"(largest {max(e['relocations_max'] for e in per['regrasp'])}); total steps "
             f"{steps['regrasp'] / steps['published']:.2f} × the published variant's. Normalized: "
             f"{pct1(pooled(per['normalized'], 'best_residual'))} reach the best (published "
             f"{pct1(pooled(per['published'], 'best_residual'))}); total steps "
             f"{steps['normalized'] / steps['published']:.2f} × the published ones, per row "
             f"{ratios[low]:.2f} ({display(low[0])}, n = {low[1]}) to {ratios[high]:.2f} ({display(high[0])}, "
             f"n = {high[1]}).\n")
    return text


def render_regrasp_solids(data: dict) -> str:
    solids = data["solids"]
    entries = by_key(solids["summary"], "variant", "object", "contacts")
    keys = [(o, n) for o in solids["config"]["objects"] for n in solids["config"]["contacts"]]
    planar_steps = planar_steps_per_n(data["planar"])
    rows = []
    for name, n in keys:
        p, q, r = (entries[(v, name, n)] for v in REGRASP_VARIANTS)
        rows.append([display(name), n, f"{fraction(p['sufficient'])}, {p['steps_mean']:.0f}, {fraction(p['converged'])}",
                     f"{fraction(q['sufficient'])}, {q['steps_mean']:.0f}, {fraction(q['converged'])}, "
                     f"{fraction(q['steps_mean'] / planar_steps[n])}",
                     f"{fraction(r['sufficient'])}, {r['steps_mean']:.0f}, {r['relocations_mean']:.2f} "
                     f"({r['relocations_max']})",
                     f"{fraction(q['facet_best'])}, {fraction(r['facet_best'])}"])
    config = solids["config"]
    text = (f"{config['trials']} seeded trials per row (the experiment's seeds), stop at `max |Δψ| < "
            f"{config['tolerance']:g}` or {config['max_steps']} steps. null: the rate of `ε_S ≤ 1e-4`; conv.: "
            "converged within the cap; steps / planar mean: the normalized mean over the published planar mean for "
            "the same n (" + ", ".join(f"{planar_steps[n]:.0f} for n = {n}" for n in planar_steps if n in
                                        config["contacts"]) + "); facet-model best: the rate of reaching the smallest "
            "ε_S of the facet model over every assignment of contacts to faces (exhaustive on the polyhedra, 0 on "
            "the sphere and the cylinder).\n\n")
    text += markdown_table(["solid", "n", "published: null, steps, conv.",
                            "normalized: null, steps, conv., steps / planar mean",
                            "regrasp: null, steps, relocations (max)", "facet-model best: normalized, regrasp"], rows)
    per = {v: [entries[(v, name, n)] for name, n in keys] for v in REGRASP_VARIANTS}
    ratio = {key: entries[("normalized",) + key]["steps_mean"] / planar_steps[key[1]] for key in keys}
    largest = max(ratio, key=ratio.get)
    at_least = sum(entries[("normalized",) + k]["sufficient"] >= entries[("published",) + k]["sufficient"]
                   for k in keys)
    four = [entries[("regrasp", name, n)] for name, n in keys if n == 4]
    weakest = min(four, key=lambda e: e["sufficient"])
    steps = {v: sum(e["steps_mean"] * e["trials"] for e in per[v]) for v in REGRASP_VARIANTS}
    mean = lambda values: statistics.fmean(values)  # noqa: E731
    text += (f"\nNormalized: mean steps at most {ratio[largest]:.2f} × the planar mean ({display(largest[0])}, "
             f"n = {largest[1]}); {span([e['converged'] for e in per['normalized']])} of a row's trials converge "
             f"within the cap (published {span([e['converged'] for e in per['published']])}); "
             f"null-space rate at least the published one's on {at_least} of {len(keys)} rows. Regrasp: with four "
             f"contacts a null space in at least {pct(weakest['sufficient'])} of a row's trials "
             f"({display(weakest['object'])}); relocations per trial {pooled(per['regrasp'], 'relocations_mean'):.2f}; "
             f"total steps {steps['regrasp'] / steps['published']:.2f} × the published variant's. The facet model's "
             "best reached from one start, averaged over the rows: "
             + ", ".join(f"{v} {pct1(mean(e['facet_best'] for e in per[v]))}" for v in REGRASP_VARIANTS)
             + f", the exact-metric descent {pct1(mean(entries[('published',) + k]['descent_facet_best'] for k in keys))}.\n")
    return text


def render_regrasp_multistart(data: dict) -> str:
    """Over every planar row: each variant and each baseline from one start, the baselines' multistart
    rates with as many starts as the supervisor makes placements and with ``1 + K``, the evaluations
    and finger motions per success."""
    planar = data["planar"]
    rates = overall_rates(planar)
    rows = regrasp_rows(planar)
    budget = planar["parameters"]["regrasp"]["relocation_budget"]
    estimator = planar["summary"]["estimator"]
    supervised = [e for e in estimator if e["variant"] == "regrasp"]
    placements = 1 + pooled(supervised, "relocations_mean")
    successes = lambda entries: sum(e["best_residual"] * e["trials"] for e in entries)  # noqa: E731
    table = []
    for variant in reversed(REGRASP_VARIANTS):
        entries = [e for e in estimator if e["variant"] == variant]
        motions = sum(e.get("finger_motions_mean", e["contacts"]) * e["trials"] for e in entries) / successes(entries)
        evaluations = f"{rates[variant]['evaluations_per_best']:.3g} steps"
        if variant == "regrasp":
            evaluations += (f" + {sum(e['candidates_mean'] * e['trials'] for e in entries) / successes(entries):.2g}"
                            " facet problems")
        table.append([variant, pct1(rates[variant]["best_residual"]), "—", "—", evaluations, f"{motions:.1f}"])
    for method in reversed(BASELINES):  # BFGS first
        label = BASELINES[method][0]
        entries = [b for b in planar["summary"]["baselines"] if b["method"] == method]
        if not entries:
            continue
        budget_rates = [row[f"{method}_multistart_budget"] for row in rows]
        table.append([f"{label} (exact ε_S)", pct1(rates[method]["best_residual"]),
                      pct1(statistics.fmean(row[f"{method}_multistart_mean_starts"] for row in rows)),
                      f"{pct1(statistics.fmean(budget_rates))} (worst row {pct(min(budget_rates))})",
                      f"{rates[method]['evaluations_per_best']:.3g}",
                      f"{sum(e['contacts'] * e['trials'] for e in entries) / successes(entries):.1f}"])
    trials = sum(e["trials"] for e in supervised)
    return (f"Over all {len(rows)} planar rows ({trials} starts per method); a multistart rate is "
            "`1 - (1 - p)^S` per row, averaged, with S as many starts as the supervisor made placements per "
            f"row (1 + its mean relocations; {placements:.2f} over all rows) or 1 + K = {1 + budget}.\n\n"
            + markdown_table(["method", "best from one start", "with the supervisor's placements",
                              f"with {1 + budget} starts (1 + K)", "evaluations per best",
                              "finger motions per best"], table))
