"""The object interface: what every convex object offers (docs/design.md, "The object interface").

:class:`ConvexObject` is the abstract base of the planar objects
(:class:`~drake_grasp.geometry.polygons.PlanarObject`: polygon, circle) and of the solids
(:class:`~drake_grasp.geometry.solids.SpatialObject`: polyhedron, prism, cylinder,
sphere). The estimator, the measures, the experiments and the hand use an
object only through it, so a new object type is one class that implements
the abstract methods below.

Two shapes of contact coordinates are used (docs/design.md):

* a *configuration* ``psi``, shape ``(..., n, d)``: ``n`` contacts with
  ``d = coordinate_dim`` coordinates each (``theta``; or ``(theta, phi)``),
  what the behaviours, the wrench models and the estimator take;
* the *coordinates* of contacts, the per-contact form the geometry takes:
  ``theta`` of shape ``(...)`` in the plane, ``(theta, phi)`` of shape
  ``(..., 2)`` in space (:meth:`ConvexObject.coordinates` and
  :meth:`ConvexObject.configuration` convert).

Also here: the :class:`Symmetry` record, the shared constructor of the round
objects (:class:`RoundObject`: circle and sphere) and the geometry the plant
needs (:class:`PlantGeometry`: shape, volume, centroid, unit-density inertia).
"""

from __future__ import annotations

import abc
import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from drake_grasp.base.wrench import WrenchModel, facet_surface_coordinate, facet_surface_coordinates, first_harmonic_wrench


@dataclass(frozen=True)
class Symmetry:
    """The symmetries of an object that map it onto itself.

    Attributes:
        rotation_order: number of rotations about the centroid (identity
            included) that map the object onto itself; 0 for a circle
            (continuous symmetry).
        has_reflection: whether some reflection maps the object onto itself.
        face_permutations: for each symmetry (rotations first, identity
            first, then reflections), the tuple ``p`` with ``p[j]`` the face
            that face ``j`` is mapped to.
    """

    rotation_order: int
    has_reflection: bool
    face_permutations: tuple


def positive_size(what: str, value) -> float:
    """``value`` as a float, if it is a positive number (``ValueError`` naming ``what`` otherwise)."""
    value = float(value)
    if not math.isfinite(value) or value <= 0.0:
        raise ValueError(f"{what} must be a positive number, got {value}")
    return value


def finite_center(kind: str, center, dim: int) -> np.ndarray:
    """``center`` as a (dim,) float array, if it is finite (``ValueError`` naming ``kind`` otherwise)."""
    center = np.asarray(center, dtype=float).reshape(dim)
    if not np.all(np.isfinite(center)):
        raise ValueError(f"{kind} center must be finite")
    return center


def display_name_of(name: str, display_name: str | None) -> str:
    """``display_name``, or ``name`` with ``_`` as spaces, title-cased."""
    return display_name or name.replace("_", " ").title()


class FacePlacement(NamedTuple):
    """A facet a contact can be placed on (§3.1.3, Fig 5): its perpendicular and its extent.

    Attributes:
        face: the face.
        theta0, phi0: direction angles of the facet's outward normal, rad (``phi0 = 0``
            in the plane).
        r0: its distance from the centroid, m.
        extent: (k, d) the surface coordinates ``(r_theta[, r_phi])`` (Eq 25) of the
            vertices of the convex set of the facet's plane that lies on the face: a
            segment in the plane, a polygon on a polyhedron, a segment along the
            side of a cylinder, one point on a round face.
    """

    face: int
    theta0: float
    phi0: float
    r0: float
    extent: np.ndarray


def curved_face_coordinates(obj, coordinates) -> np.ndarray:
    """The float ``coordinates`` that locate the tangent facets of a curved object, if given
    (``ValueError`` naming ``obj`` otherwise)."""
    if coordinates is None:
        raise ValueError(f"{obj.name} is curved: its facet perpendicular follows the contact, "
                         "give the contact coordinates")
    return np.asarray(coordinates, dtype=float)


def checked_face(obj, face) -> int:
    """``face`` as an int, if it is one of the faces of ``obj`` (``ValueError`` naming it otherwise)."""
    number = int(face)
    if number != face or not 0 <= number < obj.num_faces:
        raise ValueError(f"face must be one of 0..{obj.num_faces - 1} of {obj.name}, got {face!r}")
    return number


# ----------------------------------------------------------------------------
# The geometry the plant needs.


@dataclass(frozen=True)
class PlantGeometry:
    """An object's shape as a ``MultibodyPlant`` body needs it (SDF geometry and inertia).

    Attributes:
        kind: ``"extruded_polygon"`` (a convex polygon extruded along z, as a
            convex mesh), ``"convex_mesh"`` (a convex polyhedron),
            ``"cylinder"`` (axis z) or ``"sphere"``.
        volume: m^3.
        centroid: (3,) the volume centroid in the object frame, m.
        unit_inertia: (3, 3) rotational inertia about the centroid at unit
            density (kg m^2 per kg/m^3): multiply by the density.
        vertices: (k, 3) mesh vertices (meshes), object frame, m; for an
            extruded polygon the ``m`` polygon vertices at ``z = -height/2``
            then the same at ``+height/2``.
        faces: mesh faces as tuples of vertex indices, counter-clockwise seen
            from outside (meshes); for an extruded polygon the top, the bottom,
            then side ``j`` from vertex ``j`` to ``j + 1``.
        radius: m (cylinder, sphere).
        height: m (cylinder, extruded polygon).
        visual_vertices: (k, 3) vertices of a separate visual mesh, object frame, m (a
            solid from a mesh file: the mesh, whose hull is the collision geometry);
            None: the visual geometry is the collision geometry.
        visual_faces: (m, 3) its triangles (vertex indices, as in the file).
        mesh_file: the mesh file the visual mesh was read from (absolute path), and
        scale: the factor from its coordinates to ``visual_vertices``.
        density: kg/m^3 of the body, when the object has its own (a mesh's ``--density``);
            None: the plant's default.
    """

    kind: str
    volume: float
    centroid: np.ndarray
    unit_inertia: np.ndarray
    vertices: np.ndarray | None = None
    faces: tuple | None = None
    radius: float | None = None
    height: float | None = None
    visual_vertices: np.ndarray | None = None
    visual_faces: np.ndarray | None = None
    mesh_file: str | None = None
    scale: float | None = None
    density: float | None = None


def extruded_polygon_geometry(vertices, height: float) -> PlantGeometry:
    """A counter-clockwise convex polygon (m, 2) extruded along z over ``[-height/2, height/2]``.

    Area, centroid and second moments of the polygon by Green's theorem
    (``A = (1/2) sum c_i``, ``int x^2 dA = (1/12) sum (x_i^2 + x_i x_i+1 + x_i+1^2) c_i``, ...,
    ``c_i = x_i y_i+1 - x_i+1 y_i``), moved to the centroid, plus the
    extrusion's ``V h^2 / 12`` about the horizontal axes.
    """
    vertices = np.asarray(vertices, dtype=float)
    height = positive_size("extrusion height", height)
    x, y = vertices[:, 0], vertices[:, 1]
    xn, yn = np.roll(x, -1), np.roll(y, -1)
    cross = x * yn - xn * y
    area = cross.sum() / 2
    cx, cy = ((x + xn) * cross).sum() / (6 * area), ((y + yn) * cross).sum() / (6 * area)
    sxx = ((x**2 + x * xn + xn**2) * cross).sum() / 12 - area * cx**2  # int (x - cx)^2 dA
    syy = ((y**2 + y * yn + yn**2) * cross).sum() / 12 - area * cy**2
    sxy = ((x * yn + 2 * x * y + 2 * xn * yn + xn * y) * cross).sum() / 24 - area * cx * cy
    volume = area * height
    axial = volume * height**2 / 12
    inertia = np.array([[height * syy + axial, -height * sxy, 0.0],
                        [-height * sxy, height * sxx + axial, 0.0],
                        [0.0, 0.0, height * (sxx + syy)]])
    m = len(vertices)
    mesh = np.vstack([np.column_stack([vertices, np.full(m, -height / 2)]),
                      np.column_stack([vertices, np.full(m, height / 2)])])
    faces = (tuple(m + i for i in range(m)), tuple(reversed(range(m)))) + tuple(
        (i, (i + 1) % m, m + (i + 1) % m, m + i) for i in range(m))
    return PlantGeometry("extruded_polygon", float(volume), np.array([cx, cy, 0.0]), inertia,
                         vertices=mesh, faces=faces, height=height)


def convex_mesh_geometry(vertices, faces) -> PlantGeometry:
    """A closed convex polyhedron: volume, centroid and inertia from the tetrahedra that join
    an interior point to the triangles of each face (fan triangulation)."""
    vertices = np.asarray(vertices, dtype=float)
    apex = vertices.mean(axis=0)
    triangles = np.array([(face[0], face[k], face[k + 1]) for face in faces for k in range(1, len(face) - 1)])
    a, b, c = (vertices[triangles[:, i]] - apex for i in range(3))
    volumes = np.einsum("ij,ij->i", a, np.cross(b, c)) / 6.0  # > 0: faces wound outwards
    volume = volumes.sum()
    centroid_offset = (volumes[:, None] * (a + b + c)).sum(axis=0) / (4.0 * volume)
    # Second moment int r r^T dV of each tetrahedron with a vertex at the apex:
    # (V / 20) (sum_i p_i p_i^T + (sum_i p_i)(sum_i p_i)^T) over its other three vertices.
    total = a + b + c
    second = sum(np.einsum("t,ti,tj->ij", volumes, p, p) for p in (a, b, c, total)) / 20.0
    second -= volume * np.outer(centroid_offset, centroid_offset)
    inertia = np.trace(second) * np.eye(3) - second
    return PlantGeometry("convex_mesh", float(volume), apex + centroid_offset, inertia,
                         vertices=vertices, faces=tuple(tuple(int(v) for v in face) for face in faces))


def cylinder_geometry(radius: float, height: float, center) -> PlantGeometry:
    """A solid circular cylinder of axis z centred at ``center`` (3,)."""
    volume = math.pi * radius**2 * height
    across = volume * (3.0 * radius**2 + height**2) / 12.0
    inertia = np.diag([across, across, volume * radius**2 / 2.0])
    return PlantGeometry("cylinder", volume, np.asarray(center, dtype=float), inertia,
                         radius=float(radius), height=float(height))


def sphere_geometry(radius: float, center) -> PlantGeometry:
    """A solid sphere centred at ``center`` (3,)."""
    volume = 4.0 / 3.0 * math.pi * radius**3
    return PlantGeometry("sphere", volume, np.asarray(center, dtype=float),
                         np.eye(3) * (0.4 * volume * radius**2), radius=float(radius))


# ----------------------------------------------------------------------------
# The interface.


class ConvexObject(abc.ABC):
    """A convex object the contacts lie on: its geometry, its facets and its wrench model.

    Attributes every object sets:
        name: identifier (results, command line); display_name: for tables and figures.
        centroid: (coordinate_dim + 1,) the area (plane) or volume (space)
            centroid: the origin of the contact coordinates and of the moments.
        moment_arm: the normalization ``L = max |r x n|`` over the surface,
            so every wrench element lies in [-1, 1] (docs/design.md, §3.1.1).
        symmetry: the :class:`Symmetry` that maps the object onto itself.
        num_faces: number of facets (a curved surface counts as one facet
            whose perpendicular follows the contact).
    """

    name: str
    display_name: str
    centroid: np.ndarray
    moment_arm: float
    symmetry: Symmetry
    num_faces: int

    # -- dimensions -----------------------------------------------------------

    @property
    @abc.abstractmethod
    def coordinate_dim(self) -> int:
        """Contact coordinates per contact: 1 (``theta``) or 2 (``theta, phi``)."""

    @property
    @abc.abstractmethod
    def wrench_dim(self) -> int:
        """Elements of a contact wrench: 3 (``f_x, f_y, m_z``) or 6 (``f, m``)."""

    @property
    @abc.abstractmethod
    def coordinate_names(self) -> tuple:
        """The names of a contact's coordinates, as configurations are printed and parsed:
        ``("theta",)`` in the plane, ``("theta", "phi")`` in space (the paper's contact angles,
        §3.1)."""

    @property
    @abc.abstractmethod
    def plane_normal(self) -> np.ndarray | None:
        """The unit normal (3,) of the plane a planar object and its contacts lie in (its
        outline's plane, the mid-plane of its extrusion: the z axis of its frame); None for a
        solid, whose contacts span space. The hand stands a planar object on its extrusion's
        cap, its plane horizontal, and holds it against forces in that plane and torques about
        this normal."""

    @property
    def is_planar(self) -> bool:
        """Whether the contacts have one coordinate (``coordinate_dim == 1``), for reports."""
        return self.coordinate_dim == 1

    @abc.abstractmethod
    def coordinates(self, psi):
        """The per-contact coordinates of a configuration ``psi`` (..., n, d)."""

    @abc.abstractmethod
    def configuration(self, coordinates):
        """The configuration (..., n, d) of per-contact ``coordinates`` (inverse of :meth:`coordinates`)."""

    @abc.abstractmethod
    def direction_coordinates(self, offsets) -> np.ndarray:
        """The contact coordinates of the rays from the centroid along ``offsets`` (..., d + 1), float."""

    @abc.abstractmethod
    def random_coordinates(self, rng, shape) -> np.ndarray:
        """Uniformly random contact coordinates, a configuration of shape ``shape + (d,)``:
        ``theta`` uniform in [0, 2 pi) (and, in space, directions uniform on the sphere)."""

    @abc.abstractmethod
    def direction_distance(self, a, b) -> float:
        """The angle between the contact directions of the float coordinates ``a`` and ``b``
        (d,), rad: the wrapped ``|theta_a - theta_b|`` in the plane, the arc between the
        directions ``u`` in space (the first-harmonic force is ``-u``, Eq 16)."""

    @abc.abstractmethod
    def reported_coordinates(self, psi) -> np.ndarray:
        """The per-contact coordinates a result reports for a float configuration ``psi``
        (n, d): the angles reduced to [0, 2 pi) in the plane, ``(n,)``; the configuration as it
        is in space, ``(n, 2)``."""

    @abc.abstractmethod
    def in_space(self, vectors, height: float = 0.0) -> np.ndarray:
        """Object-frame points or vectors ``(..., d + 1)`` as 3-D ``(..., 3)``: a planar
        object's plane is the plane ``z = height`` of its extrusion (points at the contact
        height, vectors with ``height = 0``); a solid's are already 3-D."""

    # -- facets (the discrete choice, made on float values) -------------------

    @abc.abstractmethod
    def face_index(self, coordinates) -> np.ndarray:
        """The facet of each float contact coordinate (shape: that of the contacts)."""

    def contact_faces(self, psi) -> np.ndarray:
        """The face of every contact of the float configuration ``psi`` (..., n, d): (..., n) ints."""
        return self.face_index(self.coordinates(np.asarray(psi)))

    @abc.abstractmethod
    def facets(self, coordinates, reference=None):
        """The facet description used by moment closure (Eq 25, Fig 5): each contact's facet
        and its perpendicular, chosen on the float values of ``coordinates`` (or on the
        float ``reference``; needed for symbolic coordinates with free variables)."""

    @abc.abstractmethod
    def face_perpendiculars(self, faces, coordinates=None):
        """The perpendicular of each face in ``faces`` (§3.1.3, Fig 5): the angles of its outward
        normal and its distance ``r0`` from the centroid, ``(theta0, r0)`` in the plane and
        ``(theta0, phi0, r0)`` in space, float arrays of the shape of ``faces`` (ints).

        A curved face's perpendicular is that of its tangent line (plane) at the contact, so
        ``coordinates`` (float contact coordinates, one per face) are then needed; a flat face's
        is fixed and ``coordinates`` is ignored.
        """

    @abc.abstractmethod
    def facet_normals(self) -> np.ndarray | None:
        """The outward unit normal of every facet, (num_faces, d + 1) floats, when every facet is
        flat: the force of a contact (the inward normal) is then one of these ``num_faces``
        vectors wherever the contact lies on its facet. None when a facet is curved (its normal
        follows the contact: the circle, the sphere, the side of a cylinder)."""

    @property
    @abc.abstractmethod
    def facet_model_is_exact(self) -> bool:
        """Whether the facet model (Eq 25) is the exact wrench (Eq 6) of a contact on its face."""

    # -- vertices and faces (float) -------------------------------------------

    @abc.abstractmethod
    def vertex_coordinates(self) -> np.ndarray:
        """The contact coordinates of the object's vertices, (k, d) floats, each vertex once (a
        configuration of k contacts): the ray from the centroid at each passes through its vertex,
        and :meth:`face_index` assigns it to a face whose :meth:`face_outline` holds the vertex.
        (0, d) for an object without vertices (the circle, the sphere, the cylinder). A contact
        on a vertex is degenerate (the normal jumps there): initial contacts keep away from them."""

    @abc.abstractmethod
    def face_outline(self, face: int) -> np.ndarray:
        """The vertices of face ``face`` in order round it, (k, d + 1) points in the object frame:
        in the plane the face's start and end vertex (counter-clockwise, k = 2), in space its
        vertex loop, counter-clockwise seen from outside (k >= 3). (0, d + 1) for a face without
        vertices (a curved face; the round caps of a cylinder). The outlines of all faces are
        the object's edges (what a figure draws).

        Raises:
            ValueError: ``face`` is not one of ``range(num_faces)``.
        """

    # -- contact geometry -----------------------------------------------------

    @abc.abstractmethod
    def contact_point(self, coordinates, reference=None):
        """The contact point in the object frame where the ray from the centroid meets the surface
        (scalar-generic; shape: the contacts' plus ``(d + 1,)``)."""

    @abc.abstractmethod
    def inward_normal(self, coordinates, reference=None):
        """The unit inward normal at the contact (scalar-generic; as :meth:`contact_point`)."""

    @abc.abstractmethod
    def nearest_surface_point(self, points):
        """The nearest surface points to ``points`` (..., d + 1) (float, object frame) and their
        contact coordinates: ``(closest (..., d + 1), coordinates)``."""

    @abc.abstractmethod
    def rounded_normals(self, coordinates, width: float) -> np.ndarray:
        """Unit inward normals that turn smoothly across vertices and edges within ``width`` (m)
        and equal :meth:`inward_normal` farther from them (float; shape as :meth:`inward_normal`)."""

    # -- wrenches -------------------------------------------------------------

    @abc.abstractmethod
    def exact_wrench(self, psi, reference=None) -> WrenchModel:
        """The exact wrench model (Eq 6) of contacts at ``psi`` (..., n, d) with its derivatives."""

    # -- placements (the regrasp supervisor, :mod:`drake_grasp.model.regrasp`) -------

    def face_placement(self, face: int, direction=None) -> FacePlacement:
        """The :class:`FacePlacement` of ``face``: its plane and the part of it on the face.

        A flat face with vertices (:meth:`face_outline`): its perpendicular
        (:meth:`face_perpendiculars`) and the surface coordinates (Fig 5) of its vertices,
        those of the rays from the centroid through them
        (:func:`~drake_grasp.base.wrench.facet_surface_coordinate` in the plane,
        :func:`~drake_grasp.base.wrench.facet_surface_coordinates` in space); ``direction`` is
        ignored. A curved face offers the tangent plane whose outward normal is nearest the
        unit ``direction`` (d + 1,) (the objects with curved faces override this).

        Raises:
            ValueError: for a face without vertices (a curved face) and no override.
        """
        outline = self.face_outline(face)
        if len(outline) == 0:
            raise ValueError(f"face {face} of {self.name} has no vertices: a placement on it needs "
                             "the direction of its normal")
        rays = self.direction_coordinates(outline - self.centroid)
        if self.coordinate_dim == 1:
            theta0, r0 = (float(value[0]) for value in self.face_perpendiculars(np.array([face])))
            extent = np.asarray(facet_surface_coordinate(rays, theta0, r0)[0], dtype=float)[:, None]
            return FacePlacement(int(face), theta0, 0.0, r0, extent)
        theta0, phi0, r0 = (float(value[0]) for value in self.face_perpendiculars(np.array([face])))
        size = np.ones(len(rays))
        extent = facet_surface_coordinates(rays, theta0 * size, phi0 * size, r0 * size)[0]
        return FacePlacement(int(face), theta0, phi0, r0, np.asarray(extent, dtype=float))

    @abc.abstractmethod
    def placement_wrench(self, placements):
        """The facet model (Eq 25) of one contact on each of ``placements``
        (:class:`FacePlacement` s) at the foot of its facet's perpendicular (``r = 0``):
        ``(c, J)``, the constant wrench (k, m) and its Jacobian (k, m, d) in the surface
        coordinates ``(r_theta[, r_phi])`` (:func:`~drake_grasp.base.wrench.facet_wrench`; in the
        plane ``phi0 = 0`` and the wrench is ``(f_x, f_y, m_z)``)."""

    @abc.abstractmethod
    def facet_point_coordinates(self, placement: FacePlacement, r) -> np.ndarray:
        """The contact coordinates (d,) of the point with surface coordinates ``r`` (d,) on the
        plane of ``placement``: ``theta0 + atan2(r_theta, r0)`` in the plane (Eq 27), the
        direction of ``r0 n + r_theta theta_hat + r_phi phi_hat`` (the facet frame of Eq 25) in
        space."""

    @abc.abstractmethod
    def ray_surface_coordinates(self, coordinates, placement: FacePlacement) -> np.ndarray:
        """The surface coordinates (d,) (Fig 5) on the plane of ``placement`` of the point the
        ray from the centroid along the float ``coordinates`` (d,) meets it; a ray that misses
        the plane gives a point far out along it, on the ray's side."""

    def adjacent_faces(self, face: int) -> tuple:
        """The faces that share an edge (in the plane: a vertex) with ``face``, by their
        :meth:`face_outline` s: a contact slides over to them without leaving the surface."""
        own = self.face_outline(face)
        scale = 1e-9 * max(1.0, float(np.abs(own).max(initial=0.0)))
        shared = lambda other: sum(bool(np.any(np.all(np.abs(other - vertex) <= scale, axis=1))) for vertex in own)
        return tuple(j for j in range(self.num_faces)
                     if j != face and shared(self.face_outline(j)) >= self.coordinate_dim)

    # -- the plant and reports ------------------------------------------------

    @abc.abstractmethod
    def plant_geometry(self, height: float | None = None) -> PlantGeometry:
        """The shape of the object as a plant body; a planar object is extruded along z by
        ``height`` (m), a solid takes no height."""

    @abc.abstractmethod
    def body_geometry(self, extrusion_height: float) -> PlantGeometry:
        """The shape of the object's plant body where planar objects are extruded by
        ``extrusion_height`` (m): :meth:`plant_geometry` of that height for a planar object,
        :meth:`plant_geometry` for a solid (the height unused)."""

    @abc.abstractmethod
    def to_dict(self) -> dict:
        """A JSON-ready description."""


class RoundObject(ConvexObject):
    """The shared part of the circle and the sphere: a radius, a centre, one curved face.

    Every normal passes through the centre, so the exact wrench has no moment
    and is exactly the first-harmonic model (Eq 16); the moment normalization
    ``L`` is the radius, so the tangent-line (tangent-plane) model of moment
    closure has unit-bounded moments near the contact. The kind (``circle``,
    ``sphere``) is the class name, lower case.
    """

    num_faces = 1
    facet_model_is_exact = False

    def __init__(self, radius: float = 0.04, name: str | None = None, display_name: str | None = None,
                 center=None):
        kind = type(self).__name__.lower()
        dimension = self.coordinate_dim + 1
        self.radius = positive_size(f"{kind} radius", radius)
        self.centroid = finite_center(kind, np.zeros(dimension) if center is None else center, dimension)
        self.name = kind if name is None else name
        self.display_name = display_name_of(self.name, display_name)
        self.moment_arm = self.radius
        self.symmetry = Symmetry(rotation_order=0, has_reflection=True, face_permutations=((0,),))

    def exact_wrench(self, psi, reference=None) -> WrenchModel:
        """The first-harmonic model (Eq 16): the exact wrench of a round object."""
        return first_harmonic_wrench(psi)

    def nearest_surface_point(self, points):
        """The radial projection ``c + R (p - c) / |p - c|`` (along +x from the centre itself)."""
        offsets = np.asarray(points, dtype=float) - self.centroid
        lengths = np.linalg.norm(offsets, axis=-1, keepdims=True)
        along_x = np.zeros_like(offsets)
        along_x[..., 0] = 1.0
        offsets = np.where(lengths > 0.0, offsets, along_x)
        closest = self.centroid + self.radius * offsets / np.where(lengths > 0.0, lengths, 1.0)
        return closest, self.direction_coordinates(closest - self.centroid)

    def rounded_normals(self, coordinates, width: float) -> np.ndarray:
        """The inward normals: a round surface has no vertex or edge to round."""
        positive_size("rounding width", width)
        return self.inward_normal(np.asarray(coordinates, dtype=float))

    def facet_normals(self):
        """None: the one face is curved."""
        return None

    def vertex_coordinates(self) -> np.ndarray:
        """No vertex: (0, d)."""
        return np.zeros((0, self.coordinate_dim))

    def face_outline(self, face: int) -> np.ndarray:
        """No vertex: (0, d + 1)."""
        checked_face(self, face)
        return np.zeros((0, self.coordinate_dim + 1))

    def __repr__(self):
        return f"{type(self).__name__}(name={self.name!r}, radius={self.radius})"
