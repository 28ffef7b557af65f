"""``drake-grasp experiment``: the paper's batch experiment (Table 1, Fig 9, Fig 10),
judged by standard grasp measures and set beside local-optimization baselines; on
solids, the experiment of :mod:`drake_grasp.experiments.spatial`."""

from __future__ import annotations

import time

from drake_grasp.commands.common import (  # noqa: F401 - split_object_names: the experiment's object lists
    add_list_argument,
    add_luce_arguments,
    add_mesh_options,
    add_regrasp_argument,
    add_run_arguments,
    estimator_parameters,
    finite_float,
    mesh_objects,
    non_empty,
    open_execution,
    print_json,
    split_object_names,
    variant_choices,
    writable_folder,
)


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
    choices = variant_choices()
    add_list_argument(parser, "--variant", choices=choices, default=["published", "improved"],
                      metavar="VARIANT",
                      help=f"compositions to run: {', '.join(choices)} (default: published improved)")
    add_luce_arguments(parser)
    add_regrasp_argument(parser, "in the runs of the regrasp variant (add it to --variant)")
    parser.add_argument("--friction", type=finite_float, default=0.5,
                        help="Coulomb coefficient of the force-closure measure (default 0.5)")
    parser.add_argument("--skip-measures", action="store_true",
                        help="run the estimator alone (no measures, no baselines; solids keep their force bound)")
    parser.add_argument("--skip-figures", action="store_true", help="write no figures")
    parser.add_argument("--mesh", nargs="+", type=non_empty, default=None, metavar="FILE",
                        help="solids from mesh files (OBJ or STL), one path a word, beside the --objects solids "
                             "(see docs/meshes.md)")
    add_mesh_options(parser, several=True)
    parser.set_defaults(handler=run, out_default="experiment-results")


def experiment_config(args, config_class, objects, **settings):
    """The settings of an experiment, ``config_class``
    (:class:`~drake_grasp.experiments.runner.ExperimentConfig` or
    :class:`~drake_grasp.experiments.spatial.SpatialExperimentConfig`) on ``objects``, from
    the options and ``settings``; the estimator's parameters are built once
    (:func:`estimator_parameters`)."""
    return config_class(
        **settings,
        objects=tuple(objects),
        contacts=tuple(args.contacts),
        trials=args.trials,
        seed=args.seed,
        variants=tuple(args.variant),
        estimator=estimator_parameters(args),
        measures=not args.skip_measures,
        friction=args.friction,
    )


def run_batch(args, config, run_experiment, write_outputs, description: str):
    """Run ``run_experiment`` with ``config`` into ``--out`` and write its files with
    ``write_outputs``, holding the folder's lock (a second run into it is refused), resuming
    finished chunks, in ``--jobs`` worker processes or on the cluster of ``--scheduler``, with
    a progress bar unless ``--quiet``. A previous run's files stay until this run's are
    complete. Returns ``(results, out_dir, number of chunks, {file name: path})``."""
    from drake_grasp.experiments.output_folder import folder_lock
    from drake_grasp.experiments.progress import progress_bar

    execution = open_execution(args)
    writable_folder(args.out or args.out_default, "--out")
    with execution, folder_lock(args.out or args.out_default) as lock:
        out_dir = lock.folder
        started = time.perf_counter()
        total = len(config.objects) * len(config.contacts)
        drawing = None
        if not args.skip_figures and execution.forks_workers:
            # Load the drawing libraries while the workers (forked first, with no thread
            # running) run the chunks; the figures' workers are then forked with them.
            import threading

            from drake_grasp.experiments.figure_drawing import prepare_drawing

            execution.start_workers(total)
            drawing = threading.Thread(target=prepare_drawing, name="prepare-drawing", daemon=True)
            drawing.start()
        with progress_bar(total, description, args.quiet) as bar:
            def advance(label):
                bar.set_postfix_str(label)
                bar.update()

            results = run_experiment(config, out_dir, progress=advance, execution=execution)
        results["seconds"] = time.perf_counter() - started
        if drawing is not None:
            drawing.join()
            execution.renew_workers()
        paths = write_outputs(results, out_dir, figures=not args.skip_figures, quiet=args.quiet,
                              execution=execution)
    return results, out_dir, total, paths


def run(args) -> int:
    planar, solids = split_object_names(args.objects)
    meshes = mesh_objects(args, args.mesh)
    if solids or meshes:  # solids (drake-grasp objects --solids, meshes): the 3-D experiment
        return run_solids(args, solids, planar, meshes)
    from drake_grasp.experiments.runner import ExperimentConfig, run_experiment, write_outputs
    from drake_grasp.experiments.tables import overall_rates, table1_markdown, table1_rows
    from drake_grasp.geometry.catalog import catalog_names

    config = experiment_config(args, ExperimentConfig, planar or catalog_names())
    results, out_dir, total, paths = run_batch(args, config, run_experiment, write_outputs, "experiment")
    run_seconds = results["seconds"]
    rates = overall_rates(results)
    if args.json:
        print_json({
            "complete": True,
            "out": str(out_dir),
            "files": paths,
            "seconds": run_seconds,
            "resumed_chunks": results["resumed_chunks"],
            "trials": len(results["trials"]),
            "rates": rates,
            "table1": table1_rows(results),
        })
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


def run_solids(args, solids, planar=(), meshes=()) -> int:
    """``drake-grasp experiment`` on solids (catalog ``solids`` and the solids of ``meshes``): run,
    write the outputs into ``--out``, print a summary."""
    from drake_grasp.experiments.spatial import SpatialExperimentConfig, run_spatial_experiment, write_spatial_outputs
    from drake_grasp.experiments.tables import spatial_table_markdown

    if planar:
        names = list(solids) + [mesh.name for mesh in meshes]
        raise ValueError("run planar objects and solids in separate experiments "
                         f"(planar: {', '.join(planar)}; solids: {', '.join(names)})")
    config = experiment_config(args, SpatialExperimentConfig, list(solids) + [mesh.name for mesh in meshes],
                               meshes=tuple(mesh.source_record() for mesh in meshes))
    results, out_dir, total, paths = run_batch(args, config, run_spatial_experiment, write_spatial_outputs,
                                               "experiment (solids)")
    if args.json:
        print_json({"complete": True, "out": str(out_dir), "files": paths, "seconds": results["seconds"],
                          "resumed_chunks": results["resumed_chunks"], "trials": len(results["trials"]),
                          "summary": [{k: v for k, v in row.items() if k != "grasp_types"}
                                      | {"grasp_types": len(row["grasp_types"])} for row in results["summary"]]})
        return 0
    print(f"{len(results['trials'])} trials on {len(config.objects)} solids, n = "
          f"{' '.join(map(str, config.contacts))}, in {results['seconds']:.1f} s "
          f"({results['resumed_chunks']} of {total} chunks resumed)\n")
    print(spatial_table_markdown(results))
    print(f"results: {paths['spatial_results.json']}")
    return 0
