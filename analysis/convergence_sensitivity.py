"""How the Table 1 step counts depend on the gain K_WC and the convergence
tolerance (max |delta theta| per step), and what residual each choice leaves.

For each (gain, tolerance) the full Table 1 run (published composition,
seeded as ``drake-grasp experiment``) gives: the mean steps for n = 2, 3, 4
(averaged over the ten objects) beside the paper's, the geometric mean of
ours / paper over the 30 rows, the mean |log(ours / paper)|, the fraction of
trials that reach the best residual and the median exact epsilon_S of the
trials that do. Prints a Markdown table (and, with ``--json``, writes its rows); its lines
are drake_grasp.reports.sensitivity's.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

CONTACTS = (2, 3, 4)


def build_parser() -> argparse.ArgumentParser:
    from drake_grasp.model.composition import COMPOSITIONS

    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--gains", nargs="+", type=float, default=[0.05, 0.1, 0.2, 0.3, 0.5])
    parser.add_argument("--tolerances", nargs="+", type=float, default=[1e-3, 3e-4, 1e-4, 3e-5])
    parser.add_argument("--trials", type=int, default=100)
    parser.add_argument("--variant", default="published", choices=tuple(COMPOSITIONS))
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--json", type=Path, default=None, metavar="PATH",
                        help="also write the settings and the rows as JSON")
    return parser


def table_cases(trials: int, seed: int):
    """The rows of the paper's Table 1: ``(row, object, initial angles, best residual)`` each."""
    from drake_grasp.geometry.catalog import get_object
    from drake_grasp.model.evaluation import best_residual
    from drake_grasp.experiments.published import load_published_table1
    from drake_grasp.experiments.runner import initial_configurations

    cases = []
    for row in load_published_table1():
        obj = get_object(row.object)
        cases.append((row, obj, initial_configurations(obj, row.contacts, trials, seed),
                      best_residual(obj, row.contacts).residual))
    return cases


def paper_means_per_n(cases) -> list:
    """The paper's mean steps per n, averaged over its objects."""
    paper = np.array([row.mean_steps for row, *_ in cases])
    contacts = np.array([row.contacts for row, *_ in cases])
    return [float(paper[contacts == n].mean()) for n in CONTACTS]


def sensitivity_row(cases, gain: float, tolerance: float, variant: str = "published") -> dict:
    """Table 1 run at ``(gain, tolerance)``: what it costs and what it reaches, one dict."""
    from drake_grasp.model.estimation_types import EstimatorParameters
    from drake_grasp.estimator.loop import estimate
    from drake_grasp.model.evaluation import reaches_best_residual

    parameters = EstimatorParameters(gain=gain, tolerance=tolerance, variant=variant)
    means, reached, residuals, converged = [], [], [], []
    for row, obj, theta0, best in cases:
        result = estimate(obj, theta0, parameters)
        means.append(float(np.mean(result.steps)))
        hit = reaches_best_residual(result.epsilon, best)
        reached.append(hit.mean())
        residuals.extend((np.asarray(result.epsilon) - best)[hit].tolist())
        converged.append(np.mean(result.converged))
    means = np.array(means)
    paper = np.array([row.mean_steps for row, *_ in cases])
    contacts = np.array([row.contacts for row, *_ in cases])
    ratio = np.log(means / paper)
    return {
        "gain": gain,
        "tolerance": tolerance,
        "steps_mean_per_n": [float(means[contacts == n].mean()) for n in CONTACTS],
        "ratio_geometric_mean": float(np.exp(ratio.mean())),
        "mean_abs_log_ratio": float(np.abs(ratio).mean()),
        "reach_best": float(np.mean(reached)),
        "excess_at_best_median": float(np.median(residuals)),
        "converged": float(np.mean(converged)),
    }


def main(argv=None):
    from drake_grasp.reports.sensitivity import table_header, table_row

    args = build_parser().parse_args(argv)
    cases = table_cases(args.trials, args.seed)
    paper_per_n = paper_means_per_n(cases)
    print(table_header(paper_per_n))
    rows = []
    for gain in args.gains:
        for tolerance in args.tolerances:
            rows.append(sensitivity_row(cases, gain, tolerance, args.variant))
            print(table_row(rows[-1]), flush=True)
    if args.json is not None:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps({"variant": args.variant, "trials": args.trials, "seed": args.seed,
                                         "paper_per_n": paper_per_n, "rows": rows}, indent=1) + "\n")


if __name__ == "__main__":
    main()
