"""The Diagram of the grasp in the loop (Fig 14): :func:`build_grasp_diagram`.

- the wrench-closure branch of Fig 14 -- force closure, moment closure and
  the Luce composition (:func:`drake_grasp.systems.diagrams.add_wrench_closure`) and
  the contact-configuration integrator (Eq 37) of
  :mod:`drake_grasp.systems.behaviour_systems` -- for the contacts of the engaged digits;
- :class:`~drake_grasp.hand.hand_systems.ContactMeasurement`: the contact
  configuration read back from the plant: each engaged fingertip's centre
  projected on the object (the nearest surface point and the coordinates of
  the ray from the centroid through it: in the object's plane, the polar
  angle about the area centroid; on a solid, the direction angles
  ``(theta, phi)`` about the volume centroid). By default
  (:data:`~drake_grasp.hand.grasp_parameters.ESTIMATOR_LOOPS`) the
  behaviours evaluate this measured configuration and the integrator
  accumulates the commanded one, so the estimator's own convergence test
  (max |Delta psi| below the default tolerance, 1e-4 rad) holds in the loop
  whatever the fingers' tracking error;
- :class:`~drake_grasp.hand.hand_systems.FingertipTargets`: fingertip targets
  from the commanded contact configuration
  (:func:`~drake_grasp.hand.contact_geometry.fingertip_centres`: the
  fingertip sphere's centre off the contact point by its radius plus a
  stand-off while the estimator runs, along normals that turn round the
  vertices (the edges and vertices of a solid) so that a contact crossing a
  corner does not drag the fingertip through it; squeezed by ``squeeze_depth`` once the grasp is formed, along
  the contact normals or along the grasp's internal force,
  :data:`~drake_grasp.hand.contact_geometry.SQUEEZE_DIRECTIONS`);
- the manipulability reflex
  (:class:`~drake_grasp.hand.hand_systems.ManipulabilityReflex`) running
  concurrently, re-posturing the arm and solving the finger joints (it
  settles when M_sys stops rising and wakes up when the contacts move);
- a discrete ``MultibodyPlant`` with ``SceneGraph``
  (:attr:`GraspParameters.plant_config`): the hand/arm driven by
  position-controlled (PD) actuators, the table, the object as a free body
  (a planar object as its prism, a solid as it is,
  :func:`~drake_grasp.hand.model_files.add_object_model`) resting on the table
  with gravity and Coulomb friction; hydroelastic contact (compliant
  fingertip pads and table top, rigid objects), SAP, 2 ms steps;
- :class:`~drake_grasp.hand.hand_systems.PerturbationSchedule`: the hold test's
  perturbation wrenches on the object
  (:func:`~drake_grasp.hand.grasp_parameters.perturbations_for`).

One Diagram serves the planar objects and the solids: the contact
configuration has ``d = coordinate_dim`` coordinates per contact (``theta``,
or ``(theta, phi)``), and the planar loop is the ``d = 1`` case, its plane
the mid-plane of the prism. The hand/arm is gravity-compensated (gravity is
disabled for its model instances, as a gravity-compensating controller would
do), the object is not. A solid rests on the facet nearest its centroid
(:func:`~drake_grasp.hand.contact_geometry.resting_rotation`). The initial
contacts avoid the vertices and edges
(:func:`~drake_grasp.hand.contact_geometry.initial_contacts`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlant
from pydrake.multibody.tree import JointActuatorIndex, PdControllerGains
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput, MatrixGain, Multiplexer

from drake_grasp.systems.diagrams import add_regrasp_supervisor, add_wrench_closure
from drake_grasp.model.estimation_types import EstimatorParameters, contact_configuration
from drake_grasp.geometry.catalog import get_object
from drake_grasp.systems.behaviour_systems import ContactConfigurationIntegrator

from drake_grasp.hand.contact_geometry import (fingertip_centres, initial_contacts, resting_facets, resting_rotation,
                               support_distance, tip_radii)
from drake_grasp.hand.grasp_parameters import ENGAGED_DIGITS, GraspParameters, grasp_reflex_parameters, perturbations_for
from drake_grasp.hand.model_files import TABLE_DIRECTIVES_URL, add_object_model, configure_parser, object_plant_geometry
from drake_grasp.hand.parameters import FINGER_NAMES, HandArmParameters, default_parameters
from drake_grasp.hand.reach import FingertipReach
from drake_grasp.hand.plant import (add_contact_visualization, add_hand_arm, add_visualization, frame_camera, make_hand_arm_plant,
                    solve_arm_for_palm)
from drake_grasp.hand.reflex import ReflexCore, ReflexParameters, load_models, preshape
from drake_grasp.hand.hand_systems import ContactMeasurement, FingertipTargets, ManipulabilityReflex, PerturbationSchedule

__all__ = [
    "GraspDiagram",
    "build_grasp_diagram",
    "desired_state_selector",
    "grasped_object",
    "initial_object_pose",
    "set_initial_state",
]

#: m: the height of a planar object's contacts in its frame (the mid-plane of its prism).
_CONTACT_HEIGHT = 0.0


@dataclass(kw_only=True)
class GraspDiagram:
    """The Diagram of the grasp in the loop and its handles (built with keywords).

    Attributes:
        diagram, plant, scene_graph: the Diagram and its plant and SceneGraph.
        object_body: the object's body in the plant.
        integrator, wrench_closure: the estimator's contact-configuration
            integrator and its behaviours and composition.
        reflex, measurement, targets, perturbations: the hand's systems.
        squeeze_source: the ``squeeze`` input of ``targets`` (0, then 1).
        loggers: name -> ``VectorLogSink`` of the logged ports.
        digits: the engaged digits; object: the object
            (:class:`~drake_grasp.geometry.convex_object.ConvexObject`).
        hand_arm, models: the kinematic hand/arm and the max-manipulability
            models the reflex queries.
        q_initial: (20,) initial posture; psi0: (n d,) initial contact
            configuration, rad (flat, as the integrator holds it);
        X_WO_initial: the object's initial pose.
        perturbations: the PerturbationSchedule.
        visualizer: the MeshcatVisualizer, or None.
        contact_visualizer: Drake's ContactVisualizer on the same Meshcat, or None.
        supervisor: the regrasp supervisor
            (:class:`~drake_grasp.systems.behaviour_systems.RegraspSupervisorSystem`), or None.
    """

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
    object: object
    hand_arm: object
    models: dict
    q_initial: np.ndarray
    psi0: np.ndarray
    X_WO_initial: object
    perturbations: object
    visualizer: object = None
    contact_visualizer: object = None
    supervisor: object = None

    @property
    def num_contacts(self) -> int:
        return len(self.digits)


def desired_state_selector(indices, size: int):
    """The (2 k, size) matrix that takes a posture q (size,) to the desired
    state (q[indices], v = 0) of a model instance's k joints (for Drake's
    ``MatrixGain``: the split runs in C++, not in Python at every step)."""
    indices = np.asarray(indices, int)
    matrix = np.zeros((2 * len(indices), size))
    matrix[np.arange(len(indices)), indices] = 1.0
    return matrix


def grasped_object(obj):
    """The object to grasp: a catalog name (:func:`~drake_grasp.geometry.catalog.get_object`, planar
    objects and solids) or an object itself (a solid from a mesh, say)."""
    return get_object(obj) if isinstance(obj, str) else obj


def _add_plant(builder, obj, parameters: HandArmParameters, grasp: GraspParameters):
    """The plant of ``grasp.plant_config`` with the hand/arm (PD actuators,
    no gravity), the table and the object, finalized.

    Returns:
        (plant, scene_graph, arm_instance, hand_instance, object_instance)
    """
    plant, scene_graph = AddMultibodyPlant(grasp.plant_config, builder)
    parser = configure_parser(Parser(plant), parameters)
    arm_instance, hand_instance = add_hand_arm(plant, parser, parameters)
    parser.AddModels(url=TABLE_DIRECTIVES_URL)
    (object_instance,) = add_object_model(parser, obj, parameters)
    plant.set_gravity_enabled(arm_instance, False)
    plant.set_gravity_enabled(hand_instance, False)
    gains_of = {arm_instance: grasp.arm_gains, hand_instance: grasp.finger_gains}
    for index in range(plant.num_actuators()):
        actuator = plant.get_mutable_joint_actuator(JointActuatorIndex(index))
        p_gain, d_gain = gains_of[actuator.model_instance()]
        actuator.set_controller_gains(PdControllerGains(p=p_gain, d=d_gain))
    plant.Finalize()
    return plant, scene_graph, arm_instance, hand_instance, object_instance


def initial_object_pose(obj, parameters: HandArmParameters, grasp: GraspParameters):
    """X_WO: the object resting on the table, its centroid over ``grasp.object_position``.

    A planar object stands as its prism, its frame's axes along the world's;
    a solid rests on the facet nearest its centroid
    (:func:`~drake_grasp.hand.contact_geometry.resting_rotation`), as low as
    its :func:`~drake_grasp.hand.contact_geometry.support_distance` below
    the centroid allows; both 0.1 mm above the table top.
    """
    table_top = parameters.table.top_center[2]
    x_c, y_c = grasp.object_position
    if obj.plane_normal is not None:  # standing on its extrusion's cap, its plane horizontal
        height = parameters.prism.height
        centroid = np.asarray(obj.centroid, float)
        return RigidTransform(np.array([x_c - centroid[0], y_c - centroid[1], table_top + height / 2 + 1e-4]))
    R_WO = resting_rotation(obj, object_plant_geometry(obj, parameters))
    below = support_distance(object_plant_geometry(obj, parameters), R_WO.T @ np.array([0.0, 0.0, -1.0]))
    p_W_centroid = np.array([x_c, y_c, table_top + below + 1e-4])
    return RigidTransform(RotationMatrix(R_WO), p_W_centroid - R_WO @ np.asarray(obj.centroid, float))


def _initial_posture(core: ReflexCore, obj, X_WO, targets0):
    """The initial posture (20,): palm pointing down (x_H = -z_W, z_H = +x_W)
    above the object's centroid (a planar object's at its contact height)
    at the preshape distance, the engaged fingertips on ``targets0`` (n, 3);
    the idle digits held straight out of the way."""
    probe, models, digits = core.hand_arm, core.models, core.digits
    q = np.zeros(probe.plant.num_positions())
    for digit in FINGER_NAMES:
        if digit not in digits:
            idle = np.array(probe.digits[digit].lower_limits)
            idle[0] = 0.0
            idle[2:] = 0.0
            q[probe.digit_position_indices[digit]] = idle
    d, p_H, _ = preshape(probe, models, digits)
    R_WH = RotationMatrix(np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]]))
    p_contact = X_WO.multiply(obj.in_space(np.asarray(obj.centroid, float), _CONTACT_HEIGHT))
    p_WH = p_contact - R_WH.matrix() @ np.array([d, 0.0, p_H[:, 2].mean()])
    q[probe.arm_position_indices] = (0.0, -0.3, 1.2, 0.7)
    q = solve_arm_for_palm(probe, core.context, p_WH, R_WH.matrix(), q)
    q_initial, _ = core.solve_fingers(q, targets0)
    return q_initial


def _add_estimator_loop(builder, plant, object_body, tip_frames, obj, estimator: EstimatorParameters,
                        grasp: GraspParameters, psi0, excluded_faces=(), reach=None):
    """The behaviours, their composition and the integrator (Eq 37) for the
    contacts, and the contact measurement closing the loop through the plant
    (:data:`~drake_grasp.hand.grasp_parameters.ESTIMATOR_LOOPS`); with a
    relocation budget (``estimator.regrasp``) the regrasp supervisor between
    the composition and the integrator
    (:func:`~drake_grasp.systems.diagrams.add_regrasp_supervisor`, reading the
    configuration the behaviours read; no contact moved onto
    ``excluded_faces``, the fingers bound for one face not crossing, no
    relocation ``reach`` refuses).

    Returns:
        (wrench_closure, integrator, measurement, supervisor or None)
    """
    num_contacts = len(tip_frames)
    wrench_closure = add_wrench_closure(builder, obj, num_contacts, estimator)
    supervised = bool(estimator.relocation_budget)
    # The stopping rule's step measure is the composition's (a supervised run's; the planar and
    # spatial results of the published composition keep the integrator's default).
    measure = {"step_measure": estimator.composition().step_measure} if supervised else {}
    integrator = builder.AddNamedSystem(
        "contact_configuration",
        ContactConfigurationIntegrator(num_contacts, obj.coordinate_dim, gain=estimator.gain,
                                       tolerance=estimator.tolerance, max_steps=estimator.max_steps,
                                       period=grasp.control_period, psi0=psi0, **measure))

    measurement = builder.AddSystem(ContactMeasurement(plant, object_body, obj, tip_frames))
    builder.Connect(plant.get_state_output_port(), measurement.GetInputPort("plant_state"))
    if grasp.estimator_loop == "gradient_at_measured":
        # The behaviours evaluate the contacts the hand has; the integrator
        # accumulates the commanded configuration (Eq 37).
        psi_seen = measurement.GetOutputPort("psi_measured")
    else:
        # The step is taken from the measured configuration (the
        # integrator's psi_measured port) with the gradient at the estimate.
        psi_seen = integrator.GetOutputPort("psi")
        builder.Connect(measurement.GetOutputPort("psi_measured"), integrator.GetInputPort("psi_measured"))
    for port in wrench_closure.psi_inputs:
        builder.Connect(psi_seen, port)
    supervisor = None
    if supervised:
        supervisor = add_regrasp_supervisor(builder, obj, num_contacts, estimator, wrench_closure, integrator,
                                            psi_seen, period=grasp.control_period,
                                            psi0=psi0.reshape(num_contacts, -1), excluded_faces=excluded_faces,
                                            least_motion=True, reach=reach)
    else:
        builder.Connect(wrench_closure.gradient_output, integrator.GetInputPort("gradient"))
    return wrench_closure, integrator, measurement, supervisor


def _add_reflex(builder, plant, instances, targets, core: ReflexCore, q_initial, reflex: ReflexParameters):
    """The manipulability reflex on the fingertip targets and the desired
    states of the arm's and the hand's PD actuators from its posture.

    Args:
        instances: (arm_instance, hand_instance) of ``plant``.
        targets: the FingertipTargets in ``builder``.
    """
    probe = core.hand_arm
    reflex_system = builder.AddSystem(ManipulabilityReflex(probe, core.models, core.digits, q_initial, reflex))
    builder.Connect(targets.GetOutputPort("fingertip_targets"), reflex_system.GetInputPort("fingertip_targets"))
    # The reflex's posture is the q of the 20-joint plant; a model
    # instance's desired state lists its joints in increasing q index.
    arm_plant_indices = np.sort(probe.arm_position_indices)
    hand_plant_indices = np.sort(np.concatenate([probe.digit_position_indices[dg] for dg in FINGER_NAMES]))
    num_q = probe.plant.num_positions()
    arm_instance, hand_instance = instances
    for instance, indices, name in ((arm_instance, arm_plant_indices, "arm_desired_state"),
                                    (hand_instance, hand_plant_indices, "hand_desired_state")):
        selector = builder.AddNamedSystem(name, MatrixGain(desired_state_selector(indices, num_q)))
        builder.Connect(reflex_system.GetOutputPort("posture"), selector.get_input_port())
        builder.Connect(selector.get_output_port(), plant.get_desired_state_input_port(instance))
    return reflex_system


def _add_loggers(builder, period: float, plant, integrator, measurement, wrench_closure, reflex_system) -> dict:
    """Loggers of the estimator, the reflex and the plant state every
    ``period``, by name."""
    return {
        "psi": LogVectorOutput(integrator.GetOutputPort("psi"), builder, period),
        "psi_measured": LogVectorOutput(measurement.GetOutputPort("psi_measured"), builder, period),
        "status": LogVectorOutput(integrator.GetOutputPort("status"), builder, period),
        "error_fc": LogVectorOutput(wrench_closure.force_closure.GetOutputPort("error"), builder, period),
        "error_mc": LogVectorOutput(wrench_closure.moment_closure.GetOutputPort("error"), builder, period),
        "activations": LogVectorOutput(wrench_closure.composition.GetOutputPort("activations"), builder, period),
        "posture": LogVectorOutput(reflex_system.GetOutputPort("posture"), builder, period),
        "manipulability": LogVectorOutput(reflex_system.GetOutputPort("manipulability"), builder, period),
        "plant_state": LogVectorOutput(plant.get_state_output_port(), builder, period),
    }


def build_grasp_diagram(object_name, num_contacts: int, parameters: Optional[HandArmParameters] = None,
                        grasp: Optional[GraspParameters] = None, estimator: Optional[EstimatorParameters] = None,
                        reflex: Optional[ReflexParameters] = None, theta0=None, meshcat=None) -> GraspDiagram:
    """Build the Fig 14 Diagram for ``object_name`` with ``num_contacts``
    engaged digits (2, 3 or 4).

    Args:
        object_name: a catalog object (planar or solid) or an object
            (:func:`grasped_object`).
        num_contacts: 2, 3 or 4 (:data:`~drake_grasp.hand.grasp_parameters.ENGAGED_DIGITS`).
        parameters, grasp, estimator: defaults when None.
        reflex: default :func:`~drake_grasp.hand.grasp_parameters.grasp_reflex_parameters`.
        theta0: initial contacts, rad: (n,) angles in the plane, (n, 2)
            ``(theta, phi)`` on a solid (default
            :func:`~drake_grasp.hand.contact_geometry.initial_contacts`).
        meshcat: an optional ``pydrake.geometry.Meshcat`` to draw in (the
            scene and the contact forces).
    """
    if num_contacts not in ENGAGED_DIGITS:
        raise ValueError(f"the hand grasps with 2, 3 or 4 fingers, not {num_contacts}")
    parameters = parameters or default_parameters()
    grasp = grasp or GraspParameters()
    estimator = estimator or EstimatorParameters()
    reflex = reflex or grasp_reflex_parameters(grasp)
    obj = grasped_object(object_name)
    digits = ENGAGED_DIGITS[num_contacts]
    X_WO = initial_object_pose(obj, parameters, grasp)
    if theta0 is None:
        theta0 = initial_contacts(obj, num_contacts, X_WO.rotation().matrix())
    psi0 = contact_configuration(obj, theta0, num_contacts).reshape(-1)

    builder = DiagramBuilder()
    plant, scene_graph, arm_instance, hand_instance, object_instance = _add_plant(builder, obj, parameters, grasp)
    object_body = plant.GetBodyByName(obj.name, object_instance)

    # The kinematic hand/arm (20 joints) the reflex queries.
    probe = make_hand_arm_plant(parameters)
    models = load_models(probe)
    core = ReflexCore(probe, models, digits, reflex)

    # Initial targets with the stand-off.
    tip_radius = tip_radii(parameters, digits)
    coordinates0 = obj.coordinates(psi0.reshape(num_contacts, obj.coordinate_dim))
    targets0 = X_WO.multiply(obj.in_space(fingertip_centres(obj, coordinates0, tip_radius, grasp.standoff),
                                      _CONTACT_HEIGHT).T).T
    q_initial = _initial_posture(core, obj, X_WO, targets0)

    tip_frames = [plant.GetFrameByName(f"{digit}_tip", hand_instance) for digit in digits]
    # The supervisor chooses only relocations whose fingertip targets the fingers reach, the arm
    # held (the reach check solves the fingers' IK with the core that found the initial posture).
    shares = np.arange(1, grasp.reach_waypoints + 1) / grasp.reach_waypoints
    reach = (FingertipReach(core, plant, object_body, obj, tip_radius, grasp.standoff, _CONTACT_HEIGHT,
                            grasp.lift_height, grasp.reach_tolerance, shares)
             if estimator.relocation_budget else None)
    wrench_closure, integrator, measurement, supervisor = _add_estimator_loop(
        builder, plant, object_body, tip_frames, obj, estimator, grasp, psi0,
        resting_facets(obj, X_WO.rotation().matrix()), reach)
    lift_and_place = None if supervisor is None else (grasp.lift_height, grasp.relocation_time)
    targets = builder.AddNamedSystem(
        "fingertip_targets",
        FingertipTargets(plant, object_instance, obj, num_contacts, tip_radius=tip_radius, standoff=grasp.standoff,
                         squeeze_depth=parameters.contact.squeeze_depth, contact_height=_CONTACT_HEIGHT,
                         period=grasp.control_period, direction=grasp.squeeze_direction,
                         lift_and_place=lift_and_place))
    squeeze_source = builder.AddNamedSystem("squeeze", ConstantVectorSource(np.zeros(1)))
    builder.Connect(integrator.GetOutputPort("psi"), targets.GetInputPort("psi"))
    builder.Connect(plant.get_state_output_port(), targets.GetInputPort("plant_state"))
    builder.Connect(squeeze_source.get_output_port(), targets.GetInputPort("squeeze"))
    if supervisor is not None:
        # A relocated finger lifts and places (or slides); the integrator waits for it.
        for name in ("relocations", "relocated_psi", "moving"):
            builder.Connect(supervisor.GetOutputPort(name), targets.GetInputPort(name))
        builder.Connect(measurement.GetOutputPort("fingertips_in_object"), targets.GetInputPort("fingertips_in_object"))
        builder.Connect(targets.GetOutputPort("paused"), integrator.GetInputPort("paused"))
    reflex_system = _add_reflex(builder, plant, (arm_instance, hand_instance), targets, core, q_initial, reflex)
    if supervisor is not None:
        # The reach check reads the reflex's posture (the arm held there) and the object's pose.
        hand_state = builder.AddNamedSystem("reach_input", Multiplexer([reach.num_q, plant.num_multibody_states()]))
        builder.Connect(reflex_system.GetOutputPort("posture"), hand_state.get_input_port(0))
        builder.Connect(plant.get_state_output_port(), hand_state.get_input_port(1))
        builder.Connect(hand_state.get_output_port(0), supervisor.GetInputPort("reach_input"))

    perturbations = builder.AddSystem(PerturbationSchedule(object_body, perturbations_for(obj),
                                                           grasp.perturbation_duration))
    builder.Connect(perturbations.get_output_port(), plant.get_applied_spatial_force_input_port())

    loggers = _add_loggers(builder, grasp.control_period, plant, integrator, measurement, wrench_closure,
                           reflex_system)
    if supervisor is not None:
        loggers["paused"] = LogVectorOutput(targets.GetOutputPort("paused"), builder, grasp.control_period)
        loggers["fingertip_targets"] = LogVectorOutput(targets.GetOutputPort("fingertip_targets"), builder,
                                                       grasp.control_period)
    visualizer = contact_visualizer = None
    if meshcat is not None:
        visualizer = add_visualization(builder, scene_graph, meshcat)
        contact_visualizer = add_contact_visualization(builder, plant, meshcat)
        _frame_the_grasp(meshcat, probe, q_initial, obj, X_WO, parameters)
    diagram = builder.Build()
    diagram.set_name(f"grasp_in_the_loop_{obj.name}_{num_contacts}")
    return GraspDiagram(diagram=diagram, plant=plant, scene_graph=scene_graph, object_body=object_body,
                        integrator=integrator, reflex=reflex_system, measurement=measurement, targets=targets,
                        squeeze_source=squeeze_source, wrench_closure=wrench_closure, loggers=loggers,
                        digits=digits, object=obj, hand_arm=probe, models=models, q_initial=q_initial,
                        psi0=psi0, X_WO_initial=X_WO, perturbations=perturbations, visualizer=visualizer,
                        contact_visualizer=contact_visualizer, supervisor=supervisor)


def _frame_the_grasp(meshcat, probe, q_initial, obj, X_WO, parameters: HandArmParameters) -> None:
    """Point the Meshcat camera at the hand and the object: the palm, the fingertips and the
    object's extent (:func:`~drake_grasp.hand.plant.frame_camera`)."""
    context = probe.plant.CreateDefaultContext()
    probe.plant.SetPositions(context, q_initial)
    palm = probe.plant.CalcPointsPositions(context, probe.palm_frame(), np.zeros(3), probe.plant.world_frame()).ravel()
    tips = probe.fingertip_positions(context, FINGER_NAMES)
    geometry = object_plant_geometry(obj, parameters)
    reach = max(support_distance(geometry, axis) for axis in np.vstack([np.eye(3), -np.eye(3)]))
    centre = X_WO.multiply(np.asarray(geometry.centroid, float))
    corners = centre + reach * np.vstack([np.eye(3), -np.eye(3)])
    frame_camera(meshcat, np.vstack([palm, tips, corners]))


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
    targets_context.SetDiscreteState(handles.targets.pose_group,
                                     plant.GetPositions(plant_context, handles.object_body.model_instance()))
