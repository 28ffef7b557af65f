"""Parameters of the grasp in the loop (Fig 14-15): which digits hold the
contacts, the plant, the control period, the squeeze, the hold test and its
perturbations, and the reflex the grasp runs with.

Importing this module does not import pydrake; the default plant
configuration (a pydrake ``MultibodyPlantConfig``) is made when a
:class:`GraspParameters` is.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Tuple

from drake_grasp.hand.contact_geometry import SQUEEZE_DIRECTIONS
from drake_grasp.hand.parameters import check_positive
from drake_grasp.hand.reflex import ReflexParameters

if TYPE_CHECKING:  # pragma: no cover
    from pydrake.multibody.plant import MultibodyPlantConfig

__all__ = [
    "ENGAGED_DIGITS",
    "ESTIMATOR_LOOPS",
    "PERTURBATIONS",
    "SPATIAL_PERTURBATIONS",
    "GraspParameters",
    "default_plant_config",
    "grasp_reflex_parameters",
    "perturbations_for",
]

#: Which digits hold the n contacts (contact k <-> digit k).
ENGAGED_DIGITS = {
    2: ("thumb", "finger_2"),
    3: ("thumb", "finger_1", "finger_3"),
    4: ("thumb", "finger_1", "finger_2", "finger_3"),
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

#: The perturbations of a solid's hold test: those of :data:`PERTURBATIONS`
#: (forces along x, y, z and torques about z) and torques about x and y of
#: the same size -- along and about every axis.
SPATIAL_PERTURBATIONS: Tuple[Tuple[Tuple[float, float, float], Tuple[float, float, float]], ...] = (
    PERTURBATIONS + (
        ((0.0, 0.0, 0.0), (0.005, 0.0, 0.0)),
        ((0.0, 0.0, 0.0), (-0.005, 0.0, 0.0)),
        ((0.0, 0.0, 0.0), (0.0, 0.005, 0.0)),
        ((0.0, 0.0, 0.0), (0.0, -0.005, 0.0)),
    ))


def perturbations_for(obj):
    """The hold test's perturbations for ``obj``: :data:`PERTURBATIONS` for a planar object (its
    grasp lies in the plane: forces in every direction, torques about its normal z),
    :data:`SPATIAL_PERTURBATIONS` for a solid (torques about every axis)."""
    return PERTURBATIONS if obj.plane_normal is not None else SPATIAL_PERTURBATIONS

#: How the contact configuration read back from the plant enters the
#: estimator. "gradient_at_measured": the force-closure, moment-closure and
#: composition systems evaluate the measured configuration (faces, errors and
#: gradients of the contacts the hand has), and the integrator accumulates
#: the commanded configuration, psi <- psi - K_WC grad(psi_measured) (Eq 37);
#: its fixed points are configurations whose *measured* gradient vanishes,
#: whatever the fingers' tracking error, and its convergence test is the
#: estimator's own (max |Delta psi| < tolerance). "step_from_measured": the
#: gradient at the estimate, the step from the measured configuration,
#: psi <- psi_measured - K_WC grad(psi); with a tracking error e its fixed
#: point has a step of size e, so it converges only when e < tolerance.
ESTIMATOR_LOOPS = ("gradient_at_measured", "step_from_measured")


def default_plant_config() -> "MultibodyPlantConfig":
    """The plant of the grasp in the loop: discrete, 2 ms steps, compliant
    hydroelastic fingertip pads on rigid objects (soft-finger contacts,
    ``"hydroelastic_with_fallback"``), Drake's SAP contact solver; Drake's
    defaults otherwise."""
    from pydrake.multibody.plant import MultibodyPlantConfig

    return MultibodyPlantConfig(time_step=0.002, contact_model="hydroelastic_with_fallback",
                                discrete_contact_approximation="sap")


def _check_plant_config(config) -> None:
    """``ValueError`` unless ``config`` is a ``MultibodyPlantConfig`` of a
    discrete plant that Drake accepts: the numbers checked here (Drake stops
    the process on them), the names of the contact model, the discrete
    solver and the contact surfaces by Drake itself."""
    from pydrake.multibody.plant import ApplyMultibodyPlantConfig, MultibodyPlant, MultibodyPlantConfig

    if not isinstance(config, MultibodyPlantConfig):
        raise ValueError(f"GraspParameters.plant_config must be a MultibodyPlantConfig, got {config!r}")
    check_positive("GraspParameters.plant_config", time_step=config.time_step,
                   penetration_allowance=config.penetration_allowance, stiction_tolerance=config.stiction_tolerance)
    threshold = config.sap_near_rigid_threshold
    if not (math.isfinite(threshold) and threshold >= 0):
        raise ValueError(f"GraspParameters.plant_config.sap_near_rigid_threshold must be a non-negative finite "
                         f"number, got {threshold!r}")
    try:
        ApplyMultibodyPlantConfig(config, MultibodyPlant(config.time_step))
    except RuntimeError as error:
        raise ValueError(f"GraspParameters.plant_config: {error}") from None


@dataclass(frozen=True)
class GraspParameters:
    """Parameters of the grasp in the loop.

    Attributes:
        plant_config: Drake's ``MultibodyPlantConfig`` of the discrete
            plant (:func:`default_plant_config`): ``time_step`` s (2 ms),
            ``contact_model`` (compliant hydroelastic fingertip pads on
            rigid objects, soft-finger contacts, by default; "point" for
            point contacts), ``discrete_contact_approximation`` (Drake's
            discrete contact solver: "sap", "lagged", "similar", "tamsi").
        control_period: s, one estimator control step and one reflex step.
        standoff: m, fingertip clearance from the surface while the
            estimator runs.
        squeeze_time: s, from convergence to the hold test.
        hold_time: s, of the gravity hold test (2 s by default).
        perturbation_duration: s, of each perturbation and of each rest.
        finger_gains, arm_gains: (p N m/rad, d N m s/rad) of the PD actuators.
        max_estimation_time: s, the budget of grasp formation (the
            estimator converging and the reflex settling). The catalog's slowest
            formation, the tetrahedron with four fingers, converges in 11.9 s on
            one CPU and 12.3 s on another: 20 s leaves it a margin on every
            machine (a budget at 12 s made its verdict depend on the CPU).
        object_position: (x, y) of the object's area centroid on the table, m.
        displacement_limit: m, the largest displacement of a held object.
        rotation_limit: rad, the largest rotation of a held object.
        squeeze_direction: "normal" or "internal"
            (:data:`~drake_grasp.hand.contact_geometry.SQUEEZE_DIRECTIONS`).
        estimator_loop: how the measured configuration enters the estimator
            (:data:`ESTIMATOR_LOOPS`).
        reflex_max_step: rad, the largest arm step of the reflex per control
            period (0.01 rad per 0.02 s: 0.5 rad/s).
        lift_height: m, how far a finger lifts off the surface (beyond the
            stand-off) to relocate its contact (the regrasp supervisor,
            ``EstimatorParameters.regrasp``).
        relocation_time: s, of a relocation's lift-and-place or slide.
        reach_tolerance: m, the largest miss of a relocated fingertip's targets
            (the fingers' inverse kinematics with the arm held,
            :class:`~drake_grasp.hand.reach.FingertipReach`) for which the
            regrasp supervisor may choose the relocation.
        reach_waypoints: how many evenly spaced points of a relocation's way
            (its end included) are checked.
    """

    plant_config: "MultibodyPlantConfig" = field(default_factory=default_plant_config)
    control_period: float = 0.02
    standoff: float = 0.004
    squeeze_time: float = 0.5
    hold_time: float = 2.0
    perturbation_duration: float = 0.25
    finger_gains: Tuple[float, float] = (4.0, 0.04)
    arm_gains: Tuple[float, float] = (4000.0, 80.0)
    max_estimation_time: float = 20.0
    object_position: Tuple[float, float] = (0.45, 0.0)
    displacement_limit: float = 0.005
    rotation_limit: float = math.radians(3.0)
    squeeze_direction: str = "normal"
    estimator_loop: str = "gradient_at_measured"
    reflex_max_step: float = 0.01
    lift_height: float = 0.02
    relocation_time: float = 0.6
    reach_tolerance: float = 0.005
    reach_waypoints: int = 4

    def __post_init__(self):
        if self.estimator_loop not in ESTIMATOR_LOOPS:
            raise ValueError(f"GraspParameters.estimator_loop must be one of {ESTIMATOR_LOOPS}, "
                             f"got {self.estimator_loop!r}")
        if self.squeeze_direction not in SQUEEZE_DIRECTIONS:
            raise ValueError(f"GraspParameters.squeeze_direction must be one of {SQUEEZE_DIRECTIONS}, "
                             f"got {self.squeeze_direction!r}")
        check_positive("GraspParameters", control_period=self.control_period, standoff=self.standoff,
                       squeeze_time=self.squeeze_time, hold_time=self.hold_time,
                       perturbation_duration=self.perturbation_duration,
                       max_estimation_time=self.max_estimation_time, displacement_limit=self.displacement_limit,
                       rotation_limit=self.rotation_limit, reflex_max_step=self.reflex_max_step,
                       lift_height=self.lift_height, relocation_time=self.relocation_time,
                       reach_tolerance=self.reach_tolerance)
        if isinstance(self.reach_waypoints, bool) or not isinstance(self.reach_waypoints, int) \
                or self.reach_waypoints < 1:
            raise ValueError(f"GraspParameters.reach_waypoints must be a positive integer, "
                             f"got {self.reach_waypoints!r}")
        _check_plant_config(self.plant_config)
        if self.control_period < self.plant_config.time_step:
            raise ValueError("GraspParameters.control_period must be at least the plant time step")


def grasp_reflex_parameters(grasp: GraspParameters) -> ReflexParameters:
    """The manipulability reflex of the grasp in the loop: one step per
    control period, every arm joint free, steps of at most
    ``grasp.reflex_max_step`` (the arm moves the hand near the object; faster
    re-posturing shows as fingertip tracking error)."""
    return ReflexParameters(period=grasp.control_period, step=grasp.reflex_max_step,
                            max_step=grasp.reflex_max_step)
