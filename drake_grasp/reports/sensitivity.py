"""The sensitivity's report: Table 1 over a grid of gains and tolerances
(``analysis/convergence_sensitivity.py --json``, ``docs/results/data/sensitivity.json``), and the
lines of its table, which the script prints as it runs."""

from __future__ import annotations


def summarize_sensitivity(rows: dict) -> dict:
    """The script's JSON as it is."""
    return rows


def table_header(paper_per_n) -> str:
    paper = " / ".join(f"{value:.1f}" for value in paper_per_n)
    return (f"| gain | tolerance | mean steps n=2 / 3 / 4 (paper {paper}) | ours/paper (geo. mean) "
            "| mean abs log ratio | reach best | median eps_S - best, trials at best | converged |\n"
            "|---|---|---|---|---|---|---|---|")


def table_row(row: dict) -> str:
    per_n = " / ".join(f"{value:.1f}" for value in row["steps_mean_per_n"])
    return (f"| {row['gain']:g} | {row['tolerance']:g} | {per_n} | {row['ratio_geometric_mean']:.2f} "
            f"| {row['mean_abs_log_ratio']:.2f} | {row['reach_best']:.3f} | {row['excess_at_best_median']:.1e} "
            f"| {row['converged']:.3f} |")


def render_sensitivity(data: dict) -> str:
    lines = [table_header(data["paper_per_n"])] + [table_row(row) for row in data["rows"]]
    return (f"Published composition, the {data['trials']} trials per row of Table 1 (seed {data['seed']}); "
            "steps averaged over the ten objects per n.\n\n" + "\n".join(lines) + "\n")
