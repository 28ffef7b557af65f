"""Objects: validation, catalog, contact coordinate convention, symmetry."""

import math

import numpy as np
import pytest

from drake_grasp.geometry.catalog import catalog, catalog_names, get_object
from drake_grasp.geometry.polygons import Circle, ConvexPolygon, parse_vertices


@pytest.mark.parametrize(
    "vertices, message",
    [
        ([(0, 0), (1, 0)], "at least 3 vertices"),
        ([(0, 0), (1, 0), (2, 0)], "collinear"),
        ([(0, 0), (1, 0), (2, 0), (1, 1)], "collinear"),
        ([(0, 0), (0, 0), (1, 0), (1, 1)], "repeated"),
        ([(0, 0), (1, 0), (1, 1), (0, 1), (0, 0)], "repeated"),
        ([(0, 0), (1, 0), (1, 1), (0.5, 0.2), (0, 1)], "not convex"),
        ([(0, 0), (1, float("nan")), (1, 1)], "finite"),
        ([(0, 0, 0), (1, 0, 0), (1, 1, 0)], "pairs"),
        ([(math.cos(4 * math.pi * k / 5), math.sin(4 * math.pi * k / 5)) for k in range(5)], "not simple"),
    ],
)
def test_invalid_polygons_are_rejected_with_the_reason(vertices, message):
    with pytest.raises(ValueError, match=message):
        ConvexPolygon(vertices)


def test_clockwise_vertices_are_accepted_and_faces_run_counter_clockwise():
    cw = ConvexPolygon([(0, 0), (0, 1), (1, 1), (1, 0)])
    ccw = ConvexPolygon([(1, 0), (1, 1), (0, 1), (0, 0)])
    np.testing.assert_allclose(cw.vertices, ccw.vertices)
    assert cw.area > 0
    np.testing.assert_allclose(cw.centroid, [0.5, 0.5])


def test_parse_vertices_reports_bad_pairs():
    np.testing.assert_allclose(parse_vertices("0,0 1,0 0,1"), [[0, 0], [1, 0], [0, 1]])
    with pytest.raises(ValueError, match="not an x,y pair"):
        parse_vertices("0,0 1 0,1")
    with pytest.raises(ValueError, match="not two numbers"):
        parse_vertices("0,0 a,b 0,1")


def test_circle_radius_must_be_positive():
    with pytest.raises(ValueError, match="positive"):
        Circle(radius=-1.0)


def test_catalog_has_the_ten_objects_of_fig_8():
    assert len(catalog_names()) == 10
    expected_faces = {"circle": 1, "regular_triangle": 3, "irregular_triangle": 3, "square": 4,
                      "rectangle": 4, "trapezoid": 4, "regular_pentagon": 5,
                      "irregular_pentagon": 5, "regular_hexagon": 6, "irregular_hexagon": 6}
    assert {o.name: o.num_faces for o in catalog()} == expected_faces
    with pytest.raises(ValueError, match="unknown object"):
        get_object("dodecahedron")
    assert get_object("Regular-Pentagon").name == "regular_pentagon"
    assert get_object("triangle").name == "regular_triangle"


@pytest.mark.parametrize("name, rotations, reflection", [
    ("regular_triangle", 3, True), ("square", 4, True), ("rectangle", 2, True),
    ("trapezoid", 1, True), ("regular_pentagon", 5, True), ("regular_hexagon", 6, True),
    ("irregular_triangle", 1, False), ("irregular_pentagon", 1, False),
    ("irregular_hexagon", 1, False), ("circle", 0, True),
])
def test_symmetry(name, rotations, reflection):
    obj = get_object(name)
    assert obj.symmetry.rotation_order == rotations
    assert obj.symmetry.has_reflection == reflection
    for permutation in obj.symmetry.face_permutations:
        assert sorted(permutation) == list(range(obj.num_faces))


def test_symmetry_face_permutations_preserve_face_geometry():
    for obj in catalog()[1:]:
        for permutation in obj.symmetry.face_permutations:
            np.testing.assert_allclose(obj.face_lengths[list(permutation)], obj.face_lengths)
            np.testing.assert_allclose(obj.face_distances[list(permutation)], obj.face_distances)


def test_contact_points_lie_on_their_face_along_the_ray(rng):
    for obj in catalog():
        theta = rng.uniform(-10, 10, size=200)
        point = obj.contact_point(theta)
        direction = point - obj.centroid
        # On the ray at theta (from the area centroid):
        np.testing.assert_allclose(np.arctan2(direction[:, 1], direction[:, 0]),
                                   np.angle(np.exp(1j * theta)), atol=1e-12)
        if isinstance(obj, ConvexPolygon):
            faces = obj.face_index(theta)
            a = obj.vertices[faces]
            b = obj.vertices[(faces + 1) % obj.num_faces]
            cross = (b - a)[:, 0] * (point - a)[:, 1] - (b - a)[:, 1] * (point - a)[:, 0]
            np.testing.assert_allclose(cross, 0, atol=1e-14)
            t = np.einsum("ij,ij->i", point - a, b - a) / np.einsum("ij,ij->i", b - a, b - a)
            assert np.all((t >= -1e-12) & (t <= 1 + 1e-12))
            normal = obj.inward_normal(theta)
            np.testing.assert_allclose(np.einsum("ij,ij->i", normal, b - a), 0, atol=1e-14)
            # Inward: towards the centroid.
            assert np.all(np.einsum("ij,ij->i", normal, obj.centroid - point) > 0)
        else:
            np.testing.assert_allclose(np.linalg.norm(direction, axis=1), obj.radius)


def test_a_vertex_belongs_to_the_face_that_starts_there():
    square = get_object("square")
    starts = square.vertex_angles
    np.testing.assert_array_equal(square.face_index(starts), np.arange(4))
    np.testing.assert_array_equal(square.face_index(starts - 1e-9), (np.arange(4) - 1) % 4)
    assert square.face_index(np.array([0.0]))[0] == 0  # the right face, normal along +x
    np.testing.assert_allclose(square.face_normal_angles[0], 0.0, atol=1e-15)


def test_moment_arm_is_the_largest_moment_arm_on_the_boundary(rng):
    from drake_grasp.base.wrench import contact_wrench

    for obj in catalog()[1:]:
        theta = np.concatenate([rng.uniform(0, 2 * np.pi, 2000), obj.vertex_angles,
                                obj.vertex_angles - 1e-13])  # both ends of every face
        w = contact_wrench(obj.contact_point(theta), obj.inward_normal(theta), obj.centroid,
                           obj.moment_arm)
        assert np.max(np.abs(w[:, 2])) == pytest.approx(1.0, abs=1e-12)
        assert np.max(np.abs(w)) <= 1.0 + 1e-12


def test_shared_checks_of_sizes_centres_and_vertices():
    from drake_grasp.geometry.convex_object import finite_center, positive_size
    from drake_grasp.geometry.polygons import parse_points, vertex_array

    assert positive_size("circle radius", 2) == 2.0
    for bad in (0.0, -1.0, float("nan"), float("inf")):
        with pytest.raises(ValueError, match="cylinder height must be a positive number"):
            positive_size("cylinder height", bad)
    np.testing.assert_array_equal(finite_center("sphere", (1, 2, 3), 3), [1.0, 2.0, 3.0])
    with pytest.raises(ValueError, match="sphere center must be finite"):
        finite_center("sphere", (0.0, float("nan"), 0.0), 3)
    with pytest.raises(ValueError, match=r"a polygon needs at least 3 vertices, got 2"):
        vertex_array([(0, 0), (1, 0)], 2)
    with pytest.raises(ValueError, match=r"a polyhedron needs at least 4 vertices, got 3"):
        vertex_array([(0, 0, 0), (1, 0, 0), (0, 1, 0)], 3)
    with pytest.raises(ValueError, match=r"\(x, y, z\) triples, got an array of shape \(4, 2\)"):
        vertex_array(np.zeros((4, 2)), 3)
    # One parser for both: a pair is not a triple, and the other way round.
    np.testing.assert_array_equal(parse_points("1,2;3,4", 2), [[1, 2], [3, 4]])
    with pytest.raises(ValueError, match="not an x,y,z triple"):
        parse_points("1,2 3,4", 3)
    with pytest.raises(ValueError, match="not an x,y pair"):
        parse_points("1,2,3", 2)
