"""Solids: validation, volume centroid, ray casting, facets, moment arm, symmetry, catalog."""

import math

import numpy as np
import pytest

from drake_grasp.geometry.catalog import get_object, get_solid, solid_names, solids_catalog
from drake_grasp.geometry.solids import (
    ConvexPolyhedron,
    Cylinder,
    Prism,
    Sphere,
    canonical_coordinates,
    parse_vertices_3d,
)
from drake_grasp.base.wrench import contact_direction
from scalar_helpers import random_spatial_psi


def _random_psi(rng, shape, past_poles=False):
    return random_spatial_psi(rng, shape, past_poles=past_poles)


CUBE = [(x, y, z) for x in (0, 1) for y in (0, 1) for z in (0, 1)]


@pytest.mark.parametrize("vertices, fragment", [
    ([(0, 0, 0), (1, 0, 0), (0, 1, 0)], "at least 4"),
    ([(0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, float("nan"))], "finite"),
    ([(0, 0), (1, 0), (0, 1), (1, 1)], "(x, y, z) triples"),
    ([(0, 0, 0), (1, 0, 0), (0, 1, 0), (1, 1, 0), (0.3, 0.2, 0)], "coplanar"),
    ([(0, 0, 0), (1, 1, 1), (2, 2, 2), (3, 3, 3)], "collinear"),
    (CUBE + [(0, 0, 0)], "repeated"),
    (CUBE + [(0.5, 0.5, 0.5)], "vertex 8 is not a vertex"),
    (CUBE + [(0.5, 0.5, 1.0)], "vertex 8 is not a vertex"),  # on a face
    (CUBE + [(0.5, 0.0, 0.0)], "vertex 8 is not a vertex"),  # on an edge
    ("abc", "numbers"),
])
def test_polyhedron_validation_names_the_problem(vertices, fragment):
    with pytest.raises(ValueError, match=None) as error:
        ConvexPolyhedron(vertices)
    assert fragment in str(error.value)


def test_parse_vertices_3d():
    np.testing.assert_array_equal(parse_vertices_3d("0,0,0 1,0,0;0,1,0"), [[0, 0, 0], [1, 0, 0], [0, 1, 0]])
    for text, fragment in (("1,2", "x,y,z triple"), ("1,a,2", "three numbers"), ("", "no vertices")):
        with pytest.raises(ValueError, match=fragment):
            parse_vertices_3d(text)


def test_volume_centroid_of_an_irregular_tetrahedron_is_the_vertex_mean(rng):
    # For a tetrahedron the volume centroid is the mean of the four vertices
    # (not true of the vertex mean of other solids, hence the second check).
    vertices = rng.normal(size=(4, 3))
    solid = ConvexPolyhedron(vertices)
    np.testing.assert_allclose(solid.centroid, vertices.mean(axis=0), atol=1e-12)
    a, b, c = vertices[1:] - vertices[0]
    assert solid.volume == pytest.approx(abs(np.linalg.det(np.stack([a, b, c]))) / 6)
    # A cube with one corner cut off: its centroid moves away from that corner.
    corner_cut = [p for p in CUBE if p != (1, 1, 1)] + [(1, 1, 0.5), (1, 0.5, 1), (0.5, 1, 1)]
    solid = ConvexPolyhedron(corner_cut)
    assert np.all(solid.centroid < 0.5)
    assert solid.volume == pytest.approx(1 - 0.5**3 / 6)
    assert solid.num_faces == 7


@pytest.mark.parametrize("name", solid_names())
def test_ray_cast_contact_lies_on_the_surface_along_the_ray(name, rng):
    solid = get_solid(name)
    psi = _random_psi(rng, (200,), past_poles=True)
    point = solid.contact_point(psi)
    normal = solid.inward_normal(psi)
    u = np.stack(contact_direction(psi[..., 0], psi[..., 1]), axis=-1)
    r = point - solid.centroid
    # On the ray, in front of the centroid.
    np.testing.assert_allclose(np.cross(r, u), 0, atol=1e-12)
    assert np.all(np.einsum("ij,ij->i", r, u) > 0)
    np.testing.assert_allclose(np.linalg.norm(normal, axis=1), 1, atol=1e-12)
    faces, theta0, phi0, r0 = solid.faces_and_perpendiculars(psi)
    # On its facet's plane: (p - c) . n_out = r0.
    np.testing.assert_allclose(np.einsum("ij,ij->i", r, -normal), r0, atol=1e-12)
    if isinstance(solid, ConvexPolyhedron):
        # Inside every other facet's half-space: the ray meets its facet first.
        slack = r @ solid.face_normals.T - solid.face_distances
        assert np.all(slack <= 1e-12)
        np.testing.assert_allclose(-normal, solid.face_normals[faces], atol=1e-12)
    elif isinstance(solid, Sphere):
        np.testing.assert_allclose(np.linalg.norm(r, axis=1), solid.radius)
        np.testing.assert_allclose(normal, -u, atol=1e-12)
    else:  # cylinder: on the side or on a cap
        side = faces == 0
        np.testing.assert_allclose(np.hypot(r[side, 0], r[side, 1]), solid.radius)
        np.testing.assert_allclose(np.abs(r[~side, 2]), solid.height / 2)
        assert np.all(np.hypot(r[~side, 0], r[~side, 1]) <= solid.radius + 1e-12)
        assert np.all(np.abs(r[side, 2]) <= solid.height / 2 + 1e-12)


def test_contact_on_an_edge_belongs_to_the_lowest_facet():
    cube = get_solid("cube")
    edge = np.array([[math.pi / 4, 0.0]])  # between +x and +y
    assert int(cube.face_index(edge)[0]) == min(cube.face_index(np.array([[0.1, 0.0], [1.4, 0.0]])))


@pytest.mark.parametrize("name", ["cube", "box", "regular_tetrahedron", "octahedron", "prism_trapezoid",
                                  "prism_circle", "prism_irregular_hexagon"])
def test_moment_arm_is_the_largest_moment_arm_over_the_surface(name, rng):
    solid = get_solid(name)
    psi = _random_psi(rng, (40000,))
    r = solid.contact_point(psi) - solid.centroid
    arms = np.linalg.norm(np.cross(r, solid.inward_normal(psi)), axis=1)
    assert arms.max() <= solid.moment_arm + 1e-12
    assert arms.max() >= 0.9 * solid.moment_arm


def test_catalog_symmetries():
    expected = {"cube": (24, 48), "box": (4, 8), "regular_tetrahedron": (12, 24), "octahedron": (24, 48),
                "prism_square": (8, 16), "prism_regular_triangle": (6, 12), "prism_regular_hexagon": (12, 24),
                "prism_irregular_pentagon": (1, 2)}
    for name, (rotations, total) in expected.items():
        solid = get_solid(name)
        assert solid.symmetry.rotation_order == rotations, name
        assert len(solid.symmetry.face_permutations) == total, name
        assert solid.symmetry.face_permutations[0] == tuple(range(solid.num_faces))
        for permutation in solid.symmetry.face_permutations:
            np.testing.assert_allclose(solid.face_distances[list(permutation)], solid.face_distances)
    # Grasp types up to symmetry: the three ways of taking two opposite cube faces are one type.
    from drake_grasp.experiments.grasp_types import canonical_grasp_type

    cube = get_solid("cube")
    opposite = {canonical_grasp_type(cube, pair) for pair in ((0, 5), (1, 3), (2, 4))}
    assert len(opposite) == 1
    assert canonical_grasp_type(cube, (0, 1)) != canonical_grasp_type(cube, (0, 5))


def test_prism_side_facets_are_the_polygons_faces(rng):
    for name in ("irregular_pentagon", "trapezoid", "regular_triangle"):
        polygon = get_object(name)
        prism = get_solid(f"prism_{name}")
        assert isinstance(prism, Prism)
        m = polygon.num_faces
        assert prism.num_faces == m + 2
        np.testing.assert_array_equal(prism.face_normal_angles[:m, 0], polygon.face_normal_angles)
        np.testing.assert_array_equal(prism.face_distances[:m], polygon.face_distances)
        np.testing.assert_allclose(prism.centroid[:2], polygon.centroid, atol=1e-15)
        theta = rng.uniform(0, 2 * np.pi, 300)
        psi = np.stack([theta, 0 * theta], axis=-1)
        np.testing.assert_array_equal(prism.face_index(psi), polygon.face_index(theta))
        np.testing.assert_allclose(prism.contact_point(psi)[:, :2], polygon.contact_point(theta), atol=1e-15)
        assert prism.face_normal_angles[m, 1] == pytest.approx(-np.pi / 2)
        assert prism.face_normal_angles[m + 1, 1] == pytest.approx(np.pi / 2)


def test_canonical_coordinates_name_the_same_direction(rng):
    psi = _random_psi(rng, (50,), past_poles=True)
    canonical = canonical_coordinates(psi)
    assert np.all((canonical[:, 0] >= 0) & (canonical[:, 0] < 2 * np.pi))
    assert np.all(np.abs(canonical[:, 1]) <= np.pi / 2)
    np.testing.assert_allclose(np.stack(contact_direction(canonical[:, 0], canonical[:, 1]), -1),
                               np.stack(contact_direction(psi[:, 0], psi[:, 1]), -1), atol=1e-12)


def test_get_object_finds_solids_and_lists_them_when_unknown():
    assert get_object("cube").wrench_dim == 6 and not get_object("Cube").is_planar
    assert isinstance(get_object("prism-circle"), Cylinder)
    assert isinstance(get_object("cylinder"), Cylinder)
    assert get_object("tetrahedron").name == "regular_tetrahedron"
    assert get_object("square").is_planar  # the planar catalog first
    with pytest.raises(ValueError, match="unknown object 'dodecahedron'.*solids: cube"):
        get_object("dodecahedron")
    assert len(solids_catalog()) == len(solid_names()) == 15
    for solid in solids_catalog():
        record = solid.to_dict()
        assert record["name"] == solid.name and record["faces"] == solid.num_faces
        assert solid.coordinate_dim == 2 and solid.wrench_dim == 6


@pytest.mark.parametrize("maker, fragment", [
    (lambda: Sphere(-1.0), "radius"), (lambda: Cylinder(0.1, 0.0), "height"),
    (lambda: Prism(get_object("square"), float("nan")), "height"),
])
def test_curved_solid_parameters_are_validated(maker, fragment):
    with pytest.raises(ValueError, match=fragment):
        maker()
