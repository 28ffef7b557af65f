"""Argument helpers shared by the subcommands.

Every option that takes numbers takes them as written, negative ones included
(:class:`~drake_grasp.cli.OneLineArgumentParser`); every option that takes a list
(:func:`add_list_argument`) takes its items separated by commas, spaces or both
(``--objects square,circle`` and ``--objects square circle``) and refuses an
empty item (``0.1,,2``). Bad values are refused while the options are parsed,
in one line that names the option.
"""

from __future__ import annotations

import argparse
import math
import re
from pathlib import Path

#: What separates the items of a list option: commas, white space or both.
_ITEM_SEPARATOR = re.compile(r"\s*,\s*|\s+")


def list_items(text) -> list[str]:
    """The items of ``"a,b c"`` (commas and/or white space between them; ``ValueError``
    naming an empty item, as in ``"a,,b"`` or ``"a,"``)."""
    text = str(text).strip()
    if not text:
        raise ValueError("is empty")
    items = _ITEM_SEPARATOR.split(text)
    if "" in items:
        raise ValueError(f"{text!r} has an empty item")
    return items


def _finite(value: float, text, what: str) -> float:
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"{text!r} is not a finite {what}")
    return value


def finite_float(text) -> float:
    """A finite number (argparse type)."""
    try:
        value = float(text)
    except (TypeError, ValueError):
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    return _finite(value, text, "number")


#: The largest ``--gain`` (K_WC of Eq 37; the paper's is 0.1): a larger one throws the contacts
#: around the object by thousands of turns a step, where their angles lose the precision of a step.
GAIN_LIMIT = 1e6


def gain(text) -> float:
    """A finite ``--gain`` of at most :data:`GAIN_LIMIT` (argparse type; its sign is checked by
    :class:`~drake_grasp.estimator.loop.EstimatorParameters`)."""
    value = finite_float(text)
    if value > GAIN_LIMIT:
        raise argparse.ArgumentTypeError(f"must be at most {GAIN_LIMIT:g} (larger steps lose the contact "
                                         f"angles' precision), got {value:g}")
    return value


def angle(text) -> float:
    """A finite angle, rad: a number or a multiple of pi such as ``-pi/4``, ``3pi/8``,
    ``2*pi`` (argparse type)."""
    cleaned = str(text).strip().lower().replace("π", "pi")
    try:
        if "pi" in cleaned:
            factor, _, divisor = cleaned.replace("*", "").partition("/")
            factor = factor.replace("pi", "", 1)
            value = (-1.0 if factor == "-" else float(factor or 1.0)) * math.pi
            value = value / float(divisor) if divisor else value
        else:
            value = float(cleaned)
    except (ValueError, ZeroDivisionError):
        raise argparse.ArgumentTypeError(f"{text!r} is not an angle (a number or e.g. -pi/4)") from None
    return _finite(value, text, "angle")


def half_turn_angle(text) -> float:
    """An angle (:func:`angle`) reduced to [-pi, pi] (exactly: ``math.remainder``; an angle
    already there is kept as it is) (argparse type)."""
    value = angle(text)
    return value if -math.pi <= value <= math.pi else math.remainder(value, 2.0 * math.pi)


def number_list(values, name: str) -> list[float]:
    """Finite numbers from ``values``: the list a list option holds, or text ``"a,b,c"``
    (:func:`list_items`); ``ValueError`` naming ``name`` otherwise."""
    if isinstance(values, (list, tuple)):
        items = list(values)
        if not items:
            raise ValueError(f"{name} is empty")
    else:
        try:
            items = list_items(values)
        except ValueError as error:
            raise ValueError(f"{name}: {error}") from None
    out = []
    for item in items:
        try:
            out.append(finite_float(item))
        except argparse.ArgumentTypeError as error:
            raise ValueError(f"{name}: {error}") from None
    return out


def _integer(text) -> int:
    try:
        return int(str(text).strip())
    except ValueError:
        raise argparse.ArgumentTypeError(f"invalid int value: {text!r}") from None


def positive_int(text: str) -> int:
    """An integer of at least 1 (argparse type)."""
    value = _integer(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be at least 1, got {value}")
    return value


def non_negative_int(text: str) -> int:
    """An integer of at least 0, e.g. a seed (argparse type)."""
    value = _integer(text)
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be a non-negative integer, got {value}")
    return value


def add_regrasp_argument(parser, applies_to: str) -> None:
    """``--regrasp K``: the most relocations of the regrasp supervisor (:mod:`drake_grasp.model.regrasp`)."""
    from drake_grasp.model.composition import DEFAULT_RELOCATIONS

    parser.add_argument("--regrasp", type=non_negative_int, default=None, metavar="K",
                        help=f"at most K relocations of one or two contacts by the regrasp supervisor, {applies_to} "
                             f"(the regrasp variant's default: {DEFAULT_RELOCATIONS})")


def non_empty(text: str) -> str:
    """Text that is not empty or blank, e.g. a name (argparse type)."""
    if not str(text).strip():
        raise argparse.ArgumentTypeError("is empty")
    return str(text)


def path_argument(text: str) -> Path:
    """A file or folder path that is not empty (argparse type: ``''`` is not the current
    folder)."""
    return Path(non_empty(text))


class ItemChoices(tuple):
    """The choices of a list option: a word is among them when each of its items
    (:func:`list_items`) is one."""

    def __contains__(self, word):
        try:
            items = list_items(word)
        except ValueError:
            return True  # the list action names the problem
        return all(tuple.__contains__(self, item) for item in items)


class ListAction(argparse.Action):
    """A list option (``nargs="+"``): every word holds one item or several separated by commas
    and/or spaces; each item is converted by ``item`` (an argparse type); the option holds
    the list of all items (the last occurrence of the option wins)."""

    def __init__(self, option_strings, dest, item=str, **kwargs):
        kwargs.setdefault("nargs", "+")
        if kwargs.get("choices") is not None:
            kwargs["choices"] = ItemChoices(kwargs["choices"])
        self.item = item
        super().__init__(option_strings, dest, **kwargs)

    def __call__(self, parser, namespace, values, option_string=None):
        words = values if isinstance(values, list) else [values]
        items = []
        for word in words:
            try:
                parts = list_items(word)
            except ValueError as error:
                raise argparse.ArgumentError(self, str(error)) from None
            for part in parts:
                try:
                    items.append(self.item(part))
                except (argparse.ArgumentTypeError, ValueError, TypeError) as error:
                    raise argparse.ArgumentError(self, str(error)) from None
        setattr(namespace, self.dest, items)


class VerticesAction(argparse.Action):
    """``--vertices``: the vertices ``x,y`` (or ``x,y,z``) separated by spaces or ``;``, in
    one word or several; the option holds them as one text (:func:`resolve_object`)."""

    def __init__(self, option_strings, dest, **kwargs):
        kwargs.setdefault("nargs", "+")
        super().__init__(option_strings, dest, **kwargs)

    def __call__(self, parser, namespace, values, option_string=None):
        text = " ".join(str(word) for word in values).strip()
        if not text.replace(";", " ").strip():
            raise argparse.ArgumentError(self, "is empty")
        setattr(namespace, self.dest, text)


def writable_folder(path, option: str) -> Path:
    """The output folder ``path`` of ``option``, checked before a run without creating anything:
    a writable folder, or one that can be created (tried by creating a temporary file,
    :func:`~drake_grasp.base.io.writable_location`); ``OSError`` naming the option otherwise, e.g.
    ``--out '/sys/kernel': not writable (Permission denied)``."""
    from drake_grasp.base.io import writable_location

    return writable_location(path, option)


def writable_file(path, option: str) -> Path:
    """The output file ``path`` of ``option``, checked before a run: not a folder, in a folder
    that is writable or can be created (:func:`writable_folder`; ``ValueError``/``OSError``
    naming the option otherwise)."""
    import os

    from drake_grasp.base.io import name_limit

    path = Path(path)
    try:
        is_dir, exists = path.is_dir(), path.exists()
    except OSError as error:  # a name too long
        raise ValueError(f"{option} {str(path)!r}: {error.strerror or error}") from None
    if is_dir:
        raise ValueError(f"{option} {str(path)!r} is a folder, not a file")
    writable_folder(path.parent, option)
    if exists and not path.is_file():  # a device or a pipe: the atomic write would replace it by a file
        raise ValueError(f"{option} {str(path)!r} is not a regular file")
    # The file is written as a temporary file .NAME.XXXXXXXX.tmp beside it, then renamed.
    longest = name_limit(path.parent) if path.parent.is_dir() else 255
    if len(os.fsencode(path.name)) + len("..XXXXXXXX.tmp") > longest:
        raise ValueError(f"{option} {str(path)!r}: a file name longer than {longest - 14} bytes")
    return path


def add_meshcat_arguments(parser) -> None:
    """``--meshcat``, ``--meshcat-host`` and ``--meshcat-wait``: a live Meshcat (:func:`meshcat_for`,
    :func:`serve_meshcat`)."""
    parser.add_argument("--meshcat", action="store_true",
                        help="show the run live in Meshcat: a server on localhost (127.0.0.1) only, its URL printed "
                             "once; it keeps serving after the run until Ctrl-C (or --meshcat-wait)")
    parser.add_argument("--meshcat-host", type=meshcat_host, default=None, metavar="HOST",
                        help="--meshcat: the interface to listen on instead of localhost: an IP address of this "
                             "machine, or '*' for every interface (anyone who reaches it sees the run)")
    parser.add_argument("--meshcat-wait", type=non_negative_float, default=None, metavar="S",
                        help="--meshcat: keep serving S seconds after the run, then exit (default: until Ctrl-C)")


def meshcat_host(text) -> str:
    """A ``--meshcat-host``: ``localhost``, ``*`` (every interface) or an IP address (argparse
    type; a host name is not looked up: Meshcat waits without end on one that does not resolve)."""
    import ipaddress

    host = str(text).strip()
    if host not in ("localhost", "*"):
        try:
            ipaddress.ip_address(host)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not an IP address of this machine, 'localhost' or '*'") \
                from None
    return host


def non_negative_float(text) -> float:
    """A finite number of at least 0 (argparse type)."""
    value = finite_float(text)
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be at least 0, got {value:g}")
    return value


def meshcat_for(args):
    """The Meshcat a run draws in: with ``--meshcat`` a live one on localhost (or
    ``--meshcat-host``), its URL printed once (on stdout; on stderr with ``--json``, whose
    stdout is one JSON document), with ``--html`` alone a recorder that says nothing and
    listens on localhost only, on an ephemeral port (Drake's Meshcat always serves; the
    recording is made from it, :func:`~drake_grasp.hand.plant.recording_meshcat`), None
    without either. ``ValueError`` naming ``--meshcat-host``/``--meshcat-wait`` given without
    ``--meshcat``, or a host Meshcat cannot listen on."""
    live = getattr(args, "meshcat", False)
    for option, value in (("--meshcat-host", getattr(args, "meshcat_host", None)),
                          ("--meshcat-wait", getattr(args, "meshcat_wait", None))):
        if value is not None and not live:
            raise ValueError(f"{option} is for --meshcat")
    if not live and getattr(args, "html", None) is None:
        return None
    if live:
        import logging
        import sys

        from pydrake.geometry import Meshcat, MeshcatParams

        host = getattr(args, "meshcat_host", None) or "localhost"
        logger = logging.getLogger("drake")
        level = logger.level
        logger.setLevel(logging.WARNING)  # the URL is printed below, once
        try:
            meshcat = Meshcat(MeshcatParams(host=host))
        except RuntimeError as error:
            raise ValueError(f"--meshcat-host {host!r}: Meshcat cannot listen there "
                             f"({str(error).strip().splitlines()[0] if str(error).strip() else 'refused'})") from None
        finally:
            logger.setLevel(level)
        print(f"Meshcat: {meshcat.web_url()}", file=sys.stderr if getattr(args, "json", False) else sys.stdout,
              flush=True)
        return meshcat
    from drake_grasp.hand.plant import recording_meshcat

    return recording_meshcat()


def serve_meshcat(meshcat, args) -> None:
    """After a run with ``--meshcat``: keep ``meshcat`` serving until Ctrl-C (SIGINT), or for
    ``--meshcat-wait`` seconds, so that the run can be looked at; an interrupt here ends the
    command normally (exit status 0)."""
    if meshcat is None or not getattr(args, "meshcat", False):
        return
    import sys
    import time

    wait = getattr(args, "meshcat_wait", None)
    until = "Ctrl-C" if wait is None else f"{wait:g} s or Ctrl-C"
    print(f"Meshcat: serving until {until}", file=sys.stderr if getattr(args, "json", False) else sys.stdout,
          flush=True)
    deadline = math.inf if wait is None else time.monotonic() + wait
    try:
        while time.monotonic() < deadline:
            time.sleep(min(deadline - time.monotonic(), 3600.0))  # time.sleep refuses a huge wait
    except (KeyboardInterrupt, ValueError):  # ValueError: the deadline passed between the two readings
        pass


def print_json(data, **kwargs) -> None:
    """Print ``data`` as one strict JSON document (:func:`~drake_grasp.base.io.json_text`)."""
    from drake_grasp.base.io import json_text

    print(json_text(data, **kwargs))


def add_list_argument(parser, *flags, item=str, **kwargs):
    """Add a list option (:class:`ListAction`) whose items ``item`` converts."""
    return parser.add_argument(*flags, action=ListAction, item=item, **kwargs)


def add_object_arguments(parser) -> None:
    group = parser.add_mutually_exclusive_group()
    group.add_argument("--object", type=non_empty, default=None, metavar="NAME",
                       help="catalog object (see 'drake-grasp objects'); default: square")
    group.add_argument("--vertices", action=VerticesAction, default=None, metavar='"x,y x,y ..."',
                       help="a convex polygon given by its vertices (metres, any orientation), "
                            "or a convex polyhedron given by x,y,z triples")
    group.add_argument("--mesh", type=non_empty, default=None, metavar="FILE",
                       help="a solid from a mesh file (OBJ or STL): its convex hull (see docs/meshes.md)")
    add_mesh_options(parser)


def add_mesh_options(parser, several: bool = False) -> None:
    """``--scale``, ``--density`` and ``--mesh-name``: how the ``--mesh`` files are read."""
    from drake_grasp.geometry.meshes import DEFAULT_DENSITY, DENSITY_RANGE

    parser.add_argument("--scale", type=finite_float, default=None, metavar="S",
                        help="--mesh: factor from the file's units to metres (default 1)")
    parser.add_argument("--density", type=finite_float, default=None, metavar="D",
                        help=f"--mesh: density of the body, kg/m^3, in [{DENSITY_RANGE[0]:g}, {DENSITY_RANGE[1]:g}] "
                             f"(default {DEFAULT_DENSITY:g}, the printed prisms')")
    if several:
        add_list_argument(parser, "--mesh-name", item=non_empty, default=None, metavar="NAME",
                          help="--mesh: names of the meshes, in their order: letters, digits, _ - . + "
                               "(default: the file stems)")
    else:
        parser.add_argument("--mesh-name", type=non_empty, default=None, metavar="NAME",
                            help="--mesh: name of the mesh: letters, digits, _ - . + (default: the file stem)")


def mesh_names(args, files) -> list:
    """The names of the mesh ``files`` (``--mesh``): ``--mesh-name`` in their order, the file
    stems (:func:`~drake_grasp.geometry.meshes.default_mesh_name`) for the rest; checked before anything
    is read or written, the same in every command: each can name files and models
    (:func:`~drake_grasp.geometry.meshes.mesh_name`, never a path), none is a catalog solid's and no two
    are the same (ValueError naming ``--mesh-name``, or ``--mesh`` for a file's stem)."""
    from drake_grasp.geometry.catalog import canonical_name, get_solid
    from drake_grasp.geometry.meshes import default_mesh_name, mesh_name

    given = getattr(args, "mesh_name", None)
    given = [] if given is None else [given] if isinstance(given, str) else list(given)
    if len(given) > len(files):
        raise ValueError(f"--mesh-name gives {len(given)} names for {len(files)} meshes")
    names, seen = [], {}
    for index, path in enumerate(files):
        if index < len(given):
            try:
                name = mesh_name(given[index])
            except ValueError as error:
                raise ValueError(f"--mesh-name {error}") from None
            named = f"--mesh-name {name!r}"
        else:
            name = default_mesh_name(path)
            named = f"--mesh {path}: its name {name!r} (the file's stem)"
        try:
            get_solid(name)
        except ValueError:
            pass
        else:
            raise ValueError(f"{named} is a catalog solid's: give the mesh another name (--mesh-name)")
        key = canonical_name(name)
        if key in seen:
            raise ValueError(f"{named} is also the name of --mesh {seen[key]}: give them names (--mesh-name)")
        seen[key] = path
        names.append(name)
    return names


def mesh_objects(args, files) -> list:
    """The solids of the mesh ``files`` (:func:`drake_grasp.geometry.meshes.load_mesh_object`) with
    ``--scale``, ``--density`` and ``--mesh-name`` (:func:`mesh_names`); ValueError naming the
    option and the problem."""
    from drake_grasp.geometry.convex_object import positive_size
    from drake_grasp.geometry.meshes import DEFAULT_DENSITY, check_density, load_mesh_object

    if not files:
        for option in ("scale", "density", "mesh_name"):
            if getattr(args, option, None) is not None:
                raise ValueError(f"--{option.replace('_', '-')} is for --mesh")
        return []
    # The numbers first: a --density no body has is named as such whatever the file is called.
    scale = 1.0 if args.scale is None else positive_size("--scale", args.scale)
    density = DEFAULT_DENSITY if args.density is None else check_density(args.density, "--density")
    names = mesh_names(args, files)
    objects = []
    for path, name in zip(files, names):
        try:
            objects.append(load_mesh_object(path, scale=scale, density=density, name=name))
        except ValueError as error:
            raise ValueError(f"--mesh {error}") from None
    return objects


def resolve_object(args):
    """The object named by ``--object`` / ``--vertices`` / ``--mesh`` (ValueError on bad input)."""
    from drake_grasp.geometry.catalog import get_object
    from drake_grasp.geometry.polygons import ConvexPolygon, parse_vertices

    meshes = mesh_objects(args, [args.mesh] if getattr(args, "mesh", None) is not None else [])
    if meshes:
        return meshes[0]
    if args.vertices is not None:
        # The first vertex says which: x,y,z triples (a polyhedron) or x,y pairs (a polygon); a
        # vertex of the other kind is the one named.
        tokens = str(args.vertices).replace(";", " ").split()
        try:
            if tokens and tokens[0].count(",") == 2:
                from drake_grasp.geometry.solids import ConvexPolyhedron, parse_vertices_3d

                return ConvexPolyhedron(parse_vertices_3d(args.vertices), name="custom",
                                        display_name="Custom polyhedron")
            return ConvexPolygon(parse_vertices(args.vertices), name="custom", display_name="Custom polygon")
        except ValueError as error:
            raise ValueError(f"--vertices: {error}") from None
    return get_object("square" if args.object is None else args.object)


def split_object_names(names):
    """``(planar, solids)`` canonical names among ``names`` (a list option's items, or words that
    hold several names separated by commas; ``solids`` stands for the whole solids catalog);
    None -> ([], []). ``ValueError`` naming an unknown object."""
    from drake_grasp.geometry.catalog import get_object, solid_names

    catalog = solid_names()
    planar, solids = [], []
    for item in names or ():
        for name in list_items(item):
            if name.lower() == "solids":
                solids.extend(n for n in catalog if n not in solids)
                continue
            canonical = get_object(name).name  # ValueError naming an unknown object
            (solids if canonical in catalog else planar).append(canonical)
    return planar, solids


def add_stopping_arguments(parser) -> None:
    """``--gain``, ``--tolerance``, ``--max-steps``; not given: the estimator's defaults
    (:func:`estimator_parameters`)."""
    from drake_grasp.model.estimation_types import EstimatorParameters

    defaults = EstimatorParameters()
    parser.add_argument("--gain", type=gain, default=None,
                        help=f"K_WC of Eq 37, at most {GAIN_LIMIT:g} (default {defaults.gain:g})")
    parser.add_argument("--tolerance", type=finite_float, default=None,
                        help=f"convergence: max |delta psi| (theta; on a solid theta and phi) below this, rad "
                             f"(default {defaults.tolerance:g})")
    parser.add_argument("--max-steps", type=positive_int, default=None,
                        help=f"step cap (default {defaults.max_steps})")


def add_luce_arguments(parser) -> None:
    """``--luce-r``, ``--luce-theta``, ``--luce-sigma``: the switching surface (App D);
    not given: the published values (:func:`estimator_parameters`)."""
    from drake_grasp.model.composition import LuceParameters

    defaults = LuceParameters()
    parser.add_argument("--luce-r", type=finite_float, default=None,
                        help=f"switching line distance r ({defaults.r:g})")
    parser.add_argument("--luce-theta", type=half_turn_angle, default=None,
                        help=f"switching line orientation theta, rad or a multiple of pi, reduced to "
                             f"[-pi, pi] ({defaults.theta:g})")
    parser.add_argument("--luce-sigma", type=finite_float, default=None,
                        help=f"switching steepness sigma ({defaults.sigma:g})")


def variant_choices() -> tuple:
    """The names of the compositions (:data:`~drake_grasp.model.behaviours.COMPOSITIONS`): the
    choices of ``--variant``."""
    from drake_grasp.model.composition import COMPOSITIONS

    return tuple(COMPOSITIONS)


def add_estimator_arguments(parser) -> None:
    add_stopping_arguments(parser)
    add_list_argument(parser, "--bias", item=finite_float, default=None, metavar="tfx,tfy,tmz",
                        help="task wrench bias t of Eq 10 (normalized, in [-1, 1]); "
                             "solids: tfx,tfy,tfz,tmx,tmy,tmz")
    add_luce_arguments(parser)
    parser.add_argument("--variant", choices=variant_choices(), default="published",
                        help="composition: the paper's Luce rule (published), the exact-slope rule "
                             "that hands curved-surface slopes back to force closure (improved), "
                             "Luce weighted by gradient magnitudes (gradient_weighted), the improved rule "
                             "of regulators normalized by their curvature (normalized), or that under the "
                             "regrasp supervisor (regrasp)")


def estimator_parameters(args):
    """EstimatorParameters from the parsed options (ValueError on bad values), built once and
    handed on whole: ``--gain``, ``--tolerance``, ``--max-steps``, ``--luce-r``,
    ``--luce-theta``, ``--luce-sigma``, ``--bias`` and one ``--variant``, those the command has
    and is given; the estimator's defaults for the others (``experiment`` runs a list of
    variants, which its settings hold beside these parameters)."""
    from drake_grasp.model.composition import LuceParameters
    from drake_grasp.model.estimation_types import EstimatorParameters

    given = lambda name: getattr(args, name, None) is not None
    values = {name: getattr(args, name) for name in ("gain", "tolerance", "max_steps") if given(name)}
    luce = {name: getattr(args, f"luce_{name}") for name in ("r", "theta", "sigma") if given(f"luce_{name}")}
    if luce:
        try:
            values["luce"] = LuceParameters(**luce)
        except ValueError as error:
            raise ValueError(f"{'/'.join(f'--luce-{name}' for name in luce)}: {error}") from None
    if isinstance(getattr(args, "variant", None), str):
        values["variant"] = args.variant
    if getattr(args, "bias", None):
        values["task_wrench"] = tuple(number_list(args.bias, "--bias"))
    if getattr(args, "regrasp", None) is not None:
        values["regrasp"] = args.regrasp
    try:
        return EstimatorParameters(**values)
    except ValueError as error:
        options = {"gain": "--gain", "tolerance": "--tolerance", "max_steps": "--max-steps", "task wrench": "--bias",
                   "regrasp": "--regrasp"}
        named = [option for setting, option in options.items() if str(error).startswith(setting)]
        raise ValueError(f"{named[0]}: {error}" if named else str(error)) from None


def add_run_arguments(parser, trials_default: int) -> None:
    """Options shared by ``experiment`` and ``sweep``: objects, contacts, trials, seed, estimator."""
    add_list_argument(parser, "--objects", default=None, metavar="NAME",
                      help="catalog objects, or solids, separated by spaces or commas (default: the ten of Fig 8)")
    add_list_argument(parser, "--contacts", item=positive_int, default=[2, 3, 4], metavar="N",
                      help="numbers of contacts, separated by spaces or commas (default: 2 3 4)")
    parser.add_argument("--trials", type=positive_int, default=trials_default,
                        help=f"trials per object and number of contacts (default {trials_default})")
    parser.add_argument("--seed", type=non_negative_int, default=0, help="seed of the random initial configurations")
    add_stopping_arguments(parser)
    add_execution_arguments(parser)
    parser.add_argument("--out", type=non_empty, default=None, metavar="DIR", help="output folder")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    parser.add_argument("--json", action="store_true", help="print one JSON object")


def add_execution_arguments(parser) -> None:
    """``--jobs`` and ``--scheduler``: where the batch work runs (:func:`open_execution`)."""
    from drake_grasp.experiments.execution import JOBS_PER_CORE

    parser.add_argument("--jobs", type=positive_int, default=None,
                        help=f"worker processes (default: the cores available, at most 2; at most {JOBS_PER_CORE} "
                             "per core, and never more than the tasks); with --scheduler local, the workers of the "
                             "local Dask cluster")
    parser.add_argument("--scheduler", default=None, metavar="ADDRESS",
                        help="run the tasks on a Dask cluster: the scheduler's address (tcp://host:8786), "
                             "or 'local' for a Dask cluster on this machine (needs the cluster extra)")


def open_execution(args):
    """The :class:`~drake_grasp.experiments.execution.Execution` of ``--jobs`` and
    ``--scheduler`` (not yet entered; ValueError on bad values; its errors of reaching the
    scheduler name ``--scheduler``)."""
    from drake_grasp.experiments.execution import Execution

    scheduler = getattr(args, "scheduler", None)
    if scheduler is not None and not scheduler.strip():
        raise ValueError("--scheduler is empty: give 'local' or an address such as tcp://host:8786")
    return Execution(worker_processes(args), scheduler, option="--scheduler")


def worker_processes(args) -> int:
    """``--jobs``, or the default number of worker processes (ValueError below 1 or above
    :func:`~drake_grasp.experiments.execution.job_limit`)."""
    from drake_grasp.experiments.batch import default_jobs
    from drake_grasp.experiments.execution import job_limit, job_limit_reason

    if args.jobs is None:
        return min(default_jobs(), job_limit())
    if args.jobs < 1:
        raise ValueError(f"--jobs must be at least 1, got {args.jobs}")
    if args.jobs > job_limit():
        raise ValueError(f"--jobs must be at most {job_limit()} on this machine ({job_limit_reason()}), "
                         f"got {args.jobs}")
    return args.jobs
