"""Benchmark of the normalized variant and the regrasp supervisor: the full planar experiment
(the ten objects of Fig 8, n = 2, 3, 4) and the full experiment on solids (n = 3, 4), each with
the published, normalized and regrasp variants, the measures, the baselines and the tables (as
``drake-grasp experiment`` writes them), and the wall time of the whole run.

Prints, per (object, n), each variant's rate of reaching the best residual (planar) or a null
space (solids), its mean steps and the supervisor's relocations, then the figures the goals
are stated in (docs/regrasp.md). Asserts nothing (speed and rate goals are not tests).
"""

from __future__ import annotations

import argparse
import os
import resource
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

#: The variants run: the published one (the reference of the goals) and the two new ones.
VARIANTS = ("published", "normalized", "regrasp")
NEW_VARIANTS = ("normalized", "regrasp")


def _stage_seconds(results) -> dict:
    """Seconds summed over the chunks, per stage (each variant's estimator, the measures, the baselines)."""
    out = {}
    for timing in results["timings"].values():
        for stage, seconds in timing.items():
            out[stage] = out.get(stage, 0.0) + seconds
    return out


def _load() -> str:
    return "load average " + " ".join(f"{x:.2f}" for x in os.getloadavg())


def _cpu_seconds() -> float:
    """User and system CPU seconds of this process and its (finished) workers."""
    own, children = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + children.ru_utime + children.ru_stime


def run(kind, variants, objects, contacts, trials, execution, out, figures):
    """Run the ``kind`` experiment (``"planar"``, ``"solids"``) on ``execution`` (an open
    :class:`~drake_grasp.experiments.execution.Execution`) and write its files into ``out``, as
    ``drake-grasp experiment`` does; returns ``(results, wall seconds)``."""
    from drake_grasp.experiments import runner, spatial

    config_class, run_experiment, write = {
        "planar": (runner.ExperimentConfig, runner.run_experiment, runner.write_outputs),
        "solids": (spatial.SpatialExperimentConfig, spatial.run_spatial_experiment, spatial.write_spatial_outputs),
    }[kind]
    config = config_class(variants=variants, trials=trials, contacts=tuple(contacts),
                          **({"objects": tuple(objects)} if objects else {}))
    started = time.perf_counter()
    results = run_experiment(config, execution=execution)
    write(results, out, figures=figures, execution=execution)
    return results, time.perf_counter() - started


def _cell(value, digits=2):
    return "–" if value is None else f"{value:.{digits}f}"


def report_planar(results):
    from drake_grasp.experiments.tables import overall_rates

    entries = {(e["variant"], e["object"], e["contacts"]): e for e in results["summary"]["estimator"]}
    rows = sorted({(e["object"], e["contacts"]) for e in results["summary"]["estimator"]},
                  key=lambda key: (results["config"]["objects"].index(key[0]), key[1]))
    print("\nplanar: rate of reaching the best residual, mean steps, relocations (mean, max)")
    print("| object | n | published best, steps | normalized best, steps | regrasp best, steps, relocations |")
    print("|---|---|---|---|---|")
    empty = {"best_residual": None, "steps_mean": None}
    for name, n in rows:
        p, q, r = (entries.get((v, name, n), empty) for v in VARIANTS)
        print(f"| {name} | {n} | {_cell(p['best_residual'])}, {_cell(p['steps_mean'], 0)} | "
              f"{q['best_residual']:.2f}, {q['steps_mean']:.0f} | {r['best_residual']:.2f}, {r['steps_mean']:.0f}, "
              f"{r['relocations_mean']:.2f} ({r['relocations_max']}) |")
    supervised = [entries[("regrasp", name, n)] for name, n in rows]
    trials = sum(e["trials"] for e in supervised)
    overall = sum(e["best_residual"] * e["trials"] for e in supervised) / trials
    worst = min(supervised, key=lambda e: e["best_residual"])
    steps = {v: sum(entries[(v, name, n)]["steps_mean"] * entries[(v, name, n)]["trials"] for name, n in rows)
             for v in VARIANTS if (v, rows[0][0], rows[0][1]) in entries}
    relocations = sum(e["relocations_mean"] * e["trials"] for e in supervised) / trials
    ratio = f"{steps['regrasp'] / steps['published']:.2f}" if "published" in steps else "–"
    print(f"regrasp: all trials {overall:.3f} reach the best residual (goal >= 0.99); worst row "
          f"{worst['object']} n={worst['contacts']} {worst['best_residual']:.2f} (goal >= 0.95); "
          f"{relocations:.2f} relocations per trial (goal <= 2); total steps {ratio} x published (goal <= 3)")
    for name, entry in overall_rates(results).items():
        print(f"  {name}: reach best {entry['best_residual']:.3f} (mean over rows), evaluations per best "
              f"{_cell(entry.get('evaluations_per_best'), 0)}")
    if ("published", rows[0][0], rows[0][1]) not in entries:
        return {}
    return {n: np.mean([entries[("published", o, m)]["steps_mean"] for o, m in rows if m == n])
            for n in sorted({m for _, m in rows})}


def _reach_best(results, name, n, variant):
    """The rate of the trials of ``variant`` that reach the facet model's best residual of a polyhedral
    solid (:func:`~drake_grasp.experiments.tables.solid_best_residual`; None on a curved one)."""
    from drake_grasp.model.evaluation import reaches_best_residual
    from drake_grasp.experiments.tables import result_solids, solid_best_residual

    best = solid_best_residual(result_solids(results)[name], n)
    epsilon = [r["epsilon"] for r in results["trials"]
               if r["object"] == name and r["contacts"] == n and r["variant"] == variant]
    return None if best is None or not epsilon else float(np.mean(reaches_best_residual(epsilon, best)))


def report_solids(results, planar_steps):
    rows = {}
    for entry in results["summary"]:
        rows.setdefault((entry["object"], entry["contacts"]), {})[entry["variant"]] = entry
    print("\nsolids: null-space rate (eps_S <= 1e-4), mean steps, converged within the step cap, relocations; "
          "the rate of reaching the facet model's best residual (polyhedra)")
    print("| solid | n | published null, steps, conv. | normalized null, steps, conv., steps / planar | "
          "regrasp null, steps, relocations | best: published, normalized, regrasp |")
    print("|---|---|---|---|---|---|")
    missed = []
    empty = {"sufficient": None, "steps_mean": None, "converged": None}
    for (name, n), entry in rows.items():
        p, q, r = (entry.get(v, empty) for v in VARIANTS)
        ratio = q["steps_mean"] / planar_steps[n] if n in planar_steps else None
        print(f"| {name} | {n} | {_cell(p['sufficient'])}, {_cell(p['steps_mean'], 0)}, {_cell(p['converged'])} | "
              f"{q['sufficient']:.2f}, {q['steps_mean']:.0f}, {q['converged']:.2f}, {_cell(ratio)} | "
              f"{r['sufficient']:.2f}, {r['steps_mean']:.0f}, {r['relocations_mean']:.2f} "
              f"({r['relocations_max']}) | "
              + ", ".join(_cell(_reach_best(results, name, n, v)) for v in VARIANTS) + " |")
        if ratio is not None and ratio > 2 or q["converged"] < 0.99:
            missed.append(f"{name} n={n} normalized steps")
        if p["sufficient"] is not None and q["sufficient"] < p["sufficient"]:
            missed.append(f"{name} n={n} normalized null space {q['sufficient']:.2f} < published {p['sufficient']:.2f}")
        if n == 4 and r["sufficient"] < 0.9:
            missed.append(f"{name} n=4 regrasp null space {r['sufficient']:.2f}")
    print("goals missed on solids: " + ("; ".join(missed) if missed else "none"))


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--trials", type=int, default=100, help="trials per (object, n) (100: the full runs)")
    parser.add_argument("--jobs", type=int, default=2, help="worker processes")
    parser.add_argument("--scheduler", default=None, metavar="ADDRESS",
                        help="a Dask scheduler's address, or 'local' for a Dask cluster of --jobs workers")
    parser.add_argument("--objects", nargs="*", default=None, help="planar objects (default: the ten of Fig 8)")
    parser.add_argument("--solids", nargs="*", default=None, help="solids (default: the whole catalog)")
    parser.add_argument("--planar-contacts", nargs="+", type=int, default=[2, 3, 4])
    parser.add_argument("--solid-contacts", nargs="+", type=int, default=[3, 4])
    parser.add_argument("--skip-figures", action="store_true", help="write the tables only")
    parser.add_argument("--new-only", action="store_true",
                        help="run the normalized and regrasp variants alone (no published reference)")
    return parser


def main(argv=None):
    args = build_parser().parse_args(argv)
    from drake_grasp.experiments.execution import Execution

    variants = NEW_VARIANTS if args.new_only else VARIANTS

    print(f"machine: {os.cpu_count()} cores, {_load()} (shared: other work may be running); "
          f"variants {' '.join(variants)}")
    with tempfile.TemporaryDirectory() as folder, Execution(args.jobs, args.scheduler) as execution:
        for part in ("planar", "solids"):
            (Path(folder) / part).mkdir()
        started, cpu = time.perf_counter(), _cpu_seconds()
        planar, planar_seconds = run("planar", variants, args.objects, args.planar_contacts, args.trials, execution,
                                     Path(folder) / "planar", not args.skip_figures)
        solids, solid_seconds = run("solids", variants, args.solids, args.solid_contacts, args.trials, execution,
                                     Path(folder) / "solids", not args.skip_figures)
        total, cpu = time.perf_counter() - started, _cpu_seconds() - cpu
    for label, results, seconds in (("planar", planar, planar_seconds), ("solids", solids, solid_seconds)):
        stages = ", ".join(f"{stage} {value:.0f} s" for stage, value in _stage_seconds(results).items())
        print(f"{label} run ({len(results['trials'])} estimator trials, measures, baselines, tables"
              f"{'' if args.skip_figures else ', figures'}): {seconds:.1f} s wall; chunk stages summed over the "
              f"workers: {stages}")
    where = f"{args.jobs} processes" + (f" (Dask: {args.scheduler})" if args.scheduler else "")
    print(f"whole run: {total:.1f} s wall with {where} (goal: 600 s), {cpu:.0f} CPU seconds "
          f"(about {cpu / args.jobs:.0f} s of wall on {args.jobs} idle cores); {_load()}")
    planar_steps = report_planar(planar)
    report_solids(solids, planar_steps)


if __name__ == "__main__":
    main()
