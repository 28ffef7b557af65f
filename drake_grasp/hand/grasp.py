"""The grasp in the loop (Fig 14, Fig 15) and whether it holds (item 7).

One Diagram (:func:`build_grasp_diagram`):

- the wrench-closure branch of Fig 14 -- force closure, moment closure and
  the Luce composition (:func:`drake_grasp.diagrams.add_wrench_closure`) and
  the contact-configuration integrator (Eq 37) of
  :mod:`drake_grasp.systems` -- for the contacts of the engaged digits;
- :class:`ContactMeasurement`: the contact configuration the estimator steps
  from, read back from the plant: each engaged fingertip's position,
  projected on the object (its polar angle about the area centroid in the
  object's plane), into the integrator's ``psi_measured`` port;
- :class:`FingertipTargets`: fingertip targets from the contact
  configuration on the object (contact point and inward normal of
  :mod:`drake_grasp.objects`, the fingertip sphere's centre off the surface
  by its radius plus a stand-off while the estimator runs, pressed in by
  ``squeeze_depth`` once it has converged);
- the manipulability reflex (:mod:`drake_grasp.hand.systems`) running
  concurrently, re-posturing the arm and solving the finger joints;
- a discrete ``MultibodyPlant`` with ``SceneGraph``: the hand/arm driven by
  position-controlled (PD) actuators, the table, the object as a free prism
  with gravity and Coulomb friction.

The hand/arm is gravity-compensated (gravity is disabled for its model
instances, as a gravity-compensating controller would do), the object is
not. After convergence and the squeeze, the table is taken away (its
contact with the object is filtered out in the SceneGraph context) and the
object must stay in the hand for 2 s and under a set of perturbation
wrenches (:data:`PERTURBATIONS`).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Optional, Sequence, Tuple

import numpy as np

from .parameters import FINGER_NAMES, HandArmParameters, default_parameters
from .systems import ReflexParameters, _ReflexCore, ManipulabilityReflex, load_models

__all__ = [
    "ENGAGED_DIGITS",
    "INITIAL_CONTACT_ANGLES",
    "PERTURBATIONS",
    "GraspParameters",
    "GraspResult",
    "build_grasp_diagram",
    "run_grasp",
    "solve_arm_for_palm",
]

#: Which digits hold the n contacts (contact k <-> digit k).
ENGAGED_DIGITS = {
    2: ("thumb", "finger_2"),
    3: ("thumb", "finger_1", "finger_3"),
    4: ("thumb", "finger_1", "finger_2", "finger_3"),
}
#: Initial contact angles (object frame, about the centroid): the thumb on
#: the arm's side (-x), the fingers opposite, spread across y as the
#: fingers are on the hand.
INITIAL_CONTACT_ANGLES = {
    2: (math.pi, 0.0),
    3: (math.pi, 0.6, -0.6),
    4: (math.pi, 0.8, 0.0, -0.8),
}
#: Perturbation wrenches on the object during the hold test: (force (3) N,
#: torque (3) N m) in the world frame at the object's centre of mass, each
#: applied for ``perturbation_duration`` and followed by as long a rest.
PERTURBATIONS: Tuple[Tuple[Tuple[float, float, float], Tuple[float, float, float]], ...] = (
    ((0.3, 0.0, 0.0), (0.0, 0.0, 0.0)),
    ((-0.3, 0.0, 0.0), (0.0, 0.0, 0.0)),
    ((0.0, 0.3, 0.0), (0.0, 0.0, 0.0)),
    ((0.0, -0.3, 0.0), (0.0, 0.0, 0.0)),
    ((0.0, 0.0, 0.3), (0.0, 0.0, 0.0)),
    ((0.0, 0.0, -0.3), (0.0, 0.0, 0.0)),
    ((0.0, 0.0, 0.0), (0.0, 0.0, 0.005)),
    ((0.0, 0.0, 0.0), (0.0, 0.0, -0.005)),
)


#: Convergence tolerance of the estimator in the loop, rad: it steps from
#: the measured contact configuration, which carries the fingers' tracking
#: error, so the free-running default (1e-4) is loosened.
LOOP_TOLERANCE = 5e-4


@dataclass(frozen=True)
class GraspParameters:
    """Parameters of the grasp in the loop.

    Attributes:
        time_step: s, of the discrete plant.
        control_period: s, one estimator control step and one reflex step.
        standoff: m, fingertip clearance from the surface while the
            estimator runs.
        squeeze_time: s, from convergence to the hold test.
        hold_time: s, of the gravity hold test (the issue asks 2 s).
        perturbation_duration: s, of each perturbation and of each rest.
        finger_gains, arm_gains: (p N m/rad, d N m s/rad) of the PD actuators.
        max_estimation_time: s, the estimator's budget.
        object_position: (x, y) of the object's area centroid on the table, m.
        displacement_limit: m; rotation_limit: rad (held if both hold).
        contact_model: Drake's contact model: compliant hydroelastic
            fingertip pads on rigid objects (soft-finger contacts) by
            default, "point" for point contacts.
    """

    time_step: float = 0.001
    control_period: float = 0.02
    standoff: float = 0.004
    squeeze_time: float = 0.5
    hold_time: float = 2.0
    perturbation_duration: float = 0.25
    finger_gains: Tuple[float, float] = (4.0, 0.04)
    arm_gains: Tuple[float, float] = (4000.0, 80.0)
    max_estimation_time: float = 6.0
    object_position: Tuple[float, float] = (0.45, 0.0)
    displacement_limit: float = 0.005
    rotation_limit: float = math.radians(3.0)
    contact_model: str = "hydroelastic_with_fallback"

    def __post_init__(self):
        for name in ("time_step", "control_period", "standoff", "squeeze_time", "hold_time",
                     "perturbation_duration", "max_estimation_time", "displacement_limit", "rotation_limit"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise ValueError(f"GraspParameters.{name} must be positive, got {value!r}")
        if self.control_period < self.time_step:
            raise ValueError("GraspParameters.control_period must be at least the plant time step")


def solve_arm_for_palm(hand_arm, context, p_WH, R_WH, q_guess):
    """Arm joints that put the palm frame at (p_WH, R_WH), in least squares
    (4 joints cannot match every pose; orientation is weighted by 0.1 m)."""
    from scipy.optimize import least_squares

    plant = hand_arm.plant
    arm = hand_arm.arm_position_indices
    q = np.array(q_guess, float)
    lower, upper = plant.GetPositionLowerLimits()[arm], plant.GetPositionUpperLimits()[arm]

    def residual(q_arm):
        q[arm] = q_arm
        plant.SetPositions(context, q)
        X = plant.CalcRelativeTransform(context, plant.world_frame(), hand_arm.palm_frame())
        return np.concatenate([X.translation() - p_WH, 0.1 * (X.rotation().matrix() - R_WH).ravel()])

    solution = least_squares(residual, np.clip(q[arm], lower, upper), bounds=(lower, upper))
    q[arm] = solution.x
    plant.SetPositions(context, q)
    return q


# ----------------------------------------------------------------------------
# Systems


def project_on_boundary(planar_object, points):
    """Closest points of the object's boundary to planar points (object
    frame), and their contact coordinates (polar angle about the area
    centroid, DESIGN.md).

    Args:
        planar_object: a :mod:`drake_grasp.objects` polygon or circle.
        points: (k, 2) points, m.

    Returns:
        (closest (k, 2), theta (k,)).
    """
    points = np.atleast_2d(np.asarray(points, float))
    centroid = np.asarray(planar_object.centroid, float)
    if hasattr(planar_object, "vertices"):
        a = np.asarray(planar_object.vertices, float)
        b = np.roll(a, -1, axis=0)
        edge = b - a  # (m, 2)
        relative = points[:, None, :] - a[None, :, :]  # (k, m, 2)
        t = np.clip((relative * edge).sum(-1) / (edge * edge).sum(-1), 0.0, 1.0)
        candidates = a[None] + t[..., None] * edge[None]
        distance = np.linalg.norm(points[:, None, :] - candidates, axis=-1)
        closest = candidates[np.arange(len(points)), np.argmin(distance, axis=1)]
    else:
        direction = points - centroid
        closest = centroid + planar_object.radius * direction / np.linalg.norm(direction, axis=1, keepdims=True)
    offset = closest - centroid
    return closest, np.arctan2(offset[:, 1], offset[:, 0])


def ContactMeasurement(plant, object_body, planar_object, tip_frames, contact_height):
    """The contact configuration read back from the plant: each engaged
    fingertip (the centre of its sphere), projected on the object (the
    closest boundary point in the object's plane, and its polar angle about
    the area centroid). Input ``plant_state``; output ``psi_measured`` (n)
    and ``fingertips_in_object`` (3 n, object frame)."""
    from pydrake.systems.framework import LeafSystem

    n = len(tip_frames)

    class _ContactMeasurement(LeafSystem):
        def __init__(self):
            super().__init__()
            self._context = plant.CreateDefaultContext()
            self._state = self.DeclareVectorInputPort("plant_state", plant.num_multibody_states())
            self.DeclareVectorOutputPort("psi_measured", n, self._calc_psi)
            self.DeclareVectorOutputPort("fingertips_in_object", 3 * n, self._calc_points)

        def _points(self, context):
            plant.SetPositionsAndVelocities(self._context, self._state.Eval(context))
            frame = object_body.body_frame()
            return np.array([plant.CalcPointsPositions(self._context, tip, np.zeros(3), frame).ravel()
                             for tip in tip_frames])

        def _calc_psi(self, context, output):
            _, theta = project_on_boundary(planar_object, self._points(context)[:, :2])
            output.SetFromVector(theta)

        def _calc_points(self, context, output):
            output.SetFromVector(self._points(context).reshape(-1))

    system = _ContactMeasurement()
    system.set_name("contact_measurement")
    return system


def FingertipTargets(plant, object_body, object_instance, planar_object, tip_radius, standoff, squeeze_depth,
                     contact_height, period):
    """Fingertip targets from the contact configuration on the object.

    Inputs ``psi`` (n, from the integrator), ``plant_state`` and ``squeeze``
    (1: 0 while estimating, 1 once converged). Output ``fingertip_targets``
    (3 n, world): the fingertip sphere's centre at
    ``c_k - (radius + standoff) n_k`` while estimating and
    ``c_k - (radius - squeeze_depth) n_k`` when squeezing, c_k the contact
    point and n_k the inward normal at theta_k (:mod:`drake_grasp.objects`),
    placed by the object's pose. The pose is sampled from the plant every
    ``period`` while estimating (discrete state) and held once the squeeze
    starts, so the squeeze presses towards fixed points instead of chasing
    the object.
    """
    from pydrake.systems.framework import LeafSystem

    class _FingertipTargets(LeafSystem):
        def __init__(self, n):
            super().__init__()
            self.n = n
            self._context = plant.CreateDefaultContext()
            self._psi = self.DeclareVectorInputPort("psi", n)
            self._state = self.DeclareVectorInputPort("plant_state", plant.num_multibody_states())
            self._squeeze = self.DeclareVectorInputPort("squeeze", 1)
            self._pose = self.DeclareDiscreteState(np.array([1.0, 0, 0, 0, 0, 0, 0]))
            self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._update)
            self.DeclareVectorOutputPort("fingertip_targets", 3 * n, self._calc,
                                         {self.xd_ticket(), self._psi.ticket(), self._squeeze.ticket()})

        def object_pose_now(self, state):
            plant.SetPositionsAndVelocities(self._context, state)
            return plant.GetPositions(self._context, object_instance)

        def _update(self, context, discrete_state):
            if float(self._squeeze.Eval(context)[0]) > 0.5:
                return
            discrete_state.get_mutable_vector(self._pose).SetFromVector(
                self.object_pose_now(self._state.Eval(context)))

        def _calc(self, context, output):
            from pydrake.common.eigen_geometry import Quaternion
            from pydrake.math import RigidTransform

            pose = context.get_discrete_state(self._pose).value()
            quaternion = pose[:4] / np.linalg.norm(pose[:4])
            X_WO = RigidTransform(Quaternion(quaternion), pose[4:])
            theta = self._psi.Eval(context)
            squeeze = float(self._squeeze.Eval(context)[0])
            offset = (1 - squeeze) * (tip_radius + standoff) + squeeze * (tip_radius - squeeze_depth)
            points = planar_object.contact_point(theta)
            normals = planar_object.inward_normal(theta)
            p_O = np.column_stack([points - offset * normals, np.full(self.n, contact_height)])
            output.SetFromVector(X_WO.multiply(p_O.T).T.reshape(-1))

    return _FingertipTargets


def PostureToDesiredState(num_arm, num_hand, arm_indices, hand_indices):
    """Split the reflex's posture (20) into the desired states (q, v = 0) of
    the arm and the hand model instances."""
    from pydrake.systems.framework import LeafSystem

    class _PostureToDesiredState(LeafSystem):
        def __init__(self):
            super().__init__()
            self._posture = self.DeclareVectorInputPort("posture", num_arm + num_hand)
            self.DeclareVectorOutputPort(
                "arm_desired_state", 2 * num_arm,
                lambda context, out: out.SetFromVector(np.concatenate(
                    [self._posture.Eval(context)[arm_indices], np.zeros(num_arm)])))
            self.DeclareVectorOutputPort(
                "hand_desired_state", 2 * num_hand,
                lambda context, out: out.SetFromVector(np.concatenate(
                    [self._posture.Eval(context)[hand_indices], np.zeros(num_hand)])))

    system = _PostureToDesiredState()
    system.set_name("posture_to_desired_state")
    return system


def PerturbationSchedule(object_body, start_time_holder, perturbations, duration):
    """Externally applied spatial forces on the object: each perturbation of
    :data:`PERTURBATIONS` for ``duration`` seconds, then a rest, from the time
    in ``start_time_holder[0]`` (inf: none)."""
    from pydrake.common.value import AbstractValue
    from pydrake.multibody.math import SpatialForce
    from pydrake.multibody.plant import ExternallyAppliedSpatialForce
    from pydrake.systems.framework import LeafSystem

    class _PerturbationSchedule(LeafSystem):
        def __init__(self):
            super().__init__()
            self.DeclareAbstractOutputPort(
                "applied_spatial_force", lambda: AbstractValue.Make([ExternallyAppliedSpatialForce()]),
                self._calc)

        def active(self, t):
            start = start_time_holder[0]
            if not math.isfinite(start) or t < start:
                return None
            k, phase = divmod(t - start, 2 * duration)
            k = int(k)
            if k >= len(perturbations) or phase >= duration:
                return None
            return k

        def _calc(self, context, output):
            force = ExternallyAppliedSpatialForce()
            force.body_index = object_body.index()
            force.p_BoBq_B = object_body.default_com()
            k = self.active(context.get_time())
            if k is None:
                force.F_Bq_W = SpatialForce(np.zeros(3), np.zeros(3))
            else:
                f, tau = perturbations[k]
                force.F_Bq_W = SpatialForce(np.asarray(tau, float), np.asarray(f, float))
            output.set_value([force])

    system = _PerturbationSchedule()
    system.set_name("perturbations")
    return system


# ----------------------------------------------------------------------------
# The Diagram


@dataclass
class GraspDiagram:
    """The Diagram of the grasp in the loop and its handles."""

    diagram: object
    plant: object
    scene_graph: object
    object_body: object
    integrator: object
    reflex: object
    measurement: object
    targets: object
    squeeze_source: object
    wrench_closure: object
    loggers: dict
    digits: tuple
    planar_object: object
    hand_arm: object
    models: dict
    q_initial: np.ndarray
    psi0: np.ndarray
    X_WO_initial: object
    perturbation_start: list
    visualizer: object = None


def build_grasp_diagram(object_name: str, num_contacts: int, parameters: Optional[HandArmParameters] = None,
                        grasp: Optional[GraspParameters] = None, estimator=None,
                        reflex: Optional[ReflexParameters] = None, theta0=None, meshcat=None) -> GraspDiagram:
    """Build the Fig 14 Diagram for ``object_name`` with ``num_contacts``
    engaged digits (2, 3 or 4)."""
    from pydrake.geometry import SceneGraph  # noqa: F401 (SceneGraph typed handles)
    from pydrake.math import RigidTransform, RotationMatrix
    from pydrake.multibody.parsing import Parser
    from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
    from pydrake.multibody.tree import JointActuatorIndex, PdControllerGains
    from pydrake.systems.framework import DiagramBuilder
    from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput

    from drake_grasp.diagrams import add_wrench_closure
    from drake_grasp.estimator import EstimatorParameters, contact_configuration
    from drake_grasp.objects import get_object
    from drake_grasp.systems import ContactConfigurationIntegrator

    from .models import TABLE_DIRECTIVES_URL, configure_parser, object_model_url
    from .plant import add_hand_arm, make_hand_arm_plant
    from .scenarios import add_visualization, preshape

    if num_contacts not in ENGAGED_DIGITS:
        raise ValueError(f"the hand grasps with 2, 3 or 4 fingers, not {num_contacts}")
    parameters = parameters or default_parameters()
    grasp = grasp or GraspParameters()
    estimator = estimator or EstimatorParameters(tolerance=LOOP_TOLERANCE)
    reflex = reflex or ReflexParameters(period=grasp.control_period)
    planar_object = get_object(object_name)
    digits = ENGAGED_DIGITS[num_contacts]
    theta0 = INITIAL_CONTACT_ANGLES[num_contacts] if theta0 is None else theta0
    psi0 = contact_configuration(planar_object, theta0, num_contacts).reshape(-1)

    builder = DiagramBuilder()
    config = MultibodyPlantConfig(time_step=grasp.time_step, contact_model=grasp.contact_model,
                                  discrete_contact_approximation="sap")
    plant, scene_graph = AddMultibodyPlant(config, builder)
    parser = configure_parser(Parser(plant))
    arm_instance, hand_instance = add_hand_arm(plant, parser)
    parser.AddModels(url=TABLE_DIRECTIVES_URL)
    (object_instance,) = parser.AddModels(url=object_model_url(planar_object.name))
    plant.set_gravity_enabled(arm_instance, False)
    plant.set_gravity_enabled(hand_instance, False)
    gains_of = {arm_instance: grasp.arm_gains, hand_instance: grasp.finger_gains}
    for index in range(plant.num_actuators()):
        actuator = plant.get_mutable_joint_actuator(JointActuatorIndex(index))
        p_gain, d_gain = gains_of[actuator.model_instance()]
        actuator.set_controller_gains(PdControllerGains(p=p_gain, d=d_gain))
    plant.Finalize()
    object_body = plant.GetBodyByName(planar_object.name, object_instance)

    # The kinematic hand/arm (20 joints) the reflex queries.
    probe = make_hand_arm_plant(parameters)
    models = load_models(probe)
    core = _ReflexCore(probe, models, digits, reflex)

    # Where the object stands: area centroid at object_position, its frame's
    # axes along the world's, on the table.
    table_top = parameters.table.top_center[2]
    height = parameters.prism.height
    contact_height = 0.0  # the object frame's mid-plane
    centroid = np.asarray(planar_object.centroid, float)
    x_c, y_c = grasp.object_position
    X_WO = RigidTransform(np.array([x_c - centroid[0], y_c - centroid[1], table_top + height / 2 + 1e-4]))

    # Initial posture: palm pointing down (x_H = -z_W, z_H = +x_W) above the
    # object at the preshape distance, fingers on the initial targets; the
    # idle digits held straight out of the way.
    q = np.zeros(probe.plant.num_positions())
    for digit in FINGER_NAMES:
        if digit not in digits:
            idle = np.array(probe.digits[digit].lower_limits)
            idle[0] = 0.0
            idle[2:] = 0.0
            q[probe.digit_position_indices[digit]] = idle
    d, p_H, _ = preshape(probe, models, digits)
    R_WH = RotationMatrix(np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]]))
    p_contact = X_WO.multiply(np.array([centroid[0], centroid[1], contact_height]))
    p_WH = p_contact - R_WH.matrix() @ np.array([d, 0.0, p_H[:, 2].mean()])
    q[probe.arm_position_indices] = (0.0, -0.3, 1.2, 0.7)
    q = solve_arm_for_palm(probe, core.context, p_WH, R_WH.matrix(), q)

    # Initial targets with the stand-off.
    points = planar_object.contact_point(psi0)
    normals = planar_object.inward_normal(psi0)
    offset = parameters.hand.finger.link_radius + grasp.standoff
    targets0 = X_WO.multiply(np.column_stack(
        [points - offset * normals, np.full(num_contacts, contact_height)]).T).T
    q_initial, _ = core.solve_fingers(q, targets0)

    wrench_closure = add_wrench_closure(builder, planar_object, num_contacts, estimator)
    integrator = builder.AddNamedSystem(
        "contact_configuration",
        ContactConfigurationIntegrator(num_contacts, 1, estimator.gain, estimator.tolerance, estimator.max_steps,
                                       grasp.control_period, psi0))
    for port in wrench_closure.psi_inputs:
        builder.Connect(integrator.GetOutputPort("psi"), port)
    builder.Connect(wrench_closure.gradient_output, integrator.GetInputPort("gradient"))

    tip_frames = [plant.GetFrameByName(f"{digit}_tip", hand_instance) for digit in digits]
    measurement = builder.AddSystem(ContactMeasurement(plant, object_body, planar_object, tip_frames, contact_height))
    builder.Connect(plant.get_state_output_port(), measurement.GetInputPort("plant_state"))
    builder.Connect(measurement.GetOutputPort("psi_measured"), integrator.GetInputPort("psi_measured"))

    tip_radius = parameters.hand.finger.link_radius
    targets = builder.AddNamedSystem(
        "fingertip_targets",
        FingertipTargets(plant, object_body, object_instance, planar_object, tip_radius, grasp.standoff,
                         parameters.contact.squeeze_depth, contact_height, grasp.control_period)(num_contacts))
    squeeze_source = builder.AddNamedSystem("squeeze", ConstantVectorSource(np.zeros(1)))
    builder.Connect(integrator.GetOutputPort("psi"), targets.GetInputPort("psi"))
    builder.Connect(plant.get_state_output_port(), targets.GetInputPort("plant_state"))
    builder.Connect(squeeze_source.get_output_port(), targets.GetInputPort("squeeze"))

    reflex_system = builder.AddSystem(ManipulabilityReflex(probe, models, digits, q_initial, reflex))
    builder.Connect(targets.GetOutputPort("fingertip_targets"), reflex_system.GetInputPort("fingertip_targets"))
    # The reflex's posture is the q of the 20-joint plant; a model
    # instance's desired state lists its joints in increasing q index.
    arm_plant_indices = np.sort(probe.arm_position_indices)
    hand_plant_indices = np.sort(np.concatenate([probe.digit_position_indices[dg] for dg in FINGER_NAMES]))
    splitter = builder.AddSystem(PostureToDesiredState(4, 16, arm_plant_indices, hand_plant_indices))
    builder.Connect(reflex_system.GetOutputPort("posture"), splitter.GetInputPort("posture"))
    builder.Connect(splitter.GetOutputPort("arm_desired_state"), plant.get_desired_state_input_port(arm_instance))
    builder.Connect(splitter.GetOutputPort("hand_desired_state"), plant.get_desired_state_input_port(hand_instance))

    perturbation_start = [math.inf]
    perturbations = builder.AddSystem(
        PerturbationSchedule(object_body, perturbation_start, PERTURBATIONS, grasp.perturbation_duration))
    builder.Connect(perturbations.get_output_port(), plant.get_applied_spatial_force_input_port())

    period = grasp.control_period
    loggers = {
        "psi": LogVectorOutput(integrator.GetOutputPort("psi"), builder, period),
        "psi_measured": LogVectorOutput(measurement.GetOutputPort("psi_measured"), builder, period),
        "status": LogVectorOutput(integrator.GetOutputPort("status"), builder, period),
        "error_fc": LogVectorOutput(wrench_closure.force_closure.GetOutputPort("error"), builder, period),
        "error_mc": LogVectorOutput(wrench_closure.moment_closure.GetOutputPort("error"), builder, period),
        "posture": LogVectorOutput(reflex_system.GetOutputPort("posture"), builder, period),
        "manipulability": LogVectorOutput(reflex_system.GetOutputPort("manipulability"), builder, period),
        "plant_state": LogVectorOutput(plant.get_state_output_port(), builder, period),
    }
    visualizer = add_visualization(builder, scene_graph, meshcat) if meshcat is not None else None
    diagram = builder.Build()
    diagram.set_name(f"grasp_in_the_loop_{planar_object.name}_{num_contacts}")
    return GraspDiagram(diagram, plant, scene_graph, object_body, integrator, reflex_system, measurement, targets,
                        squeeze_source, wrench_closure, loggers, digits, planar_object, probe, models, q_initial,
                        psi0, X_WO, perturbation_start, visualizer)


# ----------------------------------------------------------------------------
# Running it


@dataclass
class GraspResult:
    """What one grasp in the loop measured."""

    object_name: str
    num_contacts: int
    digits: tuple
    converged: bool
    steps: int
    convergence_time: float
    psi_initial: np.ndarray
    psi_final: np.ndarray
    psi_measured_final: np.ndarray
    epsilon: float
    epsilon_fc: float
    epsilon_mc: float
    fingertip_drift: float
    m_sys_before: float
    m_sys_after: float
    held: bool
    hold_displacement: float
    hold_rotation: float
    perturbation_displacement: float
    perturbation_rotation: float
    max_displacement: float
    max_rotation: float
    simulated_time: float
    wall_time: float
    logs: dict = field(repr=False, default_factory=dict)
    handles: object = field(repr=False, default=None)
    html: Optional[str] = None

    @property
    def real_time_factor(self) -> float:
        return self.simulated_time / self.wall_time if self.wall_time > 0 else math.inf

    def to_dict(self) -> dict:
        return {
            "object": self.object_name,
            "fingers": self.num_contacts,
            "digits": list(self.digits),
            "converged": self.converged,
            "steps": self.steps,
            "convergence_time": self.convergence_time,
            "theta_initial": self.psi_initial.tolist(),
            "theta_final": self.psi_final.tolist(),
            "theta_measured_final": self.psi_measured_final.tolist(),
            "epsilon": self.epsilon,
            "epsilon_fc": self.epsilon_fc,
            "epsilon_mc": self.epsilon_mc,
            "fingertip_drift_mm": 1000 * self.fingertip_drift,
            "m_sys_before": self.m_sys_before,
            "m_sys_after": self.m_sys_after,
            "held": self.held,
            "displacement_mm": 1000 * self.max_displacement,
            "rotation_deg": math.degrees(self.max_rotation),
            "hold_displacement_mm": 1000 * self.hold_displacement,
            "hold_rotation_deg": math.degrees(self.hold_rotation),
            "perturbation_displacement_mm": 1000 * self.perturbation_displacement,
            "perturbation_rotation_deg": math.degrees(self.perturbation_rotation),
            "perturbations": [{"force_N": list(f), "torque_Nm": list(t)} for f, t in PERTURBATIONS],
            "simulated_time": self.simulated_time,
            "wall_time": self.wall_time,
            "real_time_factor": self.real_time_factor,
        }


def _relative_pose_change(X_HO_reference, X_HO):
    displacement = float(np.linalg.norm(X_HO.translation() - X_HO_reference.translation()))
    R = X_HO_reference.rotation().inverse().multiply(X_HO.rotation()).matrix()
    rotation = float(math.acos(max(-1.0, min(1.0, (np.trace(R) - 1) / 2))))
    return displacement, rotation


def run_grasp(object_name: str, num_contacts: int, parameters: Optional[HandArmParameters] = None,
              grasp: Optional[GraspParameters] = None, estimator=None, reflex: Optional[ReflexParameters] = None,
              theta0=None, meshcat=None, record_html: bool = False, test_hold: bool = True,
              progress=None) -> GraspResult:
    """Run the grasp in the loop: estimate with the reflex concurrently, then
    squeeze, take the table away, hold 2 s and apply the perturbations."""
    from pydrake.geometry import CollisionFilterDeclaration, GeometrySet
    from pydrake.systems.analysis import Simulator

    from drake_grasp.sufficiency import sufficiency
    from drake_grasp.wrench import exact_wrench

    grasp = grasp or GraspParameters()
    handles = build_grasp_diagram(object_name, num_contacts, parameters, grasp, estimator, reflex, theta0, meshcat)
    diagram, plant = handles.diagram, handles.plant
    simulator = Simulator(diagram)
    root = simulator.get_mutable_context()
    plant_context = plant.GetMyMutableContextFromRoot(root)
    arm_instance = plant.GetModelInstanceByName("arm")
    hand_instance = plant.GetModelInstanceByName("hand")
    probe = handles.hand_arm
    q = handles.q_initial
    plant.SetPositions(plant_context, arm_instance, q[probe.arm_position_indices])
    hand_indices = np.concatenate([probe.digit_position_indices[d] for d in FINGER_NAMES])
    plant.SetPositions(plant_context, hand_instance, q[np.sort(hand_indices)])
    plant.SetFreeBodyPose(plant_context, handles.object_body, handles.X_WO_initial)
    targets_context = handles.targets.GetMyMutableContextFromRoot(root)
    targets_context.SetDiscreteState(handles.targets.object_pose_now(plant.GetPositionsAndVelocities(plant_context)))

    integrator_context = handles.integrator.GetMyContextFromRoot(root)
    status_port = handles.integrator.GetOutputPort("status")
    if handles.visualizer is not None and record_html:
        handles.visualizer.StartRecording()
    simulator.Initialize()
    wall_start = time.perf_counter()
    t = 0.0
    converged = False
    while t < grasp.max_estimation_time - 1e-12:
        t = min(t + 0.1, grasp.max_estimation_time)
        simulator.AdvanceTo(t)
        if progress is not None:
            progress(t)
        if status_port.Eval(integrator_context)[1] > 0.5:
            converged = True
            break
    convergence_time = float(root.get_time())
    steps = int(status_port.Eval(integrator_context)[0])

    # Squeeze along the contact normals.
    handles.squeeze_source.get_mutable_source_value(
        handles.squeeze_source.GetMyMutableContextFromRoot(root)).set_value(np.ones(1))
    simulator.AdvanceTo(convergence_time + grasp.squeeze_time)

    def palm_object_pose():
        X_WH = plant.EvalBodyPoseInWorld(plant_context, plant.GetBodyByName("palm", hand_instance))
        X_WO = plant.EvalBodyPoseInWorld(plant_context, handles.object_body)
        return X_WH.inverse().multiply(X_WO)

    hold_displacement = hold_rotation = perturbation_displacement = perturbation_rotation = math.nan
    held = False
    if test_hold:
        # Take the table away: no contact between it and the object.
        table_body = plant.GetBodyByName("table_top")
        table_set = GeometrySet(plant.GetCollisionGeometriesForBody(table_body))
        object_set = GeometrySet(plant.GetCollisionGeometriesForBody(handles.object_body))
        scene_context = handles.scene_graph.GetMyMutableContextFromRoot(root)
        handles.scene_graph.collision_filter_manager(scene_context).Apply(
            CollisionFilterDeclaration().ExcludeBetween(table_set, object_set))
        reference = palm_object_pose()
        hold_start = float(root.get_time())
        worst = (0.0, 0.0)
        sample = 0.02
        time_now = hold_start
        while time_now < hold_start + grasp.hold_time - 1e-12:
            time_now = min(time_now + sample, hold_start + grasp.hold_time)
            simulator.AdvanceTo(time_now)
            change = _relative_pose_change(reference, palm_object_pose())
            worst = (max(worst[0], change[0]), max(worst[1], change[1]))
        hold_displacement, hold_rotation = worst
        handles.perturbation_start[0] = float(root.get_time())
        end = handles.perturbation_start[0] + 2 * grasp.perturbation_duration * len(PERTURBATIONS)
        worst_p = worst
        while time_now < end - 1e-12:
            time_now = min(time_now + sample, end)
            simulator.AdvanceTo(time_now)
            change = _relative_pose_change(reference, palm_object_pose())
            worst_p = (max(worst_p[0], change[0]), max(worst_p[1], change[1]))
        perturbation_displacement, perturbation_rotation = worst_p
        held = bool(max(hold_displacement, perturbation_displacement) <= grasp.displacement_limit
                    and max(hold_rotation, perturbation_rotation) <= grasp.rotation_limit)
    wall_time = time.perf_counter() - wall_start
    html = None
    if handles.visualizer is not None and record_html:
        handles.visualizer.StopRecording()
        handles.visualizer.PublishRecording()
        html = meshcat.StaticHtml()

    logs = {name: (log.FindLog(root).sample_times(), log.FindLog(root).data()) for name, log in handles.loggers.items()}
    psi_final = handles.integrator.GetOutputPort("psi").Eval(integrator_context)
    psi_measured = handles.measurement.GetOutputPort("psi_measured").Eval(
        handles.measurement.GetMyContextFromRoot(root))
    planar_object = handles.planar_object
    from drake_grasp.estimator import EstimatorParameters

    task = (estimator or EstimatorParameters()).task_wrench_for(planar_object)
    psi2 = psi_final.reshape(-1, 1)
    epsilon = float(np.asarray(sufficiency(exact_wrench(planar_object, psi2[None]).w, task)).ravel()[0])
    fc_context = handles.wrench_closure.force_closure.GetMyContextFromRoot(root)
    mc_context = handles.wrench_closure.moment_closure.GetMyContextFromRoot(root)

    # Fingertip drift: commanded posture's fingertips against the targets
    # during estimation (the reflex's IK), and the plant's fingertips
    # against the contacts the estimator uses.
    times, manipulability = logs["manipulability"]
    return GraspResult(
        object_name=planar_object.name, num_contacts=num_contacts, digits=handles.digits, converged=converged,
        steps=steps, convergence_time=convergence_time, psi_initial=handles.psi0, psi_final=psi_final,
        psi_measured_final=psi_measured, epsilon=epsilon,
        epsilon_fc=float(handles.wrench_closure.force_closure.GetOutputPort("error").Eval(fc_context)[0]),
        epsilon_mc=float(handles.wrench_closure.moment_closure.GetOutputPort("error").Eval(mc_context)[0]),
        fingertip_drift=_fingertip_drift(handles, logs, convergence_time),
        m_sys_before=float(manipulability[0, 0]), m_sys_after=float(manipulability[0, -1]),
        held=held, hold_displacement=hold_displacement, hold_rotation=hold_rotation,
        perturbation_displacement=perturbation_displacement, perturbation_rotation=perturbation_rotation,
        max_displacement=max(hold_displacement, perturbation_displacement) if test_hold else math.nan,
        max_rotation=max(hold_rotation, perturbation_rotation) if test_hold else math.nan,
        simulated_time=float(root.get_time()), wall_time=wall_time, logs=logs, handles=handles, html=html)


def _fingertip_drift(handles, logs, until: float) -> float:
    """Largest distance, during estimation, between the plant's fingertips
    and the fingertips of the commanded posture (the position-controlled
    actuators' tracking)."""
    times, postures = logs["posture"]
    _, states = logs["plant_state"]
    probe = handles.hand_arm
    context = probe.plant.CreateDefaultContext()
    plant = handles.plant
    plant_context = plant.CreateDefaultContext()
    worst = 0.0
    for k in range(len(times)):
        if times[k] > until:
            break
        probe.plant.SetPositions(context, postures[:, k])
        plant.SetPositionsAndVelocities(plant_context, states[:, k])
        commanded = probe.fingertip_positions(context, handles.digits)
        actual = np.array([plant.CalcPointsPositions(
            plant_context, plant.GetFrameByName(f"{d}_tip"), np.zeros(3), plant.world_frame()).ravel()
            for d in handles.digits])
        worst = max(worst, float(np.max(np.linalg.norm(commanded - actual, axis=1))))
    return worst
