"""The grasp in the loop (Fig 14, Fig 15) and whether it holds.

One Diagram (:func:`build_grasp_diagram`):

- the wrench-closure branch of Fig 14 -- force closure, moment closure and
  the Luce composition (:func:`drake_grasp.diagrams.add_wrench_closure`) and
  the contact-configuration integrator (Eq 37) of
  :mod:`drake_grasp.systems` -- for the contacts of the engaged digits;
- :func:`ContactMeasurement`: the contact configuration read back from the
  plant: each engaged fingertip's centre projected on the object (the
  closest boundary point in the object's plane and its polar angle about
  the area centroid). By default (:data:`ESTIMATOR_LOOPS`) the behaviours
  evaluate this measured configuration and the integrator accumulates the
  commanded one, so the estimator's own convergence test (max |Delta psi|
  below the default tolerance, 1e-4 rad) holds in the loop whatever the
  fingers' tracking error;
- :func:`FingertipTargets`: fingertip targets from the commanded contact
  configuration (:func:`fingertip_centres`: the fingertip sphere's centre
  off the contact point by its radius plus a stand-off while the estimator
  runs, along normals that turn round the vertices so that a contact
  crossing a corner does not drag the fingertip through it; squeezed by
  ``squeeze_depth`` once the grasp is formed, along the contact normals or
  along the grasp's internal force, :data:`SQUEEZE_DIRECTIONS`);
- the manipulability reflex (:mod:`drake_grasp.hand.systems`) running
  concurrently, re-posturing the arm and solving the finger joints (it
  settles when M_sys stops rising and wakes up when the contacts move);
- a discrete ``MultibodyPlant`` with ``SceneGraph``: the hand/arm driven by
  position-controlled (PD) actuators, the table, the object as a free prism
  with gravity and Coulomb friction; hydroelastic contact (compliant
  fingertip pads and table top, rigid objects), SAP, 2 ms steps.

The hand/arm is gravity-compensated (gravity is disabled for its model
instances, as a gravity-compensating controller would do), the object is
not. The initial contacts avoid the vertices (:func:`initial_contact_angles`).
Once the estimator has converged and the reflex has settled the grasp is
formed: the arm posture is held, the fingers squeeze, the table is taken
away (its contact with the object is filtered out in the SceneGraph
context) and the object must stay in the hand -- displacement and rotation
relative to the palm within 5 mm and 3 deg -- for 2 s and under a set of
perturbation wrenches (:data:`PERTURBATIONS`). The result reports the
friction numbers that decide it (:class:`GraspResult`).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Optional, Sequence, Tuple

import numpy as np

from .parameters import FINGER_NAMES, HandArmParameters, default_parameters
from .contact_geometry import (
    INITIAL_CONTACT_ANGLES, SQUEEZE_DIRECTIONS, VERTEX_CLEARANCE, VERTEX_ROUNDING, fingertip_centres, friction_use,
    grasp_line_angles, initial_contact_angles, project_on_boundary, rounded_normals, squeeze_displacements, tip_radii)
from .grasp_parameters import ENGAGED_DIGITS, ESTIMATOR_LOOPS, PERTURBATIONS, GraspParameters, grasp_reflex_parameters
from .plant import add_visualization, solve_arm_for_palm
from .reflex import ReflexCore, ReflexParameters, load_models, preshape
from .systems import ContactMeasurement, FingertipTargets, ManipulabilityReflex, PerturbationSchedule

__all__ = [
    "ENGAGED_DIGITS",
    "ESTIMATOR_LOOPS",
    "INITIAL_CONTACT_ANGLES",
    "PERTURBATIONS",
    "SQUEEZE_DIRECTIONS",
    "VERTEX_CLEARANCE",
    "VERTEX_ROUNDING",
    "GraspParameters",
    "GraspResult",
    "ContactMeasurement",
    "FingertipTargets",
    "PerturbationSchedule",
    "build_grasp_diagram",
    "desired_state_selector",
    "fingertip_centres",
    "fingertip_contact_forces",
    "friction_use",
    "grasp_line_angles",
    "grasp_reflex_parameters",
    "initial_contact_angles",
    "project_on_boundary",
    "rounded_normals",
    "run_grasp",
    "set_initial_state",
    "squeeze_displacements",
    "tip_radii",
]


# ----------------------------------------------------------------------------
# Systems


def desired_state_selector(indices, size: int):
    """The (2 k, size) matrix that takes a posture q (size,) to the desired
    state (q[indices], v = 0) of a model instance's k joints (for Drake's
    ``MatrixGain``: the split runs in C++, not in Python at every step)."""
    indices = np.asarray(indices, int)
    matrix = np.zeros((2 * len(indices), size))
    matrix[np.arange(len(indices)), indices] = 1.0
    return matrix


def fingertip_contact_forces(plant, plant_context, object_body, tip_bodies) -> np.ndarray:
    """The contact force each fingertip applies on the object, (n, 3) world
    frame, N (zero for a fingertip not in contact), from the plant's
    ``ContactResults`` (hydroelastic patches and point pairs)."""
    results = plant.get_contact_results_output_port().Eval(plant_context)
    inspector = None
    forces = np.zeros((len(tip_bodies), 3))
    row_of = {body.index(): k for k, body in enumerate(tip_bodies)}
    target = object_body.index()
    for i in range(results.num_hydroelastic_contacts()):
        info = results.hydroelastic_contact_info(i)
        surface = info.contact_surface()
        if inspector is None:
            query = plant.get_geometry_query_input_port().Eval(plant_context)
            inspector = query.inspector()
        body_m = plant.GetBodyFromFrameId(inspector.GetFrameId(surface.id_M())).index()
        body_n = plant.GetBodyFromFrameId(inspector.GetFrameId(surface.id_N())).index()
        force_on_m = info.F_Ac_W().translational()
        if body_m == target and body_n in row_of:
            forces[row_of[body_n]] += force_on_m
        elif body_n == target and body_m in row_of:
            forces[row_of[body_m]] -= force_on_m
    for i in range(results.num_point_pair_contacts()):
        info = results.point_pair_contact_info(i)
        a, b = info.bodyA_index(), info.bodyB_index()
        force_on_b = info.contact_force()
        if b == target and a in row_of:
            forces[row_of[a]] += force_on_b
        elif a == target and b in row_of:
            forces[row_of[b]] -= force_on_b
    return forces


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
    perturbations: object
    visualizer: object = None


def build_grasp_diagram(object_name: str, num_contacts: int, parameters: Optional[HandArmParameters] = None,
                        grasp: Optional[GraspParameters] = None, estimator=None,
                        reflex: Optional[ReflexParameters] = None, theta0=None, meshcat=None) -> GraspDiagram:
    """Build the Fig 14 Diagram for ``object_name`` with ``num_contacts``
    engaged digits (2, 3 or 4)."""
    from pydrake.geometry import SceneGraph  # noqa: F401 (SceneGraph typed handles)
    from pydrake.math import RigidTransform, RotationMatrix
    from pydrake.multibody.parsing import Parser
    from pydrake.multibody.plant import AddMultibodyPlant
    from pydrake.multibody.tree import JointActuatorIndex, PdControllerGains
    from pydrake.systems.framework import DiagramBuilder
    from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput, MatrixGain

    from drake_grasp.diagrams import add_wrench_closure
    from drake_grasp.estimator import EstimatorParameters, contact_configuration
    from drake_grasp.objects import get_object
    from drake_grasp.systems import ContactConfigurationIntegrator

    from .models import TABLE_DIRECTIVES_URL, configure_parser, object_model_url
    from .plant import add_hand_arm, make_hand_arm_plant

    if num_contacts not in ENGAGED_DIGITS:
        raise ValueError(f"the hand grasps with 2, 3 or 4 fingers, not {num_contacts}")
    parameters = parameters or default_parameters()
    grasp = grasp or GraspParameters()
    estimator = estimator or EstimatorParameters()
    reflex = reflex or grasp_reflex_parameters(grasp)
    planar_object = get_object(object_name)
    digits = ENGAGED_DIGITS[num_contacts]
    if theta0 is None:
        theta0 = initial_contact_angles(planar_object, num_contacts)
    psi0 = contact_configuration(planar_object, theta0, num_contacts).reshape(-1)

    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(grasp.plant_config, builder)
    parser = configure_parser(Parser(plant), parameters)
    arm_instance, hand_instance = add_hand_arm(plant, parser, parameters)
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
    core = ReflexCore(probe, models, digits, reflex)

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
    tip_radius = tip_radii(parameters, digits)
    targets0 = X_WO.multiply(np.column_stack(
        [fingertip_centres(planar_object, psi0, tip_radius, grasp.standoff),
         np.full(num_contacts, contact_height)]).T).T
    q_initial, _ = core.solve_fingers(q, targets0)

    wrench_closure = add_wrench_closure(builder, planar_object, num_contacts, estimator)
    integrator = builder.AddNamedSystem(
        "contact_configuration",
        ContactConfigurationIntegrator(num_contacts, 1, estimator.gain, estimator.tolerance, estimator.max_steps,
                                       grasp.control_period, psi0))
    builder.Connect(wrench_closure.gradient_output, integrator.GetInputPort("gradient"))

    tip_frames = [plant.GetFrameByName(f"{digit}_tip", hand_instance) for digit in digits]
    measurement = builder.AddSystem(ContactMeasurement(plant, object_body, planar_object, tip_frames))
    builder.Connect(plant.get_state_output_port(), measurement.GetInputPort("plant_state"))
    if grasp.estimator_loop == "gradient_at_measured":
        # The behaviours evaluate the contacts the hand has; the integrator
        # accumulates the commanded configuration (Eq 37).
        for port in wrench_closure.psi_inputs:
            builder.Connect(measurement.GetOutputPort("psi_measured"), port)
    else:
        # The step is taken from the measured configuration (the
        # integrator's psi_measured port) with the gradient at the estimate.
        for port in wrench_closure.psi_inputs:
            builder.Connect(integrator.GetOutputPort("psi"), port)
        builder.Connect(measurement.GetOutputPort("psi_measured"), integrator.GetInputPort("psi_measured"))

    targets = builder.AddNamedSystem(
        "fingertip_targets",
        FingertipTargets(plant, object_instance, planar_object, num_contacts, tip_radius, grasp.standoff,
                         parameters.contact.squeeze_depth, contact_height, grasp.control_period,
                         grasp.squeeze_direction))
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
    num_q = probe.plant.num_positions()
    for instance, indices, name in ((arm_instance, arm_plant_indices, "arm_desired_state"),
                                    (hand_instance, hand_plant_indices, "hand_desired_state")):
        selector = builder.AddNamedSystem(name, MatrixGain(desired_state_selector(indices, num_q)))
        builder.Connect(reflex_system.GetOutputPort("posture"), selector.get_input_port())
        builder.Connect(selector.get_output_port(), plant.get_desired_state_input_port(instance))

    perturbations = builder.AddSystem(PerturbationSchedule(object_body, PERTURBATIONS, grasp.perturbation_duration))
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
                        psi0, X_WO, perturbations, visualizer)


# ----------------------------------------------------------------------------
# Running it


@dataclass
class GraspResult:
    """What one grasp in the loop measured.

    Angles are rad, lengths m, forces N; :meth:`to_dict` reports degrees and
    millimetres. ``m_sys_before`` is M_sys at the start, ``m_sys_after``
    when the grasp is formed and ``m_sys_without_reflex`` that of the formed
    grasp's contacts with the arm where it started (the reflex's share of
    the difference). ``epsilon`` is the exact epsilon_S (Eq 10 with the exact
    wrench, Eq 6) of the estimator's configuration at the end of the
    estimation, ``epsilon_measured`` that of the configuration read back
    from the plant. ``grasp_line_angles`` are :func:`grasp_line_angles` of
    the measured configuration, to compare with ``atan(friction)``;
    ``force_closure_quality`` is the Ferrari--Canny quality of the measured
    contacts with Coulomb friction ``friction``
    (:func:`drake_grasp.evaluation.force_closure_quality`, 0 when they are
    not in force closure). ``normal_forces`` are the fingertips' normal
    forces at the start of the hold; ``friction_use_hold`` and
    ``friction_use_perturbations`` the largest ``|f_t| / (mu f_n)`` over each
    phase (1: at the edge of the Coulomb cone).
    """

    object_name: str
    num_contacts: int
    digits: tuple
    converged: bool
    steps: int
    convergence_time: float
    formation_time: float
    reflex_steps: int
    reflex_settled: bool
    psi_initial: np.ndarray
    psi_final: np.ndarray
    psi_measured_final: np.ndarray
    epsilon: float
    epsilon_measured: float
    epsilon_fc: float
    epsilon_mc: float
    fingertip_drift: float
    m_sys_before: float
    m_sys_after: float
    m_sys_without_reflex: float
    held: bool
    hold_displacement: float
    hold_rotation: float
    perturbation_displacement: float
    perturbation_rotation: float
    max_displacement: float
    max_rotation: float
    simulated_time: float
    wall_time: float
    cpu_time: float
    squeeze_direction: str = "normal"
    estimator_loop: str = "gradient_at_measured"
    reflex_max_step: float = 0.01
    friction: float = math.nan
    grasp_line_angles: np.ndarray = field(default_factory=lambda: np.zeros(0))
    force_closure_quality: float = math.nan
    normal_forces: np.ndarray = field(default_factory=lambda: np.zeros(0))
    friction_use_hold: float = math.nan
    friction_use_perturbations: float = math.nan
    perturbation_start_time: float = math.inf
    logs: dict = field(repr=False, default_factory=dict)
    handles: object = field(repr=False, default=None)
    html: Optional[str] = None

    @property
    def real_time_factor(self) -> float:
        """Simulated time over wall-clock time."""
        return self.simulated_time / self.wall_time if self.wall_time > 0 else math.inf

    @property
    def cpu_real_time_factor(self) -> float:
        """Simulated time over the process's CPU time (one core; not slowed
        by other processes on the machine)."""
        return self.simulated_time / self.cpu_time if self.cpu_time > 0 else math.inf

    def to_dict(self) -> dict:
        def degrees(values):
            return [math.degrees(float(v)) for v in np.ravel(values)]

        return {
            "object": self.object_name,
            "fingers": self.num_contacts,
            "digits": list(self.digits),
            "converged": self.converged,
            "steps": self.steps,
            "convergence_time": self.convergence_time,
            "formation_time": self.formation_time,
            "reflex_steps": self.reflex_steps,
            "reflex_settled": self.reflex_settled,
            "estimator_loop": self.estimator_loop,
            "theta_initial": self.psi_initial.tolist(),
            "theta_final": self.psi_final.tolist(),
            "theta_measured_final": self.psi_measured_final.tolist(),
            "epsilon": self.epsilon,
            "epsilon_measured": self.epsilon_measured,
            "epsilon_fc": self.epsilon_fc,
            "epsilon_mc": self.epsilon_mc,
            "fingertip_drift_mm": 1000 * self.fingertip_drift,
            "m_sys_before": self.m_sys_before,
            "m_sys_after": self.m_sys_after,
            "m_sys_without_reflex": self.m_sys_without_reflex,
            "squeeze_direction": self.squeeze_direction,
            "friction": self.friction,
            "friction_cone_angle_deg": math.degrees(math.atan(self.friction)),
            "grasp_line_angles_deg": degrees(self.grasp_line_angles),
            "force_closure_quality": self.force_closure_quality,
            "normal_forces_N": [float(f) for f in np.ravel(self.normal_forces)],
            "friction_use_hold": self.friction_use_hold,
            "friction_use_perturbations": self.friction_use_perturbations,
            "perturbation_start_time": self.perturbation_start_time,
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
            "cpu_time": self.cpu_time,
            "real_time_factor": self.real_time_factor,
            "cpu_real_time_factor": self.cpu_real_time_factor,
        }


def _relative_pose_change(X_HO_reference, X_HO):
    displacement = float(np.linalg.norm(X_HO.translation() - X_HO_reference.translation()))
    R = X_HO_reference.rotation().inverse().multiply(X_HO.rotation()).matrix()
    rotation = float(math.acos(max(-1.0, min(1.0, (np.trace(R) - 1) / 2))))
    return displacement, rotation


def set_initial_state(handles: GraspDiagram, root_context) -> None:
    """Put the hand/arm at ``q_initial``, the object on the table and the
    fingertip targets' object pose in a root context of the Diagram."""
    plant = handles.plant
    plant_context = plant.GetMyMutableContextFromRoot(root_context)
    probe = handles.hand_arm
    q = handles.q_initial
    plant.SetPositions(plant_context, plant.GetModelInstanceByName("arm"), q[probe.arm_position_indices])
    hand_indices = np.concatenate([probe.digit_position_indices[d] for d in FINGER_NAMES])
    plant.SetPositions(plant_context, plant.GetModelInstanceByName("hand"), q[np.sort(hand_indices)])
    plant.SetFreeBodyPose(plant_context, handles.object_body, handles.X_WO_initial)
    targets_context = handles.targets.GetMyMutableContextFromRoot(root_context)
    targets_context.SetDiscreteState(handles.targets.object_pose_now(plant.GetPositionsAndVelocities(plant_context)))


def run_grasp(object_name: str, num_contacts: int, parameters: Optional[HandArmParameters] = None,
              grasp: Optional[GraspParameters] = None, estimator=None, reflex: Optional[ReflexParameters] = None,
              theta0=None, meshcat=None, record_html: bool = False, test_hold: bool = True,
              progress=None) -> GraspResult:
    """Run the grasp in the loop: estimate with the reflex concurrently, then
    squeeze, take the table away, hold 2 s and apply the perturbations.

    Args:
        object_name: catalog object.
        num_contacts: 2, 3 or 4 engaged digits.
        parameters, grasp, estimator, reflex: defaults when None.
        theta0: (n,) initial contact angles (default
            :func:`initial_contact_angles`).
        meshcat, record_html: draw in Meshcat; keep ``StaticHtml()``.
        test_hold: run the squeeze, hold and perturbation phases' test.
        progress: optional callable(simulated time) after each chunk.
    """
    from pydrake.geometry import CollisionFilterDeclaration, GeometrySet
    from pydrake.systems.analysis import Simulator

    from drake_grasp.estimator import EstimatorParameters
    from drake_grasp.evaluation import force_closure_quality
    from drake_grasp.sufficiency import sufficiency
    from drake_grasp.wrench import exact_wrench

    parameters = parameters or default_parameters()
    grasp = grasp or GraspParameters()
    handles = build_grasp_diagram(object_name, num_contacts, parameters, grasp, estimator, reflex, theta0, meshcat)
    diagram, plant = handles.diagram, handles.plant
    simulator = Simulator(diagram)
    root = simulator.get_mutable_context()
    plant_context = plant.GetMyMutableContextFromRoot(root)
    set_initial_state(handles, root)
    planar_object = handles.planar_object
    friction = parameters.contact.friction

    integrator_context = handles.integrator.GetMyContextFromRoot(root)
    measurement_context = handles.measurement.GetMyContextFromRoot(root)
    status_port = handles.integrator.GetOutputPort("status")
    if handles.visualizer is not None and record_html:
        handles.visualizer.StartRecording()
    simulator.Initialize()
    wall_start = time.perf_counter()
    cpu_start = time.process_time()
    t = 0.0
    converged = False
    reflex_status = handles.reflex.GetOutputPort("status")
    reflex_context = handles.reflex.GetMyContextFromRoot(root)
    convergence_time = math.nan
    # Grasp formation: until the estimator has converged and the reflex has
    # settled (or the budget is spent).
    while t < grasp.max_estimation_time - 1e-12:
        t = min(t + 0.1, grasp.max_estimation_time)
        simulator.AdvanceTo(t)
        if progress is not None:
            progress(t)
        status = status_port.Eval(integrator_context)
        if status[1] > 0.5 and not converged:
            converged = True
            # The step that met the tolerance was taken at this period.
            convergence_time = float(status[0]) * grasp.control_period
        if converged and reflex_status.Eval(reflex_context)[1] > 0.5:
            break
    formation_time = float(root.get_time())
    if not converged:
        convergence_time = formation_time
    steps = int(status_port.Eval(integrator_context)[0])
    reflex_steps, reflex_settled = reflex_status.Eval(reflex_context)
    # What the reflex contributed: M_sys of the formed grasp's contacts with
    # the arm as it started (fingers solved onto the contacts), when they
    # are within reach of it.
    core = handles.reflex.core
    targets_formed = handles.reflex.GetInputPort("fingertip_targets").Eval(reflex_context).reshape(-1, 3)
    q_unmoved, residual = core.solve_fingers(handles.q_initial, targets_formed)
    m_sys_without_reflex = (core.evaluate(q_unmoved, targets_formed).total
                            if residual <= core.parameters.ik_tolerance else math.nan)
    psi_final = handles.integrator.GetOutputPort("psi").Eval(integrator_context).copy()
    psi_measured = handles.measurement.GetOutputPort("psi_measured").Eval(measurement_context).copy()
    fc_context = handles.wrench_closure.force_closure.GetMyContextFromRoot(root)
    mc_context = handles.wrench_closure.moment_closure.GetMyContextFromRoot(root)
    epsilon_fc = float(handles.wrench_closure.force_closure.GetOutputPort("error").Eval(fc_context)[0])
    epsilon_mc = float(handles.wrench_closure.moment_closure.GetOutputPort("error").Eval(mc_context)[0])

    # The grasp is formed: the reflex holds the arm posture (the fingers
    # still follow their targets), then the fingers squeeze (along the
    # contact normals, or the internal force).
    handles.reflex.hold_posture(handles.reflex.GetMyMutableContextFromRoot(root))
    handles.squeeze_source.get_mutable_source_value(
        handles.squeeze_source.GetMyMutableContextFromRoot(root)).set_value(np.ones(1))
    simulator.AdvanceTo(formation_time + grasp.squeeze_time)

    palm_body = plant.GetBodyByName("palm", plant.GetModelInstanceByName("hand"))
    tip_bodies = [plant.GetFrameByName(f"{d}_tip").body() for d in handles.digits]

    def palm_object_pose():
        X_WH = plant.EvalBodyPoseInWorld(plant_context, palm_body)
        X_WO = plant.EvalBodyPoseInWorld(plant_context, handles.object_body)
        return X_WH.inverse().multiply(X_WO)

    def contact_state():
        """(normal forces (n,), friction use (n,)) at the measured contacts."""
        theta = handles.measurement.GetOutputPort("psi_measured").Eval(measurement_context)
        normals_O = planar_object.inward_normal(theta)
        R_WO = plant.EvalBodyPoseInWorld(plant_context, handles.object_body).rotation().matrix()
        normals_W = np.column_stack([normals_O, np.zeros(len(theta))]) @ R_WO.T
        forces = fingertip_contact_forces(plant, plant_context, handles.object_body, tip_bodies)
        normal, _, use = friction_use(forces, normals_W, friction)
        return normal, use

    nan = math.nan
    hold_displacement = hold_rotation = perturbation_displacement = perturbation_rotation = nan
    use_hold = use_perturbations = nan
    perturbation_start = math.inf
    normal_forces = np.full(num_contacts, nan)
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
        normal_forces = contact_state()[0]
        sample = 0.02

        def watch(until, worst, worst_use):
            now = float(root.get_time())
            while now < until - 1e-12:
                now = min(now + sample, until)
                simulator.AdvanceTo(now)
                change = _relative_pose_change(reference, palm_object_pose())
                use = contact_state()[1]
                worst = (max(worst[0], change[0]), max(worst[1], change[1]))
                worst_use = max(worst_use, float(np.max(use)) if np.all(np.isfinite(use)) else math.inf)
            return worst, worst_use

        (hold_displacement, hold_rotation), use_hold = watch(float(root.get_time()) + grasp.hold_time,
                                                              (0.0, 0.0), 0.0)
        perturbation_start = float(root.get_time())
        handles.perturbations.start(handles.perturbations.GetMyMutableContextFromRoot(root), perturbation_start)
        end = perturbation_start + 2 * grasp.perturbation_duration * len(PERTURBATIONS)
        (perturbation_displacement, perturbation_rotation), use_perturbations = watch(
            end, (hold_displacement, hold_rotation), 0.0)
        held = bool(max(hold_displacement, perturbation_displacement) <= grasp.displacement_limit
                    and max(hold_rotation, perturbation_rotation) <= grasp.rotation_limit)
    wall_time = time.perf_counter() - wall_start
    cpu_time = time.process_time() - cpu_start
    html = None
    if handles.visualizer is not None and record_html:
        handles.visualizer.StopRecording()
        handles.visualizer.PublishRecording()
        html = meshcat.StaticHtml()

    logs = {name: (log.FindLog(root).sample_times(), log.FindLog(root).data()) for name, log in handles.loggers.items()}
    task = (estimator or EstimatorParameters()).task_wrench_for(planar_object)

    def exact_epsilon(theta):
        return float(np.asarray(sufficiency(exact_wrench(planar_object, theta.reshape(1, -1, 1)).w, task)).ravel()[0])

    quality = force_closure_quality(planar_object.contact_point(psi_measured), planar_object.inward_normal(psi_measured),
                                    planar_object.centroid, planar_object.moment_arm, friction).quality
    manipulability_times, manipulability = logs["manipulability"]
    # M_sys when the grasp is formed (before the squeeze moves the targets).
    formed = max(0, int(np.searchsorted(manipulability_times, formation_time, side="right")) - 1)
    return GraspResult(
        object_name=planar_object.name, num_contacts=num_contacts, digits=handles.digits, converged=converged,
        steps=steps, convergence_time=convergence_time, formation_time=formation_time,
        reflex_steps=int(reflex_steps), reflex_settled=bool(reflex_settled > 0.5),
        psi_initial=handles.psi0, psi_final=psi_final,
        psi_measured_final=psi_measured, epsilon=exact_epsilon(psi_final),
        epsilon_measured=exact_epsilon(psi_measured), epsilon_fc=epsilon_fc, epsilon_mc=epsilon_mc,
        fingertip_drift=_fingertip_drift(handles, logs, formation_time),
        m_sys_before=float(manipulability[0, 0]), m_sys_after=float(manipulability[0, formed]),
        m_sys_without_reflex=float(m_sys_without_reflex),
        held=held, hold_displacement=hold_displacement, hold_rotation=hold_rotation,
        perturbation_displacement=perturbation_displacement, perturbation_rotation=perturbation_rotation,
        max_displacement=max(hold_displacement, perturbation_displacement) if test_hold else nan,
        max_rotation=max(hold_rotation, perturbation_rotation) if test_hold else nan,
        simulated_time=float(root.get_time()), wall_time=wall_time, cpu_time=cpu_time,
        squeeze_direction=grasp.squeeze_direction, estimator_loop=grasp.estimator_loop, friction=friction,
        grasp_line_angles=grasp_line_angles(planar_object, psi_measured), force_closure_quality=quality,
        normal_forces=normal_forces, friction_use_hold=use_hold, friction_use_perturbations=use_perturbations,
        perturbation_start_time=perturbation_start,
        logs=logs, handles=handles, html=html)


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
