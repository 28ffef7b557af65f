"""The planar experiment's report: the summary of an experiment's ``results.json``
(``docs/results/data/experiment.json``) and the pages' Table 1 and measures, whose tables are
:mod:`drake_grasp.experiments.tables`'."""

from __future__ import annotations

from drake_grasp.experiments.tables import measures_markdown, table1_markdown, table1_rows
from drake_grasp.reports.cells import geometric_mean


def summarize_experiment(results: dict) -> dict:
    """The settings, the objects' names, the best residuals and the per (variant | method,
    object, n) statistics of an experiment's ``results.json`` (without grasp types)."""
    return {
        "config": results["config"],
        "objects": [{"name": o["name"], "display_name": o["display_name"]} for o in results["objects"]],
        "best": {name: {n: {"residual": b["residual"], "types": b["types"]} for n, b in per_n.items()}
                 for name, per_n in results["best"].items()},
        "summary": {"estimator": [{k: v for k, v in entry.items() if k != "grasp_types"}
                                  for entry in results["summary"]["estimator"]],
                    "baselines": results["summary"]["baselines"]},
    }


def table1_ratios(data: dict, variant: str) -> list:
    """ours / paper of every row of Table 1 for ``variant``."""
    return [row[f"{variant}_ratio"] for row in table1_rows(data) if row.get(f"{variant}_ratio") is not None]


def starts(data: dict) -> int:
    """The starts of one variant over every (object, n) of an experiment's summary."""
    variant = data["config"]["variants"][0]
    return sum(e["trials"] for e in data["summary"]["estimator"] if e["variant"] == variant)


def render_table1(data: dict) -> str:
    means = "; ".join(f"{variant} {geometric_mean(table1_ratios(data, variant)):.2f}×"
                      for variant in data["config"]["variants"])
    config = data["config"]
    return (f"Mean steps over {config['trials']} trials per row (sample standard deviation), seed "
            f"{config['seed']}, `K_WC = {config['gain']:g}`, stop at `max |Δθ| < {config['tolerance']:g}` "
            f"(cap {config['max_steps']}). Geometric mean of ours / paper over the "
            f"{len(table1_ratios(data, config['variants'][0]))} rows: {means}.\n\n" + table1_markdown(data))


def render_measures(data: dict) -> str:
    return ("The standard measures of the estimator's final grasps; the estimator against the baselines from "
            "the same starts; the averages over every (object, n).\n\n" + measures_markdown(data))
