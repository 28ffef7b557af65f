"""The wrench-closure behaviours (paper Table 2): force closure, moment closure,
their composition by Luce's rule and the controller (Eq 17–37, Appendix B, D).

Each behaviour evaluates its own model of the object, its error and, per
contact coordinate, a *quadratic regulator* (Appendix B): a convex quadratic
along that coordinate with the same current value and the same minimum as the
behaviour's metric, whose slope is the gradient the controller descends.

Corrections to the printed equations (each also noted where it is used):

* Eq 20: the amplitude is ``(A^2 + B^2)^(1/2)`` (printed so) and the phase is
  ``psi_k = atan2(A, B)``; with ``tan^-1(A/B)`` the quadrant is lost.
* Eq 21: ``theta_k* = -atan2(A, B)``. The printed ``-tan^-1(A/B)`` is the
  *maximum* whenever ``B < 0`` (condition (B) fails there).
* Eq 22 / 24 / 28 / 31: the floor of the denominator must keep the sign,
  ``sign(d) max(eps, |d|)``, and ``d = theta_k - theta_k*`` is wrapped to
  (-pi, pi]; the printed ``max(eps, theta_k - theta_k*)`` turns every
  negative difference into ``+eps`` and reverses the descent.
* Eq 23: the amplitude is ``(A^2 + B^2)^(1/2)``, not ``A^2 + B^2``;
  ``A_phi = (2/n)(t_fz + (1/n) sum_{i!=k} sin phi_i)`` (printed with
  ``t_mz`` and without the ``1/n``) and ``B_phi = -(2/n)(t_fx cos theta_k +
  t_fy sin theta_k + (1/n) sum_{i!=k} cos(theta_i - theta_k) cos phi_i)``
  (printed ``t_fx + t_fy`` and without the ``1/n``).
* Eq 27: ``theta_k*`` is measured from the face perpendicular: the absolute
  angle is ``theta0 + atan(r*/r0)``.
* Eq 30: in ``r*_phi`` the ``m_x`` term carries ``+sin(theta0)_k``, not the
  printed ``-sin(theta0)_k`` (the derivative of Eq 26 with Eq 25; the
  printed sign matches neither Eq 25 nor Eq 29).
* Eq 27, 30 in space: ``tan^-1(r*_theta/r0)`` and ``tan^-1(r*_phi/r0)`` mix
  surface and polar coordinates, which do not separate on a tilted facet;
  the targets are the direction angles of the minimizing surface point
  ``r0 n_hat + r*_theta theta_hat + r*_phi phi_hat`` (:func:`spatial_moment_closure`).
* Eq 28, 31 in space: one slope ``2 (eps - eps*)/(psi - psi*)`` per
  coordinate diverges where a coordinate's difference vanishes but the
  excess does not (facets around a pole); the slope is the 2-D Appendix B
  regulator :func:`metric_quadratic_regulator_gradient` (Eq 28 in the plane).
* Eq 51: the quadratic is ``a (theta - theta_k*)^2 + eps*``; the printed form
  drops the square (its slope, Eq 22, is right); :func:`quadratic_regulator_value`.
* App D: ``|grad A0| = A0 A1 (K0^2 + K1^2)^(1/2)`` and
  ``sigma = (K0^2 + K1^2)^(1/2) / 4`` are non-negative (printed with a minus
  sign, and Eq 58 as ``sigma^2 = |grad A0|``); the final ``b0 = -2 r sigma``,
  ``K0 = 4 sigma cos(theta)``, ``K1 = -4 sigma sin(theta)`` are right and are
  what :class:`LuceParameters` uses.

Every function is scalar-generic; the regulators' sinusoidal and quadratic
structure is derived from the generic gradient and Hessian of Eq 11–15.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .scalar import dot_last, float_values, hypot, logistic, norm_floor, signed_floor, stack_last, sum_contacts
from .sufficiency import residual, sufficiency_gradient, sufficiency_hessian_diagonal
from .wrench import facet_frame, facet_surface_coordinates, facet_wrench

#: Default floor of the regulator denominator (rad), Eq 22.
DEFAULT_DENOMINATOR_FLOOR = 1e-6


@dataclass
class RegulatorOutput:
    """One behaviour evaluated at a contact configuration.

    Attributes:
        error: (...) the behaviour's sufficiency metric (Eq 17 or Eq 26).
        gradient: (..., n, d) the quadratic regulator's slope at each
            coordinate (Eq 22, 24, 28, 31).
        target: (..., n, d) the minimizer ``psi_k*`` of the metric along each
            coordinate, others fixed (Eq 21, 27, 30).
        delta: (..., n, d) ``psi_k - psi_k*`` wrapped to (-pi, pi].
        excess: (..., n, d) ``epsilon - epsilon_k*`` (>= 0).
    """

    error: np.ndarray
    gradient: np.ndarray
    target: np.ndarray
    delta: np.ndarray
    excess: np.ndarray

    @property
    def minimum(self):
        """``epsilon_k*``: the metric at each coordinate's minimizer."""
        return np.asarray(self.error)[..., None, None] - self.excess


def quadratic_regulator_gradient(excess, delta, floor: float = DEFAULT_DENOMINATOR_FLOOR):
    """Appendix B, Eq 22: slope ``2 (eps - eps*) / (psi_k - psi_k*)`` of the quadratic regulator.

    The quadratic ``a (psi - psi*)^2 + eps*`` with ``a = (eps - eps*)/(psi_k - psi*)^2``
    (Eq 48–50; Eq 51 drops the square) has this slope at ``psi_k``. The
    denominator is floored with its sign kept (see :func:`~drake_grasp.scalar.signed_floor`).
    """
    return 2.0 * excess / signed_floor(delta, floor)


def quadratic_regulator_value(offset, excess, delta, minimum, floor: float = DEFAULT_DENOMINATOR_FLOOR):
    """Appendix B, Eq 51 (corrected): the quadratic regulator's value at ``psi``.

    ``f(psi) = a (psi - psi_k*)^2 + eps*`` with Eq 48's ``a = (eps - eps*)/(psi_k - psi_k*)^2``,
    i.e. ``eps* + (eps - eps*) ((psi - psi_k*)/(psi_k - psi_k*))^2``. The printed
    Eq 51, ``a (psi - psi_k*) + eps*``, drops the square: it is not the quadratic
    of Eq 48–50 and has no minimum at ``psi_k*``. The slope of this ``f`` at
    ``psi_k`` is Eq 22 (:func:`quadratic_regulator_gradient`).

    Args:
        offset: ``psi - psi_k*`` (any shape and scalar type).
        excess: ``eps - eps*`` at the current ``psi_k``.
        delta: ``psi_k - psi_k*`` (floored with its sign, as in Eq 22).
        minimum: ``eps*``.
    """
    ratio = offset / signed_floor(delta, floor)
    return minimum + excess * ratio * ratio


def sinusoid_regulator(a, b, cos_angle, sin_angle, angle, floor: float = DEFAULT_DENOMINATOR_FLOOR,
                       amplitude=None):
    """The quadratic regulator of a coordinate along which the metric is a sinusoid.

    With the other coordinates fixed, ``d eps / d x = A cos x + B sin x =
    R sin(x - x*)`` (Eq 20, 23) and ``d2 eps / dx2 = B cos x - A sin x =
    R cos(x - x*)``, ``R = (A^2 + B^2)^(1/2)``. Hence, without branches,
    ``x - x* = atan2(slope, curvature)`` is the difference to the *minimum*
    (Eq 21 with the correct quadrant: condition (B) holds at ``x*``),
    ``eps - eps* = R (1 - cos(x - x*)) = 2 R sin^2((x - x*)/2)`` and the
    regulator slope is Eq 22 / 24. ``amplitude`` may pass ``R`` if known.
    (The half-angle form is exactly zero at the minimum, so the step
    vanishes at an equilibrium; ``R - curvature`` would leave a rounding
    residue of about 1e-16 R there.)

    Returns:
        ``(gradient, target, delta, excess)``, each with the shape of ``angle``.
    """
    slope = a * cos_angle + b * sin_angle
    curvature = b * cos_angle - a * sin_angle
    delta = np.arctan2(slope, curvature)
    half = np.sin(0.5 * delta)
    amplitude = hypot(a, b) if amplitude is None else amplitude
    excess = (2.0 * amplitude) * (half * half)
    return quadratic_regulator_gradient(excess, delta, floor), angle - delta, delta, excess


def _bias_rows(task_wrench, rows):
    t = np.asarray(task_wrench)
    return [t[..., r:r + 1] for r in rows]


def _force_closure_parts(psi, task_wrench):
    """Eq 16–17 and Eq 20 / 23's coefficients.

    Returns ``(error, coordinates)`` with, per coordinate, ``(A, B, cos x,
    sin x, x, R)`` of :func:`sinusoid_regulator`.
    """
    psi = np.asarray(psi)
    n, d = psi.shape[-2], psi.shape[-1]
    theta = psi[..., 0]
    ct, st = np.cos(theta), np.sin(theta)
    scale = 2.0 / n
    if d == 1:
        t_x, t_y, t_m = _bias_rows(task_wrench, (0, 1, 2))
        # Residual (Eq 17): rho = t - (1/n) sum w_i = t + (1/n) sum u_i with
        # u = -w = (cos theta, sin theta) the negated first-harmonic wrench (Eq 16).
        rho_x = t_x + sum_contacts(ct) / n
        rho_y = t_y + sum_contacts(st) / n
        error = (rho_x * rho_x + rho_y * rho_y + t_m * t_m)[..., 0]  # the model has no moment
        # The residual without contact k, rho^(k) = rho - u_k / n; Eq 20.
        px, py = rho_x - ct / n, rho_y - st / n
        amplitude = scale * hypot(px, py)
        return error, [(scale * py, -scale * px, ct, st, theta, amplitude)]
    phi = psi[..., 1]
    cp, sp = np.cos(phi), np.sin(phi)
    ux, uy, uz = ct * cp, st * cp, sp
    t_x, t_y, t_z, t_mx, t_my, t_mz = _bias_rows(task_wrench, range(6))
    rho_x = t_x + sum_contacts(ux) / n
    rho_y = t_y + sum_contacts(uy) / n
    rho_z = t_z + sum_contacts(uz) / n
    error = (rho_x * rho_x + rho_y * rho_y + rho_z * rho_z
             + t_mx * t_mx + t_my * t_my + t_mz * t_mz)[..., 0]
    px, py, pz = rho_x - ux / n, rho_y - uy / n, rho_z - uz / n
    coordinates = [
        (scale * py * cp, -scale * px * cp, ct, st, theta, None),  # Eq 20 (theta)
        (scale * pz, -scale * (px * ct + py * st), cp, sp, phi, None),  # Eq 23, corrected (phi)
    ]
    return error, coordinates


def force_closure(psi, task_wrench, floor: float = DEFAULT_DENOMINATOR_FLOOR) -> RegulatorOutput:
    """The force-closure behaviour (Eq 16–24, Appendix B).

    The first-harmonic model (Eq 16) makes the metric (Eq 17) a sinusoid of
    each coordinate with the others fixed. Along ``theta_k`` (Eq 20):
    ``A = (2/n)(t_fy + (1/n) sum_{i!=k} sin theta_i cos phi_i) cos phi_k``,
    ``B = -(2/n)(t_fx + (1/n) sum_{i!=k} cos theta_i cos phi_i) cos phi_k``;
    along ``phi_k`` (Eq 23, corrected: see the module docstring)
    ``A = (2/n)(t_fz + (1/n) sum_{i!=k} sin phi_i)``,
    ``B = -(2/n)(t_fx cos theta_k + t_fy sin theta_k + (1/n) sum_{i!=k} cos(theta_i - theta_k) cos phi_i)``.
    :func:`sinusoid_regulator` gives the minimizer (Eq 21), ``eps*`` and the
    regulator slope (Eq 22, 24). In the plane (``d = 1``) ``phi = 0``.

    Args:
        psi: (..., n, d) contact coordinates, rad.
        task_wrench: (m,) or (..., m) task bias ``t`` (m = 3 planar, 6 spatial).
        floor: denominator floor of Eq 22 / 24, rad.
    """
    error, coordinates = _force_closure_parts(psi, task_wrench)
    parts = [sinusoid_regulator(a, b, c, s, x, floor, amplitude) for a, b, c, s, x, amplitude in coordinates]
    if len(parts) == 1:
        gradient, target, delta, excess = (p[..., None] for p in parts[0])
    else:
        gradient, target, delta, excess = (np.stack([p[i] for p in parts], axis=-1) for i in range(4))
    return RegulatorOutput(error, gradient, target, delta, excess)


def force_closure_coefficients(psi, task_wrench):
    """Eq 20's ``(A_theta_k, B_theta_k)``, two (..., n) arrays."""
    _, coordinates = _force_closure_parts(psi, task_wrench)
    return coordinates[0][0], coordinates[0][1]


def moment_closure(obj, psi, task_wrench, floor: float = DEFAULT_DENOMINATOR_FLOOR,
                   reference=None) -> RegulatorOutput:
    """The moment-closure behaviour (Eq 25–28) in the plane.

    Each contact is modelled by the facet it is on (Eq 25 with ``phi0 = 0``):
    the constant force ``-(cos theta0, sin theta0)`` and the moment
    ``m = r_theta / L``, ``r_theta = r0 tan(theta - theta0)``. The metric
    (Eq 26) is a convex quadratic in ``r_theta`` (Hessian ``G^T G``, Eq 15
    with no second term); along contact ``k``, with ``rho_m`` the moment
    residual, Eq 27's minimizer is ``r_k* = n L (t_mz - (1/n) sum_{i!=k} m_i)
    = r_k + n L rho_m``, the excess is ``eps - eps* = rho_m^2`` and
    ``theta_k* = theta0 + atan(r_k*/r0)`` (Eq 27, measured from +x). The
    regulator slope is Eq 28 with ``theta_k - theta_k* = atan(r_k/r0) -
    atan(r_k*/r0)`` (no wrapping needed: both lie within the face's
    half-plane).

    Args:
        obj: planar object; faces chosen on the float values of ``theta``.
        psi: (..., n, 1) contact coordinates, rad.
        task_wrench: (3,) or (..., 3) task bias.
        floor: denominator floor of Eq 28, rad.
        reference: optional float (..., n) angles on which the faces are
            chosen instead (needed for symbolic ``psi``).

    Solids (``obj.coordinate_dim == 2``, ``psi`` (..., n, 2)) are handled by
    :func:`spatial_moment_closure` (Eq 25–31).
    """
    if obj.coordinate_dim == 2:
        return spatial_moment_closure(obj, psi, task_wrench, floor, reference)
    psi = np.asarray(psi)
    if psi.shape[-1] != 1:
        raise ValueError("moment_closure here is planar; psi must have shape (..., n, 1)")
    n = psi.shape[-2]
    t_x, t_y, t_m = _bias_rows(task_wrench, (0, 1, 2))
    theta = psi[..., 0]
    facets = obj.facets(theta, reference)
    arm = obj.moment_arm
    a = np.tan(theta - facets.theta0)  # r_theta / r0
    # Force rows of the residual: -f = (cos theta0, sin theta0).
    rho_x = t_x + sum_contacts(facets.cos0) / n
    rho_y = t_y + sum_contacts(facets.sin0) / n
    rho_m = t_m - sum_contacts(facets.r0 * a) / (n * arm)  # Eq 25: m = r_theta / L
    error = (rho_x * rho_x + rho_y * rho_y + rho_m * rho_m)[..., 0]  # Eq 26
    b = a + ((n * arm) * rho_m) / facets.r0  # r_k* / r0, Eq 27
    excess = rho_m * rho_m + 0.0 * a
    delta = np.arctan2(a - b, 1.0 + a * b)
    gradient = quadratic_regulator_gradient(excess, delta, floor)  # Eq 28
    target = facets.theta0 + np.arctan(b)
    return RegulatorOutput(error, gradient[..., None], target[..., None], delta[..., None],
                           excess[..., None])


def facet_minimizers(r, G_r, rho):
    """Eq 27 and Eq 30: the surface coordinates that minimize the facet metric (Eq 26).

    Along contact ``k``'s surface coordinate ``r_c`` (the others fixed) the
    metric is the quadratic ``eps + s (r - r_c) + (h/2)(r - r_c)^2`` with
    ``s = d eps / d r_c = -(2/n) G_rc^T rho`` (Eq 11) and
    ``h = (2/n^2) |G_rc|^2`` (Eq 15, no second term: Eq 25 is linear in
    ``r``), minimized at ``r_c* = r_c - s / h``, ``eps - eps_c* = s^2 / (2 h)``.
    Expanded with Eq 25 this is Eq 27's ``r_bar_theta`` (as printed) and
    Eq 30's ``r*_phi``, whose printed ``-sin(theta0)`` on the ``m_x`` term is
    wrong: differentiating Eq 26 gives
    ``r*_phi = sin(theta0)_k [n t_mx + sum_{i!=k} (r_theta sin phi0 cos theta0 - r_phi sin theta0)]
    - cos(theta0)_k [n t_my + sum_{i!=k} (r_theta sin phi0 sin theta0 + r_phi cos theta0)]``
    (with ``L = 1``), consistent with Eq 25 and the corrected Eq 29.

    On a facet ``G_r_theta = (theta_hat x f)/L`` and ``G_r_phi = (phi_hat x f)/L``
    are orthogonal with equal norms, so the metric is isotropic in
    ``(r_theta, r_phi)``: the two one-coordinate minimizers together are the
    joint minimizer and the excesses add.

    Args:
        r: (..., n, d) surface coordinates.
        G_r: (..., n, m, d) their wrench Jacobians (Eq 25, 29).
        rho: (..., m) residual (Eq 10).

    Returns:
        ``(r_star, excess)``: (..., n, d) minimizers and (..., n, d)
        ``eps - eps_c*`` along each coordinate.
    """
    slope = sufficiency_gradient(G_r, rho)
    curvature = sufficiency_hessian_diagonal(G_r, None, rho)
    return r - slope / curvature, slope * slope / (2.0 * curvature)


def _wrapped(angle):
    return np.arctan2(np.sin(angle), np.cos(angle))


def metric_quadratic_regulator_gradient(excess, delta, metric, floor: float = DEFAULT_DENOMINATOR_FLOOR):
    """Appendix B in several coordinates: the slope of ``eps* + a (psi - psi*)^T M (psi - psi*)``.

    The three conditions of Appendix B (the value ``eps`` at ``psi_k``, the
    value ``eps*`` at ``psi_k*``, zero slope there) fix
    ``a = (eps - eps*) / (Delta^T M Delta)`` for a quadratic of shape ``M``;
    its slope at ``psi_k`` is ``2 (eps - eps*) M Delta / (Delta^T M Delta)``
    (Eq 28 and 31 together). With one coordinate this is Eq 22 / 28
    exactly. ``Delta`` is floored in norm (:func:`~drake_grasp.scalar.norm_floor`);
    where ``Delta^T M Delta`` vanishes the slope is zero.

    Args:
        excess: (..., n) ``eps - eps*``.
        delta: (..., n, d) ``psi_k - psi_k*``.
        metric: (..., n, d, d) symmetric positive semi-definite ``M``.
    """
    delta = norm_floor(delta, floor)
    d = delta.shape[-1]
    m_delta = stack_last([sum(metric[..., a, b] * delta[..., b] for b in range(d)) for a in range(d)])
    quadratic = sum(delta[..., a] * m_delta[..., a] for a in range(d))
    scale = 2.0 * excess
    if np.asarray(quadratic).dtype != object:
        positive = quadratic > 0.0
        scale = np.where(positive, scale, 0.0) / np.where(positive, quadratic, 1.0)
    else:
        scale = scale / quadratic
    return np.asarray(scale)[..., None] * m_delta


def spatial_moment_closure(obj, psi, task_wrench, floor: float = DEFAULT_DENOMINATOR_FLOOR,
                           reference=None) -> RegulatorOutput:
    """The moment-closure behaviour on a solid (Eq 25–31), ``psi = (theta, phi)``.

    Model and metric. Each contact is modelled by its facet (Eq 25; a curved
    surface by its tangent plane at the float contact) with perpendicular
    ``(r0, theta0, phi0)`` and frame ``(n_hat, theta_hat, phi_hat)`` (Fig 5);
    its surface coordinates ``(r_theta, r_phi)`` are those of the ray-cast
    point (:func:`~drake_grasp.wrench.facet_surface_coordinates`). The metric
    (Eq 26) is a convex quadratic in them, minimized at ``(r_theta*, r_phi*)``
    (:func:`facet_minimizers`: Eq 27, and Eq 30 with its sign corrected).

    Targets. The printed ``theta_k* = tan^-1(r_theta*/r0)`` (Eq 27) and
    ``phi_k* = tan^-1(r_phi*/r0)`` (Eq 30) mix surface and polar coordinates:
    even measured from the perpendicular (``theta0 + ...``, ``phi0 + ...``)
    they are the direction of the minimizing point only on a vertical facet
    (``phi0 = 0``, for theta) or on the facet's meridian (``r_theta = 0``, for
    phi); on a tilted facet they do not separate. The code uses the direction
    angles of the minimizing surface point itself,
    ``p* = r0 n_hat + r_theta* theta_hat + r_phi* phi_hat`` seen from the
    centroid: ``theta_k* = atan2(p*_y, p*_x)``,
    ``phi_k* = atan2(p*_z, (p*_x^2 + p*_y^2)^(1/2))``, i.e. in closed form
    ``theta_k* = theta0 + atan2(r_theta*, r0 cos phi0 - r_phi* sin phi0)``
    and ``phi_k* = atan2(r0 sin phi0 + r_phi* cos phi0,
    ((r0 cos phi0 - r_phi* sin phi0)^2 + r_theta*^2)^(1/2))``, written on the
    branch of the current coordinate (``(theta + pi, pi - phi)`` when
    ``cos phi < 0``); ``Delta = psi_k - psi_k*`` is wrapped to (-pi, pi].

    Regulator (Eq 28, 31). The excess ``eps - eps*`` is that of the joint
    minimizer (the sum of the two one-coordinate excesses, the metric being
    isotropic). One slope per coordinate, ``2 (eps - eps*) / (psi - psi*)``,
    cannot be used as printed: on a facet crossed by the z axis (around a
    pole) a coordinate's difference can vanish while the excess does not, and
    the slope diverges. The slope used is the 2-D Appendix B regulator
    (:func:`metric_quadratic_regulator_gradient`) with the shape
    ``M = J^T J`` of the facet metric pulled back to ``psi``
    (``J = d(r_theta, r_phi)/d(theta, phi)``): near the target it equals the
    true gradient of Eq 26, it vanishes only at the target, and at
    ``phi = phi0 = 0`` it is the planar Eq 28 (``M`` diagonal).

    Args:
        obj: a solid (:mod:`drake_grasp.solids`).
        psi: (..., n, 2) contact coordinates, rad.
        task_wrench: (6,) or (..., 6) task bias.
        floor: floor of ``|Delta|``, rad.
        reference: optional float (..., n, 2) coordinates on which the
            facets (and the branch) are chosen (needed for symbolic ``psi``).

    Returns:
        :class:`RegulatorOutput` with ``target`` the direction angles of
        ``p*``, ``delta`` the wrapped differences and ``excess`` the joint
        excess in both coordinates.
    """
    psi = np.asarray(psi)
    if psi.ndim < 2 or psi.shape[-1] != 2:
        raise ValueError("spatial moment closure needs psi of shape (..., n, 2)")
    _, theta0, phi0, r0 = obj.facets(psi, reference)
    r, J, _ = facet_surface_coordinates(psi, theta0, phi0, r0)
    w, G_r = facet_wrench(theta0, r[..., 0], obj.moment_arm, phi0, r[..., 1])  # Eq 25
    rho = residual(w, task_wrench)
    error = dot_last(rho, rho)  # Eq 26
    r_star, excesses = facet_minimizers(r, G_r, rho)  # Eq 27, 30
    excess = excesses[..., 0] + excesses[..., 1]
    normal, theta_hat, phi_hat = facet_frame(theta0, phi0)
    p = [r0 * normal[i] + r_star[..., 0] * theta_hat[i] + r_star[..., 1] * phi_hat[i] for i in range(3)]
    choice = float_values(psi) if reference is None else np.broadcast_to(
        np.asarray(reference, dtype=float), psi.shape)
    branch = np.where(np.cos(choice[..., 1]) < 0.0, -1.0, 1.0)
    theta_star = np.arctan2(branch * p[1], branch * p[0])
    phi_star = np.arctan2(p[2], branch * np.sqrt(p[0] * p[0] + p[1] * p[1]))
    delta = stack_last([_wrapped(psi[..., 0] - theta_star), _wrapped(psi[..., 1] - phi_star)])
    metric = np.stack([np.stack([(J[..., :, a] * J[..., :, b]).sum(axis=-1) for b in range(2)], axis=-1)
                       for a in range(2)], axis=-2)
    gradient = metric_quadratic_regulator_gradient(excess, delta, metric, floor)  # Eq 28, 31
    excess_both = stack_last([excess, excess])
    return RegulatorOutput(error, gradient, stack_last([theta_star, phi_star]), delta, excess_both)


# ----------------------------------------------------------------------------
# Composition (Eq 32–36, Appendix D) and the controller (Eq 37).


@dataclass(frozen=True)
class LuceParameters:
    """The switching surface of two behaviours in the error plane (§3.1.4, App D).

    Attributes:
        r: length of the perpendicular constructor of the switching line.
        theta: orientation of the perpendicular constructor, rad.
        sigma: gradient magnitude of the activation at the switching line.

    The published values are ``r = 0.01, theta = 0, sigma = 500``.
    """

    r: float = 0.01
    theta: float = 0.0
    sigma: float = 500.0

    def __post_init__(self):
        for name in ("r", "theta", "sigma"):
            value = getattr(self, name)
            if not isinstance(value, (int, float)) or not math.isfinite(value):
                raise ValueError(f"Luce parameter {name} must be a finite number, got {value!r}")
        if self.sigma <= 0:
            raise ValueError(f"Luce parameter sigma must be positive, got {self.sigma}")
        if self.r < 0:
            raise ValueError(f"Luce parameter r must be non-negative, got {self.r}")

    def coefficients(self):
        """``(K0, K1, b0, b1)`` of ``gamma_0 = K0 eps_0 + b0``, ``gamma_1 = K1 eps_1 + b1`` (App D).

        ``b0 = -2 r sigma``, ``b1 = -b0``, ``K0 = 4 sigma cos(theta)``,
        ``K1 = -4 sigma sin(theta)``: the line ``A0 = A1 = 1/2`` is
        ``cos(theta) eps_0 + sin(theta) eps_1 = r`` and ``|grad A0| = sigma`` on it.
        """
        b0 = -2.0 * self.r * self.sigma
        return 4.0 * self.sigma * math.cos(self.theta), -4.0 * self.sigma * math.sin(self.theta), b0, -b0


def luce_rule(gammas):
    """Eq 32: ``A_i = exp(gamma_i) / sum_j exp(gamma_j)`` over the last axis (float arrays)."""
    gammas = np.asarray(gammas, dtype=float)
    shifted = np.exp(gammas - gammas.max(axis=-1, keepdims=True))
    return shifted / shifted.sum(axis=-1, keepdims=True)


class LuceComposition:
    """The published composition: Luce's rule on the error plane (Eq 32–35, App D).

    ``gamma_FC = K0 eps_FC + b0``, ``gamma_MC = K1 eps_MC + b1`` and
    ``A_FC = e^(gamma_FC - gamma_MC) / (1 + e^(gamma_FC - gamma_MC))``
    (Eq 34, evaluated without overflow), ``A_MC = 1 - A_FC`` (Eq 35).
    """

    name = "published"

    def __init__(self, parameters: LuceParameters = LuceParameters()):
        self.parameters = parameters
        self._k0, self._k1, self._b0, self._b1 = parameters.coefficients()

    def switching_value(self, error_fc, error_mc):
        """``gamma_FC - gamma_MC``: positive where force closure dominates."""
        return (self._k0 * error_fc + self._b0) - (self._k1 * error_mc + self._b1)

    def activations(self, error_fc, error_mc, gradient_fc=None, gradient_mc=None):
        """``(A_FC, A_MC)``, each with the shape of the errors (Eq 34–35)."""
        a_fc = logistic(self.switching_value(error_fc, error_mc))
        return a_fc, 1.0 - a_fc

    def to_dict(self) -> dict:
        return {"variant": self.name, "r": self.parameters.r, "theta": self.parameters.theta,
                "sigma": self.parameters.sigma}


class GradientWeightedLuceComposition(LuceComposition):
    """A gradient-weighted composition (not in the paper; opt-in as ``"gradient_weighted"``).

    Luce's rule with each behaviour's strength weighted by the magnitude of
    its regulator gradient, ``A_i ∝ |g_i| e^(gamma_i)``: the paper's §1.1
    weighs "the local gradient of the performance indices, and the ability of
    the robot to address each gradient", and a behaviour with nothing left to
    correct should not hold the activation. With the published surface, a
    contact configuration in which force closure is switched off while the
    moment-closure model has no gradient (the circle: every tangent-line
    moment is zero) stalls at ``eps_FC ~ r``; weighted, force closure keeps
    the activation there and converges. Where both gradients vanish the
    published activation is used. Near a moment-closure minimum ``|g_MC|``
    vanishes while ``|g_FC|`` does not, so force closure takes the
    activation back and the two behaviours negotiate: on the catalog this
    takes 2 to 4 times the published number of steps. The improved variant
    is :class:`ExactSlopeLuceComposition`.
    """

    name = "gradient_weighted"

    def activations(self, error_fc, error_mc, gradient_fc=None, gradient_mc=None):
        if gradient_fc is None or gradient_mc is None:
            raise ValueError("the gradient-weighted composition needs both behaviours' gradients")
        switching = self.switching_value(error_fc, error_mc)
        norm_fc = np.sqrt(_sum_squares(gradient_fc))
        norm_mc = np.sqrt(_sum_squares(gradient_mc))
        # A_FC = logistic(switching + log(|g_FC| / |g_MC|)), written without logs.
        weighted_fc = norm_fc * logistic(switching)
        weighted_mc = norm_mc * (1.0 - logistic(switching))
        total = weighted_fc + weighted_mc
        published = logistic(switching)
        if np.asarray(total).dtype != object:
            total = np.asarray(total, dtype=float)
            safe = np.where(total > 0.0, total, 1.0)
            a_fc = np.where(total > 0.0, weighted_fc / safe, published)
        else:
            a_fc = weighted_fc / total
        return a_fc, 1.0 - a_fc


def _sum_squares(gradient):
    g = np.asarray(gradient)
    g = g.reshape(g.shape[:-2] + (-1,))
    return dot_last(g, g)


def unmodelled_slope_share(obj, psi, task_wrench, reference=None):
    """The share of the exact metric's slope that the moment-closure model cannot see.

    With ``g_S`` the gradient of the exact ``epsilon_S`` (Eq 10-12 with the
    exact wrench, Eq 6) and ``g_MC`` the gradient of the moment-closure
    metric (Eq 26, each contact on its facet, Eq 25), ``u = g_S - g_MC`` is
    the part of the real slope the local planar model misses -- the facet
    model holds the contact force constant, so on a curved surface it
    misses the change of the normal -- and
    ``share = |u|^2 / (|u|^2 + |g_MC|^2)`` (0 where both vanish), shape (...).

    On a polygon the facet model *is* the exact wrench of a contact on its
    face, so ``u = 0`` and the share is 0 (returned without evaluating the
    models). On the circle every tangent-line moment is zero, so
    ``g_MC = 0`` while ``g_S`` is the first-harmonic gradient (Eq 18): the
    share is 1 wherever the real surface still slopes.

    Args:
        obj: the object.
        psi: (..., n, d) contact coordinates (solids: the facet model of
            :func:`~drake_grasp.wrench.facet_model_wrench` in space; on a
            polyhedron ``u = 0`` and the share is 0, on the sphere it is 1
            wherever the real surface still slopes, as on the circle).
        task_wrench: the task bias ``t``.
        reference: optional float angles for the choice of facets.
    """
    from .sufficiency import residual as _residual, sufficiency_gradient as _gradient
    from .scalar import try_float_values
    from .wrench import exact_wrench, facet_model_wrench

    psi = np.asarray(psi)
    shape = psi.shape[:-2]
    if obj.facet_model_is_exact:
        return np.zeros(shape)
    exact = exact_wrench(obj, psi, reference)
    facet = facet_model_wrench(obj, psi, reference)
    g_exact = _gradient(exact.G, _residual(exact.w, task_wrench))
    g_facet = _gradient(facet.G, _residual(facet.w, task_wrench))
    unseen = _sum_squares(g_exact - g_facet)
    seen = _sum_squares(g_facet)
    total = unseen + seen
    if np.asarray(total).dtype != object:
        total = np.asarray(total, dtype=float)
        return np.where(total > 0.0, unseen / np.where(total > 0.0, total, 1.0), 0.0)
    values = try_float_values(total)
    if values is None or np.all(values > 0.0):
        return unseen / total
    if np.all(values == 0.0):
        return np.zeros(shape)
    out = np.asarray(unseen / np.where(values > 0.0, total, 1.0), dtype=object)
    out[values == 0.0] = 0.0
    return out


class ExactSlopeLuceComposition(LuceComposition):
    """The improved composition (not in the paper; opt-in as ``"improved"``).

    Luce's rule as published (Eq 34-35) decides between the behaviours; the
    moment-closure share is then handed back to force closure in proportion
    to the part of the exact metric's slope that the moment-closure model
    cannot see (:func:`unmodelled_slope_share`):
    ``A_FC = A_FC^pub + (1 - A_FC^pub) share``, ``A_MC = 1 - A_FC``.

    Why. Moment closure refines a grasp on the contacts' *facets* (§3.1.3).
    On a curved surface its tangent-line model holds the contact force
    constant, so once the published surface switches force closure off
    (``eps_FC`` below ``r``) nothing removes the remaining force error: on
    the circle every trial stalls at ``eps_S`` of about 0.007. The slope
    that the exact wrench shows there (the contact normal and its rate of
    change, both local) and the facet model does not is what force
    closure's model describes. On every polygon the share is 0 and this
    composition *is* the published one: same activations, same
    trajectories. Unlike :class:`GradientWeightedLuceComposition` it never
    hands the activation back near a moment-closure minimum of a polygon,
    so the behaviours do not negotiate.

    It needs the contact configuration, ``configuration=(obj, psi, task,
    reference)``, which :func:`wrench_closure_step` and the composition
    system pass when ``needs_configuration`` is set.
    """

    name = "improved"
    needs_configuration = True

    def activations(self, error_fc, error_mc, gradient_fc=None, gradient_mc=None, configuration=None):
        if configuration is None:
            raise ValueError("the exact-slope composition needs the contact configuration "
                             "(obj, psi, task, reference)")
        published = logistic(self.switching_value(error_fc, error_mc))
        share = unmodelled_slope_share(*configuration)
        a_fc = published + (1.0 - published) * share
        return a_fc, 1.0 - a_fc


COMPOSITIONS = {"published": LuceComposition, "improved": ExactSlopeLuceComposition,
                "gradient_weighted": GradientWeightedLuceComposition}


def make_composition(variant: str = "published", parameters: LuceParameters = LuceParameters()):
    """The composition called ``variant``: ``"published"`` (Eq 32-35), ``"improved"``
    (:class:`ExactSlopeLuceComposition`) or ``"gradient_weighted"``."""
    try:
        return COMPOSITIONS[variant](parameters)
    except KeyError:
        raise ValueError(f"unknown composition variant {variant!r}; choose from "
                         f"{', '.join(COMPOSITIONS)}") from None


def composite_gradient(activation_fc, gradient_fc, gradient_mc):
    """Eq 36: ``A_FC d eps_FC/d psi_k + A_MC d eps_MC/d psi_k`` with ``A_MC = 1 - A_FC``."""
    a = np.asarray(activation_fc)[..., None, None]
    return a * gradient_fc + (1.0 - a) * gradient_mc


def control_step(gradient, gain: float):
    """Eq 37: ``Delta psi_k = -K_WC d eps / d psi_k``."""
    return -gain * np.asarray(gradient)


@dataclass
class WrenchClosureStep:
    """Everything one control step computes (Eq 17–37)."""

    force_closure: RegulatorOutput
    moment_closure: RegulatorOutput
    activation_fc: np.ndarray
    gradient: np.ndarray
    step: np.ndarray

    @property
    def activation_mc(self):
        return 1.0 - self.activation_fc


def wrench_closure_step(obj, psi, task_wrench, gain: float, composition,
                        floor: float = DEFAULT_DENOMINATOR_FLOOR, reference=None) -> WrenchClosureStep:
    """One control step of the wrench-closure composition: all n contacts once (Eq 37).

    Args:
        obj: the object (its facets feed moment closure).
        psi: (..., n, d) contact coordinates.
        task_wrench: task bias ``t``.
        gain: ``K_WC`` (> 0).
        composition: a :class:`LuceComposition` (or the improved variant).
        floor: denominator floor of the regulators.
        reference: optional float angles for the moment-closure face choice.
    """
    fc = force_closure(psi, task_wrench, floor)
    mc = moment_closure(obj, psi, task_wrench, floor, reference)
    if getattr(composition, "needs_configuration", False):
        a_fc, _ = composition.activations(fc.error, mc.error, fc.gradient, mc.gradient,
                                          configuration=(obj, psi, task_wrench, reference))
    else:
        a_fc, _ = composition.activations(fc.error, mc.error, fc.gradient, mc.gradient)
    gradient = composite_gradient(a_fc, fc.gradient, mc.gradient)
    return WrenchClosureStep(fc, mc, a_fc, gradient, control_step(gradient, gain))
