"""Appendix C kinematics (Eq 52-55) against the MultibodyPlant and against
AutoDiffXd derivatives; one function for float, AutoDiffXd and Expression."""

import numpy as np
import pytest

from pydrake.autodiffutils import AutoDiffXd, InitializeAutoDiff, ExtractGradient, ExtractValue
from pydrake.multibody.tree import JacobianWrtVariable
from pydrake.symbolic import Evaluate, Expression, Variable

from drake_grasp.hand.kinematics import (
    DigitKinematics, finger_forward_kinematics, finger_jacobian, medial_plane_coordinates,
    thumb_forward_kinematics, thumb_jacobian)
from drake_grasp.hand.parameters import FINGER_NAMES, default_parameters
from drake_grasp.hand.plant import make_hand_arm_plant


@pytest.fixture(scope="module")
def hand_arm():
    return make_hand_arm_plant()


def random_configuration(hand_arm, rng):
    plant = hand_arm.plant
    lower, upper = plant.GetPositionLowerLimits(), plant.GetPositionUpperLimits()
    lower = np.where(np.isfinite(lower), lower, -np.pi)
    upper = np.where(np.isfinite(upper), upper, np.pi)
    return rng.uniform(lower, upper)


def test_forward_kinematics_and_jacobian_equal_the_plant(hand_arm):
    rng = np.random.default_rng(7)
    plant = hand_arm.plant
    context = plant.CreateDefaultContext()
    for _ in range(20):
        q = random_configuration(hand_arm, rng)
        plant.SetPositions(context, q)
        for digit in FINGER_NAMES:
            base, tip = hand_arm.base_frame(digit), hand_arm.tip_frame(digit)
            theta = q[hand_arm.digit_position_indices[digit]]
            kinematics = hand_arm.digits[digit]
            p_plant = plant.CalcPointsPositions(context, tip, np.zeros(3), base).ravel()
            np.testing.assert_allclose(kinematics.forward_kinematics(theta), p_plant, atol=1e-12)
            J_plant = plant.CalcJacobianTranslationalVelocity(
                context, JacobianWrtVariable.kQDot, tip, np.zeros(3), base, base)
            J_digit = J_plant[:, hand_arm.digit_position_indices[digit]]
            np.testing.assert_allclose(kinematics.jacobian(theta), J_digit, atol=1e-12)
            # No other joint moves the tip relative to its own base.
            others = np.setdiff1d(np.arange(plant.num_positions()), hand_arm.digit_position_indices[digit])
            assert np.abs(J_plant[:, others]).max() < 1e-12


@pytest.mark.parametrize("kind", ["finger", "thumb"])
def test_jacobian_equals_autodiff_derivative_of_forward_kinematics(kind):
    parameters = default_parameters()
    digit = (DigitKinematics.from_finger_parameters(parameters.hand.finger) if kind == "finger"
             else DigitKinematics.from_thumb_parameters(parameters.hand.thumb))
    rng = np.random.default_rng(3)
    for _ in range(10):
        theta = rng.uniform(-1.5, 1.5, 4)
        theta_ad = InitializeAutoDiff(theta).ravel()
        p_ad = digit.forward_kinematics(theta_ad)
        np.testing.assert_allclose(ExtractGradient(p_ad), digit.jacobian(theta), atol=1e-13)
        np.testing.assert_allclose(ExtractValue(p_ad).ravel(), digit.forward_kinematics(theta), atol=1e-15)
        # The AutoDiffXd Jacobian has the float value, too.
        J_ad = digit.jacobian(theta_ad)
        assert J_ad.dtype == object and isinstance(J_ad[1, 0], AutoDiffXd)
        np.testing.assert_allclose(ExtractValue(J_ad), digit.jacobian(theta), atol=1e-15)


def test_symbolic_kinematics_evaluate_to_the_float_ones():
    parameters = default_parameters()
    finger = parameters.hand.finger
    variables = [Variable(f"theta{i}") for i in range(4)]
    theta_sym = np.array([Expression(v) for v in variables])
    with np.errstate(invalid="ignore"):  # numpy's object loop checks float flags
        p_sym = finger_forward_kinematics(theta_sym, finger.link_lengths, finger.phi)
        J_sym = finger_jacobian(theta_sym, finger.link_lengths, finger.phi)
    values = np.array([0.1, 0.4, -0.2, 0.7])
    environment = dict(zip(variables, values))
    np.testing.assert_allclose(Evaluate(p_sym, environment).ravel(),
                               finger_forward_kinematics(values, finger.link_lengths, finger.phi), atol=1e-15)
    np.testing.assert_allclose(Evaluate(J_sym, environment),
                               finger_jacobian(values, finger.link_lengths, finger.phi), atol=1e-15)
    # The symbolic Jacobian is the symbolic derivative of Eq 52.
    for row in range(3):
        for column in range(4):
            derivative = p_sym[row].Differentiate(variables[column])
            assert abs(derivative.Evaluate(environment) - J_sym[row, column].Evaluate(environment)) < 1e-14


def test_batched_float_kinematics_match_one_at_a_time():
    thumb = default_parameters().hand.thumb
    theta = np.random.default_rng(0).uniform(-1, 1, (5, 3, 4))
    p = thumb_forward_kinematics(theta, thumb.link_lengths)
    J = thumb_jacobian(theta, thumb.link_lengths)
    assert p.shape == (5, 3, 3) and J.shape == (5, 3, 3, 4)
    np.testing.assert_allclose(p[2, 1], thumb_forward_kinematics(theta[2, 1], thumb.link_lengths))
    np.testing.assert_allclose(J[4, 0], thumb_jacobian(theta[4, 0], thumb.link_lengths))


def test_paper_values_at_zero():
    # Eq 52 at theta = 0: the finger lies in the y-z plane at phi from y.
    l = (0.01, 0.02, 0.03, 0.04)
    phi = 0.5236
    np.testing.assert_allclose(finger_forward_kinematics(np.zeros(4), l, phi),
                               [0.0, sum(l) * np.cos(phi), sum(l) * np.sin(phi)])
    # Eq 54 at theta = 0: the thumb lies along z.
    np.testing.assert_allclose(thumb_forward_kinematics(np.zeros(4), l), [0.0, 0.0, sum(l)])


def test_medial_plane_coordinates_invert_the_abduction():
    finger = default_parameters().hand.finger
    digit = DigitKinematics.from_finger_parameters(finger)
    theta = np.array([0.3, 0.2, 0.5, 0.4])
    theta0, y, rho = medial_plane_coordinates(digit.forward_kinematics(theta))
    medial = digit.forward_kinematics(np.array([0.0, *theta[1:]]))
    assert theta0 == pytest.approx(0.3)
    assert y == pytest.approx(medial[1]) and rho == pytest.approx(medial[2])


def test_wrong_joint_count_is_rejected():
    with pytest.raises(ValueError):
        finger_forward_kinematics(np.zeros(3), (1, 1, 1, 1), 0.5)
    with pytest.raises(ValueError):
        DigitKinematics("toe", (1, 1, 1, 1))
