"""``drake-grasp figures``: regenerate every figure of the experiments."""

from __future__ import annotations

import json
from pathlib import Path

from .common import add_execution_arguments, open_execution


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "figures",
        help="regenerate every figure (Fig 2-4, 6, 7, 9, 10, 18-20, the Luce sweep)",
        description="Draw every figure into --out. Fig 9 and Fig 10 come from OUT/results.json "
                    "(or --results) when present, otherwise from a fresh estimator-only run of the "
                    "experiment; the sweep figure from OUT/sweep.json (or --sweep) when present.",
    )
    parser.add_argument("--out", default="figures", metavar="DIR", help="output folder (default figures)")
    parser.add_argument("--results", default=None, metavar="PATH", help="an experiment's results.json")
    parser.add_argument("--sweep", default=None, metavar="PATH", help="a sweep's sweep.json")
    parser.add_argument("--seed", type=int, default=0, help="seed of the fresh run (no results given)")
    add_execution_arguments(parser)
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.set_defaults(handler=run)


def _load(path: Path, kind: str):
    try:
        data = json.loads(path.read_text())
    except OSError as error:
        raise ValueError(f"cannot read {kind} {str(path)!r}: {error.strerror}") from None
    except ValueError:
        raise ValueError(f"{str(path)!r} is not a JSON file") from None
    if not data.get("complete"):
        raise ValueError(f"{str(path)!r} is not a complete {kind}")
    return data


def run(args) -> int:
    from ..experiments.figures import model_figures, result_figures, sweep_figures, write_figures
    from ..experiments.output_folder import folder_lock
    from ..experiments.progress import progress_bar

    execution = open_execution(args)
    if execution.forks_workers:  # the workers are forked with the drawing libraries loaded
        from ..experiments.figures import prepare_drawing

        prepare_drawing()
    with folder_lock(args.out) as lock, execution:
        out_dir = lock.folder
        notes = []
        results_path = Path(args.results) if args.results else out_dir / "results.json"
        if args.results or results_path.exists():
            results = _load(results_path, "experiment results")
            notes.append(f"Fig 9, Fig 10 from {results_path}")
        else:
            from ..experiments.runner import ExperimentConfig, run_experiment

            results = run_experiment(ExperimentConfig(seed=args.seed, measures=False), execution=execution)
            notes.append("Fig 9, Fig 10 from a fresh estimator-only run (seed "
                         f"{args.seed}, published and improved)")
        makers = {**model_figures(), **result_figures(results)}
        sweep_path = Path(args.sweep) if args.sweep else out_dir / "sweep.json"
        if args.sweep or sweep_path.exists():
            makers.update(sweep_figures(_load(sweep_path, "sweep")))
            notes.append(f"sweep figure from {sweep_path}")
        else:
            notes.append("no sweep.json: run 'drake-grasp sweep --out DIR' for the sweep figure")
        with progress_bar(len(makers), "figures", args.quiet) as bar:
            paths = write_figures(makers, out_dir, progress=lambda name: bar.update(), execution=execution,
                                  reusable=tuple(model_figures()))
    if args.json:
        print(json.dumps({"figures": paths, "notes": notes}))
    else:
        for name, path in paths.items():
            print(path)
        for note in notes:
            print(f"note: {note}")
    return 0
