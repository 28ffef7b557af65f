"""Grasp types (Fig 9): the faces contacted, up to the object's symmetry.

Contacts are interchangeable, so a grasp type is first the *multiset* of
faces (sorted). Two multisets that a symmetry of the object maps onto each
other -- a rotation about the centroid, or a reflection where the object has
one -- are the same type. The canonical representative is the
lexicographically smallest sorted image under all the symmetries
(``obj.symmetry.face_permutations``, identity included). A circle has one
face, so every grasp on it has the type ``(0, ..., 0)``.
"""

from __future__ import annotations

import numpy as np


def canonical_grasp_type(obj, faces) -> tuple:
    """The canonical grasp type of contacts on ``faces``: a sorted tuple of face indices.

    Args:
        obj: a planar object (its ``symmetry.face_permutations``).
        faces: (n,) face index of each contact.
    """
    faces = [int(f) for f in np.ravel(faces)]
    images = [tuple(sorted(permutation[f] for f in faces))
              for permutation in obj.symmetry.face_permutations]
    if not images:  # pragma: no cover - every object lists the identity
        return tuple(sorted(faces))
    return min(images)


def canonical_grasp_types(obj, faces) -> list:
    """:func:`canonical_grasp_type` of each row of a (trials, n) array, computed for the distinct
    multisets at once (each symmetry's sorted images against the smallest so far)."""
    n = np.shape(faces)[-1]
    rows = np.sort(np.asarray(faces, dtype=np.int64).reshape(-1, n), axis=1)
    if not len(rows):
        return []
    distinct, inverse = np.unique(rows, axis=0, return_inverse=True)
    best = None
    for permutation in obj.symmetry.face_permutations:
        image = np.sort(np.asarray(permutation, dtype=np.int64)[distinct], axis=1)
        if best is None:
            best = image
            continue
        differ = image != best
        first = np.argmax(differ, axis=1)
        index = np.arange(len(image))
        smaller = differ[index, first] & (image[index, first] < best[index, first])
        best[smaller] = image[smaller]
    if best is None:  # pragma: no cover - every object lists the identity
        best = distinct
    types = [tuple(row) for row in best.tolist()]
    return [types[i] for i in np.ravel(inverse)]


def grasp_type_label(grasp_type) -> str:
    """A compact label of a grasp type: the face indices joined by '-' (e.g. ``"0-2"``)."""
    return "-".join(str(int(f)) for f in grasp_type)


def parse_grasp_type_label(label: str) -> tuple:
    """The inverse of :func:`grasp_type_label`."""
    return tuple(int(part) for part in str(label).split("-") if part != "")
