"""``drake-grasp sweep``: the Luce parameter sweep of §3.1.4 (worst-case and average scores)."""

from __future__ import annotations

import time

from drake_grasp.commands.common import (
    add_list_argument,
    add_run_arguments,
    estimator_parameters,
    finite_float,
    half_turn_angle,
    open_execution,
    print_json,
    split_object_names,
    variant_choices,
    writable_folder,
)


def register(subparsers) -> None:
    from drake_grasp.experiments.sweep import DEFAULT_R, DEFAULT_SIGMA

    parser = subparsers.add_parser(
        "sweep",
        help="sweep the Luce switching surface (r, theta, sigma) over the catalog",
        description="Run the estimator for every (r, theta, sigma) of a grid on every catalog object "
                    "and score each point by the fraction of trials that reach the best residual "
                    "(worst case over objects and average). Writes sweep.json, sweep.csv and "
                    "luce_sweep.png into --out; resumes an interrupted sweep.",
    )
    add_run_arguments(parser, trials_default=20)
    parser.add_argument("--variant", choices=variant_choices(), default="published",
                        help="composition (default published)")
    add_list_argument(parser, "--r", item=finite_float, default=list(DEFAULT_R), metavar="R",
                      help=f"switching distances (default {' '.join(f'{v:g}' for v in DEFAULT_R)})")
    add_list_argument(parser, "--theta", item=half_turn_angle, default=None, metavar="THETA",
                      help="orientations, rad or multiples of pi such as -pi/8, reduced to [-pi, pi] "
                           "(default -pi/4 -pi/8 0 pi/8 pi/4)")
    add_list_argument(parser, "--sigma", item=finite_float, default=list(DEFAULT_SIGMA), metavar="S",
                      help=f"steepness values (default {' '.join(f'{v:g}' for v in DEFAULT_SIGMA)})")
    parser.add_argument("--skip-figures", action="store_true", help="write no figure")
    parser.set_defaults(handler=run, out_default="sweep-results")


def planar_objects(names) -> list:
    """The planar catalog objects named by ``--objects`` (``ValueError`` naming a solid: the
    sweep's score needs the best residual, which is searched over the faces of a polygon)."""
    from drake_grasp.geometry.catalog import catalog_names

    planar, solids = split_object_names(names)
    if solids:
        raise ValueError(f"--objects: the sweep runs on the planar objects ({', '.join(catalog_names())}); "
                         f"{', '.join(solids)} {'is a solid' if len(solids) == 1 else 'are solids'}")
    return planar


def run(args) -> int:
    from drake_grasp.geometry.catalog import catalog_names
    from drake_grasp.experiments.batch import write_files
    from drake_grasp.experiments.figure_makers import SWEEP_FIGURE, figure_files, sweep_figures
    from drake_grasp.experiments.output_folder import folder_lock
    from drake_grasp.experiments.progress import progress_bar
    from drake_grasp.experiments.sweep import DEFAULT_THETA, SweepConfig, run_sweep, sweep_csv

    config = SweepConfig(
        r_values=tuple(args.r),
        theta_values=tuple(args.theta) if args.theta else DEFAULT_THETA,
        sigma_values=tuple(args.sigma),
        objects=tuple(planar_objects(args.objects)) if args.objects else tuple(catalog_names()),
        contacts=tuple(args.contacts),
        trials=args.trials,
        seed=args.seed,
        estimator=estimator_parameters(args),
    )
    execution = open_execution(args)
    writable_folder(args.out or args.out_default, "--out")
    with execution, folder_lock(args.out or args.out_default) as lock:
        started = time.perf_counter()
        with progress_bar(len(config.points()), "sweep", args.quiet) as bar:
            def advance(point):
                bar.set_postfix_str(f"r={point['r']:g} θ={point['theta']:.2f} σ={point['sigma']:g}")
                bar.update()

            sweep = run_sweep(config, lock.folder, progress=advance, execution=execution)
        sweep["seconds"] = time.perf_counter() - started
        figures = {} if args.skip_figures else sweep_figures(sweep)
        files = write_files(lock.folder, {"sweep.csv": sweep_csv(sweep)}, figures, "sweep.json", sweep, args.quiet,
                            execution=execution, run_files=(*SweepConfig.TABLE_FILES, *figure_files(SWEEP_FIGURE)))
    if args.json:
        print_json({"complete": True, "files": files, "best": sweep["best"],
                          "best_by_worst_case": sweep["best_by_worst_case"], "published": sweep["published"],
                          "published_rank": sweep["published_rank"], "points": len(sweep["points"]),
                          "seconds": sweep["seconds"]})
        return 0
    best = sweep["best"]
    print(f"{len(sweep['points'])} grid points x {len(config.objects)} objects x n = "
          f"{' '.join(map(str, config.contacts))} x {config.trials} trials in {sweep['seconds']:.1f} s "
          f"({sweep['resumed_points']} points resumed)")
    for label, point in (("best (average, then worst case)", best),
                         ("best by worst case", sweep["best_by_worst_case"])):
        print(f"{label}: r = {point['r']:g}, theta = {point['theta']:.4f}, sigma = {point['sigma']:g}: "
              f"average {point['average_score']:.2f}, worst {point['worst_score']:.2f} "
              f"({point['worst_object']}), {point['steps_mean']:.0f} steps")
    published = sweep["published"]
    if published is not None:
        print(f"published (0.01, 0, 500): worst {published['worst_score']:.2f} ({published['worst_object']}), "
              f"average {published['average_score']:.2f}, rank {sweep['published_rank']} of {len(sweep['points'])}")
    print(f"results: {files['sweep.json']}")
    return 0
