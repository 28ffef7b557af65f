"""Contact geometry of the grasp in the loop: where the contacts start, where
the fingertips go for them and what the plant's fingertips say about them.

The contact coordinate of a planar object is the polar angle of the contact
point about the area centroid (docs/design.md). Here, on a planar object,
through the object interface only
(:class:`~drake_grasp.convex_object.ConvexObject`: its vertices' coordinates,
contact points and normals, rounded normals; the contact a fingertip has is
the object's ``nearest_surface_point``):

- :func:`initial_contact_angles`: the initial contacts, none on a vertex;
- :func:`fingertip_centres`: the fingertip sphere's centre for a contact,
  off the surface by a clearance along the normals rounded over
  :data:`VERTEX_ROUNDING`, or squeezed (:func:`squeeze_displacements`);
- :func:`grasp_line_angles` and :func:`friction_use`: the friction numbers
  that decide whether a squeeze holds.

Pure numpy (float): no pydrake.
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np

from .parameters import HandArmParameters

__all__ = [
    "INITIAL_CONTACT_ANGLES",
    "SQUEEZE_DIRECTIONS",
    "VERTEX_CLEARANCE",
    "VERTEX_ROUNDING",
    "fingertip_centres",
    "friction_use",
    "grasp_line_angles",
    "initial_contact_angles",
    "squeeze_displacements",
    "tip_radii",
]

#: Initial contact angles (object frame, about the centroid): the thumb on
#: the arm's side (-x), the fingers opposite, spread across y as the
#: fingers are on the hand.
INITIAL_CONTACT_ANGLES = {
    2: (math.pi, 0.0),
    3: (math.pi, 0.6, -0.6),
    4: (math.pi, 0.8, 0.0, -0.8),
}

#: rad: a nominal initial contact angle closer than this to a vertex of a
#: polygon (its polar angle about the area centroid) is moved this far into
#: the face that starts at the vertex (counter-clockwise, the face the vertex
#: belongs to, docs/design.md). A contact on a vertex is a degenerate start: on
#: the regular hexagon (pi, 0) puts both contacts on vertices, the measured
#: angle 0 reads as -1e-17 (the face before), the two faces' normals are
#: 120 deg apart with the moments balanced, both behaviours have a zero
#: gradient there and the estimator stops at epsilon_S = 0.25 beside the
#: parallel faces (epsilon_S = 0).
VERTEX_CLEARANCE = 0.15

#: How the fingers squeeze once the estimator has converged:
#: "normal" -- each fingertip is pressed ``squeeze_depth`` along its inward
#: contact normal (the default); "internal" -- along the grasp's
#: internal force: towards the centroid of the contact points, displacements
#: ``squeeze_depth (c_bar - c_k) / mean_j |c_bar - c_j|``, which sum to zero
#: (for two contacts, along the line joining them). On faces that are not
#: parallel the normal squeeze has a net force that friction or the object's
#: motion must take up; the internal squeeze has none.
SQUEEZE_DIRECTIONS = ("normal", "internal")

#: m: over this distance on either side of a vertex the fingertip targets
#: turn round the corner (:func:`fingertip_centres`).
VERTEX_ROUNDING = 0.015


def initial_contact_angles(planar_object, num_contacts: int, theta=None, clearance: float = VERTEX_CLEARANCE):
    """Initial contact angles for the grasp in the loop, none on a vertex.

    Args:
        planar_object: a planar :class:`~drake_grasp.convex_object.ConvexObject`.
        num_contacts: 2, 3 or 4.
        theta: (n,) nominal angles, rad (default :data:`INITIAL_CONTACT_ANGLES`).
        clearance: rad, see :data:`VERTEX_CLEARANCE`.

    Returns:
        (n,) angles, rad: ``theta`` with every angle within ``clearance`` of a
        vertex moved to ``vertex + clearance``.
    """
    theta = np.array(INITIAL_CONTACT_ANGLES[num_contacts] if theta is None else theta, dtype=float)
    vertices = planar_object.coordinates(planar_object.vertex_coordinates())
    if len(vertices) == 0:  # no vertex (a circle)
        return theta
    for k in range(len(theta)):
        gap = np.angle(np.exp(1j * (theta[k] - vertices)))
        nearest = int(np.argmin(np.abs(gap)))
        if abs(gap[nearest]) < clearance:
            theta[k] = theta[k] - gap[nearest] + clearance
    return theta


def squeeze_displacements(points, normals, squeeze_depth: float, direction: str = "normal"):
    """Displacements of the fingertip targets that make the squeeze of the hold test.

    Args:
        points: (n, 2) contact points c_k (object frame), m.
        normals: (n, 2) unit inward normals n_k.
        squeeze_depth: m.
        direction: "normal": ``squeeze_depth n_k``; "internal":
            ``squeeze_depth (c_bar - c_k) / mean_j |c_bar - c_j|`` with c_bar
            the centroid of the contact points -- they sum to zero (an
            internal force of the grasp; for two contacts, along the line
            joining them).

    Returns:
        (n, 2) displacements, m.
    """
    points = np.asarray(points, float)
    normals = np.asarray(normals, float)
    if direction == "normal":
        return squeeze_depth * normals
    if direction != "internal":
        raise ValueError(f"the squeeze direction is one of {SQUEEZE_DIRECTIONS}, not {direction!r}")
    towards = points.mean(axis=0) - points
    scale = float(np.mean(np.linalg.norm(towards, axis=1)))
    if scale <= 0.0:
        raise ValueError("the contact points coincide: no internal squeeze direction")
    return squeeze_depth * towards / scale


def fingertip_centres(planar_object, theta, tip_radius, clearance: float, squeeze_depth: float = 0.0,
                      direction: str = "normal"):
    """Where the centre of each fingertip sphere goes for the contacts theta
    (object frame, the object's plane).

    ``c_k - (tip_radius + clearance) n_k`` -- the sphere touching the surface
    at the contact point c_k with a gap ``clearance``, n_k the inward normal
    turned round the vertices over :data:`VERTEX_ROUNDING`
    (:meth:`~drake_grasp.convex_object.ConvexObject.rounded_normals`) --
    moved by :func:`squeeze_displacements` (with the faces' inward normals).
    The targets go round a corner as the contact crosses it, instead of
    jumping across it (the inward normal turns by the corner's exterior
    angle there, 120 deg on a triangle, and the fingertip would cut through
    the corner on its way between the two targets).

    Args:
        planar_object: a planar :class:`~drake_grasp.convex_object.ConvexObject`.
        theta: (n,) contact angles, rad.
        tip_radius: m, scalar or (n,) (one per fingertip).
        clearance, squeeze_depth: m.
        direction: see :func:`squeeze_displacements`.

    Returns:
        (n, 2) centres, m.
    """
    theta = np.asarray(theta, float)
    points = planar_object.contact_point(theta)
    normals = planar_object.inward_normal(theta)
    offset = np.broadcast_to(np.asarray(tip_radius, float) + clearance, theta.shape)
    centres = points - offset[:, None] * planar_object.rounded_normals(theta, VERTEX_ROUNDING)
    if squeeze_depth:
        centres = centres + squeeze_displacements(points, normals, squeeze_depth, direction)
    return centres


def tip_radii(parameters: HandArmParameters, digits: Sequence[str]) -> np.ndarray:
    """(n,) radii of the fingertip spheres of ``digits``, m."""
    hand = parameters.hand
    return np.array([hand.thumb.link_radius if d == "thumb" else hand.finger.link_radius for d in digits])


def grasp_line_angles(planar_object, theta) -> np.ndarray:
    """(n,) rad: the angle between each contact's inward normal and the
    direction from its contact point to the centroid of the contact points
    (for two contacts, the line joining them). A squeeze along that line
    (the internal force) is held by Coulomb friction only if the angle is
    below atan(mu) at every contact."""
    points = planar_object.contact_point(np.asarray(theta, float))
    normals = planar_object.inward_normal(np.asarray(theta, float))
    towards = points.mean(axis=0) - points
    towards = towards / np.linalg.norm(towards, axis=1, keepdims=True)
    return np.arccos(np.clip(np.einsum("ij,ij->i", towards, normals), -1.0, 1.0))


def friction_use(forces_W, normals_W, friction: float):
    """How much of each contact's Coulomb cone a force uses.

    Args:
        forces_W: (n, 3) forces on the object, N.
        normals_W: (n, 3) unit inward normals of the object at the contacts.
        friction: mu.

    Returns:
        (normal force (n,) N, angle from the normal (n,) rad, |f_t| / (mu f_n) (n,)).
    """
    forces_W = np.asarray(forces_W, float)
    normals_W = np.asarray(normals_W, float)
    normal = np.einsum("ij,ij->i", forces_W, normals_W)
    tangential = np.linalg.norm(forces_W - normal[:, None] * normals_W, axis=1)
    angle = np.arctan2(tangential, normal)
    with np.errstate(divide="ignore", invalid="ignore"):
        use = np.where(normal > 0, tangential / (friction * normal), np.inf)
    return normal, angle, use
