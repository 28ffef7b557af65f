"""Kinematics of the Utah/MIT finger and thumb, Appendix C (Eq 52-55).

Every function here is generic over the scalar: ``float`` numpy arrays
(batched over leading axes), and numpy object arrays of ``AutoDiffXd`` or
``symbolic.Expression``. Only ``np.sin``/``np.cos``/arithmetic are used, so one
function serves all three; the systems, the manipulability model, the
scenarios and the figures call these and never re-write the equations.

Coordinates are those of Fig 16: the base frame F of the digit, whose y axis
is the abduction axis. The fingertip position ``p_FT`` is a (..., 3) array
(x, y, z) and the Jacobian ``J_FT = d p_FT / d theta`` is (..., 3, 4).

The printed Jacobians, Eq 53 and Eq 55, agree with the derivatives of Eq 52
and Eq 54 entry by entry once the entries written ``[...] -s0`` in their third
row are read as the product ``[...] * (-sin(theta0))``; the tests check this
against ``AutoDiffXd`` derivatives and against the ``MultibodyPlant``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

__all__ = [
    "finger_forward_kinematics",
    "finger_jacobian",
    "thumb_forward_kinematics",
    "thumb_jacobian",
    "medial_plane_coordinates",
    "DigitKinematics",
]


def _as_joint_array(theta):
    theta = np.asarray(theta)
    if theta.shape[-1:] != (4,):
        raise ValueError(f"a digit has 4 joints (theta0..theta3); got an array of shape {theta.shape}")
    return theta


def _zero_like(value):
    # A zero of the same scalar type and batch shape (AutoDiffXd and
    # Expression stay in their type; float arrays stay float).
    return value * 0


def _finger_sums(theta, link_lengths, phi):
    """Sums of Eq 52: (rho, y, d rho/d theta_j, d y/d theta_j for j=1..3)."""
    l0, l1, l2, l3 = link_lengths
    a1 = theta[..., 1] + phi
    a12 = a1 + theta[..., 2]
    a123 = a12 + theta[..., 3]
    s1, s12, s123 = np.sin(a1), np.sin(a12), np.sin(a123)
    c1, c12, c123 = np.cos(a1), np.cos(a12), np.cos(a123)
    rho = l0 * np.sin(phi) + l1 * s1 + l2 * s12 + l3 * s123
    y = l0 * np.cos(phi) + l1 * c1 + l2 * c12 + l3 * c123
    # d rho / d theta_j (j = 1, 2, 3) and d y / d theta_j.
    drho = (l1 * c1 + l2 * c12 + l3 * c123, l2 * c12 + l3 * c123, l3 * c123)
    dy = (-l1 * s1 - l2 * s12 - l3 * s123, -l2 * s12 - l3 * s123, -l3 * s123)
    return rho, y, drho, dy


def _thumb_sums(theta, link_lengths):
    """Sums of Eq 54: (rho, y, d rho/d theta_j, d y/d theta_j for j=1..3)."""
    l0, l1, l2, l3 = link_lengths
    a1 = theta[..., 1]
    a12 = a1 + theta[..., 2]
    a123 = a12 + theta[..., 3]
    s1, s12, s123 = np.sin(a1), np.sin(a12), np.sin(a123)
    c1, c12, c123 = np.cos(a1), np.cos(a12), np.cos(a123)
    rho = l0 + l1 * c1 + l2 * c12 + l3 * c123
    y = l1 * s1 + l2 * s12 + l3 * s123
    drho = (-l1 * s1 - l2 * s12 - l3 * s123, -l2 * s12 - l3 * s123, -l3 * s123)
    dy = (l1 * c1 + l2 * c12 + l3 * c123, l2 * c12 + l3 * c123, l3 * c123)
    return rho, y, drho, dy


def _position(theta, rho, y):
    s0, c0 = np.sin(theta[..., 0]), np.cos(theta[..., 0])
    return np.stack([rho * s0, y, rho * c0], axis=-1)


def _jacobian(theta, rho, drho, dy):
    s0, c0 = np.sin(theta[..., 0]), np.cos(theta[..., 0])
    zero = _zero_like(rho)
    row_x = [rho * c0] + [d * s0 for d in drho]
    row_y = [zero] + list(dy)
    row_z = [-rho * s0] + [d * c0 for d in drho]
    rows = [np.stack(row, axis=-1) for row in (row_x, row_y, row_z)]
    return np.stack(rows, axis=-2)


def finger_forward_kinematics(theta, link_lengths: Sequence[float], phi: float):
    """Fingertip position of a Utah/MIT finger in its base frame, Eq 52.

    Args:
        theta: (..., 4) joint angles (theta0 abduction, theta1..theta3
            flexion), rad; float, AutoDiffXd or Expression.
        link_lengths: (l0, l1, l2, l3), m.
        phi: inclination of l0, rad (0.5236 rad in the paper).

    Returns:
        p_FT: (..., 3) fingertip position (x, y, z) in the finger frame, m.
    """
    theta = _as_joint_array(theta)
    rho, y, _, _ = _finger_sums(theta, link_lengths, phi)
    return _position(theta, rho, y)


def finger_jacobian(theta, link_lengths: Sequence[float], phi: float):
    """Jacobian of the fingertip position of a finger, Eq 53.

    Eq 53 as printed is the derivative of Eq 52 (its third-row entries
    ``[...] -s0`` read as products with -sin(theta0)).

    Args:
        theta: (..., 4) joint angles, rad.
        link_lengths: (l0, l1, l2, l3), m.
        phi: rad.

    Returns:
        J_FT: (..., 3, 4), d p_FT / d theta, m/rad.
    """
    theta = _as_joint_array(theta)
    rho, _, drho, dy = _finger_sums(theta, link_lengths, phi)
    return _jacobian(theta, rho, drho, dy)


def thumb_forward_kinematics(theta, link_lengths: Sequence[float]):
    """Thumb-tip position in the thumb's base frame, Eq 54.

    Args:
        theta: (..., 4) joint angles, rad.
        link_lengths: (l0, l1, l2, l3), m.

    Returns:
        p_FT: (..., 3), m.
    """
    theta = _as_joint_array(theta)
    rho, y, _, _ = _thumb_sums(theta, link_lengths)
    return _position(theta, rho, y)


def thumb_jacobian(theta, link_lengths: Sequence[float]):
    """Jacobian of the thumb-tip position, Eq 55.

    Eq 55 as printed is the derivative of Eq 54 (third row read as above).

    Args:
        theta: (..., 4) joint angles, rad.
        link_lengths: (l0, l1, l2, l3), m.

    Returns:
        J_FT: (..., 3, 4), m/rad.
    """
    theta = _as_joint_array(theta)
    rho, _, drho, dy = _thumb_sums(theta, link_lengths)
    return _jacobian(theta, rho, drho, dy)


def medial_plane_coordinates(p_FT):
    """Split a fingertip position into abduction and medial-plane coordinates.

    Eq 52 and Eq 54 both have the form p = (rho sin theta0, y, rho cos theta0):
    the abduction theta0 turns the medial plane (theta0 = 0, the plane of
    Fig 11) about the y axis. This inverts that form with theta0 in
    [-pi/2, pi/2] (the side of the abduction range), so rho takes the sign
    of z.

    Args:
        p_FT: (..., 3) positions in the digit frame, m (float).

    Returns:
        (theta0, y, rho): each (...,), rad, m, m.
    """
    p_FT = np.asarray(p_FT, dtype=float)
    sign = np.where(p_FT[..., 2] >= 0, 1.0, -1.0)
    theta0 = np.arctan2(sign * p_FT[..., 0], sign * p_FT[..., 2])
    rho = sign * np.hypot(p_FT[..., 0], p_FT[..., 2])
    return theta0, p_FT[..., 1], rho


@dataclass(frozen=True)
class DigitKinematics:
    """Kinematics of one digit (a finger or the thumb), Appendix C.

    Attributes:
        kind: "finger" (Eq 52-53) or "thumb" (Eq 54-55).
        link_lengths: (l0, l1, l2, l3), m.
        phi: rad, used by fingers only.
        lower_limits, upper_limits: (4,) joint limits, rad.
    """

    kind: str
    link_lengths: tuple
    phi: float = 0.0
    lower_limits: tuple = (-np.inf,) * 4
    upper_limits: tuple = (np.inf,) * 4

    def __post_init__(self):
        if self.kind not in ("finger", "thumb"):
            raise ValueError(f"a digit is a 'finger' or a 'thumb', not {self.kind!r}")

    @classmethod
    def from_finger_parameters(cls, finger) -> "DigitKinematics":
        return cls("finger", tuple(finger.link_lengths), float(finger.phi),
                   tuple(finger.lower_limits), tuple(finger.upper_limits))

    @classmethod
    def from_thumb_parameters(cls, thumb) -> "DigitKinematics":
        return cls("thumb", tuple(thumb.link_lengths), 0.0,
                   tuple(thumb.lower_limits), tuple(thumb.upper_limits))

    def forward_kinematics(self, theta):
        """p_FT(theta), Eq 52 (finger) or Eq 54 (thumb); (..., 3)."""
        if self.kind == "finger":
            return finger_forward_kinematics(theta, self.link_lengths, self.phi)
        return thumb_forward_kinematics(theta, self.link_lengths)

    def jacobian(self, theta):
        """J_FT(theta), Eq 53 (finger) or Eq 55 (thumb); (..., 3, 4)."""
        if self.kind == "finger":
            return finger_jacobian(theta, self.link_lengths, self.phi)
        return thumb_jacobian(theta, self.link_lengths)

    def clip(self, theta):
        """Joint angles clipped to the limits (float)."""
        return np.clip(np.asarray(theta, dtype=float), self.lower_limits, self.upper_limits)
