"""Does the manipulability reflex bring the observed plane into registration
with the model plane (Section 3.2.2, Fig 12-13)? Prints tables:

* ``scenario`` -- the inclined-plane run (``drake-grasp reflex``) over the
  plane's inclination, with the waist held and free, for each gain of Eq 42:
  steps, M_sys, the palm-plane angle (unsigned, and signed in the palm's
  x_H-z_H plane), the palm's pitch in the world, the registration angle
  against the hand's model plane and the elbow angle (0: the arm stretched,
  the end of its reach);
* ``profile`` -- the reflex's own objective along the family of postures
  that hold the fingertips: for each pitch of the plane in the palm frame,
  the largest M_sys over the arm's remaining freedom (shoulder and elbow,
  the wrist set by the pitch), with this arm and with an arm of longer reach
  (a 0.45 m forearm, started with the palm at the same pose);
* ``gradient`` -- at 0 deg (the plane the preshape expected): which way each
  fingertip's m_i rises in the palm frame, and the reflex's first step;
* ``factors`` -- one factor changed at a time: no smoothing, more smoothing,
  the longer reach, a hand whose model plane is the palm plane (the thumb
  mounted so that its max-manipulability point lies on the fingers' plane),
  that hand with the longer reach;
* ``grasps`` -- the planar grasps in the loop (``drake-grasp simulate``,
  every catalog object with 2, 3 and 4 fingers): the palm's orientation in
  the arm posture the reflex settled in (waist, pitch of the approach axis
  from straight down, elbow) and the tilt of the hand's model plane from the
  horizontal.

    python analysis/reflex_registration.py [--sections scenario profile gradient factors grasps]
        [--angles 0 5 ... 60] [--ascents newton gradient] [--json FILE]

Most of the default run's time is the scalar gain's runs (up to 3000 steps
each, 21 s for one as ``analysis/bench_hand.py`` measured it; ``--ascents newton``
leaves them out). docs/reflex.md shows the tables and what they mean.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import sys
from pathlib import Path

import numpy as np

try:  # the package installed, or this source tree
    import drake_grasp  # noqa: F401
except ImportError:  # pragma: no cover
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

SECTIONS = ("scenario", "profile", "gradient", "factors", "grasps")
#: Forearm of the arm with a longer reach, m (the default is 0.27 m).
LONG_FOREARM = 0.45


def _deg(value: float) -> float:
    return math.degrees(float(value))


def scenario_row(result, label: str, ascent: str, angle_deg: float) -> dict:
    """One run of :func:`~drake_grasp.hand.scenarios.run_inclined_plane` (at ``angle_deg``)."""
    arm = result.postures[-1][result.hand_arm.arm_position_indices]
    return {
        "label": label, "ascent": ascent, "angle_deg": float(angle_deg), "steps": int(result.steps),
        "settled": bool(result.settled), "m_sys_before": result.m_sys_before, "m_sys_after": result.m_sys_after,
        "palm_plane_angle_after_deg": _deg(result.palm_plane_angle_after),
        "palm_plane_pitch_after_deg": _deg(result.palm_plane_pitch_after),
        # The palm's pitch in the world: the plane's inclination plus the
        # plane's pitch in the palm frame (the scene is planar about world y).
        "palm_pitch_world_deg": _deg(result.angle + result.palm_plane_pitch_after),
        "registration_angle_before_deg": _deg(result.registration_angle_before),
        "registration_angle_after_deg": _deg(result.registration_angle_after),
        "model_plane_tilt_deg": _deg(result.model_plane.tilt),
        "waist_after": float(arm[0]), "elbow_after": float(arm[2]), "arm_after": arm.tolist(),
    }


SCENARIO_HEADER = ("label                      ascent    angle  steps  set  M_sys before -> after     "
                   "|palm-plane|  pitch  palm(W)  registr.  elbow")


def scenario_line(row: dict) -> str:
    return (f"{row['label']:26s} {row['ascent']:8s} {row['angle_deg']:5.1f} {row['steps']:6d}  "
            f"{'yes' if row['settled'] else 'no ':3s}  {row['m_sys_before']:.5e} -> {row['m_sys_after']:.5e}  "
            f"{row['palm_plane_angle_after_deg']:8.2f}  {row['palm_plane_pitch_after_deg']:+7.2f} "
            f"{row['palm_pitch_world_deg']:+7.2f}  {row['registration_angle_after_deg']:+7.2f}  "
            f"{row['elbow_after']:+.3f}")


def run_scenario(angles, ascents, parameters=None, arm_posture=None, label="this hand/arm", waists=(False, True)):
    from drake_grasp.hand.reflex import ReflexParameters
    from drake_grasp.hand.scenarios import DEFAULT_ARM_POSTURE, INCLINED_PLANE_REFLEX, run_inclined_plane

    rows = []
    for waist in waists:
        for ascent in ascents:
            reflex = dataclasses.replace(ReflexParameters() if waist else INCLINED_PLANE_REFLEX, ascent=ascent)
            for angle in angles:
                try:
                    result = run_inclined_plane(math.radians(angle), parameters=parameters, reflex=reflex,
                                                arm_posture=arm_posture or DEFAULT_ARM_POSTURE)
                except ValueError as error:  # out of the fingers' reach
                    print(f"{label:26s} {ascent:8s} {angle:5.1f}  {error}", flush=True)
                    continue
                row = scenario_row(result, label + (", waist free" if waist else ""), ascent, angle)
                rows.append(row)
                print(scenario_line(row), flush=True)
    return rows


def same_palm_posture(parameters):
    """Arm joints of ``parameters``' arm that put the palm where the default
    arm's :data:`~drake_grasp.hand.scenarios.DEFAULT_ARM_POSTURE` puts it."""
    from drake_grasp.hand.plant import make_hand_arm_plant, solve_arm_for_palm
    from drake_grasp.hand.scenarios import DEFAULT_ARM_POSTURE

    default = make_hand_arm_plant()
    context = default.plant.CreateDefaultContext()
    q = np.zeros(default.plant.num_positions())
    q[default.arm_position_indices] = DEFAULT_ARM_POSTURE
    default.plant.SetPositions(context, q)
    X_WH = default.plant.CalcRelativeTransform(context, default.plant.world_frame(), default.palm_frame())
    other = make_hand_arm_plant(parameters)
    other_context = other.plant.CreateDefaultContext()
    q = np.zeros(other.plant.num_positions())
    q[other.arm_position_indices] = (0.0, -0.8, 1.6, -0.8)  # elbow up
    q = solve_arm_for_palm(other, other_context, X_WH.translation(), X_WH.rotation().matrix(), q)
    X = other.plant.CalcRelativeTransform(other_context, other.plant.world_frame(), other.palm_frame())
    if not np.allclose(X.GetAsMatrix4(), X_WH.GetAsMatrix4(), atol=1e-6):
        raise ValueError("the other arm cannot put the palm at the default pose")
    return tuple(float(v) for v in q[other.arm_position_indices])


def long_reach_parameters(parameters=None):
    from drake_grasp.hand.parameters import default_parameters

    parameters = parameters or default_parameters()
    return dataclasses.replace(parameters, arm=dataclasses.replace(parameters.arm, forearm_length=LONG_FOREARM))


def level_hand_parameters():
    """The default hand with the thumb mounted so that the hand's model plane
    is parallel to the palm (:func:`~drake_grasp.hand.reflex.level_thumb_mount_angle`)."""
    from drake_grasp.hand.parameters import default_parameters
    from drake_grasp.hand.plant import make_hand_arm_plant
    from drake_grasp.hand.reflex import level_thumb_mount_angle, load_models

    parameters = default_parameters()
    angle = level_thumb_mount_angle(parameters, load_models(make_hand_arm_plant()))
    return dataclasses.replace(parameters, hand=dataclasses.replace(parameters.hand, thumb_mount_angle=angle))


def profile(angle_deg: float, parameters=None, arm_posture=None, pitches_deg=np.arange(-20.0, 60.01, 2.0)):
    """The reflex's objective (M_sys, fingertips held: :class:`ReflexCore`)
    along the pitch psi of the plane in the palm frame: for each psi the
    largest M_sys over shoulder and elbow (wrist = palm pitch - shoulder -
    elbow, waist 0), from the scenario's contacts at ``angle_deg``."""
    from scipy.optimize import minimize

    from drake_grasp.hand.reflex import ReflexCore, load_models
    from drake_grasp.hand.scenarios import DEFAULT_ARM_POSTURE, INCLINED_PLANE_REFLEX, run_inclined_plane

    start = run_inclined_plane(math.radians(angle_deg), parameters=parameters,
                               arm_posture=arm_posture or DEFAULT_ARM_POSTURE, max_duration=0.02)
    probe = start.hand_arm
    core = ReflexCore(probe, load_models(probe), start.digits, INCLINED_PLANE_REFLEX)
    arm = probe.arm_position_indices
    lower = probe.plant.GetPositionLowerLimits()[arm]
    upper = probe.plant.GetPositionUpperLimits()[arm]
    q0 = start.postures[0].copy()

    def posture(x, palm_pitch):
        q = q0.copy()
        q[arm] = (0.0, x[0], x[1], palm_pitch - x[0] - x[1])
        return q

    def objective(x, palm_pitch):
        q = posture(x, palm_pitch)
        if np.any(q[arm] < lower) or np.any(q[arm] > upper):
            return 1.0
        q, residual = core.solve_fingers(q, start.targets)
        if residual > 1e-6:
            return 1.0
        return -core.evaluate(q, start.targets).total

    rows = []
    x = q0[arm][1:3]
    order = np.argsort(np.abs(np.asarray(pitches_deg) - (-angle_deg)))  # from the start outwards
    best_x = {}
    for index in order:
        psi = float(pitches_deg[index])
        palm_pitch = math.radians(angle_deg + psi)
        seeds = [best_x[k] for k in sorted(best_x, key=lambda k: abs(k - psi))[:2]] or [x]
        best = None
        for seed in seeds:
            solution = minimize(objective, seed, args=(palm_pitch,), method="Nelder-Mead",
                                options={"xatol": 1e-5, "fatol": 1e-12, "maxiter": 600})
            if best is None or solution.fun < best.fun:
                best = solution
        best_x[psi] = best.x
        rows.append({"angle_deg": angle_deg, "pitch_in_palm_deg": psi, "m_sys": -best.fun if best.fun < 0 else math.nan,
                     "elbow": float(best.x[1])})
    rows.sort(key=lambda r: r["pitch_in_palm_deg"])
    return rows, start.model_plane


def print_profile(label, rows, model_plane):
    finite = [r for r in rows if np.isfinite(r["m_sys"])]
    best = max(finite, key=lambda r: r["m_sys"])
    print(f"{label}: largest M_sys {best['m_sys']:.5e} at a pitch of {best['pitch_in_palm_deg']:+.0f} deg in the palm "
          f"(registration {best['pitch_in_palm_deg'] - _deg(model_plane.tilt):+.1f} deg; elbow {best['elbow']:+.3f}); "
          f"the model plane's M_sys {model_plane.m_sys:.5e}")
    print("   pitch  " + " ".join(f"{r['pitch_in_palm_deg']:+6.0f}" for r in rows))
    print("   M e4   " + " ".join(f"{1e4 * r['m_sys']:6.3f}" if np.isfinite(r["m_sys"]) else "     -" for r in rows))
    print("   elbow  " + " ".join(f"{r['elbow']:+6.2f}" for r in rows), flush=True)
    return best


def gradient_at_the_expected_plane():
    """At 0 deg: the fingertips' dm_i/dp in the palm frame at the preshape,
    how far each fingertip lies from its max-manipulability point along
    x_H, and the reflex's first step."""
    from drake_grasp.hand.model_files import digit_base_pose
    from drake_grasp.hand.reflex import ReflexCore, load_models
    from drake_grasp.hand.scenarios import INCLINED_PLANE_REFLEX, run_inclined_plane

    start = run_inclined_plane(0.0, max_duration=0.02)
    probe = start.hand_arm
    models = load_models(probe)
    rows = []
    for k, digit in enumerate(start.digits):
        p_H = start.fingertips_in_hand[0, k]
        p_HF, R_HF = digit_base_pose(probe.parameters, digit)
        _, gradient_F = models[digit].spatial_value_and_gradient(R_HF.T @ (p_H - p_HF))
        gradient_H = R_HF @ gradient_F
        rows.append({"digit": digit, "p_H": p_H.tolist(), "dm_dp_H": gradient_H.tolist(),
                     "max_point_H": start.model_plane.points[k].tolist()})
        print(f"{digit:9s} tip (x_H, z_H) = ({1e3 * p_H[0]:6.1f}, {1e3 * p_H[2]:6.1f}) mm, its max-manipulability "
              f"point ({1e3 * start.model_plane.points[k][0]:6.1f}, {1e3 * start.model_plane.points[k][2]:6.1f}) mm; "
              f"dm/dp_H = ({gradient_H[0]:+.2e}, {gradient_H[2]:+.2e}) per m")
    core = ReflexCore(probe, models, start.digits, INCLINED_PLANE_REFLEX)
    q0 = start.postures[0]
    current = core.evaluate(q0, start.targets)
    step = core.direction(q0, INCLINED_PLANE_REFLEX.max_step, start.targets, current)
    print(f"arm gradient (waist, shoulder, elbow, wrist) {np.array2string(current.arm_gradient, precision=3)}; "
          f"the first step (trust radius {INCLINED_PLANE_REFLEX.max_step} rad) turns the palm by "
          f"{_deg(step[1:].sum()):+.2f} deg (towards the model plane's tilt {_deg(start.model_plane.tilt):+.1f} deg)",
          flush=True)
    return {"digits": rows, "arm_gradient": current.arm_gradient.tolist(), "first_step": step.tolist(),
            "model_plane_tilt_deg": _deg(start.model_plane.tilt)}


def run_factors(angles):
    from drake_grasp.hand.parameters import default_parameters

    parameters = default_parameters()
    manipulability = parameters.manipulability
    long_reach = long_reach_parameters()
    level = level_hand_parameters()
    level_long = long_reach_parameters(level)
    print(f"(the level hand: thumb mount angle {_deg(level.hand.thumb_mount_angle):+.2f} deg)")
    cases = [
        ("this hand/arm", None, None),
        ("no smoothing", dataclasses.replace(parameters, manipulability=dataclasses.replace(
            manipulability, smoothing_cells=0.0)), None),
        ("smoothing 3 cells", dataclasses.replace(parameters, manipulability=dataclasses.replace(
            manipulability, smoothing_cells=3.0)), None),
        (f"forearm {LONG_FOREARM} m", long_reach, same_palm_posture(long_reach)),
        ("level hand", level, None),
        (f"level hand, forearm {LONG_FOREARM}", level_long, same_palm_posture(level_long)),
    ]
    rows = []
    for label, case, posture in cases:
        rows += run_scenario(angles, ("newton",), case, posture, label, waists=(False,))
    return rows


def grasp_rows(objects=None, fingers=(2, 3, 4)):
    """The planar grasps in the loop: the palm in the posture the reflex
    settled in when the grasp was formed (the arm is held from then on)."""
    from drake_grasp.geometry.catalog import catalog_names
    from drake_grasp.hand.grasp import run_grasp
    from drake_grasp.hand.plant import make_hand_arm_plant
    from drake_grasp.hand.reflex import load_models, model_plane

    probe = make_hand_arm_plant()
    models = load_models(probe)
    context = probe.plant.CreateDefaultContext()
    rows = []
    print("object              n  M_sys before -> formed   waist  pitch  elbow  model plane from horizontal",
          flush=True)
    for name in objects or catalog_names():
        for n in fingers:
            result = run_grasp(name, n, test_hold=False)
            times, postures = result.logs["posture"]
            formed = max(0, int(np.searchsorted(times, result.formation.formation_time, side="right")) - 1)
            q = postures[:, formed]
            probe.plant.SetPositions(context, q)
            R_WH = probe.plant.CalcRelativeTransform(context, probe.plant.world_frame(),
                                                     probe.palm_frame()).rotation().matrix()
            approach = R_WH[:, 0]
            arm = q[probe.arm_position_indices]
            plane = model_plane(probe.parameters, models, result.digits)
            normal_W = R_WH @ plane.normal
            row = {"object": name, "fingers": n, "digits": list(result.digits), "m_sys_before": result.measures.m_sys_before,
                   "m_sys_after": result.measures.m_sys_after, "arm": arm.tolist(), "approach_W": approach.tolist(),
                   # Pitch of x_H from straight down (-z_W), in the arm's plane.
                   "palm_pitch_from_down_deg": _deg(math.atan2(float(approach @ np.array([
                       math.cos(arm[0]), math.sin(arm[0]), 0.0])), float(-approach[2]))),
                   "model_plane_from_horizontal_deg": _deg(math.acos(min(1.0, abs(float(normal_W[2])))))}
            rows.append(row)
            print(f"{name:19s} {n}  {row['m_sys_before']:.4e} -> {row['m_sys_after']:.4e}  {_deg(arm[0]):+6.2f} "
                  f"{row['palm_pitch_from_down_deg']:+6.2f} {arm[2]:+6.3f}  {row['model_plane_from_horizontal_deg']:6.2f}",
                  flush=True)
    return rows


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--sections", nargs="+", choices=SECTIONS, default=list(SECTIONS))
    parser.add_argument("--angles", nargs="+", type=float, default=list(np.arange(0.0, 60.01, 5.0)))
    parser.add_argument("--ascents", nargs="+", choices=("newton", "gradient"), default=["newton", "gradient"])
    parser.add_argument("--factor-angles", nargs="+", type=float, default=[0.0, 10.0, 20.0, 30.0, 45.0, 60.0])
    parser.add_argument("--objects", nargs="+", default=None, help="catalog objects of the grasps (default: all)")
    parser.add_argument("--json", type=Path, default=None, help="write every table as JSON")
    return parser


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    for name, values in (("--angles", args.angles), ("--factor-angles", args.factor_angles)):
        if not all(math.isfinite(a) and 0.0 <= a < 80.0 for a in values):
            parser.error(f"{name} must lie in [0, 80) degrees")
    out = {}
    if "scenario" in args.sections:
        print("== the inclined plane (palm-plane angle, its signed pitch, the palm's pitch in the world and the "
              "registration angle in deg)")
        print(SCENARIO_HEADER)
        out["scenario"] = run_scenario(args.angles, args.ascents)
    if "profile" in args.sections:
        print("== M_sys with the fingertips held, along the plane's pitch in the palm frame")
        out["profile"] = []
        long_reach = long_reach_parameters()
        for angle in (0.0, 45.0):
            for label, parameters, posture in (("this arm", None, None),
                                               (f"forearm {LONG_FOREARM} m", long_reach, same_palm_posture(long_reach))):
                rows, plane = profile(angle, parameters, posture)
                best = print_profile(f"{angle:.0f} deg, {label}", rows, plane)
                out["profile"].append({"angle_deg": angle, "arm": label, "rows": rows, "best": best})
    if "gradient" in args.sections:
        print("== at 0 deg, the plane the preshape expected")
        out["gradient"] = gradient_at_the_expected_plane()
    if "factors" in args.sections:
        print("== one factor at a time (curvature-normalized gain, waist held)")
        print(SCENARIO_HEADER)
        out["factors"] = run_factors(args.factor_angles)
    if "grasps" in args.sections:
        print("== the planar grasps in the loop: the palm when the grasp is formed (deg; elbow rad)")
        out["grasps"] = grasp_rows(args.objects)
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(out, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
