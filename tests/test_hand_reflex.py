"""The manipulability reflex (Eq 40-42): gradient through the plant against
finite differences, the fingertip inverse kinematics, the LeafSystem and the
inclined-plane scenario of Fig 12-13 (short budget); the hand's model plane
and the registration of the observed plane with it (Section 3.2.2, Fig 13):
where the reflex's objective M_sys is largest with the fingertips held."""

import dataclasses
import json
import math
from pathlib import Path

import numpy as np
import pytest

from drake_grasp.claims.findings import FAILS, HOLDS
from drake_grasp.claims.registry import get_claim
from drake_grasp.cli import main
from drake_grasp.hand.parameters import FINGER_NAMES
from drake_grasp.hand.plant import make_hand_arm_plant
from drake_grasp.hand.scenarios import DEFAULT_ARM_POSTURE, INCLINED_PLANE_REFLEX, run_inclined_plane
from drake_grasp.hand.reflex import (
    ReflexCore, ReflexParameters, arm_posture_step, curvature_normalized_step, digit_inverse_kinematics,
    level_thumb_mount_angle, load_models, model_plane, plane_pitch_in_palm, preshape, system_manipulability)
from drake_grasp.hand.hand_systems import ManipulabilityReflex


@pytest.fixture(scope="module")
def hand_arm():
    return make_hand_arm_plant()


@pytest.fixture(scope="module")
def models(hand_arm):
    return load_models(hand_arm)


def _posture_and_targets(hand_arm, models, rng):
    q = np.zeros(hand_arm.plant.num_positions())
    q[hand_arm.arm_position_indices] = np.array(DEFAULT_ARM_POSTURE) + rng.normal(0, 0.1, 4)
    for digit in FINGER_NAMES:
        theta = np.array([rng.uniform(-0.15, 0.15), 0.3, 0.7, 0.5]) + rng.normal(0, 0.05, 4)
        q[hand_arm.digit_position_indices[digit]] = hand_arm.digits[digit].clip(theta)
    context = hand_arm.plant.CreateDefaultContext()
    hand_arm.plant.SetPositions(context, q)
    return q, context, hand_arm.fingertip_positions(context, FINGER_NAMES)


def _m_sys_with_tips_held(hand_arm, models, q, targets):
    context = hand_arm.plant.CreateDefaultContext()
    hand_arm.plant.SetPositions(context, q)
    return system_manipulability(hand_arm, context, models, FINGER_NAMES, targets).total


def test_arm_gradient_with_fingertips_held_equals_finite_differences(hand_arm, models):
    rng = np.random.default_rng(11)
    for _ in range(5):
        q, context, targets = _posture_and_targets(hand_arm, models, rng)
        value = system_manipulability(hand_arm, context, models, FINGER_NAMES, targets)
        assert value.total == pytest.approx(value.per_digit.sum())
        numeric = []
        for j in hand_arm.arm_position_indices:
            h = 1e-6
            up, down = q.copy(), q.copy()
            up[j] += h
            down[j] -= h
            numeric.append((_m_sys_with_tips_held(hand_arm, models, up, targets)
                            - _m_sys_with_tips_held(hand_arm, models, down, targets)) / (2 * h))
        np.testing.assert_allclose(value.arm_gradient, numeric, rtol=1e-5, atol=1e-10)


def test_printed_eq41_without_the_frame_rotation_misses_the_gradient(hand_arm, models):
    # f_i R_w dX_i/dtheta alone (the finger origin's motion) is not the
    # gradient with the fingertips held: the finger frame also turns.
    from pydrake.multibody.tree import JacobianWrtVariable

    rng = np.random.default_rng(12)
    q, context, targets = _posture_and_targets(hand_arm, models, rng)
    plant = hand_arm.plant
    full = system_manipulability(hand_arm, context, models, FINGER_NAMES, targets).arm_gradient
    printed = np.zeros(4)
    for k, digit in enumerate(FINGER_NAMES):
        x = hand_arm.points_in_digit_frame(context, digit, targets[k])
        _, dm_dx = models[digit].spatial_value_and_gradient(x)
        J = plant.CalcJacobianTranslationalVelocity(context, JacobianWrtVariable.kQDot, hand_arm.base_frame(digit),
                                                    np.zeros(3), plant.world_frame(), plant.world_frame())
        R_FW = hand_arm.base_pose(context, digit).rotation().matrix().T
        printed += dm_dx @ (R_FW @ J[:, hand_arm.arm_position_indices])
    assert np.linalg.norm(printed - full) > 0.1 * np.linalg.norm(full)


def test_normalized_gain_gives_a_step_of_the_chosen_length():
    step = arm_posture_step([3e-6, -4e-6, 0, 0], 0.01)
    assert np.linalg.norm(step) == pytest.approx(0.01)
    assert step[0] > 0 and step[1] < 0
    assert np.all(arm_posture_step(np.zeros(4), 0.01) == 0)


def test_curvature_normalized_step():
    # A concave quadratic M = g.x + x.H.x / 2: the Newton step lands on its
    # maximum -H^-1 g when that lies within the radius.
    rng = np.random.default_rng(21)
    A = rng.normal(size=(3, 3))
    H = -(A @ A.T + 0.1 * np.eye(3))
    g = rng.normal(size=3)
    maximum = -np.linalg.solve(H, g)
    np.testing.assert_allclose(curvature_normalized_step(g, H, 10 * np.linalg.norm(maximum), 1e-12), maximum,
                               rtol=1e-9)
    # Cut to the radius, still an ascent direction.
    short = curvature_normalized_step(g, H, 0.1 * np.linalg.norm(maximum))
    assert np.linalg.norm(short) == pytest.approx(0.1 * np.linalg.norm(maximum))
    assert short @ g > 0
    # An indefinite Hessian (a saddle): a step of the full radius uphill.
    saddle = curvature_normalized_step(np.array([1e-3, 1e-3]), np.diag([-1.0, 2.0]), 0.05)
    assert np.linalg.norm(saddle) == pytest.approx(0.05)
    assert saddle @ np.array([1e-3, 1e-3]) > 0
    assert np.all(curvature_normalized_step(np.zeros(2), np.eye(2), 0.05) == 0)


@pytest.mark.parametrize("digit", ["finger_2", "thumb"])
def test_inverse_kinematics_reaches_and_prefers_the_stored_configuration(hand_arm, models, digit):
    kinematics = hand_arm.digits[digit]
    model = models[digit]
    rng = np.random.default_rng(13)
    reachable = np.argwhere(np.isfinite(model.index))
    for i, j in reachable[rng.choice(len(reachable), 30, replace=False)]:
        theta_stored = np.array([rng.uniform(-0.2, 0.2), *model.configuration[i, j]])
        target = kinematics.forward_kinematics(theta_stored) + rng.uniform(-0.0005, 0.0005, 3)
        theta, residual = digit_inverse_kinematics(kinematics, model, target)
        if residual < 1e-9:
            np.testing.assert_allclose(kinematics.forward_kinematics(theta), target, atol=1e-9)
            assert np.all(theta >= np.array(kinematics.lower_limits) - 1e-12)
            assert np.all(theta <= np.array(kinematics.upper_limits) + 1e-12)
    # A target at a stored configuration's own point returns that configuration.
    i, j = reachable[len(reachable) // 2]
    theta_stored = np.array([0.1, *model.configuration[i, j]])
    theta, residual = digit_inverse_kinematics(kinematics, model, kinematics.forward_kinematics(theta_stored))
    assert residual < 1e-10
    np.testing.assert_allclose(theta, theta_stored, atol=1e-6)


def test_reflex_system_raises_m_sys_and_holds_the_fingertips(hand_arm, models):
    from pydrake.systems.analysis import Simulator
    from pydrake.systems.framework import DiagramBuilder
    from pydrake.systems.primitives import ConstantVectorSource

    rng = np.random.default_rng(14)
    q, context, targets = _posture_and_targets(hand_arm, models, rng)
    core = ReflexCore(hand_arm, models, FINGER_NAMES, ReflexParameters())
    q_initial, residual = core.solve_fingers(q, targets)
    assert residual < 1e-8
    builder = DiagramBuilder()
    reflex = builder.AddSystem(ManipulabilityReflex(hand_arm, models, FINGER_NAMES, q_initial))
    source = builder.AddSystem(ConstantVectorSource(targets.reshape(-1)))
    builder.Connect(source.get_output_port(), reflex.GetInputPort("fingertip_targets"))
    diagram = builder.Build()
    simulator = Simulator(diagram)
    root = simulator.get_mutable_context()
    reflex_context = reflex.GetMyContextFromRoot(root)
    before = reflex.GetOutputPort("manipulability").Eval(reflex_context)[0]
    simulator.AdvanceTo(1.0)
    after = reflex.GetOutputPort("manipulability").Eval(reflex_context)[0]
    steps, settled = reflex.GetOutputPort("status").Eval(reflex_context)
    # One update per period until the reflex settles.
    assert steps == 51 or (settled and 1 <= steps < 51)
    assert after > before
    q_final = reflex.GetOutputPort("posture").Eval(reflex_context)
    check = hand_arm.plant.CreateDefaultContext()
    hand_arm.plant.SetPositions(check, q_final)
    assert np.max(np.linalg.norm(hand_arm.fingertip_positions(check, FINGER_NAMES) - targets, axis=1)) < 1e-6
    assert np.linalg.norm(q_final[hand_arm.arm_position_indices] - q_initial[hand_arm.arm_position_indices]) > 1e-3
    if settled:
        # Settled, it follows small moves of the targets with the fingers
        # only, and wakes up (steps again) when they move further.
        source_context = source.GetMyMutableContextFromRoot(root)
        nudged = targets + np.array([0.0, 0.0, 0.5 * ReflexParameters().wake_distance])
        source.get_mutable_source_value(source_context).set_value(nudged.reshape(-1))
        simulator.AdvanceTo(1.2)
        assert reflex.GetOutputPort("status").Eval(reflex_context)[0] == steps
        moved = targets + np.array([0.0, 0.0, 3.0 * ReflexParameters().wake_distance])
        source.get_mutable_source_value(source_context).set_value(moved.reshape(-1))
        simulator.AdvanceTo(1.4)
        assert reflex.GetOutputPort("status").Eval(reflex_context)[0] > steps
    # hold_posture freezes the arm for good.
    reflex.hold_posture(reflex.GetMyMutableContextFromRoot(root))
    arm_now = reflex.GetOutputPort("posture").Eval(reflex_context)[hand_arm.arm_position_indices].copy()
    source.get_mutable_source_value(source.GetMyMutableContextFromRoot(root)).set_value(
        (targets + np.array([0.002, 0.0, 0.0])).reshape(-1))
    simulator.AdvanceTo(simulator.get_context().get_time() + 0.3)
    np.testing.assert_array_equal(reflex.GetOutputPort("posture").Eval(reflex_context)[hand_arm.arm_position_indices],
                                  arm_now)


@pytest.fixture(scope="module")
def inclined_plane():
    return run_inclined_plane(max_duration=10.0)


def test_inclined_plane_scenario(inclined_plane, hand_arm, models):
    result = inclined_plane
    assert result.palm_plane_angle_before == pytest.approx(math.radians(45.0), abs=1e-6)
    assert result.fingertip_drift < 1e-3
    assert result.settled and result.steps < 500
    assert result.m_sys_after > result.m_sys_before
    # The palm-plane angle falls to less than half: the reflex ends with
    # the arm stretched, its palm pitched near the plane's 45 deg (the
    # registration with the hand's model plane is tested in
    # test_hand_registration.py).
    assert result.palm_plane_angle_after < 0.5 * result.palm_plane_angle_before
    # The waist is held in this scenario.
    assert result.postures[-1][0] == pytest.approx(result.postures[0][0])
    assert result.fingertips_in_hand.shape == (len(result.postures), 4, 3)
    # The reflex settles at a local maximum of M_sys: no small change of the
    # moving arm joints (fingers re-solved onto the contacts) raises it.
    core = ReflexCore(hand_arm, models, FINGER_NAMES, INCLINED_PLANE_REFLEX)
    final = result.postures[-1]
    best = core.evaluate(final, result.targets).total
    assert best == pytest.approx(result.m_sys_after, rel=1e-9)
    rng = np.random.default_rng(15)
    for _ in range(12):
        trial = final.copy()
        trial[hand_arm.arm_position_indices[1:]] += rng.normal(0.0, 2e-3, 3)
        trial, residual = core.solve_fingers(trial, result.targets)
        if residual < 1e-6:
            assert core.evaluate(trial, result.targets).total <= best * (1 + 1e-7)
    report = result.to_dict()
    assert report["steps"] == result.steps and report["fingertip_drift_mm"] < 1.0


def test_the_curvature_normalized_gain_climbs_the_ridge_the_scalar_gain_crawls_along(inclined_plane):
    # The same budget of reflex steps as the Newton ascent needed to settle.
    budget = inclined_plane.times[-1]
    gradient = run_inclined_plane(reflex=dataclasses.replace(INCLINED_PLANE_REFLEX, ascent="gradient"),
                                  max_duration=budget)
    assert not gradient.settled
    assert gradient.m_sys_after < inclined_plane.m_sys_after
    assert gradient.palm_plane_angle_after > inclined_plane.palm_plane_angle_after + math.radians(5.0)


def test_reflex_command_json_and_figures(tmp_path, capsys, monkeypatch):
    import drake_grasp.hand.hand_figures as figures

    drawn = {}
    save = figures.save

    def keep(figure, path):
        drawn[Path(path).name] = figure
        return save(figure, path)

    monkeypatch.setattr(figures, "save", keep)
    assert main(["reflex", "--duration", "1", "--json", "--out", str(tmp_path)]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["ascent"] == "newton"
    for key in ("fingertip_drift_mm", "m_sys_before", "m_sys_after", "steps",
                "palm_plane_angle_before_deg", "palm_plane_angle_after_deg"):
        assert key in report
    assert report["m_sys_after"] > report["m_sys_before"]
    for name in ("fig11_max_manipulability.png", "fig12_fingertip_trajectories.png", "fig13_postures.png"):
        assert (tmp_path / name).stat().st_size > 1000
    # Fig 11-13 say what they draw: legends, lengths in mm, the digits as the docs name them.
    def legend(axes):
        return [text.get_text() for text in axes.get_legend().get_texts()]

    fig11, fig12, fig13 = (drawn[name] for name in ("fig11_max_manipulability.png",
                                                    "fig12_fingertip_trajectories.png", "fig13_postures.png"))
    assert [axes.get_xlabel() for axes in fig11.axes[::2]] == ["y (mm)", "y (mm)"]
    assert legend(fig11.axes[0]) == ["digit frame origin"]
    labels = legend(fig12.axes[0])
    assert labels[-2:] == ["start", "end"] and "thumb" in labels and not any("_" in label for label in labels)
    assert sum(label.count("finger ") for label in labels) == 3  # every finger named, once
    assert fig12.axes[0].get_xlabel() == "$x_H$ (approach) (mm)"
    assert legend(fig13.axes[0]) == ["arm", "thumb", "fingers", "initial (dotted)", "final (solid)", "plane"]
    assert (fig13.axes[0].get_xlabel(), fig13.axes[0].get_ylabel()) == ("x (mm)", "z (mm)")


def test_reflex_command_html_recording(tmp_path, capsys):
    html = tmp_path / "reflex.html"
    assert main(["reflex", "--duration", "0.2", "--html", str(html)]) == 0
    text = html.read_text()
    assert text.lstrip().lower().startswith("<!doctype html") or "<html" in text[:500].lower()
    assert "meshcat" in text.lower()


def test_reflex_command_rejects_bad_input(capsys):
    assert main(["reflex", "--angle", "nan"]) == 2
    assert "error" in capsys.readouterr().err
    assert main(["reflex", "--duration", "-1"]) == 2


def default_posture(hand_arm):
    q = np.zeros(hand_arm.plant.num_positions())
    q[hand_arm.arm_position_indices] = DEFAULT_ARM_POSTURE
    return q


def palm_pose(hand_arm, context):
    return hand_arm.plant.CalcRelativeTransform(context, hand_arm.plant.world_frame(), hand_arm.palm_frame())


@pytest.mark.parametrize("digit", ["finger_1", "thumb"])
def test_a_model_maximum_is_the_largest_value_of_its_smoothed_field(models, digit):
    model = models[digit]
    y, rho, m = model.maximum()
    y_centres, rho_centres = model.cell_centers()
    field = model.value_and_gradient(y_centres[:, None], rho_centres[None, :])[0]
    value, dm_dy, dm_drho = model.value_and_gradient(y, rho)
    assert m == value >= field.max()
    # Stationary: the gradient is negligible on the field's scale (value per cell).
    assert math.hypot(dm_dy, dm_drho) < 1e-6 * m / model.cell_size


def test_the_model_plane_holds_every_digits_max_manipulability_point(hand_arm, models):
    plane = model_plane(hand_arm.parameters, models)
    assert np.linalg.norm(plane.normal) == pytest.approx(1.0) and plane.normal[1] == 0.0 and plane.normal[0] > 0
    assert plane.tilt == pytest.approx(math.atan2(plane.normal[2], plane.normal[0]))
    assert plane.residual < 1e-12
    np.testing.assert_allclose(plane.points @ plane.normal, plane.offset, atol=1e-12)
    plant = hand_arm.plant
    context = plant.CreateDefaultContext()
    q = default_posture(hand_arm)
    for k, digit in enumerate(FINGER_NAMES):
        y, rho, m = models[digit].maximum()
        assert plane.m[k] == m
        # The point is where the plant puts the fingertip when the digit
        # reaches (0, y, rho) in its own frame: the digit frames of the model
        # and of the plant agree.
        theta, residual = digit_inverse_kinematics(hand_arm.digits[digit], models[digit], np.array([0.0, y, rho]))
        assert residual < 1e-10
        q[hand_arm.digit_position_indices[digit]] = theta
        plant.SetPositions(context, q)
        tip = plant.CalcPointsPositions(context, hand_arm.tip_frame(digit), np.zeros(3), hand_arm.palm_frame())
        np.testing.assert_allclose(tip.ravel(), plane.points[k], atol=1e-9)
    assert plane.m_sys == pytest.approx(plane.m.sum())
    # Two digits of different points define the plane too (the plane contains y_H).
    assert model_plane(hand_arm.parameters, models, ("thumb", "finger_2")).tilt == pytest.approx(plane.tilt)
    with pytest.raises(ValueError, match="engage the thumb and a finger"):
        model_plane(hand_arm.parameters, models, ("finger_1", "finger_3"))


def test_registration_with_the_model_plane_is_where_the_reflex_rests(hand_arm, models):
    """With the fingertips held at their max-manipulability points the arm
    gradient of M_sys vanishes and the registration angle of their plane is
    0; with the preshape's fingertips on the plane the palm faces (palm-plane
    angle 0) it does not vanish: the reflex leaves that plane, which is
    registration only for a hand whose model plane is the palm plane."""
    core = ReflexCore(hand_arm, models, FINGER_NAMES, INCLINED_PLANE_REFLEX)
    q = default_posture(hand_arm)
    hand_arm.plant.SetPositions(core.context, q)
    X_WH = palm_pose(hand_arm, core.context)
    R_WH = X_WH.rotation().matrix()
    plane = model_plane(hand_arm.parameters, models)

    targets = X_WH.multiply(plane.points.T).T
    q_model, residual = core.solve_fingers(q, targets)
    assert residual < 1e-9
    at_model = core.evaluate(q_model, targets)
    assert at_model.total == pytest.approx(plane.m_sys, rel=1e-9)
    towards_hand = -(R_WH @ plane.normal)
    assert plane_pitch_in_palm(R_WH, towards_hand) - plane.tilt == pytest.approx(0.0, abs=1e-12)

    _, p_H, _ = preshape(hand_arm, models)
    targets = X_WH.multiply(p_H.T).T
    q_preshape, residual = core.solve_fingers(q, targets)
    assert residual < 1e-9
    at_preshape = core.evaluate(q_preshape, targets)
    assert plane_pitch_in_palm(R_WH, -R_WH[:, 0]) == pytest.approx(0.0, abs=1e-12)
    assert np.linalg.norm(at_model.arm_gradient) < 1e-4 * np.linalg.norm(at_preshape.arm_gradient)
    assert at_preshape.total < plane.m_sys


def test_plane_pitch_in_palm_is_signed():
    # Palm pitched by p about world y (x_H = (cos p, 0, -sin p)); a plane
    # inclined by a with its normal towards the hand (-cos a, 0, sin a).
    for p, a in ((0.3, 0.0), (0.0, 0.7), (0.5, 0.2)):
        R_WH = np.array([[math.cos(p), 0.0, math.sin(p)], [0.0, 1.0, 0.0], [-math.sin(p), 0.0, math.cos(p)]])
        normal = np.array([-math.cos(a), 0.0, math.sin(a)])
        assert plane_pitch_in_palm(R_WH, normal) == pytest.approx(p - a)


def test_the_inclined_plane_reports_the_signed_pitch_and_the_registration_angle():
    result = run_inclined_plane(0.0)
    tilt = result.model_plane.tilt
    # The waist is held, the scene planar: the palm-plane angle is the size of the pitch.
    assert abs(result.palm_plane_pitch_before) == pytest.approx(result.palm_plane_angle_before, abs=1e-9)
    assert abs(result.palm_plane_pitch_after) == pytest.approx(result.palm_plane_angle_after, abs=1e-9)
    assert result.registration_angle_before == pytest.approx(result.palm_plane_pitch_before - tilt)
    assert result.registration_angle_after == pytest.approx(result.palm_plane_pitch_after - tilt)
    # The plane the preshape expected is left, towards the model plane.
    assert result.palm_plane_pitch_after * tilt > 0
    assert abs(result.registration_angle_after) < abs(result.registration_angle_before)
    # ... as far as the arm reaches: it ends stretched (elbow straight).
    elbow = result.postures[-1][result.hand_arm.arm_position_indices[2]]
    assert abs(elbow) < 1e-6
    report = result.to_dict()
    assert report["registration_angle_after_deg"] == pytest.approx(math.degrees(result.registration_angle_after))
    assert report["model_plane_tilt_deg"] == pytest.approx(math.degrees(tilt))
    assert report["palm_plane_pitch_after_deg"] == pytest.approx(math.degrees(result.palm_plane_pitch_after))
    assert report["m_sys_model_plane"] == pytest.approx(result.model_plane.m_sys)
    assert result.m_sys_after < result.model_plane.m_sys


def test_a_hand_whose_model_plane_is_the_palm_plane_keeps_the_plane_in_registration(hand_arm, models):
    parameters = hand_arm.parameters
    level = dataclasses.replace(parameters, hand=dataclasses.replace(
        parameters.hand, thumb_mount_angle=level_thumb_mount_angle(parameters, models)))
    assert abs(model_plane(level, models).tilt) < 1e-9
    for angle in (0.0, 10.0):
        result = run_inclined_plane(math.radians(angle), parameters=level)
        assert abs(result.palm_plane_angle_after) < math.radians(1.0)
        assert abs(result.registration_angle_after) < math.radians(1.0)
        assert result.m_sys_after == pytest.approx(result.model_plane.m_sys, rel=1e-3)


def test_the_registration_claim_reads_its_printed_tolerance():
    claim = get_claim("fig13-registration")
    finding = claim.run()
    assert finding.verdict == FAILS and finding.counterexample["plane_deg"] in (0.0, 20.0, 45.0)
    assert abs(finding.counterexample["to_model_plane_deg"]) > 5.0
    assert claim.run(lambda angle: abs(angle) <= math.pi / 2).verdict == HOLDS
