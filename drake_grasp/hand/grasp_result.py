"""What a grasp in the loop measured (:func:`~drake_grasp.hand.grasp.run_grasp`), as named
records that hold only what applies to the run:

- :class:`Formation` -- the grasp as formed by the estimator and the reflex, with the regrasp
  supervisor's :class:`RegraspTally` when it ran;
- :class:`GraspMeasures` -- the exact epsilon_S, M_sys and the friction numbers of the formed
  grasp;
- :class:`GraspHold` -- the hold test (the gravity hold and the perturbations, each a
  :class:`HoldPhase`), when it ran;
- :class:`GraspSolid` -- what only a solid's grasp measures (its facets, the soft-finger
  quality);
- :class:`GraspTiming` -- simulated, wall-clock and CPU time;
- :class:`GraspResult` -- the run: the object, the digits, the settings and those records.

:meth:`GraspResult.to_dict` writes the flat report of ``drake-grasp simulate`` and
``analysis/hand_grasp_report.py`` (see docs/design.md, "Interfaces the checks rely on").
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Optional

import numpy as np

from drake_grasp.model.estimation_types import RegraspRecord

__all__ = [
    "Formation",
    "GraspHold",
    "GraspMeasures",
    "GraspResult",
    "GraspSolid",
    "GraspTiming",
    "HoldPhase",
    "RegraspTally",
]


@dataclass(frozen=True)
class RegraspTally:
    """What the regrasp supervisor did during grasp formation (the counts of
    :class:`~drake_grasp.model.estimation_types.RegraspRecord`, in the order of its ``FIELDS``).

    Attributes:
        relocations: relocations made (each moves one or two contacts).
        moved_contacts: contacts moved, over all relocations (finger motions).
        lifts: moved contacts lifted and placed on a face not adjacent to theirs.
        slides: moved contacts slid over an edge to an adjacent face (or along a curved face).
        candidates: candidate face assignments scored (one bounded least-squares problem of
            the facet model each).
        declined: decisions with no relocation because every improving one was out of the
            fingers' reach; None when the supervisor did not check the reach.
        refused: improving relocations refused as out of reach; None likewise.
    """

    relocations: int
    moved_contacts: int
    lifts: int
    slides: int
    candidates: int
    declined: Optional[int] = None
    refused: Optional[int] = None

    def to_dict(self) -> dict:
        """``{field: count}`` in the order of ``RegraspRecord.FIELDS``, then ``declined`` and
        ``refused`` when the reach was checked."""
        counts = {name: getattr(self, name) for name in RegraspRecord.FIELDS}
        if self.declined is None:
            return counts
        return counts | {"declined": self.declined, "refused": self.refused}


@dataclass(frozen=True)
class Formation:
    """The grasp as formed: what the estimator and the reflex reached.

    Attributes:
        converged: the estimator met its tolerance.
        steps: estimator steps (Eq 37).
        convergence_time: s, when the estimator converged (the formation time if it did not).
        formation_time: s, when the grasp was formed (estimator converged, reflex settled).
        reflex_steps: the manipulability reflex's steps.
        reflex_settled: the reflex settled.
        m_sys_without_reflex: M_sys of the formed contacts with the arm where it started (the
            reflex's share of the difference; nan when they are out of its reach).
        psi_final: (n,) or (n * 2,) the estimator's final configuration, rad.
        psi_measured: the configuration read back from the plant at formation, rad.
        epsilon_fc: the force-closure error at formation (Eq 17).
        epsilon_mc: the moment-closure error at formation (Eq 26).
        regrasp: the regrasp supervisor's tally, None without it
            (``EstimatorParameters.regrasp``).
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
    regrasp: Optional[RegraspTally] = None


@dataclass(frozen=True)
class GraspMeasures:
    """What the formed grasp measures.

    Attributes:
        epsilon: the exact epsilon_S (Eq 10 with the exact wrench, Eq 6) of the estimator's
            final configuration.
        epsilon_measured: the exact epsilon_S of the measured configuration.
        fingertip_drift: m, the largest distance during estimation between a fingertip and
            that of the commanded posture.
        m_sys_before: M_sys, the sum of the digits' manipulability (beside Eq 40), at the start.
        m_sys_after: M_sys when the grasp is formed.
        grasp_line_angles: (k,) rad, the grasp lines' angles to the measured normals
            (:func:`~drake_grasp.hand.contact_geometry.grasp_line_angles`), to compare with
            ``atan(friction)``.
        force_closure_quality: the Ferrari--Canny quality of the measured contacts with Coulomb
            friction (:func:`drake_grasp.model.evaluation.force_closure_quality`; 0 when not in
            force closure).
    """

    epsilon: float
    epsilon_measured: float
    fingertip_drift: float
    m_sys_before: float
    m_sys_after: float
    grasp_line_angles: np.ndarray
    force_closure_quality: float


@dataclass(frozen=True)
class HoldPhase:
    """What one phase of the hold test measured (the gravity hold, or the hold and the
    perturbations together); infinite when the plant's solver failed during it.

    Attributes:
        displacement: m, the largest displacement of the object in the palm frame (from the
            start of the hold).
        rotation: rad, its largest rotation.
        friction_use: the largest ``|f_t| / (mu f_n)`` of a fingertip (1: at the edge of the
            Coulomb cone).
        torsion_use: the largest ``|tau| / capacity`` of a pad (solids; None in the plane or when
            the solver failed).
    """

    displacement: float
    rotation: float
    friction_use: float
    torsion_use: Optional[float] = None


@dataclass(frozen=True)
class GraspHold:
    """What the hold test measured: the gravity hold after the table is taken away, then the
    perturbations.

    Attributes:
        normal_forces: (n,) N, the fingertips' normal forces at the start of the hold.
        reference: X_HO, the object's pose in the palm frame at the start of the hold.
        gravity: the gravity hold.
        torsion_coefficients: (n,) m, the pads' torsion coefficients gamma at the start of the
            hold (:class:`~drake_grasp.hand.grasp_measures.PadPatches`; solids, None in the plane).
        perturbation_start_time: s, when the perturbations began (None before they did).
        perturbations: from the start of the hold to the end of the perturbations (None when they
            did not run: before they did, or when the solver failed in the gravity hold).
        held: the object stayed within ``displacement_limit`` and ``rotation_limit`` throughout.
        lost: what made the grasp fail the test: a solid's "gravity" (the hold before the
            perturbations) or the perturbation during (or after) which the object first left
            the limits (:func:`~drake_grasp.hand.grasp.perturbation_label`); for any object, the
            plant's solver failing (the object knocked away, say: the test stops there, the
            displacement and rotation infinite); "" when it held.
    """

    normal_forces: np.ndarray
    reference: object
    gravity: HoldPhase
    torsion_coefficients: Optional[np.ndarray] = None
    perturbation_start_time: Optional[float] = None
    perturbations: Optional[HoldPhase] = None
    held: bool = False
    lost: str = ""

    @property
    def max_displacement(self) -> float:
        """m, the largest displacement over the gravity hold and the perturbations."""
        if self.perturbations is None:
            return self.gravity.displacement
        return max(self.gravity.displacement, self.perturbations.displacement)

    @property
    def max_rotation(self) -> float:
        """rad, the largest rotation over the gravity hold and the perturbations."""
        if self.perturbations is None:
            return self.gravity.rotation
        return max(self.gravity.rotation, self.perturbations.rotation)


@dataclass(frozen=True)
class GraspSolid:
    """What only a solid's grasp measures.

    Attributes:
        faces: (n,) the facets of the measured contacts.
        facet_residual: the smallest exact epsilon_S any contacts on ``faces`` reach
            (:func:`~drake_grasp.hand.grasp_measures.facet_set_residual`; nan for a curved facet).
        soft_finger_quality: the Ferrari--Canny quality of the measured contacts as soft fingers
            (:func:`~drake_grasp.hand.grasp_measures.soft_finger_quality`, with the hold's torsion
            coefficients, zero without the hold test).
    """

    faces: np.ndarray
    facet_residual: float
    soft_finger_quality: float


@dataclass(frozen=True)
class GraspTiming:
    """How long the run took.

    Attributes:
        simulated_time: s of simulated time.
        wall_time: s of wall-clock time.
        cpu_time: s of this process's CPU time.
    """

    simulated_time: float
    wall_time: float
    cpu_time: float

    @property
    def real_time_factor(self) -> float:
        """Simulated time over wall-clock time."""
        return self.simulated_time / self.wall_time if self.wall_time > 0 else math.inf

    @property
    def cpu_real_time_factor(self) -> float:
        """Simulated time over the process's CPU time (one core; not slowed
        by other processes on the machine)."""
        return self.simulated_time / self.cpu_time if self.cpu_time > 0 else math.inf


@dataclass(frozen=True)
class GraspResult:
    """What one grasp in the loop measured.

    Angles are rad, lengths m, forces N, times s; :meth:`to_dict` reports degrees and
    millimetres (``displacement_mm``, ``rotation_deg``, ...).

    Attributes:
        object_name: the object's name.
        num_contacts: n, the engaged digits (2, 3 or 4).
        digits: the digits holding contacts 1..n (``thumb``, ``finger_1``, ...).
        coordinate_dim: d, 1 on a polygon, 2 on a solid.
        psi_initial: (n,) or (n, 2) initial contact coordinates, rad.
        squeeze_direction: "normal" or "internal".
        estimator_loop: how the measured configuration entered the estimator.
        reflex_max_step: rad, the reflex's largest arm step per control period.
        friction: mu of the fingertip contacts.
        perturbations: the (force N, torque N m) pairs of the perturbation schedule.
        formation: the grasp as formed (and the regrasp supervisor's tally).
        measures: the formed grasp's measures.
        timing: simulated, wall-clock and CPU time.
        hold: the hold test, None when it did not run (``test_hold=False``).
        solid: a solid's own measures, None in the plane.
        logs: the logged signals of the run.
        handles: the grasp Diagram and its parts.
        html: Meshcat's ``StaticHtml()`` of the run, when recorded.
    """

    object_name: str
    num_contacts: int
    digits: tuple
    coordinate_dim: int
    psi_initial: np.ndarray
    squeeze_direction: str
    estimator_loop: str
    reflex_max_step: float
    friction: float
    perturbations: tuple
    formation: Formation
    measures: GraspMeasures
    timing: GraspTiming
    hold: Optional[GraspHold] = None
    solid: Optional[GraspSolid] = None
    logs: dict = field(repr=False, default_factory=dict)
    handles: object = field(repr=False, default=None)
    html: Optional[str] = None

    def contact_coordinates(self, psi) -> np.ndarray:
        """The per-contact coordinates of a flat configuration of this run: (n,) angles in the
        plane, (n, 2) ``(theta, phi)`` on a solid."""
        psi = np.asarray(psi, float)
        return self.handles.object.coordinates(psi.reshape(self.num_contacts, self.coordinate_dim))

    def to_dict(self) -> dict:
        """The flat report (JSON-ready but for non-finite floats): the formation, the measures,
        the hold test (nan where it did not run, ``held`` false), the timing, then a solid's keys
        and the regrasp tally where they apply."""
        def degrees(values):
            return [math.degrees(float(v)) for v in np.ravel(values)]

        formation, measures, hold, timing = self.formation, self.measures, self.hold, self.timing
        nan = math.nan
        gravity = HoldPhase(nan, nan, nan) if hold is None else hold.gravity
        perturbed = HoldPhase(nan, nan, nan) if hold is None or hold.perturbations is None else hold.perturbations
        started = math.inf if hold is None or hold.perturbation_start_time is None else hold.perturbation_start_time
        normal_forces = np.full(self.num_contacts, nan) if hold is None else hold.normal_forces
        report = {
            "object": self.object_name,
            "fingers": self.num_contacts,
            "digits": list(self.digits),
            "converged": formation.converged,
            "steps": formation.steps,
            "convergence_time": formation.convergence_time,
            "formation_time": formation.formation_time,
            "reflex_steps": formation.reflex_steps,
            "reflex_settled": formation.reflex_settled,
            "estimator_loop": self.estimator_loop,
            "theta_initial": self.contact_coordinates(self.psi_initial).tolist(),
            "theta_final": self.contact_coordinates(formation.psi_final).tolist(),
            "theta_measured_final": self.contact_coordinates(formation.psi_measured).tolist(),
            "epsilon": measures.epsilon,
            "epsilon_measured": measures.epsilon_measured,
            "epsilon_fc": formation.epsilon_fc,
            "epsilon_mc": formation.epsilon_mc,
            "fingertip_drift_mm": 1000 * measures.fingertip_drift,
            "m_sys_before": measures.m_sys_before,
            "m_sys_after": measures.m_sys_after,
            "m_sys_without_reflex": formation.m_sys_without_reflex,
            "squeeze_direction": self.squeeze_direction,
            "friction": self.friction,
            "friction_cone_angle_deg": math.degrees(math.atan(self.friction)),
            "grasp_line_angles_deg": degrees(measures.grasp_line_angles),
            "force_closure_quality": measures.force_closure_quality,
            "normal_forces_N": [float(f) for f in np.ravel(normal_forces)],
            "friction_use_hold": gravity.friction_use,
            "friction_use_perturbations": perturbed.friction_use,
            "perturbation_start_time": started,
            "held": False if hold is None else hold.held,
            "displacement_mm": 1000 * (nan if hold is None else hold.max_displacement),
            "rotation_deg": math.degrees(nan if hold is None else hold.max_rotation),
            "hold_displacement_mm": 1000 * gravity.displacement,
            "hold_rotation_deg": math.degrees(gravity.rotation),
            "perturbation_displacement_mm": 1000 * perturbed.displacement,
            "perturbation_rotation_deg": math.degrees(perturbed.rotation),
            "perturbations": [{"force_N": list(f), "torque_Nm": list(t)} for f, t in self.perturbations],
            "simulated_time": timing.simulated_time,
            "wall_time": timing.wall_time,
            "cpu_time": timing.cpu_time,
            "real_time_factor": timing.real_time_factor,
            "cpu_real_time_factor": timing.cpu_real_time_factor,
        }
        if self.solid is not None:
            report |= self._solid_report(gravity, perturbed)
        if formation.regrasp is not None:
            report["regrasp"] = formation.regrasp.to_dict()
        return report

    def _solid_report(self, gravity: HoldPhase, perturbed: HoldPhase) -> dict:
        """The keys only a solid's report has (the planar report keeps its own)."""
        hold, solid = self.hold, self.solid
        coefficients = () if hold is None else hold.torsion_coefficients
        return {
            "faces": [int(face) for face in solid.faces],
            "facet_residual": solid.facet_residual,
            "torsion_coefficients_mm": [1000 * float(g) for g in np.ravel(coefficients)],
            "soft_finger_quality": solid.soft_finger_quality,
            "torsion_use_hold": math.nan if gravity.torsion_use is None else gravity.torsion_use,
            "torsion_use_perturbations": math.nan if perturbed.torsion_use is None else perturbed.torsion_use,
            "lost": "" if hold is None else hold.lost,
        }
