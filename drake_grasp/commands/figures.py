"""``drake-grasp figures``: regenerate every figure of the experiments."""

from __future__ import annotations

import json
from pathlib import Path

from drake_grasp.commands.common import (
    add_execution_arguments,
    non_empty,
    non_negative_int,
    open_execution,
    path_argument,
    print_json,
    writable_folder,
)


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "figures",
        help="regenerate every figure (Fig 2-4, 6, 7, 9, 10, 18-20, the Luce sweep)",
        description="Draw every figure into --out. Fig 9 and Fig 10 come from OUT/results.json "
                    "(or --results) when present, otherwise from a fresh estimator-only run of the "
                    "experiment; the sweep figure from OUT/sweep.json (or --sweep) when present.",
    )
    parser.add_argument("--out", type=non_empty, default="figures", metavar="DIR",
                        help="output folder (default figures)")
    parser.add_argument("--results", type=path_argument, default=None, metavar="PATH",
                        help="an experiment's results.json")
    parser.add_argument("--sweep", type=path_argument, default=None, metavar="PATH", help="a sweep's sweep.json")
    parser.add_argument("--seed", type=non_negative_int, default=0, help="seed of the fresh run (no results given)")
    add_execution_arguments(parser)
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.set_defaults(handler=run)


#: What each input file of the figures must be: ``(option, what it is, the keys it needs)``.
_INPUTS = {
    "results": ("--results", "an experiment's results.json", ("config", "trials")),
    "sweep": ("--sweep", "a sweep's sweep.json", ("config", "points", "best")),
}


def _load(path: Path, kind: str):
    """The complete results file ``path`` of ``kind`` (``"results"`` or ``"sweep"``, in the format
    the experiment or the sweep writes); ``ValueError`` naming the option, the file and what it
    expected otherwise."""
    from drake_grasp.experiments.runner import RESULTS_FORMAT
    from drake_grasp.experiments.sweep import SWEEP_FORMAT

    option, expected, keys = _INPUTS[kind]
    file_format = {"results": RESULTS_FORMAT, "sweep": SWEEP_FORMAT}[kind]
    what = f"{option} {str(path)!r}"
    try:
        data = json.loads(path.read_text())
    except OSError as error:
        raise ValueError(f"{what}: cannot read it: {error.strerror}") from None
    except ValueError:
        raise ValueError(f"{what} is not a JSON file (expected {expected})") from None
    if not isinstance(data, dict):
        raise ValueError(f"{what} holds a JSON {type(data).__name__}, not {expected}")
    found = data.get("format")
    if found is not None and found != file_format:
        raise ValueError(f"{what} is a {found} file, not {expected}")
    if not data.get("complete"):
        raise ValueError(f"{what} is not complete (expected {expected} of a finished run)")
    missing = [key for key in keys if key not in data]
    if missing:
        raise ValueError(f"{what} is not {expected} (it has no {', '.join(missing)})")
    return data


def run(args) -> int:
    from drake_grasp.experiments.figure_drawing import write_figures
    from drake_grasp.experiments.figure_makers import model_figures, result_figures, sweep_figures
    from drake_grasp.experiments.output_folder import folder_lock
    from drake_grasp.experiments.progress import progress_bar

    notes = []
    writable_folder(args.out, "--out")  # before OUT/sweep.json is looked for: a name too long names --out
    results_path = args.results or Path(args.out) / "results.json"
    sweep_path = args.sweep or Path(args.out) / "sweep.json"
    sweep = _load(sweep_path, "sweep") if args.sweep or sweep_path.exists() else None
    results = _load(results_path, "results") if args.results or results_path.exists() else None
    execution = open_execution(args)
    if execution.forks_workers:  # the workers are forked with the drawing libraries loaded
        from drake_grasp.experiments.figure_drawing import prepare_drawing

        prepare_drawing()
    with execution, folder_lock(args.out) as lock:
        out_dir = lock.folder
        if results is not None:
            notes.append(f"Fig 9, Fig 10 from {results_path}")
        else:
            from drake_grasp.experiments.runner import ExperimentConfig, run_experiment

            results = run_experiment(ExperimentConfig(seed=args.seed, measures=False), execution=execution)
            notes.append("Fig 9, Fig 10 from a fresh estimator-only run (seed "
                         f"{args.seed}, published and improved)")
        makers = {**model_figures(), **result_figures(results)}
        if sweep is not None:
            makers.update(sweep_figures(sweep))
            notes.append(f"sweep figure from {sweep_path}")
        else:
            notes.append("no sweep.json: run 'drake-grasp sweep --out DIR' for the sweep figure")
        with progress_bar(len(makers), "figures", args.quiet) as bar:
            paths = write_figures(makers, out_dir, progress=lambda name: bar.update(), execution=execution,
                                  reusable=tuple(model_figures()))
    if args.json:
        print_json({"figures": paths, "notes": notes})
    else:
        for name, path in paths.items():
            print(path)
        for note in notes:
            print(f"note: {note}")
    return 0
