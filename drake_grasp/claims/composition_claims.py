"""Claims of §3.1.4 and Appendix D: Luce's rule and the parametric switching surface (Eq 32–35, 56–64).

The derivation is the core's ``LuceParameters.coefficients`` and
``LuceComposition.activations`` (Eq 34 evaluated without overflow),
differentiated with ``AutoDiffXd``. Index 0 is force closure
(``eps_0 = eps_FC``, ``A_0 = A_FC``), index 1 moment closure.
"""

from __future__ import annotations

import math

import numpy as np

from ..behaviours import LuceComposition, LuceParameters, luce_rule
from .findings import BEHAVIOURS, FAILS, HOLDS, HOLDS_WITH_CORRECTION, Finding, seeded_rng
from .registry import claim
from .symbolic import rounded

PUBLISHED = LuceParameters(r=0.01, theta=0.0, sigma=500.0)


def _random_parameters(rng) -> LuceParameters:
    return LuceParameters(r=float(rng.uniform(0.0, 0.2)), theta=float(rng.uniform(-math.pi, math.pi)),
                          sigma=float(rng.uniform(0.5, 50.0)))


def _activation_and_gradient(parameters: LuceParameters, e0: float, e1: float):
    """``A_0`` of the core and its gradient in ``(eps_0, eps_1)`` (AutoDiffXd)."""
    from pydrake.autodiffutils import InitializeAutoDiff

    errors = InitializeAutoDiff(np.array([e0, e1])).reshape(-1)
    a0, a1 = LuceComposition(parameters).activations([errors[0], errors[1]])
    return float(a0.value()), float(a1.value()), np.asarray(a0.derivatives(), dtype=float)


def _boundary_point(parameters: LuceParameters, s: float):
    """A point on the line ``cos(theta) eps_0 + sin(theta) eps_1 = r`` (the perpendicular's foot plus s along it)."""
    c, sn = math.cos(parameters.theta), math.sin(parameters.theta)
    return parameters.r * c - s * sn, parameters.r * sn + s * c


def _worst_case_finding(worst: float, bound: float, holds: str, fails: str, key: str = "largest_error") -> Finding:
    """``holds`` when the largest sampled difference ``worst`` is below ``bound``; otherwise ``fails``
    with that difference (rounded to the bound's digits) as the counterexample."""
    if worst < bound:
        return Finding(HOLDS, holds)
    return Finding(FAILS, fails, counterexample={key: rounded(worst, round(-math.log10(bound)))})


def printed_eq32_35(gamma_fc, gamma_mc):
    """Eq 32 (two behaviours), Eq 34 and Eq 35: ``(A_FC, A_MC)``."""
    general = np.exp(gamma_fc) / (np.exp(gamma_fc) + np.exp(gamma_mc))  # Eq 32
    a_fc = np.exp(gamma_fc - gamma_mc) / (1.0 + np.exp(gamma_fc - gamma_mc))  # Eq 34
    return general, a_fc, 1.0 - a_fc  # Eq 35


@claim(id="eq32-35-luce", section="§3.1.4", equations=("32", "33", "34", "35"),
       statement="A_i = e^gamma_i / sum_j e^gamma_j; A_FC = e^(gamma_FC - gamma_MC) / (1 + e^(gamma_FC - gamma_MC)); "
                 "A_MC = 1 - A_FC",
       method="the core's luce_rule and LuceComposition.activations at 200 random points (sampled)",
       printed=printed_eq32_35)
def check_eq32_35(printed) -> Finding:
    rng = seeded_rng("eq32-35-luce")
    worst, count = 0.0, 0
    for _ in range(200):
        parameters = _random_parameters(rng)
        k0, k1, b0, b1 = parameters.coefficients()
        e0, e1 = rng.uniform(0.0, 0.3, 2)
        g0, g1 = k0 * e0 + b0, k1 * e1 + b1
        if abs(g0 - g1) > 600:
            continue
        general, a_fc, a_mc = (float(x) for x in printed(g0, g1))
        core_fc, core_mc = LuceComposition(parameters).activations([e0, e1])
        rule = luce_rule(np.array([g0, g1]))
        worst = max(worst, abs(general - core_fc), abs(a_fc - core_fc), abs(a_mc - core_mc), abs(rule[0] - a_fc))
        count += 1
    return _worst_case_finding(worst, 1e-12, f"Eq 32 (two behaviours), Eq 34 and Eq 35 equal the core's luce_rule and "
                               f"LuceComposition.activations at {count} random points (sampled, difference <= 1e-12)",
                               "Eq 32-35 disagree with the core", "largest_difference")


def printed_boundary(k0, k1, b0, b1, e1):
    """App D: the boundary ``k0 eps_0 + b0 = k1 eps_1 + b1``, in slope/intercept form
    ``eps_0 = (k1/k0) eps_1 + (b1 - b0)/k0`` (returns eps_0 for the given eps_1)."""
    return (k1 / k0) * e1 + (b1 - b0) / k0


@claim(id="appD-boundary", section="App D", equations=("Fig 17",),
       statement="A_0 = A_1 = 1/2 iff k0 eps_0 + b0 = k1 eps_1 + b1; eps_0 = (k1/k0) eps_1 + (b1 - b0)/k0; eps_1 = "
                 "(k0/k1) eps_0 + (b0 - b1)/k1",
       method="points of the printed line under the core's composition, 300 random surfaces (sampled)",
       printed=printed_boundary)
def check_boundary(printed) -> Finding:
    rng = seeded_rng("appD-boundary")
    worst, count = 0.0, 0
    for _ in range(300):
        parameters = _random_parameters(rng)
        k0, k1, b0, b1 = parameters.coefficients()
        if abs(k0) < 1e-3:
            continue
        e1 = float(rng.uniform(-0.3, 0.3))
        e0 = float(printed(k0, k1, b0, b1, e1))
        a0, a1, _ = _activation_and_gradient(parameters, e0, e1)
        # The other slope/intercept form gives back e1 (when k1 != 0).
        back = (k0 / k1) * e0 + (b0 - b1) / k1 if abs(k1) > 1e-3 else e1
        worst = max(worst, abs(a0 - 0.5), abs(a1 - 0.5), abs(back - e1))
        count += 1
    return _worst_case_finding(worst, 1e-9, f"points of the printed line have A_0 = A_1 = 1/2 under the core's "
                               f"composition, and the two slope/intercept forms agree, at {count} random surfaces "
                               "(sampled)", "the printed boundary is not where A_0 = A_1")


def printed_eq56_57(k0, k1, b0, b1, r):
    """Eq 56–57 and tan(theta) = -K1/K0: returns ``(sin theta, cos theta, tan theta)`` as printed,
    with ``b1 = -b0``: ``sin = r K1/(b0 - b1) = r K1/(2 b0)``, ``cos = r K0/(b1 - b0) = r K0/(-2 b0)``."""
    return r * k1 / (b0 - b1), r * k0 / (b1 - b0), -k1 / k0


@claim(id="eq56-57-intercepts", section="App D", equations=("56", "57"),
       statement="tan(theta) = -K1/K0; sin(theta) = r K1/(b0 - b1) = r K1/(2 b0); cos(theta) = r K0/(b1 - b0) = r "
                 "K0/(-2 b0)",
       method="the core's coefficients at 300 random surfaces (sampled)",
       printed=printed_eq56_57)
def check_eq56_57(printed) -> Finding:
    rng = seeded_rng("eq56-57-intercepts")
    worst, count = 0.0, 0
    for _ in range(300):
        parameters = _random_parameters(rng)
        if parameters.r < 1e-3:
            continue
        k0, k1, b0, b1 = parameters.coefficients()
        sine, cosine, tangent = (float(x) for x in printed(k0, k1, b0, b1, parameters.r))
        forms_2b0 = (parameters.r * k1 / (2 * b0), parameters.r * k0 / (-2 * b0))
        errors = [sine - math.sin(parameters.theta), cosine - math.cos(parameters.theta),
                  forms_2b0[0] - sine, forms_2b0[1] - cosine]
        if abs(math.cos(parameters.theta)) > 1e-2:
            errors.append((tangent - math.tan(parameters.theta)) / (1 + abs(math.tan(parameters.theta))))
        # The perpendicular's foot r (cos theta, sin theta) is on the core's boundary.
        e0, e1 = _boundary_point(parameters, 0.0)
        a0, _, _ = _activation_and_gradient(parameters, e0, e1)
        errors.append(a0 - 0.5)
        worst = max(worst, max(abs(e) for e in errors))
        count += 1
    return _worst_case_finding(worst, 1e-9, f"with the core's coefficients (b1 = -b0) Eq 56-57 and tan(theta) = -K1/K0 "
                               f"hold at {count} random surfaces, and r (cos theta, sin theta) lies on the boundary "
                               "(sampled)", "Eq 56-57 disagree with the core's surface")


def printed_eq58(gradient):
    """Eq 58: ``sigma^2 = |grad A_0| = [(dA_0/d eps_0)^2 + (dA_0/d eps_1)^2]``; returns
    ``(sigma from sigma^2 = |grad A0|, sigma from sigma^2 = the bracket)``."""
    norm = float(np.linalg.norm(gradient))
    bracket = float(gradient[0] ** 2 + gradient[1] ** 2)
    return math.sqrt(norm), math.sqrt(bracket)


@claim(id="eq58-sigma", section="App D", equations=("58",),
       statement="sigma^2 = |grad A_0| = [(dA_0/d eps_0)^2 + (dA_0/d eps_1)^2]",
       method="AutoDiffXd gradient of the core's A_0 on the boundary, 51 surfaces",
       printed=printed_eq58)
def check_eq58(printed) -> Finding:
    """On the core's boundary |grad A_0| (AutoDiffXd) must be sigma (the parameter the code sets)."""
    rng = seeded_rng("eq58-sigma")
    worst_printed, worst_corrected, example = 0.0, 0.0, None
    for parameters in [PUBLISHED] + [_random_parameters(rng) for _ in range(50)]:
        e0, e1 = _boundary_point(parameters, float(rng.uniform(-0.1, 0.1)))
        _, _, gradient = _activation_and_gradient(parameters, e0, e1)
        from_norm, from_bracket = printed(gradient)
        error = abs(from_norm - parameters.sigma) / parameters.sigma
        if error > worst_printed:
            worst_printed = error
            example = {"r": parameters.r, "theta": rounded(parameters.theta, 4), "sigma": rounded(parameters.sigma, 4),
                       "grad_A0_norm": rounded(np.linalg.norm(gradient), 6),
                       "sigma_from_sigma2_equals_norm": rounded(from_norm, 6)}
        worst_corrected = max(worst_corrected, abs(np.linalg.norm(gradient) - parameters.sigma) / parameters.sigma)
    if worst_printed < 1e-9:
        return Finding(HOLDS, "sigma^2 = |grad A0| on the boundary", details={})
    if worst_corrected < 1e-9:
        return Finding(HOLDS_WITH_CORRECTION,
                       "on the core's boundary |grad A0| (AutoDiffXd) = sigma at 51 surfaces, the published one included "
                       "(500 for sigma = 500): sigma^2 = |grad A0| fails; the bracket of Eq 58 is |grad A0|^2",
                       correction="sigma = |grad A0| = [(dA0/d eps_0)^2 + (dA0/d eps_1)^2]^(1/2) on the boundary",
                       used_in=(f"{BEHAVIOURS}.LuceParameters.coefficients",), counterexample=example)
    return Finding(FAILS, "the gradient magnitude on the boundary is not sigma", counterexample=example)


def printed_eq59_63(k0, k1, b0, b1, e0, e1):
    """Eq 59–63: ``A_0``, ``dA_0/d eps_0 = K0 A0 A1`` and ``dA_0/d eps_1 = -K1 A0 A1``."""
    x0, x1 = math.exp(k0 * e0 + b0), math.exp(k1 * e1 + b1)
    a0 = x0 / (x0 + x1)
    a1 = 1.0 - a0
    return a0, k0 * x0 * x1 / (x0 + x1) ** 2, k0 * a0 * a1, -k1 * x0 * x1 / (x0 + x1) ** 2, -k1 * a0 * a1


@claim(id="eq59-63-derivatives", section="App D", equations=("59", "60", "61", "62", "63"),
       statement="A_0 = e^(K0 eps_0 + b0)/(e^(K0 eps_0 + b0) + e^(K1 eps_1 + b1)); dA_0/d eps_0 = K0 A_0 A_1; dA_0/d "
                 "eps_1 = -K1 A_0 A_1",
       method="AutoDiffXd derivatives of the core's A_0 at 300 random points (sampled)",
       printed=printed_eq59_63)
def check_eq59_63(printed) -> Finding:
    rng = seeded_rng("eq59-63-derivatives")
    worst, count = 0.0, 0
    for _ in range(300):
        parameters = _random_parameters(rng)
        k0, k1, b0, b1 = parameters.coefficients()
        e0, e1 = _boundary_point(parameters, float(rng.uniform(-0.1, 0.1)))
        e0 += float(rng.normal(0.0, 0.2 / max(parameters.sigma, 1.0)))
        if abs(k0 * e0 + b0) > 300 or abs(k1 * e1 + b1) > 300:
            continue
        a0, _, gradient = _activation_and_gradient(parameters, e0, e1)
        p = printed(k0, k1, b0, b1, e0, e1)
        scale = max(1.0, float(np.abs(gradient).max()))
        worst = max(worst, abs(p[0] - a0), abs(p[1] - gradient[0]) / scale, abs(p[2] - gradient[0]) / scale,
                    abs(p[3] - gradient[1]) / scale, abs(p[4] - gradient[1]) / scale)
        count += 1
    return _worst_case_finding(worst, 1e-9, f"Eq 59 equals the core's A_0 and Eq 60-63 its AutoDiffXd derivatives at "
                               f"{count} random points (sampled)", "Eq 59-63 disagree with the core's derivatives")


def _norm_check(name, printed, arguments, correction, what) -> Finding:
    """The printed value against |grad A0| of the core; the correction is the printed value's magnitude
    (the printed minus sign dropped)."""
    corrected = lambda *args: abs(printed(*args))
    rng = seeded_rng(name)
    worst_printed, worst_corrected, example = 0.0, 0.0, None
    for parameters in [PUBLISHED] + [_random_parameters(rng) for _ in range(60)]:
        k0, k1, b0, b1 = parameters.coefficients()
        e0, e1 = _boundary_point(parameters, float(rng.uniform(-0.1, 0.1)))
        if name != "eq64-sigma-boundary":
            e0 += float(rng.normal(0.0, 0.5 / parameters.sigma))
        a0, a1, gradient = _activation_and_gradient(parameters, e0, e1)
        truth = float(np.linalg.norm(gradient))
        value = float(printed(*arguments(a0, a1, k0, k1)))
        fixed = float(corrected(*arguments(a0, a1, k0, k1)))
        scale = max(truth, 1e-12)
        error = abs(value - truth) / scale
        if error > worst_printed:
            worst_printed = error
            example = {"r": parameters.r, "theta": rounded(parameters.theta, 4), "sigma": rounded(parameters.sigma, 4),
                       "printed": rounded(value, 6), "grad_A0_norm": rounded(truth, 6)}
        worst_corrected = max(worst_corrected, abs(fixed - truth) / scale)
    if worst_printed < 1e-9:
        return Finding(HOLDS, f"{what} equals |grad A0| of the core (AutoDiffXd) at 61 surfaces")
    if worst_corrected < 1e-9:
        return Finding(HOLDS_WITH_CORRECTION, f"{what}: the printed value is negative, |grad A0| of the core (AutoDiffXd) is "
                       "not; without the minus sign it agrees at 61 surfaces (the published one included)",
                       correction=correction, used_in=(f"{BEHAVIOURS}.LuceParameters.coefficients",),
                       counterexample=example)
    return Finding(FAILS, f"{what} disagrees with the core", counterexample=example)


def printed_gradient_norm(a0, a1, k0, k1):
    """App D: ``||grad A_0|| = -A_0 A_1 [K0^2 + K1^2]^(1/2)``."""
    return -a0 * a1 * math.sqrt(k0 * k0 + k1 * k1)


@claim(id="appD-gradient-norm", section="App D", equations=("63",),
       statement="||grad A_0|| = -A_0 A_1 [K0^2 + K1^2]^(1/2)",
       method="AutoDiffXd gradient norm of the core's A_0 near the boundary, 61 surfaces",
       printed=printed_gradient_norm)
def check_gradient_norm(printed) -> Finding:
    return _norm_check("appD-gradient-norm", printed, lambda a0, a1, k0, k1: (a0, a1, k0, k1),
                       "||grad A0|| = A0 A1 (K0^2 + K1^2)^(1/2) >= 0", "||grad A0|| = -A0 A1 (K0^2 + K1^2)^(1/2)")


def printed_eq64(k0, k1):
    """Eq 64: ``sigma = |grad A_0|_boundary = -(K0^2 + K1^2)^(1/2) / 4``."""
    return -math.sqrt(k0 * k0 + k1 * k1) / 4.0


@claim(id="eq64-sigma-boundary", section="App D", equations=("64",),
       statement="sigma = |grad A_0|_boundary = -(K0^2 + K1^2)^(1/2) / 4",
       method="AutoDiffXd gradient norm of the core's A_0 on the boundary, 61 surfaces",
       printed=printed_eq64)
def check_eq64(printed) -> Finding:
    return _norm_check("eq64-sigma-boundary", printed, lambda a0, a1, k0, k1: (k0, k1),
                       "sigma = |grad A0|_boundary = (K0^2 + K1^2)^(1/2) / 4 >= 0", "Eq 64 on the boundary")


def printed_coefficients(r, theta, sigma):
    """App D's result: ``b0 = -2 r sigma``, ``K0 = 4 sigma cos(theta)``, ``K1 = -4 sigma sin(theta)`` (b1 = -b0)."""
    b0 = -2.0 * r * sigma
    return 4.0 * sigma * math.cos(theta), -4.0 * sigma * math.sin(theta), b0, -b0


@claim(id="appD-coefficients", section="App D", equations=("56", "57", "64"),
       statement="b0 = -2 r sigma; K0 = -(2 b0/r) cos(theta) = 4 sigma cos(theta); K1 = (2 b0/r) sin(theta) = -4 sigma "
                 "sin(theta)",
       method="the boundary line, gradient magnitude and direction of the core's surface at 81 surfaces",
       printed=printed_coefficients)
def check_coefficients(printed) -> Finding:
    """The printed coefficients put the boundary at distance r along (cos theta, sin theta), with
    |grad A0| = sigma there and A0 increasing along r_hat; the core uses exactly them."""
    rng = seeded_rng("appD-coefficients")
    worst, example, count = 0.0, None, 0
    for parameters in [PUBLISHED] + [_random_parameters(rng) for _ in range(80)]:
        k0, k1, b0, b1 = (float(x) for x in printed(parameters.r, parameters.theta, parameters.sigma))
        core = parameters.coefficients()
        surface = LuceComposition(parameters)
        c, s = math.cos(parameters.theta), math.sin(parameters.theta)
        errors = [abs(x - y) / max(1.0, abs(y)) for x, y in zip((k0, k1, b0, b1), core)]
        for offset in (-0.05, 0.0, 0.07):
            e0, e1 = _boundary_point(parameters, offset)
            g0, g1 = k0 * e0 + b0, k1 * e1 + b1  # gamma of the printed coefficients
            errors.append(abs(g0 - g1) / max(1.0, abs(g0)))  # on the line: A0 = A1 = 1/2
            _, _, gradient = _activation_and_gradient(parameters, e0, e1)
            errors.append(abs(np.linalg.norm(gradient) - parameters.sigma) / parameters.sigma)
            errors.append(0.0 if gradient @ np.array([c, s]) > 0 else 1.0)  # A0 increases along r_hat
        count += 1
        if max(errors) > worst:
            worst = max(errors)
            example = {"r": parameters.r, "theta": rounded(parameters.theta, 4), "sigma": rounded(parameters.sigma, 4),
                       "printed": rounded([k0, k1, b0, b1], 6), "core": rounded(core, 6)}
    details = {"intermediate_step": "(K0^2 + K1^2)^(1/2) = -4 sigma is impossible for sigma > 0; the printed result "
                                    "follows with (K0^2 + K1^2)^(1/2) = 4 sigma and the root b0 = -2 r sigma < 0"}
    if worst < 1e-9:
        return Finding(HOLDS, f"at {count} surfaces (the published one included) the printed b0, K0, K1 put A0 = A1 = 1/2 "
                       "on cos(theta) eps_0 + sin(theta) eps_1 = r, with |grad A0| = sigma there and A0 increasing "
                       "along r_hat; LuceParameters.coefficients returns exactly them", details=details)
    return Finding(FAILS, "the printed coefficients do not give the surface (r, theta, sigma)", counterexample=example,
                   details=details)


def printed_published_surface():
    """§3.1.4: with (r, theta, sigma) = (0.01, 0, 500) a single linear decision surface separates the
    error plane: force closure active above eps_FC = r, moment closure below, for every eps_MC."""
    return {"boundary_eps_fc": 0.01, "independent_of_eps_mc": True}


@claim(id="published-boundary", section="§3.1.4", equations=("34", "Fig 6"),
       statement="a single linear decision surface; a relatively sharp profile with r = 0.01, theta = 0.0, sigma = "
                 "500.0",
       method="the core's composition with the published parameters",
       printed=printed_published_surface)
def check_published_surface(printed) -> Finding:
    expected = printed()
    composition = LuceComposition(PUBLISHED)
    k0, k1, b0, b1 = PUBLISHED.coefficients()
    mc_values = np.linspace(0.0, 1.0, 11)
    at_line = np.array([composition.activations([expected["boundary_eps_fc"], m])[0] for m in mc_values])
    above = np.array([composition.activations([0.05, m])[0] for m in mc_values])
    below = np.array([composition.activations([0.0, m])[0] for m in mc_values])
    # The width of the switching band (A_FC from 0.1 to 0.9): 2 ln 9 / K0.
    width = 2.0 * math.log(9.0) / k0
    details = {"coefficients": rounded([k0, k1, b0, b1], 6), "A_FC_at_eps_fc_0": rounded(float(below.max()), 12),
               "A_FC_at_eps_fc_0.05": rounded(float(above.min()), 12), "band_10_90_width": rounded(width, 6)}
    independent = k1 == 0.0 and bool(np.allclose(at_line, 0.5, atol=1e-12))
    if independent == expected["independent_of_eps_mc"] and above.min() > 0.999 and below.max() < 1e-6:
        return Finding(HOLDS, f"the core's surface for (0.01, 0, 500): K1 = 0, so A_FC = 1/2 exactly on eps_FC = 0.01 for "
                       f"every eps_MC; A_FC = {below.max():.1e} at eps_FC = 0 and > 0.999 at eps_FC = 0.05; the "
                       f"10-90 % band is {width:.4f} wide (sharp)", details=details)
    return Finding(FAILS, "the published surface is not the line eps_FC = 0.01", counterexample=details)
