"""``drake-grasp estimate``: run the grasp-estimator Diagram once."""

from __future__ import annotations

import json
import math

from drake_grasp.commands.common import (
    add_estimator_arguments,
    add_list_argument,
    add_object_arguments,
    add_regrasp_argument,
    angle,
    estimator_parameters,
    non_empty,
    non_negative_int,
    number_list,
    positive_int,
    print_json,
    resolve_object,
    writable_folder,
)


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "estimate",
        help="estimate a grasp on one object (runs the estimator Diagram)",
        description="Run the grasp estimator (force closure + moment closure composed by Luce's "
                    "rule) as a Drake Diagram from an initial contact configuration to convergence.",
    )
    add_object_arguments(parser)
    parser.add_argument("--contacts", type=positive_int, default=None,
                        help="number of contacts (default 2, or the count of --theta0)")
    add_list_argument(parser, "--theta0", item=angle, default=None, metavar="a,b,...",
                      help="initial contact angles, rad or multiples of pi, reduced to [0, 2 pi) "
                           "(default: uniformly random from --seed)")
    add_list_argument(parser, "--phi0", item=angle, default=None, metavar="a,b,...",
                      help="solids: initial elevations, rad, one per --theta0 angle (default 0); "
                           "a direction past a pole is named with phi in [-pi/2, pi/2]")
    parser.add_argument("--seed", type=non_negative_int, default=0, help="seed of the random initial angles")
    add_estimator_arguments(parser)
    add_regrasp_argument(parser, "over the chosen --variant")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument("--out", type=non_empty, default=None, metavar="DIR",
                        help="write a figure of the run and its result, estimate_OBJECT_N.png and "
                             "estimate_OBJECT_N.json, into DIR (a run that would replace another's "
                             "files gets the next free name, estimate_OBJECT_N-2.json, ...)")
    parser.set_defaults(handler=run)


def _initial_angles(args, obj):
    """The initial coordinates from ``--theta0``/``--phi0`` (reduced to one turn,
    :func:`~drake_grasp.model.estimation_types.one_turn_configuration`) or random from ``--seed``."""
    import numpy as np

    from drake_grasp.model.estimation_types import one_turn_configuration, random_contact_configuration

    if args.phi0 is not None:
        if "phi" not in obj.coordinate_names:
            raise ValueError(f"--phi0 is for solids; {obj.name} is planar (its contacts have theta only)")
        if args.theta0 is None:
            raise ValueError("--phi0 needs --theta0 (one azimuth per elevation)")
    if args.theta0 is not None:
        theta0 = number_list(args.theta0, "--theta0")
        if args.contacts is not None and args.contacts != len(theta0):
            raise ValueError(f"--contacts is {args.contacts} but --theta0 gives {len(theta0)} angles")
        given = {"theta": np.asarray(theta0)}
        if "phi" in obj.coordinate_names:
            phi0 = [0.0] * len(theta0) if args.phi0 is None else number_list(args.phi0, "--phi0")
            if len(phi0) != len(theta0):
                raise ValueError(f"--theta0 gives {len(theta0)} angles but --phi0 gives {len(phi0)}")
            given["phi"] = np.asarray(phi0)
        psi = np.stack([given[name] for name in obj.coordinate_names], axis=-1)
        return obj.coordinates(one_turn_configuration(psi))
    contacts = args.contacts or 2
    psi = random_contact_configuration(obj, contacts, np.random.default_rng(args.seed))
    return obj.coordinates(psi)


def _estimate_figure(obj):
    """The figure of a run on ``obj``: the outline and paths in its plane (a planar object,
    ``plane_normal``), or the solid with its contacts."""
    from drake_grasp.estimator.estimate_figures import estimate_figure, spatial_estimate_figure

    return spatial_estimate_figure if obj.plane_normal is None else estimate_figure


def _stopping_measure(obj, parameters) -> str:
    """What the stopping rule compares with the tolerance (the published words in the plane),
    in the names of the contact coordinates."""
    names = obj.coordinate_names
    if "phi" in names and parameters.composition().step_measure == "sphere":
        return "largest step of a contact on the sphere"
    return f"max |delta {names[0]}|" if names == ("theta",) else f"max |delta psi| over ({', '.join(names)})"


def summary(obj, result, parameters) -> str:
    import numpy as np

    degrees = lambda a: ", ".join(f"{math.degrees(x):6.1f}" for x in np.ravel(a))
    record = result.record()
    lines = [
        f"Grasp estimate on {obj.display_name} with {record['contacts']} contacts "
        f"({parameters.variant} composition, K_WC = {parameters.gain:g}, "
        f"Luce r = {parameters.luce.r:g}, theta = {parameters.luce.theta:g}, sigma = {parameters.luce.sigma:g})",
        f"  initial theta (deg): {degrees(record['theta_initial'])}",
        f"  final theta (deg):   {degrees(record['theta_final'])}   faces {record['faces']}",
    ]
    if "phi_final" in record:
        lines += [f"  initial phi (deg):   {degrees(record['phi_initial'])}",
                  f"  final phi (deg):     {degrees(record['phi_final'])}"]
    lines += [
        f"  steps: {record['steps']} ({'converged' if record['converged'] else 'NOT converged'}: "
        f"{_stopping_measure(obj, parameters)} < {parameters.tolerance:g} rad, cap {parameters.max_steps})",
        f"  exact epsilon_S = {record['epsilon']:.3e}   epsilon_FC = {record['epsilon_fc']:.3e}   "
        f"epsilon_MC = {record['epsilon_mc']:.3e}   A_FC = {record['activation_fc']:.3f}",
    ]
    if "relocations" in record:
        lines.append(f"  relocations: {record['relocations']} of at most {parameters.relocation_budget} "
                     f"({record['moved_contacts']} contacts moved: {record['slides']} slid, "
                     f"{record['lifts']} lifted and placed; {record['candidates']} candidates scored)")
    return "\n".join(lines)


def run(args) -> int:
    obj = resolve_object(args)
    parameters = estimator_parameters(args)
    parameters.task_wrench_for(obj)
    theta0 = _initial_angles(args, obj)
    out_dir = None if args.out is None else writable_folder(args.out, "--out")  # created once the run is done

    from drake_grasp.systems.diagrams import simulate_estimator

    result = simulate_estimator(obj, theta0, parameters)
    record = result.record()
    record["composition"] = parameters.composition().to_dict()
    record["gain"] = parameters.gain
    record["tolerance"] = parameters.tolerance
    if parameters.relocation_budget:
        record["relocation_budget"] = parameters.relocation_budget
    if obj.name == "custom":
        record["vertices"] = obj.vertices.tolist()
    if args.mesh is not None:
        record["mesh"] = obj.source_record() | {"hull": obj.hull_record()}
    check_finite(record)
    check_precision(result, parameters)
    result_path = None
    if out_dir is not None:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        from drake_grasp.base.io import atomic_save_figure, atomic_write_json, ensure_directory, reserve_file

        result_path = reserve_file(ensure_directory(out_dir), f"estimate_{obj.name}_{record['contacts']}", ".json", ".png")
        try:
            figure = _estimate_figure(obj)(obj, result)
            figure_path = result_path.with_suffix(".png")
            atomic_save_figure(figure, figure_path, dpi=110)
            plt.close(figure)
            record["figure"] = str(figure_path)
            atomic_write_json(result_path, record)
        except BaseException:
            result_path.unlink(missing_ok=True)
            raise
    if args.json:
        print_json(record)
    else:
        print(summary(obj, result, parameters))
        note = obj.hull_note() if args.mesh is not None else None
        if note is not None:
            print(f"  note: {note}")
        if out_dir is not None:
            print(f"  figure: {record['figure']}\n  result: {result_path}")
    return 0


#: rad: a run whose integrated angles are known to no better than this (their float spacing) is
#: refused: its contacts are lost on the object (|theta| above about 4e9 rad).
ANGLE_PRECISION = 1e-6


def check_precision(result, parameters) -> None:
    """``ValueError`` when the run's integrated angles grew so large (a huge ``--gain``) that
    their float spacing exceeds :data:`ANGLE_PRECISION`: where the contacts are is lost."""
    import numpy as np

    largest = float(np.max(np.abs(result.psi_final)))
    if np.spacing(largest) > ANGLE_PRECISION:
        raise ValueError(f"--gain {parameters.gain:g}: the contact angles grew to {largest:.3g} rad, where they "
                         f"are known to {np.spacing(largest):.1g} rad only; use a smaller --gain")


def check_finite(record: dict) -> None:
    """``ValueError`` when a value of the run's ``record`` is not finite (the settings drove the
    estimator out of the floats; their validation should have refused them)."""
    from drake_grasp.base.io import first_non_finite

    where = first_non_finite(record)
    if where is not None:
        raise ValueError(f"the run left the finite numbers ({where} is not finite); "
                         "try a smaller --gain or --luce-sigma")
