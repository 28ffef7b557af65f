"""Wrench models of a contact and the grasp matrix (paper §3.1, Eq 6–9, 16, 18–19, 25, 29).

Shapes. A contact configuration ``psi`` has shape ``(..., n, d)``: ``n``
contacts, ``d`` coordinates per contact (``d = 1``: ``theta`` in the plane;
``d = 2``: ``(theta, phi)`` in space). Leading axes are a batch (trials). A
wrench model returns, per contact,

* ``w``: the wrench, shape ``(..., n, m)`` (``m = 3``: ``(f_x, f_y, m_z)``;
  ``m = 6``: ``(f_x, f_y, f_z, m_x, m_y, m_z)``);
* ``G``: the contact wrench Jacobian ``dw_i/dpsi_i`` (Eq 11, 18, 19),
  shape ``(..., n, m, d)``;
* ``H``: second derivatives ``d2 w_i / dpsi_i dpsi_i``, shape
  ``(..., n, m, d, d)`` (Eq 15's second term).

The planar wrench rows are rows 0, 1 and 5 of the spatial wrench, and the
planar coordinate is ``theta`` with ``phi = 0``.

Normalization (docs/design.md, paper §3.1.1): forces are unit inward normals and
moments are ``(r x f) / L`` with ``L`` the object's largest moment arm, so
every element lies in [-1, 1].

All functions are scalar-generic (float arrays, AutoDiffXd, Expression).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from drake_grasp.base.scalar import stack_last, zeros_like

#: Rows of the spatial wrench kept in the plane: f_x, f_y, m_z.
PLANAR_WRENCH_ROWS = (0, 1, 5)


@dataclass
class WrenchModel:
    """A wrench model evaluated at a contact configuration (see module doc)."""

    w: np.ndarray
    G: np.ndarray
    H: np.ndarray


def _coordinates(psi):
    psi = np.asarray(psi)
    if psi.ndim < 2:
        raise ValueError(f"psi must have shape (..., n, d), got shape {psi.shape}")
    d = psi.shape[-1]
    if d not in (1, 2):
        raise ValueError(f"each contact has 1 (theta) or 2 (theta, phi) coordinates, got {d}")
    return psi, d


def first_harmonic_wrench(psi) -> WrenchModel:
    """The force-closure (first-harmonic) wrench model, Eq 16, with Eq 18–19.

    ``w = (-cos(theta) cos(phi), -sin(theta) cos(phi), -sin(phi), 0, 0, 0)``;
    in the plane (``d = 1``) ``w = (-cos(theta), -sin(theta), 0)``.
    ``G`` holds the columns of Eq 18 (``dw/dtheta``) and Eq 19 (``dw/dphi``).

    Args:
        psi: (..., n, d) contact coordinates, rad.
    """
    psi, d = _coordinates(psi)
    theta = psi[..., 0]
    ct, st = np.cos(theta), np.sin(theta)
    zero = zeros_like(ct)
    if d == 1:
        w = stack_last([-ct, -st, zero])
        G = stack_last([st, -ct, zero])[..., None]
        H = stack_last([ct, st, zero])[..., None, None]
        return WrenchModel(w, G, H)
    phi = psi[..., 1]
    cp, sp = np.cos(phi), np.sin(phi)
    w = stack_last([-ct * cp, -st * cp, -sp, zero, zero, zero])
    g_theta = stack_last([st * cp, -ct * cp, zero, zero, zero, zero])  # Eq 18
    g_phi = stack_last([ct * sp, st * sp, -cp, zero, zero, zero])  # Eq 19
    G = np.stack([g_theta, g_phi], axis=-1)
    h_tt = stack_last([ct * cp, st * cp, zero, zero, zero, zero])
    h_tp = stack_last([-st * sp, ct * sp, zero, zero, zero, zero])
    h_pp = stack_last([ct * cp, st * cp, sp, zero, zero, zero])
    H = np.stack([np.stack([h_tt, h_tp], axis=-1), np.stack([h_tp, h_pp], axis=-1)], axis=-1)
    return WrenchModel(w, G, H)


def facet_wrench(theta0, r_theta, moment_arm, phi0=None, r_phi=None):
    """The moment-closure (local planar facet) wrench model, Eq 25.

    A facet with perpendicular ``(r0, theta0, phi0)`` transmits the constant
    force ``f = -(cos theta0 cos phi0, sin theta0 cos phi0, sin phi0)`` and a
    moment linear in the surface coordinates ``(r_theta, r_phi)``:
    ``m = (r_theta theta_hat + r_phi phi_hat) x f / L`` which expands to the
    ``m_x, m_y, m_z`` rows of Eq 25.

    Eq 29 prints the ``r_phi`` Jacobian as ``(0, 0, 0, -sin theta0, cos theta0, 0)``;
    the derivative of Eq 25 (and of ``phi_hat x f``) is
    ``(0, 0, 0, sin theta0, -cos theta0, 0)``: the printed sign is wrong and
    the correct one is used here.

    Args:
        theta0, phi0: (..., n) perpendicular angles of each contact's facet
            (``phi0=None``: planar, ``phi0 = 0``).
        r_theta, r_phi: (..., n) surface coordinates of the contact, metres
            (``r_phi=None``: planar).
        moment_arm: the normalization ``L`` (metres).

    Returns:
        ``(w, G_r)``: wrench (..., n, m) and its Jacobian with respect to the
        surface coordinates (..., n, m, d) (Eq 25's ``G_{r_theta}`` and Eq 29).
    """
    inv_arm = 1.0 / moment_arm
    c0, s0 = np.cos(theta0), np.sin(theta0)
    if phi0 is None:
        zero = zeros_like(c0)
        w = stack_last([-c0, -s0, r_theta * inv_arm])
        G_r = stack_last([zero, zero, zero + inv_arm])[..., None]
        return w, G_r
    cp, sp = np.cos(phi0), np.sin(phi0)
    zero = zeros_like(c0 * cp)
    g_rt = stack_last([zero, zero, zero, -sp * c0 * inv_arm, -sp * s0 * inv_arm, cp * inv_arm])
    g_rp = stack_last([zero, zero, zero, s0 * inv_arm, -c0 * inv_arm, zero])
    w = stack_last([-c0 * cp, -s0 * cp, -sp, zero, zero, zero])
    w = w + g_rt * np.asarray(r_theta)[..., None] + g_rp * np.asarray(r_phi)[..., None]
    return w, np.stack([g_rt, g_rp], axis=-1)


def facet_surface_coordinate(theta, theta0, r0):
    """Surface coordinate ``r_theta`` of the point the ray at ``theta`` meets on a facet.

    ``r_theta = r0 tan(theta - theta0)`` (Fig 5 in the plane; the inverse of
    Eq 27's ``theta* = theta0 + atan(r*/r0)``).

    Returns:
        ``(r, dr/dtheta, d2r/dtheta2)``, each with the shape of ``theta``.
    """
    tangent = np.tan(theta - theta0)
    secant2 = 1.0 + tangent * tangent
    return r0 * tangent, r0 * secant2, 2.0 * r0 * secant2 * tangent



def contact_direction(theta, phi):
    """The unit direction ``u = (cos theta cos phi, sin theta cos phi, sin phi)`` of a
    spatial contact coordinate (azimuth ``theta``, elevation ``phi``), a list of
    its three components (scalar-generic). The first-harmonic force is ``-u`` (Eq 16).
    """
    cp = np.cos(phi)
    return [np.cos(theta) * cp, np.sin(theta) * cp, np.sin(phi)]


def facet_frame(theta0, phi0):
    """The frame of a facet with perpendicular angles ``(theta0, phi0)`` (Fig 5).

    Returns ``(n_hat, theta_hat, phi_hat)``, each a list of three components:
    the outward normal ``n_hat = -f_hat``, ``theta_hat = (-sin theta0, cos theta0, 0)``
    and ``phi_hat = (-sin phi0 cos theta0, -sin phi0 sin theta0, cos phi0)``
    (Fig 5's caption). They are orthonormal for every ``(theta0, phi0)``.
    """
    c0, s0 = np.cos(theta0), np.sin(theta0)
    cp, sp = np.cos(phi0), np.sin(phi0)
    zero = zeros_like(c0 * cp)
    return ([c0 * cp, s0 * cp, sp + zero], [-s0 + zero, c0 + zero, zero], [-sp * c0, -sp * s0, cp + zero])


def _dot3(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def facet_surface_coordinates(psi, theta0, phi0, r0):
    """Surface coordinates ``(r_theta, r_phi)`` where the ray at ``psi`` meets a facet plane.

    The ray from the centroid along ``u(theta, phi)`` meets the plane
    ``x . n_hat = r0`` at ``p = r0 u / (u . n_hat)``; its surface coordinates
    (Eq 25, Fig 5) are ``r_theta = p . theta_hat`` and ``r_phi = p . phi_hat``,
    so that ``p = r0 n_hat + r_theta theta_hat + r_phi phi_hat``. With
    ``phi = phi0 = 0`` this is the planar ``r_theta = r0 tan(theta - theta0)``
    (:func:`facet_surface_coordinate`) and ``r_phi = 0``.

    Each coordinate is ``r0 q`` with ``q = a / c``, ``a = u . e``, ``c = u . n_hat``;
    ``q_x = (a_x - q c_x) / c`` and
    ``q_xy = (a_xy - q_x c_y - q_y c_x - q c_xy) / c`` give the derivatives in
    closed form (``u_phiphi = -u``).

    Args:
        psi: (..., n, 2) contact coordinates ``(theta, phi)``, rad.
        theta0, phi0, r0: (..., n) the facet perpendicular of each contact.

    Returns:
        ``(r, J, K)``: ``r`` (..., n, 2) the surface coordinates,
        ``J[..., c, a] = d r_c / d psi_a`` (..., n, 2, 2) and
        ``K[..., c, a, b] = d2 r_c / d psi_a d psi_b`` (..., n, 2, 2, 2).
    """
    psi = np.asarray(psi)
    theta, phi = psi[..., 0], psi[..., 1]
    ct, st, cp, sp = np.cos(theta), np.sin(theta), np.cos(phi), np.sin(phi)
    zero = zeros_like(ct * cp)
    u = [ct * cp, st * cp, sp]
    u_t = [-st * cp, ct * cp, zero]
    u_p = [-ct * sp, -st * sp, cp]
    u_tt = [-ct * cp, -st * cp, zero]
    u_tp = [st * sp, -ct * sp, zero]
    u_pp = [-u[0], -u[1], -u[2]]
    derivatives = ((u_t, u_p), (u_tt, u_tp, u_pp))
    normal, theta_hat, phi_hat = facet_frame(theta0, phi0)

    def projections(e):
        first = [_dot3(d, e) for d in derivatives[0]]
        tt, tp, pp = (_dot3(d, e) for d in derivatives[1])
        return _dot3(u, e), first, [[tt, tp], [tp, pp]]

    c, c_first, c_second = projections(normal)
    inv_c = 1.0 / c
    coordinates, jacobians, hessians = [], [], []
    for e in (theta_hat, phi_hat):
        a, a_first, a_second = projections(e)
        q = a * inv_c
        q_first = [(a_first[x] - q * c_first[x]) * inv_c for x in range(2)]
        q_second = [[(a_second[x][y] - q_first[x] * c_first[y] - q_first[y] * c_first[x]
                      - q * c_second[x][y]) * inv_c for y in range(2)] for x in range(2)]
        coordinates.append(r0 * q)
        jacobians.append(stack_last([r0 * q_first[0], r0 * q_first[1]]))
        hessians.append(np.stack([stack_last([r0 * q_second[x][0], r0 * q_second[x][1]])
                                  for x in range(2)], axis=-2))
    return stack_last(coordinates), np.stack(jacobians, axis=-2), np.stack(hessians, axis=-3)


def facet_model_wrench(obj, psi, reference=None) -> WrenchModel:
    """The facet model (Eq 25) of every contact on its face, as a function of ``psi``.

    Faces are chosen on the float value of ``theta`` (or on the float angles
    ``reference``); a circle's facet is the tangent line at the contact. For a
    polygon this *is* the exact wrench of the contact (Eq 6) as long as the
    contacts stay on their faces.

    Solids (``d = 2``): the facet of each contact (a polyhedron face, or the
    tangent plane of a curved surface at the float contact) has perpendicular
    ``(r0, theta0, phi0)``; the wrench is Eq 25 at the ray-cast surface
    coordinates (:func:`facet_surface_coordinates`), so ``G = G_r J`` and
    ``H = G_r K`` (Eq 25 is linear in ``(r_theta, r_phi)``). For a polyhedron
    this is the exact wrench (Eq 6).

    Args:
        obj: a planar object (:mod:`drake_grasp.geometry.polygons`) or a solid
            (:mod:`drake_grasp.geometry.solids`).
        psi: (..., n, d) contact coordinates.
        reference: optional float angles for the choice of faces, (..., n)
            in the plane, (..., n, 2) for solids.
    """
    psi, d = _coordinates(psi)
    if d != obj.coordinate_dim:
        raise ValueError(f"{obj.name} has {obj.coordinate_dim} coordinate(s) per contact, psi has {d}")
    if d == 2:
        _, theta0, phi0, r0 = obj.faces_and_perpendiculars(psi, reference)
        r, J, K = facet_surface_coordinates(psi, theta0, phi0, r0)
        w, G_r = facet_wrench(theta0, r[..., 0], obj.moment_arm, phi0, r[..., 1])
        G = (G_r[..., :, :, None] * J[..., None, :, :]).sum(axis=-2)
        H = (G_r[..., :, :, None, None] * K[..., None, :, :, :]).sum(axis=-3)
        return WrenchModel(w, G, H)
    theta = psi[..., 0]
    _, theta0, r0 = obj.faces_and_perpendiculars(theta, reference)
    r, dr, d2r = facet_surface_coordinate(theta, theta0, r0)
    w, G_r = facet_wrench(theta0, r, obj.moment_arm)
    G = G_r * dr[..., None, None]
    H = (G_r * d2r[..., None, None])[..., None]
    return WrenchModel(w, G, H)


def exact_wrench(obj, psi, reference=None) -> WrenchModel:
    """The exact wrench model (Eq 6, planar ``w = (f_x, f_y, m_z)``) of every contact.

    The object's own model (:meth:`~drake_grasp.geometry.convex_object.ConvexObject.exact_wrench`):
    on a polygon or a polyhedron the facet of the contact's face
    (:func:`facet_model_wrench`), which equals :func:`contact_wrench` at the
    ray-cast point and normal; on a circle or a sphere the normal is
    ``-u(psi)`` and the moment is zero, which is exactly the first-harmonic
    model (Eq 16); on a cylinder the closed form of its curved side.
    """
    return obj.exact_wrench(psi, reference)


def contact_wrench(point, normal, centroid, moment_arm):
    """Eq 6: the wrench ``(f, (r x f) / L)`` of a unit contact force.

    Args:
        point: (..., k) contact position, ``k = 2`` (plane) or 3.
        normal: (..., k) unit inward normal (the force direction).
        centroid: (k,) task-frame origin (the area / volume centroid).
        moment_arm: the normalization ``L``.

    Returns:
        (..., 3) in the plane, (..., 6) in space.
    """
    r = np.asarray(point) - np.asarray(centroid)
    f = np.asarray(normal)
    if f.shape[-1] == 2:
        moment = (r[..., 0] * f[..., 1] - r[..., 1] * f[..., 0]) / moment_arm
        return stack_last([f[..., 0], f[..., 1], moment])
    moment = np.cross(r, f) / moment_arm
    return np.concatenate([f, moment], axis=-1)


# ----------------------------------------------------------------------------
# The grasp matrix and its span (Eq 7–9).


@dataclass
class GraspMatrixAnalysis:
    """The singular value decomposition of a grasp matrix ``W = U diag(s) V^T``.

    Attributes:
        singular_values: (min(m, n),) in decreasing order (Eq 8's Sigma).
        rank: number of singular values above the tolerance.
        span: (m, rank) orthonormal wrench directions the contacts can apply
            (the first ``rank`` columns of U).
        null_space: (n, n - rank) orthonormal combinations of the contact
            wrenches with zero net wrench (the last columns of V, Eq 9).
        U, V: the full factors (V's columns are the right singular vectors).
    """

    singular_values: np.ndarray
    rank: int
    span: np.ndarray
    null_space: np.ndarray
    U: np.ndarray
    V: np.ndarray


def grasp_matrix(w) -> np.ndarray:
    """The grasp matrix ``W = [w_1 ... w_n]`` (columns are contact wrenches, §3.1).

    Args:
        w: (n, m) contact wrenches (float).
    """
    return np.asarray(w, dtype=float).T


def analyze_grasp_matrix(W, tolerance: float = 1e-9) -> GraspMatrixAnalysis:
    """Rank, spanned wrench directions and null space of a grasp matrix (Eq 7–9).

    Args:
        W: (m, n) grasp matrix.
        tolerance: singular values at or below ``tolerance * max(1, s_max)``
            count as zero.
    """
    W = np.asarray(W, dtype=float)
    if W.ndim != 2:
        raise ValueError(f"a grasp matrix is 2-D, got shape {W.shape}")
    U, s, Vt = np.linalg.svd(W, full_matrices=True)
    threshold = tolerance * max(1.0, float(s.max(initial=0.0)))
    rank = int(np.sum(s > threshold))
    V = Vt.T
    return GraspMatrixAnalysis(
        singular_values=s,
        rank=rank,
        span=U[:, :rank],
        null_space=V[:, rank:],
        U=U,
        V=V,
    )
