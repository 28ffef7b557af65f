"""The manipulability reflex (Section 3.2, Eq 40-42): M_sys, its arm gradient and the reflex step.

The reflex re-postures the arm while the fingertips stay where they touch:

* the system manipulability is M_sys = sum_i m_i over the engaged digits
  (Section 3.2.2), m_i the smoothed max-manipulability model (Fig 11) at the
  fingertip position x_i in digit i's coordinates;
* its gradient with respect to the arm joints with the fingertips held fixed
  in the world (Eq 40-41) goes through the plant:
  ``dM_sys/dq_arm = sum_i (dm_i/dx_i) (dx_i/dq_arm)`` with
  ``dx_i/dq_arm = R_FW ([r]x J_w - J_v)`` from the spatial-velocity Jacobian of
  finger frame F_i (:meth:`HandArm.held_point_arm_jacobian`). The printed
  Eq 41 keeps only ``f_i R_w dX_i/d theta``, the motion of the finger
  frame's origin: it leaves out the rotation of the finger frame
  (``[r]x J_w``) and, since the fingertip is held while the frame moves,
  has the sign of the origin's motion rather than of the fingertip's motion
  relative to the frame. Both are corrected here and checked against finite
  differences;
* the step is Eq 42, ``Delta theta = K_m dM_sys/d theta``, with one of two
  normalized gains (``ReflexParameters.ascent``):

  - "gradient": the scalar ``K_m = alpha / |dM_sys/d theta|`` (a step of
    length alpha whatever the gradient's size, "normalized gain to improve
    performance where the gradient gets shallow");
  - "newton" (default): the matrix ``K_m = (-H + lambda I)^-1``, H the
    Hessian of M_sys in the arm joints (forward differences of the analytic
    gradient) and lambda the smallest shift that makes ``-H + lambda I``
    positive definite (Levenberg-Marquardt), the step cut to length alpha.
    The gradient is normalized by the curvature, not only by its length:
    M_sys with the fingertips held has a long, narrow ridge in the arm's
    joint space (on the inclined plane of Fig 12-13 it runs towards the
    stretched elbow, where the hand's reach ends), on which the scalar gain
    zig-zags and crawls (45 deg -> 21 deg of palm-plane angle in 3000 steps)
    while the curvature-normalized step follows it to the maximum in about
    50 steps;

  alpha (a trust radius) grows after a step that raised M_sys and is halved
  after one that would not have (the step is then not taken); the reflex
  settles when alpha, or the Newton step itself, falls below ``min_step``;
* the finger joints follow from inverse kinematics that keeps each fingertip
  on its target while preferring the max-manipulability configuration: the
  stored configuration of the model's cell, refined by Newton steps with the
  Appendix C Jacobian (:func:`digit_inverse_kinematics`).

The computations are float (:class:`ReflexCore`: a MaxManipulabilityModel,
a table with a B-spline lookup, and a float MultibodyPlant for the
Jacobians); the Appendix C kinematics and the index they call are
scalar-generic and tested for every scalar. The reflex as a Drake system is
:class:`drake_grasp.hand.hand_systems.ManipulabilityReflex`; :func:`preshape` puts
the fingertips where M_sys is largest on a plane in front of the palm, the
start of the inclined-plane scenario and of the grasp in the loop.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Dict, Optional, Sequence, Tuple

import numpy as np

from drake_grasp.hand.kinematics import DigitKinematics, medial_plane_coordinates
from drake_grasp.hand.manipulability import MaxManipulabilityModel, load_or_build_max_manipulability_model
from drake_grasp.hand.model_files import digit_base_pose
from drake_grasp.hand.parameters import FINGER_NAMES

__all__ = [
    "digit_inverse_kinematics",
    "ReflexParameters",
    "ReflexCore",
    "SystemManipulability",
    "system_manipulability",
    "arm_posture_step",
    "curvature_normalized_step",
    "ASCENTS",
    "load_models",
    "preshape",
    "ModelPlane",
    "model_plane",
    "level_thumb_mount_angle",
    "plane_pitch_in_palm",
]


def load_models(hand_arm, parameters=None) -> Dict[str, MaxManipulabilityModel]:
    """Max-manipulability models of every digit of ``hand_arm`` (cached)."""
    parameters = parameters or hand_arm.parameters.manipulability
    by_kind = {}
    models = {}
    for name, digit in hand_arm.digits.items():
        if digit.kind not in by_kind:
            by_kind[digit.kind] = load_or_build_max_manipulability_model(digit, parameters)
        models[name] = by_kind[digit.kind]
    return models


def digit_inverse_kinematics(digit: DigitKinematics, model: Optional[MaxManipulabilityModel], p_F,
                             theta_guess=None, tolerance: float = 1e-10, max_iterations: int = 30):
    """Joint angles that put the fingertip at ``p_F`` (digit frame), preferring
    the max-manipulability configuration.

    The start is the configuration the model stores for the cell of p_F
    (theta0 from :func:`medial_plane_coordinates`), or ``theta_guess``;
    Newton steps with the pseudoinverse of the Appendix C Jacobian (Eq 53 /
    Eq 55) take the minimum-norm correction from there, within the joint
    limits.

    Args:
        digit: the digit's kinematics.
        model: its max-manipulability model (or None to start at the guess).
        p_F: (3,) target in the digit frame, m.
        theta_guess: (4,) start used when ``model`` is None.

    Returns:
        (theta (4,), residual m): the joint angles and |p(theta) - p_F|.
    """
    p_F = np.asarray(p_F, float)
    if model is not None:
        theta0, y, rho = medial_plane_coordinates(p_F)
        theta = np.array([theta0, *model.stored_configuration(y, rho)])
    else:
        theta = np.zeros(4) if theta_guess is None else np.asarray(theta_guess, float).copy()
    theta = digit.clip(theta)
    residual = np.inf
    for _ in range(max_iterations):
        error = p_F - digit.forward_kinematics(theta)
        residual = float(np.linalg.norm(error))
        if residual < tolerance:
            break
        J = digit.jacobian(theta)
        # Damped least squares: well behaved near the workspace boundary.
        damping = 1e-8
        step = J.T @ np.linalg.solve(J @ J.T + damping * np.eye(3), error)
        theta = digit.clip(theta + step)
    error = p_F - digit.forward_kinematics(theta)
    return theta, float(np.linalg.norm(error))


#: The gains of Eq 42 the reflex can use (see the module docstring).
ASCENTS = ("newton", "gradient")


@dataclass(frozen=True)
class ReflexParameters:
    """Gains of the manipulability reflex (Eq 42).

    Attributes:
        step: initial step length alpha of the normalized gain, rad.
        max_step: largest alpha, rad.
        min_step: the reflex holds once alpha (or the Newton step) falls
            below this, rad.
        growth: factor on alpha after a successful step.
        ik_tolerance: m, a step whose fingertip inverse kinematics misses a
            target by more than this is not taken.
        period: s, time between two reflex steps (one discrete update).
        active_arm_joints: which arm joints (waist, shoulder, elbow, wrist)
            the reflex moves; the others are held.
        ascent: "newton" (curvature-normalized gain) or "gradient" (the
            scalar normalized gain), :data:`ASCENTS`.
        wake_distance: m, a settled reflex steps again once a fingertip
            target has moved this far from where it settled.
        hessian_step: rad, the forward-difference step of the Hessian.
        regularization: the Levenberg-Marquardt shift beyond positive
            definiteness, relative to the largest curvature.
    """

    step: float = 0.01
    max_step: float = 0.05
    min_step: float = 1e-4
    growth: float = 1.5
    ik_tolerance: float = 1e-6
    period: float = 0.02
    active_arm_joints: Tuple[bool, bool, bool, bool] = (True, True, True, True)
    ascent: str = "newton"
    hessian_step: float = 1e-6
    regularization: float = 1e-9
    wake_distance: float = 0.001

    def __post_init__(self):
        if self.ascent not in ASCENTS:
            raise ValueError(f"ReflexParameters.ascent must be one of {ASCENTS}, got {self.ascent!r}")
        for name in ("step", "max_step", "min_step", "ik_tolerance", "period", "hessian_step", "regularization",
                     "wake_distance"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0):
                raise ValueError(f"ReflexParameters.{name} must be positive, got {value!r}")
        if self.growth < 1:
            raise ValueError("ReflexParameters.growth must be >= 1")
        if len(self.active_arm_joints) != 4 or not any(self.active_arm_joints):
            raise ValueError("ReflexParameters.active_arm_joints needs four flags, one of them set")


@dataclass
class SystemManipulability:
    """M_sys, the m_i and dM_sys/dq_arm at one arm posture."""

    total: float
    per_digit: np.ndarray
    arm_gradient: np.ndarray
    fingertips_in_digit_frames: np.ndarray


def system_manipulability(hand_arm, context, models: Dict[str, MaxManipulabilityModel],
                          digits: Sequence[str], p_W_targets) -> SystemManipulability:
    """M_sys = sum_i m_i (Section 3.2.2) and its arm gradient, Eq 40-41
    (with the rotation of the finger frames, see the module docstring).

    Args:
        hand_arm: :class:`~drake_grasp.hand.plant.HandArm`.
        context: its plant context holding the arm posture.
        models: digit name -> max-manipulability model.
        digits: the engaged digits.
        p_W_targets: (n, 3) fingertip positions held fixed in the world, m.
    """
    p_W_targets = np.asarray(p_W_targets, float).reshape(len(digits), 3)
    m = np.zeros(len(digits))
    gradient = np.zeros(len(hand_arm.arm_position_indices))
    points = np.zeros((len(digits), 3))
    for k, digit in enumerate(digits):
        x = hand_arm.points_in_digit_frame(context, digit, p_W_targets[k])
        value, dm_dx = models[digit].spatial_value_and_gradient(x)
        m[k] = float(value)
        points[k] = x
        # dM_sys/dm_i = 1 (the composition of Section 3.2.2).
        gradient += dm_dx @ hand_arm.held_point_arm_jacobian(context, digit, p_W_targets[k])
    return SystemManipulability(float(m.sum()), m, gradient, points)


def arm_posture_step(gradient, step: float):
    """Eq 42 with the normalized gain K_m = step / |dM_sys/dtheta|."""
    gradient = np.asarray(gradient, float)
    norm = float(np.linalg.norm(gradient))
    if norm == 0.0:
        return np.zeros_like(gradient)
    return (step / norm) * gradient


def curvature_normalized_step(gradient, hessian, radius: float, regularization: float = 1e-9):
    """Eq 42 with a curvature-normalized gain: ``Delta theta = (-H + lambda
    I)^-1 dM_sys/d theta``, cut to length ``radius``.

    lambda is the smallest shift that makes ``-H + lambda I`` positive
    definite, plus ``regularization`` times the largest curvature
    (Levenberg-Marquardt): on a concave M_sys this is the Newton step, and
    along a direction of positive curvature it is a step of length ``radius``.

    Args:
        gradient: (k,) dM_sys/d theta.
        hessian: (k, k) d^2 M_sys / d theta^2 (symmetrized here).
        radius: largest step length, rad.
        regularization: relative shift (> 0).

    Returns:
        (k,) step, rad; zero for a zero gradient.
    """
    gradient = np.asarray(gradient, float)
    if not np.any(gradient):
        return np.zeros_like(gradient)
    negative = -0.5 * (np.asarray(hessian, float) + np.asarray(hessian, float).T)
    curvatures = np.linalg.eigvalsh(negative)
    scale = max(float(np.max(np.abs(curvatures))), np.finfo(float).tiny)
    shift = max(0.0, -float(curvatures[0])) + regularization * scale
    step = np.linalg.solve(negative + shift * np.eye(len(gradient)), gradient)
    length = float(np.linalg.norm(step))
    return step * (radius / length) if length > radius else step


class ReflexCore:
    """The float computations of the reflex for the engaged ``digits``: M_sys
    and its arm gradient at a posture (:meth:`evaluate`), the fingertip
    inverse kinematics (:meth:`solve_fingers`) and one step of Eq 42
    (:meth:`step`); shared by :class:`~drake_grasp.hand.hand_systems.ManipulabilityReflex`,
    the scenarios and the grasp in the loop."""

    def __init__(self, hand_arm, models, digits, parameters: ReflexParameters):
        self.hand_arm = hand_arm
        self.models = models
        self.digits = tuple(digits)
        self.parameters = parameters
        self.context = hand_arm.plant.CreateDefaultContext()
        plant = hand_arm.plant
        self.lower = plant.GetPositionLowerLimits()
        self.upper = plant.GetPositionUpperLimits()

    def set_arm(self, q_arm, q=None):
        q = np.array(self.hand_arm.plant.GetPositions(self.context) if q is None else q, float)
        q[self.hand_arm.arm_position_indices] = q_arm
        self.hand_arm.plant.SetPositions(self.context, q)
        return q

    def evaluate(self, q, targets) -> SystemManipulability:
        self.hand_arm.plant.SetPositions(self.context, q)
        return system_manipulability(self.hand_arm, self.context, self.models, self.digits, targets)

    def solve_fingers(self, q, targets):
        """q with the engaged digits' joints from the fingertip IK; the worst
        residual (m)."""
        q, residuals = self.solve_each_finger(q, targets)
        return q, max([0.0, *residuals])

    def solve_each_finger(self, q, targets):
        """q with the engaged digits' joints from the fingertip IK, the arm
        held at q's; each engaged digit's residual |p - target| (n,), m."""
        q = np.array(q, float)
        self.hand_arm.plant.SetPositions(self.context, q)
        residuals = np.zeros(len(self.digits))
        for k, digit in enumerate(self.digits):
            p_F = self.hand_arm.points_in_digit_frame(self.context, digit, targets[k])
            theta, residuals[k] = digit_inverse_kinematics(self.hand_arm.digits[digit], self.models[digit], p_F)
            q[self.hand_arm.digit_position_indices[digit]] = theta
        self.hand_arm.plant.SetPositions(self.context, q)
        return q, residuals

    def arm_hessian(self, q, targets, gradient):
        """(k, k) Hessian of M_sys in the active arm joints (fingertips held):
        forward differences of the analytic gradient ``gradient`` at q."""
        arm = self.hand_arm.arm_position_indices
        active = np.flatnonzero(self.parameters.active_arm_joints)
        h = self.parameters.hessian_step
        hessian = np.zeros((len(active), len(active)))
        for column, j in enumerate(active):
            shifted = np.array(q, float)
            shifted[arm[j]] += h
            hessian[:, column] = (self.evaluate(shifted, targets).arm_gradient[active] - gradient[active]) / h
        return hessian

    def direction(self, q, alpha, targets, current):
        """The arm step of Eq 42 with the chosen gain, (4,) rad."""
        mask = np.asarray(self.parameters.active_arm_joints, bool)
        if self.parameters.ascent == "gradient":
            return arm_posture_step(current.arm_gradient * mask, alpha)
        step = np.zeros(len(mask))
        step[mask] = curvature_normalized_step(current.arm_gradient[mask],
                                               self.arm_hessian(q, targets, current.arm_gradient),
                                               alpha, self.parameters.regularization)
        return step

    def step(self, q, alpha, targets):
        """One reflex step: (q_new, alpha_new, accepted, M_sys before, step length)."""
        current = self.evaluate(q, targets)
        arm = self.hand_arm.arm_position_indices
        trial = np.array(q, float)
        step = self.direction(q, alpha, targets, current)
        trial[arm] = np.clip(q[arm] + step, self.lower[arm], self.upper[arm])
        trial, residual = self.solve_fingers(trial, targets)
        after = self.evaluate(trial, targets)
        length = float(np.linalg.norm(step))
        if after.total > current.total and residual <= self.parameters.ik_tolerance:
            return trial, min(alpha * self.parameters.growth, self.parameters.max_step), True, current, length
        return np.array(q, float), alpha / 2, False, current, length


def preshape(hand_arm, models, digits: Sequence[str] = FINGER_NAMES, step: float = 0.001):
    """Fingertip positions on a plane normal to the approach axis x_H that
    maximize M_sys: each digit takes the best point of its medial plane
    (theta0 = 0) on the plane x_H = d, and d maximizes the sum.

    Returns:
        (d (m, in front of the palm frame origin), p_H (n, 3) fingertip
        positions in the palm frame, m_i (n,)).
    """
    candidates = []
    for digit in digits:
        model = models[digit]
        reachable = np.isfinite(model.index)
        configuration = model.configuration[reachable]
        theta = np.concatenate([np.zeros((len(configuration), 1)), configuration], axis=1)
        # The point each stored configuration reaches (inside its cell).
        medial = hand_arm.digits[digit].forward_kinematics(theta)
        value = model.value_and_gradient(medial[:, 1], medial[:, 2])[0]
        p_HF, R_HF = digit_base_pose(hand_arm.parameters, digit)
        p_H = p_HF + medial @ R_HF.T
        candidates.append((p_H, value))
    lows = max(c[0][:, 0].min() for c in candidates)
    highs = min(c[0][:, 0].max() for c in candidates)
    best = (-np.inf, None, None, None)
    for d in np.arange(lows, highs, step):
        total, points, values = 0.0, [], []
        for p_H, value in candidates:
            on_plane = np.abs(p_H[:, 0] - d) <= step
            if not np.any(on_plane):
                total = -np.inf
                break
            k = np.argmax(np.where(on_plane, value, -np.inf))
            total += value[k]
            points.append(p_H[k])
            values.append(value[k])
        if total > best[0]:
            best = (total, d, np.array(points), np.array(values))
    return best[1], best[2], best[3]


@dataclass
class ModelPlane:
    """The hand's model plane: the plane, in the palm frame H, on which the
    engaged fingertips can all sit at their digits' max-manipulability
    points, where M_sys = sum_i m_i (Section 3.2.2) is largest.

    Attributes:
        normal: (3,) unit normal in H, away from the palm (x_H . normal > 0);
            it has no y_H component (the plane contains the lateral axis
            y_H, along which the fingers are spread).
        offset: m, normal . p_H on the plane.
        tilt: rad, the angle of ``normal`` from x_H towards z_H (0 when the
            model plane is parallel to the palm).
        points: (n, 3) the digits' max-manipulability points in H, m.
        m: (n,) the smoothed index there (its largest value, m_i max).
        residual: m, the largest distance of a point from the plane.
    """

    normal: np.ndarray
    offset: float
    tilt: float
    points: np.ndarray
    m: np.ndarray
    residual: float

    @property
    def m_sys(self) -> float:
        """M_sys with every fingertip at its max-manipulability point: the
        largest M_sys of these digits."""
        return float(self.m.sum())


def model_plane(parameters, models: Dict[str, MaxManipulabilityModel],
                digits: Sequence[str] = FINGER_NAMES) -> ModelPlane:
    """The plane of the hand's largest system manipulability (Fig 11, Section
    3.2.2): each digit's max-manipulability point (the smoothed field's
    maximum in its medial plane, theta0 = 0), in the palm frame, and the
    plane through them that contains y_H (a total-least-squares line through
    the points in the x_H-z_H plane, the plane of the digits' medial planes).

    With the fingertips held on a plane, the reflex can reach
    M_sys = :attr:`ModelPlane.m_sys` only when the plane is this plane in the
    palm's frame: "registration" of an observed plane with the hand's model
    plane is :func:`plane_pitch_in_palm` - ``tilt`` = 0.
    :func:`preshape` instead puts the fingertips on a plane normal to x_H.

    Args:
        parameters: :class:`~drake_grasp.hand.parameters.HandArmParameters`.
        models: digit name -> max-manipulability model.
        digits: the engaged digits (at least two with different points in the
            x_H-z_H plane, e.g. a finger and the thumb).

    Raises:
        ValueError: when the digits' points do not define a line in the
            x_H-z_H plane.
    """
    points, values = [], []
    for digit in digits:
        y, rho, value = models[digit].maximum()
        p_HF, R_HF = digit_base_pose(parameters, digit)
        points.append(p_HF + R_HF @ np.array([0.0, y, rho]))
        values.append(value)
    points = np.array(points)
    section = points[:, [0, 2]]
    centred = section - section.mean(axis=0)
    _, singular, vt = np.linalg.svd(centred)
    if len(singular) == 0 or singular[0] < 1e-9:
        raise ValueError(f"model_plane: the digits {tuple(digits)} have their max-manipulability points at one "
                         "place in the x_H-z_H plane; engage the thumb and a finger")
    along = vt[0]
    normal = np.array([along[1], 0.0, -along[0]])
    normal = normal if normal[0] > 0 else -normal
    normal[1] = 0.0
    offset = float(np.mean(points @ normal))
    residual = float(np.max(np.abs(points @ normal - offset)))
    return ModelPlane(normal, offset, math.atan2(normal[2], normal[0]), points, np.array(values), residual)


def level_thumb_mount_angle(parameters, models: Dict[str, MaxManipulabilityModel],
                            digits: Sequence[str] = FINGER_NAMES, bracket=(-math.pi / 3, -math.pi / 36)) -> float:
    """The thumb's mount angle (``HandParameters.thumb_mount_angle``, rad) at
    which the hand's model plane is parallel to the palm (tilt 0): the
    thumb's max-manipulability point on the plane normal to x_H through the
    fingers'. A hand so built is registered with its model plane when its
    palm faces the plane (the reading of Fig 13 with a palm-plane angle of 0).

    Args:
        parameters: the hand/arm parameters the other numbers come from.
        models: digit name -> max-manipulability model (they depend on the
            digits' kinematics, not on their mounts).
        digits: the engaged digits (the thumb among them).
        bracket: (low, high) rad, mount angles of opposite tilts.
    """
    from dataclasses import replace

    from scipy.optimize import brentq

    def tilt(angle):
        hand = replace(parameters.hand, thumb_mount_angle=float(angle))
        return model_plane(replace(parameters, hand=hand), models, digits).tilt

    return float(brentq(tilt, *bracket, xtol=1e-12))


def plane_pitch_in_palm(R_WH, normal_W) -> float:
    """The direction into an observed plane in the palm frame, as the angle
    (rad) from x_H towards z_H of its projection on the x_H-z_H plane: 0 when
    the palm faces the plane, ``ModelPlane.tilt`` in registration with the
    hand's model plane.

    Args:
        R_WH: (3, 3) orientation of the palm frame in the world.
        normal_W: (3,) the plane's normal in the world, towards the hand.
    """
    into = np.asarray(R_WH, float).T @ -np.asarray(normal_W, float)
    return math.atan2(float(into[2]), float(into[0]))
