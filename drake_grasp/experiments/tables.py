"""Summaries and tables of the experiments, on the planar catalog: Table 1 side by
side with the paper, the grasp types of Fig 9, the rates of the standard measures
and of the baselines; on the solids: one row per (solid, n, variant) and its grasp
types (CSV and Markdown).

Both share the statistics of a set of trials (rates, means, the grasp types of
:func:`grasp_type_summary`) and the formats of the cells and of a Markdown table.

Statistics: the standard deviation of the step counts of Table 1 is the sample
standard deviation (``ddof = 1``); the paper does not say which it used (with 100
trials the two differ by 0.5 %). The table of the solids gives the population
standard deviation (``ddof = 0``).
"""

from __future__ import annotations

import csv
import io
import json
import math
from collections import defaultdict

import numpy as np

from drake_grasp.experiments.baselines import BASELINE_METHODS, BASELINES
from drake_grasp.model.evaluation import reaches_best_residual
from drake_grasp.experiments.published import published_lookup


def _group(records, keys):
    groups = defaultdict(list)
    for record in records:
        groups[tuple(record[k] for k in keys)].append(record)
    return groups


def _rate(records, key):
    """The fraction of ``records`` holding ``key`` where it is true (None when none holds it)."""
    values = [bool(r[key]) for r in records if key in r]
    return float(np.mean(values)) if values else None


def _mean_of(entries, key):
    """The mean of ``key`` over the entries where it is given (None when none gives it)."""
    values = [float(e[key]) for e in entries if e.get(key) is not None]
    return float(np.mean(values)) if values else None


def _min_of(entries, key):
    values = [float(e[key]) for e in entries if e.get(key) is not None]
    return float(np.min(values)) if values else None


def markdown_table(header, rows) -> str:
    """A Markdown table: the ``header`` cells, a rule, then one line per row of cells."""
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(cell) for cell in row) + " |" for row in rows]
    return "\n".join(lines) + "\n"


def _display_names(results):
    return {o["name"]: o.get("display_name", o["name"]) for o in results["objects"]}


# ----------------------------------------------------------------------------
# The planar experiment: summaries.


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
        entry["ferrari_canny_mean"] = _mean_of(records, "ferrari_canny")
        entry.update(regrasp_summary(records, n))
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


def regrasp_summary(records, num_contacts: int) -> dict:
    """The regrasp supervisor's means over a set of trials (``{}`` when they were not supervised):
    relocations (mean and largest), moved contacts, lifts, slides, candidates scored and finger
    motions (the ``n`` initial placements and every moved contact)."""
    if not records or "relocations" not in records[0]:
        return {}
    out = {f"{key}_mean": _mean_of(records, key)
           for key in ("relocations", "moved_contacts", "lifts", "slides", "candidates")}
    out["relocations_max"] = int(max(r["relocations"] for r in records))
    out["finger_motions_mean"] = num_contacts + out["moved_contacts_mean"]
    return out


_BEST_CACHE = {}


def _best_value(name, n):
    if (name, n) not in _BEST_CACHE:
        from drake_grasp.model.evaluation import best_residual
        from drake_grasp.geometry.catalog import get_object

        _BEST_CACHE[(name, n)] = best_residual(get_object(name), n).residual
    return _BEST_CACHE[(name, n)]


def grasp_type_summary(records, best_types=()) -> list:
    """Distinct final grasp types of a set of trials, most frequent first (then by label; Fig 9):
    count, fraction, residuals, whether the type is one of ``best_types`` and the best trial."""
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


# ----------------------------------------------------------------------------
# The planar experiment: tables.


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
    lines = []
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
        lines.append(cells)
    return markdown_table(header, lines)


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
            for key in ("relocations_mean", "finger_motions_mean"):
                if key in entry:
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
    return BASELINE_METHODS.index(method) if method in BASELINE_METHODS else len(BASELINE_METHODS)


def measures_csv(results) -> str:
    rows = measures_rows(results)
    columns = list(dict.fromkeys(k for row in rows for k in row))
    return _csv(rows, columns)


def _abbreviation(method):
    """A baseline's abbreviation (:data:`~drake_grasp.experiments.baselines.BASELINES`), a variant's name."""
    return BASELINES[method][1] if method in BASELINES else method


def measures_markdown(results) -> str:
    """Two Markdown tables: the standard measures of the estimator's grasps and
    the estimator against the baselines, for each composition."""
    rows = measures_rows(results)
    variants = results["config"]["variants"]
    methods = sorted({b["method"] for b in results["summary"]["baselines"]}, key=_method_order)
    header = ["Object", "n", "best ε_S"]
    for variant in variants:
        header += [f"{variant}: best ε", "equil.", f"FC μ={results['config']['friction']:g}", "Q_L1"]
    cells = []
    for row in rows:
        cells.append([row["name"], str(row["contacts"]), _e(row["best_epsilon"])])
        for variant in variants:
            cells[-1] += [_pct(row.get(f"{variant}_best_residual")), _pct(row.get(f"{variant}_equilibrium")),
                          _pct(row.get(f"{variant}_force_closure")),
                          _f(row.get(f"{variant}_ferrari_canny_mean"), 3)]
    measures = markdown_table(header, cells)
    supervised = [v for v in variants if any(f"{v}_relocations_mean" in row for row in rows)]
    header = ["Object", "n"]
    for variant in variants:
        header += [f"{variant}: best", "mean ε_S", "steps"] + (["relocations"] if variant in supervised else [])
    for method in methods:
        label = _abbreviation(method)
        header += [f"{label}: best", "mean ε_S", "evals", "multistart"]
    cells = []
    for row in rows:
        cells.append([row["name"], str(row["contacts"])])
        for variant in variants:
            cells[-1] += [_pct(row.get(f"{variant}_best_residual")), _e(row.get(f"{variant}_epsilon_mean")),
                          _f(row.get(f"{variant}_steps_mean"), 0)]
            if variant in supervised:
                cells[-1].append(_f(row.get(f"{variant}_relocations_mean"), 2))
        for method in methods:
            reached = row.get(f"{method}_multistart_reached_best")
            cells[-1] += [_pct(row.get(f"{method}_best_residual")), _e(row.get(f"{method}_epsilon_mean")),
                          _f(row.get(f"{method}_evaluations_mean"), 0),
                          "–" if reached is None else ("yes" if reached else "no")]
    baselines = markdown_table(header, cells)
    header = ["over all (object, n)", "reach best ε_S (mean)", "worst (object, n)", "equilibrium",
              "FC with friction", "mean ε_S", "evaluations per trial", "evaluations per best"]
    cells = []
    for name, entry in overall_rates(results).items():
        cost = entry.get("steps_mean", entry.get("evaluations_mean"))
        cells.append([_abbreviation(name), _pct(entry["best_residual"]),
                      _pct(entry["worst_best_residual"]), _pct(entry.get("equilibrium")),
                      _pct(entry.get("force_closure")), _e(entry["epsilon_mean"]), _f(cost, 0),
                      _f(entry["evaluations_per_best"], 0)])
    return measures + "\n" + baselines + "\n" + markdown_table(header, cells)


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


# ----------------------------------------------------------------------------
# The regrasp supervisor against multistart local search.


def multistart_rate(rate, starts):
    """The chance that at least one of ``starts`` independent starts succeeds when one does with
    probability ``rate``: ``1 - (1 - rate)^starts`` (``starts`` may be fractional: a mean)."""
    if rate is None:
        return None
    return 1.0 - (1.0 - rate) ** starts


def _per(value, rate):
    return None if value is None or not rate else value / rate


def regrasp_rows(results) -> list:
    """Per (object, n): every variant's reach-best rate, steps, relocations and finger motions, and
    every baseline's single-start rate, its multistart rate with as many starts as the regrasp
    variant makes placements (``1 +`` its mean relocations, and ``1 + K``), its metric
    evaluations and finger motions per success (a restart moves all n fingers)."""
    summary = results["summary"]
    names = _display_names(results)
    variants = results["config"]["variants"]
    supervised = [v for v in variants if any("relocations_mean" in e for e in summary["estimator"]
                                            if e["variant"] == v)]
    budget = max((results["parameters"][v].get("relocation_budget", 0) for v in supervised), default=0)
    methods = sorted({b["method"] for b in summary["baselines"]}, key=_method_order)
    rows = []
    for name, n in _row_order(results):
        row = {"object": name, "name": names.get(name, name), "contacts": n}
        placements = None
        for variant in variants:
            entry = _entry(summary, variant, name, n)
            if entry is None:
                continue
            rate = entry["best_residual"]
            row[f"{variant}_best_residual"] = rate
            row[f"{variant}_steps_mean"] = entry["steps_mean"]
            row[f"{variant}_steps_per_best"] = _per(entry["steps_mean"], rate)
            if "relocations_mean" in entry:
                row[f"{variant}_relocations_mean"] = entry["relocations_mean"]
                row[f"{variant}_relocations_max"] = entry["relocations_max"]
                row[f"{variant}_candidates_per_best"] = _per(entry["candidates_mean"], rate)
                row[f"{variant}_finger_motions_per_best"] = _per(entry["finger_motions_mean"], rate)
                placements = 1.0 + entry["relocations_mean"] if placements is None else placements
            else:
                row[f"{variant}_finger_motions_per_best"] = _per(float(n), rate)
        for method in methods:
            entry = _baseline(summary, method, name, n)
            if entry is None:
                continue
            rate = entry["best_residual"]
            row[f"{method}_best_residual"] = rate
            row[f"{method}_multistart_mean_starts"] = None if placements is None else multistart_rate(rate, placements)
            row[f"{method}_multistart_budget"] = multistart_rate(rate, 1 + budget) if budget else None
            row[f"{method}_evaluations_per_best"] = _per(entry["evaluations_mean"], rate)
            row[f"{method}_finger_motions_per_best"] = _per(float(n), rate)
        rows.append(row)
    return rows


def regrasp_markdown(results) -> str:
    """The regrasp supervisor beside the other variants and multistart local search (Markdown)."""
    rows = regrasp_rows(results)
    variants = results["config"]["variants"]
    methods = sorted({b["method"] for b in results["summary"]["baselines"]}, key=_method_order)
    budget = max((p.get("relocation_budget", 0) for p in results["parameters"].values()), default=0)
    header = ["Object", "n"]
    for variant in variants:
        header += [f"{variant}: best", "steps", "fingers/best"]
        if any(f"{variant}_relocations_mean" in row for row in rows):
            header += ["relocations (max)", "candidates/best"]
    for method in methods:
        label = _abbreviation(method)
        header += [f"{label}: best (1 start)", "same starts", f"{1 + budget} starts", "evals/best", "fingers/best"]
    cells = []
    for row in rows:
        cells.append([row["name"], str(row["contacts"])])
        for variant in variants:
            cells[-1] += [_pct(row.get(f"{variant}_best_residual")), _f(row.get(f"{variant}_steps_mean"), 0),
                          _f(row.get(f"{variant}_finger_motions_per_best"), 1)]
            if f"{variant}_relocations_mean" in row:
                cells[-1] += [f"{_f(row[f'{variant}_relocations_mean'], 2)} ({row[f'{variant}_relocations_max']})",
                              _f(row.get(f"{variant}_candidates_per_best"), 1)]
            elif any(f"{variant}_relocations_mean" in other for other in rows):
                cells[-1] += ["–", "–"]
        for method in methods:
            cells[-1] += [_pct(row.get(f"{method}_best_residual")), _pct(row.get(f"{method}_multistart_mean_starts")),
                          _pct(row.get(f"{method}_multistart_budget")),
                          _f(row.get(f"{method}_evaluations_per_best"), 0),
                          _f(row.get(f"{method}_finger_motions_per_best"), 1)]
    return markdown_table(header, cells)


_SOLID_BEST_CACHE = {}


#: The most face assignments :func:`solid_best_residual` searches exhaustively; a solid with more
#: (a fine mesh: a hull of F facets has C(F + n - 1, n) of them) has no best residual in the tables.
EXHAUSTIVE_ASSIGNMENTS = 20_000


def solid_best_residual(solid, num_contacts: int):
    """The best residual of a solid (a catalog solid or one from a mesh) with n contacts: on a
    polyhedron the facet model's, by the exhaustive
    :func:`~drake_grasp.model.evaluation.best_face_assignment` (cached per solid), or None when it has
    more than :data:`EXHAUSTIVE_ASSIGNMENTS` face assignments; on a curved solid (the sphere, the
    cylinder) 0 for two contacts or more (two opposite contacts on the curved surface, at the same
    height, already balance), None for one."""
    key = (json.dumps(solid.to_dict(), sort_keys=True), num_contacts)
    if key not in _SOLID_BEST_CACHE:
        from drake_grasp.model.evaluation import best_face_assignment

        if not solid.facet_model_is_exact:
            value = 0.0 if num_contacts >= 2 else None
        elif math.comb(solid.num_faces + num_contacts - 1, num_contacts) > EXHAUSTIVE_ASSIGNMENTS:
            value = None
        else:
            value = best_face_assignment(solid, num_contacts).residual
        _SOLID_BEST_CACHE[key] = value
    return _SOLID_BEST_CACHE[key]


def result_solids(results) -> dict:
    """The solids of a spatial results record by name, rebuilt from its object records (catalog
    solids and solids from meshes alike, :func:`~drake_grasp.geometry.catalog.object_from_record`)."""
    from drake_grasp.geometry.catalog import object_from_record

    return {record["name"]: object_from_record(record) for record in results["objects"]}


def spatial_regrasp_markdown(results) -> str:
    """Every variant on the solids, one row per (solid, n), with the exact-metric descent as a
    multistart baseline: the rate of reaching the facet model's best residual (polyhedra,
    :func:`solid_best_residual`), the null-space rate, steps, relocations, finger motions per
    success (Markdown)."""
    display = _display_names(results)
    variants = results["config"]["variants"]
    rows = {}
    for entry in results["summary"]:
        rows.setdefault((entry["object"], entry["contacts"]), {})[entry["variant"]] = entry
    supervised = [v for v in variants if any("relocations_mean" in e for r in rows.values() for e in r.values()
                                            if e["variant"] == v)]
    trials = _group(results["trials"], ("object", "contacts", "variant"))
    descents = _group(results.get("descent", []), ("object", "contacts"))
    header = ["Solid", "n", "best ε_S"]
    for variant in variants:
        header += [f"{variant}: best", "ε_S ≤ 1e-4", "steps", "conv."]
        if variant in supervised:
            header += ["relocations (max)", "fingers/best"]
    header += ["descent: best", "same starts"]
    cells = []
    solids = result_solids(results)
    for (name, n), entries in rows.items():
        best = solid_best_residual(solids[name], n)
        reach = lambda records: (None if best is None or not records
                                 else float(np.mean(reaches_best_residual([r["epsilon"] for r in records], best))))
        line = [display.get(name, name), n, _e(best)]
        placements = None
        for variant in variants:
            entry = entries.get(variant, {})
            rate = reach(trials.get((name, n, variant), []))
            line += [_pct(rate), _pct(entry.get("sufficient")), _f(entry.get("steps_mean"), 0),
                     _pct(entry.get("converged"))]
            if variant in supervised:
                line += [f"{_f(entry.get('relocations_mean'), 2)} ({entry.get('relocations_max', '–')})",
                         _f(_per(entry.get("finger_motions_mean"), rate), 1)]
                placements = placements or 1.0 + entry.get("relocations_mean", 0.0)
        descent = reach(descents.get((name, n), []))
        line += [_pct(descent), _pct(multistart_rate(descent, placements) if placements else None)]
        cells.append(line)
    return markdown_table(header, cells)


def grasp_types_markdown(results) -> str:
    """The distinct grasp types per (variant, object, n) with fractions and residuals (Fig 9)."""
    names = _display_names(results)
    header = ["variant", "Object", "n", "type (faces)", "fraction", "ε_S mean", "ε_S range", "best faces",
              "best ε_S"]
    order = {key: i for i, key in enumerate(_row_order(results))}
    entries = sorted(results["summary"]["estimator"],
                     key=lambda e: (results["config"]["variants"].index(e["variant"]),
                                    order.get((e["object"], e["contacts"]), 0)))
    rows = [[entry["variant"], names.get(entry["object"], entry["object"]), entry["contacts"], kind["type"],
             _pct(kind["fraction"]), _e(kind["epsilon_mean"]), f"{_e(kind['epsilon_min'])}–{_e(kind['epsilon_max'])}",
             "yes" if kind["is_best"] else "", "yes" if kind.get("reaches_best") else ""]
            for entry in entries for kind in entry["grasp_types"]]
    return markdown_table(header, rows)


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


# ----------------------------------------------------------------------------
# The experiment on solids: summaries and tables.

#: What the summary of the solids keeps of each grasp type (:func:`grasp_type_summary`).
SPATIAL_GRASP_TYPE_KEYS = ("type", "fraction", "epsilon_mean", "epsilon_max")


def spatial_grasp_types(records) -> list:
    """Grasp types of a set of trials on a solid: label, fraction, mean and max residual,
    most frequent first (:func:`grasp_type_summary`)."""
    return [{key: kind[key] for key in SPATIAL_GRASP_TYPE_KEYS} for kind in grasp_type_summary(records)]


def summarize_spatial_chunk(chunk: dict, variant: str) -> dict:
    """The statistics of one (solid, n, variant) row of the tables of the solids."""
    records = [r for r in chunk["trials"] if r["variant"] == variant]
    steps = np.array([r["steps"] for r in records], dtype=float)
    epsilon = np.array([r["epsilon"] for r in records])
    summary = {
        "object": chunk["object"],
        "contacts": chunk["contacts"],
        "variant": variant,
        "trials": len(records),
        "steps_mean": float(steps.mean()),
        "steps_std": float(steps.std()),
        "converged": _rate(records, "converged"),
        "epsilon_median": float(np.median(epsilon)),
        "sufficient": _rate(records, "sufficient"),
        "force_bound": chunk["force_bound"]["residual"],
        "at_force_bound": _rate(records, "at_force_bound"),
        "grasp_types": spatial_grasp_types(records),
        "equilibrium": _rate(records, "equilibrium"),
        "force_closure": _rate(records, "force_closure"),
        "ferrari_canny_mean": _mean_of(records, "ferrari_canny"),
        "frictionless_force_closure": _rate(records, "frictionless_force_closure"),
        "rank_max": max((r["rank"] for r in records if "rank" in r), default=None),
        **regrasp_summary(records, chunk["contacts"]),
    }
    descent = chunk["descent"]
    if descent:
        summary["descent"] = {
            "steps_mean": float(np.mean([r["steps"] for r in descent])),
            "converged": _rate(descent, "converged"),
            "epsilon_median": float(np.median([r["epsilon"] for r in descent])),
            "sufficient": _rate(descent, "sufficient"),
            "at_force_bound": _rate(descent, "at_force_bound"),
            "equilibrium": _rate(descent, "equilibrium"),
            "force_closure": _rate(descent, "force_closure"),
            "ferrari_canny_mean": _mean_of(descent, "ferrari_canny"),
            "grasp_types": len(spatial_grasp_types(descent)),
        }
    return summary


def _short(value):
    if value is None:
        return "–"
    if value < 1e-12:  # rounding of an exact zero
        return "0"
    return f"{value:.2f}" if value >= 0.01 else f"{value:.0e}"


SPATIAL_TABLE_COLUMNS = ("solid", "n", "variant", "steps", "converged", "eps_median", "sufficient",
                         "force_bound", "at_bound", "types", "top_type", "equilibrium", "force_closure",
                         "ferrari_canny", "frictionless_fc", "descent_steps", "descent_sufficient",
                         "descent_at_bound", "descent_force_closure")


def _spatial_table_values(row, display):
    top = row["grasp_types"][0]
    d = row.get("descent", {})
    return [display.get(row["object"], row["object"]), row["contacts"], row["variant"],
            f"{row['steps_mean']:.0f} ± {row['steps_std']:.0f}", _pct(row["converged"]),
            _e(row["epsilon_median"]), _pct(row["sufficient"]), _short(row["force_bound"]),
            _pct(row["at_force_bound"]), len(row["grasp_types"]),
            f"{top['type']} ({_pct(top['fraction'])}, ε {_e(top['epsilon_mean'])})",
            _pct(row["equilibrium"]), _pct(row["force_closure"]), _f(row["ferrari_canny_mean"], 3),
            _pct(row["frictionless_force_closure"]),
            "–" if not d else _f(d["steps_mean"], 0), _pct(d.get("sufficient")),
            _pct(d.get("at_force_bound")), _pct(d.get("force_closure"))]


def spatial_table_markdown(results) -> str:
    """The table of the experiment on solids (Markdown), one row per (solid, n, variant); with a
    supervised variant, its relocations (mean and largest) as a last column."""
    display = _display_names(results)
    friction = results["config"]["friction"]
    header = ["Solid", "n", "variant", "steps (mean ± sd)", "conv.", "median ε_S", "ε_S ≤ 1e-4",
              "force bound", "at bound", "types", "top type (share, mean ε_S)", "equilibrium",
              f"FC μ={friction:g}", "Ferrari–Canny", "FC μ=0", "descent steps", "descent ε_S ≤ 1e-4",
              "descent at bound", f"descent FC μ={friction:g}"]
    rows = [_spatial_table_values(row, display) for row in results["summary"]]
    if any("relocations_mean" in row for row in results["summary"]):
        header.append("relocations (max)")
        for values, row in zip(rows, results["summary"]):
            values.append(f"{_f(row['relocations_mean'], 2)} ({row['relocations_max']})"
                          if "relocations_mean" in row else "–")
    return markdown_table(header, rows)


def spatial_compact_table_markdown(results, variant: str = "published") -> str:
    """The table of the solids for one variant with the columns that vary (frictionless force
    closure, always 0 for n <= 6, is left out)."""
    display = _display_names(results)
    friction = results["config"]["friction"]
    header = ["Solid", "n", "steps", "conv.", "ε_S ≤ 1e-4", "bound", "at bound", "types",
              "top type (share, mean ε_S)", "equil.", f"FC μ={friction:g}", "F–C", "descent: ε_S ≤ 1e-4",
              "at bound", f"FC μ={friction:g}"]
    columns = (0, 1, 3, 4, 6, 7, 8, 9, 10, 11, 12, 13, 16, 17, 18)
    rows = [[values[c] for c in columns] for values in
            (_spatial_table_values(row, display) for row in results["summary"] if row["variant"] == variant)]
    return markdown_table(header, rows)


def spatial_table_csv(results) -> str:
    """The table of the solids as CSV (:data:`SPATIAL_TABLE_COLUMNS`; object names as in the results)."""
    lines = [",".join(SPATIAL_TABLE_COLUMNS)]
    for row in results["summary"]:
        values = _spatial_table_values(row, {})
        lines.append(",".join(f'"{v}"' if "," in str(v) or "±" in str(v) else str(v) for v in values))
    return "\n".join(lines) + "\n"


def spatial_grasp_types_markdown(results) -> str:
    """Every grasp type per (solid, n, variant): faces (canonical), share, residual."""
    display = _display_names(results)
    header = ["Solid", "n", "variant", "grasp type (faces)", "share", "mean ε_S", "max ε_S"]
    rows = [[display.get(row["object"], row["object"]), row["contacts"], row["variant"], entry["type"],
             _pct(entry["fraction"]), _e(entry["epsilon_mean"]), _e(entry["epsilon_max"])]
            for row in results["summary"] for entry in row["grasp_types"]]
    return markdown_table(header, rows)
