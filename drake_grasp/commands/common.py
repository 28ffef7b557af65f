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
    group.add_argument("--mesh", default=None, metavar="FILE",
                       help="a solid from a mesh file (OBJ or STL): its convex hull (see docs/meshes.md)")
    add_mesh_options(parser)


def add_mesh_options(parser, several: bool = False) -> None:
    """``--scale``, ``--density`` and ``--mesh-name``: how the ``--mesh`` files are read."""
    from ..meshes import DEFAULT_DENSITY

    parser.add_argument("--scale", type=float, default=None, metavar="S",
                        help="--mesh: factor from the file's units to metres (default 1)")
    parser.add_argument("--density", type=float, default=None, metavar="D",
                        help=f"--mesh: density of the body, kg/m^3 (default {DEFAULT_DENSITY:g}, the printed prisms')")
    parser.add_argument("--mesh-name", nargs="+" if several else None, default=None, metavar="NAME",
                        help="--mesh: " + ("names of the meshes, in their order" if several else "name of the mesh")
                             + " (default: the file stem)")


def mesh_objects(args, files) -> list:
    """The solids of the mesh ``files`` (:func:`drake_grasp.meshes.load_mesh_object`) with
    ``--scale``, ``--density`` and ``--mesh-name``; ValueError naming the option and the problem."""
    from ..convex_object import positive_size
    from ..meshes import DEFAULT_DENSITY, load_mesh_object

    names = getattr(args, "mesh_name", None)
    names = [] if names is None else [names] if isinstance(names, str) else list(names)
    if not files:
        for option, value in (("--scale", args.scale), ("--density", args.density), ("--mesh-name", names or None)):
            if value is not None:
                raise ValueError(f"{option} is for --mesh")
        return []
    if len(names) > len(files):
        raise ValueError(f"--mesh-name gives {len(names)} names for {len(files)} meshes")
    scale = 1.0 if args.scale is None else positive_size("--scale", args.scale)
    density = DEFAULT_DENSITY if args.density is None else positive_size("--density", args.density)
    objects = []
    for index, path in enumerate(files):
        name = names[index] if index < len(names) else None
        try:
            objects.append(load_mesh_object(path, scale=scale, density=density, name=name))
        except ValueError as error:
            raise ValueError(f"--mesh {error}") from None
    return objects


def resolve_object(args):
    """The object named by ``--object`` / ``--vertices`` / ``--mesh`` (ValueError on bad input)."""
    from ..catalog import get_object
    from ..objects import ConvexPolygon, parse_vertices

    meshes = mesh_objects(args, [args.mesh] if getattr(args, "mesh", None) is not None else [])
    if meshes:
        return meshes[0]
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
    parser.add_argument("--jobs", type=int, default=None,
                        help="worker processes (default: the cores available, at most 2)")
    parser.add_argument("--out", default=None, metavar="DIR", help="output folder")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    parser.add_argument("--json", action="store_true", help="print one JSON object")


def worker_processes(args) -> int:
    """``--jobs``, or the default number of worker processes (ValueError below 1)."""
    from ..experiments.batch import default_jobs

    if args.jobs is None:
        return default_jobs()
    if args.jobs < 1:
        raise ValueError(f"--jobs must be at least 1, got {args.jobs}")
    return args.jobs
