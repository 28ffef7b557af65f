"""Claims of §3.1.4 and Appendix D: Luce's rule and the parametric switching surface (Eq 32–35, 56–64).

Index 0 is force closure (``eps_0 = eps_FC``, ``A_0 = A_FC``), index 1 moment
closure. The proofs are algebraic (:mod:`.algebraic`): the activation is the
core's ``logistic`` (Eq 34 without overflow) of ``gamma_0 - gamma_1``,
``gamma_i = K_i eps_i + b_i``, with ``e^u`` a symbol, and identities hold for
generic coefficients ``K0, K1, b0, b1`` (or generic surfaces ``(r, theta,
sigma)`` with App D's coefficients). The core's ``LuceComposition`` is tied
to them by identities in the errors at the published surface and at random
ones (its coefficients are floats); ``LuceParameters.coefficients`` and
``luce_rule`` are compared at sampled points.
"""

from __future__ import annotations

import math

import numpy as np

from drake_grasp.model.composition import LuceComposition, LuceParameters, luce_rule
from drake_grasp.base.scalar import logistic
from drake_grasp.claims.compare import Comparison, clearly_worse, combined_finding, compare, merge_comparisons
from drake_grasp.claims.findings import BEHAVIOURS, COUNTEREXAMPLE, FAILS, HOLDS_WITH_CORRECTION, Finding, seeded_rng, COMPOSITION
from drake_grasp.claims.registry import claim
from drake_grasp.claims.symbolic import Symbols, jacobian, rounded

PUBLISHED = LuceParameters(r=0.01, theta=0.0, sigma=500.0)

#: Generic coefficients and errors (sampling ranges for witnesses: b0 < 0 < b1 as in App D).
GENERIC = {"k0": ((), 0.5, 20.0), "k1": ((), 0.5, 20.0), "b0": ((), -1.0, -0.05), "b1": ((), 0.05, 1.0),
           "e0": ((), -0.3, 0.3), "e1": ((), -0.3, 0.3)}

#: How many random surfaces besides the published one tie the core's composition to the identities.
CORE_SURFACES = 10


def _random_parameters(rng) -> LuceParameters:
    return LuceParameters(r=float(rng.uniform(0.0, 0.2)), theta=float(rng.uniform(-math.pi, math.pi)),
                          sigma=float(rng.uniform(0.5, 50.0)))


def _surfaces(name: str, count: int = CORE_SURFACES) -> list:
    rng = seeded_rng(name + "-surfaces")
    return [PUBLISHED] + [_random_parameters(rng) for _ in range(count)]


def _activation(k0, k1, b0, b1, e0, e1):
    """``A_0`` for generic coefficients: the core's ``logistic`` (Eq 34) of ``gamma_0 - gamma_1``."""
    return logistic((k0 * e0 + b0) - (k1 * e1 + b1))


def _gradient(function, e0, e1):
    """``(d f / d eps_0, d f / d eps_1)`` of ``function(e0, e1)`` (symbolic, or floats by a symbolic derivative)."""
    from pydrake.symbolic import Expression, Variable

    u0, u1 = Variable("u0"), Variable("u1")
    value = function(Expression(u0), Expression(u1))
    first = jacobian([value], [u0, u1])[0]
    if isinstance(e0, Expression) or isinstance(e1, Expression):
        point = {u0: e0 if isinstance(e0, Expression) else Expression(float(e0)),
                 u1: e1 if isinstance(e1, Expression) else Expression(float(e1))}
        return tuple(f.Substitute(point) for f in first)
    env = {u0: float(e0), u1: float(e1)}
    return tuple(float(f.Evaluate(env)) for f in first)


def _activation_and_gradient(parameters: LuceParameters, e0: float, e1: float):
    """``A_0`` of the core and its gradient in ``(eps_0, eps_1)`` (AutoDiffXd), at a float point."""
    from pydrake.autodiffutils import InitializeAutoDiff

    errors = InitializeAutoDiff(np.array([e0, e1])).reshape(-1)
    a0, a1 = LuceComposition(parameters).activations([errors[0], errors[1]])
    return float(a0.value()), float(a1.value()), np.asarray(a0.derivatives(), dtype=float)


def _boundary_point(parameters, s):
    """A point on the line ``cos(theta) eps_0 + sin(theta) eps_1 = r`` (the perpendicular's foot plus s along it).

    ``parameters`` has ``r``, ``theta``, ``sigma`` (floats, or expressions with ``theta`` an angle).
    """
    c, sn = np.cos(parameters.theta), np.sin(parameters.theta)
    return parameters.r * c - s * sn, parameters.r * sn + s * c


def _core_activation(parameters: LuceParameters):
    """``(e0, e1) -> A_0`` of the core's composition at ``parameters`` (any scalar type)."""
    composition = LuceComposition(parameters)
    return lambda e0, e1: composition.activations([e0, e1])[0]


def _at_core_surfaces(name: str, printed_at, derived_at, reals=None, samples: int = 16) -> Comparison:
    """``printed_at(parameters)`` against ``derived_at(parameters)`` (functions of the errors) at the
    published surface and random ones, each an identity in the errors."""
    rng = seeded_rng(name)
    symbols = Symbols(reals=reals or {"e0": ((), -0.3, 0.3), "e1": ((), -0.3, 0.3)})
    return merge_comparisons(compare(printed_at(parameters), derived_at(parameters), symbols, rng, samples)
                             for parameters in _surfaces(name))


def printed_eq32_35(gamma_fc, gamma_mc):
    """Eq 32 (two behaviours), Eq 34 and Eq 35: ``(A_FC, A_MC)``."""
    general = np.exp(gamma_fc) / (np.exp(gamma_fc) + np.exp(gamma_mc))  # Eq 32
    a_fc = np.exp(gamma_fc - gamma_mc) / (1.0 + np.exp(gamma_fc - gamma_mc))  # Eq 34
    return general, a_fc, 1.0 - a_fc  # Eq 35


@claim(id="eq32-35-luce", section="§3.1.4", equations=("32", "33", "34", "35"),
       statement="A_i = e^gamma_i / sum_j e^gamma_j; A_FC = e^(gamma_FC - gamma_MC) / (1 + e^(gamma_FC - gamma_MC)); "
                 "A_MC = 1 - A_FC",
       method="algebraic, e^gamma as symbols: Eq 32 = Eq 34 = the core's logistic for generic gamma; the core's "
              "LuceComposition.activations at the published and 10 random surfaces (identities in the errors); "
              "luce_rule at 20 points (corroboration)",
       printed=printed_eq32_35)
def check_eq32_35(printed) -> Finding:
    rng = seeded_rng("eq32-35-luce")
    symbols = Symbols(reals={"g0": ((), -3.0, 3.0), "g1": ((), -3.0, 3.0)})
    results = [
        ("Eq 32 (two behaviours) = Eq 34", compare(lambda g0, g1: printed(g0, g1)[0],
                                                   lambda g0, g1: printed(g0, g1)[1], symbols, rng)),
        ("Eq 34 = the core's logistic(gamma_FC - gamma_MC)",
         compare(lambda g0, g1: printed(g0, g1)[1], lambda g0, g1: logistic(g0 - g1), symbols, rng)),
        ("Eq 35: A_MC = 1 - A_FC of the core",
         compare(lambda g0, g1: printed(g0, g1)[2], lambda g0, g1: 1.0 - logistic(g0 - g1), symbols, rng)),
    ]

    def printed_at(parameters):
        k0, k1, b0, b1 = parameters.coefficients()
        return lambda e0, e1: printed(k0 * e0 + b0, k1 * e1 + b1)[1]

    results.append(("the core's LuceComposition.activations (published and 10 random surfaces)",
                    _at_core_surfaces("eq32-35-luce", printed_at, _core_activation)))
    rule = Symbols(reals={"g0": ((), -3.0, 3.0), "g1": ((), -3.0, 3.0)})
    corroboration = [("the core's luce_rule", compare(lambda g0, g1: printed(g0, g1)[1],
                                                      lambda g0, g1: luce_rule(np.array([g0, g1]))[0], rule, rng, 20,
                                                      symbolic=False))]
    return combined_finding("Eq 32 (two behaviours), Eq 34 and Eq 35", results, corroboration=corroboration)


def printed_boundary(k0, k1, b0, b1, e1):
    """App D: the boundary ``k0 eps_0 + b0 = k1 eps_1 + b1``, in slope/intercept form
    ``eps_0 = (k1/k0) eps_1 + (b1 - b0)/k0`` (returns eps_0 for the given eps_1)."""
    return (k1 / k0) * e1 + (b1 - b0) / k0


@claim(id="appD-boundary", section="App D", equations=("Fig 17",),
       statement="A_0 = A_1 = 1/2 iff k0 eps_0 + b0 = k1 eps_1 + b1; eps_0 = (k1/k0) eps_1 + (b1 - b0)/k0; eps_1 = "
                 "(k0/k1) eps_0 + (b0 - b1)/k1",
       method="algebraic: gamma_0 - gamma_1 on the printed line and the other slope/intercept form (rational identities, "
              "generic coefficients); the core's A_0 = 1/2 on it at 11 surfaces (identities in eps_1)",
       printed=printed_boundary)
def check_boundary(printed) -> Finding:
    rng = seeded_rng("appD-boundary")
    symbols = Symbols(reals={k: GENERIC[k] for k in ("k0", "k1", "b0", "b1", "e1")})

    def gap(k0, k1, b0, b1, e1):  # gamma_0 - gamma_1 at the printed point: A_0 = A_1 = 1/2 iff it is 0
        return (k0 * printed(k0, k1, b0, b1, e1) + b0) - (k1 * e1 + b1)

    def back(k0, k1, b0, b1, e1):
        return (k0 / k1) * printed(k0, k1, b0, b1, e1) + (b0 - b1) / k1

    def printed_at(parameters):
        k0, k1, b0, b1 = parameters.coefficients()
        return lambda e1: _core_activation(parameters)(printed(k0, k1, b0, b1, e1), e1)

    results = [("gamma_0 = gamma_1 (A_0 = A_1 = 1/2) on the printed line (k0 != 0)",
                compare(gap, lambda k0, k1, b0, b1, e1: 0.0, symbols, rng)),
               ("the two slope/intercept forms agree (k1 != 0)",
                compare(back, lambda k0, k1, b0, b1, e1: e1, symbols, rng)),
               ("the core's A_0 = 1/2 on the printed line (published and 10 random surfaces)",
                _at_core_surfaces("appD-boundary", printed_at, lambda parameters: (lambda e1: 0.5),
                                  reals={"e1": ((), -0.3, 0.3)}))]
    return combined_finding("the switching boundary of App D", results)


def printed_eq56_57(k0, k1, b0, b1, r):
    """Eq 56–57 and tan(theta) = -K1/K0: returns ``(sin theta, cos theta, tan theta)`` as printed,
    with ``b1 = -b0``: ``sin = r K1/(b0 - b1) = r K1/(2 b0)``, ``cos = r K0/(b1 - b0) = r K0/(-2 b0)``."""
    return r * k1 / (b0 - b1), r * k0 / (b1 - b0), -k1 / k0


def _perpendicular(k0, k1, b0, b1):
    """The perpendicular constructor of the line ``K0 e0 + b0 = K1 e1 + b1`` (``b1 > b0``): its length
    ``r = (b1 - b0)/|n|`` and direction ``(cos theta, sin theta) = n/|n|``, ``n = (K0, -K1)`` the
    line's normal."""
    norm = np.sqrt(k0 * k0 + k1 * k1)
    return (b1 - b0) / norm, k0 / norm, -k1 / norm


@claim(id="eq56-57-intercepts", section="App D", equations=("56", "57"),
       statement="tan(theta) = -K1/K0; sin(theta) = r K1/(b0 - b1) = r K1/(2 b0); cos(theta) = r K0/(b1 - b0) = r "
                 "K0/(-2 b0)",
       method="algebraic, the root (K0^2 + K1^2)^(1/2) a symbol: the foot r (cos theta, sin theta) of the "
              "perpendicular from the origin lies on the line, and Eq 56-57 give its direction (generic coefficients, "
              "b1 > b0); the core's coefficients at 300 random surfaces (b1 = -b0, the foot on its boundary)",
       printed=printed_eq56_57)
def check_eq56_57(printed) -> Finding:
    rng = seeded_rng("eq56-57-intercepts")
    symbols = Symbols(reals={k: GENERIC[k] for k in ("k0", "k1", "b0", "b1")})

    def on_line(k0, k1, b0, b1):  # the foot r (cos, sin): K0 e0 + b0 - (K1 e1 + b1) = 0
        r, c, s = _perpendicular(k0, k1, b0, b1)
        return (k0 * r * c + b0) - (k1 * r * s + b1)

    def as_printed(k0, k1, b0, b1):
        r = _perpendicular(k0, k1, b0, b1)[0]
        return np.array(printed(k0, k1, b0, b1, r), dtype=object)

    def direction(k0, k1, b0, b1):
        r, c, s = _perpendicular(k0, k1, b0, b1)
        return np.array([s, c, s / c], dtype=object)

    def as_printed_2b0(k0, k1, b0, b1):  # with b1 = -b0, as App D sets it
        r = _perpendicular(k0, k1, b0, -b0)[0]
        return np.array(printed(k0, k1, b0, -b0, r)[:2], dtype=object)

    def forms_2b0(k0, k1, b0, b1):
        r = _perpendicular(k0, k1, b0, -b0)[0]
        return np.array([r * k1 / (2.0 * b0), r * k0 / (-2.0 * b0)], dtype=object)

    results = [("the foot of the perpendicular is on the line", compare(on_line, lambda k0, k1, b0, b1: 0.0, symbols,
                                                                       rng)),
               ("Eq 56, Eq 57 and tan(theta) = -K1/K0 (b1 > b0)", compare(as_printed, direction, symbols, rng)),
               ("the 2 b0 forms with b1 = -b0", compare(as_printed_2b0, forms_2b0, symbols, rng))]
    worst, count = 0.0, 0
    for _ in range(300):
        parameters = _random_parameters(rng)
        if parameters.r < 1e-3:
            continue
        k0, k1, b0, b1 = parameters.coefficients()
        e0, e1 = _boundary_point(parameters, 0.0)
        a0, _, _ = _activation_and_gradient(parameters, e0, e1)
        worst = max(worst, abs(b1 + b0), abs(a0 - 0.5))
        count += 1
    core = Comparison(worst < 1e-9, "sampled", worst, count, None if worst < 1e-9 else {"largest_error": worst})
    return combined_finding("Eq 56-57", results, corroboration=[
        (f"the core's coefficients (b1 = -b0, r (cos theta, sin theta) on its boundary, {count} surfaces)", core)])


def printed_eq58(gradient):
    """Eq 58: ``sigma^2 = |grad A_0| = [(dA_0/d eps_0)^2 + (dA_0/d eps_1)^2]``; returns
    ``(sigma from sigma^2 = |grad A0|, sigma from sigma^2 = the bracket)``."""
    bracket = gradient[0] * gradient[0] + gradient[1] * gradient[1]
    return np.sqrt(np.sqrt(bracket)), np.sqrt(bracket)


@claim(id="eq58-sigma", section="App D", equations=("58",),
       statement="sigma^2 = |grad A_0| = [(dA_0/d eps_0)^2 + (dA_0/d eps_1)^2]",
       method="algebraic, e^u a symbol: the bracket of the core's A_0 along its whole boundary at the published and 10 "
              "random surfaces, and on the boundary of generic coefficients",
       printed=printed_eq58)
def check_eq58(printed) -> Finding:
    """On the core's boundary |grad A_0| must be sigma (the parameter the code sets): the printed
    sigma^2 = |grad A0| against sigma = bracket^(1/2), as identities along the boundary."""
    rng = seeded_rng("eq58-sigma")

    def gradient_at(parameters):
        return lambda tau: _gradient(_core_activation(parameters), *_boundary_point(parameters, tau))

    along = {"tau": ((), -0.1, 0.1)}
    printed_sigma = _at_core_surfaces("eq58-sigma", lambda p: (lambda tau: printed(gradient_at(p)(tau))[0]),
                                      lambda p: (lambda tau: p.sigma), reals=along)
    corrected_sigma = _at_core_surfaces("eq58-sigma", lambda p: (lambda tau: printed_eq58(gradient_at(p)(tau))[1]),
                                        lambda p: (lambda tau: p.sigma), reals=along)
    symbols = Symbols(reals={k: GENERIC[k] for k in ("k0", "k1", "b0", "b1", "e1")})

    def generic_bracket(k0, k1, b0, b1, e1):
        g0, g1 = _gradient(lambda x0, x1: _activation(k0, k1, b0, b1, x0, x1), printed_boundary(k0, k1, b0, b1, e1), e1)
        return g0 * g0 + g1 * g1

    generic = compare(generic_bracket, lambda k0, k1, b0, b1, e1: (k0 * k0 + k1 * k1) / 16.0, symbols, rng)
    _, _, gradient = _activation_and_gradient(PUBLISHED, *_boundary_point(PUBLISHED, 0.0))
    norm = float(np.linalg.norm(gradient))
    example = {"r": PUBLISHED.r, "theta": PUBLISHED.theta, "sigma": PUBLISHED.sigma, "grad_A0_norm": rounded(norm, 6),
               "sigma_from_sigma2_equals_norm": rounded(float(printed(gradient)[0]), 6)}
    labels = ("the core's boundaries (published and 10 random surfaces), sigma = bracket^(1/2)",
              "generic coefficients: bracket = (K0^2 + K1^2)/16 on the boundary")
    if printed_sigma.identical:
        return combined_finding("sigma^2 = |grad A0| on the boundary", [(labels[0], printed_sigma)])
    if corrected_sigma.identical and generic.identical:
        finding = combined_finding("Eq 58", [(labels[0], corrected_sigma), (labels[1], generic)])
        return Finding(HOLDS_WITH_CORRECTION,
                       "on the core's boundary sigma^2 = |grad A0| fails (published: |grad A0| = 500 for sigma = 500, a "
                       f"witness; {printed_sigma.describe()}); sigma = [bracket]^(1/2) = |grad A0|: {finding.evidence}",
                       correction="sigma = |grad A0| = [(dA0/d eps_0)^2 + (dA0/d eps_1)^2]^(1/2) on the boundary",
                       used_in=(f"{COMPOSITION}.LuceParameters.coefficients",), counterexample=example,
                       evidence_class=finding.evidence_class, why_numerical=finding.why_numerical)
    return Finding(FAILS, "the gradient magnitude on the boundary is not sigma", counterexample=example,
                   evidence_class=COUNTEREXAMPLE)


def printed_eq59_63(k0, k1, b0, b1, e0, e1):
    """Eq 59–63: ``A_0``, ``dA_0/d eps_0 = K0 A0 A1`` and ``dA_0/d eps_1 = -K1 A0 A1``."""
    x0, x1 = np.exp(k0 * e0 + b0), np.exp(k1 * e1 + b1)
    a0 = x0 / (x0 + x1)
    a1 = 1.0 - a0
    return a0, k0 * x0 * x1 / (x0 + x1) ** 2, k0 * a0 * a1, -k1 * x0 * x1 / (x0 + x1) ** 2, -k1 * a0 * a1


def _value_and_derivatives(activation):
    """``(e0, e1) -> (A_0, dA_0/d eps_0, dA_0/d eps_0, dA_0/d eps_1, dA_0/d eps_1)`` (Eq 59–63's layout)."""
    def value(e0, e1):
        g0, g1 = _gradient(activation, e0, e1)
        return np.array([activation(e0, e1), g0, g0, g1, g1], dtype=object)
    return value


@claim(id="eq59-63-derivatives", section="App D", equations=("59", "60", "61", "62", "63"),
       statement="A_0 = e^(K0 eps_0 + b0)/(e^(K0 eps_0 + b0) + e^(K1 eps_1 + b1)); dA_0/d eps_0 = K0 A_0 A_1; dA_0/d "
                 "eps_1 = -K1 A_0 A_1",
       method="algebraic, e^(K eps) and e^b as symbols: Eq 59-63 against the core's logistic and its symbolic "
              "derivatives (generic coefficients), and against the core's LuceComposition at 11 surfaces",
       printed=printed_eq59_63)
def check_eq59_63(printed) -> Finding:
    rng = seeded_rng("eq59-63-derivatives")
    symbols = Symbols(reals=GENERIC)

    def derived(k0, k1, b0, b1, e0, e1):
        return _value_and_derivatives(lambda x0, x1: _activation(k0, k1, b0, b1, x0, x1))(e0, e1)

    def printed_at(parameters):
        coefficients = parameters.coefficients()
        return lambda e0, e1: np.array(printed(*coefficients, e0, e1), dtype=object)

    results = [("generic coefficients (the core's logistic)",
                compare(lambda k0, k1, b0, b1, e0, e1: np.array(printed(k0, k1, b0, b1, e0, e1), dtype=object),
                        derived, symbols, rng)),
               ("the core's LuceComposition (published and 10 random surfaces)",
                _at_core_surfaces("eq59-63-derivatives", printed_at,
                                  lambda parameters: _value_and_derivatives(_core_activation(parameters))))]
    return combined_finding("Eq 59 and its derivatives Eq 60-63", results)


def _norm_results(printed, arguments, corrected, symbols, rng, point=None):
    """The printed norm ``printed(*arguments(...))`` against ``|grad A_0|`` (generic coefficients):
    its square (an identity) and its sign (a norm is not negative: a witness shows a wrong one).
    The correction is the printed value without its minus sign: its square is proved, and it is a
    product of ``A_0 A_1 = e^u/(1 + e^u)^2 > 0`` (proved) and roots, so non-negative; its sampled
    values corroborate. Returns ``(printed results, correction results, correction corroboration)``.

    ``point(k0, k1, b0, b1, e0, e1) -> (e0, e1)`` moves the point (to the boundary for Eq 64).
    """
    point = point or (lambda k0, k1, b0, b1, e0, e1: (e0, e1))

    def parts(k0, k1, b0, b1, e0, e1):
        x0, x1 = point(k0, k1, b0, b1, e0, e1)
        a0 = _activation(k0, k1, b0, b1, x0, x1)
        g0, g1 = _gradient(lambda y0, y1: _activation(k0, k1, b0, b1, y0, y1), x0, x1)
        return a0, g0 * g0 + g1 * g1

    def value_of(form):
        return lambda k0, k1, b0, b1, e0, e1: form(*arguments(parts(k0, k1, b0, b1, e0, e1)[0], k0, k1))

    def square_of(form):
        return lambda **v: value_of(form)(**v) ** 2

    bracket = lambda **v: parts(**v)[1]
    norm = lambda **v: np.sqrt(parts(**v)[1])

    def positive_product(k0, k1, b0, b1, e0, e1):
        x0, x1 = point(k0, k1, b0, b1, e0, e1)
        a0 = _activation(k0, k1, b0, b1, x0, x1)
        return a0 * (1.0 - a0)

    def logistic_form(k0, k1, b0, b1, e0, e1):
        x0, x1 = point(k0, k1, b0, b1, e0, e1)
        u = np.exp((k0 * x0 + b0) - (k1 * x1 + b1))
        return u / ((1.0 + u) * (1.0 + u))

    printed_results = [("its square is |grad A0|^2", compare(square_of(printed), bracket, symbols, rng)),
                       ("the value is |grad A0| >= 0", compare(value_of(printed), norm, symbols, rng))]
    corrected_results = [("its square is |grad A0|^2", compare(square_of(corrected), bracket, symbols, rng)),
                         ("A0 A1 = e^u/(1 + e^u)^2 > 0", compare(positive_product, logistic_form, symbols, rng))]
    corroboration = [("the value is |grad A0| >= 0", compare(value_of(corrected), norm, symbols, rng))]
    return printed_results, corrected_results, corroboration


def printed_gradient_norm(a0, a1, k0, k1):
    """App D: ``||grad A_0|| = -A_0 A_1 [K0^2 + K1^2]^(1/2)``."""
    return -a0 * a1 * np.sqrt(k0 * k0 + k1 * k1)


@claim(id="appD-gradient-norm", section="App D", equations=("63",),
       statement="||grad A_0|| = -A_0 A_1 [K0^2 + K1^2]^(1/2)",
       method="algebraic, e^u a symbol: the square of the printed value against |grad A0|^2 of the core's logistic "
              "(generic coefficients); its sign at a witness",
       printed=printed_gradient_norm)
def check_gradient_norm(printed) -> Finding:
    rng = seeded_rng("appD-gradient-norm")
    symbols = Symbols(reals=GENERIC)
    corrected = lambda *arguments: -printed(*arguments)  # the printed value without its minus sign
    results, correction_results, corroboration = _norm_results(
        printed, lambda a0, k0, k1: (a0, 1.0 - a0, k0, k1), corrected, symbols, rng)
    return combined_finding("||grad A0|| = -A0 A1 (K0^2 + K1^2)^(1/2)", results,
                            correction="||grad A0|| = A0 A1 (K0^2 + K1^2)^(1/2) >= 0", correction_results=correction_results,
                            correction_corroboration=corroboration,
                            used_in=(f"{COMPOSITION}.LuceParameters.coefficients",))


def printed_eq64(k0, k1):
    """Eq 64: ``sigma = |grad A_0|_boundary = -(K0^2 + K1^2)^(1/2) / 4``."""
    return -np.sqrt(k0 * k0 + k1 * k1) / 4.0


@claim(id="eq64-sigma-boundary", section="App D", equations=("64",),
       statement="sigma = |grad A_0|_boundary = -(K0^2 + K1^2)^(1/2) / 4",
       method="algebraic, e^u a symbol: the square of the printed value against |grad A0|^2 on the boundary (generic "
              "coefficients); its sign at a witness",
       printed=printed_eq64)
def check_eq64(printed) -> Finding:
    rng = seeded_rng("eq64-sigma-boundary")
    symbols = Symbols(reals=GENERIC)
    corrected = lambda *arguments: -printed(*arguments)  # the printed value without its minus sign
    on_boundary = lambda k0, k1, b0, b1, e0, e1: (printed_boundary(k0, k1, b0, b1, e1), e1)
    results, correction_results, corroboration = _norm_results(
        printed, lambda a0, k0, k1: (k0, k1), corrected, symbols, rng, point=on_boundary)
    return combined_finding("Eq 64 on the boundary", results,
                            correction="sigma = |grad A0|_boundary = (K0^2 + K1^2)^(1/2) / 4 >= 0",
                            correction_results=correction_results[:1], correction_corroboration=corroboration,
                            used_in=(f"{COMPOSITION}.LuceParameters.coefficients",),
                            extra="a root is non-negative")


def printed_coefficients(r, theta, sigma):
    """App D's result: ``b0 = -2 r sigma``, ``K0 = 4 sigma cos(theta)``, ``K1 = -4 sigma sin(theta)`` (b1 = -b0)."""
    b0 = -2.0 * r * sigma
    return 4.0 * sigma * np.cos(theta), -4.0 * sigma * np.sin(theta), b0, -b0


@claim(id="appD-coefficients", section="App D", equations=("56", "57", "64"),
       statement="b0 = -2 r sigma; K0 = -(2 b0/r) cos(theta) = 4 sigma cos(theta); K1 = (2 b0/r) sin(theta) = -4 sigma "
                 "sin(theta)",
       method="algebraic for a generic surface (r, theta, sigma), theta an angle and e^u a symbol: A0 = 1/2 on the "
              "line cos(theta) eps_0 + sin(theta) eps_1 = r, |grad A0|^2 = sigma^2 and grad A0 . r_hat = sigma there; "
              "LuceParameters.coefficients at 81 surfaces (corroboration)",
       printed=printed_coefficients)
def check_coefficients(printed) -> Finding:
    """The printed coefficients put the boundary at distance r along (cos theta, sin theta), with
    |grad A0| = sigma there and A0 increasing along r_hat (identities for a generic surface); the
    core uses exactly them."""
    rng = seeded_rng("appD-coefficients")
    symbols = Symbols(angles={"theta": ()}, reals={"r": ((), 0.0, 0.2), "sigma": ((), 0.5, 50.0),
                                                   "tau": ((), -0.1, 0.1)})

    class Surface:
        def __init__(self, r, theta, sigma):
            self.r, self.theta, self.sigma = r, theta, sigma

    def at_boundary(r, theta, sigma, tau):
        k0, k1, b0, b1 = printed(r, theta, sigma)
        e0, e1 = _boundary_point(Surface(r, theta, sigma), tau)
        activation = lambda x0, x1: _activation(k0, k1, b0, b1, x0, x1)
        return activation, e0, e1, (b0, b1)

    def value(r, theta, sigma, tau):
        activation, e0, e1, _ = at_boundary(r, theta, sigma, tau)
        return activation(e0, e1)

    def bracket(r, theta, sigma, tau):
        activation, e0, e1, _ = at_boundary(r, theta, sigma, tau)
        g0, g1 = _gradient(activation, e0, e1)
        return g0 * g0 + g1 * g1

    def along_r_hat(r, theta, sigma, tau):
        activation, e0, e1, _ = at_boundary(r, theta, sigma, tau)
        g0, g1 = _gradient(activation, e0, e1)
        return g0 * np.cos(theta) + g1 * np.sin(theta)

    def b1_is_minus_b0(r, theta, sigma, tau):
        b0, b1 = at_boundary(r, theta, sigma, tau)[3]
        return b0 + b1

    results = [("A0 = A1 = 1/2 on cos(theta) eps_0 + sin(theta) eps_1 = r",
                compare(value, lambda **v: 0.5, symbols, rng)),
               ("|grad A0|^2 = sigma^2 there", compare(bracket, lambda r, theta, sigma, tau: sigma * sigma, symbols,
                                                       rng)),
               ("grad A0 . r_hat = sigma > 0 there (A0 increases along r_hat)",
                compare(along_r_hat, lambda r, theta, sigma, tau: sigma, symbols, rng)),
               ("b1 = -b0", compare(b1_is_minus_b0, lambda **v: 0.0, symbols, rng))]
    worst, example = 0.0, None
    surfaces = _surfaces("appD-coefficients", 80)
    for parameters in surfaces:
        mine = [float(x) for x in printed(parameters.r, parameters.theta, parameters.sigma)]
        core = parameters.coefficients()
        error = max(abs(x - y) / max(1.0, abs(y)) for x, y in zip(mine, core))
        if clearly_worse(error, worst):
            worst, example = error, {"r": parameters.r, "theta": rounded(parameters.theta, 4),
                                     "sigma": rounded(parameters.sigma, 4), "printed": rounded(mine, 6),
                                     "core": rounded(core, 6)}
    core = Comparison(worst < 1e-12, "sampled", worst, len(surfaces), None if worst < 1e-12 else example)
    finding = combined_finding("App D's coefficients for a generic surface (r, theta, sigma)", results,
                               corroboration=[(f"LuceParameters.coefficients returns them ({len(surfaces)} surfaces, "
                                               "the published one included)", core)])
    finding.details["intermediate_step"] = ("(K0^2 + K1^2)^(1/2) = -4 sigma is impossible for sigma > 0; the printed "
                                            "result follows with (K0^2 + K1^2)^(1/2) = 4 sigma and the root "
                                            "b0 = -2 r sigma < 0")
    return finding


def printed_published_surface():
    """§3.1.4: with (r, theta, sigma) = (0.01, 0, 500) a single linear decision surface separates the
    error plane: force closure active above eps_FC = r, moment closure below, for every eps_MC."""
    return {"boundary_eps_fc": 0.01, "independent_of_eps_mc": True}


@claim(id="published-boundary", section="§3.1.4", equations=("34", "Fig 6"),
       statement="a single linear decision surface; a relatively sharp profile with r = 0.01, theta = 0.0, sigma = "
                 "500.0",
       method="algebraic: the core's composition with the published parameters, symbolic in (eps_FC, eps_MC); its "
              "values at eps_FC = 0 and 0.05",
       printed=printed_published_surface)
def check_published_surface(printed) -> Finding:
    expected = printed()
    rng = seeded_rng("published-boundary")
    activation = _core_activation(PUBLISHED)
    symbols = Symbols(reals={"e0": ((), 0.0, 0.05), "e1": ((), 0.0, 1.0)})
    results = [(f"A_FC = 1/2 on eps_FC = {expected['boundary_eps_fc']} for every eps_MC",
                compare(lambda e0, e1: activation(expected["boundary_eps_fc"], e1), lambda e0, e1: 0.5, symbols, rng)),
               ("d A_FC / d eps_MC = 0" if expected["independent_of_eps_mc"] else "d A_FC / d eps_MC != 0",
                compare(lambda e0, e1: _gradient(activation, e0, e1)[1], lambda e0, e1: 0.0, symbols, rng))]
    if not expected["independent_of_eps_mc"]:
        results[1] = (results[1][0], Comparison(not results[1][1].identical, results[1][1].method,
                                                results[1][1].residual, results[1][1].samples, {"note": "independent"}))
    k0, k1, b0, b1 = PUBLISHED.coefficients()
    above = min(float(activation(0.05, m)) for m in np.linspace(0.0, 1.0, 11))
    below = max(float(activation(0.0, m)) for m in np.linspace(0.0, 1.0, 11))
    # The width of the switching band (A_FC from 0.1 to 0.9): 2 ln 9 / K0.
    width = 2.0 * math.log(9.0) / k0
    details = {"coefficients": rounded([k0, k1, b0, b1], 6), "A_FC_at_eps_fc_0": rounded(below, 12),
               "A_FC_at_eps_fc_0.05": rounded(above, 12), "band_10_90_width": rounded(width, 6)}
    sharp = above > 0.999 and below < 1e-6
    return combined_finding(
        f"the core's surface for (0.01, 0, 500): K1 = 0", results, details=details,
        corroboration=[("a sharp profile (A_FC < 1e-6 at eps_FC = 0, > 0.999 at 0.05)",
                        Comparison(sharp, "sampled", 0.0, 22, None if sharp else details))],
        extra=f"A_FC = {below:.1e} at eps_FC = 0 and > 0.999 at eps_FC = 0.05; the 10-90 % band is {width:.4f} wide "
              "(sharp)")
