"""Hypothesis strategies shared by the property tests: random convex polygons and polyhedra
(near-degenerate ones included: slivers, nearly collinear vertices, huge and tiny scales),
random contacts and task wrenches, and the exhaustive polygon symmetry search they are
checked against."""

import math

import numpy as np
from hypothesis import strategies as st

#: The scales (m) of the random objects: 10**k for k in this range, far beyond any real object.
SCALE_EXPONENTS = (-30.0, 30.0)


def _log_uniform(low_exponent, high_exponent):
    return st.floats(low_exponent, high_exponent).map(lambda k: 10.0 ** k)


@st.composite
def polygon_vertices(draw, max_vertices: int = 12):
    """The (m, 2) vertices of a convex polygon: points at random angles on an ellipse (down to a
    sliver of aspect 1e-6), turned, scaled by 10**k (k in :data:`SCALE_EXPONENTS`) and moved off
    the origin; sometimes with an extra vertex pushed out of an edge by a tiny fraction of it
    (nearly collinear vertices). The validation may refuse some (that is a property too)."""
    m = draw(st.integers(3, max_vertices))
    gaps = np.array(draw(st.lists(st.floats(0.05, 1.0), min_size=m, max_size=m)))
    angles = np.cumsum(gaps / gaps.sum()) * 2.0 * math.pi + draw(st.floats(0.0, 2.0 * math.pi))
    aspect = draw(st.one_of(st.just(1.0), _log_uniform(-6.0, 0.0)))
    points = np.stack([np.cos(angles), aspect * np.sin(angles)], axis=-1)
    if draw(st.booleans()):  # nearly collinear: a vertex just outside the midpoint of an edge
        j = draw(st.integers(0, m - 1))
        a, b = points[j], points[(j + 1) % m]
        edge = b - a
        outward = np.array([edge[1], -edge[0]])  # the polygon is counter-clockwise
        bulge = draw(_log_uniform(-10.0, -2.0))
        points = np.insert(points, j + 1, 0.5 * (a + b) + bulge * outward, axis=0)
    turn = draw(st.floats(0.0, 2.0 * math.pi))
    rotation = np.array([[math.cos(turn), -math.sin(turn)], [math.sin(turn), math.cos(turn)]])
    scale = draw(_log_uniform(*SCALE_EXPONENTS))
    offset = np.array(draw(st.tuples(st.floats(-1.0, 1.0), st.floats(-1.0, 1.0))))
    points = (points @ rotation.T + offset) * scale
    if draw(st.booleans()):
        points = points[::-1]  # clockwise input is accepted too
    return points


@st.composite
def polyhedron_vertices(draw, max_vertices: int = 10):
    """The (k, 3) vertices of a convex polyhedron: points at random directions on an ellipsoid
    (axes down to 1e-3 of the longest), scaled by 10**k and moved off the origin."""
    k = draw(st.integers(4, max_vertices))
    directions = np.array(draw(st.lists(st.tuples(*(st.floats(-1.0, 1.0),) * 3), min_size=k, max_size=k)))
    norms = np.linalg.norm(directions, axis=1)
    directions = directions[norms > 0.1] / norms[norms > 0.1, None]
    axes = np.array([1.0, draw(_log_uniform(-3.0, 0.0)), draw(_log_uniform(-3.0, 0.0))])
    scale = draw(_log_uniform(*SCALE_EXPONENTS))
    offset = np.array(draw(st.tuples(*(st.floats(-1.0, 1.0),) * 3)))
    return (directions * axes + offset) * scale


def build(make, vertices):
    """``make(vertices)``, or None when the validation refuses them with a ValueError."""
    try:
        return make(vertices)
    except ValueError:
        return None


@st.composite
def contacts(draw, coordinate_dim: int, max_contacts: int = 4):
    """Float contact coordinates (n, d): theta in [0, 2 pi), phi in [-pi/2, pi/2] for solids."""
    n = draw(st.integers(1, max_contacts))
    theta = draw(st.lists(st.floats(0.0, 2.0 * math.pi, exclude_max=True), min_size=n, max_size=n))
    if coordinate_dim == 1:
        return np.array(theta)[:, None]
    phi = draw(st.lists(st.floats(-math.pi / 2, math.pi / 2), min_size=n, max_size=n))
    return np.stack([theta, phi], axis=-1)


def task_wrenches(wrench_dim: int):
    """Task biases ``t`` (Eq 10): zero or elements in [-1, 1]."""
    return st.one_of(st.just(np.zeros(wrench_dim)),
                     st.lists(st.floats(-1.0, 1.0), min_size=wrench_dim, max_size=wrench_dim).map(np.array))


def sufficiency_bound(t, wrench_dim: int) -> float:
    """The largest epsilon_S of normalized contacts (unit forces, moments of norm at most 1):
    ``(|t_f| + 1)^2 + (|t_m| + 1)^2``."""
    forces = 2 if wrench_dim == 3 else 3  # (f_x, f_y, m_z) or (f, m)
    return (np.linalg.norm(t[:forces]) + 1.0) ** 2 + (np.linalg.norm(t[forces:]) + 1.0) ** 2


def brute_force_polygon_symmetry(q):
    """The symmetries of the polygon ``q`` (vertices about the centroid) by exhaustive search:
    every rotation and reflection taking vertex 0 to a vertex, matched as point sets by nearest
    neighbours (the search the package replaced; O(m^3))."""
    from drake_grasp.geometry.convex_object import Symmetry

    m = len(q)
    tolerance = 1e-7 * float(np.max(np.linalg.norm(q, axis=1)))
    angles = np.arctan2(q[:, 1], q[:, 0])

    def same_point_set(points):
        distances = np.linalg.norm(points[:, None, :] - q[None, :, :], axis=2)
        sigma = np.argmin(distances, axis=1)
        if np.all(distances[np.arange(m), sigma] <= tolerance) and len(set(sigma)) == m:
            return sigma
        return None

    def face_permutation(sigma):
        faces = {frozenset((j, (j + 1) % m)): j for j in range(m)}
        return tuple(faces[frozenset((int(sigma[j]), int(sigma[(j + 1) % m])))] for j in range(m))

    rotations, reflections = [], []
    for j in range(m):
        rotation = angles[j] - angles[0]
        c, s = math.cos(rotation), math.sin(rotation)
        sigma = same_point_set(q @ np.array([[c, s], [-s, c]]))
        if sigma is not None:
            rotations.append(face_permutation(sigma))
        axis = 0.5 * (angles[j] + angles[0])
        for double_axis in (2 * axis, 2 * axis + math.pi):
            c2, s2 = math.cos(double_axis), math.sin(double_axis)
            sigma = same_point_set(q @ np.array([[c2, s2], [s2, -c2]]))
            if sigma is not None and face_permutation(sigma) not in reflections:
                reflections.append(face_permutation(sigma))
    identity = tuple(range(m))
    rotations.sort(key=lambda p: p != identity)
    return Symmetry(rotation_order=len(rotations), has_reflection=bool(reflections),
                    face_permutations=tuple(rotations) + tuple(reflections))


@st.composite
def symmetric_polygon_vertices(draw):
    """Vertices of a polygon with a chosen symmetry: a pattern of 1-3 vertices (radii in
    [0.9, 1], mirrored or not) repeated ``order`` times about the origin, turned and scaled,
    sometimes with one vertex moved by a tiny fraction of the size (near the symmetry
    tolerance, 1e-7)."""
    order = draw(st.integers(1, 6))
    pattern = draw(st.integers(1, 3))
    sector = 2.0 * math.pi / order
    if draw(st.booleans()):  # mirrored pattern: a reflection symmetry
        half = sorted(draw(st.lists(st.floats(0.05, 0.45), min_size=pattern, max_size=pattern, unique=True)))
        offsets = [x * sector for x in half] + [(1.0 - x) * sector for x in reversed(half)]
        radii = draw(st.lists(st.floats(0.9, 1.0), min_size=pattern, max_size=pattern))
        radii = radii + radii[::-1]
    else:
        cuts = sorted(draw(st.lists(st.floats(0.02, 0.98), min_size=pattern, max_size=pattern, unique=True)))
        offsets = [x * sector for x in cuts]
        radii = draw(st.lists(st.floats(0.9, 1.0), min_size=pattern, max_size=pattern))
    angles = np.concatenate([np.asarray(offsets) + k * sector for k in range(order)])
    radius = np.tile(radii, order)
    points = np.stack([radius * np.cos(angles), radius * np.sin(angles)], axis=-1)
    if draw(st.booleans()):
        j = draw(st.integers(0, len(points) - 1))
        points[j] *= 1.0 + draw(st.sampled_from([1e-9, 3e-8, 1e-7, 3e-7, 1e-5]))
    turn = draw(st.floats(0.0, 2.0 * math.pi))
    rotation = np.array([[math.cos(turn), -math.sin(turn)], [math.sin(turn), math.cos(turn)]])
    return points @ rotation.T * draw(_log_uniform(-3.0, 3.0))
