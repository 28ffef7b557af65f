"""The object interface (ConvexObject): every object implements it, and its geometry methods
(nearest surface point, rounded normals, plant geometry) agree with independent computations."""

import math

import numpy as np
import pytest

from drake_grasp.catalog import catalog, get_object, get_solid, solids_catalog
from drake_grasp.convex_object import ConvexObject, PlantGeometry
from drake_grasp.objects import ConvexPolygon
from drake_grasp.solids import ConvexPolyhedron
from drake_grasp.wrench import exact_wrench, facet_model_wrench

EVERY_OBJECT = [obj.name for obj in catalog() + solids_catalog()]
POLYHEDRA = ["cube", "box", "regular_tetrahedron", "octahedron", "prism_triangle", "prism_irregular_pentagon"]


def _surface_sample(solid, count, rng):
    """Points on the surface of a solid, ray-cast from random directions."""
    psi = np.stack([rng.uniform(0, 2 * np.pi, count), np.arcsin(rng.uniform(-1, 1, count))], -1)
    return solid.contact_point(psi)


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
# Nearest surface point.


@pytest.mark.parametrize("name", [obj.name for obj in catalog()])
def test_planar_nearest_surface_point_agrees_with_the_hands_projection(name, rng):
    from drake_grasp.hand.contact_geometry import project_on_boundary

    obj = get_object(name)
    points = obj.centroid + rng.uniform(-0.08, 0.08, (200, 2))
    closest, theta = obj.nearest_surface_point(points)
    expected_closest, expected_theta = project_on_boundary(obj, points)
    np.testing.assert_array_equal(closest, expected_closest)
    np.testing.assert_array_equal(theta, expected_theta)
    # The coordinate names the point: the ray at theta meets the boundary there.
    np.testing.assert_allclose(obj.contact_point(theta), closest, atol=1e-12)


@pytest.mark.parametrize("name", POLYHEDRA + ["sphere", "prism_circle"])
def test_spatial_nearest_surface_point_is_the_nearest_of_a_dense_surface_sample(name, rng):
    solid = get_solid(name)
    sample = _surface_sample(solid, 200_000, rng)
    spacing = math.sqrt(4 * math.pi * 0.06**2 / len(sample)) * 4  # several sample spacings
    points = solid.centroid + rng.uniform(-0.09, 0.09, (60, 3))
    points[:20] = solid.centroid + 0.3 * (points[:20] - solid.centroid)  # inside as well
    closest, psi = solid.nearest_surface_point(points)
    assert closest.shape == points.shape and psi.shape == (60, 2)
    # It is on the surface, at the ray-cast point of its own coordinates ...
    np.testing.assert_allclose(solid.contact_point(psi), closest, atol=1e-12)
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
def test_planar_rounded_normals_agree_with_the_hands(name):
    from drake_grasp.hand.contact_geometry import VERTEX_ROUNDING, rounded_normals

    obj = get_object(name)
    theta = np.linspace(0.0, 2 * math.pi, 721)
    np.testing.assert_array_equal(obj.rounded_normals(theta, VERTEX_ROUNDING),
                                  rounded_normals(obj, theta, VERTEX_ROUNDING))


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


@pytest.mark.parametrize("name", [obj.name for obj in catalog()])
def test_planar_plant_geometry_is_the_hands_prism(name):
    from drake_grasp.hand.models import prism_inertia, prism_obj
    from drake_grasp.hand.parameters import default_parameters

    parameters = default_parameters()
    obj = get_object(name)
    geometry = obj.plant_geometry(parameters.prism.height)
    mass, com, inertia = prism_inertia(obj, parameters)
    density = parameters.prism.density
    assert geometry.volume * density == pytest.approx(mass, rel=1e-12)
    np.testing.assert_allclose(geometry.centroid, com, rtol=0, atol=1e-15)
    np.testing.assert_allclose(geometry.unit_inertia * density, inertia, rtol=1e-12, atol=1e-18)
    if isinstance(obj, ConvexPolygon):
        assert geometry.kind == "extruded_polygon"
        # The same mesh the hand's OBJ writer makes (1-based indices there).
        lines = prism_obj(obj.vertices, parameters.prism.height).splitlines()
        faces = [tuple(int(v) - 1 for v in line.split()[1:]) for line in lines if line.startswith("f ")]
        vertices = [[float(v) for v in line.split()[1:]] for line in lines if line.startswith("v ")]
        assert faces == list(geometry.faces)
        np.testing.assert_allclose(vertices, geometry.vertices, atol=1e-9)
    else:
        assert geometry.kind == "cylinder" and geometry.radius == obj.radius
    with pytest.raises(ValueError, match="give its height"):
        obj.plant_geometry()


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


def test_a_prisms_convex_mesh_equals_its_extruded_polygon():
    prism = get_solid("prism_irregular_hexagon")
    as_mesh = ConvexPolyhedron(prism.vertices).plant_geometry()
    extruded = prism.plant_geometry()
    assert as_mesh.volume == pytest.approx(extruded.volume, rel=1e-12)
    np.testing.assert_allclose(as_mesh.centroid, extruded.centroid, atol=1e-15)
    np.testing.assert_allclose(as_mesh.unit_inertia, extruded.unit_inertia, rtol=1e-12, atol=1e-20)
