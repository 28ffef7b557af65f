"""Convex solids: a sphere, a cylinder, convex polyhedra from vertices, and their catalog.

Spatial contact coordinate (docs/design.md): ``psi = (theta, phi)``, the azimuth
``theta`` (from the object frame's +x axis, about +z) and the elevation
``phi`` (from the xy-plane towards +z) of the direction ``u(theta, phi) =
(cos theta cos phi, sin theta cos phi, sin phi)`` seen from the solid's
**volume centroid**, in radians. The ray from the centroid along ``u`` meets
the surface at the contact point. Any real ``(theta, phi)`` is accepted: an
elevation past a pole (``cos phi < 0``) names the direction of
``(theta + pi, pi - phi)``, so the coordinates integrated by the estimator
never need wrapping.

Each facet is described by its *perpendicular* ``(r0, theta0, phi0)`` (paper
§3.1.3, Fig 5): the direction angles of its outward normal and its distance
from the centroid. The facet of a contact is the plane the ray meets first
(largest ``(u . n_j) / r0_j``); on an edge or a vertex, where several tie, the
facet with the lowest index is chosen. A curved surface (sphere, the side of
a cylinder) has one facet whose perpendicular passes through the contact: its
tangent plane, the "local planar facet" of the moment-closure model (Eq 25).

Wrenches are 6-D, ``w = (f_x, f_y, f_z, m_x, m_y, m_z)``: the force is the
unit inward normal and the moment ``(r x f) / L``, ``L`` the largest moment
arm ``max |r x n|`` over the surface, so every element lies in [-1, 1]
(docs/design.md, §3.1.1). The face choice is discrete and made on float values
(or on ``reference`` angles); everything else is scalar-generic.

The catalog of solids (:mod:`drake_grasp.geometry.catalog`) holds ``cube``, ``box``,
``regular_tetrahedron``, ``octahedron``, ``sphere`` and the ten planar objects
of Fig 8 extruded along z into prisms of height :data:`PRISM_HEIGHT` (as the
prism models in ``models/objects``), so the contact coordinate at ``phi = 0``
of a prism is the planar ``theta``.
"""

from __future__ import annotations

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
    convex_mesh_geometry,
    curved_face_coordinates,
    cylinder_geometry,
    display_name_of,
    extruded_polygon_geometry,
    finite_center,
    positive_size,
    sphere_geometry,
)
from drake_grasp.geometry.polygons import Circle, ConvexPolygon, parse_points
from drake_grasp.geometry.polytope import (
    ValidatedPolytope,
    distinct_points,
    largest_moment_arm,
    merged_facets,
    nearest_on_polytope,
    polyhedron_symmetry,
    polytope_adjacency,
    validated_polytope,
    volume_and_centroid,
)
from drake_grasp.base.scalar import TWO_PI, float_values, stack_last, wrapped_angle
from drake_grasp.base.wrench import WrenchModel, contact_direction, facet_frame, facet_model_wrench, facet_wrench

#: Height of the catalog prisms (m), as the prism models of ``models/objects``.
PRISM_HEIGHT = 0.04

#: Density of the printed catalog prisms (kg/m^3), as the prism models of ``models/objects``
#: (``ObjectPrismParameters.density``): the default density of solids from meshes.
PRISM_DENSITY = 300.0


def direction_angles(x, y, z):
    """``(theta, phi)`` of the direction ``(x, y, z)`` (float arrays), ``phi`` in [-pi/2, pi/2]."""
    x, y, z = (np.asarray(a, dtype=float) for a in (x, y, z))
    return np.arctan2(y, x), np.arctan2(z, np.hypot(x, y))


def canonical_coordinates(psi) -> np.ndarray:
    """Float ``(theta, phi)`` naming the same directions with ``theta`` in [0, 2 pi)
    and ``phi`` in [-pi/2, pi/2] (coordinates past a pole are folded back)."""
    psi = np.asarray(psi, dtype=float)
    u = contact_direction(psi[..., 0], psi[..., 1])
    theta, phi = direction_angles(*u)
    return np.stack([np.mod(theta, TWO_PI), phi], axis=-1)


class SpatialFacets(NamedTuple):
    """The facet of each spatial contact and its perpendicular ``(r0, theta0, phi0)`` (§3.1.3, Fig 5).

    Each field has the shape of the contacts (``psi.shape[:-1]``): ``index``
    the facet, ``theta0``/``phi0`` the direction angles of its outward normal,
    ``r0`` its distance from the volume centroid.
    """

    index: np.ndarray
    theta0: np.ndarray
    phi0: np.ndarray
    r0: np.ndarray


class SpatialObject(ConvexObject):
    """A solid (:class:`Sphere`, :class:`Cylinder`, :class:`ConvexPolyhedron`): contacts have the
    coordinates ``(theta, phi)`` and wrenches are ``(f_x, f_y, f_z, m_x, m_y, m_z)`` (Eq 6).

    The per-contact coordinates and the configuration are both ``psi`` (..., 2).
    """

    coordinate_dim = 2
    wrench_dim = 6

    def coordinates(self, psi):
        return np.asarray(psi)

    def configuration(self, coordinates):
        return np.asarray(coordinates)

    def direction_coordinates(self, offsets) -> np.ndarray:
        offsets = np.asarray(offsets, dtype=float)
        return np.stack(direction_angles(offsets[..., 0], offsets[..., 1], offsets[..., 2]), axis=-1)

    def random_coordinates(self, rng, shape) -> np.ndarray:
        """``theta`` uniform in [0, 2 pi), ``phi = asin(s)`` with ``s`` uniform in [-1, 1]."""
        theta = rng.uniform(0.0, TWO_PI, size=shape)
        phi = np.arcsin(rng.uniform(-1.0, 1.0, size=shape))
        return np.stack([theta, phi], axis=-1)

    coordinate_names = ("theta", "phi")
    plane_normal = None

    def direction_distance(self, a, b) -> float:
        """The arc between the directions ``u(theta, phi)`` (the first-harmonic force is ``-u``, Eq 16), rad."""
        a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
        u, v = (np.array(contact_direction(x[0], x[1])) for x in (a, b))
        return float(np.arctan2(np.linalg.norm(np.cross(u, v)), u @ v))

    def reported_coordinates(self, psi) -> np.ndarray:
        """The configuration, (n, 2)."""
        return psi

    def in_space(self, vectors, height: float = 0.0) -> np.ndarray:
        """The vectors as they are (``height`` unused)."""
        return np.asarray(vectors, float)

    def placement_wrench(self, placements):
        """Eq 25: the spatial wrench (k, 6) and its Jacobian (k, 6, 2)."""
        theta0 = np.array([p.theta0 for p in placements])
        zeros = np.zeros(len(placements))
        return facet_wrench(theta0, zeros, self.moment_arm, np.array([p.phi0 for p in placements]), zeros)

    def facet_point_coordinates(self, placement, r) -> np.ndarray:
        """The direction of ``r0 n + r_theta theta_hat + r_phi phi_hat`` (Eq 25's facet frame)."""
        normal, theta_hat, phi_hat = facet_frame(placement.theta0, placement.phi0)
        point = [placement.r0 * normal[i] + r[0] * theta_hat[i] + r[1] * phi_hat[i] for i in range(3)]
        return self.direction_coordinates(np.array(point, dtype=float))

    def ray_surface_coordinates(self, coordinates, placement) -> np.ndarray:
        """``r0 (u . theta_hat, u . phi_hat) / (u . n)`` for the ray's direction ``u``; a ray
        that misses the plane (``u . n <= 1e-9``) gives the point ``1e3 r0`` out along the plane,
        that way."""
        coordinates = np.asarray(coordinates, dtype=float)
        u = np.array(contact_direction(coordinates[0], coordinates[1]))
        normal, theta_hat, phi_hat = (np.array(e, dtype=float) for e in facet_frame(placement.theta0, placement.phi0))
        along = np.array([u @ theta_hat, u @ phi_hat])
        height = u @ normal
        if height > 1e-9:
            return placement.r0 * along / height
        return 1e3 * placement.r0 * along / max(np.linalg.norm(along), 1e-300)

    def body_geometry(self, extrusion_height: float) -> PlantGeometry:
        """The solid's own :meth:`plant_geometry`."""
        return self.plant_geometry(None)

    # -- facets -------------------------------------------------------------

    def _choice(self, psi, reference):
        psi = np.asarray(psi)
        if reference is None:
            return float_values(psi)
        return np.broadcast_to(np.asarray(reference, dtype=float), psi.shape)

    def facets(self, psi, reference=None) -> SpatialFacets:
        """The :class:`SpatialFacets` of contacts at ``psi``.

        Args:
            psi: (..., 2) contact coordinates (any scalar type).
            reference: optional float (..., 2) coordinates on which the facets
                are chosen (needed for symbolic ``psi``); default: the float
                values of ``psi``.
        """
        choice = self._choice(psi, reference)
        faces = self.face_index(choice)
        theta0, phi0, r0 = self.face_perpendiculars(faces, choice)
        return SpatialFacets(faces, theta0, phi0, r0)

    def faces_and_perpendiculars(self, psi, reference=None):
        """The facets and their perpendiculars ``(faces, theta0, phi0, r0)`` (:meth:`facets` as a
        tuple): four float arrays of shape ``psi.shape[:-1]``."""
        return tuple(self.facets(psi, reference))

    # -- contact geometry (scalar-generic) ----------------------------------

    def contact_point(self, psi, reference=None):
        """Contact point in the object frame, shape ``psi.shape[:-1] + (3,)``.

        The ray along ``u`` meets the facet plane at distance ``r0 / (u . n_hat)``.
        """
        psi = np.asarray(psi)
        _, theta0, phi0, r0 = self.faces_and_perpendiculars(psi, reference)
        u = contact_direction(psi[..., 0], psi[..., 1])
        normal, _, _ = facet_frame(theta0, phi0)
        radius = r0 / (u[0] * normal[0] + u[1] * normal[1] + u[2] * normal[2])
        return stack_last([self.centroid[i] + radius * u[i] for i in range(3)])

    def inward_normal(self, psi, reference=None):
        """Unit inward normal at the contact, shape ``psi.shape[:-1] + (3,)``."""
        _, theta0, phi0, _ = self.faces_and_perpendiculars(psi, reference)
        normal, _, _ = facet_frame(theta0, phi0)
        return stack_last([-normal[0], -normal[1], -normal[2]])



# ----------------------------------------------------------------------------
# Sphere and cylinder.


class Sphere(RoundObject, SpatialObject):
    """A sphere of the given radius centred at ``center`` (:class:`~drake_grasp.geometry.convex_object.RoundObject`).

    Its exact wrench has no moment: every normal passes through the centre,
    and it is exactly the 6-D first-harmonic model (Eq 16). ``L`` is the
    radius (as for the circle), so the tangent-plane model of moment closure
    has unit-bounded moments near the contact.

    Args:
        radius: m (> 0); name, display_name: as :class:`ConvexPolyhedron`'s;
        center: (3,) the centre, m (default the origin).
    """

    @property
    def volume(self) -> float:
        return 4.0 / 3.0 * math.pi * self.radius**3

    def face_index(self, psi_values) -> np.ndarray:
        return np.zeros(np.shape(psi_values)[:-1], dtype=int)

    def face_perpendiculars(self, faces, psi_values=None):
        """The tangent plane at the contact: its perpendicular is the contact's radius."""
        psi_values = curved_face_coordinates(self, psi_values)
        return psi_values[..., 0], psi_values[..., 1], np.full(psi_values.shape[:-1], self.radius)

    def face_placement(self, face: int, direction=None) -> FacePlacement:
        """The tangent plane whose outward normal is ``direction`` (3,), touched at one point."""
        if direction is None:
            raise ValueError("a placement on the sphere needs the direction of its normal")
        theta0, phi0 = direction_angles(*direction)
        return FacePlacement(0, float(theta0), float(phi0), self.radius, np.zeros((1, 2)))

    def adjacent_faces(self, face: int) -> tuple:
        return ()

    def plant_geometry(self, height: float | None = None) -> PlantGeometry:
        _no_height(self, height)
        return sphere_geometry(self.radius, self.centroid)

    def to_dict(self) -> dict:
        return {"name": self.name, "display_name": self.display_name, "kind": "sphere",
                "radius": self.radius, "centroid": self.centroid.tolist(),
                "moment_arm": self.moment_arm, "rotation_order": 0, "has_reflection": True,
                "faces": self.num_faces}


class Cylinder(SpatialObject):
    """A circular cylinder (the circle of Fig 8 extruded along z), centroid at ``center``.

    Facets: 0 the curved side (its tangent plane at the contact, perpendicular
    ``(radius, theta, 0)``), 1 the bottom cap (``phi0 = -pi/2``), 2 the top
    cap. On the side the exact wrench is ``f = -(cos theta, sin theta, 0)``,
    ``m = (z sin theta, -z cos theta, 0) / L`` with ``z = radius tan phi``
    (for ``cos phi > 0``); on
    a cap it is the facet model (Eq 25). ``L = max(radius, height / 2)``.
    """

    def __init__(self, radius: float = 0.04, height: float = PRISM_HEIGHT, name: str = "cylinder",
                 display_name: str | None = None, center=(0.0, 0.0, 0.0)):
        radius, height = positive_size("cylinder radius", radius), positive_size("cylinder height", height)
        center = finite_center("cylinder", center, 3)
        self.name = name
        self.display_name = display_name_of(name, display_name)
        self.radius, self.height = radius, height
        self.centroid = center
        self.volume = math.pi * radius**2 * height
        self.moment_arm = max(radius, 0.5 * height)
        self.num_faces = 3
        self._slope = 0.5 * height / radius  # |tan phi| below which the ray meets the side
        self.symmetry = Symmetry(rotation_order=0, has_reflection=True,
                                 face_permutations=((0, 1, 2), (0, 2, 1)))

    def face_index(self, psi_values) -> np.ndarray:
        psi_values = np.asarray(psi_values, dtype=float)
        phi = psi_values[..., 1]
        c, s = np.cos(phi), np.sin(phi)
        side = np.abs(s) <= self._slope * np.abs(c)
        return np.where(side, 0, np.where(s < 0, 1, 2))

    def face_perpendiculars(self, faces, psi_values=None):
        psi_values = curved_face_coordinates(self, psi_values)
        faces = np.asarray(faces)
        theta = psi_values[..., 0]
        # A side contact with cos(phi) < 0 lies at azimuth theta + pi.
        theta_side = np.where(np.cos(psi_values[..., 1]) < 0, theta + math.pi, theta)
        theta0 = np.where(faces == 0, theta_side, 0.0)
        phi0 = np.where(faces == 0, 0.0, np.where(faces == 1, -0.5 * math.pi, 0.5 * math.pi))
        r0 = np.where(faces == 0, self.radius, 0.5 * self.height)
        return theta0, phi0, r0

    #: On the curved side the facet (tangent-plane) model is not the exact wrench.
    facet_model_is_exact = False

    def facet_normals(self):
        """None: the side is curved."""
        return None

    def vertex_coordinates(self) -> np.ndarray:
        """No vertex (the rims are circles): (0, 2)."""
        return np.zeros((0, 2))

    def face_outline(self, face: int) -> np.ndarray:
        """No vertex on the side or the round caps: (0, 3)."""
        checked_face(self, face)
        return np.zeros((0, 3))

    def exact_wrench(self, psi, reference=None) -> WrenchModel:
        """Side contacts: the closed form of the class docstring; caps: Eq 25."""
        psi = np.asarray(psi)
        faces = self.face_index(self._choice(psi, reference))
        model = facet_model_wrench(self, psi, reference)
        side = faces == 0
        if not np.any(side):
            return model
        theta, phi = psi[..., 0], psi[..., 1]
        # Past a pole (cos phi < 0) the contact lies at azimuth theta + pi: the
        # force changes sign, the moment (with z = s radius tan phi) does not.
        s = np.where(np.cos(self._choice(psi, reference)[..., 1]) < 0.0, -1.0, 1.0)
        ct, st = np.cos(theta) * s, np.sin(theta) * s
        tangent = np.tan(phi) * s
        secant2 = 1.0 + tangent * tangent
        inv_arm = 1.0 / self.moment_arm
        z, dz, d2z = self.radius * tangent, self.radius * secant2 * s, 2.0 * self.radius * secant2 * tangent
        zero = 0.0 * ct
        w = stack_last([-ct, -st, zero, z * st * inv_arm, -z * ct * inv_arm, zero])
        g_t = stack_last([st, -ct, zero, z * ct * inv_arm, z * st * inv_arm, zero])
        g_p = stack_last([zero, zero, zero, dz * st * inv_arm, -dz * ct * inv_arm, zero])
        h_tt = stack_last([ct, st, zero, -z * st * inv_arm, z * ct * inv_arm, zero])
        h_tp = stack_last([zero, zero, zero, dz * ct * inv_arm, dz * st * inv_arm, zero])
        h_pp = stack_last([zero, zero, zero, d2z * st * inv_arm, -d2z * ct * inv_arm, zero])
        G = np.stack([g_t, g_p], axis=-1)
        H = np.stack([np.stack([h_tt, h_tp], axis=-1), np.stack([h_tp, h_pp], axis=-1)], axis=-1)
        pick = lambda a, b, extra: np.where(side.reshape(side.shape + (1,) * extra), a, b)
        return WrenchModel(pick(w, model.w, 1), pick(G, model.G, 2), pick(H, model.H, 3))

    def _nearest_on_solid(self, points, radius, half_height):
        """The nearest point of the cylinder of ``radius`` and ``half_height`` (same axis and centre)
        to each point: the point itself when inside."""
        offsets = np.asarray(points, dtype=float) - self.centroid
        radial = np.hypot(offsets[..., 0], offsets[..., 1])
        scale = np.minimum(radial, radius) / np.where(radial > 0.0, radial, 1.0)
        return self.centroid + np.stack([offsets[..., 0] * scale, offsets[..., 1] * scale,
                                         np.clip(offsets[..., 2], -half_height, half_height)], axis=-1)

    def nearest_surface_point(self, points):
        """The nearest of three surface candidates: on the side (height clamped to the caps) and on
        each cap (radius clamped to the rim); along +x from points on the axis."""
        points = np.asarray(points, dtype=float)
        offsets = points - self.centroid
        radial = np.hypot(offsets[..., 0], offsets[..., 1])
        safe = np.where(radial > 0.0, radial, 1.0)
        cos_t = np.where(radial > 0.0, offsets[..., 0] / safe, 1.0)
        sin_t = np.where(radial > 0.0, offsets[..., 1] / safe, 0.0)
        half = 0.5 * self.height
        rim = np.minimum(radial, self.radius)
        candidates = np.stack([
            np.stack([self.radius * cos_t, self.radius * sin_t, np.clip(offsets[..., 2], -half, half)], -1),
            np.stack([rim * cos_t, rim * sin_t, np.full(radial.shape, -half)], -1),
            np.stack([rim * cos_t, rim * sin_t, np.full(radial.shape, half)], -1),
        ], axis=-2)
        distance = np.linalg.norm(offsets[..., None, :] - candidates, axis=-1)
        nearest = np.take_along_axis(candidates, np.argmin(distance, axis=-1)[..., None, None], axis=-2)[..., 0, :]
        return self.centroid + nearest, self.direction_coordinates(nearest)

    def rounded_normals(self, coordinates, width: float) -> np.ndarray:
        """The inward normals of the cylinder with its rims rounded by ``width``: at the contact
        point ``p``, ``(q - p) / |q - p|`` with ``q`` the nearest point of the cylinder shrunk by
        ``width`` (radius and half height); it turns smoothly across the rims and is the facet
        normal farther than ``width`` from them."""
        width = positive_size("rounding width", width)
        if width >= min(self.radius, 0.5 * self.height):
            raise ValueError(f"rounding width must be below {min(self.radius, 0.5 * self.height):g} m "
                             f"(the cylinder's radius and half height), got {width:g}")
        points = self.contact_point(np.asarray(coordinates, dtype=float))
        inward = self._nearest_on_solid(points, self.radius - width, 0.5 * self.height - width) - points
        return inward / np.linalg.norm(inward, axis=-1, keepdims=True)

    #: Vertices of the regular polygon inscribed in a cap's rim (:meth:`face_placement`).
    CAP_POLYGON_VERTICES = 24

    def face_placement(self, face: int, direction=None) -> FacePlacement:
        """A cap (1, 2): its plane and the regular polygon of :data:`CAP_POLYGON_VERTICES` vertices
        inscribed in its rim. The side (0): the tangent plane along the line of the side whose
        outward normal is nearest ``direction`` (3,) (its horizontal part), with the segment
        ``r_theta = 0``, ``r_phi`` in ``[-height/2, height/2]`` (on that line the tangent-plane
        model, Eq 25, is the exact wrench)."""
        half = 0.5 * self.height
        if face == 0:
            if direction is None:
                raise ValueError("a placement on the side of the cylinder needs the direction of its normal")
            theta0 = float(np.arctan2(direction[1], direction[0]))
            return FacePlacement(0, theta0, 0.0, self.radius, np.array([[0.0, -half], [0.0, half]]))
        _, normal_theta_hat, normal_phi_hat = facet_frame(0.0, (-0.5 if face == 1 else 0.5) * math.pi)
        angles = TWO_PI * np.arange(self.CAP_POLYGON_VERTICES) / self.CAP_POLYGON_VERTICES
        rim = self.radius * np.stack([np.cos(angles), np.sin(angles), np.zeros_like(angles)], axis=1)
        extent = np.stack([rim @ np.asarray(normal_theta_hat, dtype=float),
                           rim @ np.asarray(normal_phi_hat, dtype=float)], axis=1)
        return FacePlacement(int(face), 0.0, (-0.5 if face == 1 else 0.5) * math.pi, half, extent)

    def adjacent_faces(self, face: int) -> tuple:
        """The side borders both caps; the caps do not touch."""
        return (1, 2) if face == 0 else (0,)

    def plant_geometry(self, height: float | None = None) -> PlantGeometry:
        _no_height(self, height)
        return cylinder_geometry(self.radius, self.height, self.centroid)

    def to_dict(self) -> dict:
        return {"name": self.name, "display_name": self.display_name, "kind": "cylinder",
                "radius": self.radius, "height": self.height, "centroid": self.centroid.tolist(),
                "moment_arm": self.moment_arm, "rotation_order": 0, "has_reflection": True,
                "faces": self.num_faces}

    def __repr__(self):
        return f"Cylinder(name={self.name!r}, radius={self.radius}, height={self.height})"


# ----------------------------------------------------------------------------
# Convex polyhedra.


class ConvexPolyhedron(SpatialObject):
    """A convex polyhedron given by its vertices (the convex hull, qhull via scipy).

    Args:
        vertices: (k, 3) array-like of vertex coordinates in the object
            frame, metres; k >= 4, full-dimensional, no repeated points, and
            every point a vertex of the convex hull (no point inside the hull
            or on a face or an edge); or a
            :class:`~drake_grasp.geometry.polytope.ValidatedPolytope` already checked.
        name: identifier (results, command line).
        display_name: human-readable name.

    Facets are the hull's planes (coplanar triangles merged), numbered by
    increasing elevation ``phi0`` of their normal, then increasing azimuth
    ``theta0`` in [0, 2 pi) (subclasses may renumber them).

    Raises:
        ValueError: naming the first problem found with the vertices.
    """

    def __init__(self, vertices, name: str = "polyhedron", display_name: str | None = None):
        polytope = vertices if isinstance(vertices, ValidatedPolytope) else validated_polytope(vertices)
        points, hull, normals, offsets, facet_vertices = polytope
        self.name = name
        self.display_name = display_name_of(name, display_name)
        self.vertices = points
        self.volume, self.centroid = volume_and_centroid(points, hull)
        r0 = offsets - normals @ self.centroid
        theta0, phi0 = direction_angles(normals[:, 0], normals[:, 1], normals[:, 2])
        theta0 = np.where(np.abs(np.abs(phi0) - 0.5 * math.pi) < 1e-12, 0.0, theta0)
        azimuth = np.round(np.mod(theta0, TWO_PI), 9)
        azimuth[azimuth >= round(TWO_PI, 9)] = 0.0  # a hair below 2 pi is 0
        order = np.lexsort((azimuth, np.round(phi0, 9)))
        self._set_facets(normals[order], r0[order], theta0[order], phi0[order],
                         [facet_vertices[i] for i in order])

    def _set_facets(self, normals, r0, theta0, phi0, facet_vertices):
        self.face_normals = np.asarray(normals, dtype=float)
        #: Distance of each facet from the volume centroid (the perpendicular's r0).
        self.face_distances = np.asarray(r0, dtype=float)
        #: Direction angles of the outward normals (the perpendicular's theta0, phi0).
        self.face_normal_angles = np.stack([theta0, phi0], axis=-1)
        #: Vertex indices of each facet, counter-clockwise seen from outside.
        self.face_vertices = [tuple(int(v) for v in f) for f in facet_vertices]
        self.num_faces = len(self.face_normals)
        self._scores = self.face_normals / self.face_distances[:, None]
        self._adjacency = polytope_adjacency(self.face_vertices)
        self.moment_arm = largest_moment_arm(self.vertices, self.centroid, self.face_normals, self.face_vertices)
        self.symmetry = polyhedron_symmetry(self.vertices - self.centroid, self.face_normals)
        self._eroded = {}  # width -> the polytope shrunk by it (rounded normals)

    def face_index(self, psi_values) -> np.ndarray:
        psi_values = np.asarray(psi_values, dtype=float)
        u = np.stack(contact_direction(psi_values[..., 0], psi_values[..., 1]), axis=-1)
        return np.argmax(u @ self._scores.T, axis=-1)

    def face_perpendiculars(self, faces, psi_values=None):
        faces = np.asarray(faces, dtype=int)
        angles = self.face_normal_angles[faces]
        return angles[..., 0], angles[..., 1], self.face_distances[faces]

    #: On its facet a contact's wrench is the facet model (Eq 25) exactly.
    facet_model_is_exact = True

    def exact_wrench(self, psi, reference=None) -> WrenchModel:
        """The facet model (Eq 25) of each contact's facet: the exact wrench (Eq 6) of a polyhedron."""
        return facet_model_wrench(self, psi, reference)

    def facet_normals(self) -> np.ndarray:
        """The facets' outward unit normals :attr:`face_normals`, (num_faces, 3)."""
        return self.face_normals.copy()

    def vertex_coordinates(self) -> np.ndarray:
        """``(theta, phi)`` of the rays from the volume centroid through the vertices, (k, 2)."""
        return self.direction_coordinates(self.vertices - self.centroid)

    def face_outline(self, face: int) -> np.ndarray:
        """The vertex loop of facet ``face`` (:attr:`face_vertices`), (k, 3)."""
        return self.vertices[list(self.face_vertices[checked_face(self, face)])]

    def _polytope(self):
        """``(vertices, outward normals, plane offsets, facet vertex loops, adjacency)`` in the object frame."""
        offsets = self.face_distances + self.face_normals @ self.centroid
        return self.vertices, self.face_normals, offsets, self.face_vertices, self._adjacency

    def nearest_surface_point(self, points):
        """The nearest surface points to ``points`` (..., 3) and the ``(theta, phi)`` of the rays from
        the volume centroid through them: each point is projected on every facet plane (kept
        where the projection lies on the facet) and on every edge (clamped to the segment),
        and the nearest candidate is kept."""
        closest = nearest_on_polytope(points, *self._polytope())
        return closest, self.direction_coordinates(closest - self.centroid)

    def rounded_normals(self, coordinates, width: float) -> np.ndarray:
        """The inward normals of the polyhedron with its edges and vertices rounded by ``width``.

        The rounded solid is the polyhedron shrunk by ``width`` (every facet
        moved inwards by it) and grown back by a ball of radius ``width``: at
        the contact point ``p`` its inward normal is ``(q - p) / |q - p|``, ``q``
        the nearest point of the shrunk polyhedron. It is continuous in ``p``
        (``|q - p| >= width`` on the surface, and the nearest point of a convex
        set moves no faster than ``p``) and it is the facet normal wherever
        ``p - width n`` lies in the shrunk polyhedron, i.e. wherever the
        distance from ``p`` to every other facet plane ``k`` is at least
        ``width (1 - n . n_k)``.

        Args:
            coordinates: (..., 2) float contact coordinates.
            width: m, below the distance of every facet from the centroid.

        Returns:
            (..., 3) unit inward normals.
        """
        width = positive_size("rounding width", width)
        points = self.contact_point(np.asarray(coordinates, dtype=float))
        inward = nearest_on_polytope(points, *self._shrunk(width)) - points
        return inward / np.linalg.norm(inward, axis=-1, keepdims=True)

    def _shrunk(self, width: float):
        """The polytope of :meth:`_polytope` with every facet moved inwards by ``width`` (cached)."""
        if width not in self._eroded:
            from scipy.spatial import ConvexHull, HalfspaceIntersection, QhullError

            if width >= float(self.face_distances.min()):
                raise ValueError(f"rounding width must be below {self.face_distances.min():g} m "
                                 f"(the nearest facet's distance from the centroid), got {width:g}")
            halfspaces = np.column_stack([self.face_normals, width - self.face_distances])
            try:
                corners = HalfspaceIntersection(halfspaces, np.zeros(3)).intersections
                scale = float(np.max(np.linalg.norm(corners, axis=1)))
                # Several planes may meet at a corner: one point each.
                corners = corners[distinct_points(corners, 1e-9 * scale)] + self.centroid
                hull = ConvexHull(corners)
            except QhullError:
                raise ValueError(f"rounding width {width:g} m leaves no solid to round") from None
            normals, offsets, loops = merged_facets(corners, hull)
            self._eroded[width] = (corners, normals, offsets, loops, polytope_adjacency(loops))
        return self._eroded[width]


    def plant_geometry(self, height: float | None = None) -> PlantGeometry:
        """The convex mesh of the facets."""
        _no_height(self, height)
        return convex_mesh_geometry(self.vertices, self.face_vertices)

    def to_dict(self) -> dict:
        return {"name": self.name, "display_name": self.display_name, "kind": "polyhedron",
                "vertices": self.vertices.tolist(), "centroid": self.centroid.tolist(),
                "moment_arm": self.moment_arm, "rotation_order": self.symmetry.rotation_order,
                "has_reflection": self.symmetry.has_reflection, "faces": self.num_faces}

    def __repr__(self):
        return f"ConvexPolyhedron(name={self.name!r}, faces={self.num_faces})"


class Prism(ConvexPolyhedron):
    """A convex polygon (:class:`~drake_grasp.geometry.polygons.ConvexPolygon`) extruded along z.

    The prism spans ``z`` in [-height/2, height/2], so its volume centroid is
    the polygon's area centroid and the contact coordinate ``(theta, 0)`` is
    the planar ``theta``. Side facet ``j`` is the polygon's face ``j``; facet
    ``m`` is the bottom and ``m + 1`` the top.
    """

    def __init__(self, polygon: ConvexPolygon, height: float = PRISM_HEIGHT, name: str | None = None,
                 display_name: str | None = None):
        height = positive_size("prism height", height)
        self.base = polygon
        self.height = height
        m = len(polygon.vertices)
        vertices = np.vstack([np.column_stack([polygon.vertices, np.full(m, -0.5 * height)]),
                              np.column_stack([polygon.vertices, np.full(m, 0.5 * height)])])
        super().__init__(vertices, name=name or f"prism_{polygon.name}",
                         display_name=display_name or f"{polygon.display_name} prism")
        side = np.abs(self.face_normal_angles[:, 1]) < 1e-9
        order = []
        for j in range(m):
            gaps = np.abs(wrapped_angle(self.face_normal_angles[:, 0] - polygon.face_normal_angles[j]))
            order.append(int(np.argmin(np.where(side, gaps, np.inf))))
        order += [int(np.argmin(self.face_normal_angles[:, 1])), int(np.argmax(self.face_normal_angles[:, 1]))]
        if sorted(order) != list(range(self.num_faces)):  # pragma: no cover - defensive
            raise ValueError("prism facets do not match the polygon's faces")
        # Side facets take the polygon's exact perpendiculars (same floats as the plane).
        angles = self.face_normal_angles[order].copy()
        angles[:m, 0] = polygon.face_normal_angles
        angles[:m, 1] = 0.0
        normals = self.face_normals[order].copy()
        normals[:m] = np.column_stack([np.cos(polygon.face_normal_angles),
                                       np.sin(polygon.face_normal_angles), np.zeros(m)])
        r0 = self.face_distances[order].copy()
        r0[:m] = polygon.face_distances
        self._set_facets(normals, r0, angles[:, 0], angles[:, 1], [self.face_vertices[i] for i in order])

    def plant_geometry(self, height: float | None = None) -> PlantGeometry:
        """The base polygon extruded along z by the prism's height."""
        _no_height(self, height)
        return extruded_polygon_geometry(self.base.vertices, self.height)

    def to_dict(self) -> dict:
        return super().to_dict() | {"kind": "prism", "height": self.height, "base": self.base.name}


# ----------------------------------------------------------------------------
# Helpers.


def extruded(planar_object, height: float = PRISM_HEIGHT) -> SpatialObject:
    """The solid a planar object makes extruded along z over ``[-height/2, height/2]``, named
    ``prism_<name>``: the :class:`Prism` of a polygon, the :class:`Cylinder` of a circle."""
    if isinstance(planar_object, ConvexPolygon):
        return Prism(planar_object, height)
    if isinstance(planar_object, Circle):
        return Cylinder(planar_object.radius, height, name=f"prism_{planar_object.name}",
                        display_name=f"{planar_object.display_name} prism (cylinder)",
                        center=(*planar_object.centroid, 0.0))
    raise ValueError(f"no solid is known for {planar_object.name} extruded (a polygon or a circle)")


def _no_height(solid, height):
    if height is not None:
        raise ValueError(f"{solid.name} is a solid: its plant body takes no extrusion height")


def parse_vertices_3d(text: str) -> np.ndarray:
    """Parse ``"x,y,z x,y,z ..."`` into a (k, 3) array.

    Raises:
        ValueError: when a triple is not three numbers.
    """
    return parse_points(text, 3)
