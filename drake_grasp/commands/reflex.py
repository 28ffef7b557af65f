"""``drake-grasp reflex``: the manipulability reflex on an inclined plane
(Fig 12-13, Eq 40-42)."""

from __future__ import annotations

import math

from drake_grasp.commands.common import (
    add_meshcat_arguments,
    meshcat_for,
    path_argument,
    serve_meshcat,
    writable_file,
    writable_folder,
)
from drake_grasp.commands.report import print_report, write_recording


def register(subparsers):
    parser = subparsers.add_parser(
        "reflex",
        help="manipulability reflex: the hand meets a plane inclined at 45 deg (Fig 12-13)",
        description=(
            "The hand moves along x expecting a plane parallel to the y-z plane and meets a plane "
            "inclined at --angle degrees; all four fingertips touch it and the manipulability reflex "
            "(Eq 40-42) re-postures the arm with the fingertips held where they touch."
        ),
    )
    parser.add_argument("--angle", type=float, default=45.0, help="inclination of the plane, degrees (default 45)")
    parser.add_argument("--duration", type=float, default=60.0,
                        help="simulated seconds at most (one reflex step every 0.02 s; default 60)")
    parser.add_argument("--all-arm-joints", action="store_true",
                        help="let the reflex move the waist too (default: shoulder, elbow and wrist)")
    parser.add_argument("--ascent", choices=("newton", "gradient"), default="newton",
                        help="gain of Eq 42: curvature-normalized (newton, default) or the scalar "
                             "normalized gradient")
    parser.add_argument("--out", type=path_argument, default=None, help="directory for the figures (Fig 11, 12, 13)")
    parser.add_argument("--html", type=path_argument, default=None, help="write a self-contained Meshcat recording")
    add_meshcat_arguments(parser)
    parser.add_argument("--json", action="store_true", help="print the results as one JSON object")
    parser.set_defaults(handler=run)


def _check(args):
    if not (math.isfinite(args.angle) and 0.0 <= args.angle < 80.0):
        raise ValueError(f"--angle must lie in [0, 80) degrees, got {args.angle}")
    if not (math.isfinite(args.duration) and args.duration > 0):
        raise ValueError(f"--duration must be positive, got {args.duration}")


def _summary(report: dict, args):
    """The lines of the printed summary of ``report`` (without ``--json``)."""
    yield (f"reflex ({args.ascent}) on a plane inclined at {args.angle:g} deg: {report['steps']} steps "
           f"({'settled' if report['settled'] else 'step budget reached'})")
    yield f"  fingertip drift          {report['fingertip_drift_mm']:.3g} mm"
    yield f"  M_sys                    {report['m_sys_before']:.6g} -> {report['m_sys_after']:.6g}"
    yield (f"  palm-plane angle         {report['palm_plane_angle_before_deg']:.2f} deg -> "
           f"{report['palm_plane_angle_after_deg']:.2f} deg (signed in the palm's x-z plane "
           f"{report['palm_plane_pitch_before_deg']:+.2f} -> {report['palm_plane_pitch_after_deg']:+.2f} deg)")
    yield (f"  registration angle       {report['registration_angle_before_deg']:+.2f} deg -> "
           f"{report['registration_angle_after_deg']:+.2f} deg (against the hand's model plane, tilted "
           f"{report['model_plane_tilt_deg']:.1f} deg from the palm; M_sys {report['m_sys_model_plane']:.6g} there)")


def run(args) -> int:
    _check(args)
    if args.html is not None:
        writable_file(args.html, "--html")
    if args.out is not None:
        writable_folder(args.out, "--out")
    import dataclasses

    from drake_grasp.hand.scenarios import INCLINED_PLANE_REFLEX, run_inclined_plane
    from drake_grasp.hand.reflex import ReflexParameters

    meshcat = meshcat_for(args)
    reflex = dataclasses.replace(ReflexParameters() if args.all_arm_joints else INCLINED_PLANE_REFLEX,
                                 ascent=args.ascent)
    result = run_inclined_plane(math.radians(args.angle), reflex=reflex, max_duration=args.duration,
                                meshcat=meshcat, record_html=args.html is not None)
    report = result.to_dict()
    report["ascent"] = args.ascent
    if args.html:
        write_recording(report, args.html, result.html)
    if args.out:
        from drake_grasp.hand.hand_figures import (
            figure_fingertip_trajectories, figure_max_manipulability, figure_postures, save)
        from drake_grasp.hand.reflex import load_models

        models = load_models(result.hand_arm)
        written = [
            save(figure_max_manipulability({"finger": models["finger_1"], "thumb": models["thumb"]}),
                 args.out / "fig11_max_manipulability.png"),
            save(figure_fingertip_trajectories(result), args.out / "fig12_fingertip_trajectories.png"),
            save(figure_postures(result.hand_arm, [result.postures[0], result.postures[-1]], result.digits,
                                 plane=(result.plane_point, result.plane_normal)),
                 args.out / "fig13_postures.png"),
        ]
        report["figures"] = [str(path) for path in written]
    print_report(report, args.json, _summary(report, args), [args.html] if args.html else [])
    serve_meshcat(meshcat, args)
    return 0
