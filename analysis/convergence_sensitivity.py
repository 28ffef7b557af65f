"""How the Table 1 step counts depend on the gain K_WC and the convergence
tolerance (max |delta theta| per step), and what residual each choice leaves.

For each (gain, tolerance) the full Table 1 run (published composition,
seeded as ``drake-grasp experiment``) gives: the mean steps for n = 2, 3, 4
(averaged over the ten objects) beside the paper's, the geometric mean of
ours / paper over the 30 rows, the mean |log(ours / paper)|, the fraction of
trials that reach the best residual and the median exact epsilon_S of the
trials that do. Prints a Markdown table.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))


def main():
    from drake_grasp.behaviours import COMPOSITIONS

    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--gains", nargs="+", type=float, default=[0.05, 0.1, 0.2, 0.3, 0.5])
    parser.add_argument("--tolerances", nargs="+", type=float, default=[1e-3, 3e-4, 1e-4, 3e-5])
    parser.add_argument("--trials", type=int, default=100)
    parser.add_argument("--variant", default="published", choices=tuple(COMPOSITIONS))
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()

    from drake_grasp.estimator import EstimatorParameters, estimate
    from drake_grasp.evaluation import best_residual, reaches_best_residual
    from drake_grasp.experiments.published import load_published_table1
    from drake_grasp.experiments.runner import initial_configurations
    from drake_grasp.catalog import get_object

    rows = load_published_table1()
    cases = []
    for row in rows:
        obj = get_object(row.object)
        cases.append((row, obj, initial_configurations(obj, row.contacts, args.trials, args.seed),
                      best_residual(obj, row.contacts).residual))
    paper = np.array([row.mean_steps for row in rows])
    contacts = np.array([row.contacts for row in rows])
    paper_per_n = " / ".join(f"{paper[contacts == n].mean():.1f}" for n in (2, 3, 4))
    print(f"| gain | tolerance | mean steps n=2 / 3 / 4 (paper {paper_per_n}) | ours/paper (geo. mean) "
          "| mean abs log ratio | reach best | median eps_S - best, trials at best | converged |")
    print("|---|---|---|---|---|---|---|---|")
    for gain in args.gains:
        for tolerance in args.tolerances:
            parameters = EstimatorParameters(gain=gain, tolerance=tolerance, variant=args.variant)
            means, reached, residuals, converged = [], [], [], []
            for row, obj, theta0, best in cases:
                result = estimate(obj, theta0, parameters)
                means.append(float(np.mean(result.steps)))
                hit = reaches_best_residual(result.epsilon, best)
                reached.append(hit.mean())
                residuals.extend((np.asarray(result.epsilon) - best)[hit].tolist())
                converged.append(np.mean(result.converged))
            means = np.array(means)
            ratio = np.log(means / paper)
            per_n = " / ".join(f"{means[contacts == n].mean():.1f}" for n in (2, 3, 4))
            print(f"| {gain:g} | {tolerance:g} | {per_n} | {np.exp(ratio.mean()):.2f} | {np.abs(ratio).mean():.2f} "
                  f"| {np.mean(reached):.3f} | {np.median(residuals):.1e} | {np.mean(converged):.3f} |", flush=True)


if __name__ == "__main__":
    main()
