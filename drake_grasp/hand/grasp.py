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

The result (:class:`GraspResult`) reports the estimator, the reflex, the
hold test and the friction numbers that decide it.
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass, field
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

from drake_grasp.hand.contact_geometry import contact_coordinates, friction_use, grasp_line_angles
from drake_grasp.hand.grasp_diagram import GraspDiagram, build_grasp_diagram, set_initial_state
from drake_grasp.hand.grasp_measures import facet_set_residual, pad_patches, soft_finger_quality, torsion_use
from drake_grasp.hand.grasp_parameters import GraspParameters
from drake_grasp.hand.parameters import HandArmParameters, default_parameters
from drake_grasp.hand.reflex import ReflexParameters

__all__ = [
    "Formation",
    "GraspResult",
    "GraspSimulation",
    "HoldTest",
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
class GraspResult:
    """What one grasp in the loop measured.

    Angles are rad, lengths m, forces N, times s; :meth:`to_dict` reports degrees and
    millimetres (``displacement_mm``, ``rotation_deg``, ...). Fields a planar grasp does not
    measure keep their defaults (nan, empty).

    Attributes:
        object_name: the object's name.
        num_contacts: n, the engaged digits (2, 3 or 4).
        digits: the digits holding contacts 1..n (``thumb``, ``finger_1``, ...).
        converged: whether the estimator converged within ``max_estimation_time``.
        steps: the estimator's control steps (Eq 37).
        convergence_time: s, when the estimator converged.
        formation_time: s, when the grasp was formed (estimator converged, reflex settled).
        reflex_steps: the manipulability reflex's steps.
        reflex_settled: whether the reflex settled.
        psi_initial: (n,) or (n, 2) initial contact coordinates, rad.
        psi_final: the estimator's final configuration, rad.
        psi_measured_final: the configuration read back from the plant at the end, rad.
        epsilon: the exact epsilon_S (Eq 10 with the exact wrench, Eq 6) of ``psi_final``.
        epsilon_measured: the exact epsilon_S of ``psi_measured_final``.
        epsilon_fc: the force-closure error at the end (Eq 17).
        epsilon_mc: the moment-closure error at the end (Eq 26).
        fingertip_drift: m, the largest distance during estimation between a fingertip and
            that of the commanded posture.
        m_sys_before: M_sys, the sum of the digits' manipulability (beside Eq 40), at the start.
        m_sys_after: M_sys when the grasp is formed.
        m_sys_without_reflex: M_sys of the formed grasp's contacts with the arm where it
            started (the reflex's share of the difference).
        held: whether the object stayed within ``displacement_limit`` and ``rotation_limit``
            through the hold and the perturbations.
        hold_displacement: m, the largest displacement during the gravity hold.
        hold_rotation: rad, the largest rotation during the gravity hold.
        perturbation_displacement: m, the largest displacement under the perturbations.
        perturbation_rotation: rad, the largest rotation under the perturbations.
        max_displacement: m, the largest displacement over both (``displacement_mm``).
        max_rotation: rad, the largest rotation over both (``rotation_deg``).
        simulated_time: s of simulated time.
        wall_time: s of wall-clock time.
        cpu_time: s of this process's CPU time.
        squeeze_direction: "normal" or "internal".
        coordinate_dim: d, 1 on a polygon, 2 on a solid.
        estimator_loop: how the measured configuration entered the estimator.
        reflex_max_step: rad, the reflex's largest arm step per control period.
        friction: mu of the fingertip contacts.
        grasp_line_angles: (k,) rad, the grasp lines' angles to the measured normals
            (:func:`~drake_grasp.hand.contact_geometry.grasp_line_angles`), to compare with
            ``atan(friction)``.
        force_closure_quality: the Ferrari--Canny quality of the measured contacts with Coulomb
            friction ``friction`` (:func:`drake_grasp.model.evaluation.force_closure_quality`; 0
            when not in force closure).
        normal_forces: (n,) N, the fingertips' normal forces at the start of the hold.
        friction_use_hold: the largest ``|f_t| / (mu f_n)`` during the hold (1: at the edge of
            the Coulomb cone).
        friction_use_perturbations: the same under the perturbations.
        perturbation_start_time: s, when the perturbations began.
        perturbations: the (force N, torque N m) pairs applied.
        faces: (n,) the facets of the measured contacts (solids).
        facet_residual: the smallest exact epsilon_S any contacts on ``faces`` reach
            (:func:`~drake_grasp.hand.grasp_measures.facet_set_residual`; nan for a curved
            facet; solids).
        torsion_coefficients: (n,) m, the pads' torsion coefficients gamma at the start of the
            hold (solids).
        soft_finger_quality: the Ferrari--Canny quality of the measured contacts as soft
            fingers (:func:`~drake_grasp.hand.grasp_measures.soft_finger_quality`; solids).
        torsion_use_hold: the largest share of a pad's torsional friction used in the hold.
        torsion_use_perturbations: the same under the perturbations.
        lost: what made the grasp fail (:attr:`HoldTest.lost`), empty when held.
        regrasp: the regrasp supervisor's tally (:attr:`Formation.regrasp`: relocations, moved
            contacts, lifts, slides, candidates scored, ``declined`` and ``refused``), None
            without it (``EstimatorParameters.regrasp``).
        logs: the logged signals of the run.
        handles: the grasp Diagram and its parts.
        html: Meshcat's ``StaticHtml()`` of the run, when recorded.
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
    coordinate_dim: int = 1
    estimator_loop: str = "gradient_at_measured"
    reflex_max_step: float = 0.01
    friction: float = math.nan
    grasp_line_angles: np.ndarray = field(default_factory=lambda: np.zeros(0))
    force_closure_quality: float = math.nan
    normal_forces: np.ndarray = field(default_factory=lambda: np.zeros(0))
    friction_use_hold: float = math.nan
    friction_use_perturbations: float = math.nan
    perturbation_start_time: float = math.inf
    perturbations: tuple = ()
    faces: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))
    facet_residual: float = math.nan
    torsion_coefficients: np.ndarray = field(default_factory=lambda: np.zeros(0))
    soft_finger_quality: float = math.nan
    torsion_use_hold: float = math.nan
    torsion_use_perturbations: float = math.nan
    lost: str = ""
    regrasp: Optional[dict] = None
    logs: dict = field(repr=False, default_factory=dict)
    handles: object = field(repr=False, default=None)
    html: Optional[str] = None

    def contact_coordinates(self, psi) -> np.ndarray:
        """The per-contact coordinates of a flat configuration of this run: (n,) angles in the
        plane, (n, 2) ``(theta, phi)`` on a solid."""
        psi = np.asarray(psi, float)
        return self.handles.object.coordinates(psi.reshape(self.num_contacts, self.coordinate_dim))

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
            "theta_initial": self.contact_coordinates(self.psi_initial).tolist(),
            "theta_final": self.contact_coordinates(self.psi_final).tolist(),
            "theta_measured_final": self.contact_coordinates(self.psi_measured_final).tolist(),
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
            "perturbations": [{"force_N": list(f), "torque_Nm": list(t)} for f, t in self.perturbations],
            "simulated_time": self.simulated_time,
            "wall_time": self.wall_time,
            "cpu_time": self.cpu_time,
            "real_time_factor": self.real_time_factor,
            "cpu_real_time_factor": self.cpu_real_time_factor,
        } | (self._spatial_report() if self.handles.object.plane_normal is None else {}) | (
            {} if self.regrasp is None else {"regrasp": dict(self.regrasp)})

    def _spatial_report(self) -> dict:
        """The keys only a solid's report has (the planar report keeps its own)."""
        return {
            "faces": [int(face) for face in self.faces],
            "facet_residual": self.facet_residual,
            "torsion_coefficients_mm": [1000 * float(g) for g in np.ravel(self.torsion_coefficients)],
            "soft_finger_quality": self.soft_finger_quality,
            "torsion_use_hold": self.torsion_use_hold,
            "torsion_use_perturbations": self.torsion_use_perturbations,
            "lost": self.lost,
        }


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


@dataclass
class Formation:
    """The grasp as formed: what the estimator and the reflex reached.

    Attributes:
        converged: the estimator met its tolerance.
        steps: estimator steps; convergence_time: s (the formation time if
            it did not converge); formation_time: s.
        reflex_steps: reflex steps; reflex_settled: the reflex settled.
        m_sys_without_reflex: M_sys of the formed contacts with the arm
            where it started (nan when they are out of its reach).
        psi_final, psi_measured: (n,) the estimator's and the measured
            contact configurations, rad.
        epsilon_fc, epsilon_mc: the behaviours' errors.
        regrasp: the regrasp supervisor's tally
            (:attr:`~drake_grasp.model.estimation_types.RegraspRecord.FIELDS` -> count),
            or None without one.
    """

    converged: bool
    steps: int
    convergence_time: float
    formation_time: float
    reflex_steps: int
    reflex_settled: bool
    m_sys_without_reflex: float
    psi_final: np.ndarray
    psi_measured: np.ndarray
    epsilon_fc: float
    epsilon_mc: float
    regrasp: Optional[dict] = None


@dataclass
class HoldTest:
    """What the hold test measured (nan where it was not run).

    Attributes:
        normal_forces: (n,) N, the fingertips' normal forces at the start
            of the hold.
        reference: X_HO at the start of the hold (None: not run).
        hold_displacement, hold_rotation: m, rad, the largest change of
            X_HO during the hold; friction_use_hold: the largest
            ``|f_t| / (mu f_n)`` then.
        perturbation_start_time: s (inf: not run).
        perturbation_displacement, perturbation_rotation,
        friction_use_perturbations: the same up to the end of the
            perturbations.
        held: within ``displacement_limit`` and ``rotation_limit`` throughout.
        torsion_coefficients: (n,) m, the pads' torsion coefficients at the
            start of the hold (:class:`~drake_grasp.hand.grasp_measures.PadPatches`;
            a solid's hold test only, empty otherwise);
        torsion_use_hold, torsion_use_perturbations: the largest
            ``|tau| / capacity`` of a pad in each phase (solids).
        lost: what made a solid's grasp fail the test: "gravity" (the hold
            before the perturbations) or the perturbation during (or after)
            which the object first left the limits (:func:`perturbation_label`);
            for any object, the plant's solver failing (the object knocked
            away, say: the test stops there, the displacement and rotation
            infinite); "" when it held or was not tested.
    """

    normal_forces: np.ndarray
    reference: object = None
    hold_displacement: float = math.nan
    hold_rotation: float = math.nan
    friction_use_hold: float = math.nan
    perturbation_start_time: float = math.inf
    perturbation_displacement: float = math.nan
    perturbation_rotation: float = math.nan
    friction_use_perturbations: float = math.nan
    held: bool = False
    torsion_coefficients: np.ndarray = field(default_factory=lambda: np.zeros(0))
    torsion_use_hold: float = math.nan
    torsion_use_perturbations: float = math.nan
    lost: str = ""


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
        return bool(supervisor.GetOutputPort("finished").Eval(supervisor.GetMyContextFromRoot(root))[0] > 0.5
                    and paused < 0.5)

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
        status = status_port.Eval(integrator_context)
        if status[1] > 0.5 and not converged and supervisor_finished():
            converged = True
            # The step that met the tolerance was taken at this period (unsupervised).
            convergence_time = float(status[0]) * grasp.control_period if supervisor is None else t
        if converged and reflex_status.Eval(reflex_context)[1] > 0.5:
            break
    formation_time = simulation.time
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
    regrasp = None
    if supervisor is not None:
        tally = supervisor.GetOutputPort("tally").Eval(supervisor.GetMyContextFromRoot(root))
        regrasp = {name: int(round(float(value))) for name, value in zip(RegraspRecord.FIELDS, tally)}
        if supervisor.reach is not None:
            declined, refused = supervisor.GetOutputPort("declined").Eval(supervisor.GetMyContextFromRoot(root))
            regrasp.update(declined=int(round(float(declined))), refused=int(round(float(refused))))
    return Formation(converged, steps, convergence_time, formation_time, int(reflex_steps),
                     bool(reflex_settled > 0.5), float(m_sys_without_reflex), psi_final, psi_measured,
                     epsilon_fc, epsilon_mc, regrasp)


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


def hold(simulation: GraspSimulation, grasp: GraspParameters) -> HoldTest:
    """The gravity hold: the object's pose in the hand and the friction use
    for ``grasp.hold_time`` after the release."""
    reference = simulation.palm_object_pose()
    normal_forces = simulation.contact_state()[0]
    coefficients = simulation.pad_patches().torsion_coefficients if simulation.in_space else np.zeros(0)
    try:
        (displacement, rotation), use, torsion = _watch(simulation, reference, simulation.time + grasp.hold_time,
                                                        (0.0, 0.0), 0.0, 0.0 if simulation.in_space else None)
    except _PlantFailed as failure:
        return HoldTest(normal_forces=normal_forces, reference=reference, hold_displacement=math.inf,
                        hold_rotation=math.inf, friction_use_hold=math.inf, torsion_coefficients=coefficients,
                        lost=failure.lost)
    return HoldTest(normal_forces=normal_forces, reference=reference, hold_displacement=displacement,
                    hold_rotation=rotation, friction_use_hold=use, torsion_coefficients=coefficients,
                    torsion_use_hold=math.nan if torsion is None else torsion)


def perturb(simulation: GraspSimulation, grasp: GraspParameters, test: HoldTest) -> HoldTest:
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
    try:
        (displacement, rotation), use, torsion = _watch(simulation, test.reference, end,
                                                        (test.hold_displacement, test.hold_rotation), 0.0,
                                                        0.0 if simulation.in_space else None, record)
    except _PlantFailed as failure:
        return dataclasses.replace(test, perturbation_start_time=start, perturbation_displacement=math.inf,
                                   perturbation_rotation=math.inf, friction_use_perturbations=math.inf,
                                   held=False, lost=failure.lost)
    held = bool(max(test.hold_displacement, displacement) <= grasp.displacement_limit
                and max(test.hold_rotation, rotation) <= grasp.rotation_limit)
    lost = ""
    if record is not None and not held:
        within = test.hold_displacement <= grasp.displacement_limit and test.hold_rotation <= grasp.rotation_limit
        lost = "gravity"
        if within:  # the first sample past a limit, and the perturbation active then (or the rest after it)
            t = next(t for t, d, r in record if d > grasp.displacement_limit or r > grasp.rotation_limit)
            index = min(int((t - start - 1e-9) // (2 * grasp.perturbation_duration)), len(schedule.perturbations) - 1)
            lost = perturbation_label(schedule.perturbations[index])
    return dataclasses.replace(test, perturbation_start_time=start, perturbation_displacement=displacement,
                               perturbation_rotation=rotation, friction_use_perturbations=use, held=held,
                               torsion_use_perturbations=math.nan if torsion is None else torsion, lost=lost)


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
    test = HoldTest(normal_forces=np.full(num_contacts, math.nan))
    if test_hold:
        release(simulation)
        test = perturb(simulation, grasp, hold(simulation, grasp))
    wall_time = time.perf_counter() - wall_start
    cpu_time = time.process_time() - cpu_start
    html = _stop_recording(simulation, meshcat) if record_html else None
    return _grasp_result(simulation, grasp, estimator or EstimatorParameters(), formation, test, test_hold,
                         wall_time, cpu_time, html)


def _grasp_result(simulation: GraspSimulation, grasp: GraspParameters, estimator: EstimatorParameters,
                  formation: Formation, test: HoldTest, tested: bool, wall_time: float, cpu_time: float,
                  html: Optional[str]) -> GraspResult:
    """The :class:`GraspResult` of the phases: the logs, the exact epsilon_S
    of the final configurations, the force-closure quality and M_sys."""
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
    spatial = {}
    if obj.plane_normal is None:  # a solid: its facets and the pads' torsion
        faces = obj.face_index(measured)
        coefficients = test.torsion_coefficients if len(test.torsion_coefficients) else np.zeros(n)
        spatial = dict(faces=faces, facet_residual=facet_set_residual(obj, faces, task),
                       torsion_coefficients=test.torsion_coefficients,
                       soft_finger_quality=soft_finger_quality(points, normals, obj.centroid, obj.moment_arm,
                                                               simulation.friction, coefficients),
                       torsion_use_hold=test.torsion_use_hold,
                       torsion_use_perturbations=test.torsion_use_perturbations, lost=test.lost)
    manipulability_times, manipulability = logs["manipulability"]
    # M_sys when the grasp is formed (before the squeeze moves the targets).
    formed = max(0, int(np.searchsorted(manipulability_times, formation.formation_time, side="right")) - 1)
    nan = math.nan
    return GraspResult(
        object_name=obj.name, num_contacts=n, digits=handles.digits,
        converged=formation.converged, steps=formation.steps, convergence_time=formation.convergence_time,
        formation_time=formation.formation_time, reflex_steps=formation.reflex_steps,
        reflex_settled=formation.reflex_settled, psi_initial=handles.psi0, psi_final=formation.psi_final,
        psi_measured_final=psi_measured, epsilon=exact_epsilon(formation.psi_final),
        epsilon_measured=exact_epsilon(psi_measured), epsilon_fc=formation.epsilon_fc,
        epsilon_mc=formation.epsilon_mc, fingertip_drift=_fingertip_drift(handles, logs, formation.formation_time),
        m_sys_before=float(manipulability[0, 0]), m_sys_after=float(manipulability[0, formed]),
        m_sys_without_reflex=formation.m_sys_without_reflex,
        held=test.held, hold_displacement=test.hold_displacement, hold_rotation=test.hold_rotation,
        perturbation_displacement=test.perturbation_displacement, perturbation_rotation=test.perturbation_rotation,
        max_displacement=max(test.hold_displacement, test.perturbation_displacement) if tested else nan,
        max_rotation=max(test.hold_rotation, test.perturbation_rotation) if tested else nan,
        simulated_time=simulation.time, wall_time=wall_time, cpu_time=cpu_time,
        squeeze_direction=grasp.squeeze_direction, coordinate_dim=d, estimator_loop=grasp.estimator_loop,
        reflex_max_step=grasp.reflex_max_step, friction=simulation.friction,
        grasp_line_angles=grasp_line_angles(obj, measured), force_closure_quality=quality,
        normal_forces=test.normal_forces, friction_use_hold=test.friction_use_hold,
        friction_use_perturbations=test.friction_use_perturbations,
        perturbation_start_time=test.perturbation_start_time, perturbations=handles.perturbations.perturbations,
        regrasp=formation.regrasp, logs=logs, handles=handles, html=html, **spatial)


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
