"""``drake-grasp experiment``: the paper's batch experiment (Table 1, Fig 9, Fig 10),
judged by standard grasp measures and set beside local-optimization baselines."""

from __future__ import annotations

import json
import time

from .common import add_luce_arguments, add_run_arguments, luce_parameters, stopping_settings, worker_processes


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "experiment",
        help="reproduce Table 1, Fig 9 and Fig 10 and judge the grasps (measures, baselines)",
        description="Run the grasp estimator from seeded random initial configurations on every "
                    "catalog object with 2, 3 and 4 contacts (the paper's §3.1.4), judge every final "
                    "grasp with standard measures and compare with local optimization of the exact "
                    "metric. Writes results.json, table1.csv, table1.md, measures.csv/.md, "
                    "grasp_types.csv/.md and the figures into --out; resumes an interrupted run.",
    )
    add_run_arguments(parser, trials_default=100)
    parser.add_argument("--variant", nargs="+", default=["published", "improved"],
                        metavar="VARIANT",
                        help="compositions to run: published, improved, gradient_weighted "
                             "(default: published improved)")
    add_luce_arguments(parser)
    parser.add_argument("--friction", type=float, default=0.5,
                        help="Coulomb coefficient of the force-closure measure (default 0.5)")
    parser.add_argument("--skip-measures", action="store_true",
                        help="run the estimator alone (no measures, no baselines)")
    parser.add_argument("--skip-figures", action="store_true", help="write no figures")
    parser.set_defaults(handler=run, out_default="experiment-results")


def experiment_config(args):
    from ..experiments.runner import ExperimentConfig
    from ..catalog import catalog_names

    return ExperimentConfig(
        objects=tuple(args.objects) if args.objects else tuple(catalog_names()),
        contacts=tuple(args.contacts),
        trials=args.trials,
        seed=args.seed,
        variants=tuple(args.variant),
        **stopping_settings(args),
        luce=luce_parameters(args),
        measures=not args.skip_measures,
        friction=args.friction,
    )


def write_outputs(results, out_dir, figures: bool = True, quiet: bool = True) -> dict:
    """Write results.json, the tables and (optionally) the figures; returns ``{name: path}``."""
    from ..experiments.tables import (
        grasp_types_csv,
        grasp_types_markdown,
        measures_csv,
        measures_markdown,
        table1_csv,
        table1_markdown,
    )
    from ..io import atomic_write_json, atomic_write_text

    paths = {}
    for name, text in (("table1.csv", table1_csv(results)), ("table1.md", table1_markdown(results)),
                       ("grasp_types.csv", grasp_types_csv(results)),
                       ("grasp_types.md", grasp_types_markdown(results))):
        paths[name] = str(atomic_write_text(out_dir / name, text))
    if results["config"]["measures"]:
        paths["measures.csv"] = str(atomic_write_text(out_dir / "measures.csv", measures_csv(results)))
        paths["measures.md"] = str(atomic_write_text(out_dir / "measures.md", measures_markdown(results)))
    if figures:
        from ..experiments.figures import model_figures, result_figures, write_figures
        from ..experiments.progress import progress_bar

        makers = {**model_figures(), **result_figures(results)}
        with progress_bar(len(makers), "figures", quiet) as bar:
            written = write_figures(makers, out_dir, progress=lambda name: bar.update())
        paths.update({f"{name}.png": path for name, path in written.items()})
    # Last: the complete results file, so that it never precedes its tables.
    paths["results.json"] = str(atomic_write_json(out_dir / "results.json", results))
    return paths


def run(args) -> int:
    from ..experiments.batch import remove_stale_results
    from ..experiments.progress import progress_bar
    from ..experiments.runner import run_experiment
    from ..experiments.tables import overall_rates, table1_markdown, table1_rows
    from ..io import ensure_directory

    from ..spatial.experiments import run_solids_command, split_object_names

    planar, solids = split_object_names(args.objects)
    if solids:  # solids (drake-grasp objects --solids): the 3-D experiment
        return run_solids_command(args, solids, planar)
    config = experiment_config(args)
    out_dir = ensure_directory(args.out or args.out_default)
    remove_stale_results(out_dir / "results.json", config)
    started = time.perf_counter()
    total = len(config.objects) * len(config.contacts)
    with progress_bar(total, "experiment", args.quiet) as bar:
        def advance(label):
            bar.set_postfix_str(label)
            bar.update()

        results = run_experiment(config, out_dir, progress=advance, jobs=worker_processes(args))
    run_seconds = time.perf_counter() - started
    results["seconds"] = run_seconds
    paths = write_outputs(results, out_dir, figures=not args.skip_figures, quiet=args.quiet)
    rates = overall_rates(results)
    if args.json:
        print(json.dumps({
            "complete": True,
            "out": str(out_dir),
            "files": paths,
            "seconds": run_seconds,
            "resumed_chunks": results["resumed_chunks"],
            "trials": len(results["trials"]),
            "rates": rates,
            "table1": table1_rows(results),
        }))
        return 0
    print(f"{len(results['trials'])} trials ({', '.join(config.variants)}) on {len(config.objects)} objects, "
          f"n = {' '.join(map(str, config.contacts))}, in {run_seconds:.1f} s "
          f"({results['resumed_chunks']} of {total} chunks resumed)\n")
    print(table1_markdown(results))
    for name, entry in rates.items():
        parts = [f"{key.replace('_', ' ')} {value:.3g}" for key, value in entry.items() if value is not None]
        print(f"  {name}: " + ", ".join(parts))
    print(f"\nresults: {paths['results.json']}")
    return 0
