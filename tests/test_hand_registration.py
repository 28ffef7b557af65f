"""The hand's model plane and the registration of the observed plane with it
(Section 3.2.2, Fig 12-13): where the reflex's objective M_sys is largest
with the fingertips held, and what the inclined-plane scenario reports."""

import dataclasses
import math

import numpy as np
import pytest

from drake_grasp.claims.findings import FAILS, HOLDS
from drake_grasp.claims.registry import get_claim
from drake_grasp.hand.parameters import FINGER_NAMES
from drake_grasp.hand.plant import make_hand_arm_plant
from drake_grasp.hand.reflex import (
    ReflexCore, digit_inverse_kinematics, level_thumb_mount_angle, load_models, model_plane, plane_pitch_in_palm,
    preshape)
from drake_grasp.hand.scenarios import DEFAULT_ARM_POSTURE, INCLINED_PLANE_REFLEX, run_inclined_plane


@pytest.fixture(scope="module")
def hand_arm():
    return make_hand_arm_plant()


@pytest.fixture(scope="module")
def models(hand_arm):
    return load_models(hand_arm)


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
