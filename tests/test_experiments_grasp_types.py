"""Grasp types (Fig 9): faces contacted, canonical under rotations and reflections."""

import numpy as np
import pytest

from drake_grasp.experiments.grasp_types import (
    canonical_grasp_type,
    canonical_grasp_types,
    grasp_type_label,
    parse_grasp_type_label,
)
from drake_grasp.geometry.catalog import catalog, get_object


def test_square_opposite_pairs_are_one_type_and_adjacent_pairs_another():
    square = get_object("square")
    assert canonical_grasp_type(square, [0, 2]) == canonical_grasp_type(square, [3, 1])
    assert canonical_grasp_type(square, [0, 1]) == canonical_grasp_type(square, [2, 3])
    assert canonical_grasp_type(square, [0, 1]) != canonical_grasp_type(square, [0, 2])


def test_contacts_are_interchangeable():
    hexagon = get_object("irregular_hexagon")
    assert canonical_grasp_type(hexagon, [4, 1, 2]) == canonical_grasp_type(hexagon, [2, 4, 1]) == (1, 2, 4)


def test_an_object_without_symmetry_keeps_every_face_assignment_distinct():
    pentagon = get_object("irregular_pentagon")
    assert pentagon.symmetry.face_permutations == (tuple(range(5)),)
    assert canonical_grasp_type(pentagon, [0, 2]) != canonical_grasp_type(pentagon, [1, 3])


def test_rectangle_long_and_short_face_pairs_differ():
    rectangle = get_object("rectangle")  # faces 0, 2 short (x = +-a), 1, 3 long
    assert canonical_grasp_type(rectangle, [0, 2]) != canonical_grasp_type(rectangle, [1, 3])
    # A reflection maps (0, 1) onto (1, 2): both are a short and a long face.
    assert canonical_grasp_type(rectangle, [0, 1]) == canonical_grasp_type(rectangle, [1, 2])


def test_trapezoid_reflection_identifies_the_two_slanted_faces():
    trapezoid = get_object("trapezoid")
    assert trapezoid.symmetry.rotation_order == 1 and trapezoid.symmetry.has_reflection
    reflection = trapezoid.symmetry.face_permutations[1]
    face = next(f for f in range(4) if reflection[f] != f)
    assert canonical_grasp_type(trapezoid, [face]) == canonical_grasp_type(trapezoid, [reflection[face]])
    fixed = [f for f in range(4) if reflection[f] == f]
    assert canonical_grasp_type(trapezoid, [fixed[0]]) != canonical_grasp_type(trapezoid, [fixed[1]])


def test_every_grasp_on_the_circle_is_the_same_type():
    circle = get_object("circle")
    assert canonical_grasp_types(circle, np.zeros((5, 3), dtype=int)) == [(0, 0, 0)] * 5


@pytest.mark.parametrize("obj", catalog(), ids=lambda o: o.name)
def test_the_canonical_type_is_invariant_under_every_symmetry(obj, rng):
    for _ in range(20):
        n = int(rng.integers(1, 5))
        faces = rng.integers(0, obj.num_faces, n)
        canonical = canonical_grasp_type(obj, faces)
        assert list(canonical) == sorted(canonical)
        for permutation in obj.symmetry.face_permutations:
            assert canonical_grasp_type(obj, [permutation[f] for f in faces]) == canonical
        # It is one of the images of the faces.
        images = {tuple(sorted(p[f] for f in faces)) for p in obj.symmetry.face_permutations}
        assert canonical in images


def test_regular_polygon_type_counts():
    # Pairs of faces of a regular m-gon up to rotation and reflection: one per
    # separation 0..floor(m/2).
    for name, faces in (("regular_triangle", 3), ("square", 4), ("regular_pentagon", 5), ("regular_hexagon", 6)):
        obj = get_object(name)
        types = {canonical_grasp_type(obj, [a, b]) for a in range(faces) for b in range(faces)}
        assert len(types) == faces // 2 + 1


def test_labels_round_trip():
    assert grasp_type_label((0, 2, 2)) == "0-2-2"
    assert parse_grasp_type_label("0-2-2") == (0, 2, 2)
