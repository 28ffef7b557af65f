"""The hand's Drake systems.

- :class:`ManipulabilityReflex`: the manipulability reflex (Section 3.2,
  Eq 40-42, the computations of :mod:`drake_grasp.hand.reflex`) re-posturing
  the arm with the fingertips held on their targets.

Every system here is a float ``LeafSystem``: each wraps a float
``MultibodyPlant`` context or the max-manipulability tables of the reflex,
and the Diagrams they serve hold the float-only reflex, so they are never
converted to another scalar type (the scalar-generic maths they call are in
:mod:`drake_grasp.hand.kinematics`).
"""

from __future__ import annotations

from typing import Dict, Optional, Sequence

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from .manipulability import MaxManipulabilityModel
from .reflex import ReflexCore, ReflexParameters

__all__ = [
    "ManipulabilityReflex",
]


class ManipulabilityReflex(LeafSystem):
    """The manipulability reflex (Eq 40-42) as a ``LeafSystem``.

    Ports:
        input ``fingertip_targets`` (3 n): world positions the engaged
            fingertips hold, m (digits in the order of ``digits``).
        output ``posture`` (q of the hand/arm plant, 20): the commanded arm
            and finger joints.
        output ``manipulability`` (1 + n): M_sys and the m_i.
        output ``arm_gradient`` (4): dM_sys/dq_arm (Eq 41, corrected).
        output ``status`` (2): steps taken, settled flag.

    State: the posture (discrete), the step length alpha, the status, the
    targets at which the reflex settled and a hold flag. One periodic update
    (``parameters.period``) is one reflex step. A settled reflex keeps the
    fingertips on their targets and wakes up (alpha reset) when the targets
    have moved more than ``parameters.wake_distance`` from where it settled:
    it runs concurrently with whatever moves the contacts (the grasp
    estimator, Fig 14). :meth:`hold_posture` stops it for good: the arm is
    held, the fingers still follow their targets.

    Args:
        hand_arm: the kinematic :class:`~drake_grasp.hand.plant.HandArm`.
        models: digit name -> max-manipulability model.
        digits: the engaged digits.
        q_initial: (20,) initial posture.
        parameters: the reflex's gains (default :class:`ReflexParameters`).

    Attributes:
        core: the :class:`~drake_grasp.hand.reflex.ReflexCore` it steps with.
    """

    def __init__(self, hand_arm, models: Dict[str, MaxManipulabilityModel], digits: Sequence[str], q_initial,
                 parameters: Optional[ReflexParameters] = None):
        super().__init__()
        parameters = parameters or ReflexParameters()
        self.core = ReflexCore(hand_arm, models, digits, parameters)
        self._parameters = parameters
        n = self._num_digits = len(self.core.digits)
        num_q = hand_arm.plant.num_positions()
        if len(np.asarray(q_initial)) != num_q:
            raise ValueError(f"q_initial needs the plant's {num_q} positions")
        self._targets_port = self.DeclareVectorInputPort("fingertip_targets", 3 * n)
        self._posture = self.DeclareDiscreteState(np.asarray(q_initial, float))
        self._alpha = self.DeclareDiscreteState(np.array([parameters.step]))
        self._status = self.DeclareDiscreteState(np.zeros(2))
        self._anchor = self.DeclareDiscreteState(np.zeros(3 * n))
        self._held = self.DeclareDiscreteState(np.zeros(1))
        self._solved = self.DeclareDiscreteState(np.full(3 * n, np.nan))  # targets of the last finger IK
        self.DeclarePeriodicDiscreteUpdateEvent(parameters.period, 0.0, self._update)
        self.DeclareStateOutputPort("posture", self._posture)
        self.DeclareStateOutputPort("status", self._status)
        self.DeclareVectorOutputPort("manipulability", 1 + n, self._calc_manipulability,
                                     {self.xd_ticket(), self._targets_port.ticket()})
        self.DeclareVectorOutputPort("arm_gradient", len(hand_arm.arm_position_indices),
                                     self._calc_gradient, {self.xd_ticket(), self._targets_port.ticket()})
        self.set_name("manipulability_reflex")

    def hold_posture(self, context):
        """Stop the ascent for good in ``context`` (the reflex's own,
        mutable): the arm posture is held, the fingers keep their
        fingertips on the (possibly moving) targets."""
        context.SetDiscreteState(self._held, np.ones(1))
        status = context.get_discrete_state(self._status).value().copy()
        status[1] = 1.0
        context.SetDiscreteState(self._status, status)

    def _targets(self, context):
        return self._targets_port.Eval(context).reshape(self._num_digits, 3)

    def _evaluate(self, context):
        q = context.get_discrete_state(self._posture).value()
        return self.core.evaluate(q, self._targets(context))

    def _calc_manipulability(self, context, output: BasicVector):
        value = self._evaluate(context)
        output.SetFromVector(np.concatenate([[value.total], value.per_digit]))

    def _calc_gradient(self, context, output: BasicVector):
        output.SetFromVector(self._evaluate(context).arm_gradient)

    def _update(self, context, discrete_state):
        core, parameters = self.core, self._parameters
        status = context.get_discrete_state(self._status).value().copy()
        alpha = context.get_discrete_state(self._alpha).value()[0]
        q = context.get_discrete_state(self._posture).value()
        targets = self._targets(context)
        held = context.get_discrete_state(self._held).value()[0] > 0.5
        if status[1] > 0.5:
            anchor = context.get_discrete_state(self._anchor).value().reshape(self._num_digits, 3)
            moved = float(np.max(np.linalg.norm(targets - anchor, axis=1)))
            if held or moved <= parameters.wake_distance:
                # Settled: keep the fingertips on their targets (the
                # posture stands while they stand still).
                solved = context.get_discrete_state(self._solved).value()
                if not np.array_equal(solved, targets.reshape(-1)):
                    q_new, _ = core.solve_fingers(q, targets)
                    discrete_state.get_mutable_vector(self._posture).SetFromVector(q_new)
                    discrete_state.get_mutable_vector(self._solved).SetFromVector(targets.reshape(-1))
                return
            status[1], alpha = 0.0, parameters.step  # the contacts moved: wake up
        q_new, alpha_new, _, _, length = core.step(q, alpha, targets)
        q_new, _ = core.solve_fingers(q_new, targets)
        status[0] += 1
        if alpha_new < parameters.min_step or length < parameters.min_step:
            status[1] = 1.0
            discrete_state.get_mutable_vector(self._anchor).SetFromVector(targets.reshape(-1))
        discrete_state.get_mutable_vector(self._posture).SetFromVector(q_new)
        discrete_state.get_mutable_vector(self._alpha).SetFromVector([alpha_new])
        discrete_state.get_mutable_vector(self._status).SetFromVector(status)
        discrete_state.get_mutable_vector(self._solved).SetFromVector(targets.reshape(-1))
