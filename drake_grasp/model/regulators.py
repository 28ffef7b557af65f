"""The quadratic regulators of Appendix B: the slope a behaviour's controller descends.

A behaviour evaluates its metric and, per contact coordinate, a convex
quadratic along that coordinate with the same current value and the same
minimum as the metric (Eq 48–51); the slope of that quadratic at the current
coordinate is the regulator gradient (Eq 22, 24, 28, 31). This module holds
the regulators and the record a behaviour returns (:class:`RegulatorOutput`);
the behaviours are in :mod:`drake_grasp.model.behaviours`.

Corrections to the printed equations:

* Eq 22 / 24 / 28 / 31: the floor of the denominator must keep the sign,
  ``sign(d) max(eps, |d|)``, and ``d = theta_k - theta_k*`` is wrapped to
  (-pi, pi]; the printed ``max(eps, theta_k - theta_k*)`` turns every
  negative difference into ``+eps`` and reverses the descent.
* Eq 51: the quadratic is ``a (theta - theta_k*)^2 + eps*``; the printed form
  drops the square (its slope, Eq 22, is right); :func:`quadratic_regulator_value`.

Every function is scalar-generic.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from drake_grasp.base.scalar import hypot, norm_floor, signed_floor, stack_last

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
    denominator is floored with its sign kept (see :func:`~drake_grasp.base.scalar.signed_floor`).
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


def metric_quadratic_regulator_gradient(excess, delta, metric, floor: float = DEFAULT_DENOMINATOR_FLOOR):
    """Appendix B in several coordinates: the slope of ``eps* + a (psi - psi*)^T M (psi - psi*)``.

    The three conditions of Appendix B (the value ``eps`` at ``psi_k``, the
    value ``eps*`` at ``psi_k*``, zero slope there) fix
    ``a = (eps - eps*) / (Delta^T M Delta)`` for a quadratic of shape ``M``;
    its slope at ``psi_k`` is ``2 (eps - eps*) M Delta / (Delta^T M Delta)``
    (Eq 28 and 31 together). With one coordinate this is Eq 22 / 28
    exactly. ``Delta`` is floored in norm (:func:`~drake_grasp.base.scalar.norm_floor`);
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
