"""Summaries and tables of an experiment: Table 1 side by side with the paper,
the grasp types of Fig 9, the rates of the standard measures and of the
baselines (CSV and Markdown).

Statistics: the standard deviation of the step counts is the sample
standard deviation (``ddof = 1``); the paper does not say which it used
(with 100 trials the two differ by 0.5 %).
"""

from __future__ import annotations

import csv
import io
import math
from collections import defaultdict

import numpy as np

from ..evaluation import reaches_best_residual
from .published import published_lookup


def _group(records, keys):
    groups = defaultdict(list)
    for record in records:
        groups[tuple(record[k] for k in keys)].append(record)
    return groups


def _rate(records, key):
    values = [r[key] for r in records if key in r]
    return float(np.mean(values)) if values else None


def summarize(results: dict) -> dict:
    """Per (variant, object, n) and per (method, object, n) statistics of a results dict."""
    estimator = []
    best = results.get("best", {})
    for (variant, name, n), records in _group(results["trials"], ("variant", "object", "contacts")).items():
        steps = np.array([r["steps"] for r in records], dtype=float)
        epsilon = np.array([r["epsilon"] for r in records], dtype=float)
        entry = {
            "variant": variant,
            "object": name,
            "contacts": n,
            "trials": len(records),
            "steps_mean": float(steps.mean()),
            "steps_std": float(steps.std(ddof=1)) if len(steps) > 1 else 0.0,
            "steps_median": float(np.median(steps)),
            "steps_max": int(steps.max()),
            "converged": _rate(records, "converged"),
            "epsilon_mean": float(epsilon.mean()),
            "epsilon_median": float(np.median(epsilon)),
            "epsilon_max": float(epsilon.max()),
        }
        for key in ("best_residual", "best_type", "equilibrium", "force_closure"):
            entry[key] = _rate(records, key)
        qualities = [r["ferrari_canny"] for r in records if "ferrari_canny" in r]
        entry["ferrari_canny_mean"] = float(np.mean(qualities)) if qualities else None
        best_types = set(best.get(name, {}).get(str(n), {}).get("types", []))
        entry["grasp_types"] = grasp_type_summary(records, best_types)
        best_value = best.get(name, {}).get(str(n), {}).get("residual")
        if best_value is None:  # estimator-only runs: the exhaustive search is cheap
            best_value = _best_value(name, n)
        for kind in entry["grasp_types"]:
            kind["reaches_best"] = reaches_best_residual(kind["epsilon_mean"], best_value)
        estimator.append(entry)
    baselines = []
    for (method, name, n), records in _group(results.get("baselines", []), ("method", "object", "contacts")).items():
        epsilon = np.array([r["epsilon"] for r in records], dtype=float)
        evaluations = np.array([r["evaluations"] for r in records], dtype=float)
        reference = best.get(name, {}).get(str(n))
        entry = {
            "method": method,
            "object": name,
            "contacts": n,
            "trials": len(records),
            "best_residual": _rate(records, "best_residual"),
            "best_type": _rate(records, "best_type"),
            "converged": _rate(records, "converged"),
            "epsilon_mean": float(epsilon.mean()),
            "epsilon_median": float(np.median(epsilon)),
            "evaluations_mean": float(evaluations.mean()),
            "evaluations_total": int(evaluations.sum()),
            "multistart_best_epsilon": float(epsilon.min()),
            "multistart_reached_best": (None if reference is None
                                        else reaches_best_residual(epsilon.min(), reference["residual"])),
        }
        baselines.append(entry)
    return {"estimator": estimator, "baselines": baselines}


_BEST_CACHE = {}


def _best_value(name, n):
    if (name, n) not in _BEST_CACHE:
        from ..evaluation import best_residual
        from ..catalog import get_object

        _BEST_CACHE[(name, n)] = best_residual(get_object(name), n).residual
    return _BEST_CACHE[(name, n)]


def grasp_type_summary(records, best_types=()) -> list:
    """Distinct final grasp types of a chunk, most frequent first (Fig 9)."""
    total = len(records)
    out = []
    for (label,), group in _group(records, ("grasp_type",)).items():
        epsilon = np.array([r["epsilon"] for r in group])
        example = group[int(np.argmin(epsilon))]
        out.append({
            "type": label,
            "count": len(group),
            "fraction": len(group) / total,
            "epsilon_mean": float(epsilon.mean()),
            "epsilon_min": float(epsilon.min()),
            "epsilon_max": float(epsilon.max()),
            "is_best": label in best_types,
            "example_trial": int(example["trial"]),
            "example_theta": example["theta_final"],
        })
    out.sort(key=lambda t: (-t["count"], t["type"]))
    return out


def _entry(summary, variant, name, n):
    for entry in summary["estimator"]:
        if entry["variant"] == variant and entry["object"] == name and entry["contacts"] == n:
            return entry
    return None


def _baseline(summary, method, name, n):
    for entry in summary["baselines"]:
        if entry["method"] == method and entry["object"] == name and entry["contacts"] == n:
            return entry
    return None


def _row_order(results):
    """(object, n) pairs of the run, in the paper's Table 1 order, then any others."""
    run = [(o, n) for o in results["config"]["objects"] for n in results["config"]["contacts"]]
    try:
        published = list(published_lookup())
    except ValueError:
        published = []
    ordered = [key for key in published if key in run]
    return ordered + [key for key in run if key not in ordered]


def _display_names(results):
    return {o["name"]: o.get("display_name", o["name"]) for o in results["objects"]}


def table1_rows(results) -> list:
    """Table 1 side by side: one dict per (object, n) with the paper's and every variant's steps."""
    summary = results["summary"]
    try:
        published = published_lookup()
    except ValueError:
        published = {}
    names = _display_names(results)
    rows = []
    for name, n in _row_order(results):
        paper = published.get((name, n))
        row = {
            "object": name,
            "name": paper.paper_name if paper else names.get(name, name),
            "contacts": n,
            "paper_mean": paper.mean_steps if paper else None,
            "paper_std": paper.std_steps if paper else None,
        }
        for variant in results["config"]["variants"]:
            entry = _entry(summary, variant, name, n)
            if entry is None:
                continue
            row[f"{variant}_mean"] = entry["steps_mean"]
            row[f"{variant}_std"] = entry["steps_std"]
            row[f"{variant}_ratio"] = (entry["steps_mean"] / paper.mean_steps) if paper else None
            row[f"{variant}_converged"] = entry["converged"]
            row[f"{variant}_epsilon_median"] = entry["epsilon_median"]
        rows.append(row)
    return rows


def _csv(rows, columns) -> str:
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=columns, extrasaction="ignore", lineterminator="\n")
    writer.writeheader()
    for row in rows:
        writer.writerow({k: _csv_value(row.get(k)) for k in columns})
    return buffer.getvalue()


def _csv_value(value):
    if value is None:
        return ""
    if isinstance(value, float):
        return f"{value:.6g}"
    return value


def table1_csv(results) -> str:
    variants = results["config"]["variants"]
    columns = ["object", "name", "contacts", "paper_mean", "paper_std"]
    for variant in variants:
        columns += [f"{variant}_{k}" for k in ("mean", "std", "ratio", "converged", "epsilon_median")]
    return _csv(table1_rows(results), columns)


def _f(value, digits=1):
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "–"
    return f"{value:.{digits}f}"


def _pct(value):
    return "–" if value is None else f"{100 * value:.0f}%"


def _e(value):
    return "–" if value is None else f"{value:.1e}"


def table1_markdown(results) -> str:
    """Table 1 (mean ± std of the steps) beside the paper's, one column pair per variant."""
    variants = results["config"]["variants"]
    header = ["Object", "n", "paper mean ± std"]
    for variant in variants:
        header += [f"{variant} mean ± std", f"{variant} / paper", f"{variant} conv.", f"{variant} median ε_S"]
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for row in table1_rows(results):
        cells = [row["name"], str(row["contacts"]),
                 f"{_f(row['paper_mean'], 2)} ± {_f(row['paper_std'], 2)}" if row["paper_mean"] else "–"]
        for variant in variants:
            if f"{variant}_mean" not in row:
                cells += ["–"] * 4
                continue
            cells += [f"{_f(row[f'{variant}_mean'])} ± {_f(row[f'{variant}_std'])}",
                      _f(row[f"{variant}_ratio"], 2), _pct(row[f"{variant}_converged"]),
                      _e(row[f"{variant}_epsilon_median"])]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def measures_rows(results) -> list:
    """Items 5-7 per (object, n): every variant's measure rates and every baseline's."""
    summary = results["summary"]
    names = _display_names(results)
    methods = sorted({b["method"] for b in summary["baselines"]}, key=_method_order)
    rows = []
    for name, n in _row_order(results):
        reference = results.get("best", {}).get(name, {}).get(str(n))
        row = {"object": name, "name": names.get(name, name), "contacts": n,
               "best_epsilon": reference["residual"] if reference else None,
               "best_types": " ".join(reference["types"]) if reference else ""}
        for variant in results["config"]["variants"]:
            entry = _entry(summary, variant, name, n)
            if entry is None:
                continue
            for key in ("best_residual", "best_type", "equilibrium", "force_closure", "ferrari_canny_mean",
                        "epsilon_mean", "steps_mean"):
                row[f"{variant}_{key}"] = entry[key]
        for method in methods:
            entry = _baseline(summary, method, name, n)
            if entry is None:
                continue
            for key in ("best_residual", "best_type", "epsilon_mean", "evaluations_mean",
                        "multistart_reached_best"):
                row[f"{method}_{key}"] = entry[key]
        rows.append(row)
    return rows


def _method_order(method):
    order = ("gradient_descent", "nelder_mead", "bfgs")
    return order.index(method) if method in order else len(order)


def measures_csv(results) -> str:
    rows = measures_rows(results)
    columns = list(dict.fromkeys(k for row in rows for k in row))
    return _csv(rows, columns)


METHOD_NAMES = {"gradient_descent": "GD", "nelder_mead": "NM", "bfgs": "BFGS"}


def measures_markdown(results) -> str:
    """Two Markdown tables: the standard measures of the estimator's grasps and
    the estimator against the baselines, for each composition."""
    rows = measures_rows(results)
    variants = results["config"]["variants"]
    methods = sorted({b["method"] for b in results["summary"]["baselines"]}, key=_method_order)
    out = []
    header = ["Object", "n", "best ε_S"]
    for variant in variants:
        header += [f"{variant}: best ε", "equil.", f"FC μ={results['config']['friction']:g}", "Q_L1"]
    out.append("| " + " | ".join(header) + " |")
    out.append("|" + "---|" * len(header))
    for row in rows:
        cells = [row["name"], str(row["contacts"]), _e(row["best_epsilon"])]
        for variant in variants:
            cells += [_pct(row.get(f"{variant}_best_residual")), _pct(row.get(f"{variant}_equilibrium")),
                      _pct(row.get(f"{variant}_force_closure")),
                      _f(row.get(f"{variant}_ferrari_canny_mean"), 3)]
        out.append("| " + " | ".join(cells) + " |")
    out.append("")
    header = ["Object", "n"]
    for variant in variants:
        header += [f"{variant}: best", "mean ε_S", "steps"]
    for method in methods:
        label = METHOD_NAMES.get(method, method)
        header += [f"{label}: best", "mean ε_S", "evals", "multistart"]
    out.append("| " + " | ".join(header) + " |")
    out.append("|" + "---|" * len(header))
    for row in rows:
        cells = [row["name"], str(row["contacts"])]
        for variant in variants:
            cells += [_pct(row.get(f"{variant}_best_residual")), _e(row.get(f"{variant}_epsilon_mean")),
                      _f(row.get(f"{variant}_steps_mean"), 0)]
        for method in methods:
            reached = row.get(f"{method}_multistart_reached_best")
            cells += [_pct(row.get(f"{method}_best_residual")), _e(row.get(f"{method}_epsilon_mean")),
                      _f(row.get(f"{method}_evaluations_mean"), 0),
                      "–" if reached is None else ("yes" if reached else "no")]
        out.append("| " + " | ".join(cells) + " |")
    out.append("")
    out.append("| over all (object, n) | reach best ε_S (mean) | worst (object, n) | equilibrium | "
               "FC with friction | mean ε_S | evaluations per trial | evaluations per best |")
    out.append("|---|---|---|---|---|---|---|---|")
    for name, entry in overall_rates(results).items():
        cost = entry.get("steps_mean", entry.get("evaluations_mean"))
        out.append(f"| {METHOD_NAMES.get(name, name)} | {_pct(entry['best_residual'])} | "
                   f"{_pct(entry['worst_best_residual'])} | {_pct(entry.get('equilibrium'))} | "
                   f"{_pct(entry.get('force_closure'))} | {_e(entry['epsilon_mean'])} | {_f(cost, 0)} | "
                   f"{_f(entry['evaluations_per_best'], 0)} |")
    return "\n".join(out) + "\n"


def overall_rates(results) -> dict:
    """Averages over every (object, n) of the run: per variant and per baseline."""
    summary = results["summary"]
    out = {}
    for variant in results["config"]["variants"]:
        entries = [e for e in summary["estimator"] if e["variant"] == variant]
        out[variant] = {key: _mean_of(entries, key) for key in
                        ("best_residual", "best_type", "equilibrium", "force_closure", "converged",
                         "steps_mean", "epsilon_mean")}
        out[variant]["worst_best_residual"] = _min_of(entries, "best_residual")
        out[variant]["evaluations_per_best"] = _per_success(entries, "steps_mean")
    for method in sorted({b["method"] for b in summary["baselines"]}, key=_method_order):
        entries = [e for e in summary["baselines"] if e["method"] == method]
        out[method] = {key: _mean_of(entries, key) for key in
                       ("best_residual", "best_type", "converged", "evaluations_mean", "epsilon_mean")}
        out[method]["worst_best_residual"] = _min_of(entries, "best_residual")
        out[method]["multistart_reached_best"] = _mean_of(entries, "multistart_reached_best")
        out[method]["evaluations_per_best"] = _per_success(entries, "evaluations_mean")
    return out


def _per_success(entries, cost_key):
    """Evaluations spent per trial that reached the best residual, over all entries
    (the expected cost of restarting from random configurations until one does;
    an estimator step evaluates each behaviour's model once and counts as one)."""
    if not entries or any(e.get("best_residual") is None for e in entries):
        return None
    cost = sum(e[cost_key] * e["trials"] for e in entries)
    successes = sum(e["best_residual"] * e["trials"] for e in entries)
    return float(cost / successes) if successes else None


def _mean_of(entries, key):
    values = [float(e[key]) for e in entries if e.get(key) is not None]
    return float(np.mean(values)) if values else None


def _min_of(entries, key):
    values = [float(e[key]) for e in entries if e.get(key) is not None]
    return float(np.min(values)) if values else None


def grasp_types_markdown(results) -> str:
    """The distinct grasp types per (variant, object, n) with fractions and residuals (Fig 9)."""
    names = _display_names(results)
    lines = ["| variant | Object | n | type (faces) | fraction | ε_S mean | ε_S range | best faces | best ε_S |",
             "|---|---|---|---|---|---|---|---|---|"]
    order = {key: i for i, key in enumerate(_row_order(results))}
    entries = sorted(results["summary"]["estimator"],
                     key=lambda e: (results["config"]["variants"].index(e["variant"]),
                                    order.get((e["object"], e["contacts"]), 0)))
    for entry in entries:
        for kind in entry["grasp_types"]:
            lines.append(f"| {entry['variant']} | {names.get(entry['object'], entry['object'])} | "
                         f"{entry['contacts']} | {kind['type']} | {_pct(kind['fraction'])} | "
                         f"{_e(kind['epsilon_mean'])} | {_e(kind['epsilon_min'])}–{_e(kind['epsilon_max'])} | "
                         f"{'yes' if kind['is_best'] else ''} | {'yes' if kind.get('reaches_best') else ''} |")
    return "\n".join(lines) + "\n"


def grasp_types_csv(results) -> str:
    rows = []
    for entry in results["summary"]["estimator"]:
        for kind in entry["grasp_types"]:
            rows.append({"variant": entry["variant"], "object": entry["object"], "contacts": entry["contacts"],
                         **{k: kind.get(k) for k in ("type", "count", "fraction", "epsilon_mean", "epsilon_min",
                                                     "epsilon_max", "is_best", "reaches_best")}})
    columns = ["variant", "object", "contacts", "type", "count", "fraction", "epsilon_mean", "epsilon_min",
               "epsilon_max", "is_best", "reaches_best"]
    return _csv(rows, columns)
