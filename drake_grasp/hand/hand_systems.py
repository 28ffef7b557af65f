"""The hand's Drake systems.

- :class:`ManipulabilityReflex`: the manipulability reflex (Section 3.2,
  Eq 40-42, the computations of :mod:`drake_grasp.hand.reflex`) re-posturing
  the arm with the fingertips held on their targets;
- :class:`ContactMeasurement`: the contact configuration read back from the
  plant (each engaged fingertip projected on the object, in its plane or in
  space);
- :class:`FingertipTargets`: where the fingertips go for the commanded
  contact configuration (Fig 14), with a stand-off while the estimator runs
  and squeezed once the grasp is formed;
- :class:`PerturbationSchedule`: the perturbation wrenches of the hold test
  as externally applied spatial forces on the object.

Every system here is a float ``LeafSystem``, not a ``TemplateSystem``: the
reflex looks up max-manipulability tables and queries a float plant, the
contact measurement and the fingertip targets evaluate a float plant context
and the piecewise contact geometry of :mod:`drake_grasp.hand.contact_geometry`,
the perturbation schedule switches constant wrenches; the Diagrams they serve
hold the float-only reflex and are never converted to another scalar type.
The hand's scalar-generic maths are the Appendix C kinematics
(:mod:`drake_grasp.hand.kinematics`) and the manipulability index.
"""

from __future__ import annotations

from typing import Dict, Optional, Sequence, Tuple

import math

import numpy as np
from pydrake.common.containers import namedview
from pydrake.common.eigen_geometry import Quaternion
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.plant import ExternallyAppliedSpatialForce
from pydrake.systems.framework import BasicVector, LeafSystem

from drake_grasp.hand.contact_geometry import (contact_coordinates, fingertip_centres, flat_configuration,
                               relocation_waypoint)
from drake_grasp.hand.manipulability import MaxManipulabilityModel
from drake_grasp.hand.reflex import ReflexCore, ReflexParameters
from drake_grasp.systems.behaviour_systems import ContactMotion

__all__ = [
    "ContactMeasurement",
    "FingertipTargets",
    "ManipulabilityReflex",
    "PerturbationSchedule",
    "PerturbationState",
    "ReflexStatus",
    "RelocationMotion",
    "free_body_transform",
]

#: The reflex's ``status`` (a discrete state group and its output): the steps taken and the
#: settled flag (1 once settled, else 0).
ReflexStatus = namedview("ReflexStatus", ["steps", "settled"])

#: The fingertip targets' motion state of a relocation: the relocations seen, the in-motion
#: flag (1 from a relocation until the moved fingertips have arrived, else 0; the ``paused``
#: output) and the time since the motion began, s.
RelocationMotion = namedview("RelocationMotion", ["relocations_seen", "in_motion", "elapsed"])

#: The perturbation schedule's state: its start time, s (inf: not started), and the index of
#: the active perturbation (-1: none).
PerturbationState = namedview("PerturbationState", ["start_time", "active"])


def free_body_transform(q_free) -> RigidTransform:
    """X_WB of a free body from its positions in the plant, ``q_free`` (7,): the unit
    quaternion (w, x, y, z) of R_WB, normalized here, then p_WB, m (the order of
    ``MultibodyPlant.GetPositions(context, model_instance)`` for a model instance that is
    one free body)."""
    q_free = np.asarray(q_free)
    quaternion = q_free[:4]
    return RigidTransform(Quaternion(quaternion / np.linalg.norm(quaternion)), q_free[4:])


class ManipulabilityReflex(LeafSystem):
    """The manipulability reflex (Eq 40-42) as a ``LeafSystem``.

    Ports:
        input ``fingertip_targets`` (3 n): world positions the engaged
            fingertips hold, m (digits in the order of ``digits``).
        output ``posture`` (q of the hand/arm plant, 20): the commanded arm
            and finger joints.
        output ``manipulability`` (1 + n): M_sys and the m_i.
        output ``arm_gradient`` (4): dM_sys/dq_arm (Eq 41, corrected).
        output ``status`` (:data:`ReflexStatus`): steps taken, settled flag.

    State: the posture (discrete), the step length alpha, the status
    (:data:`ReflexStatus`), the targets at which the reflex settled and the
    targets of the last finger IK; a hold flag (abstract, a ``bool``, set by
    :meth:`hold_posture`). One periodic update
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
        self._status = self.DeclareDiscreteState(np.zeros(len(ReflexStatus.get_fields())))
        self._anchor = self.DeclareDiscreteState(np.zeros(3 * n))
        self._held = self.DeclareAbstractState(AbstractValue.Make(False))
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
        context.SetAbstractState(self._held, True)
        status = ReflexStatus(context.get_discrete_state(self._status).value().copy())
        status.settled = True
        context.SetDiscreteState(self._status, status[:])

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
        status = ReflexStatus(context.get_discrete_state(self._status).value().copy())
        alpha = context.get_discrete_state(self._alpha).value()[0]
        q = context.get_discrete_state(self._posture).value()
        targets = self._targets(context)
        held = context.get_abstract_state(self._held).get_value()
        if status.settled:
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
            status.settled, alpha = False, parameters.step  # the contacts moved: wake up
        q_new, alpha_new, _, _, length = core.step(q, alpha, targets)
        q_new, _ = core.solve_fingers(q_new, targets)
        status.steps += 1
        if alpha_new < parameters.min_step or length < parameters.min_step:
            status.settled = True
            discrete_state.get_mutable_vector(self._anchor).SetFromVector(targets.reshape(-1))
        discrete_state.get_mutable_vector(self._posture).SetFromVector(q_new)
        discrete_state.get_mutable_vector(self._alpha).SetFromVector([alpha_new])
        discrete_state.get_mutable_vector(self._status).SetFromVector(status[:])
        discrete_state.get_mutable_vector(self._solved).SetFromVector(targets.reshape(-1))


class ContactMeasurement(LeafSystem):
    """The contact configuration read back from the plant: each engaged
    fingertip (the centre of its sphere) projected on the object
    (:meth:`~drake_grasp.geometry.convex_object.ConvexObject.nearest_surface_point`:
    the nearest surface point and the coordinates of the ray from the
    centroid through it -- in the object's plane for a planar object, the
    polar angle about the area centroid; on a solid, the direction angles
    ``(theta, phi)`` about the volume centroid, facet by facet).

    Ports:
        input ``plant_state``: the plant's positions and velocities.
        output ``psi_measured`` (n d): the contact configuration, rad
            (:func:`~drake_grasp.hand.contact_geometry.flat_configuration`).
        output ``fingertips_in_object`` (3 n): the fingertip centres in the
            object frame, m.

    Args:
        plant: the finalized ``MultibodyPlant`` (float).
        object_body: the object's body in it.
        obj: the object (:class:`~drake_grasp.geometry.convex_object.ConvexObject`).
        tip_frames: the engaged fingertips' frames, in contact order.
    """

    def __init__(self, plant, object_body, obj, tip_frames: Sequence):
        super().__init__()
        n = len(tip_frames)
        self._plant = plant
        self._object_frame = object_body.body_frame()
        self._object = obj
        self._tip_frames = tuple(tip_frames)
        self._context = plant.CreateDefaultContext()
        self._state = self.DeclareVectorInputPort("plant_state", plant.num_multibody_states())
        self.DeclareVectorOutputPort("psi_measured", n * obj.coordinate_dim, self._calc_psi)
        self.DeclareVectorOutputPort("fingertips_in_object", 3 * n, self._calc_points)
        self.set_name("contact_measurement")

    def _points(self, context):
        plant = self._plant
        plant.SetPositionsAndVelocities(self._context, self._state.Eval(context))
        return np.array([plant.CalcPointsPositions(self._context, tip, np.zeros(3), self._object_frame).ravel()
                         for tip in self._tip_frames])

    def _calc_psi(self, context, output):
        obj = self._object
        _, coordinates = obj.nearest_surface_point(self._points(context)[:, :obj.coordinate_dim + 1])
        output.SetFromVector(flat_configuration(obj, coordinates))

    def _calc_points(self, context, output):
        output.SetFromVector(self._points(context).reshape(-1))


class FingertipTargets(LeafSystem):
    """Fingertip targets from the contact configuration on the object.

    Ports:
        input ``psi`` (n d): the commanded contact configuration (from the
            integrator), rad.
        input ``plant_state``: the plant's positions and velocities.
        input ``squeeze`` (1): 0 while estimating, 1 once converged
            (required, as every input of this system).
        output ``fingertip_targets`` (3 n, world), m:
            :func:`~drake_grasp.hand.contact_geometry.fingertip_centres` --
            with the gap ``standoff`` while estimating, in contact and
            squeezed by ``squeeze_depth`` along ``direction`` once converged
            -- placed by the object's pose (a planar object's at the height
            ``contact_height`` of its frame,
            :meth:`~drake_grasp.geometry.convex_object.ConvexObject.in_space`).

    State: the object's pose (its free-body positions, quaternion and
    position, :func:`free_body_transform`), sampled from the plant
    every ``period`` while estimating and held once the squeeze starts, so
    the squeeze presses towards fixed points instead of chasing the object.

    With ``lift_and_place`` (``(lift_height m, duration s)``: the regrasp
    supervisor in the loop) also:

    * inputs ``relocations`` (1), ``relocated_psi`` (n d) and ``moving`` (n)
      of the supervisor (:class:`~drake_grasp.systems.behaviour_systems.RegraspSupervisorSystem`)
      and ``fingertips_in_object`` (3 n) of the contact measurement;
    * output ``paused`` (1), for the integrator's ``paused`` input.

    When ``relocations`` rises (the update at which the integrator jumps to
    ``relocated_psi``), the moved fingers go from their contacts to the new
    ones over ``duration`` (:func:`~drake_grasp.hand.contact_geometry.relocation_centres`:
    a finger marked 2 lifts by ``lift_height``, turns clear of the surface
    and places; one marked 1 slides at the stand-off round the edges between),
    the others keep their targets; ``paused`` (:data:`RelocationMotion`'s
    ``in_motion``) is 1 from then until every moved
    fingertip is within :attr:`ARRIVAL` of its target (or ``duration`` more
    has passed), so the estimator takes no step from a finger in transit.

    Args:
        plant: the finalized ``MultibodyPlant`` (float).
        object_instance: the object's model instance (a free body).
        obj: the object (:class:`~drake_grasp.geometry.convex_object.ConvexObject`).
        num_contacts: n.
        tip_radius: m, scalar or (n,) (one per fingertip).
        standoff, squeeze_depth, contact_height: m.
        period: s, of the pose sampling.
        direction: the squeeze direction,
            :data:`~drake_grasp.hand.contact_geometry.SQUEEZE_DIRECTIONS`.
        lift_and_place: ``(lift_height, duration)`` of a relocation, or None.
    """

    #: m: how near its target a moved fingertip must come before the estimator goes on.
    ARRIVAL = 0.002

    def __init__(self, plant, object_instance, obj, num_contacts: int, tip_radius, standoff: float,
                 squeeze_depth: float, contact_height: float, period: float, direction: str = "normal",
                 lift_and_place=None):
        super().__init__()
        n = self.num_contacts = num_contacts
        self._plant = plant
        self._object_instance = object_instance
        self._object = obj
        self._tip_radius = tip_radius
        self._standoff = standoff
        self._squeeze_depth = squeeze_depth
        self._contact_height = contact_height
        self._direction = direction
        self._context = plant.CreateDefaultContext()
        self._psi = self.DeclareVectorInputPort("psi", n * obj.coordinate_dim)
        self._state = self.DeclareVectorInputPort("plant_state", plant.num_multibody_states())
        self._squeeze = self.DeclareVectorInputPort("squeeze", 1)
        self._pose = self.DeclareDiscreteState(np.array([1.0, 0, 0, 0, 0, 0, 0]))
        self._period = float(period)
        self._lift_and_place = None if lift_and_place is None else tuple(float(x) for x in lift_and_place)
        if self._lift_and_place is not None:
            size = n * obj.coordinate_dim
            self._relocations = self.DeclareVectorInputPort("relocations", 1)
            self._relocated = self.DeclareVectorInputPort("relocated_psi", size)
            self._moving = self.DeclareVectorInputPort("moving", n)
            self._fingertips = self.DeclareVectorInputPort("fingertips_in_object", 3 * n)
            # (relocations seen, in motion, time since the motion began), the contacts before and
            # after it and which moved how (0 stays, 1 slides, 2 lifts).
            self._motion = self.DeclareDiscreteState(np.zeros(len(RelocationMotion.get_fields())))
            self._motion_from = self.DeclareDiscreteState(np.zeros(size))
            self._motion_to = self.DeclareDiscreteState(np.zeros(size))
            self._motion_kind = self.DeclareDiscreteState(np.zeros(n))
            self.DeclareVectorOutputPort(
                "paused", 1,
                lambda context, out: out.SetFromVector([self._motion_of(context).in_motion]),
                {self.xd_ticket()})
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._update)
        self.DeclareVectorOutputPort("fingertip_targets", 3 * n, self._calc,
                                     {self.xd_ticket(), self._psi.ticket(), self._squeeze.ticket()})
        self.set_name("fingertip_targets")

    @property
    def pose_group(self) -> int:
        """The index of the discrete state group holding the object's pose."""
        return int(self._pose)

    def object_pose_now(self, state):
        """The object's free-body positions (quaternion, position) in a
        plant state (:func:`free_body_transform` makes them X_WO)."""
        self._plant.SetPositionsAndVelocities(self._context, state)
        return self._plant.GetPositions(self._context, self._object_instance)

    def _squeezing(self, context) -> bool:
        """The ``squeeze`` input is set (the grasp is formed)."""
        return bool(self._squeeze.Eval(context)[0])

    def _motion_of(self, context) -> RelocationMotion:
        return RelocationMotion(context.get_discrete_state(self._motion).value())

    def _object_pose(self, context) -> RigidTransform:
        """X_WO as this system holds it."""
        return free_body_transform(context.get_discrete_state(self._pose).value())

    def _update(self, context, discrete_state):
        if self._squeezing(context):
            return
        discrete_state.get_mutable_vector(self._pose).SetFromVector(self.object_pose_now(self._state.Eval(context)))
        if self._lift_and_place is not None:
            self._update_motion(context, discrete_state)

    def _update_motion(self, context, discrete_state):
        """Start a relocation's motion when the supervisor's count rises; end it when the moved
        fingertips have arrived (or a second ``duration`` has passed)."""
        seen, moving, elapsed = self._motion_of(context)[:]
        count = float(self._relocations.Eval(context)[0])
        motion = discrete_state.get_mutable_vector(self._motion)
        if count > seen:  # (counts: whole numbers) the integrator jumps to relocated_psi at this update
            discrete_state.get_mutable_vector(self._motion_from).SetFromVector(self._psi.Eval(context))
            discrete_state.get_mutable_vector(self._motion_to).SetFromVector(self._relocated.Eval(context))
            discrete_state.get_mutable_vector(self._motion_kind).SetFromVector(self._moving.Eval(context))
            motion.SetFromVector([count, 1.0, 0.0])
            return
        if not moving:
            return
        elapsed += self._period
        duration = self._lift_and_place[1]
        arrived = False
        if elapsed >= duration:
            kinds = context.get_discrete_state(self._motion_kind).value()
            moved = kinds != ContactMotion.STAYS
            tips = self._fingertips.Eval(context).reshape(self.num_contacts, 3)[:, :self._object.coordinate_dim + 1]
            goal = self._object_frame_targets(context, 1.0)
            arrived = bool(np.all(np.linalg.norm(tips[moved] - goal[moved], axis=1) <= self.ARRIVAL))
        motion.SetFromVector([seen, 0.0 if arrived or elapsed >= 2.0 * duration else 1.0, elapsed])

    def _object_frame_targets(self, context, progress=None):
        """The fingertip centres in the object frame (its plane for a planar object), (n, d + 1):
        of the commanded contacts, the moved ones ``progress`` of their way when in motion."""
        obj = self._object
        theta = contact_coordinates(obj, self._psi.Eval(context), self.num_contacts)
        if self._squeezing(context):
            return fingertip_centres(obj, theta, self._tip_radius, 0.0, self._squeeze_depth, self._direction)
        centres = fingertip_centres(obj, theta, self._tip_radius, self._standoff)
        if self._lift_and_place is not None:
            motion = self._motion_of(context)
            kinds = context.get_discrete_state(self._motion_kind).value()
            if motion.in_motion:
                lift_height, duration = self._lift_and_place
                share = min(1.0, motion.elapsed / duration) if progress is None else progress
                R_OW = self._object_pose(context).rotation().inverse().matrix()
                start, end = (contact_coordinates(obj, context.get_discrete_state(state).value(), self.num_contacts)
                              for state in (self._motion_from, self._motion_to))
                centres = relocation_waypoint(obj, centres, start, end, kinds, share, self._tip_radius,
                                              self._standoff, lift_height, R_OW)
        return centres

    def _calc(self, context, output):
        X_WO = self._object_pose(context)
        p_O = self._object.in_space(self._object_frame_targets(context), self._contact_height)
        output.SetFromVector(X_WO.multiply(p_O.T).T.reshape(-1))


class PerturbationSchedule(LeafSystem):
    """Externally applied spatial forces on the object: each perturbation
    (force (3) N, torque (3) N m, world frame, at the object's centre of
    mass) for ``duration`` seconds, then as long a rest, from the time set
    by :meth:`start` (none before).

    Ports:
        output ``applied_spatial_force``: a list of one
            ``ExternallyAppliedSpatialForce`` (zero when none is active).

    State: :data:`PerturbationState` (start time, index of the active
    perturbation or -1), the index
    updated every ``period`` (default ``duration / 25``), so the output is
    computed once per change, not at every plant step.

    Args:
        object_body: the object's body.
        perturbations: ((force, torque), ...), e.g.
            :data:`~drake_grasp.hand.grasp_parameters.PERTURBATIONS`.
        duration: s, of each perturbation and of each rest.
        period: s, of the index update.
    """

    def __init__(self, object_body, perturbations: Sequence[Tuple[Sequence[float], Sequence[float]]],
                 duration: float, period: Optional[float] = None):
        super().__init__()
        self._object_body = object_body
        self._perturbations = tuple(perturbations)
        self._duration = duration
        period = duration / 25.0 if period is None else period
        self._schedule = self.DeclareDiscreteState(np.array([math.inf, -1.0]))  # PerturbationState
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._update)
        self.DeclareAbstractOutputPort(
            "applied_spatial_force", lambda: AbstractValue.Make([ExternallyAppliedSpatialForce()]),
            self._calc, {self.xd_ticket()})
        self.set_name("perturbations")

    @property
    def perturbations(self) -> tuple:
        """The ((force, torque), ...) applied in turn."""
        return self._perturbations

    def start(self, context, time: float) -> None:
        """Start the schedule at ``time`` (in this system's mutable context)."""
        context.SetDiscreteState(self._schedule, np.array([float(time), -1.0]))

    def start_time(self, context) -> float:
        """When the schedule started (inf: not started)."""
        return float(PerturbationState(context.get_discrete_state(self._schedule).value()).start_time)

    def active(self, start: float, t: float) -> int:
        """Index of the perturbation applied at time t, -1 for none."""
        if not math.isfinite(start) or t < start - 1e-9:
            return -1
        k, phase = divmod(t - start + 1e-9, 2 * self._duration)
        return int(k) if int(k) < len(self._perturbations) and phase < self._duration else -1

    def _update(self, context, discrete_state):
        start = self.start_time(context)
        discrete_state.get_mutable_vector(self._schedule).SetFromVector(
            [start, float(self.active(start, context.get_time()))])

    def _calc(self, context, output):
        force = ExternallyAppliedSpatialForce()
        force.body_index = self._object_body.index()
        force.p_BoBq_B = self._object_body.default_com()
        k = int(PerturbationState(context.get_discrete_state(self._schedule).value()).active)
        if k < 0:
            force.F_Bq_W = SpatialForce(np.zeros(3), np.zeros(3))
        else:
            f, tau = self._perturbations[k]
            force.F_Bq_W = SpatialForce(np.asarray(tau, float), np.asarray(f, float))
        output.set_value([force])
