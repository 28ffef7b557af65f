"""The wrench-closure behaviours (paper Table 2): force closure and moment closure, each a
named behaviour of one signature, and one control step of their composition (Eq 16–31, 37).

Each behaviour evaluates its own model of the object, its error and, per
contact coordinate, a *quadratic regulator* (Appendix B,
:mod:`drake_grasp.model.regulators`): a convex quadratic along that coordinate with
the same current value and the same minimum as the behaviour's metric, whose
slope is the gradient the controller descends. A behaviour is known to the
composition, the systems and the Diagram builders by a :class:`NamedBehaviour`:
a key (``"fc"``, ``"mc"``: the ports ``error_fc``, ``gradient_mc``, ... and
the reported ``epsilon_fc``, ``activation_fc``), a name and its evaluation
``evaluate(obj, psi, task_wrench, floor, reference) -> RegulatorOutput``.
The composition (Luce's rule, Eq 32–36) is :mod:`drake_grasp.model.composition`.

Corrections to the printed equations (each also noted where it is used):

* Eq 20: the amplitude is ``(A^2 + B^2)^(1/2)`` (printed so) and the phase is
  ``psi_k = atan2(A, B)``; with ``tan^-1(A/B)`` the quadrant is lost.
* Eq 21: ``theta_k* = -atan2(A, B)``. The printed ``-tan^-1(A/B)`` is the
  *maximum* whenever ``B < 0`` (condition (B) fails there).
* Eq 22 / 24 / 28 / 31: the floor of the denominator keeps the sign
  (:mod:`drake_grasp.model.regulators`).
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
  regulator :func:`~drake_grasp.model.regulators.metric_quadratic_regulator_gradient`
  (Eq 28 in the plane).

Every function is scalar-generic; the regulators' sinusoidal and quadratic
structure is derived from the generic gradient and Hessian of Eq 11–15.
The names of :mod:`drake_grasp.model.regulators` and :mod:`drake_grasp.model.composition`
are also importable from here.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from drake_grasp.model.composition import composite_gradient, control_step
from drake_grasp.model.regulators import (
    DEFAULT_DENOMINATOR_FLOOR,
    RegulatorOutput,
    metric_quadratic_regulator_gradient,
    quadratic_regulator_gradient,
    sinusoid_regulator,
)
from drake_grasp.base.scalar import dot_last, float_values, hypot, signed_floor, stack_last, sum_contacts
from drake_grasp.model.sufficiency import residual, sufficiency_gradient, sufficiency_hessian_diagonal
from drake_grasp.base.wrench import facet_frame, facet_surface_coordinates, facet_wrench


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
    return _per_coordinate_output(error, parts)


def _per_coordinate_output(error, parts) -> RegulatorOutput:
    """A :class:`RegulatorOutput` of ``(gradient, target, delta, excess)`` per coordinate, each (..., n)."""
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

    Objects of the spatial wrench (``obj.wrench_dim == 6``: the solids, ``psi`` (..., n, 2)) are
    handled by :func:`spatial_moment_closure` (Eq 25–31): Eq 25–28 are written for the planar
    wrench ``(f_x, f_y, m_z)``.
    """
    if obj.wrench_dim == 6:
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


def spatial_moment_closure(obj, psi, task_wrench, floor: float = DEFAULT_DENOMINATOR_FLOOR,
                           reference=None) -> RegulatorOutput:
    """The moment-closure behaviour on a solid (Eq 25–31), ``psi = (theta, phi)``.

    Model and metric. Each contact is modelled by its facet (Eq 25; a curved
    surface by its tangent plane at the float contact) with perpendicular
    ``(r0, theta0, phi0)`` and frame ``(n_hat, theta_hat, phi_hat)`` (Fig 5);
    its surface coordinates ``(r_theta, r_phi)`` are those of the ray-cast
    point (:func:`~drake_grasp.base.wrench.facet_surface_coordinates`). The metric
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
        obj: a solid (:mod:`drake_grasp.geometry.solids`).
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
# The regulators normalized by their curvature (the "normalized" variant).


def balanced_curvature(num_contacts: int) -> float:
    """``2 / n^2``: the amplitude ``R`` of Eq 20 / 23 when the other contacts balance.

    Along one coordinate the force-closure metric is the sinusoid
    ``eps* + R (1 - cos(x - x*))`` (:func:`~drake_grasp.model.regulators.sinusoid_regulator`),
    whose curvature at its minimum is ``R = (2/n) |rho^(k)|`` (times ``cos phi_k``
    along ``theta_k``), ``rho^(k)`` the residual of the other contacts. When they
    balance contact k (``rho^(k) = -u_k / n``, a null space) ``R = 2 / n^2``.
    """
    return 2.0 / (num_contacts * num_contacts)


def normalized_force_closure(psi, task_wrench, floor: float = DEFAULT_DENOMINATOR_FLOOR) -> RegulatorOutput:
    """Force closure (Eq 16–24) with each regulator divided by the metric's curvature at its minimum.

    The quadratic regulator of Eq 22 / 24 has the slope ``2 (eps - eps*) / (x - x*)``;
    along a coordinate the metric (Eq 17) is the sinusoid of amplitude ``R``
    (Eq 20, 23; :func:`balanced_curvature`), whose curvature at the minimizer
    ``x*`` (Eq 21) is ``R``. The slope divided by ``R`` is ``4 sin^2(Delta/2) / Delta``
    (``Delta = x - x*``): ``Delta`` near the minimum, so Eq 37 moves the contact the
    fraction ``K_WC`` of the way to ``x*`` per step, whatever ``n`` and however far
    the other contacts are from balance (the published slope is ``R Delta``); at
    most ``4 / pi`` at the maximum (``Delta = pi``), so no step jumps across it.
    ``R`` is floored at ``2 / n^2`` (:func:`balanced_curvature`, with
    :func:`~drake_grasp.base.scalar.signed_floor`): where the other contacts nearly
    cancel (``R`` small) the minimizer turns fast with them and the step is the
    published one scaled by ``n^2 / 2``. Along ``theta_k`` of a solid ``R`` carries
    ``cos phi_k``: dividing by it keeps the step on the sphere, ``cos phi_k Delta theta``,
    from vanishing near a pole (down to the floor).

    Same error, targets, differences and excesses as :func:`force_closure`.
    """
    error, coordinates = _force_closure_parts(psi, task_wrench)
    curvature_floor = balanced_curvature(np.asarray(psi).shape[-2])
    parts = []
    for a, b, c, s, x, amplitude in coordinates:
        gradient, target, delta, excess = sinusoid_regulator(a, b, c, s, x, floor, amplitude)
        curvature = signed_floor(hypot(a, b) if amplitude is None else amplitude, curvature_floor)
        parts.append((gradient / curvature, target, delta, excess))
    return _per_coordinate_output(error, parts)


def normalized_moment_closure(obj, psi, task_wrench, floor: float = DEFAULT_DENOMINATOR_FLOOR,
                              reference=None) -> RegulatorOutput:
    """Moment closure (Eq 25–31) with its regulator divided by its curvature: the slope is
    ``Delta = psi_k - psi_k*``.

    Appendix B fits ``f = eps* + a Delta^T M Delta`` with ``a = (eps - eps*) /
    (Delta^T M Delta)`` (``M = 1`` in the plane, Eq 28; the facet metric's shape in
    space, Eq 28 and 31 together, :func:`spatial_moment_closure`); its slope at
    ``psi_k`` is ``2 a M Delta`` and its curvature ``2 a M``, so slope over curvature
    (a Newton step on the regulator) is ``Delta``. The facet metric (Eq 26) is a
    convex quadratic in the surface coordinates with the closed-form minimizer of
    Eq 27 / 30 (:func:`facet_minimizers`), and Eq 37 with this slope moves every
    contact the fraction ``K_WC`` of the way to it per step: the moment residual
    falls geometrically, by about ``1 - K_WC`` per step, instead of by the published
    ``2 K_WC (r0 / L)^2 / n`` (which is small on solids, where ``L`` is set by
    far corners). All n contacts move at once (a Jacobi iteration on the shared
    residual), which is stable while ``n K_WC < 2``.

    Same error, targets, differences and excesses as :func:`moment_closure`.
    """
    out = moment_closure(obj, psi, task_wrench, floor, reference)
    return RegulatorOutput(out.error, np.asarray(out.delta), out.target, out.delta, out.excess)


# ----------------------------------------------------------------------------
# The named behaviours and one control step of their composition (Eq 37).


@dataclass(frozen=True)
class NamedBehaviour:
    """A behaviour as the composition, the systems and the Diagram builders know it.

    Attributes:
        key: short name; the ports ``error_<key>`` / ``gradient_<key>`` of the
            composition system and the reported ``epsilon_<key>``,
            ``activation_<key>`` (``"fc"``, ``"mc"``).
        name: the behaviour's name (of its system in a Diagram).
        evaluate: ``evaluate(obj, psi, task_wrench, floor, reference) -> RegulatorOutput``
            (Eq 17–31 for the two wrench-closure behaviours).
    """

    key: str
    name: str
    evaluate: Callable[..., RegulatorOutput]

    def __call__(self, obj, psi, task_wrench, floor: float = DEFAULT_DENOMINATOR_FLOOR,
                 reference=None) -> RegulatorOutput:
        return self.evaluate(obj, psi, task_wrench, floor, reference)


def force_closure_of(obj, psi, task_wrench, floor: float = DEFAULT_DENOMINATOR_FLOOR,
                     reference=None) -> RegulatorOutput:
    """:func:`force_closure` in the behaviour signature: its first-harmonic model (Eq 16) is the
    same for every object and needs no facets, so ``obj`` and ``reference`` are not used."""
    return force_closure(psi, task_wrench, floor)


def normalized_force_closure_of(obj, psi, task_wrench, floor: float = DEFAULT_DENOMINATOR_FLOOR,
                                reference=None) -> RegulatorOutput:
    """:func:`normalized_force_closure` in the behaviour signature (``obj``, ``reference`` unused)."""
    return normalized_force_closure(psi, task_wrench, floor)


FORCE_CLOSURE = NamedBehaviour("fc", "force_closure", force_closure_of)
MOMENT_CLOSURE = NamedBehaviour("mc", "moment_closure", moment_closure)
#: The wrench-closure behaviours, in the order of their gains (App D) and reports.
WRENCH_CLOSURE_BEHAVIOURS = (FORCE_CLOSURE, MOMENT_CLOSURE)
NORMALIZED_FORCE_CLOSURE = NamedBehaviour("fc", "force_closure", normalized_force_closure_of)
NORMALIZED_MOMENT_CLOSURE = NamedBehaviour("mc", "moment_closure", normalized_moment_closure)
#: The same two behaviours with their regulators normalized by their curvature (same keys and names).
NORMALIZED_BEHAVIOURS = (NORMALIZED_FORCE_CLOSURE, NORMALIZED_MOMENT_CLOSURE)

#: The behaviours a composition composes, by its ``behaviour_set``
#: (:attr:`~drake_grasp.model.composition.LuceComposition.behaviour_set`).
BEHAVIOUR_SETS = {"wrench_closure": WRENCH_CLOSURE_BEHAVIOURS, "normalized": NORMALIZED_BEHAVIOURS}


def behaviours_of(composition) -> tuple:
    """The :class:`NamedBehaviour` s that ``composition`` composes (:data:`BEHAVIOUR_SETS`)."""
    return BEHAVIOUR_SETS[composition.behaviour_set]


def behaviour_index(behaviours, key: str) -> int:
    """The position of the behaviour called ``key`` among ``behaviours`` (``ValueError`` if absent)."""
    for index, behaviour in enumerate(behaviours):
        if behaviour.key == key:
            return index
    raise ValueError(f"no behaviour {key!r} among {', '.join(b.key for b in behaviours)}")


@dataclass
class WrenchClosureStep:
    """Everything one control step computes (Eq 17–37), per behaviour.

    Attributes:
        behaviours: the :class:`NamedBehaviour` of each entry below.
        outputs: each behaviour's :class:`~drake_grasp.model.regulators.RegulatorOutput`.
        activations: each behaviour's activation (Eq 32–35), shape (...).
        gradient: (..., n, d) the composite gradient (Eq 36).
        step: (..., n, d) the change of the contact coordinates (Eq 37).
    """

    behaviours: tuple
    outputs: tuple
    activations: list
    gradient: np.ndarray
    step: np.ndarray

    def output(self, key: str) -> RegulatorOutput:
        return self.outputs[behaviour_index(self.behaviours, key)]

    def activation(self, key: str):
        return self.activations[behaviour_index(self.behaviours, key)]

    @property
    def force_closure(self) -> RegulatorOutput:
        return self.output("fc")

    @property
    def moment_closure(self) -> RegulatorOutput:
        return self.output("mc")

    @property
    def activation_fc(self):
        return self.activation("fc")

    @property
    def activation_mc(self):
        return self.activation("mc")


def wrench_closure_step(obj, psi, task_wrench, gain: float, composition,
                        floor: float = DEFAULT_DENOMINATOR_FLOOR, reference=None,
                        behaviours=None, strength_bias=None) -> WrenchClosureStep:
    """One control step of the composition of ``behaviours``: all n contacts once (Eq 37).

    Args:
        obj: the object (its facets feed moment closure).
        psi: (..., n, d) contact coordinates.
        task_wrench: task bias ``t``.
        gain: ``K_WC`` (> 0).
        composition: a :class:`~drake_grasp.model.composition.LuceComposition` (or a variant).
        floor: denominator floor of the regulators.
        reference: optional float angles for the moment-closure face choice.
        behaviours: the :class:`NamedBehaviour` s composed (default: the composition's,
            :func:`behaviours_of`).
        strength_bias: optional per-behaviour offsets of the strengths ``gamma_i``
            (:meth:`~drake_grasp.model.composition.LuceComposition.activations`), each (...).
    """
    behaviours = behaviours_of(composition) if behaviours is None else behaviours
    outputs = tuple(behaviour(obj, psi, task_wrench, floor, reference) for behaviour in behaviours)
    errors = [output.error for output in outputs]
    gradients = [output.gradient for output in outputs]
    extra = {"configuration": (obj, psi, task_wrench, reference)} if composition.needs_configuration else {}
    if strength_bias is not None:
        extra["bias"] = strength_bias
    activations = composition.activations(errors, gradients, **extra)
    gradient = composite_gradient(activations, gradients)
    return WrenchClosureStep(tuple(behaviours), outputs, activations, gradient, control_step(gradient, gain))
