"""The one place for every number of the hand/arm models.

The paper names the mechanism -- a Utah/MIT hand (three fingers and an
opposed thumb, four joints each) on a GE P50 arm, 20 degrees of freedom in
all -- and gives the kinematic structure of the finger and the thumb
(Appendix C, Eq 52 and Eq 54, with phi = 30 deg for the fingers), but no link
length, mass or joint limit. The values below are human-scale choices,
explained in ``models/README.md``. The model files in ``models/`` are
generated from these dataclasses (:mod:`drake_grasp.hand.model_files`) and a test
checks that the committed files equal what the generator writes.

Frames (Drake monogram notation):

- ``W`` world: z up; the table top is horizontal.
- ``H`` the palm (hand) frame: +x_H the approach direction (the fingers
  point along it), +z_H from the thumb towards the fingers, y_H across the
  fingers.
- ``F`` the base frame of a finger or of the thumb, in which Eq 52 / Eq 54
  are written ("finger i coordinates" of Eq 41). For a finger, y_F = x_H,
  z_F = -z_H (the finger curls towards the thumb); for the thumb,
  z_T = x_H, y_T = z_H (the thumb curls towards the fingers). The
  abduction joint turns about y_F in both. The finger frames are then
  turned about y_H by ``finger_mount_angle`` (see HandParameters).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Tuple

__all__ = [
    "FingerParameters",
    "ThumbParameters",
    "HandParameters",
    "ArmParameters",
    "TableParameters",
    "ObjectPrismParameters",
    "ManipulabilityModelParameters",
    "ContactParameters",
    "HandArmParameters",
    "default_parameters",
    "check_positive",
    "FINGER_NAMES",
]

#: The four digits of the hand, in the order of the plant's joints.
FINGER_NAMES: Tuple[str, ...] = ("finger_1", "finger_2", "finger_3", "thumb")


def check_positive(owner: str, **values: float) -> None:
    """Raise ``ValueError`` naming ``owner.name`` for the first value that is
    not a positive finite number."""
    for name, value in values.items():
        if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
            raise ValueError(f"{owner}.{name} must be a positive finite number, got {value!r}")


def _check_limits(owner: str, lower: Tuple[float, ...], upper: Tuple[float, ...], count: int) -> None:
    if len(lower) != count or len(upper) != count:
        raise ValueError(f"{owner}: joint limits need {count} lower and {count} upper values")
    for index, (low, high) in enumerate(zip(lower, upper)):
        if not (math.isfinite(low) and math.isfinite(high) and low < high):
            raise ValueError(f"{owner}: joint {index} limits must satisfy lower < upper, got ({low}, {high})")


def _check_digit(owner: str, digit) -> None:
    """Four positive link lengths and masses, a positive radius, 4 joint limits."""
    if len(digit.link_lengths) != 4 or len(digit.link_masses) != 4:
        raise ValueError(f"{owner}: four link lengths and four link masses are needed")
    check_positive(owner, **{f"l{i}": v for i, v in enumerate(digit.link_lengths)})
    check_positive(owner, link_radius=digit.link_radius, **{f"mass{i}": v for i, v in enumerate(digit.link_masses)})
    _check_limits(owner, digit.lower_limits, digit.upper_limits, 4)


@dataclass(frozen=True)
class FingerParameters:
    """A Utah/MIT finger, Appendix C, Fig 16, Eq 52.

    Attributes:
        link_lengths: (l0, l1, l2, l3), m. l0 is the knuckle offset from the
            abduction axis to the first flexion axis, inclined by ``phi``;
            l1, l2, l3 the proximal, middle and distal phalanges (l3 ends at
            the fingertip contact point).
        phi: rad, the fixed inclination of l0 (Eq 52: 0.5236 rad, 30 deg).
        lower_limits, upper_limits: (theta0, theta1, theta2, theta3), rad.
        link_radius: m, radius of the phalanx capsules (visual/collision).
        link_masses: kg, (knuckle, proximal, middle, distal).
    """

    link_lengths: Tuple[float, float, float, float] = (0.015, 0.045, 0.030, 0.025)
    phi: float = math.pi / 6.0
    lower_limits: Tuple[float, float, float, float] = (-math.pi / 9.0, -math.pi / 3.0, 0.0, 0.0)
    upper_limits: Tuple[float, float, float, float] = (math.pi / 9.0, math.pi / 2.0, math.pi / 2.0, math.pi / 2.0)
    link_radius: float = 0.008
    link_masses: Tuple[float, float, float, float] = (0.02, 0.05, 0.03, 0.02)

    def __post_init__(self):
        _check_digit("FingerParameters", self)
        if not (math.isfinite(self.phi) and -math.pi / 2 < self.phi < math.pi / 2):
            raise ValueError(f"FingerParameters.phi must lie in (-pi/2, pi/2), got {self.phi!r}")


@dataclass(frozen=True)
class ThumbParameters:
    """The Utah/MIT thumb, Appendix C, Eq 54.

    Attributes:
        link_lengths: (l0, l1, l2, l3), m. l0 runs along the extended thumb
            from the abduction axis to the first flexion axis.
        lower_limits, upper_limits: (theta0, theta1, theta2, theta3), rad.
        link_radius: m.
        link_masses: kg, (knuckle, proximal, middle, distal).
    """

    link_lengths: Tuple[float, float, float, float] = (0.015, 0.045, 0.032, 0.027)
    lower_limits: Tuple[float, float, float, float] = (-math.pi / 4.0, -math.pi / 3.0, 0.0, 0.0)
    upper_limits: Tuple[float, float, float, float] = (math.pi / 4.0, math.pi / 2.0, math.pi / 2.0, math.pi / 2.0)
    link_radius: float = 0.009
    link_masses: Tuple[float, float, float, float] = (0.02, 0.06, 0.04, 0.025)

    def __post_init__(self):
        _check_digit("ThumbParameters", self)


@dataclass(frozen=True)
class HandParameters:
    """The palm and where the digits sit on it (all in the palm frame H).

    Attributes:
        finger: the three (identical) fingers.
        thumb: the opposed thumb.
        palm_size: (x, y, z) extent of the palm box, m; the box spans
            x_H in [0, palm_size[0]], centred in y_H and z_H.
        finger_lateral_offsets: y_H of the three finger bases, m.
        finger_base_height: z_H of the finger bases (> 0), m.
        thumb_base_height: z_H of the thumb base (< 0), m.
        finger_mount_angle: rad, the finger base frames are turned about
            y_H so that y_F = cos(a) x_H + sin(a) z_H (away from the thumb);
            this points the fingers' region of largest manipulability (the
            curled finger, Fig 11) forward, in front of the palm.
        thumb_mount_angle: rad, the same for the thumb: z_T = cos(a) x_H +
            sin(a) z_H.
        palm_mass: kg.
    """

    finger: FingerParameters = field(default_factory=FingerParameters)
    thumb: ThumbParameters = field(default_factory=ThumbParameters)
    palm_size: Tuple[float, float, float] = (0.090, 0.080, 0.070)
    finger_lateral_offsets: Tuple[float, float, float] = (0.025, 0.0, -0.025)
    finger_base_height: float = 0.030
    thumb_base_height: float = -0.030
    finger_mount_angle: float = math.radians(60.0)
    thumb_mount_angle: float = 0.0
    palm_mass: float = 0.50

    def __post_init__(self):
        if len(self.palm_size) != 3 or len(self.finger_lateral_offsets) != 3:
            raise ValueError("HandParameters: palm_size and finger_lateral_offsets need three values")
        check_positive("HandParameters", palm_mass=self.palm_mass,
                        **{f"palm_size{i}": v for i, v in enumerate(self.palm_size)})
        if not (0 < self.finger_base_height <= self.palm_size[2] / 2):
            raise ValueError("HandParameters.finger_base_height must lie in (0, palm_size[2]/2]")
        if not (-self.palm_size[2] / 2 <= self.thumb_base_height < 0):
            raise ValueError("HandParameters.thumb_base_height must lie in [-palm_size[2]/2, 0)")
        for angle in (self.finger_mount_angle, self.thumb_mount_angle):
            if not (math.isfinite(angle) and abs(angle) < math.pi / 2):
                raise ValueError("HandParameters: mount angles must lie in (-pi/2, pi/2)")
        for offset in self.finger_lateral_offsets:
            if abs(offset) > self.palm_size[1] / 2:
                raise ValueError("HandParameters: a finger base lies outside the palm")


@dataclass(frozen=True)
class ArmParameters:
    """A four-joint arm standing in for the GE P50 (waist, shoulder, elbow,
    wrist pitch): with the 16 joints of the hand, the paper's 20 degrees of
    freedom.

    Attributes:
        shoulder_height: m, height of the shoulder axis above the base.
        upper_arm_length, forearm_length: m.
        wrist_length: m, from the wrist-pitch axis to the palm frame origin.
        lower_limits, upper_limits: (waist, shoulder, elbow, wrist), rad.
        link_radius: m.
        link_masses: kg, (column, upper arm, forearm, wrist).
        base_position: (x, y, z) of the arm base in the world, m.
    """

    shoulder_height: float = 0.40
    upper_arm_length: float = 0.30
    forearm_length: float = 0.27
    wrist_length: float = 0.06
    lower_limits: Tuple[float, float, float, float] = (-math.pi, -math.pi / 2.0, -2.6, -2.0)
    upper_limits: Tuple[float, float, float, float] = (math.pi, math.pi / 2.0, 2.6, 2.0)
    link_radius: float = 0.035
    link_masses: Tuple[float, float, float, float] = (4.0, 2.5, 1.8, 0.6)
    base_position: Tuple[float, float, float] = (0.0, 0.0, 0.0)

    def __post_init__(self):
        check_positive("ArmParameters", shoulder_height=self.shoulder_height,
                        upper_arm_length=self.upper_arm_length, forearm_length=self.forearm_length,
                        wrist_length=self.wrist_length, link_radius=self.link_radius,
                        **{f"mass{i}": v for i, v in enumerate(self.link_masses)})
        if len(self.link_masses) != 4 or len(self.base_position) != 3:
            raise ValueError("ArmParameters: four link masses and a 3-vector base position are needed")
        _check_limits("ArmParameters", self.lower_limits, self.upper_limits, 4)


@dataclass(frozen=True)
class TableParameters:
    """A table the objects stand on.

    Attributes:
        size: (x, y, z) of the table-top box, m.
        top_center: (x, y, z) of the centre of the table top's upper face, m.
    """

    size: Tuple[float, float, float] = (0.60, 0.80, 0.04)
    top_center: Tuple[float, float, float] = (0.55, 0.0, 0.10)

    def __post_init__(self):
        if len(self.size) != 3 or len(self.top_center) != 3:
            raise ValueError("TableParameters: size and top_center need three values")
        check_positive("TableParameters", **{f"size{i}": v for i, v in enumerate(self.size)})


@dataclass(frozen=True)
class ObjectPrismParameters:
    """The catalog objects as prisms: planar outline extruded along z.

    Attributes:
        height: m, extrusion length.
        density: kg/m^3 (the mass follows from the outline's area).
    """

    height: float = 0.04
    density: float = 300.0

    def __post_init__(self):
        check_positive("ObjectPrismParameters", height=self.height, density=self.density)


@dataclass(frozen=True)
class ManipulabilityModelParameters:
    """The max-manipulability model of Fig 11 (Section 3.2.2).

    Attributes:
        cell_size: m, the rectangular grid in the medial plane (0.002 m in the
            paper).
        angle_step: rad, the enumeration step of theta1..theta3.
        smoothing_cells: standard deviation, in cells, of the Gaussian that
            smooths the tabulated maximum before the B-spline of the
            gradient is built.
        abduction_margin: rad. The index does not depend on the abduction
            theta0, but the workspace ends at its limits: in space the
            model is tapered smoothly to zero over this last part of the
            abduction range (so the reflex cannot ascend past a limit the
            medial-plane model does not see).
    """

    cell_size: float = 0.002
    angle_step: float = math.radians(1.0)
    smoothing_cells: float = 1.5
    abduction_margin: float = 0.1

    def __post_init__(self):
        check_positive("ManipulabilityModelParameters", cell_size=self.cell_size,
                        angle_step=self.angle_step, abduction_margin=self.abduction_margin)
        if not (math.isfinite(self.smoothing_cells) and self.smoothing_cells >= 0):
            raise ValueError("ManipulabilityModelParameters.smoothing_cells must be >= 0")


@dataclass(frozen=True)
class ContactParameters:
    """Contact between fingertips and objects.

    Attributes:
        friction: Coulomb friction coefficient mu (static = dynamic) of every
            contact surface (a rubber-like pad on a rigid object).
        squeeze_depth: m, how far past the contact point each fingertip
            target is pushed once the grasp has converged (the squeeze of
            the hold test): with the digits' PD gains it makes a grip of about 2 N
            per fingertip (1.4-2.6 N measured), 2.5-5 times the weight of the
            catalog prisms (39-81 g).
        pad_modulus: Pa, hydroelastic modulus of the compliant fingertip pads
            (soft-finger contacts, whose pressure patches carry the
            torsional friction a two-finger pinch needs about its grasp axis).
        pad_resolution: m, resolution hint of the pads' tetrahedral mesh (one
            fingertip radius and more: a coarse mesh keeps the contact
            patches cheap to compute).
        pad_dissipation: s/m, Hunt-Crossley dissipation of the pads.
        rigid_resolution: m, resolution hint of rigid hydroelastic shapes that
            need one (the circle's cylinder).
        rigid_point_stiffness: N/m, point-contact stiffness of the rigid
            shapes (objects): where two rigid shapes meet (an object and the
            palm) the contact is a point contact.
        table_modulus: Pa, hydroelastic modulus of the compliant table top.
    """

    friction: float = 0.8
    squeeze_depth: float = 0.008
    pad_modulus: float = 2.0e5
    pad_resolution: float = 0.01
    pad_dissipation: float = 5.0
    rigid_resolution: float = 0.005
    rigid_point_stiffness: float = 1.0e5
    table_modulus: float = 1.0e7

    def __post_init__(self):
        check_positive("ContactParameters", friction=self.friction, squeeze_depth=self.squeeze_depth,
                        pad_modulus=self.pad_modulus, pad_resolution=self.pad_resolution,
                        pad_dissipation=self.pad_dissipation, rigid_resolution=self.rigid_resolution,
                        rigid_point_stiffness=self.rigid_point_stiffness, table_modulus=self.table_modulus)


@dataclass(frozen=True)
class HandArmParameters:
    """Everything in one place."""

    hand: HandParameters = field(default_factory=HandParameters)
    arm: ArmParameters = field(default_factory=ArmParameters)
    table: TableParameters = field(default_factory=TableParameters)
    prism: ObjectPrismParameters = field(default_factory=ObjectPrismParameters)
    manipulability: ManipulabilityModelParameters = field(default_factory=ManipulabilityModelParameters)
    contact: ContactParameters = field(default_factory=ContactParameters)


def default_parameters() -> HandArmParameters:
    """The parameters the committed model files are generated from."""
    return HandArmParameters()
