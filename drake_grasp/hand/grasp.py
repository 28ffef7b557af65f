"""The grasp in the loop (Fig 14, Fig 15) and whether it holds:
:func:`run_grasp`.

The Diagram (:func:`~drake_grasp.hand.grasp_diagram.build_grasp_diagram`)
runs in a Simulator (:func:`start_grasp`) through one function per phase:

1. :func:`form_grasp` -- the estimator and the reflex run concurrently
   until the estimator has converged and the reflex has settled (or the
   budget ``max_estimation_time`` is spent): the grasp is formed;
2. :func:`squeeze` -- the arm posture is held and the fingers squeeze
   (along the contact normals or the grasp's internal force);
3. :func:`release` -- the table is taken away (its contact with the object
   is filtered out in the SceneGraph context);
4. :func:`hold` -- the object must stay in the hand -- displacement and
   rotation relative to the palm within 5 mm and 3 deg -- for 2 s;
5. :func:`perturb` -- and under a set of perturbation wrenches
   (:data:`~drake_grasp.hand.grasp_parameters.PERTURBATIONS`).

The result (:class:`~drake_grasp.hand.grasp_result.GraspResult`) reports the
estimator, the reflex, the hold test and the friction numbers that decide it,
as the records of :mod:`~drake_grasp.hand.grasp_result`.
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass
from functools import cached_property
from typing import Optional

import numpy as np
from pydrake.geometry import CollisionFilterDeclaration, GeometrySet
from pydrake.systems.analysis import Simulator

from drake_grasp.model.estimation_types import RegraspRecord
from drake_grasp.model.estimation_types import EstimatorParameters
from drake_grasp.model.evaluation import force_closure_quality
from drake_grasp.model.sufficiency import sufficiency
from drake_grasp.base.wrench import exact_wrench
from drake_grasp.systems.behaviour_systems import IntegratorStatus

from drake_grasp.hand.contact_geometry import contact_coordinates, friction_use, grasp_line_angles
from drake_grasp.hand.grasp_diagram import GraspDiagram, build_grasp_diagram, set_initial_state
from drake_grasp.hand.grasp_measures import facet_set_residual, pad_patches, soft_finger_quality, torsion_use
from drake_grasp.hand.grasp_parameters import GraspParameters
from drake_grasp.hand.grasp_result import (
    Formation, GraspHold, GraspMeasures, GraspResult, GraspSolid, GraspTiming, HoldPhase, RegraspTally)
from drake_grasp.hand.hand_systems import ReflexStatus
from drake_grasp.hand.parameters import HandArmParameters, default_parameters
from drake_grasp.hand.reflex import ReflexParameters

__all__ = [
    "GraspSimulation",
    "fingertip_contact_forces",
    "form_grasp",
    "hold",
    "perturb",
    "perturbation_label",
    "release",
    "run_grasp",
    "squeeze",
    "start_grasp",
]

#: s of simulated time between two checks of grasp formation.
_FORMATION_CHUNK = 0.1
#: s between two samples of the object's pose in the hand during the hold test.
_HOLD_SAMPLE = 0.02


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


@dataclass
class GraspSimulation:
    """A Simulator of the grasp Diagram and the queries its phases share.

    Attributes:
        handles: the Diagram and its parts.
        simulator: the ``Simulator``; root: its (root) context.
        plant_context: the plant's context in ``root``.
        friction: mu of the fingertip contacts.
    """

    handles: GraspDiagram
    simulator: object
    root: object
    plant_context: object
    friction: float

    @property
    def time(self) -> float:
        """s, the simulated time."""
        return float(self.root.get_time())

    @cached_property
    def _palm_body(self):
        plant = self.handles.plant
        return plant.GetBodyByName("palm", plant.GetModelInstanceByName("hand"))

    @cached_property
    def _tip_bodies(self):
        return [self.handles.plant.GetFrameByName(f"{d}_tip").body() for d in self.handles.digits]

    def palm_object_pose(self):
        """X_HO, the object's pose in the palm frame."""
        plant = self.handles.plant
        X_WH = plant.EvalBodyPoseInWorld(self.plant_context, self._palm_body)
        X_WO = plant.EvalBodyPoseInWorld(self.plant_context, self.handles.object_body)
        return X_WH.inverse().multiply(X_WO)

    @property
    def in_space(self) -> bool:
        """Whether the object is a solid, its contacts in no one plane (its hold test also watches
        the pads' torsion)."""
        return self.handles.object.plane_normal is None

    def pad_patches(self):
        """The fingertip pads' pressure patches on the object
        (:func:`~drake_grasp.hand.grasp_measures.pad_patches`)."""
        return pad_patches(self.handles.plant, self.plant_context, self.handles.object_body, self._tip_bodies,
                           self.friction)

    def contact_state(self):
        """(normal forces (n,), friction use (n,)) at the fingertips' contacts (the nearest
        surface points of the fingertip centres, where the pads touch the object)."""
        handles, plant = self.handles, self.handles.plant
        measurement = handles.measurement
        obj = handles.object
        centres = measurement.GetOutputPort("fingertips_in_object").Eval(
            measurement.GetMyContextFromRoot(self.root)).reshape(-1, 3)
        _, touching = obj.nearest_surface_point(centres[:, :obj.coordinate_dim + 1])
        normals_O = obj.inward_normal(touching)
        R_WO = plant.EvalBodyPoseInWorld(self.plant_context, handles.object_body).rotation().matrix()
        normals_W = obj.in_space(normals_O) @ R_WO.T
        forces = fingertip_contact_forces(plant, self.plant_context, handles.object_body, self._tip_bodies)
        normal, _, use = friction_use(forces, normals_W, self.friction)
        return normal, use


def start_grasp(handles: GraspDiagram, friction: float, record_html: bool = False) -> GraspSimulation:
    """A Simulator of the Diagram in its initial state
    (:func:`~drake_grasp.hand.grasp_diagram.set_initial_state`), initialized,
    recording for Meshcat's ``StaticHtml`` if asked."""
    simulator = Simulator(handles.diagram)
    root = simulator.get_mutable_context()
    plant_context = handles.plant.GetMyMutableContextFromRoot(root)
    set_initial_state(handles, root)
    if handles.visualizer is not None and record_html:
        handles.visualizer.StartRecording()
    simulator.Initialize()
    return GraspSimulation(handles, simulator, root, plant_context, friction)


def form_grasp(simulation: GraspSimulation, grasp: GraspParameters, progress=None) -> Formation:
    """Grasp formation: simulate until the estimator has converged and the
    reflex has settled, or ``grasp.max_estimation_time`` is spent. With the
    regrasp supervisor the estimator has converged when the supervisor has
    finished (no relocation left that improves the grasp, or its budget
    spent) and no finger is in transit; the convergence time is then the
    end of the chunk in which it finished. Each relocation restarts the
    estimator, and gives formation ``grasp.max_estimation_time`` more.

    Args:
        progress: optional callable(simulated time) after each chunk.
    """
    handles, simulator, root = simulation.handles, simulation.simulator, simulation.root
    integrator_context = handles.integrator.GetMyContextFromRoot(root)
    measurement_context = handles.measurement.GetMyContextFromRoot(root)
    status_port = handles.integrator.GetOutputPort("status")
    reflex_status = handles.reflex.GetOutputPort("status")
    reflex_context = handles.reflex.GetMyContextFromRoot(root)
    supervisor = handles.supervisor

    def supervisor_finished() -> bool:
        if supervisor is None:
            return True
        paused = handles.targets.GetOutputPort("paused").Eval(handles.targets.GetMyContextFromRoot(root))[0]
        return bool(supervisor.GetOutputPort("finished").Eval(supervisor.GetMyContextFromRoot(root))[0]
                    and not paused)

    def budget() -> float:
        if supervisor is None:
            return grasp.max_estimation_time
        relocations = supervisor.GetOutputPort("relocations").Eval(supervisor.GetMyContextFromRoot(root))[0]
        return grasp.max_estimation_time * (1.0 + float(relocations))

    t = 0.0
    converged = False
    convergence_time = math.nan
    while t < budget() - 1e-12:
        t = min(t + _FORMATION_CHUNK, budget())
        simulator.AdvanceTo(t)
        if progress is not None:
            progress(t)
        status = IntegratorStatus(status_port.Eval(integrator_context))
        if status.converged and not converged and supervisor_finished():
            converged = True
            # The step that met the tolerance was taken at this period (unsupervised).
            convergence_time = float(status.steps) * grasp.control_period if supervisor is None else t
        if converged and ReflexStatus(reflex_status.Eval(reflex_context)).settled:
            break
    formation_time = simulation.time
    if not converged:
        convergence_time = formation_time
    steps = int(IntegratorStatus(status_port.Eval(integrator_context)).steps)
    reflex_now = ReflexStatus(reflex_status.Eval(reflex_context))
    reflex_steps, reflex_settled = reflex_now.steps, bool(reflex_now.settled)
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
    regrasp = None
    if supervisor is not None:
        tally = supervisor.GetOutputPort("tally").Eval(supervisor.GetMyContextFromRoot(root))
        counts = {name: int(round(float(value))) for name, value in zip(RegraspRecord.FIELDS, tally)}
        if supervisor.reach is not None:
            declined, refused = supervisor.GetOutputPort("declined").Eval(supervisor.GetMyContextFromRoot(root))
            counts.update(declined=int(round(float(declined))), refused=int(round(float(refused))))
        regrasp = RegraspTally(**counts)
    return Formation(converged=converged, steps=steps, convergence_time=convergence_time,
                     formation_time=formation_time, reflex_steps=int(reflex_steps), reflex_settled=reflex_settled,
                     m_sys_without_reflex=float(m_sys_without_reflex), psi_final=psi_final,
                     psi_measured=psi_measured, epsilon_fc=epsilon_fc, epsilon_mc=epsilon_mc, regrasp=regrasp)


def squeeze(simulation: GraspSimulation, grasp: GraspParameters, formation_time: float) -> None:
    """The grasp is formed: the reflex holds the arm posture (the fingers
    still follow their targets), then the fingers squeeze (along the contact
    normals, or the internal force) for ``grasp.squeeze_time``."""
    handles, root = simulation.handles, simulation.root
    handles.reflex.hold_posture(handles.reflex.GetMyMutableContextFromRoot(root))
    handles.squeeze_source.get_mutable_source_value(
        handles.squeeze_source.GetMyMutableContextFromRoot(root)).set_value(np.ones(1))
    simulation.simulator.AdvanceTo(formation_time + grasp.squeeze_time)


def release(simulation: GraspSimulation) -> None:
    """Take the table away: no contact between it and the object from now
    on (a collision filter in the SceneGraph context)."""
    handles, plant = simulation.handles, simulation.handles.plant
    table_set = GeometrySet(plant.GetCollisionGeometriesForBody(plant.GetBodyByName("table_top")))
    object_set = GeometrySet(plant.GetCollisionGeometriesForBody(handles.object_body))
    scene_context = handles.scene_graph.GetMyMutableContextFromRoot(simulation.root)
    handles.scene_graph.collision_filter_manager(scene_context).Apply(
        CollisionFilterDeclaration().ExcludeBetween(table_set, object_set))


def _relative_pose_change(X_HO_reference, X_HO):
    displacement = float(np.linalg.norm(X_HO.translation() - X_HO_reference.translation()))
    R = X_HO_reference.rotation().inverse().multiply(X_HO.rotation()).matrix()
    rotation = float(math.acos(max(-1.0, min(1.0, (np.trace(R) - 1) / 2))))
    return displacement, rotation


def _watch(simulation: GraspSimulation, reference, until: float, worst, worst_use: float, worst_torsion=None,
           record=None):
    """Simulate to ``until``, sampling the object's pose in the hand against
    ``reference``, the friction use and (when ``worst_torsion`` is given, a
    solid's test) the pads' torsion use every :data:`_HOLD_SAMPLE`; each
    sample's (time, displacement, rotation) is appended to ``record`` if given.

    Returns:
        ((largest displacement m, largest rotation rad), largest friction
        use, largest torsion use or None), from ``worst``, ``worst_use`` and
        ``worst_torsion`` on.
    """
    now = simulation.time
    while now < until - 1e-12:
        now = min(now + _HOLD_SAMPLE, until)
        try:
            simulation.simulator.AdvanceTo(now)
        except RuntimeError as error:  # e.g. SAP failing on an object knocked away
            raise _PlantFailed(simulation.time, str(error).split(".")[0]) from None
        change = _relative_pose_change(reference, simulation.palm_object_pose())
        use = simulation.contact_state()[1]
        worst = (max(worst[0], change[0]), max(worst[1], change[1]))
        worst_use = max(worst_use, float(np.max(use)) if np.all(np.isfinite(use)) else math.inf)
        if worst_torsion is not None:
            worst_torsion = max(worst_torsion, float(np.max(torsion_use(simulation.pad_patches()))))
        if record is not None:
            record.append((now, change[0], change[1]))
    return worst, worst_use, worst_torsion


class _PlantFailed(Exception):
    """The plant's simulation stopped during the hold test (at ``time``, for ``reason``)."""

    def __init__(self, time: float, reason: str):
        super().__init__(reason)
        self.time, self.reason = time, reason

    @property
    def lost(self) -> str:
        return f"the simulation failed at t = {self.time:.2f} s ({self.reason})"


def perturbation_label(perturbation) -> str:
    """``"force +x"``, ``"torque -z"``, ...: the one axis a perturbation (force, torque) acts
    along or about (``"wrench"`` for a mixed one)."""
    force, torque = (np.asarray(v, float) for v in perturbation)
    for kind, vector in (("force", force), ("torque", torque)):
        if np.count_nonzero(vector) == 1 and not np.any(force if kind == "torque" else torque):
            axis = int(np.flatnonzero(vector)[0])
            return f"{kind} {'+' if vector[axis] > 0 else '-'}{'xyz'[axis]}"
    return "wrench"


def hold(simulation: GraspSimulation, grasp: GraspParameters) -> GraspHold:
    """The gravity hold: the object's pose in the hand and the friction use
    for ``grasp.hold_time`` after the release (the perturbations not yet run)."""
    reference = simulation.palm_object_pose()
    normal_forces = simulation.contact_state()[0]
    coefficients = simulation.pad_patches().torsion_coefficients if simulation.in_space else None
    try:
        (displacement, rotation), use, torsion = _watch(simulation, reference, simulation.time + grasp.hold_time,
                                                        (0.0, 0.0), 0.0, 0.0 if simulation.in_space else None)
    except _PlantFailed as failure:
        return GraspHold(normal_forces=normal_forces, reference=reference,
                         gravity=HoldPhase(math.inf, math.inf, math.inf), torsion_coefficients=coefficients,
                         lost=failure.lost)
    return GraspHold(normal_forces=normal_forces, reference=reference,
                     gravity=HoldPhase(displacement, rotation, use, torsion), torsion_coefficients=coefficients)


def perturb(simulation: GraspSimulation, grasp: GraspParameters, test: GraspHold) -> GraspHold:
    """The perturbations after the hold: each wrench of
    :data:`~drake_grasp.hand.grasp_parameters.PERTURBATIONS` for
    ``grasp.perturbation_duration`` and as long a rest; ``test`` completed
    with what they did and whether the grasp held throughout."""
    start = simulation.time
    if test.lost:  # the simulation already failed during the hold
        return dataclasses.replace(test, perturbation_start_time=start)
    schedule = simulation.handles.perturbations
    schedule.start(schedule.GetMyMutableContextFromRoot(simulation.root), start)
    end = start + 2 * grasp.perturbation_duration * len(schedule.perturbations)
    record = [] if simulation.in_space else None
    gravity = test.gravity
    try:
        (displacement, rotation), use, torsion = _watch(simulation, test.reference, end,
                                                        (gravity.displacement, gravity.rotation), 0.0,
                                                        0.0 if simulation.in_space else None, record)
    except _PlantFailed as failure:
        return dataclasses.replace(test, perturbation_start_time=start,
                                   perturbations=HoldPhase(math.inf, math.inf, math.inf), held=False,
                                   lost=failure.lost)
    held = bool(max(gravity.displacement, displacement) <= grasp.displacement_limit
                and max(gravity.rotation, rotation) <= grasp.rotation_limit)
    lost = ""
    if record is not None and not held:
        within = gravity.displacement <= grasp.displacement_limit and gravity.rotation <= grasp.rotation_limit
        lost = "gravity"
        if within:  # the first sample past a limit, and the perturbation active then (or the rest after it)
            t = next(t for t, d, r in record if d > grasp.displacement_limit or r > grasp.rotation_limit)
            index = min(int((t - start - 1e-9) // (2 * grasp.perturbation_duration)), len(schedule.perturbations) - 1)
            lost = perturbation_label(schedule.perturbations[index])
    return dataclasses.replace(test, perturbation_start_time=start,
                               perturbations=HoldPhase(displacement, rotation, use, torsion), held=held, lost=lost)


def _stop_recording(simulation: GraspSimulation, meshcat) -> Optional[str]:
    visualizer = simulation.handles.visualizer
    if visualizer is None:
        return None
    visualizer.StopRecording()
    visualizer.PublishRecording()
    return meshcat.StaticHtml()


def run_grasp(object_name: str, num_contacts: int, parameters: Optional[HandArmParameters] = None,
              grasp: Optional[GraspParameters] = None, estimator: Optional[EstimatorParameters] = None,
              reflex: Optional[ReflexParameters] = None, theta0=None, meshcat=None, record_html: bool = False,
              test_hold: bool = True, progress=None) -> GraspResult:
    """Run the grasp in the loop: estimate with the reflex concurrently, then
    squeeze, take the table away, hold 2 s and apply the perturbations.

    Args:
        object_name: a catalog object's name, planar or solid, or an object (a solid from a
            mesh, :func:`~drake_grasp.geometry.meshes.load_mesh_object`).
        num_contacts: 2, 3 or 4 engaged digits.
        parameters, grasp, estimator, reflex: defaults when None.
        theta0: (n,) initial contact angles (default
            :func:`~drake_grasp.hand.contact_geometry.initial_contact_angles`).
        meshcat, record_html: draw in Meshcat; keep ``StaticHtml()``.
        test_hold: run the release, hold and perturbation phases.
        progress: optional callable(simulated time) after each chunk.
    """
    parameters = parameters or default_parameters()
    grasp = grasp or GraspParameters()
    handles = build_grasp_diagram(object_name, num_contacts, parameters, grasp, estimator, reflex, theta0, meshcat)
    simulation = start_grasp(handles, parameters.contact.friction, record_html)
    wall_start = time.perf_counter()
    cpu_start = time.process_time()
    formation = form_grasp(simulation, grasp, progress)
    squeeze(simulation, grasp, formation.formation_time)
    test = None
    if test_hold:
        release(simulation)
        test = perturb(simulation, grasp, hold(simulation, grasp))
    wall_time = time.perf_counter() - wall_start
    cpu_time = time.process_time() - cpu_start
    html = _stop_recording(simulation, meshcat) if record_html else None
    return _grasp_result(simulation, grasp, estimator or EstimatorParameters(), formation, test,
                         GraspTiming(simulation.time, wall_time, cpu_time), html)


def _grasp_result(simulation: GraspSimulation, grasp: GraspParameters, estimator: EstimatorParameters,
                  formation: Formation, test: Optional[GraspHold], timing: GraspTiming,
                  html: Optional[str]) -> GraspResult:
    """The :class:`~drake_grasp.hand.grasp_result.GraspResult` of the phases: the logs, the exact
    epsilon_S of the final configurations, the force-closure quality and M_sys (``test``: the hold
    test, None when it did not run)."""
    handles, root = simulation.handles, simulation.root
    obj = handles.object
    n, d = handles.num_contacts, obj.coordinate_dim
    logs = {name: (log.FindLog(root).sample_times(), log.FindLog(root).data()) for name, log in handles.loggers.items()}
    task = estimator.task_wrench_for(obj)

    def exact_epsilon(psi):
        return float(np.asarray(sufficiency(exact_wrench(obj, psi.reshape(1, n, d)).w, task)).ravel()[0])

    psi_measured = formation.psi_measured
    measured = contact_coordinates(obj, psi_measured, n)
    points, normals = obj.contact_point(measured), obj.inward_normal(measured)
    quality = force_closure_quality(points, normals, obj.centroid, obj.moment_arm, simulation.friction).quality
    solid = None
    if obj.plane_normal is None:  # a solid: its facets and the pads' torsion
        faces = obj.face_index(measured)
        tested = test.torsion_coefficients if test is not None else np.zeros(0)
        coefficients = tested if len(tested) else np.zeros(n)
        solid = GraspSolid(faces=faces, facet_residual=facet_set_residual(obj, faces, task),
                           soft_finger_quality=soft_finger_quality(points, normals, obj.centroid, obj.moment_arm,
                                                                   simulation.friction, coefficients))
    manipulability_times, manipulability = logs["manipulability"]
    # M_sys when the grasp is formed (before the squeeze moves the targets).
    formed = max(0, int(np.searchsorted(manipulability_times, formation.formation_time, side="right")) - 1)
    measures = GraspMeasures(
        epsilon=exact_epsilon(formation.psi_final), epsilon_measured=exact_epsilon(psi_measured),
        fingertip_drift=_fingertip_drift(handles, logs, formation.formation_time),
        m_sys_before=float(manipulability[0, 0]), m_sys_after=float(manipulability[0, formed]),
        grasp_line_angles=grasp_line_angles(obj, measured), force_closure_quality=quality)
    return GraspResult(
        object_name=obj.name, num_contacts=n, digits=handles.digits, coordinate_dim=d, psi_initial=handles.psi0,
        squeeze_direction=grasp.squeeze_direction, estimator_loop=grasp.estimator_loop,
        reflex_max_step=grasp.reflex_max_step, friction=simulation.friction,
        perturbations=handles.perturbations.perturbations, formation=formation, measures=measures, timing=timing,
        hold=test, solid=solid, logs=logs, handles=handles, html=html)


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
