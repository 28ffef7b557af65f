"""Convex planar objects: the convex polygon and the circle (the catalog of Fig 8 is
:mod:`drake_grasp.geometry.catalog`).

Contact coordinate (docs/design.md): ``theta`` is the polar angle about the
object's **area centroid**, measured from the object frame's +x axis, in
radians. The ray at ``theta`` meets the boundary at the contact point. The
faces of a polygon are numbered in counter-clockwise order, face ``j`` running
from vertex ``j`` to vertex ``j + 1``; a vertex belongs to the face that
starts there.

Each face is described by its *perpendicular* (paper §3.1.3, Fig 5): the
angle ``theta0`` of its outward normal and its distance ``r0`` from the
centroid. A circle has one face whose perpendicular is the radius through the
contact (the tangent line is the "local planar facet" of the moment-closure
model).

The choice of face is discrete and is made on float values; everything else
(contact point, normal) is smooth within a face and scalar-generic.
"""

from __future__ import annotations

import abc
import math
from typing import NamedTuple

import numpy as np

from drake_grasp.geometry.convex_object import (
    ConvexObject,
    FacePlacement,
    PlantGeometry,
    RoundObject,
    Symmetry,
    checked_face,
    curved_face_coordinates,
    cylinder_geometry,
    display_name_of,
    extruded_polygon_geometry,
    positive_size,
)
from drake_grasp.base.scalar import TWO_PI, float_values, wrapped_angle
from drake_grasp.base.wrench import WrenchModel, facet_model_wrench, facet_wrench

#: Relative tolerance of the geometric validation and symmetry tests.
GEOMETRY_TOLERANCE = 1e-9

#: Vertices lie within this distance of the origin (m), and an object spans at least its
#: inverse: the products the geometry forms (areas, volumes, their moments) stay finite floats.
COORDINATE_LIMIT = 1e50


class Facets(NamedTuple):
    """The facet (face) of each contact and its perpendicular (§3.1.3, Fig 5).

    Each field has the shape of the contact angles: ``index`` the face,
    ``theta0`` the angle of its outward normal, ``r0`` its distance from the
    centroid, ``cos0``/``sin0`` the cosine and sine of ``theta0``.
    """

    index: np.ndarray
    theta0: np.ndarray
    r0: np.ndarray
    cos0: np.ndarray
    sin0: np.ndarray


class PlanarObject(ConvexObject):
    """A planar object (:class:`ConvexPolygon`, :class:`Circle`): contacts have one coordinate,
    ``theta``, and wrenches are ``(f_x, f_y, m_z)`` (Eq 6 restricted to the plane).

    The per-contact coordinates are the angles ``theta`` (shape ``(...)``); a
    configuration is ``theta[..., None]``.
    """

    coordinate_dim = 1
    wrench_dim = 3

    def coordinates(self, psi):
        return np.asarray(psi)[..., 0]

    def configuration(self, coordinates):
        return np.asarray(coordinates)[..., None]

    def direction_coordinates(self, offsets) -> np.ndarray:
        offsets = np.asarray(offsets, dtype=float)
        return np.arctan2(offsets[..., 1], offsets[..., 0])

    def random_coordinates(self, rng, shape) -> np.ndarray:
        return rng.uniform(0.0, TWO_PI, size=shape)[..., None]

    coordinate_names = ("theta",)

    @property
    def plane_normal(self) -> np.ndarray:
        """The z axis of the object frame: the outline lies in the plane z = 0."""
        return np.array([0.0, 0.0, 1.0])

    def direction_distance(self, a, b) -> float:
        """The wrapped ``|theta_a - theta_b|``, rad."""
        a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
        return float(abs(wrapped_angle(a[0] - b[0])))

    def reported_coordinates(self, psi) -> np.ndarray:
        """The angles ``theta mod 2 pi``, (n,)."""
        return np.mod(np.asarray(psi)[:, 0], 2.0 * math.pi)

    def in_space(self, vectors, height: float = 0.0) -> np.ndarray:
        """``(x, y, height)``."""
        vectors = np.asarray(vectors, float)
        return np.concatenate([vectors, np.full(vectors.shape[:-1] + (1,), float(height))], axis=-1)

    def placement_wrench(self, placements):
        """Eq 25 with ``phi0 = 0``: the planar wrench (k, 3) and its Jacobian (k, 3, 1)."""
        theta0 = np.array([p.theta0 for p in placements])
        return facet_wrench(theta0, np.zeros(len(placements)), self.moment_arm)

    def facet_point_coordinates(self, placement, r) -> np.ndarray:
        """``theta0 + atan2(r_theta, r0)`` (Eq 27)."""
        return np.array([placement.theta0 + math.atan2(r[0], placement.r0)])

    def ray_surface_coordinates(self, coordinates, placement) -> np.ndarray:
        """``r_theta = r0 tan(theta - theta0)`` (Fig 5); a ray at a right angle or more from the
        perpendicular misses the face's line: just short of a right angle, that side."""
        offset = float(wrapped_angle(np.asarray(coordinates, dtype=float)[0] - placement.theta0))
        if abs(offset) >= 0.5 * np.pi:
            offset = np.copysign(0.5 * np.pi - 1e-6, offset)
        return np.array([placement.r0 * np.tan(offset)])

    def body_geometry(self, extrusion_height: float) -> PlantGeometry:
        """The extrusion by ``extrusion_height``."""
        return self.plant_geometry(extrusion_height)

    def _extrusion_height(self, height):
        if height is None:
            raise ValueError(f"{self.name} is planar: its plant body is an extrusion, give its height")
        return positive_size("extrusion height", height)

    def faces_and_perpendiculars(self, theta, reference=None):
        """Faces and their perpendiculars ``(faces, theta0, r0)`` for contacts at ``theta``.

        The face is a discrete choice made on float angles: ``reference``
        (float, shape of ``theta``) when given, otherwise the float values of
        ``theta``. A symbolic ``theta`` with free variables needs ``reference``.
        """
        facets = self.facets(theta, reference)
        return facets.index, facets.theta0, facets.r0

    def facets(self, theta, reference=None) -> Facets:
        """The :class:`Facets` of contacts at ``theta`` (choice as in :meth:`faces_and_perpendiculars`)."""
        choice = float_values(theta) if reference is None else np.broadcast_to(
            np.asarray(reference, dtype=float), np.shape(theta))
        faces = self.face_index(choice)
        return self._facets(faces, choice)

    @abc.abstractmethod
    def _facets(self, faces, choice) -> Facets:
        """The :class:`Facets` of the float ``faces`` chosen on the float angles ``choice``."""

    def contact_point(self, theta, reference=None):
        """Contact point in the object frame for each ``theta`` (shape ``theta.shape + (2,)``).

        The ray from the centroid at ``theta`` meets the face line at distance
        ``r0 / cos(theta - theta0)``. Scalar-generic.
        """
        theta = np.asarray(theta)
        _, theta0, r0 = self.faces_and_perpendiculars(theta, reference)
        radius = r0 / np.cos(theta - theta0)
        x = self.centroid[0] + radius * np.cos(theta)
        y = self.centroid[1] + radius * np.sin(theta)
        return np.stack([x, y], axis=-1)

    def inward_normal(self, theta, reference=None):
        """Unit inward normal at the contact (shape ``theta.shape + (2,)``)."""
        theta = np.asarray(theta)
        _, theta0, _ = self.faces_and_perpendiculars(theta, reference)
        return np.stack([-np.cos(theta0), -np.sin(theta0)], axis=-1)

    @abc.abstractmethod
    def outline(self, samples: int = 256) -> np.ndarray:
        """Points along the boundary, closed (the first point repeated last), (k, 2)."""


def _cross(a, b):
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


class ConvexPolygon(PlanarObject):
    """A strictly convex polygon given by its vertices (any orientation).

    Args:
        vertices: (m, 2) array-like of vertex coordinates in the object frame,
            metres; m >= 3, no repeated or collinear consecutive vertices,
            strictly convex and simple. Clockwise input is reversed so that
            faces are numbered counter-clockwise.
        name: identifier (used in results and on the command line).
        display_name: human-readable name (tables, figures).

    Raises:
        ValueError: naming the first problem found with the vertices.
    """

    def __init__(self, vertices, name: str = "polygon", display_name: str | None = None):
        vertices = _validated_vertices(vertices)
        self.name = name
        self.display_name = display_name_of(name, display_name)
        self.vertices = vertices
        area2 = np.sum(_cross(vertices, np.roll(vertices, -1, axis=0)))
        cross_terms = _cross(vertices, np.roll(vertices, -1, axis=0))
        nxt = np.roll(vertices, -1, axis=0)
        self.area = 0.5 * area2
        self.centroid = ((vertices + nxt) * cross_terms[:, None]).sum(axis=0) / (3.0 * area2)
        q = vertices - self.centroid
        self._centered = q
        edges = np.roll(q, -1, axis=0) - q
        lengths = np.linalg.norm(edges, axis=1)
        tangents = edges / lengths[:, None]
        outward = np.stack([tangents[:, 1], -tangents[:, 0]], axis=1)
        self.face_lengths = lengths
        #: Angle of the outward normal of each face (the perpendicular's theta0).
        self.face_normal_angles = np.arctan2(outward[:, 1], outward[:, 0])
        #: Distance of each face from the centroid (the perpendicular's r0).
        self.face_distances = np.einsum("ij,ij->i", outward, q)
        self._facet_table = np.stack([self.face_normal_angles, self.face_distances,
                                      outward[:, 0], outward[:, 1]])
        self.num_faces = len(q)
        self.vertex_angles = np.arctan2(q[:, 1], q[:, 0])
        self._angle_origin = self.vertex_angles[0]
        self._cumulative_angles = np.mod(self.vertex_angles - self._angle_origin, TWO_PI)
        self._cumulative_angles[0] = 0.0
        arms_start = np.abs(np.einsum("ij,ij->i", tangents, q))
        arms_end = np.abs(np.einsum("ij,ij->i", tangents, np.roll(q, -1, axis=0)))
        self.moment_arm = float(max(arms_start.max(), arms_end.max()))
        self.symmetry = _polygon_symmetry(q)

    def face_index(self, theta) -> np.ndarray:
        """Index of the face each float ``theta`` lies on (vertex -> face starting there)."""
        # u in [0, 2 pi) by floor (np.mod is several times slower on batches).
        # A tiny negative offset may round up to exactly 2 pi: searchsorted then
        # returns m and the face is m - 1, the face that ends at vertex 0, which
        # is the correct face for an angle just below vertex 0.
        u = np.asarray(theta, dtype=float) - self._angle_origin
        u = u - TWO_PI * np.floor(u * (1.0 / TWO_PI))
        return self._cumulative_angles.searchsorted(u, side="right") - 1

    def _facets(self, faces, choice) -> Facets:
        columns = self._facet_table[:, faces]
        return Facets(faces, columns[0], columns[1], columns[2], columns[3])

    def face_perpendiculars(self, faces, coordinates=None):
        """``(theta0, r0)`` of the faces: :attr:`face_normal_angles` and :attr:`face_distances`."""
        faces = np.asarray(faces, dtype=int)
        return self.face_normal_angles[faces], self.face_distances[faces]

    def facet_normals(self) -> np.ndarray:
        """The faces' outward unit normals, (m, 2)."""
        return self._facet_table[2:].T.copy()

    def vertex_coordinates(self) -> np.ndarray:
        """The vertices' polar angles :attr:`vertex_angles`, (m, 1): vertex ``j`` starts face ``j``."""
        return self.vertex_angles[:, None].copy()

    def face_outline(self, face: int) -> np.ndarray:
        """Vertices ``j`` and ``j + 1`` of face ``j``, (2, 2)."""
        face = checked_face(self, face)
        return self.vertices[[face, (face + 1) % self.num_faces]]

    #: On its face a contact's wrench is the facet model (Eq 25) exactly.
    facet_model_is_exact = True

    def exact_wrench(self, psi, reference=None) -> WrenchModel:
        """The facet model (Eq 25) of each contact's face: the exact wrench (Eq 6) of a polygon
        (it equals :func:`~drake_grasp.base.wrench.contact_wrench` at the ray-cast point and normal)."""
        return facet_model_wrench(self, psi, reference)

    def nearest_surface_point(self, points):
        """The nearest boundary points to planar ``points`` (..., 2) and their angles ``theta`` (...):
        each point projected on every edge (clamped to the segment), the nearest kept."""
        points = np.asarray(points, dtype=float)
        flat = points.reshape(-1, 2)
        start = self.vertices
        edge = np.roll(start, -1, axis=0) - start  # (m, 2)
        relative = flat[:, None, :] - start[None, :, :]  # (k, m, 2)
        t = np.clip((relative * edge).sum(-1) / (edge * edge).sum(-1), 0.0, 1.0)
        candidates = start[None] + t[..., None] * edge[None]
        distance = np.linalg.norm(flat[:, None, :] - candidates, axis=-1)
        closest = candidates[np.arange(len(flat)), np.argmin(distance, axis=1)].reshape(points.shape)
        return closest, self.direction_coordinates(closest - self.centroid)

    def rounded_normals(self, coordinates, width: float) -> np.ndarray:
        """Inward normals turned smoothly around the vertices.

        Within ``width`` (m, along the boundary) of a vertex the normal turns
        from the normal of the face before the vertex to that of the face after
        it, its angle blended by the C1 ramp ``lambda = 1/2 + u (3 - u^2) / 4``,
        ``u = e / width`` in [-1, 1], ``e`` the signed distance of the contact
        point from the vertex; elsewhere it is :meth:`inward_normal`.

        Args:
            coordinates: (...) float contact angles ``theta``, rad.
            width: m (> 0).

        Returns:
            (..., 2) unit inward normals.
        """
        width = positive_size("rounding width", width)
        theta = np.asarray(coordinates, dtype=float)
        normals = self.inward_normal(theta)
        m = self.num_faces
        faces = self.face_index(theta)
        points = self.contact_point(theta)
        to_start = np.linalg.norm(points - self.vertices[faces], axis=-1)
        to_end = np.linalg.norm(points - self.vertices[(faces + 1) % m], axis=-1)
        near_end = to_end < to_start
        signed = np.where(near_end, -to_end, to_start)  # < 0 before the vertex
        before = np.where(near_end, faces, (faces - 1) % m)
        after = np.where(near_end, (faces + 1) % m, faces)
        u = np.clip(signed / width, -1.0, 1.0)
        blend = 0.5 + 0.25 * u * (3.0 - u * u)
        angle_before = self.face_normal_angles[before]
        turn = wrapped_angle(self.face_normal_angles[after] - angle_before)
        angle = angle_before + blend * turn  # outward normal angle
        rounded = -np.stack([np.cos(angle), np.sin(angle)], axis=-1)
        return np.where((np.abs(signed) < width)[..., None], rounded, normals)

    def plant_geometry(self, height: float | None = None) -> PlantGeometry:
        """The polygon extruded along z by ``height`` (m), a convex mesh."""
        return extruded_polygon_geometry(self.vertices, self._extrusion_height(height))

    def outline(self, samples: int = 256) -> np.ndarray:
        return np.vstack([self.vertices, self.vertices[:1]])


    def to_dict(self) -> dict:
        return {
            "name": self.name,
            "display_name": self.display_name,
            "kind": "polygon",
            "vertices": self.vertices.tolist(),
            "centroid": self.centroid.tolist(),
            "moment_arm": self.moment_arm,
            "rotation_order": self.symmetry.rotation_order,
            "has_reflection": self.symmetry.has_reflection,
        }

    def __repr__(self):
        return f"ConvexPolygon(name={self.name!r}, faces={self.num_faces})"


class Circle(RoundObject, PlanarObject):
    """A circle of the given radius centred at ``center`` (:class:`~drake_grasp.geometry.convex_object.RoundObject`).

    Its exact wrench has no moment (m_z = 0): every normal passes through the
    centre. The moment normalization ``L`` is the radius, so the local planar
    (tangent line) model of the moment-closure behaviour has unit-bounded
    moments near the contact.

    Args:
        radius: m (> 0); name, display_name: as :class:`ConvexPolygon`'s;
        center: (2,) the centre, m (default the origin).
    """

    @property
    def area(self) -> float:
        return math.pi * self.radius**2

    def face_index(self, theta) -> np.ndarray:
        return np.zeros(np.shape(theta), dtype=int)

    def face_perpendiculars(self, faces, coordinates=None):
        """The tangent line at the contact ``theta`` (float, needed): ``(theta, radius)``."""
        theta0 = curved_face_coordinates(self, coordinates)
        return theta0, np.full(theta0.shape, self.radius)

    def _facets(self, faces, choice) -> Facets:
        """The tangent line at the contact: perpendicular along the contact's radius.

        ``choice`` are float angles (the facet is a discrete choice).
        """
        theta0, r0 = self.face_perpendiculars(faces, choice)
        return Facets(faces, theta0, r0, np.cos(theta0), np.sin(theta0))

    def outline(self, samples: int = 256) -> np.ndarray:
        t = np.linspace(0.0, TWO_PI, samples)
        return self.centroid + self.radius * np.stack([np.cos(t), np.sin(t)], axis=1)

    def face_placement(self, face: int, direction=None) -> FacePlacement:
        """The tangent line whose outward normal is ``direction`` (2,), touched at one point."""
        if direction is None:
            raise ValueError("a placement on the circle needs the direction of its normal")
        theta0 = float(np.arctan2(direction[1], direction[0]))
        return FacePlacement(0, theta0, 0.0, self.radius, np.zeros((1, 1)))

    def adjacent_faces(self, face: int) -> tuple:
        return ()

    def plant_geometry(self, height: float | None = None) -> PlantGeometry:
        """The circle extruded along z by ``height`` (m): a cylinder."""
        return cylinder_geometry(self.radius, self._extrusion_height(height), (*self.centroid, 0.0))

    def to_dict(self) -> dict:
        return {
            "name": self.name,
            "display_name": self.display_name,
            "kind": "circle",
            "radius": self.radius,
            "centroid": self.centroid.tolist(),
            "moment_arm": self.moment_arm,
            "rotation_order": 0,
            "has_reflection": True,
        }


# ----------------------------------------------------------------------------
# Validation and symmetry.


#: Per dimension: how vertices are written, the shape they make and its fewest vertices.
_VERTEX_FORMS = {2: ("(x, y) pairs", "polygon", 3), 3: ("(x, y, z) triples", "polyhedron", 4)}


def vertex_array(vertices, dim: int) -> np.ndarray:
    """The (k, dim) float array of a polygon's (dim 2) or a polyhedron's (dim 3) vertices:
    numbers, enough of them, all finite (``ValueError`` naming the problem otherwise)."""
    form, shape, fewest = _VERTEX_FORMS[dim]
    try:
        array = np.asarray(vertices, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"vertices must be numbers given as {form}") from None
    if array.ndim != 2 or array.shape[1] != dim:
        raise ValueError(f"vertices must be {form}, got an array of shape {array.shape}")
    if len(array) < fewest:
        raise ValueError(f"a {shape} needs at least {fewest} vertices, got {len(array)}")
    if not np.all(np.isfinite(array)):
        raise ValueError("vertices must be finite numbers (no NaN or infinity)")
    largest = float(np.max(np.abs(array)))
    if largest > COORDINATE_LIMIT:
        raise ValueError(f"vertices must lie within {COORDINATE_LIMIT:g} m of the origin "
                         f"(a coordinate is {largest:.3g})")
    extent = float(np.max(np.abs(array - array.mean(axis=0))))
    if 0.0 < extent < 1.0 / COORDINATE_LIMIT:
        raise ValueError(f"the {shape} is too small: its vertices span {extent:.3g} m, "
                         f"less than {1.0 / COORDINATE_LIMIT:g} m")
    return array


def _validated_vertices(vertices) -> np.ndarray:
    array = vertex_array(vertices, 2)
    m = len(array)
    scale = float(np.max(np.abs(array - array.mean(axis=0))))
    if scale == 0.0:
        raise ValueError("vertices are all the same point")
    tolerance = GEOMETRY_TOLERANCE * scale
    nxt = np.roll(array, -1, axis=0)
    edge_lengths = np.linalg.norm(nxt - array, axis=1)
    for j in range(m):
        if edge_lengths[j] <= tolerance:
            raise ValueError(f"vertices {j} and {(j + 1) % m} are repeated")
    edges = nxt - array
    turns = _cross(edges, np.roll(edges, -1, axis=0))  # turn at vertex j+1
    for j in range(m):
        if abs(turns[j]) <= tolerance * max(edge_lengths[j], edge_lengths[(j + 1) % m]):
            raise ValueError(
                f"vertices {j}, {(j + 1) % m} and {(j + 2) % m} are collinear"
            )
    if not (np.all(turns > 0) or np.all(turns < 0)):
        bad = int(np.argmin(turns * np.sign(np.sum(turns)))) + 1
        raise ValueError(f"polygon is not convex (it turns the other way at vertex {bad % m})")
    headings = np.arctan2(edges[:, 1], edges[:, 0])
    exterior = wrapped_angle(np.roll(headings, -1) - headings)
    winding = abs(np.sum(exterior)) / TWO_PI
    if abs(winding - 1.0) > 1e-6:
        raise ValueError(f"polygon is not simple (its boundary winds {winding:.0f} times)")
    if np.sum(turns) < 0:
        array = array[::-1].copy()
    return array


def _polygon_symmetry(q: np.ndarray) -> Symmetry:
    """The rotations and reflections about the centroid that map the polygon ``q`` (its
    vertices relative to the centroid, counter-clockwise) onto itself, each vertex within
    ``1e-7`` of the polygon's size of a vertex.

    A rotation keeps the vertices' cyclic order, so the one that takes vertex 0 to vertex
    ``k`` takes vertex ``j`` to ``j + k``; a reflection reverses it, so the one that takes
    vertex 0 to vertex ``k`` takes ``j`` to ``k - j``. Each of the m rotations and 2m
    reflections that the exhaustive search over vertex pairs would try is checked against
    that one vertex map, and only when it takes vertex 0 to a vertex at its distance from
    the centroid: O(m^2) at worst (a regular polygon, whose 2m symmetries are the output),
    about O(m log m) for an irregular one. The symmetries are listed in the order of that
    search: rotations taking vertex 0 to vertex j = 0, 1, ...; for each j the reflection
    about the bisector of vertices 0 and j, then the one about its perpendicular.
    """
    m = len(q)
    scale = float(np.max(np.linalg.norm(q, axis=1)))
    tolerance = 1e-7 * scale
    z = q[:, 0] + 1j * q[:, 1]  # vertices as complex numbers: a rotation is a product
    twice = np.concatenate([z, z])  # twice[j:j + m] is z[(i + j) % m]
    reversed_twice = twice[::-1]  # reversed_twice[m - 1 - k + i] is z[(k - i) % m]
    angles = np.arctan2(q[:, 1], q[:, 0])
    radii = np.abs(z)
    turned = np.mod(angles - angles[0], TWO_PI)  # increasing from 0 (counter-clockwise)
    turned[0] = 0.0
    # Vertex 0 goes to a vertex of its own distance from the centroid, or the map fails.
    candidates = np.abs(radii - radii[0]) <= tolerance

    def nearest_vertex(point) -> int:
        slot = int(np.searchsorted(turned, (math.atan2(point.imag, point.real) - angles[0]) % TWO_PI))
        return min((slot - 1) % m, slot % m, key=lambda k: abs(z[k] - point))

    def matches(mapped, target) -> bool:
        return bool(np.all(np.abs(mapped - target) <= tolerance))

    faces = tuple(range(m))  # permutations are slices of it (one int object per face)
    rotations, reflections, found = [], [], set()
    for j in range(m):
        if candidates[j]:
            rotation = angles[j] - angles[0]
            if matches(z * complex(math.cos(rotation), math.sin(rotation)), twice[j:j + m]):
                rotations.append(faces[j:] + faces[:j])  # face i -> face i + j
        axis = 0.5 * (angles[j] + angles[0])
        # The reflection about the bisector of vertices 0 and j maps vertex 0 to vertex j;
        # the one about the perpendicular line (axis + pi/2) maps it opposite vertex j,
        # onto a vertex k only if one lies there.
        for double_axis in (2 * axis, 2 * axis + math.pi):
            turn = complex(math.cos(double_axis), math.sin(double_axis))
            k = j if double_axis == 2 * axis else nearest_vertex(z[0].conjugate() * turn)
            if not candidates[k]:
                continue
            start = m - 1 - k
            if matches(np.conj(z) * turn, reversed_twice[start:start + m]):
                permutation = faces[k - 1::-1] + faces[:k - 1:-1]  # face i -> face k - 1 - i
                if permutation not in found:
                    found.add(permutation)
                    reflections.append(permutation)
    identity = tuple(range(m))
    rotations.sort(key=lambda p: p != identity)
    return Symmetry(
        rotation_order=len(rotations),
        has_reflection=bool(reflections),
        face_permutations=tuple(rotations) + tuple(reflections),
    )


#: Per dimension: how a vertex is written, what it is called and how many numbers it has.
_VERTEX_TEXT = {2: ("x,y x,y x,y ...", "an x,y pair", "two"), 3: ("x,y,z x,y,z ...", "an x,y,z triple", "three")}


def parse_points(text: str, dim: int) -> np.ndarray:
    """Parse ``"x,y x,y ..."`` (dim 2) or ``"x,y,z x,y,z ..."`` (dim 3; ``;`` also
    separates vertices) into a (k, dim) array.

    Raises:
        ValueError: when a vertex is not ``dim`` numbers.
    """
    expected, called, count = _VERTEX_TEXT[dim]
    items = str(text).replace(";", " ").split()
    if not items:
        raise ValueError(f"no vertices given; expected \"{expected}\"")
    points = []
    for item in items:
        parts = item.split(",")
        if len(parts) != dim:
            raise ValueError(f"vertex {item!r} is not {called}")
        try:
            points.append(tuple(float(part) for part in parts))
        except ValueError:
            raise ValueError(f"vertex {item!r} is not {count} numbers") from None
    return np.asarray(points, dtype=float)


def parse_vertices(text: str) -> np.ndarray:
    """Parse ``"x,y x,y ..."`` into an (m, 2) array.

    Raises:
        ValueError: when a pair is not two numbers.
    """
    return parse_points(text, 2)
