"""The composition of behaviours by Luce's rule and the controller (paper §3.1.4, Eq 32–37, App D).

A composition turns the behaviours' errors (and, for some variants, their
regulator gradients or the contact configuration) into one activation per
behaviour; the composite gradient is ``sum_i A_i g_i`` (Eq 36) and a control
step descends it (Eq 37). Every composition takes *lists*, one entry per
behaviour, in the order of the behaviours (:data:`~drake_grasp.model.behaviours.WRENCH_CLOSURE_BEHAVIOURS`:
force closure, then moment closure):

* Luce's rule (Eq 32) for any number of behaviours, with the strengths
  ``gamma_i = K_i eps_i + b_i`` (:class:`LuceComposition`, ``gains``);
* the switching line of App D, ``(r, theta, sigma)`` (:class:`LuceParameters`),
  gives the gains of two behaviours, and for two Eq 32 is Eq 34–35.

Correction to the printed equations (App D): ``|grad A0| = A0 A1 (K0^2 +
K1^2)^(1/2)`` and ``sigma = (K0^2 + K1^2)^(1/2) / 4`` are non-negative
(printed with a minus sign, and Eq 58 as ``sigma^2 = |grad A0|``); the final
``b0 = -2 r sigma``, ``K0 = 4 sigma cos(theta)``, ``K1 = -4 sigma sin(theta)``
are right and are what :class:`LuceParameters` uses.

The variants are registered in :data:`COMPOSITIONS` (the command line's
choices). Every function is scalar-generic unless it says otherwise.
"""

from __future__ import annotations

import functools
import math
import operator
from dataclasses import dataclass

import numpy as np

from drake_grasp.base.scalar import dot_last, logistic, try_float_values
from drake_grasp.model.sufficiency import residual, sufficiency_gradient
from drake_grasp.base.wrench import exact_wrench, facet_model_wrench


#: The largest gain ``|K_i|`` or bias ``|b_i|`` of the switching surface (App D): beyond it the
#: strengths ``gamma_i = K_i eps_i + b_i`` and their differences are no longer finite floats.
LUCE_COEFFICIENT_LIMIT = 1e300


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
        if 4.0 * self.sigma > LUCE_COEFFICIENT_LIMIT or 2.0 * self.r * self.sigma > LUCE_COEFFICIENT_LIMIT:
            raise ValueError(f"Luce parameters sigma = {self.sigma:g}, r = {self.r:g} are too large: the gains "
                             f"4 sigma and 2 r sigma must be at most {LUCE_COEFFICIENT_LIMIT:g} (the "
                             "behaviours' strengths would overflow)")

    def coefficients(self):
        """``(K0, K1, b0, b1)`` of ``gamma_0 = K0 eps_0 + b0``, ``gamma_1 = K1 eps_1 + b1`` (App D).

        ``b0 = -2 r sigma``, ``b1 = -b0``, ``K0 = 4 sigma cos(theta)``,
        ``K1 = -4 sigma sin(theta)``: the line ``A0 = A1 = 1/2`` is
        ``cos(theta) eps_0 + sin(theta) eps_1 = r`` and ``|grad A0| = sigma`` on it.
        """
        b0 = -2.0 * self.r * self.sigma
        return 4.0 * self.sigma * math.cos(self.theta), -4.0 * self.sigma * math.sin(self.theta), b0, -b0

    def gains(self) -> tuple:
        """The two behaviours' ``(K_i, b_i)``: ``((K0, b0), (K1, b1))`` of :meth:`coefficients`."""
        k0, k1, b0, b1 = self.coefficients()
        return (k0, b0), (k1, b1)


def luce_rule(gammas):
    """Eq 32: ``A_i = exp(gamma_i) / sum_j exp(gamma_j)`` over the last axis (float arrays)."""
    gammas = np.asarray(gammas, dtype=float)
    shifted = np.exp(gammas - gammas.max(axis=-1, keepdims=True))
    return shifted / shifted.sum(axis=-1, keepdims=True)


def luce_activations(gammas) -> list:
    """Eq 32 for a list of the behaviours' strengths ``gamma_i`` (each (...), any scalar type).

    Two behaviours: Eq 34–35, ``A_0 = e^(gamma_0 - gamma_1) / (1 + e^(gamma_0 - gamma_1))``
    evaluated without overflow and ``A_1 = 1 - A_0``. Otherwise the strengths
    are shifted by their largest float value (it cancels) before ``exp``.

    Returns:
        the list of activations ``A_i``, summing to one (Eq 33).
    """
    gammas = list(gammas)
    if len(gammas) == 2:
        first = logistic(gammas[0] - gammas[1])
        return [first, 1.0 - first]
    values = [try_float_values(gamma) for gamma in gammas]
    shift = 0.0 if any(v is None for v in values) else functools.reduce(np.maximum, values)
    weights = [np.exp(gamma - shift) for gamma in gammas]
    total = functools.reduce(operator.add, weights)
    return [weight / total for weight in weights]


def offset_activations(activations, bias=None) -> list:
    """Activations with offsets ``beta_i`` of the behaviours' strengths: ``A_i e^(beta_i) / sum_j
    A_j e^(beta_j)``.

    For Luce's rule (Eq 32) this is Eq 32 with ``gamma_i + beta_i``: the *a priori* structure
    the rule admits (§3.1.4), here a supervisor's (the regrasp supervisor holds a face choice
    with ``beta_FC`` = :data:`~drake_grasp.model.regrasp.HOLD_BIAS`). A variant that hands a
    behaviour a share of another's activation (:class:`ExactSlopeLuceComposition`) has that
    share offset with it. ``bias`` None: ``activations`` unchanged; where every offset weight
    vanishes, and where every offset is 0, the activations are kept (exactly).

    Args:
        activations: the activations, one (...) array each (any scalar type).
        bias: float offsets, one (...) array (or number) each, or None.
    """
    if bias is None:
        return list(activations)
    bias = [np.asarray(b, dtype=float) for b in bias]
    if len(bias) != len(activations):
        raise ValueError(f"{len(activations)} behaviours need {len(activations)} strength offsets, "
                         f"got {len(bias)}")
    offset = functools.reduce(np.logical_or, [b != 0.0 for b in bias])
    if not np.any(offset):
        return list(activations)
    shift = functools.reduce(np.maximum, bias)
    weights = [a * np.exp(b - shift) for a, b in zip(activations, bias)]
    return [np.where(offset, w, a) for w, a in zip(_normalized(weights, list(activations)), activations)]


def _sum_squares(gradient):
    g = np.asarray(gradient)
    g = g.reshape(g.shape[:-2] + (-1,))
    return dot_last(g, g)


def _normalized(weights, fallback) -> list:
    """``A_i = w_i / sum_j w_j`` (the last as ``1 - sum`` of the others); ``fallback`` where the
    float weights sum to zero."""
    total = functools.reduce(operator.add, weights)
    if np.asarray(total).dtype != object:
        total = np.asarray(total, dtype=float)
        safe = np.where(total > 0.0, total, 1.0)
        firsts = [np.where(total > 0.0, w / safe, a) for w, a in zip(weights[:-1], fallback[:-1])]
    else:
        firsts = [w / total for w in weights[:-1]]
    return firsts + [1.0 - functools.reduce(operator.add, firsts)]


class LuceComposition:
    """The published composition: Luce's rule on the behaviours' errors (Eq 32–35, App D).

    ``gamma_i = K_i eps_i + b_i`` (:meth:`strengths`) and ``A_i`` by Eq 32
    (:func:`luce_activations`). With the default gains, those of the
    switching line (:meth:`LuceParameters.gains`), ``A_FC = e^(gamma_FC -
    gamma_MC) / (1 + e^(gamma_FC - gamma_MC))`` (Eq 34) and ``A_MC = 1 - A_FC``
    (Eq 35).

    Args:
        parameters: the switching line (App D) of two behaviours.
        gains: optional ``(K_i, b_i)`` for each behaviour, any number of them
            (instead of the switching line's two).
    """

    name = "published"
    #: Whether :meth:`activations` needs ``configuration=(obj, psi, task, reference)``.
    needs_configuration = False
    #: The behaviours composed, by name (:data:`~drake_grasp.model.behaviours.BEHAVIOUR_SETS`).
    behaviour_set = "wrench_closure"
    #: How a control step is measured by the stopping rule
    #: (:func:`~drake_grasp.model.estimation_types.contact_step_lengths`).
    step_measure = "coordinates"
    #: The relocations the regrasp supervisor may make by default (0: none;
    #: :attr:`~drake_grasp.model.estimation_types.EstimatorParameters.regrasp`).
    default_relocations = 0

    def __init__(self, parameters: LuceParameters = LuceParameters(), gains=None):
        self.parameters = parameters
        self.gains = parameters.gains() if gains is None else tuple((float(k), float(b)) for k, b in gains)

    @property
    def num_behaviours(self) -> int:
        return len(self.gains)

    def strengths(self, errors) -> list:
        """``gamma_i = K_i eps_i + b_i`` of the behaviours' errors (App D)."""
        errors = list(errors)
        if len(errors) != len(self.gains):
            raise ValueError(f"the {self.name} composition has {len(self.gains)} behaviours, "
                             f"got {len(errors)} errors")
        return [k * error + b for (k, b), error in zip(self.gains, errors)]

    def activations(self, errors, gradients=None, configuration=None, bias=None) -> list:
        """The activation of each behaviour (Eq 32–35), each with the shape of the errors.

        Args:
            errors: the behaviours' errors, one (...) array each.
            gradients: their regulator gradients, (..., n, d) each (used by
                :class:`GradientWeightedLuceComposition`).
            configuration: ``(obj, psi, task, reference)`` (used by
                :class:`ExactSlopeLuceComposition`).
            bias: optional float offsets ``beta_i`` of the behaviours' strengths, one (...)
                array each (:func:`offset_activations`; a supervisor's a priori structure).
        """
        return offset_activations(self.variant_activations(errors, gradients, configuration), bias)

    def variant_activations(self, errors, gradients=None, configuration=None) -> list:
        """The activations of this variant's rule (here Eq 32–35), before any offsets."""
        return luce_activations(self.strengths(errors))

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
    the activation there and converges. Where every gradient vanishes the
    published activation is used. Near a moment-closure minimum ``|g_MC|``
    vanishes while ``|g_FC|`` does not, so force closure takes the
    activation back and the two behaviours negotiate: on the catalog this
    takes 2 to 4 times the published number of steps. The improved variant
    is :class:`ExactSlopeLuceComposition`.
    """

    name = "gradient_weighted"

    def variant_activations(self, errors, gradients=None, configuration=None) -> list:
        if gradients is None:
            raise ValueError("the gradient-weighted composition needs the behaviours' gradients")
        published = luce_activations(self.strengths(errors))
        # A_i = |g_i| A_i^pub / sum_j |g_j| A_j^pub: Luce's rule with gamma_i + log |g_i|, without logs.
        weighted = [np.sqrt(_sum_squares(g)) * a for g, a in zip(gradients, published)]
        return _normalized(weighted, published)


def unmodelled_slope_share(obj, psi, task_wrench, reference=None):
    """The share of the exact metric's slope that the moment-closure model cannot see.

    With ``g_S`` the gradient of the exact ``epsilon_S`` (Eq 10-12 with the
    exact wrench, Eq 6) and ``g_MC`` the gradient of the moment-closure
    metric (Eq 26, each contact on its facet, Eq 25), ``u = g_S - g_MC`` is
    the part of the real slope the local planar model misses -- the facet
    model holds the contact force constant, so on a curved surface it
    misses the change of the normal -- and
    ``share = |u|^2 / (|u|^2 + |g_MC|^2)`` (0 where both vanish), shape (...).

    Where the facet model *is* the exact wrench of a contact on its face
    (a polygon, a polyhedron: ``facet_model_is_exact``), ``u = 0`` and the
    share is 0 (returned without evaluating the models). On the circle every
    tangent-line moment is zero, so ``g_MC = 0`` while ``g_S`` is the
    first-harmonic gradient (Eq 18): the share is 1 wherever the real surface
    still slopes (on the sphere as well).

    Args:
        obj: the object.
        psi: (..., n, d) contact coordinates.
        task_wrench: the task bias ``t``.
        reference: optional float angles for the choice of facets.
    """
    psi = np.asarray(psi)
    shape = psi.shape[:-2]
    if obj.facet_model_is_exact:
        return np.zeros(shape)
    exact = exact_wrench(obj, psi, reference)
    facet = facet_model_wrench(obj, psi, reference)
    g_exact = sufficiency_gradient(exact.G, residual(exact.w, task_wrench))
    g_facet = sufficiency_gradient(facet.G, residual(facet.w, task_wrench))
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
    """The improved composition (not in the paper; opt-in as ``"improved"``), of force closure
    and moment closure (in that order).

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
    reference)``, which :func:`~drake_grasp.model.behaviours.wrench_closure_step`
    and the composition system pass when ``needs_configuration`` is set.
    """

    name = "improved"
    needs_configuration = True

    def variant_activations(self, errors, gradients=None, configuration=None) -> list:
        if configuration is None:
            raise ValueError("the exact-slope composition needs the contact configuration "
                             "(obj, psi, task, reference)")
        if len(self.gains) != 2:
            raise ValueError("the exact-slope composition composes force closure and moment closure")
        published, _ = luce_activations(self.strengths(errors))
        share = unmodelled_slope_share(*configuration)
        first = published + (1.0 - published) * share
        return [first, 1.0 - first]


class NormalizedLuceComposition(ExactSlopeLuceComposition):
    """The normalized variant (not in the paper; opt-in as ``"normalized"``): the improved
    composition (:class:`ExactSlopeLuceComposition`) of the regulators normalized by
    their curvature (:data:`~drake_grasp.model.behaviours.NORMALIZED_BEHAVIOURS`), with
    control steps measured on the sphere of contact directions.

    Why. With the published regulators moment closure removes a moment residual
    at about ``2 K_WC (r0 / L)^2 / n`` per step (Eq 28: its slope carries the
    facet metric's curvature), which on the solids, whose moment arm ``L`` is set by
    far corners, takes hundreds to thousands of steps; normalized, every
    regulator moves its contact the fraction ``K_WC`` of the way to its minimizer
    per step (:func:`~drake_grasp.model.behaviours.normalized_moment_closure`,
    :func:`~drake_grasp.model.behaviours.normalized_force_closure`). Near a pole a
    change of ``theta`` moves a contact by ``cos phi`` of it, so the stopping rule
    measures a step by the arc it moves the contact's direction
    (``step_measure = "sphere"``, :func:`~drake_grasp.model.estimation_types.contact_step_lengths`);
    in the plane that is ``|Delta theta|``, the published measure.
    """

    name = "normalized"
    behaviour_set = "normalized"
    step_measure = "sphere"


#: The relocations the ``"regrasp"`` variant's supervisor may make by default.
DEFAULT_RELOCATIONS = 4


class RegraspLuceComposition(NormalizedLuceComposition):
    """The normalized variant under the regrasp supervisor (opt-in as ``"regrasp"``): at most
    :data:`DEFAULT_RELOCATIONS` relocations by default (:mod:`drake_grasp.model.regrasp`;
    ``EstimatorParameters.regrasp`` sets the budget)."""

    name = "regrasp"
    default_relocations = DEFAULT_RELOCATIONS


#: The compositions by name (the command line's ``--variant`` choices).
COMPOSITIONS = {"published": LuceComposition, "improved": ExactSlopeLuceComposition,
                "gradient_weighted": GradientWeightedLuceComposition,
                "normalized": NormalizedLuceComposition, "regrasp": RegraspLuceComposition}


def make_composition(variant: str = "published", parameters: LuceParameters = LuceParameters(), gains=None):
    """The composition called ``variant`` (:data:`COMPOSITIONS`): ``"published"`` (Eq 32-35),
    ``"improved"`` (:class:`ExactSlopeLuceComposition`), ``"gradient_weighted"``,
    ``"normalized"`` (:class:`NormalizedLuceComposition`) or ``"regrasp"``
    (:class:`RegraspLuceComposition`); ``gains`` as :class:`LuceComposition`'s."""
    try:
        kind = COMPOSITIONS[variant]
    except KeyError:
        raise ValueError(f"unknown composition variant {variant!r}; choose from "
                         f"{', '.join(COMPOSITIONS)}") from None
    return kind(parameters, gains)


def composite_gradient(activations, gradients):
    """Eq 36: ``sum_i A_i d eps_i / d psi_k`` of the behaviours' activations (...) and
    regulator gradients (..., n, d)."""
    terms = [np.asarray(a)[..., None, None] * g for a, g in zip(activations, gradients)]
    return functools.reduce(operator.add, terms)


def control_step(gradient, gain: float):
    """Eq 37: ``Delta psi_k = -K_WC d eps / d psi_k``."""
    return -gain * np.asarray(gradient)
