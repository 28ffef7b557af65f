"""Convex polytopes from points: the hull and its facets, volume and centroid, symmetries and
the nearest surface point (the geometry under :class:`~drake_grasp.geometry.solids.ConvexPolyhedron`).

Float arrays throughout; qhull and k-d trees via ``scipy.spatial``. Every function is
O(N log N) in the number of vertices N (k-d trees, the hull's own adjacency, sorting),
except the symmetry search, which is O(N log N) plus O(N) per symmetry found, so O(N^2)
at worst (a prism over an N/2-gon has 2N symmetries), and the nearest surface point,
which is linear in the facets and edges per query point.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from drake_grasp.geometry.convex_object import Symmetry
from drake_grasp.geometry.polygons import GEOMETRY_TOLERANCE, vertex_array

#: Relative tolerance of the planes of a hull (merging coplanar triangles, points on a plane)
#: and of the symmetry search, times the largest distance of the points from their mean.
PLANE_TOLERANCE = 1e-7


def _size(points) -> float:
    """The largest distance of ``points`` from their mean (the scale of the tolerances)."""
    return float(np.max(np.linalg.norm(points - points.mean(axis=0), axis=1)))


def _unique(values) -> np.ndarray:
    """The distinct integers of ``values``, sorted (as ``np.unique``, by sorting)."""
    values = np.sort(np.asarray(values).ravel())
    return values[np.concatenate([[True], values[1:] != values[:-1]])] if len(values) else values


def _without(values, removed) -> np.ndarray:
    """The distinct integers of ``values`` that are not in the sorted distinct ``removed``, sorted."""
    values = _unique(values)
    if not len(removed):
        return values
    at = np.minimum(np.searchsorted(removed, values), len(removed) - 1)
    return values[removed[at] != values]


def first_of_equal_rows(array) -> np.ndarray:
    """For each row of the 2-D ``array``, the index of the first row equal to it (bit for bit)."""
    array = np.asarray(array)
    if not len(array):
        return np.zeros(0, dtype=int)
    order = np.lexsort(array.T[::-1])
    ordered = array[order]
    starts = np.concatenate([[True], np.any(ordered[1:] != ordered[:-1], axis=1)])
    group = np.cumsum(starts) - 1
    first = np.full(group[-1] + 1, len(array))
    np.minimum.at(first, group, order)
    out = np.empty(len(array), dtype=int)
    out[order] = first[group]
    return out


def _unique_pairs(first, second) -> np.ndarray:
    """The distinct unordered pairs of ``first[k], second[k]``, as (E, 2) rows (smaller first), sorted."""
    low, high = np.minimum(first, second), np.maximum(first, second)
    size = int(high.max()) + 1 if len(high) else 1
    return np.stack(np.divmod(_unique(low.astype(np.int64) * size + high), size), axis=1)


class PolytopeAdjacency(NamedTuple):
    """How a polytope's facets meet: its ``edges`` (E, 2), each once (smaller vertex first, sorted), and per facet
    the edges of its loop ``facet_edges`` (F, m) (indices into ``edges``) and the facets across
    them ``neighbours`` (F, m); a facet of fewer than ``m`` edges is padded with its first edge
    and itself."""

    edges: np.ndarray
    facet_edges: np.ndarray
    neighbours: np.ndarray


def polytope_adjacency(loops) -> PolytopeAdjacency:
    """The :class:`PolytopeAdjacency` of a polytope's facet vertex loops."""
    lengths = np.array([len(loop) for loop in loops])
    facet = np.repeat(np.arange(len(loops)), lengths)
    start = np.concatenate([np.asarray(loop, dtype=int) for loop in loops])
    following = np.arange(len(start)) + 1
    following[np.cumsum(lengths) - 1] -= lengths
    end = start[following]
    edges = _unique_pairs(start, end)
    size = int(start.max()) + 1
    keys = np.minimum(start, end).astype(np.int64) * size + np.maximum(start, end)
    edge = np.searchsorted(edges[:, 0].astype(np.int64) * size + edges[:, 1], keys)
    # The other facet of each edge: edges are shared by two facets.
    order = np.argsort(edge, kind="stable")
    other = facet.copy()
    pair = np.nonzero(edge[order][1:] == edge[order][:-1])[0]
    other[order[pair]], other[order[pair + 1]] = facet[order[pair + 1]], facet[order[pair]]
    width = int(lengths.max())
    column = np.arange(len(start)) - np.repeat(np.cumsum(lengths) - lengths, lengths)
    facet_edges = np.repeat(edge[np.cumsum(lengths) - lengths][:, None], width, axis=1)
    neighbours = np.repeat(np.arange(len(loops))[:, None], width, axis=1)
    facet_edges[facet, column] = edge
    neighbours[facet, column] = other
    return PolytopeAdjacency(edges, facet_edges, neighbours)


def nearest_on_polytope(points, vertices, normals, offsets, loops, adjacency=None):
    """The nearest surface point of a convex polytope to each of ``points`` (..., 3).

    Inside the polytope it is the projection on the nearest facet plane (which lies on that
    facet). Outside, it lies on a facet that faces the point (the point above its plane):
    the candidates are the projections on those facets' planes, kept where they lie on the
    facet (within the planes of the facets across its edges), and the nearest points of
    those facets' edge segments (vertices included); the nearest candidate is the answer.
    ``adjacency`` (:func:`polytope_adjacency` of ``loops``) may be given to save building it.
    Linear in the facets per point.
    """
    points = np.asarray(points, dtype=float)
    flat = points.reshape(-1, 3)
    tolerance = 1e-9 * _size(vertices)
    adjacency = polytope_adjacency(loops) if adjacency is None else adjacency
    heights = flat @ normals.T - offsets  # (k, F)
    closest = np.empty_like(flat)
    for i, (point, height) in enumerate(zip(flat, heights)):
        facing = np.nonzero(height > 0.0)[0]
        if not len(facing):
            nearest = int(np.argmax(height))
            closest[i] = point - height[nearest] * normals[nearest]
            continue
        projections = point - height[facing, None] * normals[facing]
        across = adjacency.neighbours[facing]
        beside = np.einsum("vd,vmd->vm", projections, normals[across]) - offsets[across]
        projections = projections[np.all(beside <= tolerance, axis=1)]
        start, end = (vertices[adjacency.edges[_unique(adjacency.facet_edges[facing]), k]] for k in (0, 1))
        along = end - start
        t = np.clip(np.einsum("ej,ej->e", point - start, along) / (along * along).sum(-1), 0.0, 1.0)
        candidates = np.concatenate([projections, start + t[:, None] * along])
        closest[i] = candidates[np.argmin(np.linalg.norm(candidates - point, axis=1))]
    return closest.reshape(points.shape)


def distinct_points(points, radius: float) -> np.ndarray:
    """The indices of ``points`` kept when each point within ``radius`` of an earlier kept
    point is dropped (the first of every cluster stays), in increasing order."""
    from scipy.spatial import cKDTree

    points = np.asarray(points, dtype=float)
    pairs = cKDTree(points).query_pairs(radius, output_type="ndarray")
    if len(pairs) == 0:
        return np.arange(len(points))
    close = [[] for _ in range(len(points))]
    for i, j in np.sort(pairs, axis=1).tolist():
        close[j].append(i)
    kept = np.ones(len(points), dtype=bool)
    for j in range(len(points)):
        if any(kept[i] for i in close[j]):
            kept[j] = False
    return np.nonzero(kept)[0]


# ----------------------------------------------------------------------------
# The hull and its planes.


class ValidatedPolytope(NamedTuple):
    """A checked convex polytope: its points (every one a vertex), the qhull hull and the merged
    facets (:func:`merged_facets`)."""

    points: np.ndarray
    hull: object
    normals: np.ndarray
    offsets: np.ndarray
    facet_vertices: list


def validated_polytope(vertices) -> ValidatedPolytope:
    """The hull of ``vertices`` (k, 3) and its merged facets, if the vertices make a convex
    polyhedron: at least 4, no two within ``GEOMETRY_TOLERANCE`` (relative) of each other,
    full-dimensional, each a vertex of the hull lying on at least three of its planes.

    Raises:
        ValueError: naming the first problem found.
    """
    from scipy.spatial import ConvexHull, QhullError, cKDTree

    points = vertex_array(vertices, 3)
    centered = points - points.mean(axis=0)
    scale = _size(points)
    if scale == 0.0:
        raise ValueError("vertices are all the same point")
    pairs = cKDTree(points).query_pairs(GEOMETRY_TOLERANCE * scale, output_type="ndarray")
    if len(pairs):
        pairs = np.sort(pairs, axis=1)
        i, j = pairs[np.lexsort((pairs[:, 1], pairs[:, 0]))[0]]
        raise ValueError(f"vertices {i} and {j} are repeated")
    singular = np.linalg.svd(centered, compute_uv=False)
    if singular[-1] <= 1e-7 * singular[0]:
        kind = "collinear" if singular[1] <= 1e-7 * singular[0] else "coplanar"
        raise ValueError(f"vertices are {kind}: the solid is not full-dimensional")
    try:
        hull = ConvexHull(points)
    except QhullError:
        raise ValueError("vertices are degenerate: qhull cannot build a full-dimensional hull") from None
    inside = _without(np.arange(len(points)), _unique(hull.vertices))
    if len(inside):
        raise ValueError(f"vertex {inside[0]} is not a vertex of the convex hull "
                         "(it lies inside the solid or on a face or an edge)")
    normals, offsets, facet_vertices, planes_through = _merged_planes(points, hull, scale)
    # Points that qhull kept as vertices but that lie on a merged face or edge.
    flat = np.nonzero(planes_through < 3)[0]
    if len(flat):
        raise ValueError(f"vertex {flat[0]} is not a vertex of the convex hull "
                         "(it lies on a face or an edge)")
    return ValidatedPolytope(points, hull, normals, offsets, facet_vertices)


def validated_hull(vertices):
    """``(points, hull)`` of :func:`validated_polytope`."""
    polytope = validated_polytope(vertices)
    return polytope.points, polytope.hull


def merged_facets(points, hull):
    """Unit outward normals, offsets and vertex lists of the hull's planes (coplanar triangles merged).

    A triangle joins the first plane (in qhull's order) whose normal lies within
    ``PLANE_TOLERANCE`` of its own and whose offset within ``PLANE_TOLERANCE`` times the
    size; a plane's vertices are those of its triangles and every point within that
    distance of it, counter-clockwise seen from outside.
    """
    normals, offsets, facet_vertices, _ = _merged_planes(points, hull, _size(points))
    return normals, offsets, facet_vertices


def _vertex_neighbours(simplices, count: int):
    """The hull's vertex adjacency (its triangles' edges) as ``(indptr, neighbours)``: the
    neighbours of vertex ``v`` are ``neighbours[indptr[v]:indptr[v + 1]]``."""
    edges = _unique_pairs(simplices.ravel(), simplices[:, [1, 2, 0]].ravel())
    edges = np.concatenate([edges, edges[:, ::-1]])
    edges = edges[np.argsort(edges[:, 0], kind="stable")]
    return np.searchsorted(edges[:, 0], np.arange(count + 1)), edges[:, 1]


def _expand(indptr, neighbours, groups, vertices):
    """Every ``(group, neighbour)`` of the ``(group, vertex)`` pairs."""
    counts = indptr[vertices + 1] - indptr[vertices]
    starts = np.repeat(indptr[vertices], counts)
    within = np.arange(counts.sum()) - np.repeat(np.cumsum(counts) - counts, counts)
    return np.repeat(groups, counts), neighbours[starts + within]


def _merged_planes(points, hull, scale):
    """:func:`merged_facets` and, per point, the number of planes it lies on."""
    from scipy.spatial import cKDTree

    tolerance = PLANE_TOLERANCE * scale
    equations, simplices = hull.equations, hull.simplices
    # Planes: triangle t joins the plane of the earliest representative matching it. Triangles
    # of one plane of qhull's share its equation bit for bit: they join where the first of them does.
    first = first_of_equal_rows(equations)
    distinct = np.nonzero(first == np.arange(len(first)))[0]
    pairs = cKDTree(equations[distinct, :3]).query_pairs(2 * PLANE_TOLERANCE, output_type="ndarray")
    earlier = [[] for _ in range(len(distinct))]
    if len(pairs):
        pairs = np.sort(pairs, axis=1)
        a, b = equations[distinct[pairs[:, 0]]], equations[distinct[pairs[:, 1]]]
        match = ((np.linalg.norm(a[:, :3] - b[:, :3], axis=1) < PLANE_TOLERANCE)
                 & (np.abs(a[:, 3] - b[:, 3]) < PLANE_TOLERANCE * scale))
        for i, j in pairs[match].tolist():
            earlier[j].append(i)
    plane_of_distinct = np.empty(len(distinct), dtype=int)
    representatives = []
    for t in range(len(distinct)):
        joined = [plane_of_distinct[r] for r in earlier[t] if representatives[plane_of_distinct[r]] == distinct[r]]
        if joined:
            plane_of_distinct[t] = min(joined)
        else:
            plane_of_distinct[t] = len(representatives)
            representatives.append(int(distinct[t]))
    plane_of = plane_of_distinct[np.searchsorted(distinct, first)]
    normals = np.array(equations[representatives, :3], dtype=float)
    offsets = np.array(-equations[representatives, 3], dtype=float)
    count = len(representatives)
    # Members: the vertices of each plane's triangles.
    member_keys = _unique(np.repeat(plane_of, 3) * len(points) + simplices.ravel())
    # Points on each plane: the set of vertices within the tolerance of a supporting plane is
    # connected in the hull's graph (a level set of a linear function on a convex polytope),
    # so it is found by walking out from the plane's triangles.
    distance = lambda g, v: np.abs(np.einsum("ij,ij->i", points[v], normals[g]) - offsets[g])
    indptr, neighbours = _vertex_neighbours(simplices, len(points))
    groups, vertices = np.divmod(member_keys, len(points))
    on_keys = [member_keys[distance(groups, vertices) <= tolerance]]
    visited = member_keys
    while len(groups):
        groups, vertices = _expand(indptr, neighbours, groups, vertices)
        keys = _without(groups * len(points) + vertices, visited)
        visited = _unique(np.concatenate([visited, keys]))
        groups, vertices = np.divmod(keys, len(points))
        near = distance(groups, vertices) <= tolerance
        on_keys.append(keys[near])
        groups, vertices = groups[near], vertices[near]
    # Points that are not vertices of the hull (none for validated polytopes) against every plane.
    others = _without(np.arange(len(points)), _unique(hull.vertices))
    if len(others):
        near = np.abs(points[others] @ normals.T - offsets) <= tolerance
        on_keys.append(np.nonzero(near.T)[0] * len(points) + others[np.nonzero(near.T)[1]])
    on_keys = _unique(np.concatenate(on_keys))
    planes_through = np.bincount(on_keys % len(points), minlength=len(points))
    keys = _unique(np.concatenate([member_keys, on_keys]))
    groups, vertices = np.divmod(keys, len(points))
    bounds = np.searchsorted(groups, np.arange(count + 1))
    facet_vertices = _counter_clockwise(points, normals, [vertices[bounds[g]:bounds[g + 1]] for g in range(count)])
    return normals, offsets, facet_vertices, planes_through


def _counter_clockwise(points, normals, indices):
    """Each facet's vertex ``indices`` (increasing) ordered by their angle in (-pi, pi] about the
    facet's vertex mean, counted from its first vertex, counter-clockwise about the outward
    normal (:func:`_facet_loop`).

    Facets of equal size are ordered at once; where two angles are within 1e-9 of each other
    or of the cut at +-pi (a square's opposite corner), the facet is ordered alone by
    :func:`_facet_loop`, so that the loop does not depend on how many facets there are."""
    out = [None] * len(indices)
    sizes = np.array([len(i) for i in indices])
    for size in np.unique(sizes):
        chosen = np.nonzero(sizes == size)[0]
        index = np.array([indices[g] for g in chosen])  # (G, size)
        n = normals[chosen][:, None, :]
        q = points[index]
        center = q.mean(axis=1, keepdims=True)
        a = q[:, :1] - center
        a = a - n * (a * n).sum(-1, keepdims=True)
        a = a / np.linalg.norm(a, axis=-1, keepdims=True)
        b = np.cross(n, a)
        angles = np.arctan2(((q - center) * b).sum(-1), ((q - center) * a).sum(-1))
        order = np.argsort(angles, axis=1)
        ordered = np.take_along_axis(angles, order, axis=1)
        close = ((np.diff(ordered, axis=1) < 1e-9).any(axis=1)
                 | (np.abs(angles) > np.pi - 1e-9).any(axis=1))
        loops = np.take_along_axis(index, order, axis=1).tolist()
        for g, loop, alone in zip(chosen.tolist(), loops, close.tolist()):
            out[g] = _facet_loop(points, normals[g], indices[g]) if alone else loop
    return out


def _facet_loop(points, normal, indices):
    """The vertex ``indices`` of one facet ordered as :func:`_counter_clockwise` says."""
    indices = list(indices)
    q = points[indices]
    center = q.mean(axis=0)
    a = q[0] - center
    a = a - normal * (a @ normal)
    a = a / np.linalg.norm(a)
    b = np.cross(normal, a)
    angles = np.arctan2((q - center) @ b, (q - center) @ a)
    return [indices[i] for i in np.argsort(angles)]


def volume_and_centroid(points, hull):
    """Volume and centroid of the hull: the tetrahedra joining the vertex mean to its triangles,
    summed in qhull's order."""
    interior = points[hull.vertices].mean(axis=0)
    triangles = points[hull.simplices]
    volumes = np.abs(np.linalg.det(triangles - interior)) / 6.0
    centres = triangles[:, 0] + triangles[:, 1] + triangles[:, 2] + interior
    volume = np.cumsum(volumes)[-1]
    moment = np.cumsum(volumes[:, None] * centres / 4.0, axis=0)[-1]
    return volume, moment / volume


def largest_moment_arm(vertices, centroid, normals, loops) -> float:
    """``L = max |r x n|`` over the surface of a polytope (docs/design.md, §3.1.1): the largest
    distance of a facet's vertex from the centroid, tangential to that facet.

    All facets are screened at once; the few within 1e-9 of the largest are computed
    facet by facet, so the value does not depend on how many facets there are.
    """
    lengths = np.array([len(loop) for loop in loops])
    facet = np.repeat(np.arange(len(loops)), lengths)
    q = vertices[np.concatenate(loops)] - centroid
    n = normals[facet]
    tangential = q - np.einsum("ij,ij->i", q, n)[:, None] * n
    screened = np.zeros(len(loops))
    np.maximum.at(screened, facet, np.linalg.norm(tangential, axis=1))

    def arm(j):
        q = vertices[list(loops[j])] - centroid
        return np.linalg.norm(q - np.outer(q @ normals[j], normals[j]), axis=1).max()

    return float(max(arm(j) for j in np.nonzero(screened >= screened.max() * (1 - 1e-9))[0]))


# ----------------------------------------------------------------------------
# Hulls of many points: coplanar triangles within a tolerance, corners of planes, facet widths.


def coplanar_planes(points, hull, tolerance: float):
    """The planes of the hull's triangles with the triangles that are coplanar within
    ``tolerance`` (a distance) merged: ``(normals, offsets, plane of each triangle)``.

    Adjacent triangles are coplanar when the vertex of each that the other lacks lies within
    ``tolerance`` of the other's plane; a connected set of such triangles is one plane when
    every vertex of it lies within ``tolerance`` of the plane of its largest triangle, which
    becomes the plane (a supporting plane of the hull: qhull's equation of that triangle).
    A set that curves away farther (a finely divided cylinder) is grown from its largest
    triangle outwards, a triangle at a time, and the rest again, so that no plane drifts.
    """
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    points = np.asarray(points, dtype=float)
    triangles, neighbours = hull.simplices, hull.neighbors
    normals, offsets = hull.equations[:, :3], -hull.equations[:, 3]
    count = len(triangles)
    corners = points[triangles]
    areas = 0.5 * np.linalg.norm(np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0]), axis=1)
    # neighbours[t, k] is the triangle across the edge opposite vertex triangles[t, k].
    t = np.repeat(np.arange(count), 3)
    u, t_apex = neighbours.ravel(), triangles.ravel()
    once = t < u
    t, u, t_apex = t[once], u[once], t_apex[once]
    u_apex = triangles[u, np.argmax(neighbours[u] == t[:, None], axis=1)]
    height = lambda point, plane: np.abs(np.einsum("ij,ij->i", points[point], normals[plane]) - offsets[plane])
    flat = (height(u_apex, t) <= tolerance) & (height(t_apex, u) <= tolerance)
    graph = coo_matrix((np.ones(np.count_nonzero(flat)), (t[flat], u[flat])), shape=(count, count)).tocsr()
    _, region = connected_components(graph, directed=False)
    # The largest triangle of each region (the first of equal ones) and the region's flatness.
    order = np.lexsort((np.arange(count), -areas, region))
    first = np.concatenate([[True], region[order][1:] != region[order][:-1]])
    seed = np.empty(region.max() + 1, dtype=int)
    seed[region[order][first]] = order[first]
    seed_of = seed[region]
    distance = np.abs(np.einsum("tkj,tj->tk", corners, normals[seed_of]) - offsets[seed_of][:, None]).max(axis=1)
    worst = np.zeros(len(seed))
    np.maximum.at(worst, region, distance)
    plane_of = np.full(count, -1)
    planes = []
    for r in np.nonzero(worst <= tolerance)[0].tolist():
        planes.append(seed[r])
    plane_index = {triangle: index for index, triangle in enumerate(planes)}
    flat_region = worst[region] <= tolerance
    plane_of[flat_region] = [plane_index[s] for s in seed_of[flat_region].tolist()]
    # Regions that curve: grow each plane from its largest triangle over the flat edges.
    curved = np.nonzero(~flat_region)[0]
    if len(curved):
        adjacency = graph + graph.T
        by_area = curved[np.lexsort((curved, -areas[curved]))].tolist()
        for start in by_area:
            if plane_of[start] >= 0:
                continue
            plane_of[start] = len(planes)
            planes.append(start)
            n, d = normals[start], offsets[start]
            stack = [start]
            while stack:
                current = stack.pop()
                for other in adjacency.indices[adjacency.indptr[current]:adjacency.indptr[current + 1]].tolist():
                    if plane_of[other] < 0 and np.all(np.abs(corners[other] @ n - d) <= tolerance):
                        plane_of[other] = plane_of[start]
                        stack.append(other)
    planes = np.asarray(planes, dtype=int)
    return normals[planes].copy(), offsets[planes].copy(), plane_of


def halfspace_corners(normals, offsets, interior, near=None, radius: float | None = None) -> ValidatedPolytope:
    """The convex polytope ``{x : normals x <= offsets}`` from its planes, as a
    :class:`ValidatedPolytope` of its corners.

    Corners where more than three planes meet are found several times: those within
    ``radius`` (default ``1e-8`` of the polytope's size) of an earlier one are dropped.
    Corners within ``1e-9`` of the size of one of the points ``near`` become that point
    exactly, and those corners come first, in the order of ``near``. Corners that are not
    vertices of their hull, or lie on fewer than three of its planes (on an edge or a
    face), are dropped.

    Args:
        normals, offsets: (F, 3) unit outward normals and (F,) offsets of the planes.
        interior: (3,) a point strictly inside every plane.
        near: optional (k, 3) points the corners snap to.
        radius: optional distance below which corners are one.

    Raises:
        ValueError: when the planes bound no solid (qhull fails, or the corners are not finite).
    """
    from scipy.spatial import ConvexHull, HalfspaceIntersection, QhullError, cKDTree

    try:
        corners = HalfspaceIntersection(np.column_stack([normals, -offsets]), np.asarray(interior, float)).intersections
    except QhullError:
        raise ValueError("the planes bound no solid") from None
    if not np.all(np.isfinite(corners)):
        raise ValueError("the planes bound no solid (it is unbounded)")
    size = _size(corners)
    corners = corners[distinct_points(corners, 1e-8 * size if radius is None else radius)]
    if near is not None:
        near = np.asarray(near, dtype=float)
        distance, index = cKDTree(near).query(corners)
        snapped = distance <= 1e-9 * size
        corners[snapped] = near[index[snapped]]
        order = np.lexsort((np.arange(len(corners)), np.where(snapped, index, len(near))))
        corners = corners[order]
    while True:
        try:
            hull = ConvexHull(corners)
        except QhullError:
            raise ValueError("the planes bound no solid (it is flat)") from None
        vertices = _unique(hull.vertices)
        if len(vertices) < len(corners):
            corners = corners[vertices]
            continue
        normals, offsets, facet_vertices, planes_through = _merged_planes(corners, hull, _size(corners))
        if np.all(planes_through >= 3):
            return ValidatedPolytope(corners, hull, normals, offsets, facet_vertices)
        corners = corners[planes_through >= 3]


def facet_widths(points, loops) -> np.ndarray:
    """The width of each convex facet (a loop of vertex indices): the least distance between
    two parallel lines enclosing it, attained with one line through an edge (in the facet's
    plane, whose normal is Newell's)."""
    widths = np.empty(len(loops))
    sizes = np.array([len(loop) for loop in loops])
    for size in np.unique(sizes):
        chosen = np.nonzero(sizes == size)[0]
        q = points[np.array([loops[g] for g in chosen])]  # (G, k, 3)
        q = q - q.mean(axis=1, keepdims=True)
        following = np.roll(q, -1, axis=1)
        normal = np.cross(q, following).sum(axis=1)
        normal /= np.linalg.norm(normal, axis=1, keepdims=True)
        edges = following - q
        # In-plane unit perpendicular of each edge; the height of vertex j over edge i's line.
        across = np.cross(normal[:, None, :], edges)
        across /= np.linalg.norm(across, axis=-1, keepdims=True)
        heights = np.einsum("gid,gjd->gij", across, q) - (across * q).sum(-1)[..., None]
        widths[chosen] = np.abs(heights).max(axis=2).min(axis=1)
    return widths


# ----------------------------------------------------------------------------
# Symmetries.


def _frames(x, y, sign):
    """Right-handed (sign +1) or left-handed (-1) orthonormal frames (..., 3, 3), columns
    ``x / |x|``, the part of ``y`` orthogonal to it, and their cross product times ``sign``."""
    e1 = x / np.linalg.norm(x, axis=-1, keepdims=True)
    e2 = y - e1 * (e1 * y).sum(-1, keepdims=True)
    e2 = e2 / np.linalg.norm(e2, axis=-1, keepdims=True)
    e3 = np.asarray(sign, dtype=float)[..., None] * np.cross(e1, e2)
    return np.stack([e1, e2, e3], axis=-1)


def polyhedron_symmetry(q, normals) -> Symmetry:
    """Rotations (and reflections) about the centroid mapping the vertex set onto itself.

    ``q`` (N, 3) are the vertices relative to the centroid, ``normals`` (F, 3) the facets'.
    A symmetry is fixed by the images of two vertices: ``a``, the farthest from the
    centroid, and ``b``, the farthest from the line through ``a``; each pair ``(i, j)`` of
    vertices at the same distances as ``a`` and ``b`` and with ``q_i . q_j = a . b``, and
    each handedness, gives the orthogonal map sending ``a, b`` to ``q_i, q_j``. It is a
    symmetry when it maps every vertex to a vertex within ``PLANE_TOLERANCE`` times the
    size and the facet normals onto the facet normals. The pairs are tried in order and
    the symmetries are listed as found, rotations first (the identity first), then
    reflections, each face permutation once.

    Speed: a symmetry maps ``a`` to a vertex whose distances to its nearest vertices are
    ``a``'s, so only such vertices are tried (when no two vertices are within four times
    the tolerance); a candidate map is checked first on a few vertices; and the maps that
    compose symmetries already found are known without a check (the symmetries form a
    group: its elements are keyed by the images of ``a`` and ``b`` and the handedness).
    """
    from scipy.spatial import cKDTree

    q = np.asarray(q, dtype=float)
    normals = np.asarray(normals, dtype=float)
    count, faces = len(q), len(normals)
    scale = float(np.max(np.linalg.norm(q, axis=1)))
    tolerance = PLANE_TOLERANCE * scale
    norms = np.linalg.norm(q, axis=1)
    a_index = int(np.argmax(norms))
    a = q[a_index]
    b_index = int(np.argmax(np.linalg.norm(np.cross(q, a), axis=1)))
    b = q[b_index]
    tree, normal_tree = cKDTree(q), cKDTree(normals)
    first = np.nonzero(np.abs(norms - norms[a_index]) <= tolerance)[0]
    second = np.nonzero(np.abs(norms - norms[b_index]) <= tolerance)[0]
    neighbourhood, _ = tree.query(q, k=min(count, 9))
    if neighbourhood[:, 1].min() > 4 * tolerance:
        alike = lambda indices, index: indices[np.all(
            np.abs(neighbourhood[indices] - neighbourhood[index]) <= 4 * tolerance, axis=1)]
        first, second = alike(first, a_index), alike(second, b_index)
    # Candidate (i, j) pairs in increasing order, each with both handednesses.
    pairs, block = [], max(1, 1_000_000 // max(1, len(second)))
    for start in range(0, len(first), block):
        rows = first[start:start + block]
        angle = np.abs(q[rows] @ q[second].T - a @ b) <= tolerance * scale
        pairs += [(i, j) for i, row in zip(rows.tolist(), angle) for j in second[row].tolist() if i != j]
    if not pairs:  # pragma: no cover - the identity is always a candidate
        pairs = [(a_index, b_index)]
    pairs = np.asarray(pairs, dtype=int)
    sign = np.tile([1.0, -1.0], len(pairs))
    i_of, j_of = np.repeat(pairs[:, 0], 2), np.repeat(pairs[:, 1], 2)
    maps = _frames(q[i_of], q[j_of], sign) @ _frames(a, b, 1.0).T  # (2P, 3, 3)
    witnesses = _unique([a_index, b_index, *np.argmax(q, axis=0), *np.argmin(q, axis=0)])
    distances, _ = tree.query(np.einsum("cij,wj->cwi", maps, q[witnesses]))
    plausible = np.nonzero(distances.max(axis=1) <= tolerance)[0]

    identity = (np.arange(count), np.arange(faces), 1.0)
    group = {(a_index, b_index, 1.0): identity}
    generators = []
    rotations, reflections, seen = [], [], set()
    for c in plausible.tolist():
        key = (int(i_of[c]), int(j_of[c]), float(sign[c]))
        element = group.get(key)
        if element is None:
            element = _checked_symmetry(maps[c], q, normals, tree, normal_tree, tolerance, sign[c])
            if element is None:
                continue
            if len(_unique(element[0])) == count:  # a permutation of the vertices: compose it
                generators.append(element)
                _close(group, generators, a_index, b_index)
        permutation = tuple(element[1].tolist())
        if permutation not in seen:
            seen.add(permutation)
            (rotations if key[2] > 0 else reflections).append(permutation)
    identity_faces = tuple(range(faces))
    rotations.sort(key=lambda p: p != identity_faces)
    return Symmetry(rotation_order=len(rotations), has_reflection=bool(reflections),
                    face_permutations=tuple(rotations) + tuple(reflections))


def _checked_symmetry(rotation, q, normals, tree, normal_tree, tolerance, handedness):
    """``(vertex permutation, face permutation, handedness)`` of the orthogonal map ``rotation``
    if it maps every vertex within ``tolerance`` of a vertex and the normals onto the normals."""
    distances, image = tree.query(q @ rotation.T)
    if distances.max() > tolerance:
        return None
    _, faces = normal_tree.query(normals @ rotation.T)
    if len(_unique(faces)) != len(normals):
        return None
    return image, faces, float(handedness)


def _close(group, generators, a_index, b_index) -> None:
    """Add to ``group`` (a dict of symmetries closed under the earlier generators, keyed by the
    images of vertices ``a`` and ``b`` and the handedness) every composition with the newest of
    the ``generators`` (vertex and face permutations, handedness)."""
    queue = list(group.values())
    while queue:
        vertices, faces, handedness = queue.pop()
        for g_vertices, g_faces, g_handedness in generators:
            image = vertices[g_vertices]
            key = (int(image[a_index]), int(image[b_index]), handedness * g_handedness)
            if key not in group:
                group[key] = (image, faces[g_faces], key[2])
                queue.append(group[key])
