"""The polytope functions (drake_grasp.geometry.polytope) against the brute-force versions first written
(tests/polytope_reference.py): the same checks and messages, the same facets in the same order,
the same volume, centroid, moment arm and symmetries, on the catalog's polyhedra bit for bit and
on random and symmetric polyhedra (hypothesis); and polyhedra of many vertices and symmetries
(their timings: analysis/bench_mesh.py)."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial import ConvexHull

import polytope_reference as reference
from drake_grasp.geometry import polytope
from drake_grasp.geometry.catalog import solids_catalog
from drake_grasp.geometry.solids import ConvexPolyhedron

CATALOG_POLYHEDRA = [s for s in solids_catalog() if isinstance(s, ConvexPolyhedron)]


def _outcome(build, vertices):
    """``("ok", value)`` or ``("error", message)``."""
    try:
        return "ok", build(vertices)
    except ValueError as error:
        return "error", str(error)


def _assert_same_polytope(vertices):
    """Both versions accept or refuse ``vertices`` alike and give identical facets, volume,
    centroid, moment arm and symmetry."""
    old = _outcome(reference.validated_hull, vertices)
    new = _outcome(polytope.validated_polytope, vertices)
    assert old[0] == new[0], (old, new)
    if old[0] == "error":
        assert old[1] == new[1]
        return None
    points, hull = old[1]
    normals, offsets, loops = reference.merged_facets(points, hull)
    np.testing.assert_array_equal(new[1].points, points)
    np.testing.assert_array_equal(new[1].normals, normals)
    np.testing.assert_array_equal(new[1].offsets, offsets)
    assert new[1].facet_vertices == loops
    assert polytope.merged_facets(points, hull)[2] == loops
    volume, centroid = reference.volume_and_centroid(points, hull)
    new_volume, new_centroid = polytope.volume_and_centroid(points, hull)
    assert new_volume == volume
    np.testing.assert_array_equal(new_centroid, centroid)
    assert polytope.largest_moment_arm(points, centroid, normals, loops) == \
        reference.moment_arm(points, centroid, normals, loops)
    assert polytope.polyhedron_symmetry(points - centroid, normals) == \
        reference.polyhedron_symmetry(points - centroid, normals)
    return normals


@pytest.mark.parametrize("solid", CATALOG_POLYHEDRA, ids=lambda s: s.name)
def test_catalog_polyhedra_are_bit_for_bit_what_they_were(solid):
    _assert_same_polytope(solid.vertices)
    corners = np.random.default_rng(5).normal(size=(40, 3))
    corners = np.vstack([corners, corners[:9] + 1e-12])  # clusters, as where several planes meet
    np.testing.assert_array_equal(corners[polytope.distinct_points(corners, 1e-9 * 3)],
                                  reference.distinct_corners(corners))


def _regular(sides, radius=1.0, z=0.0, turn=0.0):
    angles = turn + 2 * math.pi * np.arange(sides) / sides
    return np.column_stack([radius * np.cos(angles), radius * np.sin(angles), np.full(sides, z)])


def _icosahedron():
    g = (1 + math.sqrt(5)) / 2
    return np.array([p for a in (-1, 1) for b in (-g, g)
                     for p in ((0, a, b), (a, b, 0), (b, 0, a))], dtype=float)


SYMMETRIC = {
    "prism_7": np.vstack([_regular(7, z=-0.3), _regular(7, z=0.3)]),
    "antiprism_6": np.vstack([_regular(6, z=-0.4), _regular(6, z=0.4, turn=math.pi / 6)]),
    "bipyramid_5": np.vstack([_regular(5), [(0, 0, 0.8), (0, 0, -0.8)]]),
    "pyramid_8": np.vstack([_regular(8), [(0, 0, 1.1)]]),
    "icosahedron": _icosahedron(),
    "cuboctahedron": np.array([p for a in (-1, 1) for b in (-1, 1)
                               for p in ((a, b, 0), (a, 0, b), (0, a, b))], dtype=float),
}


@pytest.mark.parametrize("name", SYMMETRIC)
def test_symmetric_polyhedra_have_the_same_symmetries(name):
    rotation = np.linalg.qr(np.random.default_rng(len(name)).normal(size=(3, 3)))[0]
    _assert_same_polytope(0.05 * SYMMETRIC[name] @ rotation.T + (0.01, -0.02, 0.03))


def _random_polyhedron(data):
    count = data.draw(st.integers(4, 14), label="vertices")
    seed = data.draw(st.integers(0, 2**32 - 1), label="seed")
    rng = np.random.default_rng(seed)
    points = rng.normal(size=(count, 3))
    kind = data.draw(st.sampled_from(["cloud", "sphere", "sliver", "flat-ish", "nearly-collinear"]), label="kind")
    if kind == "sphere":
        points /= np.linalg.norm(points, axis=1, keepdims=True)
    elif kind == "sliver":
        points *= (1.0, 1e-3, 1.0)
    elif kind == "flat-ish":
        points *= (1.0, 1.0, 1e-6)
    elif kind == "nearly-collinear":
        points *= (1.0, 1e-5, 1e-5)
    scale = 10.0 ** data.draw(st.integers(-6, 6), label="log scale")
    if data.draw(st.booleans(), label="hull vertices only") and kind in ("cloud", "sliver"):
        points = points[np.sort(ConvexHull(points).vertices)]
    return scale * points


@settings(max_examples=60, deadline=None)
@given(st.data())
def test_random_polyhedra_are_accepted_and_built_alike(data):
    _assert_same_polytope(_random_polyhedron(data))


@settings(max_examples=20, deadline=None)
@given(st.data())
def test_repeated_and_inner_points_are_refused_alike(data):
    points = _random_polyhedron(data)
    index = data.draw(st.integers(0, len(points) - 1), label="repeated")
    if data.draw(st.booleans(), label="repeat or inner"):
        extra = points[index] * (1 + 1e-12)
    else:
        extra = points.mean(axis=0)
    _assert_same_polytope(np.insert(points, data.draw(st.integers(0, len(points)), label="at"), extra, axis=0))


def test_many_vertices_and_many_symmetries():
    """An icosphere of 642 vertices (the brute-force search took 300 s) and a prism over a
    200-gon (800 symmetries, found by composing the few that are checked)."""
    import trimesh

    sphere = ConvexPolyhedron(trimesh.creation.icosphere(subdivisions=3, radius=0.05).vertices)
    assert sphere.num_faces == 1280 and sphere.symmetry.rotation_order == 60 and sphere.symmetry.has_reflection
    assert len(sphere.symmetry.face_permutations) == 120
    prism = ConvexPolyhedron(0.04 * np.vstack([_regular(200, z=-0.5), _regular(200, z=0.5)]))
    symmetry = prism.symmetry
    assert prism.num_faces == 202 and symmetry.rotation_order == 400 and len(symmetry.face_permutations) == 800
    assert symmetry.face_permutations[0] == tuple(range(202))
    for permutation in symmetry.face_permutations[1:400:37]:  # each maps the facets onto facets alike
        assert sorted(permutation) == list(range(202))
        np.testing.assert_allclose(prism.face_distances[list(permutation)], prism.face_distances, rtol=1e-9)


@pytest.mark.parametrize("solid", CATALOG_POLYHEDRA[:6] + [ConvexPolyhedron(0.05 * SYMMETRIC["antiprism_6"])],
                         ids=lambda s: s.name)
def test_the_nearest_surface_point_is_the_brute_force_one(solid, rng):
    """Inside, on and outside the solid, and on its shrunk copy (the rounded normals' polytope)."""
    scale = np.max(np.linalg.norm(solid.vertices - solid.centroid, axis=1))
    points = solid.centroid + rng.uniform(-1.5, 1.5, (300, 3)) * scale
    points = np.vstack([points, solid.contact_point(solid.random_coordinates(rng, (50,)))])
    solid.rounded_normals(solid.random_coordinates(rng, (1,)), 0.2 * solid.face_distances.min())
    for vertices, normals, offsets, loops, adjacency in (solid._polytope(), *solid._eroded.values()):
        fast = polytope.nearest_on_polytope(points, vertices, normals, offsets, loops, adjacency)
        slow = reference.nearest_on_polytope(points, vertices, normals, offsets, loops)
        np.testing.assert_allclose(np.linalg.norm(fast - points, axis=1), np.linalg.norm(slow - points, axis=1),
                                   rtol=0, atol=1e-12 * scale)
        np.testing.assert_allclose(fast, slow, rtol=0, atol=1e-9 * scale)
