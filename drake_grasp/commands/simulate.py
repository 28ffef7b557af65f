"""``drake-grasp simulate``: the grasp estimator in the loop with the hand,
the arm and the object in a MultibodyPlant (Fig 14-15), and whether the grasp
holds (gravity, Coulomb friction, perturbation wrenches). Planar objects are
grasped as prisms on their mid-plane (contacts ``theta``), solids and solids
from meshes in space (contacts ``(theta, phi)``)."""

from __future__ import annotations

from drake_grasp.commands.common import (
    add_meshcat_arguments,
    add_mesh_options,
    mesh_objects,
    meshcat_for,
    non_empty,
    non_negative_int,
    path_argument,
    serve_meshcat,
    writable_file,
    writable_folder,
)
from drake_grasp.commands.report import print_report, write_recording


def register(subparsers):
    parser = subparsers.add_parser(
        "simulate",
        help="grasp in the loop: estimator + manipulability reflex driving the hand/arm (Fig 14-15)",
        description=(
            "Run force closure, moment closure and their composition for the contacts of the engaged "
            "fingers, concurrently with the manipulability reflex, driving the hand/arm in a MultibodyPlant; "
            "then squeeze, take the table away and check that the object stays in the hand."
        ),
    )
    grasped = parser.add_mutually_exclusive_group(required=True)
    grasped.add_argument("--object", type=non_empty, default=None, metavar="NAME",
                         help="catalog object or solid (see `drake-grasp objects` and `drake-grasp objects --solids`)")
    grasped.add_argument("--mesh", type=non_empty, default=None, metavar="FILE",
                         help="a solid from a mesh file (OBJ or STL): its convex hull (see docs/meshes.md)")
    add_mesh_options(parser)
    parser.add_argument("--fingers", type=int, choices=(2, 3, 4), required=True, help="engaged digits")
    parser.add_argument("--seed", type=non_negative_int, default=None,
                        help="perturb the initial contact coordinates by N(0, 0.2 rad) with this seed "
                             "(default: the nominal initial contacts)")
    parser.add_argument("--squeeze", choices=("normal", "internal"), default="normal",
                        help="squeeze along the contact normals (default) or along the grasp's internal "
                             "force (towards the contacts' centroid)")
    parser.add_argument("--regrasp", type=non_negative_int, default=None, metavar="K",
                        help="at most K relocations by the regrasp supervisor: once the estimator has converged, "
                             "move one or two contacts where the facet model says the grasp improves (each finger "
                             "lifts and places, or slides, its contact) and estimate again (default: none)")
    parser.add_argument("--no-hold", action="store_true", help="skip the hold and perturbation test")
    parser.add_argument("--out", type=path_argument, default=None,
                        help="directory for Fig 15 and the JSON result, fig15_OBJECT_N.png and simulate_OBJECT_N.json "
                             "(a run that would replace another's files gets the next free name, "
                             "simulate_OBJECT_N-2.json, ...)")
    parser.add_argument("--html", type=path_argument, default=None,
                        help="write a self-contained Meshcat recording (framed on the hand and the object, with "
                             "the contact forces)")
    add_meshcat_arguments(parser)
    parser.add_argument("--json", action="store_true", help="print the results as one JSON object")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    parser.set_defaults(handler=run)


def _progress(args):
    """A tqdm bar over the grasp-formation budget on stderr (terminal only,
    off with --quiet) and the callable run_grasp reports simulated time to."""
    from drake_grasp.experiments.progress import progress_bar
    from drake_grasp.hand.grasp_parameters import GraspParameters

    bar = progress_bar(GraspParameters().max_estimation_time, "grasp formation [simulated s]", args.quiet)
    done = [0.0]

    def report(t):
        bar.update(max(0.0, t - done[0]))
        done[0] = max(done[0], t)

    return bar, report


def _number(value) -> str:
    """``value`` to three digits, or "-" where the report has none (an object lost)."""
    return "-" if value is None else f"{value:.3g}"


def json_ready(value):
    """``value`` with every non-finite float replaced by None (strict JSON)."""
    import math

    if isinstance(value, dict):
        return {key: json_ready(item) for key, item in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_ready(item) for item in value]
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def check_fingertip_room(obj, path) -> None:
    """``ValueError`` naming ``--mesh`` (and ``--scale``) when the solid of the mesh file ``path`` is
    too small for the fingertips: the hand turns its targets round the edges over
    :data:`~drake_grasp.hand.contact_geometry.VERTEX_ROUNDING`, which needs every facet farther
    than that from the centroid (:func:`~drake_grasp.hand.contact_geometry.fingertip_room`)."""
    from drake_grasp.hand.contact_geometry import VERTEX_ROUNDING, fingertip_room
    from drake_grasp.geometry.meshes import mesh_size

    room = fingertip_room(obj)
    if room <= VERTEX_ROUNDING:
        raise ValueError(f"--mesh {path}: {mesh_size(obj.vertices) * 1e3:.3g} mm across, too small for the "
                         f"fingertips (a facet {room * 1e3:.3g} mm from its centre; the hand needs more than "
                         f"{VERTEX_ROUNDING * 1e3:g} mm: check --scale)")


def _summary(report: dict, args, name: str):
    """The lines of the printed summary of ``report`` (without ``--json``)."""
    yield (f"{name}, {args.fingers} fingers: {'converged' if report['converged'] else 'not converged'} "
           f"in {report['steps']} steps, eps_S = {report['epsilon']:.3g}")
    yield f"  exact eps_S (measured) {report['epsilon_measured']:.3g}"
    if "regrasp" in report:
        tally = report["regrasp"]
        yield (f"  relocations            {tally['relocations']} of at most {args.regrasp} ({tally['lifts']} lifted "
               f"and placed, {tally['slides']} slid; {tally['candidates']} face assignments scored)")
        if "declined" in tally:
            yield (f"  out of reach           {tally['refused']} better relocations refused, "
                   f"{tally['declined']} declined (none within reach)")
    yield f"  fingertip tracking     {report['fingertip_drift_mm']:.3g} mm"
    unmoved = report["m_sys_without_reflex"]
    yield (f"  M_sys                  {report['m_sys_before']:.6g} -> {report['m_sys_after']:.6g} "
           f"(same contacts, arm unmoved: {'out of reach' if unmoved is None else f'{unmoved:.6g}'})")
    yield (f"  grasp-line angles      {', '.join(f'{a:.1f}' for a in report['grasp_line_angles_deg'])} deg "
           f"(friction cone {report['friction_cone_angle_deg']:.1f} deg)")
    if "facet_residual" in report:  # a solid
        least = report["facet_residual"]
        yield (f"  facets                 {', '.join(str(f) for f in report['faces'])} (least eps_S on them "
               f"{'- (curved)' if least is None else f'{least:.3g}'})")
        soft = report["soft_finger_quality"]
        gamma = ", ".join(f"{g:.2f}" for g in report["torsion_coefficients_mm"]) or "-"
        yield (f"  Ferrari-Canny quality  {report['force_closure_quality']:.3g} point contacts, "
               f"{'-' if soft is None else f'{soft:.3g}'} soft fingers (torsion coefficients {gamma} mm)")
    if not args.no_hold:
        yield (f"  held                   {report['held']} (displacement {_number(report['displacement_mm'])} mm, "
               f"rotation {_number(report['rotation_deg'])} deg; squeeze {args.squeeze})")
        use = report["friction_use_perturbations"]
        torsion = report.get("torsion_use_perturbations")
        yield (f"  friction used          {'-' if use is None else f'{use:.2f}'} of the Coulomb cones"
               + ("" if torsion is None else f", {torsion:.2f} of the pads' torsional friction")
               + (f"; lost to {report['lost']}" if report.get("lost") else ""))
    yield f"  real-time factor       {report['real_time_factor']:.2f} (CPU {report['cpu_real_time_factor']:.2f})"


def run(args) -> int:
    import numpy as np

    from drake_grasp.base.io import atomic_write_json, ensure_directory, numbered, reserve_file
    from drake_grasp.geometry.catalog import get_object
    from drake_grasp.model.estimation_types import EstimatorParameters
    from drake_grasp.hand.contact_geometry import initial_contacts
    from drake_grasp.hand.grasp import run_grasp
    from drake_grasp.hand.grasp_diagram import initial_object_pose
    from drake_grasp.hand.grasp_parameters import GraspParameters
    from drake_grasp.hand.parameters import default_parameters

    meshes = mesh_objects(args, [args.mesh] if args.mesh is not None else [])
    obj = meshes[0] if meshes else get_object(args.object)  # a ValueError names the known objects and solids
    if meshes:
        check_fingertip_room(obj, args.mesh)
    if args.html is not None:
        writable_file(args.html, "--html")
    if args.out is not None:
        writable_folder(args.out, "--out")
    grasp = GraspParameters(squeeze_direction=args.squeeze)
    R_WO = initial_object_pose(obj, default_parameters(), grasp).rotation().matrix()
    theta0 = initial_contacts(obj, args.fingers, R_WO)
    if args.seed is not None:
        theta0 = initial_contacts(obj, args.fingers, R_WO,
                                  theta0 + np.random.default_rng(args.seed).normal(0.0, 0.2, theta0.shape))
    meshcat = meshcat_for(args)
    bar, report_time = _progress(args)
    try:
        estimator = None if args.regrasp is None else EstimatorParameters(regrasp=args.regrasp)
        result = run_grasp(obj, args.fingers, grasp=grasp, estimator=estimator, theta0=theta0, meshcat=meshcat,
                           record_html=args.html is not None, test_hold=not args.no_hold, progress=report_time)
    finally:
        bar.close()
    report = json_ready(result.to_dict())
    report["seed"] = args.seed
    if meshes:
        report["mesh"] = obj.source_record() | {"hull": obj.hull_record()}
    name = args.object if args.object is not None else obj.name
    if args.html:
        write_recording(report, args.html, result.html)
    if args.out:
        from drake_grasp.hand.hand_figures import figure_grasp, save

        stem, figure_stem = f"simulate_{name}_{args.fingers}", f"fig15_{name}_{args.fingers}"
        result_path = reserve_file(ensure_directory(args.out), stem, ".json", related=[(figure_stem, ".png")])
        try:
            path = save(figure_grasp(result), numbered(result_path, stem, ".json", figure_stem, ".png"))
            report["figures"] = [str(path)]
            atomic_write_json(result_path, report)
        except BaseException:
            result_path.unlink(missing_ok=True)
            raise
    print_report(report, args.json, _summary(report, args, name), [result_path] if args.out else [])
    serve_meshcat(meshcat, args)
    return 0
