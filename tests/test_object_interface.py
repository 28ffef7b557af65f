"""The object interface (ConvexObject): every object implements it, and its geometry methods
(nearest surface point, rounded normals, plant geometry) agree with independent computations."""

import math

import numpy as np
import pytest

from drake_grasp.geometry.catalog import catalog, get_object, get_solid, solids_catalog
from drake_grasp.geometry.convex_object import ConvexObject, PlantGeometry
from drake_grasp.geometry.polygons import ConvexPolygon
from drake_grasp.geometry.solids import ConvexPolyhedron
from drake_grasp.base.wrench import contact_direction, exact_wrench, facet_model_wrench

EVERY_OBJECT = [obj.name for obj in catalog() + solids_catalog()]
POLYHEDRA = ["cube", "box", "regular_tetrahedron", "octahedron", "prism_triangle", "prism_irregular_pentagon"]


def _surface_sample(obj, rng):
    """Points on the surface (the boundary, in the plane) ray-cast from dense directions (random
    in space) and a bound on the distance of every surface point from the nearest of them."""
    if obj.coordinate_dim == 1:
        sample = obj.contact_point(np.linspace(0.0, 2 * math.pi, 20_000, endpoint=False))
        return sample, 2 * np.max(np.linalg.norm(np.diff(sample, axis=0), axis=1))
    count = 200_000
    psi = np.stack([rng.uniform(0, 2 * np.pi, count), np.arcsin(rng.uniform(-1, 1, count))], -1)
    return obj.contact_point(psi), math.sqrt(4 * math.pi * 0.06**2 / count) * 4  # several sample spacings


def test_every_object_is_a_convex_object_and_the_base_is_abstract():
    for name in EVERY_OBJECT:
        obj = get_object(name)
        assert isinstance(obj, ConvexObject)
        assert obj.coordinate_dim in (1, 2) and obj.wrench_dim == 3 * obj.coordinate_dim
        assert obj.is_planar == (obj.coordinate_dim == 1)
    with pytest.raises(TypeError, match="abstract"):
        ConvexObject()

    class Unfinished(ConvexPolygon):
        exact_wrench = ConvexObject.exact_wrench  # put back an abstract method

    with pytest.raises(TypeError, match="exact_wrench"):
        Unfinished([(0, 0), (1, 0), (0, 1)])


@pytest.mark.parametrize("name", EVERY_OBJECT)
def test_exact_wrench_is_the_objects_own_and_the_facet_model_where_that_is_exact(name, rng):
    obj = get_object(name)
    psi = obj.random_coordinates(rng, (4, 3))
    model = obj.exact_wrench(psi)
    np.testing.assert_array_equal(exact_wrench(obj, psi).w, model.w)
    facet = facet_model_wrench(obj, psi)
    if obj.facet_model_is_exact:
        for field in ("w", "G", "H"):
            np.testing.assert_array_equal(getattr(model, field), getattr(facet, field))
    else:  # curved: the facet model holds the force constant, the exact model does not
        assert np.max(np.abs(model.G - facet.G)) > 1e-3
    assert psi.shape == (4, 3, obj.coordinate_dim)
    faces = obj.contact_faces(psi)
    assert faces.shape == (4, 3)
    np.testing.assert_array_equal(faces, obj.face_index(obj.coordinates(psi)))
    np.testing.assert_array_equal(obj.configuration(obj.coordinates(psi)), psi)


# ----------------------------------------------------------------------------
# Vertices, faces, facet normals and perpendiculars.


def _outlines(obj):
    return [obj.face_outline(j) for j in range(obj.num_faces)]


@pytest.mark.parametrize("name", EVERY_OBJECT)
def test_vertex_coordinates_name_the_vertices_of_the_face_outlines(name):
    obj = get_object(name)
    d = obj.coordinate_dim
    coordinates = obj.vertex_coordinates()
    assert coordinates.ndim == 2 and coordinates.shape[1] == d and coordinates.dtype == float
    outlines = _outlines(obj)
    assert all(outline.ndim == 2 and outline.shape[1] == d + 1 for outline in outlines)
    corners = np.unique(np.round(np.concatenate(outlines), 12), axis=0)
    points = obj.contact_point(obj.coordinates(coordinates))
    assert points.shape == (len(coordinates), d + 1)
    # The ray at each vertex coordinate passes through a vertex, each vertex once.
    assert len(corners) == len(points)
    np.testing.assert_allclose(np.unique(np.round(points, 12), axis=0), corners, atol=1e-12)
    # A vertex belongs to the face it is assigned to (that face's outline holds it).
    faces = obj.contact_faces(coordinates[:, None, :])[:, 0]
    for point, face in zip(points, faces):
        assert np.min(np.linalg.norm(outlines[face] - point, axis=1)) < 1e-12
    for face in (-1, obj.num_faces, 0.5):
        with pytest.raises(ValueError, match="face must be one of"):
            obj.face_outline(face)


@pytest.mark.parametrize("name", EVERY_OBJECT)
def test_face_outlines_lie_on_their_facets_wound_counter_clockwise_and_close_the_surface(name):
    from scipy.spatial import ConvexHull

    obj = get_object(name)
    outlines = _outlines(obj)
    if obj.facet_normals() is None:  # curved: no outline has a vertex
        assert all(len(outline) == 0 for outline in outlines)
        return
    normals = obj.facet_normals()
    r0 = obj.face_perpendiculars(np.arange(obj.num_faces))[-1]
    d = obj.coordinate_dim
    edges = []
    for face, outline in enumerate(outlines):
        assert len(outline) == 2 if d == 1 else len(outline) >= 3
        # On the facet's plane (line), at its distance r0 from the centroid.
        np.testing.assert_allclose((outline - obj.centroid) @ normals[face], r0[face], atol=1e-12)
        if d == 1:  # counter-clockwise: the outward normal is the edge turned clockwise
            edge = outline[1] - outline[0]
            assert np.dot([edge[1], -edge[0]], normals[face]) > 0
            edges.append((tuple(outline[0]), tuple(outline[1])))
        else:  # counter-clockwise seen from outside: Newell's normal points outwards
            newell = np.sum(np.cross(outline, np.roll(outline, -1, axis=0)), axis=0)
            assert np.dot(newell, normals[face]) > 0
            edges += [(tuple(a), tuple(b)) for a, b in zip(outline, np.roll(outline, -1, axis=0))]
    edges = [tuple(np.round(np.concatenate(edge), 12)) for edge in edges]
    if d == 1:  # each face ends where the next starts
        for face in range(obj.num_faces):
            np.testing.assert_array_equal(outlines[face][1], outlines[(face + 1) % obj.num_faces][0])
        length = sum(np.linalg.norm(outline[1] - outline[0]) for outline in outlines)
    else:  # closed: every edge once in each direction
        reverse = [edge[3:] + edge[:3] for edge in edges]
        assert len(set(edges)) == len(edges) and set(reverse) == set(edges)
        length = sum(0.5 * np.linalg.norm(np.sum(np.cross(o, np.roll(o, -1, axis=0)), axis=0)) for o in outlines)
    # The faces cover the boundary: perimeter (plane) or surface area (space) of the convex hull.
    assert length == pytest.approx(ConvexHull(np.concatenate(outlines)).area, rel=1e-12)


@pytest.mark.parametrize("name", EVERY_OBJECT)
def test_facet_normals_are_the_forces_of_contacts_on_flat_facets(name, rng):
    obj = get_object(name)
    normals = obj.facet_normals()
    assert (normals is None) == (not obj.facet_model_is_exact)
    psi = obj.random_coordinates(rng, (50, 3))
    if normals is not None:
        assert normals.shape == (obj.num_faces, obj.coordinate_dim + 1)
        np.testing.assert_allclose(np.linalg.norm(normals, axis=1), 1.0, atol=1e-14)
        np.testing.assert_allclose(obj.inward_normal(obj.coordinates(psi)), -normals[obj.contact_faces(psi)],
                                   atol=1e-12)
        normals[:] = 0.0  # a copy: the object's own are untouched
        assert np.all(np.linalg.norm(obj.facet_normals(), axis=1) > 0.5)
    else:  # a curved facet: the contact forces are not a finite set
        forces = np.unique(np.round(obj.inward_normal(obj.coordinates(psi)).reshape(-1, obj.coordinate_dim + 1), 9),
                           axis=0)
        assert len(forces) > 2 * obj.num_faces


@pytest.mark.parametrize("name", EVERY_OBJECT)
def test_face_perpendiculars_are_those_of_the_facets_of_the_contacts(name, rng):
    obj = get_object(name)
    psi = obj.random_coordinates(rng, (40, 3))
    coordinates = obj.coordinates(psi)
    facets = obj.facets(coordinates)
    perpendiculars = obj.face_perpendiculars(facets.index, coordinates)
    fields = ("theta0", "r0") if obj.coordinate_dim == 1 else ("theta0", "phi0", "r0")
    assert len(perpendiculars) == len(fields)
    for field, value in zip(fields, perpendiculars):
        np.testing.assert_array_equal(value, getattr(facets, field))
    if obj.facet_normals() is None:
        with pytest.raises(ValueError, match="is curved"):
            obj.face_perpendiculars(np.zeros(3, dtype=int))
    else:  # fixed: the angles are those of the facet normals
        angles = obj.face_perpendiculars(np.arange(obj.num_faces))[:-1]
        directions = ([np.cos(angles[0]), np.sin(angles[0])] if obj.coordinate_dim == 1
                      else contact_direction(*angles))
        np.testing.assert_allclose(np.stack(directions, axis=-1), obj.facet_normals(), atol=1e-12)


# ----------------------------------------------------------------------------
# Nearest surface point.


def test_planar_nearest_surface_point_off_a_face_off_a_vertex_and_on_the_boundary():
    square = get_object("square")
    vertices = np.asarray(square.vertices)
    half = np.max(np.abs(vertices[:, 0] - square.centroid[0]))
    c = np.asarray(square.centroid)
    points = np.array([c + [half + 0.01, 0.002], c + [0.003, -half - 0.02], c + [half + 0.01, half + 0.01]])
    closest, theta = square.nearest_surface_point(points)
    np.testing.assert_allclose(closest[0], c + [half, 0.002], atol=1e-12)
    np.testing.assert_allclose(closest[1], c + [0.003, -half], atol=1e-12)
    np.testing.assert_allclose(closest[2], c + [half, half], atol=1e-12)
    assert theta[0] == pytest.approx(math.atan2(0.002, half))
    # A point on the boundary projects onto itself with its own coordinate.
    on_boundary = square.contact_point(np.array([0.7]))
    closest, theta = square.nearest_surface_point(on_boundary)
    np.testing.assert_allclose(closest, on_boundary, atol=1e-12)
    assert theta[0] == pytest.approx(0.7)
    circle = get_object("circle")
    closest, theta = circle.nearest_surface_point(np.array([[0.0, 2 * circle.radius]]) + circle.centroid)
    assert theta[0] == pytest.approx(math.pi / 2)
    np.testing.assert_allclose(closest[0], circle.centroid + [0.0, circle.radius], atol=1e-15)
    # From the centre itself: along +x.
    closest, theta = circle.nearest_surface_point(circle.centroid)
    np.testing.assert_allclose(closest, circle.centroid + [circle.radius, 0.0], atol=1e-15)
    assert theta == 0.0


@pytest.mark.parametrize("name", [obj.name for obj in catalog()] + POLYHEDRA + ["sphere", "prism_circle"])
def test_nearest_surface_point_is_the_nearest_of_a_dense_surface_sample(name, rng):
    obj = get_object(name)
    sample, spacing = _surface_sample(obj, rng)
    dimension = obj.coordinate_dim + 1
    points = obj.centroid + rng.uniform(-0.09, 0.09, (60, dimension))
    points[:20] = obj.centroid + 0.3 * (points[:20] - obj.centroid)  # inside as well
    closest, coordinates = obj.nearest_surface_point(points)
    assert closest.shape == points.shape
    assert coordinates.shape == obj.coordinates(np.zeros((60, obj.coordinate_dim))).shape
    # It is on the surface, at the ray-cast point of its own coordinates ...
    np.testing.assert_allclose(obj.contact_point(coordinates), closest, atol=1e-12)
    # ... and no sampled surface point is nearer (up to the sample's spacing).
    distance = np.linalg.norm(points - closest, axis=1)
    brute = np.array([np.min(np.linalg.norm(sample - p, axis=1)) for p in points])
    assert np.all(distance <= brute + 1e-12)
    assert np.all(brute - distance <= spacing)


def test_spatial_nearest_surface_point_of_surface_points_and_of_points_off_a_face():
    cube = get_solid("cube")
    psi = np.array([[0.3, 0.2], [2.5, -0.7], [4.0, 1.2]])
    on_surface = cube.contact_point(psi)
    closest, coordinates = cube.nearest_surface_point(on_surface)
    np.testing.assert_allclose(closest, on_surface, atol=1e-15)
    np.testing.assert_allclose(cube.contact_point(coordinates), on_surface, atol=1e-15)
    # Off the +x face, off its edge with +y and off a corner.
    half = 0.04
    points = np.array([[0.07, 0.01, -0.02], [0.06, 0.05, 0.0], [0.05, 0.06, 0.07]])
    expected = np.array([[half, 0.01, -0.02], [half, half, 0.0], [half, half, half]])
    np.testing.assert_allclose(cube.nearest_surface_point(points)[0], expected, atol=1e-15)


# ----------------------------------------------------------------------------
# Rounded normals.


@pytest.mark.parametrize("name", [obj.name for obj in catalog()])
@pytest.mark.parametrize("width", [0.015, 0.004])
def test_planar_rounded_normals_turn_continuously_round_the_vertices(name, width):
    obj = get_object(name)
    theta = np.linspace(0.0, 2 * math.pi, 20_001)
    normals = obj.rounded_normals(theta, width)
    np.testing.assert_allclose(np.linalg.norm(normals, axis=-1), 1.0, atol=1e-12)
    points = obj.contact_point(theta)
    # Continuous: the C1 ramp turns the normal at most 3/4 of the corner's turn (< pi) per width
    # of boundary (across a vertex the boundary runs through the vertex, not along the chord).
    moved = np.linalg.norm(np.diff(points, axis=0), axis=-1)
    faces = obj.contact_faces(obj.configuration(theta))
    for k in np.flatnonzero(faces[1:] != faces[:-1]):
        vertex = obj.face_outline(faces[k])[1]
        moved[k] = np.linalg.norm(points[k] - vertex) + np.linalg.norm(points[k + 1] - vertex)
    turned = np.linalg.norm(np.diff(normals, axis=0), axis=-1)
    assert np.all(turned <= 0.75 * math.pi / width * moved + 1e-9)
    # Farther than width from every vertex: the face's inward normal.
    corners = obj.contact_point(obj.coordinates(obj.vertex_coordinates()))
    gaps = np.linalg.norm(points[:, None, :] - corners[None], axis=-1)
    far = np.min(gaps, axis=1, initial=np.inf) >= width
    np.testing.assert_allclose(normals[far], obj.inward_normal(theta)[far], atol=1e-12)
    assert np.all(far) == (len(corners) == 0)  # only the circle has no vertex
    if len(corners):
        # On a vertex: the bisector of the normals of the faces before and after it.
        on_vertex = obj.rounded_normals(obj.coordinates(obj.vertex_coordinates()), width)
        outward = obj.facet_normals()
        bisector = -(outward + np.roll(outward, 1, axis=0))  # vertex j: faces j - 1 and j
        bisector /= np.linalg.norm(bisector, axis=1, keepdims=True)
        np.testing.assert_allclose(on_vertex, bisector, atol=1e-12)


def _paths_across_edges(solid, rng, count=12, samples=400):
    """Contact coordinates along great-circle arcs that cross the solid's edges."""
    start = np.stack([rng.uniform(0, 2 * np.pi, count), rng.uniform(-1.2, 1.2, count)], -1)
    heading = rng.uniform(0, 2 * np.pi, count)
    t = np.linspace(0.0, 1.5, samples)
    theta = start[:, None, 0] + np.cos(heading)[:, None] * t
    phi = np.clip(start[:, None, 1] + np.sin(heading)[:, None] * t, -1.5, 1.5)
    return np.stack([theta, phi], -1)


@pytest.mark.parametrize("name, width", [(n, 0.01) for n in POLYHEDRA] + [("prism_circle", 0.008), ("sphere", 0.01)])
def test_spatial_rounded_normals_turn_continuously_and_are_the_facet_normals_away_from_edges(name, width, rng):
    solid = get_solid(name)
    psi = _paths_across_edges(solid, rng)
    normals = solid.rounded_normals(psi, width)
    np.testing.assert_allclose(np.linalg.norm(normals, axis=-1), 1.0, atol=1e-12)
    # Lipschitz along every path: the normal moves at most 2 / width times as far as the point.
    points = solid.contact_point(psi)
    moved = np.linalg.norm(np.diff(points, axis=1), axis=-1)
    turned = np.linalg.norm(np.diff(normals, axis=1), axis=-1)
    assert np.all(turned <= 2.0 / width * moved + 1e-9)
    exact = solid.inward_normal(psi)
    if isinstance(solid, ConvexPolyhedron):
        outward = solid.face_normals
        offsets = solid.face_distances + outward @ solid.centroid
        own = outward[solid.contact_faces(psi)]
        margin = offsets - points @ outward.T  # distance to every facet plane
        far = np.all(margin >= width * (1.0 - own @ outward.T) - 1e-12, axis=-1)
        np.testing.assert_allclose(normals[far], exact[far], atol=1e-12)
        assert 0 < np.count_nonzero(far) < far.size  # both kinds of contact are on the paths
        # At an edge the rounded normal lies between the two facet normals.
        assert np.max(np.linalg.norm(normals - exact, axis=-1)) > 0.1
    else:
        offsets = points - solid.centroid
        radial = np.hypot(offsets[..., 0], offsets[..., 1])
        far = radial < solid.radius - width if name == "prism_circle" else np.ones(radial.shape, bool)
        np.testing.assert_allclose(normals[far], exact[far], atol=1e-12)


def test_rounding_wider_than_the_solid_is_refused():
    with pytest.raises(ValueError, match="rounding width must be below"):
        get_solid("cube").rounded_normals(np.zeros((1, 2)), 0.05)
    with pytest.raises(ValueError, match="rounding width must be below"):
        get_solid("prism_circle").rounded_normals(np.zeros((1, 2)), 0.03)
    with pytest.raises(ValueError, match="rounding width must be a positive number"):
        get_object("square").rounded_normals(np.zeros(1), 0.0)


# ----------------------------------------------------------------------------
# Geometry for the plant.


def _drake_unit_inertia(geometry: PlantGeometry):
    """Volume, centroid and unit-density inertia about the centroid from Drake's CalcSpatialInertia."""
    from pydrake.geometry import Cylinder, Sphere, SurfaceTriangle, TriangleSurfaceMesh
    from pydrake.multibody.tree import CalcSpatialInertia

    if geometry.kind == "sphere":
        spatial, offset = CalcSpatialInertia(Sphere(geometry.radius), 1.0), geometry.centroid
    elif geometry.kind == "cylinder":
        spatial, offset = CalcSpatialInertia(Cylinder(geometry.radius, geometry.height), 1.0), geometry.centroid
    else:
        triangles = [SurfaceTriangle(face[0], face[k], face[k + 1]) for face in geometry.faces
                     for k in range(1, len(face) - 1)]
        mesh = TriangleSurfaceMesh(triangles, [np.asarray(v, float) for v in geometry.vertices])
        spatial, offset = CalcSpatialInertia(mesh, 1.0), np.zeros(3)
    centre = spatial.get_com() + offset
    about_centre = spatial.Shift(spatial.get_com()).CalcRotationalInertia().CopyToFullMatrix3()
    return spatial.get_mass(), centre, about_centre


@pytest.mark.parametrize("name", [solid.name for solid in solids_catalog()])
def test_solid_plant_geometry_agrees_with_drakes_mass_properties(name):
    solid = get_solid(name)
    geometry = solid.plant_geometry()
    volume, centroid, inertia = _drake_unit_inertia(geometry)
    assert geometry.volume == pytest.approx(volume, rel=1e-12)
    assert geometry.volume == pytest.approx(solid.volume, rel=1e-12)
    np.testing.assert_allclose(geometry.centroid, centroid, atol=1e-15)
    np.testing.assert_allclose(geometry.centroid, solid.centroid, atol=1e-15)
    np.testing.assert_allclose(geometry.unit_inertia, inertia, rtol=1e-12, atol=1e-20)
    kinds = {"sphere": "sphere", "prism_circle": "cylinder"}
    expected = kinds.get(name, "extruded_polygon" if name.startswith("prism_") else "convex_mesh")
    assert geometry.kind == expected
    with pytest.raises(ValueError, match="takes no extrusion height"):
        solid.plant_geometry(0.04)


@pytest.mark.parametrize("name", [obj.name for obj in catalog()])
def test_planar_plant_geometry_is_the_extrusion_with_drakes_mass_properties(name):
    obj = get_object(name)
    height = 0.04
    geometry = obj.plant_geometry(height)
    volume, centroid, inertia = _drake_unit_inertia(geometry)
    assert geometry.volume == pytest.approx(volume, rel=1e-12)
    assert geometry.volume == pytest.approx(obj.area * height, rel=1e-12)
    np.testing.assert_allclose(geometry.centroid, centroid, atol=1e-15)
    np.testing.assert_allclose(geometry.centroid, [*obj.centroid, 0.0], atol=1e-15)
    np.testing.assert_allclose(geometry.unit_inertia, inertia, rtol=1e-12, atol=1e-20)
    assert geometry.height == height
    if geometry.kind == "extruded_polygon":
        # The polygon's vertices at z = -height/2, then at +height/2 (the vertices of the faces' outlines).
        outline = np.array([obj.face_outline(j)[0] for j in range(obj.num_faces)])
        np.testing.assert_array_equal(geometry.vertices[:, :2], np.vstack([outline, outline]))
        np.testing.assert_array_equal(geometry.vertices[:, 2], np.repeat([-height / 2, height / 2], obj.num_faces))
        assert len(geometry.faces) == obj.num_faces + 2
    else:
        assert geometry.kind == "cylinder" and geometry.radius == obj.radius
    with pytest.raises(ValueError, match="give its height"):
        obj.plant_geometry()


def test_a_prisms_convex_mesh_equals_its_extruded_polygon():
    prism = get_solid("prism_irregular_hexagon")
    as_mesh = ConvexPolyhedron(prism.vertices).plant_geometry()
    extruded = prism.plant_geometry()
    assert as_mesh.volume == pytest.approx(extruded.volume, rel=1e-12)
    np.testing.assert_allclose(as_mesh.centroid, extruded.centroid, atol=1e-15)
    np.testing.assert_allclose(as_mesh.unit_inertia, extruded.unit_inertia, rtol=1e-12, atol=1e-20)


def test_only_a_polygon_or_a_circle_extrudes_into_a_catalog_prism():
    from drake_grasp.geometry.solids import Cylinder, Prism, extruded

    assert type(extruded(get_object("square"), 0.03)) is Prism
    cylinder = extruded(get_object("circle"), 0.03)
    assert type(cylinder) is Cylinder and cylinder.height == 0.03 and cylinder.name == "prism_circle"
    with pytest.raises(ValueError, match="no solid is known for cube extruded"):
        extruded(get_solid("cube"))
