"""The sweep's report: the summary of ``drake-grasp sweep``'s ``sweep.json`` per variant
(``docs/results/data/sweep.json``) and its tables, the best points and every grid point's scores."""

from __future__ import annotations

from drake_grasp.experiments.tables import markdown_table
from drake_grasp.reports.cells import angle, display

#: What the summary keeps of a grid point.
SWEEP_POINT_KEYS = ("r", "theta", "sigma", "average_score", "worst_score", "worst_object", "steps_mean", "converged")


def summarize_sweep(sweeps: dict) -> dict:
    """Per variant: the settings, the best point, the best by worst case, the published point and
    its rank, and every grid point's scores (without the per-object scores)."""
    out = {}
    for variant, sweep in sweeps.items():
        point = lambda p: {k: p[k] for k in SWEEP_POINT_KEYS if k in p}  # noqa: E731
        out[variant] = {"config": sweep["config"], "best": sweep["best"],
                        "best_by_worst_case": sweep["best_by_worst_case"], "published": point(sweep["published"]),
                        "published_rank": sweep["published_rank"], "points": [point(p) for p in sweep["points"]]}
    return out


def _point(p: dict) -> str:
    return f"({p['r']:g}, {angle(p['theta'])}, {p['sigma']:g})"


def render_sweep(data: dict) -> str:
    rows = []
    for variant, sweep in data.items():
        best, worst, published = sweep["best"], sweep["best_by_worst_case"], sweep["published"]
        rows.append([variant, _point(best), f"{best['average_score']:.2f}",
                     f"{best['worst_score']:.2f} ({display(best['worst_object'])})", f"{best['steps_mean']:.0f}",
                     f"{published['average_score']:.2f}, worst {published['worst_score']:.3f} "
                     f"({display(published['worst_object'])})", f"{sweep['published_rank']} / {len(sweep['points'])}",
                     f"{_point(worst)}: {worst['average_score']:.2f} / {worst['worst_score']:.2f}, "
                     f"{worst['steps_mean']:.0f} steps"])
    first = next(iter(data.values()))
    text = (f"Every (r, θ, σ) of the grid, {first['config']['trials']} trials per object and n = "
            f"{', '.join(str(n) for n in first['config']['contacts'])}; the score of an object is the fraction of "
            "its trials that reach the best residual. Ranked by average score, then worst case, then fewer "
            "steps.\n\n")
    text += markdown_table(["variant", "best (r, θ, σ)", "average", "worst", "steps",
                            f"published {_point(first['published'])}", "rank",
                            "best by worst case: average / worst, steps"], rows)
    for variant, sweep in data.items():
        points = sweep["points"]
        r_values = sorted({p["r"] for p in points})
        cells = {(p["sigma"], p["theta"], p["r"]): p for p in points}
        grid = [[f"{sigma:g}", angle(theta)] + [
            f"{cells[(sigma, theta, r)]['average_score']:.2f} ({cells[(sigma, theta, r)]['steps_mean']:.0f})"
            for r in r_values]
            for sigma in sorted({p["sigma"] for p in points}) for theta in sorted({p["theta"] for p in points})]
        text += (f"\n{variant}: average score (mean steps) at every grid point.\n\n"
                 + markdown_table(["σ", "θ"] + [f"r = {r:g}" for r in r_values], grid))
    return text
