"""The polytope functions as they were first written (brute force: every pair of vertices, every
plane against every point, every rotation against every vertex): the oracle that the fast
versions of :mod:`drake_grasp.geometry.polytope` are tested against on small polyhedra.
"""

from __future__ import annotations

import itertools

import numpy as np

from drake_grasp.geometry.convex_object import Symmetry
from drake_grasp.geometry.polygons import GEOMETRY_TOLERANCE, vertex_array


def validated_hull(vertices):
    from scipy.spatial import ConvexHull, QhullError

    points = vertex_array(vertices, 3)
    k = len(points)
    centered = points - points.mean(axis=0)
    scale = float(np.max(np.linalg.norm(centered, axis=1)))
    if scale == 0.0:
        raise ValueError("vertices are all the same point")
    tolerance = GEOMETRY_TOLERANCE * scale
    distances = np.linalg.norm(points[:, None, :] - points[None, :, :], axis=2)
    for i, j in zip(*np.nonzero(np.triu(distances <= tolerance, 1))):
        raise ValueError(f"vertices {i} and {j} are repeated")
    singular = np.linalg.svd(centered, compute_uv=False)
    if singular[-1] <= 1e-7 * singular[0]:
        kind = "collinear" if singular[1] <= 1e-7 * singular[0] else "coplanar"
        raise ValueError(f"vertices are {kind}: the solid is not full-dimensional")
    try:
        hull = ConvexHull(points)
    except QhullError:
        raise ValueError("vertices are degenerate: qhull cannot build a full-dimensional hull") from None
    on_hull = set(int(v) for v in hull.vertices)
    for j in range(k):
        if j not in on_hull:
            raise ValueError(f"vertex {j} is not a vertex of the convex hull "
                             "(it lies inside the solid or on a face or an edge)")
    # Points that qhull kept as vertices but that lie on a merged face or edge.
    normals, offsets, facet_vertices = merged_facets(points, hull)
    for j in range(k):
        planes = np.abs(normals @ points[j] - offsets) <= 1e-7 * scale
        if np.count_nonzero(planes) < 3:
            raise ValueError(f"vertex {j} is not a vertex of the convex hull "
                             "(it lies on a face or an edge)")
    return points, hull


def merged_facets(points, hull):
    """Unit outward normals, offsets and vertex lists of the hull's planes (coplanar triangles merged)."""
    scale = float(np.max(np.linalg.norm(points - points.mean(axis=0), axis=1)))
    normals, offsets, members = [], [], []
    for equation, simplex in zip(hull.equations, hull.simplices):
        normal, offset = equation[:3], -equation[3]
        for index, (other, other_offset) in enumerate(zip(normals, offsets)):
            if np.linalg.norm(other - normal) < 1e-7 and abs(other_offset - offset) < 1e-7 * scale:
                members[index].update(int(v) for v in simplex)
                break
        else:
            normals.append(np.asarray(normal, dtype=float))
            offsets.append(float(offset))
            members.append(set(int(v) for v in simplex))
    # Also attach any point lying on a plane (a vertex in a face shared by several triangles).
    normals, offsets = np.array(normals), np.array(offsets)
    facet_vertices = []
    for normal, offset, indices in zip(normals, offsets, members):
        on_plane = np.nonzero(np.abs(points @ normal - offset) <= 1e-7 * scale)[0]
        indices = sorted(set(indices) | set(int(v) for v in on_plane))
        q = points[indices]
        center = q.mean(axis=0)
        a = q[0] - center
        a = a - normal * (a @ normal)
        a = a / np.linalg.norm(a)
        b = np.cross(normal, a)
        angles = np.arctan2((q - center) @ b, (q - center) @ a)
        facet_vertices.append([indices[i] for i in np.argsort(angles)])
    return normals, offsets, facet_vertices


def volume_and_centroid(points, hull):
    interior = points[hull.vertices].mean(axis=0)
    volume, moment = 0.0, np.zeros(3)
    for simplex in hull.simplices:
        a, b, c = points[simplex]
        v = abs(np.linalg.det(np.stack([a - interior, b - interior, c - interior]))) / 6.0
        volume += v
        moment += v * (a + b + c + interior) / 4.0
    return volume, moment / volume


def _rotation_between(a, b, a2, b2, handedness):
    """The orthogonal map sending the frame of (a, b) to that of (a2, b2) (reflected if -1)."""
    def frame(x, y, sign):
        e1 = x / np.linalg.norm(x)
        e2 = y - e1 * (e1 @ y)
        e2 = e2 / np.linalg.norm(e2)
        return np.column_stack([e1, e2, sign * np.cross(e1, e2)])

    return frame(a2, b2, handedness) @ frame(a, b, 1.0).T


def polyhedron_symmetry(q, normals) -> Symmetry:
    """Rotations (and reflections) about the centroid mapping the vertex set onto itself."""
    scale = float(np.max(np.linalg.norm(q, axis=1)))
    tolerance = 1e-7 * scale
    norms = np.linalg.norm(q, axis=1)
    a_index = int(np.argmax(norms))
    a = q[a_index]
    cross = np.linalg.norm(np.cross(q, a), axis=1)
    b_index = int(np.argmax(cross))
    b = q[b_index]
    rotations, reflections = [], []
    for i, j in itertools.product(range(len(q)), repeat=2):
        if i == j or abs(norms[i] - norms[a_index]) > tolerance or abs(norms[j] - norms[b_index]) > tolerance:
            continue
        if abs(q[i] @ q[j] - a @ b) > tolerance * scale:
            continue
        for handedness in (1.0, -1.0):
            R = _rotation_between(a, b, q[i], q[j], handedness)
            mapped = q @ R.T
            distances = np.linalg.norm(mapped[:, None, :] - q[None, :, :], axis=2)
            if not np.all(distances.min(axis=1) <= tolerance):
                continue
            image = normals @ R.T
            permutation = tuple(int(np.argmin(np.linalg.norm(normals - n, axis=1))) for n in image)
            if sorted(permutation) != list(range(len(normals))):
                continue
            target = rotations if handedness > 0 else reflections
            if permutation not in target:
                target.append(permutation)
    identity = tuple(range(len(normals)))
    rotations.sort(key=lambda p: p != identity)
    return Symmetry(rotation_order=len(rotations), has_reflection=bool(reflections),
                    face_permutations=tuple(rotations) + tuple(reflections))


def moment_arm(vertices, centroid, normals, loops):
    """The largest tangential distance of a facet's vertices from the centroid, facet by facet."""
    arms = []
    for j, indices in enumerate(loops):
        q = vertices[list(indices)] - centroid
        tangential = q - np.outer(q @ normals[j], normals[j])
        arms.append(np.linalg.norm(tangential, axis=1).max())
    return float(max(arms))


def distinct_corners(corners):
    """Corners of a halfspace intersection, one per point (the first of any within 1e-9 of the size)."""
    scale = float(np.max(np.linalg.norm(corners, axis=1)))
    kept = []
    for corner in corners:
        if all(np.linalg.norm(corner - other) > 1e-9 * scale for other in kept):
            kept.append(corner)
    return np.asarray(kept)


def nearest_on_polytope(points, vertices, normals, offsets, loops):
    """The nearest surface point of a convex polytope to each of ``points`` (..., 3).

    Candidates: the projection on every facet plane (kept where it lies in the
    polytope, i.e. on that facet) and the nearest point of every edge segment
    (the vertices included); the nearest candidate is the answer, for points
    inside the polytope as well as outside.
    """
    points = np.asarray(points, dtype=float)
    flat = points.reshape(-1, 3)
    scale = float(np.max(np.linalg.norm(vertices - vertices.mean(axis=0), axis=1)))
    heights = flat @ normals.T - offsets  # (k, F)
    projections = flat[:, None, :] - heights[..., None] * normals[None]  # (k, F, 3)
    on_facet = np.all(projections @ normals.T - offsets <= 1e-9 * scale, axis=-1)
    edges = sorted({tuple(sorted((loop[i], loop[(i + 1) % len(loop)]))) for loop in loops
                    for i in range(len(loop))})
    start, end = vertices[[a for a, _ in edges]], vertices[[b for _, b in edges]]
    along = end - start
    t = np.clip(np.einsum("kej,ej->ke", flat[:, None, :] - start[None], along) / (along * along).sum(-1),
                0.0, 1.0)
    candidates = np.concatenate([projections, start[None] + t[..., None] * along[None]], axis=1)
    distance = np.linalg.norm(flat[:, None, :] - candidates, axis=-1)
    distance[:, :len(normals)][~on_facet] = np.inf
    closest = candidates[np.arange(len(flat)), np.argmin(distance, axis=1)]
    return closest.reshape(points.shape)
