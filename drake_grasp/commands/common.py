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


def add_estimator_arguments(parser) -> None:
    parser.add_argument("--gain", type=float, default=None, help="K_WC of Eq 37 (default 0.1)")
    parser.add_argument("--tolerance", type=float, default=None,
                        help="convergence: max |delta theta| below this, rad (default 1e-4)")
    parser.add_argument("--max-steps", type=int, default=None, help="step cap (default 2000)")
    parser.add_argument("--bias", default=None, metavar="tfx,tfy,tmz",
                        help="task wrench bias t of Eq 10 (normalized, in [-1, 1]); "
                             "solids: tfx,tfy,tfz,tmx,tmy,tmz")
    parser.add_argument("--luce-r", type=float, default=None, help="switching line distance r (0.01)")
    parser.add_argument("--luce-theta", type=float, default=None,
                        help="switching line orientation theta, rad (0)")
    parser.add_argument("--luce-sigma", type=float, default=None,
                        help="switching steepness sigma (500)")
    parser.add_argument("--variant", choices=("published", "improved"), default="published",
                        help="composition: the paper's Luce rule or the gradient-weighted one")


def estimator_parameters(args):
    """EstimatorParameters from the parsed options (ValueError on bad values)."""
    from ..behaviours import LuceParameters
    from ..estimator import EstimatorParameters

    defaults = EstimatorParameters()
    luce_defaults = LuceParameters()
    luce = LuceParameters(
        r=luce_defaults.r if args.luce_r is None else args.luce_r,
        theta=luce_defaults.theta if args.luce_theta is None else args.luce_theta,
        sigma=luce_defaults.sigma if args.luce_sigma is None else args.luce_sigma,
    )
    return EstimatorParameters(
        gain=defaults.gain if args.gain is None else args.gain,
        tolerance=defaults.tolerance if args.tolerance is None else args.tolerance,
        max_steps=defaults.max_steps if args.max_steps is None else args.max_steps,
        luce=luce,
        variant=args.variant,
        task_wrench=tuple(number_list(args.bias, "--bias")) if args.bias else (),
    )
