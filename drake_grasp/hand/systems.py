"""The manipulability reflex (Section 3.2, Eq 40-42) as a Drake system.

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
* the step is Eq 42, ``Delta theta = K_m dM_sys/d theta``, with the
  normalized gain ``K_m = alpha / |dM_sys/d theta|`` (a step of length
  alpha whatever the gradient's size, "normalized gain to improve
  performance where the gradient gets shallow"); alpha grows after a step
  that raised M_sys and is halved after one that would not have (the step
  is then not taken), so the reflex settles;
* the finger joints follow from inverse kinematics that keeps each fingertip
  on its target while preferring the max-manipulability configuration: the
  stored configuration of the model's cell, refined by Newton steps with the
  Appendix C Jacobian (:func:`digit_inverse_kinematics`).

The reflex holds a MaxManipulabilityModel (a table with a B-spline lookup)
and a float MultibodyPlant for its Jacobians, so it is a float-only
``LeafSystem``; the Appendix C kinematics and the index it calls are
scalar-generic and tested for every scalar.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Dict, Optional, Sequence, Tuple

import numpy as np

from .kinematics import DigitKinematics, medial_plane_coordinates
from .manipulability import MaxManipulabilityModel, load_or_build_max_manipulability_model

__all__ = [
    "digit_inverse_kinematics",
    "ReflexParameters",
    "SystemManipulability",
    "system_manipulability",
    "arm_posture_step",
    "ManipulabilityReflex",
    "load_models",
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


@dataclass(frozen=True)
class ReflexParameters:
    """Gains of the manipulability reflex (Eq 42).

    Attributes:
        step: initial step length alpha of the normalized gain, rad.
        max_step: largest alpha, rad.
        min_step: the reflex holds once alpha falls below this, rad.
        growth: factor on alpha after a successful step.
        ik_tolerance: m, a step whose fingertip inverse kinematics misses a
            target by more than this is not taken.
        period: s, time between two reflex steps (one discrete update).
        active_arm_joints: which arm joints (waist, shoulder, elbow, wrist)
            the reflex moves; the others are held.
    """

    step: float = 0.01
    max_step: float = 0.05
    min_step: float = 1e-4
    growth: float = 1.5
    ik_tolerance: float = 1e-6
    period: float = 0.02
    active_arm_joints: Tuple[bool, bool, bool, bool] = (True, True, True, True)

    def __post_init__(self):
        for name in ("step", "max_step", "min_step", "ik_tolerance", "period"):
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


class _ReflexCore:
    """The float computations of the reflex, shared by the system and scripts."""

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
        q = np.array(q, float)
        self.hand_arm.plant.SetPositions(self.context, q)
        worst = 0.0
        for k, digit in enumerate(self.digits):
            p_F = self.hand_arm.points_in_digit_frame(self.context, digit, targets[k])
            theta, residual = digit_inverse_kinematics(self.hand_arm.digits[digit], self.models[digit], p_F)
            q[self.hand_arm.digit_position_indices[digit]] = theta
            worst = max(worst, residual)
        self.hand_arm.plant.SetPositions(self.context, q)
        return q, worst

    def step(self, q, alpha, targets):
        """One reflex step: (q_new, alpha_new, accepted, M_sys before)."""
        current = self.evaluate(q, targets)
        arm = self.hand_arm.arm_position_indices
        trial = np.array(q, float)
        gradient = current.arm_gradient * np.asarray(self.parameters.active_arm_joints, float)
        trial[arm] = np.clip(q[arm] + arm_posture_step(gradient, alpha), self.lower[arm], self.upper[arm])
        trial, residual = self.solve_fingers(trial, targets)
        after = self.evaluate(trial, targets)
        if after.total > current.total and residual <= self.parameters.ik_tolerance:
            return trial, min(alpha * self.parameters.growth, self.parameters.max_step), True, current
        return np.array(q, float), alpha / 2, False, current


def ManipulabilityReflex(hand_arm, models: Dict[str, MaxManipulabilityModel], digits: Sequence[str],
                         q_initial, parameters: Optional[ReflexParameters] = None):
    """The manipulability reflex (Eq 40-42) as a ``LeafSystem``.

    Ports:
        input ``fingertip_targets`` (3 n): world positions the engaged
            fingertips hold, m (digits in the order of ``digits``).
        output ``posture`` (q of the hand/arm plant, 20): the commanded arm
            and finger joints.
        output ``manipulability`` (1 + n): M_sys and the m_i.
        output ``arm_gradient`` (4): dM_sys/dq_arm (Eq 41, corrected).
        output ``status`` (2): steps taken, settled flag.

    State: the posture (discrete), the step length alpha and the status.
    One periodic update (``parameters.period``) is one reflex step.
    """
    from pydrake.systems.framework import BasicVector, LeafSystem

    parameters = parameters or ReflexParameters()
    core = _ReflexCore(hand_arm, models, digits, parameters)
    n = len(core.digits)
    num_q = hand_arm.plant.num_positions()

    class _ManipulabilityReflex(LeafSystem):
        def __init__(self):
            super().__init__()
            self.core = core
            self._targets_port = self.DeclareVectorInputPort("fingertip_targets", 3 * n)
            self._posture = self.DeclareDiscreteState(np.asarray(q_initial, float))
            self._alpha = self.DeclareDiscreteState(np.array([parameters.step]))
            self._status = self.DeclareDiscreteState(np.zeros(2))
            self.DeclarePeriodicDiscreteUpdateEvent(parameters.period, 0.0, self._update)
            self.DeclareStateOutputPort("posture", self._posture)
            self.DeclareStateOutputPort("status", self._status)
            self.DeclareVectorOutputPort("manipulability", 1 + n, self._calc_manipulability,
                                         {self.xd_ticket(), self._targets_port.ticket()})
            self.DeclareVectorOutputPort("arm_gradient", len(hand_arm.arm_position_indices),
                                         self._calc_gradient, {self.xd_ticket(), self._targets_port.ticket()})

        def _targets(self, context):
            return self._targets_port.Eval(context).reshape(n, 3)

        def _evaluate(self, context):
            q = context.get_discrete_state(self._posture).value()
            return core.evaluate(q, self._targets(context))

        def _calc_manipulability(self, context, output: BasicVector):
            value = self._evaluate(context)
            output.SetFromVector(np.concatenate([[value.total], value.per_digit]))

        def _calc_gradient(self, context, output: BasicVector):
            output.SetFromVector(self._evaluate(context).arm_gradient)

        def _update(self, context, discrete_state):
            status = context.get_discrete_state(self._status).value().copy()
            alpha = context.get_discrete_state(self._alpha).value()[0]
            q = context.get_discrete_state(self._posture).value()
            targets = self._targets(context)
            if status[1] > 0.5:
                # Settled: keep the fingertips on their (possibly moving) targets.
                q_new, _ = core.solve_fingers(q, targets)
                discrete_state.get_mutable_vector(self._posture).SetFromVector(q_new)
                return
            q_new, alpha_new, _, _ = core.step(q, alpha, targets)
            q_new, _ = core.solve_fingers(q_new, targets)
            status[0] += 1
            if alpha_new < parameters.min_step:
                status[1] = 1.0
            discrete_state.get_mutable_vector(self._posture).SetFromVector(q_new)
            discrete_state.get_mutable_vector(self._alpha).SetFromVector([alpha_new])
            discrete_state.get_mutable_vector(self._status).SetFromVector(status)

    system = _ManipulabilityReflex()
    system.set_name("manipulability_reflex")
    assert num_q == len(np.asarray(q_initial))
    return system
