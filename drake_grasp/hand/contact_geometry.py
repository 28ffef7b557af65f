"""Contact geometry of the grasp in the loop: where the object rests, where the
contacts start, where the fingertips go for them and what the plant's
fingertips say about them.

The contact coordinates are the object's (docs/design.md): the polar angle
``theta`` of the contact point about the area centroid of a planar object,
the direction angles ``(theta, phi)`` of the ray from the volume centroid of
a solid. Everything here goes through the object interface only
(:class:`~drake_grasp.geometry.convex_object.ConvexObject`: its vertices'
coordinates, contact points and normals, rounded normals, facet normals and
plant geometry; the contact a fingertip has is the object's
``nearest_surface_point``), so the planar loop is the ``d = 1`` case of the
spatial one: a planar object's plane is the mid-plane of its extrusion
(:meth:`~drake_grasp.geometry.convex_object.ConvexObject.in_space`).

- :func:`resting_rotation` and :func:`support_distance`: how a solid rests on
  the table (on the facet nearest its centroid);
- :func:`initial_contacts`: the initial contacts, none on a vertex or an
  edge (:func:`initial_contact_angles` in the plane,
  :func:`initial_contact_directions` in space);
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

from drake_grasp.base.scalar import wrapped_angle
from drake_grasp.base.wrench import contact_direction

from drake_grasp.hand.parameters import HandArmParameters

__all__ = [
    "EDGE_CLEARANCE",
    "INITIAL_CONTACT_ANGLES",
    "SQUEEZE_DIRECTIONS",
    "VERTEX_CLEARANCE",
    "VERTEX_ROUNDING",
    "clear_of_edges",
    "contact_coordinates",
    "faces_its_facet",
    "kept_clear",
    "fingertip_centres",
    "relocation_centres",
    "relocation_waypoint",
    "resting_facets",
    "flat_configuration",
    "friction_use",
    "grasp_line_angles",
    "initial_contact_angles",
    "initial_contact_directions",
    "initial_contacts",
    "resting_rotation",
    "squeeze_displacements",
    "support_distance",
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

#: m: fingertip targets are kept at least the tip radius plus this from the
#: surface (:func:`kept_clear`), a quarter of the default stand-off: the
#: rounded normals turn the targets round a corner before the contact reaches
#: it, which brings them closer to the surface there than the stand-off. The
#: polygons' vertex blend never comes within 1.9 mm of the tip radius (the
#: guard never acts in the plane); the solids' erosion rounding does at sharp
#: corners (to 2.9 mm inside the 8 mm fingertip at the tetrahedron's vertices
#: without the guard).
TARGET_GUARD = 0.001

#: m: an initial contact on a solid is clear of the edges and vertices when
#: its normal rounded over this width
#: (:meth:`~drake_grasp.geometry.convex_object.ConvexObject.rounded_normals`) is its
#: facet's normal: the fingertip target then lies on the facet's normal, the
#: contact is at least this far from every edge (farther where the facets
#: meet at a sharp angle, ``width (1 - n . n_k)`` from facet plane ``k``).
EDGE_CLEARANCE = VERTEX_ROUNDING


def fingertip_room(obj) -> float:
    """m: the distance from ``obj``'s centroid to the nearest point of its surface
    (:meth:`~drake_grasp.geometry.convex_object.ConvexObject.nearest_surface_point`). The fingertip targets
    turn round the edges over :data:`VERTEX_ROUNDING`
    (:meth:`~drake_grasp.geometry.convex_object.ConvexObject.rounded_normals`), which a solid allows only
    when this is larger."""
    centroid = np.asarray(obj.centroid, dtype=float)
    closest, _ = obj.nearest_surface_point(centroid[None])
    return float(np.linalg.norm(closest[0] - centroid))


#: rad: the rings of directions round a nominal contact direction searched
#: for a start clear of the edges (:func:`clear_of_edges`), and the largest.
_RING_STEP = 0.02
_RING_LIMIT = 1.2
_RING_POINTS = 24


# ----------------------------------------------------------------------------
# Coordinates and the object's frame.


def contact_coordinates(obj, psi, num_contacts: int) -> np.ndarray:
    """The per-contact coordinates of a flat configuration ``psi`` (n d,), as a Drake port
    carries it: ``(n,)`` angles in the plane, ``(n, 2)`` direction angles in space."""
    return obj.coordinates(np.asarray(psi, float).reshape(num_contacts, obj.coordinate_dim))


def flat_configuration(obj, coordinates) -> np.ndarray:
    """The flat configuration (n d,) of per-contact ``coordinates`` (inverse of
    :func:`contact_coordinates`)."""
    return np.asarray(obj.configuration(np.asarray(coordinates, float)), float).reshape(-1)


# ----------------------------------------------------------------------------
# How a solid rests on the table.


def support_distance(geometry, direction) -> float:
    """How far the object of ``geometry`` (a :class:`~drake_grasp.geometry.convex_object.PlantGeometry`,
    object frame) reaches from its volume centroid along the unit ``direction`` (3,): the
    support function ``max_p (p - c) . u`` of its surface, m."""
    u = np.asarray(direction, float)
    centre = np.asarray(geometry.centroid, float)
    if geometry.vertices is not None:
        return float(np.max((np.asarray(geometry.vertices, float) - centre) @ u))
    if geometry.kind == "sphere":
        return float(geometry.radius)
    if geometry.kind == "cylinder":  # axis z
        return float(geometry.radius * math.hypot(u[0], u[1]) + 0.5 * geometry.height * abs(u[2]))
    raise ValueError(f"no support function for plant geometry of kind {geometry.kind!r}")


def _sphere_directions(count: int) -> np.ndarray:
    """``count`` unit vectors spread evenly over the sphere (a Fibonacci lattice), and the six axes."""
    k = np.arange(count) + 0.5
    z = 1.0 - 2.0 * k / count
    azimuth = math.pi * (3.0 - math.sqrt(5.0)) * k
    ring = np.sqrt(1.0 - z * z)
    lattice = np.column_stack([ring * np.cos(azimuth), ring * np.sin(azimuth), z])
    return np.vstack([np.eye(3), -np.eye(3), lattice])


def resting_rotation(obj, geometry) -> np.ndarray:
    """R_WO (3, 3): the object turned to rest on the table on the facet nearest its centroid.

    The resting direction is the outward direction ``u`` (object frame) of least
    :func:`support_distance` -- a facet normal of a polyhedron (the facet nearest the
    centroid, on which the solid rests stably: the foot of the centroid's perpendicular lies
    on it), the axis of a cylinder, any direction of a sphere -- among the facet normals
    (:meth:`~drake_grasp.geometry.convex_object.ConvexObject.facet_normals`), the axes and a
    lattice of directions; among equal ones (to 1e-9 of the size) the one pointing most
    down in the object frame. R_WO is the least rotation that takes ``u`` to ``-z_W``: the
    identity when the object frame's ``-z`` is a resting direction (the prisms, the cube,
    the box, the cylinder, the sphere, every planar object), so the object keeps the
    catalog's orientation. A solid that has to be turned over (the tetrahedron and the
    octahedron stand on a vertex or an edge in the catalog's orientation) is also turned
    about the vertical so that a side facet -- the one nearest vertical, among those the one
    facing most up, then the first -- squarely faces the thumb (its outward normal at
    azimuth pi, towards the arm, where the thumb's nominal contact is,
    :func:`initial_contact_directions`). A planar object stands on its extrusion's cap, its
    plane (:attr:`~drake_grasp.geometry.convex_object.ConvexObject.plane_normal`) horizontal:
    the identity.
    """
    if obj.plane_normal is not None:
        return np.eye(3)
    candidates = _sphere_directions(400)
    normals = obj.facet_normals()
    if normals is not None:
        candidates = np.vstack([np.asarray(normals, float), candidates])
    reach = np.array([support_distance(geometry, u) for u in candidates])
    scale = float(np.max(reach))
    least = reach <= reach.min() + 1e-9 * scale
    index = np.flatnonzero(least)[np.argmin(candidates[least, 2])]
    R_WO = _rotation_taking(candidates[index] / np.linalg.norm(candidates[index]), np.array([0.0, 0.0, -1.0]))
    if normals is None or np.allclose(R_WO, np.eye(3), rtol=0.0, atol=1e-12):
        return R_WO
    # Turned over to rest: also turned about the vertical so that a side facet -- the one
    # nearest vertical, then the one facing most up, then the first -- squarely faces the
    # thumb (its normal at azimuth pi, towards the arm).
    normals_W = np.asarray(normals, float) @ R_WO.T
    side = np.hypot(normals_W[:, 0], normals_W[:, 1])
    steepest = np.flatnonzero(side >= side.max() - 1e-9)
    facing = steepest[np.flatnonzero(normals_W[steepest, 2] >= normals_W[steepest, 2].max() - 1e-9)[0]]
    yaw = math.pi - math.atan2(normals_W[facing, 1], normals_W[facing, 0])
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]) @ R_WO


def _rotation_taking(a, b) -> np.ndarray:
    """The least rotation taking the unit vector ``a`` to the unit vector ``b`` (Rodrigues)."""
    axis = np.cross(a, b)
    sine, cosine = float(np.linalg.norm(axis)), float(a @ b)
    if sine < 1e-12:
        if cosine > 0:
            return np.eye(3)
        helper = np.array([1.0, 0.0, 0.0]) if abs(a[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
        axis = np.cross(a, helper)
        axis /= np.linalg.norm(axis)
        return 2.0 * np.outer(axis, axis) - np.eye(3)  # half a turn about ``axis``
    k = axis / sine
    K = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + sine * K + (1.0 - cosine) * K @ K


# ----------------------------------------------------------------------------
# Initial contacts.


def initial_contacts(obj, num_contacts: int, R_WO=None, nominal=None):
    """The initial contacts of the grasp in the loop, in the object's per-contact coordinates.

    In the plane :func:`initial_contact_angles`; in space
    :func:`initial_contact_directions` (the object resting with ``R_WO``).

    Args:
        obj: the object (:class:`~drake_grasp.geometry.convex_object.ConvexObject`).
        num_contacts: 2, 3 or 4.
        R_WO: (3, 3) the object's orientation on the table (solids; default identity).
        nominal: optional nominal coordinates (plane: (n,) angles; space: (n, 2) object-frame
            coordinates), moved off the vertices (and edges) as the defaults are.
    """
    if obj.plane_normal is not None:  # the contacts lie in the object's plane
        return initial_contact_angles(obj, num_contacts, nominal)
    return initial_contact_directions(obj, num_contacts, R_WO, nominal)


def initial_contact_directions(solid, num_contacts: int, R_WO=None, nominal=None,
                               clearance: float = EDGE_CLEARANCE) -> np.ndarray:
    """Initial contacts on a solid: round its equator, facing the palm, none on an edge.

    The nominal contacts are the planar loop's (:data:`INITIAL_CONTACT_ANGLES`) seen in the
    world: the rays from the volume centroid in the horizontal plane at the azimuths of
    :data:`INITIAL_CONTACT_ANGLES` (the thumb towards the arm, -x_W, the fingers opposite,
    spread across y) -- the equator of the resting solid, under the palm, which approaches
    from above. In the object frame they are ``R_WO^T u_W``; each is then moved off the
    edges and vertices (:func:`clear_of_edges`, towards its facet's centre). On a prism the
    nominal contacts are the planar ones at ``phi = 0``.

    Args:
        solid: a solid (``coordinate_dim == 2``).
        num_contacts: 2, 3 or 4.
        R_WO: (3, 3) the solid's orientation on the table (default identity).
        nominal: (n, 2) object-frame coordinates to start from instead.
        clearance: m, see :data:`EDGE_CLEARANCE`.

    Returns:
        (n, 2) contact coordinates ``(theta, phi)``, rad.
    """
    R_WO = np.eye(3) if R_WO is None else np.asarray(R_WO, float)
    if nominal is None:
        azimuths = np.array(INITIAL_CONTACT_ANGLES[num_contacts], float)
        u_W = np.column_stack([np.cos(azimuths), np.sin(azimuths), np.zeros(len(azimuths))])
        nominal = solid.direction_coordinates(u_W @ R_WO)
    return clear_of_edges(solid, nominal, clearance, R_WO.T @ np.array([0.0, 0.0, 1.0]))


def clear_of_edges(solid, coordinates, width: float = EDGE_CLEARANCE, up=(0.0, 0.0, 1.0)) -> np.ndarray:
    """Spatial contact coordinates moved off the edges and vertices of ``solid``.

    A contact is clear when its normal rounded over ``width``
    (:meth:`~drake_grasp.geometry.convex_object.ConvexObject.rounded_normals`) is its inward normal
    (:data:`EDGE_CLEARANCE`). A contact on a flat facet that is not clear moves on its facet
    towards the facet's centre (the mean of its vertex loop,
    :meth:`~drake_grasp.geometry.convex_object.ConvexObject.face_outline`), in steps of 1/50 of the
    way, to the first clear point (the centre itself if the facet has none). A contact on a
    curved facet (no vertex loop: the side of a cylinder near a rim) moves to the nearest
    clear direction instead: on rings of directions round its own, 0.02 rad apart up to
    1.2 rad, the first ring that holds a clear direction gives the one pointing most along
    ``up`` (object frame; the palm's side). A contact on a surface without edges (a sphere)
    is left where it is.

    Args:
        solid: a solid (``coordinate_dim == 2``).
        coordinates: (n, 2) ``(theta, phi)``, rad.
        width: m.
        up: (3,) the preferred direction of a move off a curved facet, object frame.

    Returns:
        (n, 2) coordinates, rad (those already clear unchanged).

    Raises:
        ValueError: no clear direction within 1.2 rad of a contact on a curved facet.
    """
    psi = np.array(coordinates, float).reshape(-1, 2)
    clear = faces_its_facet(solid, psi, width)
    for k in np.flatnonzero(~clear):
        outline = solid.face_outline(int(solid.face_index(psi[k])))
        if len(outline) >= 3:
            psi[k] = _towards_facet_centre(solid, psi[k], outline, width)
        else:
            psi[k] = _nearest_clear_direction(solid, psi[k], width, np.asarray(up, float))
    return psi


def _towards_facet_centre(solid, psi, outline, width: float) -> np.ndarray:
    """The first clear point on the way from the contact ``psi`` (2,) to its facet's centre."""
    start = solid.contact_point(psi)
    fractions = np.linspace(0.0, 1.0, 51)[1:]
    points = start + fractions[:, None] * (outline.mean(axis=0) - start)
    candidates = solid.direction_coordinates(points - solid.centroid)
    ok = faces_its_facet(solid, candidates, width)
    return candidates[int(np.argmax(ok))] if ok.any() else candidates[-1]


def _nearest_clear_direction(solid, psi, width: float, up) -> np.ndarray:
    """The nearest clear direction to the contact ``psi`` (2,), the one most along ``up`` among
    the nearest (rings of :data:`_RING_POINTS` directions, :data:`_RING_STEP` apart)."""
    rings = np.arange(1, int(round(_RING_LIMIT / _RING_STEP)) + 1) * _RING_STEP
    turns = 2.0 * math.pi * np.arange(_RING_POINTS) / _RING_POINTS
    u = np.stack(contact_direction(psi[0], psi[1]))
    e1 = up - (up @ u) * u
    if np.linalg.norm(e1) < 1e-9:  # the contact points straight up: any side will do
        e1 = np.cross(u, [1.0, 0.0, 0.0]) if abs(u[0]) < 0.9 else np.cross(u, [0.0, 1.0, 0.0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(u, e1)
    offsets = np.cos(turns)[:, None] * e1 + np.sin(turns)[:, None] * e2  # (J, 3), e1 first
    directions = np.cos(rings)[:, None, None] * u + np.sin(rings)[:, None, None] * offsets[None]
    candidates = solid.direction_coordinates(directions.reshape(-1, 3))
    ok = faces_its_facet(solid, candidates, width).reshape(len(rings), len(turns))
    if not ok.any():
        raise ValueError(f"no initial contact clear of the edges of {solid.name} within "
                         f"{_RING_LIMIT} rad of ({psi[0]:.3f}, {psi[1]:.3f})")
    ring = int(np.argmax(ok.any(axis=1)))
    heights = np.where(ok[ring], directions[ring] @ up, -np.inf)
    return candidates.reshape(len(rings), len(turns), 2)[ring, int(np.argmax(heights))]


def faces_its_facet(obj, coordinates, width: float, tolerance: float = 1e-9) -> np.ndarray:
    """Whether each contact at ``coordinates`` faces its facet away from the corners: its normal
    rounded over ``width`` (:meth:`~drake_grasp.geometry.convex_object.ConvexObject.rounded_normals`) is
    its inward normal (to ``tolerance``). Shape: that of the contacts."""
    rounded = obj.rounded_normals(coordinates, width)
    return np.linalg.norm(rounded - obj.inward_normal(coordinates), axis=-1) < tolerance


def initial_contact_angles(planar_object, num_contacts: int, theta=None, clearance: float = VERTEX_CLEARANCE):
    """Initial contact angles for the grasp in the loop, none on a vertex.

    Args:
        planar_object: a planar :class:`~drake_grasp.geometry.convex_object.ConvexObject`.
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
        gap = wrapped_angle(theta[k] - vertices)
        nearest = int(np.argmin(np.abs(gap)))
        if abs(gap[nearest]) < clearance:
            theta[k] = theta[k] - gap[nearest] + clearance
    return theta


def squeeze_displacements(points, normals, squeeze_depth: float, direction: str = "normal"):
    """Displacements of the fingertip targets that make the squeeze of the hold test.

    Args:
        points: (n, k) contact points c_k (object frame; k = 2 plane, 3 space), m.
        normals: (n, k) unit inward normals n_k.
        squeeze_depth: m.
        direction: "normal": ``squeeze_depth n_k``; "internal":
            ``squeeze_depth (c_bar - c_k) / mean_j |c_bar - c_j|`` with c_bar
            the centroid of the contact points -- they sum to zero (an
            internal force of the grasp; for two contacts, along the line
            joining them).

    Returns:
        (n, k) displacements, m.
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


def fingertip_centres(obj, theta, tip_radius, clearance: float, squeeze_depth: float = 0.0,
                      direction: str = "normal"):
    """Where the centre of each fingertip sphere goes for the contacts theta
    (object frame: the object's plane, or space for a solid).

    ``c_k - (tip_radius + clearance) n_k`` -- the sphere touching the surface
    at the contact point c_k with a gap ``clearance``, n_k the inward normal
    turned round the vertices over :data:`VERTEX_ROUNDING`
    (:meth:`~drake_grasp.geometry.convex_object.ConvexObject.rounded_normals`) --
    moved by :func:`squeeze_displacements` (with the faces' inward normals).
    The targets go round a corner as the contact crosses it, instead of
    jumping across it (the inward normal turns by the corner's exterior
    angle there, 120 deg on a triangle, and the fingertip would cut through
    the corner on its way between the two targets); on a solid they go round
    its edges and vertices the same way. With a clearance, no target comes
    nearer the surface than the tip radius plus :data:`TARGET_GUARD` (or the
    clearance, if smaller; :func:`kept_clear`).

    Args:
        obj: the object (:class:`~drake_grasp.geometry.convex_object.ConvexObject`).
        theta: the contacts' per-contact coordinates: (n,) angles in the
            plane, (n, 2) ``(theta, phi)`` in space, rad.
        tip_radius: m, scalar or (n,) (one per fingertip).
        clearance, squeeze_depth: m.
        direction: see :func:`squeeze_displacements`.

    Returns:
        (n, d + 1) centres, m.
    """
    theta = np.asarray(theta, float)
    points = obj.contact_point(theta)
    normals = obj.inward_normal(theta)
    offset = np.broadcast_to(np.asarray(tip_radius, float) + clearance, points.shape[:-1])
    centres = points - offset[:, None] * obj.rounded_normals(theta, VERTEX_ROUNDING)
    if clearance > 0.0:
        centres = kept_clear(obj, centres, offset - clearance + min(clearance, TARGET_GUARD))
    if squeeze_depth:
        centres = centres + squeeze_displacements(points, normals, squeeze_depth, direction)
    return centres


#: The share of a lift-and-place spent lifting (and as much placing); the rest is the transit.
LIFT_SHARE = 0.25
#: Points of a relocation's way sampled to measure its length (:func:`relocation_centres`).
_PATH_SAMPLES = 65
#: The lengths along the ways of recent relocations (the way of a relocation is the same at
#: every control step of its motion).
_PATH_LENGTHS: dict = {}


def _smooth(x):
    """The smoothstep 3 x^2 - 2 x^3 of ``x`` clipped to [0, 1] (no jump of speed at its ends)."""
    x = min(1.0, max(0.0, float(x)))
    return x * x * (3.0 - 2.0 * x)


def relocation_waypoint(obj, centres, old, new, kinds, progress: float, tip_radius, clearance: float,
                        lift_height: float, R_OW) -> np.ndarray:
    """The fingertip ``centres`` (n, d + 1, object frame) with the relocated contacts' a share
    ``progress`` of their way (:func:`relocation_centres`; a solid's fingers turn between opposite
    directions over the top, the world's z axis in the object frame).

    Args:
        obj: the object; centres: (n, d + 1) the fingertips' centres at the stand-off.
        old, new: (n, d) per-contact coordinates before and after the relocation.
        kinds: (n,) 0 stays, 1 slides, 2 is lifted and placed.
        tip_radius: m, scalar or (n,); clearance, lift_height: m.
        R_OW: (3, 3) the object's orientation's inverse (object from world).
    """
    centres = np.array(centres, float)
    kinds = np.asarray(kinds, float)
    moved = np.flatnonzero(kinds > 0.5)
    if len(moved) == 0:
        return centres
    n = len(centres)
    radii = np.broadcast_to(np.asarray(tip_radius, float), (n,))
    up = None if obj.plane_normal is not None else np.asarray(R_OW)[:, 2]  # a solid: over the top, away from the table
    old, new = (np.asarray(x, float).reshape(n, -1) for x in (old, new))
    centres[moved] = relocation_centres(obj, old[moved], new[moved], kinds[moved] > 1.5, progress, radii[moved],
                                        clearance, lift_height, up)
    return centres


def relocation_centres(obj, old, new, lifted, progress: float, tip_radius, clearance: float,
                       lift_height: float, up=None) -> np.ndarray:
    """Where the fingertips of relocated contacts go, a share ``progress`` (0 to 1) of the way.

    The contact's direction from the centroid turns from ``old`` to ``new`` on the great circle
    (:meth:`~drake_grasp.geometry.convex_object.ConvexObject.direction_coordinates`; between opposite
    directions, the one through ``up``, object frame, default the z axis of a solid), and the
    fingertip is :func:`fingertip_centres` of the contact on the way: so it goes round the edges
    and vertices between them as the estimator's targets do. A *slide* keeps the gap
    ``clearance`` and turns all the way; a *lift* (``lifted``) first widens the gap by
    ``lift_height`` along the (rounded) normal (:data:`LIFT_SHARE` of the time), turns clear of
    the surface, and narrows it again over the new contact.

    Args:
        obj: the object; old, new: (k, d) per-contact coordinates; lifted: (k,) bools.
        progress: the share of the motion done; tip_radius: m, scalar or (k,).
        clearance, lift_height: m.
        up: (d + 1,) the way to turn between opposite directions.

    Returns:
        (k, d + 1) centres in the object frame, m.
    """
    old, new = (np.asarray(x, float).reshape(-1, obj.coordinate_dim) for x in (old, new))
    radii = np.broadcast_to(np.asarray(tip_radius, float), (len(old),))
    centroid = np.asarray(obj.centroid, float)
    dim = obj.coordinate_dim + 1
    up = np.eye(dim)[-1] if up is None else np.asarray(up, float)
    out = np.empty((len(old), dim))
    for k in range(len(old)):
        a, b = (obj.contact_point(obj.coordinates(x[k:k + 1]))[0] - centroid for x in (old, new))
        a, b = a / np.linalg.norm(a), b / np.linalg.norm(b)
        angle = math.acos(max(-1.0, min(1.0, float(a @ b))))
        side = None
        if angle > math.pi - 1e-6:  # opposite: through the direction of `up` square to a
            side = up - (up @ a) * a if dim == 3 else np.array([-a[1], a[0]])
            if np.linalg.norm(side) < 1e-9:
                side = np.roll(a, 1) - (np.roll(a, 1) @ a) * a
            side /= np.linalg.norm(side)

        def centres(turns, gap):
            turns = np.atleast_1d(np.asarray(turns, float))
            if side is not None:
                directions = np.cos(turns * math.pi)[:, None] * a + np.sin(turns * math.pi)[:, None] * side
            elif angle < 1e-9:
                directions = np.repeat(a[None], len(turns), axis=0)
            else:
                directions = np.sin((1 - turns) * angle)[:, None] * a + np.sin(turns * angle)[:, None] * b
            coordinates = obj.coordinates(np.asarray(obj.direction_coordinates(directions), float)
                                          .reshape(len(turns), obj.coordinate_dim))
            return fingertip_centres(obj, coordinates, radii[k], gap)

        if lifted[k]:
            share = _smooth((progress - LIFT_SHARE) / (1.0 - 2.0 * LIFT_SHARE))
            gap = clearance + lift_height * min(_smooth(progress / LIFT_SHARE),
                                                _smooth((1.0 - progress) / LIFT_SHARE))
        else:
            share, gap = _smooth(progress), clearance
        # The same share of the way's length (the ray turning at a constant rate would sweep
        # a flat facet fastest far from its centre), measured once per way at the transit's gap.
        transit_gap = clearance + (lift_height if lifted[k] else 0.0)
        key = (id(obj), a.tobytes(), b.tobytes(), up.tobytes(), float(radii[k]), transit_gap)
        if key not in _PATH_LENGTHS:
            if len(_PATH_LENGTHS) > 64:
                _PATH_LENGTHS.clear()
            turns = np.linspace(0.0, 1.0, _PATH_SAMPLES)
            steps = np.linalg.norm(np.diff(centres(turns, transit_gap), axis=0), axis=1)
            _PATH_LENGTHS[key] = (turns, np.concatenate([[0.0], np.cumsum(steps)]))
        turns, lengths = _PATH_LENGTHS[key]
        turn = float(np.interp(share * lengths[-1], lengths, turns)) if lengths[-1] > 0 else share
        out[k] = centres(turn, gap)[0]
    return out


def resting_facets(obj, R_WO) -> tuple:
    """The flat facet a solid at pose rotation ``R_WO`` rests on (the one the ray straight down
    from its centroid meets; out of a hand's reach from above), as a tuple; () in the plane and
    where that face is curved (a sphere's)."""
    if obj.plane_normal is not None:  # the contacts stay in the plane, off the cap it stands on
        return ()
    down = np.asarray(R_WO, float).T @ np.array([0.0, 0.0, -1.0])
    face = int(np.ravel(obj.face_index(obj.direction_coordinates(down[None])))[0])
    try:
        obj.face_placement(face)
    except ValueError:  # a curved face
        return ()
    return (face,)


def kept_clear(obj, centres, distance) -> np.ndarray:
    """Fingertip centres (n, d + 1) moved out, where they are closer than ``distance`` (n,) to
    the surface, to that distance from their nearest surface point
    (:meth:`~drake_grasp.geometry.convex_object.ConvexObject.nearest_surface_point`), along the line
    from it; the others unchanged. Continuous in the centres."""
    centres = np.asarray(centres, float)
    nearest, _ = obj.nearest_surface_point(centres)
    away = centres - nearest
    gap = np.linalg.norm(away, axis=-1)
    close = gap < distance
    if not np.any(close):
        return centres
    moved = nearest + (distance / np.where(gap > 0.0, gap, 1.0))[:, None] * away
    return np.where(close[:, None], moved, centres)


def tip_radii(parameters: HandArmParameters, digits: Sequence[str]) -> np.ndarray:
    """(n,) radii of the fingertip spheres of ``digits``, m."""
    hand = parameters.hand
    return np.array([hand.thumb.link_radius if d == "thumb" else hand.finger.link_radius for d in digits])


def grasp_line_angles(obj, theta) -> np.ndarray:
    """(n,) rad: the angle between each contact's inward normal and the
    direction from its contact point to the centroid of the contact points
    (for two contacts, the line joining them), for per-contact coordinates
    ``theta`` ((n,) in the plane, (n, 2) in space). A squeeze along that line
    (the internal force) is held by Coulomb friction only if the angle is
    below atan(mu) at every contact."""
    points = obj.contact_point(np.asarray(theta, float))
    normals = obj.inward_normal(np.asarray(theta, float))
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
