"""Argument helpers shared by the subcommands."""

from __future__ import annotations

import argparse
import math


def number_list(text: str, name: str) -> list[float]:
    """Parse ``"a,b,c"`` into floats; ``ValueError`` naming ``name`` otherwise."""
    items = [item for item in str(text).replace(" ", "").split(",") if item != ""]
    if not items:
        raise ValueError(f"{name} is empty")
    out = []
    for item in items:
        try:
            value = float(item)
        except ValueError:
            raise ValueError(f"{name}: {item!r} is not a number") from None
        if not math.isfinite(value):
            raise ValueError(f"{name}: {item!r} is not a finite number")
        out.append(value)
    return out


def positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be at least 1, got {value}")
    return value


def add_object_arguments(parser) -> None:
    group = parser.add_mutually_exclusive_group()
    group.add_argument("--object", default=None, metavar="NAME",
                       help="catalog object (see 'drake-grasp objects'); default: square")
    group.add_argument("--vertices", default=None, metavar='"x,y x,y ..."',
                       help="a convex polygon given by its vertices (metres, any orientation), "
                            "or a convex polyhedron given by x,y,z triples")


def resolve_object(args):
    """The object named by ``--object`` / ``--vertices`` (ValueError on bad input)."""
    from ..objects import ConvexPolygon, get_object, parse_vertices

    if args.vertices is not None:
        tokens = str(args.vertices).replace(";", " ").split()
        if tokens and all(token.count(",") == 2 for token in tokens):
            from ..solids import ConvexPolyhedron, parse_vertices_3d

            return ConvexPolyhedron(parse_vertices_3d(args.vertices), name="custom",
                                    display_name="Custom polyhedron")
        return ConvexPolygon(parse_vertices(args.vertices), name="custom", display_name="Custom polygon")
    return get_object(args.object or "square")


def add_stopping_arguments(parser) -> None:
    """``--gain``, ``--tolerance``, ``--max-steps``; not given: the estimator's defaults
    (:func:`estimator_parameters`)."""
    from ..estimator import EstimatorParameters

    defaults = EstimatorParameters()
    parser.add_argument("--gain", type=float, default=None, help=f"K_WC of Eq 37 (default {defaults.gain:g})")
    parser.add_argument("--tolerance", type=float, default=None,
                        help=f"convergence: max |delta theta| below this, rad (default {defaults.tolerance:g})")
    parser.add_argument("--max-steps", type=int, default=None, help=f"step cap (default {defaults.max_steps})")


def add_luce_arguments(parser) -> None:
    """``--luce-r``, ``--luce-theta``, ``--luce-sigma``: the switching surface (App D);
    not given: the published values (:func:`estimator_parameters`)."""
    from ..behaviours import LuceParameters

    defaults = LuceParameters()
    parser.add_argument("--luce-r", type=float, default=None, help=f"switching line distance r ({defaults.r:g})")
    parser.add_argument("--luce-theta", type=float, default=None,
                        help=f"switching line orientation theta, rad ({defaults.theta:g})")
    parser.add_argument("--luce-sigma", type=float, default=None,
                        help=f"switching steepness sigma ({defaults.sigma:g})")


def variant_choices() -> tuple:
    """The names of the compositions (:data:`~drake_grasp.behaviours.COMPOSITIONS`): the
    choices of ``--variant``."""
    from ..behaviours import COMPOSITIONS

    return tuple(COMPOSITIONS)


def add_estimator_arguments(parser) -> None:
    add_stopping_arguments(parser)
    parser.add_argument("--bias", default=None, metavar="tfx,tfy,tmz",
                        help="task wrench bias t of Eq 10 (normalized, in [-1, 1]); "
                             "solids: tfx,tfy,tfz,tmx,tmy,tmz")
    add_luce_arguments(parser)
    parser.add_argument("--variant", choices=variant_choices(), default="published",
                        help="composition: the paper's Luce rule (published), the exact-slope rule "
                             "that hands curved-surface slopes back to force closure (improved), or "
                             "Luce weighted by gradient magnitudes (gradient_weighted)")


def estimator_parameters(args):
    """EstimatorParameters from the parsed options (ValueError on bad values), built once and
    handed on whole: ``--gain``, ``--tolerance``, ``--max-steps``, ``--luce-r``,
    ``--luce-theta``, ``--luce-sigma``, ``--bias`` and one ``--variant``, those the command has
    and is given; the estimator's defaults for the others (``experiment`` runs a list of
    variants, which its settings hold beside these parameters)."""
    from ..behaviours import LuceParameters
    from ..estimator import EstimatorParameters

    given = lambda name: getattr(args, name, None) is not None
    values = {name: getattr(args, name) for name in ("gain", "tolerance", "max_steps") if given(name)}
    luce = {name: getattr(args, f"luce_{name}") for name in ("r", "theta", "sigma") if given(f"luce_{name}")}
    if luce:
        values["luce"] = LuceParameters(**luce)
    if isinstance(getattr(args, "variant", None), str):
        values["variant"] = args.variant
    if getattr(args, "bias", None):
        values["task_wrench"] = tuple(number_list(args.bias, "--bias"))
    return EstimatorParameters(**values)


def add_run_arguments(parser, trials_default: int) -> None:
    """Options shared by ``experiment`` and ``sweep``: objects, contacts, trials, seed, estimator."""
    parser.add_argument("--objects", nargs="+", default=None, metavar="NAME",
                        help="catalog objects (default: the ten of Fig 8), or solids")
    parser.add_argument("--contacts", nargs="+", type=int, default=[2, 3, 4], metavar="N",
                        help="numbers of contacts (default: 2 3 4)")
    parser.add_argument("--trials", type=int, default=trials_default,
                        help=f"trials per object and number of contacts (default {trials_default})")
    parser.add_argument("--seed", type=int, default=0, help="seed of the random initial configurations")
    add_stopping_arguments(parser)
    add_execution_arguments(parser)
    parser.add_argument("--out", default=None, metavar="DIR", help="output folder")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    parser.add_argument("--json", action="store_true", help="print one JSON object")


def add_execution_arguments(parser) -> None:
    """``--jobs`` and ``--scheduler``: where the batch work runs (:func:`open_execution`)."""
    parser.add_argument("--jobs", type=int, default=None,
                        help="worker processes (default: the cores available, at most 2); with "
                             "--scheduler local, the workers of the local Dask cluster")
    parser.add_argument("--scheduler", default=None, metavar="ADDRESS",
                        help="run the tasks on a Dask cluster: the scheduler's address (tcp://host:8786), "
                             "or 'local' for a Dask cluster on this machine (needs the cluster extra)")


def open_execution(args):
    """The :class:`~drake_grasp.experiments.execution.Execution` of ``--jobs`` and
    ``--scheduler`` (not yet entered; ValueError on bad values)."""
    from ..experiments.execution import Execution

    scheduler = getattr(args, "scheduler", None)
    if scheduler is not None and not scheduler.strip():
        raise ValueError("--scheduler is empty: give 'local' or an address such as tcp://host:8786")
    return Execution(worker_processes(args), scheduler)


def worker_processes(args) -> int:
    """``--jobs``, or the default number of worker processes (ValueError below 1)."""
    from ..experiments.batch import default_jobs

    if args.jobs is None:
        return default_jobs()
    if args.jobs < 1:
        raise ValueError(f"--jobs must be at least 1, got {args.jobs}")
    return args.jobs
