"""Standard grasp measures, to judge a contact configuration by more than the
paper's sufficiency metric (math core; float arrays; any wrench dimension).

* :func:`frictionless_equilibrium` -- is a strictly positive combination of
  the (frictionless, normal-force) contact wrenches zero? A linear program
  (``scipy.optimize.linprog``, HiGHS).
* :func:`force_closure_quality` -- force closure with Coulomb friction and
  the Ferrari--Canny L1 quality: the radius of the largest origin-centred
  ball inside the convex hull of the primitive contact wrenches (the edges of
  polyhedral friction cones; qhull via ``scipy.spatial.ConvexHull``).
* :func:`best_facet_residual` / :func:`best_residual` -- the smallest
  sufficiency metric (Eq 10) any contact configuration can reach, by an
  exhaustive search over the assignments of contacts to faces. On a facet
  the wrench is affine in the surface coordinate (Eq 25), so for each
  assignment the best residual is a bounded linear least-squares problem
  over the surface coordinates within the face extents
  (``scipy.optimize.lsq_linear``).

Wrenches are the normalized wrenches of the rest of the package (docs/design.md):
forces are unit inward normals, moments ``(r x f) / L``; a wrench is a row of
``m`` elements (``m = 3``: ``f_x, f_y, m_z``; ``m = 6``: ``f, m``). Nothing
here is specific to the plane except :func:`best_residual`, which enumerates
the faces of a planar object.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field

import numpy as np

from drake_grasp.base.wrench import contact_wrench, facet_surface_coordinate, facet_wrench

#: Largest element of the net wrench ``sum_i lambda_i w_i`` (weights summing
#: to one) still counted as zero. With equal weights this net wrench is the
#: residual of Eq 10 (``-rho`` for ``t = 0``), so 1e-2 corresponds to
#: ``epsilon_S`` of order 1e-4, the threshold of :data:`RESIDUAL_TOLERANCE`.
EQUILIBRIUM_TOLERANCE = 1e-2

#: "Strictly positive": every contact carries at least this fraction of an
#: equal share ``1/n`` of the total normal force.
MINIMUM_SHARE = 0.1

#: Default Coulomb friction coefficient of :func:`force_closure_quality`.
DEFAULT_FRICTION = 0.5

#: Edges of the polyhedral friction cone in space (the planar cone has 2, exactly).
DEFAULT_CONE_EDGES = 8

#: A trial "reaches the best residual" when its epsilon_S is within this of it.
RESIDUAL_TOLERANCE = 1e-4


def reaches_best_residual(epsilon, best):
    """Whether ``epsilon_S`` (Eq 10; a float or an array) lies within :data:`RESIDUAL_TOLERANCE` of the
    best residual ``best`` (:func:`best_residual`): a bool, or a bool array of ``epsilon``'s shape."""
    reached = np.asarray(epsilon) <= best + RESIDUAL_TOLERANCE
    return bool(reached) if reached.ndim == 0 else reached


# ----------------------------------------------------------------------------
# Frictionless equilibrium.


@dataclass(frozen=True)
class EquilibriumResult:
    """Outcome of :func:`frictionless_equilibrium`.

    Attributes:
        equilibrium: a combination with every weight at least
            ``minimum_share / n`` (weights summing to one) has a net wrench
            whose largest element is at most the tolerance.
        net_wrench: that smallest largest element, ``min ||W lambda||_inf``.
        weights: (n,) the minimizing weights.
    """

    equilibrium: bool
    net_wrench: float
    weights: np.ndarray


def frictionless_equilibrium(wrenches, tolerance: float = EQUILIBRIUM_TOLERANCE,
                             minimum_share: float = MINIMUM_SHARE) -> EquilibriumResult:
    """Whether a strictly positive combination of the contact wrenches is zero.

    Solves the linear program
    ``min s  s.t.  -s <= (sum_i lambda_i w_i)_j <= s,  sum_i lambda_i = 1,
    lambda_i >= minimum_share / n``: the frictionless contacts can hold the
    object in equilibrium, pressing with every finger, when ``s* <= tolerance``.
    A contact that must carry no force for the others to balance (three
    contacts on a square: two opposite, one alone) is forced to carry a share
    and leaves a net wrench of that share, far above the tolerance.

    Args:
        wrenches: (n, m) contact wrenches (rows), float.
        tolerance: largest net-wrench element counted as zero.
        minimum_share: lower bound on each weight, in units of ``1/n``
            (0 < minimum_share <= 1).

    Raises:
        ValueError: for an empty or non-finite wrench array or a bad share.
    """
    from scipy.optimize import linprog

    W = _wrench_rows(wrenches)
    n, m = W.shape
    if not 0.0 < minimum_share <= 1.0:
        raise ValueError(f"minimum_share must lie in (0, 1], got {minimum_share}")
    # Variables (lambda_1..lambda_n, s); minimize s.
    cost = np.zeros(n + 1)
    cost[-1] = 1.0
    upper = np.hstack([W.T, -np.ones((m, 1))])  # W lambda - s <= 0
    lower = np.hstack([-W.T, -np.ones((m, 1))])  # -W lambda - s <= 0
    a_ub = np.vstack([upper, lower])
    b_ub = np.zeros(2 * m)
    a_eq = np.hstack([np.ones((1, n)), np.zeros((1, 1))])
    bounds = [(minimum_share / n, None)] * n + [(0.0, None)]
    solution = linprog(cost, A_ub=a_ub, b_ub=b_ub, A_eq=a_eq, b_eq=[1.0], bounds=bounds,
                       method="highs")
    if solution.status != 0:  # pragma: no cover - the program is always feasible and bounded
        raise RuntimeError(f"equilibrium linear program failed: {solution.message}")
    weights = solution.x[:n]
    net = float(np.max(np.abs(W.T @ weights)))
    return EquilibriumResult(bool(net <= tolerance), net, weights)


def _wrench_rows(wrenches) -> np.ndarray:
    W = np.asarray(wrenches, dtype=float)
    if W.ndim != 2 or W.shape[0] < 1 or W.shape[1] < 1:
        raise ValueError(f"wrenches must be an (n, m) array with n >= 1, got shape {W.shape}")
    if not np.all(np.isfinite(W)):
        raise ValueError("wrenches must be finite")
    return W


# ----------------------------------------------------------------------------
# Force closure with Coulomb friction and the Ferrari-Canny quality.


@dataclass(frozen=True)
class ForceClosureResult:
    """Outcome of :func:`force_closure_quality`.

    Attributes:
        force_closure: the primitive wrenches positively span the wrench
            space (the origin is strictly inside their convex hull).
        quality: Ferrari--Canny L1 quality: distance from the origin to the
            nearest facet of the hull when inside, 0 otherwise.
        primitive_wrenches: (n k, m) the wrenches of the friction-cone edges.
    """

    force_closure: bool
    quality: float
    primitive_wrenches: np.ndarray = field(repr=False)


def friction_cone_edges(normals, friction: float = DEFAULT_FRICTION,
                        edges: int = DEFAULT_CONE_EDGES) -> np.ndarray:
    """Edges of the polyhedral Coulomb cones: forces with unit normal component.

    In the plane the cone has exactly two edges, ``n +- mu t``; in space it is
    approximated by ``edges`` generators ``n + mu (cos a_j t1 + sin a_j t2)``,
    ``a_j = 2 pi j / edges`` (an inscribed pyramid).

    Args:
        normals: (n, k) unit inward normals, k = 2 or 3.
        friction: Coulomb coefficient ``mu >= 0`` (0: the normals themselves).
        edges: number of edges of each spatial cone (>= 3).

    Returns:
        (n, e, k) edge forces (``e = 2`` in the plane, ``edges`` in space; 1 when mu = 0).
    """
    normals = np.asarray(normals, dtype=float)
    if normals.ndim != 2 or normals.shape[1] not in (2, 3):
        raise ValueError(f"normals must be (n, 2) or (n, 3), got shape {normals.shape}")
    if not math.isfinite(friction) or friction < 0:
        raise ValueError(f"the friction coefficient must be a non-negative number, got {friction}")
    if friction == 0:
        return normals[:, None, :]
    if normals.shape[1] == 2:
        tangent = np.stack([-normals[:, 1], normals[:, 0]], axis=1)
        return np.stack([normals + friction * tangent, normals - friction * tangent], axis=1)
    if edges < 3:
        raise ValueError(f"a spatial friction cone needs at least 3 edges, got {edges}")
    helper = np.where(np.abs(normals[:, :1]) < 0.9, np.array([[1.0, 0, 0]]), np.array([[0, 1.0, 0]]))
    t1 = np.cross(normals, helper)
    t1 /= np.linalg.norm(t1, axis=1, keepdims=True)
    t2 = np.cross(normals, t1)
    angles = 2.0 * math.pi * np.arange(edges) / edges
    return (normals[:, None, :] + friction * (np.cos(angles)[None, :, None] * t1[:, None, :]
                                              + np.sin(angles)[None, :, None] * t2[:, None, :]))


def primitive_contact_wrenches(points, normals, centroid, moment_arm, friction: float = DEFAULT_FRICTION,
                               edges: int = DEFAULT_CONE_EDGES) -> np.ndarray:
    """The wrenches (Eq 6, normalized moments) of every friction-cone edge, (n e, m)."""
    points = np.asarray(points, dtype=float)
    forces = friction_cone_edges(normals, friction, edges)
    repeated = np.broadcast_to(points[:, None, :], forces.shape)
    wrenches = contact_wrench(repeated, forces, np.asarray(centroid, dtype=float), moment_arm)
    return np.asarray(wrenches, dtype=float).reshape(-1, wrenches.shape[-1])


def ferrari_canny_quality(primitive_wrenches, tolerance: float = 1e-9) -> float:
    """Ferrari--Canny L1 quality of a set of primitive wrenches, (k, m) -> float.

    The radius of the largest ball centred at the origin inside the convex
    hull of the wrenches (qhull); 0 when the origin is not strictly inside,
    including when the wrenches span less than the whole wrench space.
    """
    from scipy.spatial import ConvexHull, QhullError

    P = _wrench_rows(primitive_wrenches)
    k, m = P.shape
    if k < m + 1 or np.linalg.matrix_rank(P - P[0], tol=1e-9 * max(1.0, np.abs(P).max())) < m:
        return 0.0
    try:
        hull = ConvexHull(P)
    except QhullError:
        return 0.0
    # Facets: normal . x + offset <= 0 inside, unit normals; the origin is
    # inside when every offset is negative and its distance to a facet is -offset.
    distance = float(np.min(-hull.equations[:, -1]))
    return distance if distance > tolerance else 0.0


def force_closure_quality(points, normals, centroid, moment_arm, friction: float = DEFAULT_FRICTION,
                          edges: int = DEFAULT_CONE_EDGES) -> ForceClosureResult:
    """Force closure with Coulomb friction ``mu`` and the Ferrari--Canny L1 quality.

    Args:
        points: (n, k) contact points (k = 2 plane, 3 space), object frame.
        normals: (n, k) unit inward normals.
        centroid: (k,) origin of the moments (the area / volume centroid).
        moment_arm: moment normalization ``L`` (docs/design.md).
        friction: Coulomb coefficient (default 0.5).
        edges: edges of each spatial cone.
    """
    primitive = primitive_contact_wrenches(points, normals, centroid, moment_arm, friction, edges)
    quality = ferrari_canny_quality(primitive)
    return ForceClosureResult(quality > 0.0, quality, primitive)


# ----------------------------------------------------------------------------
# The best residual over face assignments.


@dataclass(frozen=True)
class FacetResidual:
    """The best sufficiency metric of one assignment of contacts to facets.

    Attributes:
        residual: ``min epsilon_S`` over the surface coordinates in their bounds.
        coordinates: (n, d) the minimizing surface coordinates.
    """

    residual: float
    coordinates: np.ndarray


def best_facet_residual(constant_wrenches, jacobians, lower, upper, task_wrench=None) -> FacetResidual:
    """Smallest ``epsilon_S`` (Eq 10) of contacts on fixed facets (Eq 25), any ``m``.

    On a facet the wrench of contact ``k`` is affine in its surface
    coordinates, ``w_k = c_k + J_k r_k``, so
    ``epsilon_S = ||t - (1/n) sum_k (c_k + J_k r_k)||^2`` is a convex
    quadratic in ``r``; its minimum within the face extents is a bounded
    linear least-squares problem (``scipy.optimize.lsq_linear``).

    Args:
        constant_wrenches: (n, m) ``c_k``.
        jacobians: (n, m, d) ``J_k = dw_k / dr_k``.
        lower, upper: (n, d) bounds on the surface coordinates.
        task_wrench: (m,) task bias ``t`` (default zero).
    """
    from scipy.optimize import lsq_linear

    A, b = _facet_least_squares(constant_wrenches, jacobians, task_wrench)
    n, _, d = np.shape(jacobians)
    lo = np.asarray(lower, dtype=float).reshape(-1)
    hi = np.asarray(upper, dtype=float).reshape(-1)
    if np.allclose(A, 0.0):
        r = np.clip(np.zeros(n * d), lo, hi)
    else:
        r = lsq_linear(A, b, bounds=(lo, hi), method="bvls").x
    rho = b - A @ r
    return FacetResidual(float(rho @ rho), r.reshape(n, d))


def _facet_least_squares(constant_wrenches, jacobians, task_wrench=None):
    """``(A, b)`` with ``epsilon_S = ||b - A r||^2`` for contacts on fixed facets (Eq 10, 25):
    ``A = (1/n) [J_1 ... J_n]`` (columns: contact k, coordinate a) and ``b = t - (1/n) sum_k c_k``."""
    c = np.asarray(constant_wrenches, dtype=float)
    J = np.asarray(jacobians, dtype=float)
    n, m, d = J.shape
    t = np.zeros(m) if task_wrench is None else np.asarray(task_wrench, dtype=float)
    A = np.moveaxis(J, 0, 1).reshape(m, n * d) / n  # columns: contact k, coordinate a
    b = t - c.sum(axis=0) / n
    return A, b


def best_facet_residual_in_extents(constant_wrenches, jacobians, extents, task_wrench=None) -> FacetResidual:
    """Smallest ``epsilon_S`` (Eq 10) of contacts on fixed facets (Eq 25), each within a convex set.

    The least-squares problem of :func:`best_facet_residual` with contact ``k``'s
    surface coordinates ``r_k`` in the convex hull of the vertices ``E_k`` (its
    :attr:`~drake_grasp.geometry.convex_object.FacePlacement.extent`: a polygon on a
    polyhedron, a segment, a point) instead of a box: with ``r_k = E_k^T lambda_k``,
    ``lambda_k >= 0``, ``sum lambda_k = 1``, it is a convex quadratic program in the
    weights, solved with Drake's ``MathematicalProgram``.

    Args:
        constant_wrenches: (n, m) ``c_k``.
        jacobians: (n, m, d) ``J_k = dw_k / dr_k``.
        extents: n arrays (k_i, d), the vertices of each contact's set.
        task_wrench: (m,) task bias ``t`` (default zero).
    """
    from pydrake.solvers import MathematicalProgram, Solve

    A, b = _facet_least_squares(constant_wrenches, jacobians, task_wrench)
    n, m, d = np.shape(jacobians)
    extents = [np.asarray(e, dtype=float).reshape(-1, d) for e in extents]
    if len(extents) != n:
        raise ValueError(f"{n} contacts need {n} extents, got {len(extents)}")
    sizes = [len(e) for e in extents]
    # r = E lambda: the block-diagonal map from the weights to the surface coordinates.
    E = np.zeros((n * d, sum(sizes)))
    start = 0
    for k, extent in enumerate(extents):
        E[k * d:(k + 1) * d, start:start + sizes[k]] = extent.T
        start += sizes[k]
    program = MathematicalProgram()
    weights = program.NewContinuousVariables(E.shape[1], "lambda")
    program.AddL2NormCost(A @ E, b, weights)
    program.AddBoundingBoxConstraint(0.0, 1.0, weights)
    start = 0
    for size in sizes:
        program.AddLinearEqualityConstraint(np.ones((1, size)), np.ones(1), weights[start:start + size])
        start += size
    solution = Solve(program)
    if not solution.is_success():  # pragma: no cover - a feasible convex program
        raise RuntimeError(f"facet least squares failed: {solution.get_solution_result()}")
    lam = np.clip(solution.GetSolution(weights), 0.0, None)
    r = np.concatenate([extent.T @ (lam[o:o + size] / lam[o:o + size].sum())
                        for extent, o, size in zip(extents, np.cumsum([0] + sizes[:-1]), sizes)])
    rho = b - A @ r
    return FacetResidual(float(rho @ rho), r.reshape(n, d))


@dataclass(frozen=True)
class FacetAssignment:
    """The best residual of contacts placed on given facets, and where to put them.

    Attributes:
        residual: ``min epsilon_S`` (Eq 10) over the contacts' positions on their facets.
        psi: (n, d) contact coordinates of a minimizing configuration, each just inside its face.
    """

    residual: float
    psi: np.ndarray


def placement_coordinates(obj, placement, r) -> np.ndarray:
    """The contact coordinates (d,) of the point with surface coordinates ``r`` (d,) on the facet of
    ``placement`` (:class:`~drake_grasp.geometry.convex_object.FacePlacement`), moved a millionth of the
    way towards the middle of its extent so that the ray-cast face is the placement's."""
    extent = np.asarray(placement.extent, dtype=float)
    r = np.asarray(r, dtype=float)
    r = r + 1e-6 * (extent.mean(axis=0) - r)
    return obj.facet_point_coordinates(placement, r)  # Eq 27 in the plane


def placement_residual(obj, placements, task_wrench=None) -> FacetAssignment:
    """The best residual of n contacts on the facets of ``placements`` (facet model, Eq 25), each
    within its extent (:func:`best_facet_residual_in_extents`), and the coordinates reaching it."""
    placements = list(placements)
    n = len(placements)
    c, J = obj.placement_wrench(placements)
    solved = best_facet_residual_in_extents(c, J, [p.extent for p in placements], task_wrench)
    psi = np.stack([placement_coordinates(obj, p, r) for p, r in zip(placements, solved.coordinates)])
    return FacetAssignment(solved.residual, psi.reshape(n, obj.coordinate_dim))


def face_assignment_residual(obj, faces, task_wrench=None) -> FacetAssignment:
    """The best residual of contacts on the flat ``faces`` (one per contact) and where it is reached.

    A polygon (the planar wrench, ``wrench_dim == 3``: each face a segment, one surface
    coordinate): :func:`best_facet_residual` over the faces' segments (the problem
    :func:`best_residual` solves for every multiset of faces; angles kept just inside
    each face, whose end vertex belongs to the next face). A polyhedron (the spatial wrench):
    :func:`placement_residual` over the faces' polygons.
    """
    faces = tuple(int(f) for f in faces)
    t = np.zeros(obj.wrench_dim) if task_wrench is None else np.asarray(task_wrench, dtype=float)
    if obj.wrench_dim != 3:
        return placement_residual(obj, [obj.face_placement(f) for f in faces], t)
    n = len(faces)
    index = np.asarray(faces)
    extents = {j: face_surface_extent(obj, j) for j in set(faces)}
    ranges = {j: face_angle_range(obj, j) for j in set(faces)}
    theta0, r0 = obj.face_perpendiculars(index)
    c, J = facet_wrench(theta0, np.zeros(n), obj.moment_arm)
    lower = np.array([[extents[j][0]] for j in faces])
    upper = np.array([[extents[j][1]] for j in faces])
    solved = best_facet_residual(c, J, lower, upper, t)
    theta = theta0 + np.arctan(solved.coordinates[:, 0] / r0)  # Eq 27
    # A face's end vertex belongs to the next face: the infimum there is
    # approached from inside the face, so the angle is kept just inside.
    starts = np.array([ranges[j][0] for j in faces])
    ends = np.array([ranges[j][1] for j in faces])
    offset = np.mod(theta - starts, 2.0 * math.pi)
    return FacetAssignment(solved.residual, (starts + np.minimum(offset, ends - starts - 1e-9))[:, None])


@dataclass(frozen=True)
class BestResidual:
    """The best residual of an object with ``n`` contacts (exhaustive search).

    Attributes:
        residual: the smallest ``epsilon_S`` over every face assignment.
        assignments: the sorted face tuples whose own best residual is within
            :data:`RESIDUAL_TOLERANCE` of it.
        by_assignment: ``{faces: best residual}`` for every sorted face tuple.
        theta: (n,) contact angles of one best configuration (None for a
            circle with a force bias).
    """

    residual: float
    assignments: tuple
    by_assignment: dict
    theta: np.ndarray


def face_angle_range(obj, face: int):
    """``(start, end)``: the polar angles of a planar face's start and end vertex
    (:meth:`~drake_grasp.geometry.convex_object.ConvexObject.face_outline`), ``end > start`` within 2 pi."""
    start, end = obj.direction_coordinates(obj.face_outline(face) - obj.centroid)
    if end <= start:
        end += 2.0 * math.pi
    return float(start), float(end)


def face_surface_extent(obj, face: int):
    """``(r_start, r_end)``: the surface coordinates (Fig 5) of a planar face's end vertices."""
    start, end = face_angle_range(obj, face)
    theta0, r0 = (value[0] for value in obj.face_perpendiculars(np.array([face])))
    r_start = facet_surface_coordinate(np.array(start), theta0, r0)[0]
    r_end = facet_surface_coordinate(np.array(end), theta0, r0)[0]
    return float(r_start), float(r_end)


def best_residual(obj, num_contacts: int, task_wrench=None,
                  tolerance: float = RESIDUAL_TOLERANCE) -> BestResidual:
    """The smallest ``epsilon_S`` any configuration of ``num_contacts`` contacts reaches on ``obj``:
    planar objects only (polygons and the circle; ``ValueError`` on a solid or a mesh, whose
    bound is :func:`~drake_grasp.experiments.spatial.force_residual_bound`).

    Flat faces (``facet_model_is_exact``: a polygon): every multiset of
    faces (contacts are interchangeable) is solved with
    :func:`best_facet_residual` on the facet model of Eq 25, which is the
    exact wrench on the face (bounds: the face's vertices,
    :func:`face_surface_extent`).
    Continuous rotational symmetry about the centroid
    (``symmetry.rotation_order == 0``: a disk, the circle): every normal
    passes through the centroid, so the normalized contact forces are
    ``-u_k`` with unit ``u_k`` and no moment, and ``(1/n) sum u_k`` ranges
    over the unit circle for ``n = 1`` and over the whole unit disk for
    ``n >= 2``, so ``epsilon* = (| |t_f| - 1 |)^2 + |t_m|^2`` (n = 1) and
    ``max(0, |t_f| - 1)^2 + |t_m|^2`` (n >= 2).

    Args:
        obj: a planar object (:class:`~drake_grasp.geometry.convex_object.ConvexObject`).
        num_contacts: n >= 1.
        task_wrench: (3,) task bias ``t`` (default zero).
        tolerance: assignments within this of the best are listed as best.
    """
    n = int(num_contacts)
    if n < 1:
        raise ValueError(f"the number of contacts must be at least 1, got {num_contacts}")
    t = np.zeros(obj.wrench_dim) if task_wrench is None else np.asarray(task_wrench, dtype=float)
    if obj.wrench_dim != 3:  # its bounds are of the planar wrench (f_x, f_y, m_z)
        raise ValueError(f"best_residual applies to planar objects (polygons, the circle), not the solid {obj.name}; "
                         "on a solid the bound is experiments.spatial.force_residual_bound (and, on flat "
                         "facets, best_face_assignment)")
    if obj.symmetry.rotation_order == 0:  # a disk: its exact wrench is the first-harmonic model
        force = float(np.hypot(t[0], t[1]))
        gap = abs(force - 1.0) if n == 1 else max(0.0, force - 1.0)
        value = gap * gap + float(t[2] * t[2])
        # With no force bias the regular configuration reaches it (n >= 2).
        theta = 2.0 * math.pi * np.arange(n) / n if force == 0.0 else None
        return BestResidual(value, ((0,) * n,), {(0,) * n: value}, theta)
    if not obj.facet_model_is_exact:
        raise ValueError(f"best_residual needs a polygon (facets) or a circle, not {obj.name}")
    return best_face_assignment(obj, n, t, tolerance)


def best_face_assignment(obj, num_contacts: int, task_wrench=None,
                         tolerance: float = RESIDUAL_TOLERANCE) -> BestResidual:
    """The smallest ``epsilon_S`` of ``num_contacts`` contacts on an object of flat faces (a polygon,
    :func:`best_residual`; or a polyhedron), by an exhaustive search over the multisets of faces,
    each solved by :func:`face_assignment_residual`. ``theta`` of the result holds the contact
    angles in [0, 2 pi) of one best configuration (a polyhedron: its (n, 2) coordinates)."""
    n = int(num_contacts)
    if n < 1:
        raise ValueError(f"the number of contacts must be at least 1, got {num_contacts}")
    if not obj.facet_model_is_exact:
        raise ValueError(f"an exhaustive search over face assignments needs flat faces, not {obj.name}")
    t = np.zeros(obj.wrench_dim) if task_wrench is None else np.asarray(task_wrench, dtype=float)
    by_assignment = {}
    best_psi = {}
    for faces in itertools.combinations_with_replacement(range(obj.num_faces), n):
        solved = face_assignment_residual(obj, faces, t)
        by_assignment[faces] = solved.residual
        best_psi[faces] = solved.psi
    value = min(by_assignment.values())
    best = tuple(sorted(f for f, v in by_assignment.items() if v <= value + tolerance))
    first = best_psi[min(best, key=lambda f: by_assignment[f])]
    return BestResidual(value, best, by_assignment, obj.reported_coordinates(first))
