"""Claims of §3.1.2 and App B: the force-closure gradient, its minimizers and the regulator (Eq 20–24, 48–51).

Along each contact coordinate the gradient of ``epsilon_S^FC`` is a sinusoid
(Eq 20 in theta, Eq 23 in phi), so the metric is unimodal there and its
minimizer has a closed form (Eq 21, 24); the behaviour steers to it with the
slope of a quadratic (Eq 22, 24), the regulator of Appendix B (Eq 48–51),
its denominator floored. Derivations are the core's: derivatives of
``sufficiency`` of ``first_harmonic_wrench`` (symbolic or ``AutoDiffXd``),
``force_closure_coefficients`` (Eq 20's A, B), the behaviour
``force_closure`` (targets, regulator slopes) and the quadratic regulator,
as the code runs them.
"""

from __future__ import annotations

import math

import numpy as np

from drake_grasp.model.behaviours import force_closure, force_closure_coefficients
from drake_grasp.model.regulators import quadratic_regulator_gradient
from drake_grasp.model.sufficiency import residual, sufficiency, sufficiency_gradient
from drake_grasp.base.wrench import first_harmonic_wrench
from drake_grasp.claims.compare import combined_finding, compare, evidence_of, quiet, summarize
from drake_grasp.claims.findings import (
    BEHAVIOURS,
    COUNTEREXAMPLE,
    FAILS,
    HOLDS,
    HOLDS_WITH_CORRECTION,
    NUMERICAL,
    PROOF,
    Finding,
    seeded_rng,
    REGULATORS,
)
from drake_grasp.claims.models import (
    along_coordinate,
    derivative_at,
    force_closure_metric,
    gradient_of,
    planar_symbols,
    spatial_psi,
    spatial_symbols,
)
from drake_grasp.claims.registry import claim
from drake_grasp.claims.symbolic import Symbols, jacobian, prove_identity, rounded


def _others_sum(x):
    """``sum_{i != k} x_i`` for every k, (..., n) (any scalar type)."""
    x = np.asarray(x)
    return x.sum(axis=-1, keepdims=True) - x


# ----------------------------------------------------------------------------
# Eq 20–21: the gradient along theta_k, its sinusoidal form and the minimizer.


def printed_eq20_lines(theta, phi, t):
    """Eq 20's first three lines and the printed ``(A_theta_k, B_theta_k)``, each (n,).

    Line 1: ``-(2/n)(t_fx - (1/n) sum_{i!=k} f_x,i) df_x,k/dtheta_k - (2/n)(t_fy - ...) df_y,k/dtheta_k``
    with ``f`` from Eq 16 and its derivatives from Eq 18; line 2 the same in
    sines and cosines; line 3 ``A cos theta_k + B sin theta_k``.
    """
    theta, phi = np.asarray(theta), np.asarray(phi)
    t = np.asarray(t)
    n = theta.shape[-1]
    ct, st, cp = np.cos(theta), np.sin(theta), np.cos(phi)
    f_x, f_y = -ct * cp, -st * cp  # Eq 16
    df_x, df_y = st * cp, -ct * cp  # Eq 18
    line1 = (-2.0 / n) * (t[0] - _others_sum(f_x) / n) * df_x - (2.0 / n) * (t[1] - _others_sum(f_y) / n) * df_y
    line2 = ((2.0 / n) * (t[1] + _others_sum(st * cp) / n) * (ct * cp)
             - (2.0 / n) * (t[0] + _others_sum(ct * cp) / n) * (st * cp))
    A = (2.0 / n) * (t[1] + _others_sum(st * cp) / n) * cp
    B = -(2.0 / n) * (t[0] + _others_sum(ct * cp) / n) * cp
    line3 = A * ct + B * st
    return line1, line2, line3, A, B


@claim(id="eq20-gradient", section="§3.1.2", equations=("20",),
       statement="d eps_FC/d theta_k = -(2/n)(t_fx - (1/n) sum_{i!=k} f_x,i) df_x,k/d theta_k - (2/n)(t_fy - ...) "
                 "df_y,k/d theta_k = ... = A_theta_k cos theta_k + B_theta_k sin theta_k, A = (2/n)(t_fy + (1/n) "
                 "sum_{i!=k} sin theta_i cos phi_i) cos phi_k, B = -(2/n)(t_fx + (1/n) sum_{i!=k} cos theta_i cos "
                 "phi_i) cos phi_k",
       method="symbolic derivative of the core's eps_FC (sin/cos reduction), n = 3 in space, any t; the core's "
              "force_closure_coefficients compared",
       printed=printed_eq20_lines)
def check_eq20_gradient(printed) -> Finding:
    rng = seeded_rng("eq20-gradient")
    results = []

    def true_gradient(theta, phi, t):
        return gradient_of(lambda x: sufficiency(first_harmonic_wrench(spatial_psi(x, phi)).w, t), theta)

    symbols = spatial_symbols(3)
    for index, label in ((0, "line 1"), (1, "line 2"), (2, "line 3 (A cos + B sin)")):
        results.append((f"{label}, space n=3",
                        compare(lambda theta, phi, t, i=index: printed(theta, phi, t)[i], true_gradient,
                                symbols, rng)))

    def core_coefficients(theta, phi, t):
        A, B = force_closure_coefficients(spatial_psi(theta, phi), t)
        return np.concatenate([np.ravel(A), np.ravel(B)])

    results.append(("printed A, B = force_closure_coefficients(), space n=3",
                    compare(lambda theta, phi, t: np.concatenate([np.ravel(printed(theta, phi, t)[3]),
                                                                  np.ravel(printed(theta, phi, t)[4])]),
                            core_coefficients, symbols, rng)))
    return combined_finding("Eq 20 lines 1-3 and A_theta, B_theta against the core's derivative", results)


def printed_eq20_phase(A, B, theta):
    """Eq 20, last line: ``(A^2 + B^2)^(1/2) sin(theta_k + psi_k)``, ``psi_k = tan^-1(A/B)``."""
    return np.sqrt(A * A + B * B) * np.sin(theta + np.arctan(A / B))


def corrected_eq20_phase(A, B, theta):
    """Eq 20 corrected: ``psi_k = atan2(A, B)``."""
    return np.sqrt(A * A + B * B) * np.sin(theta + np.arctan2(A, B))


@claim(id="eq20-phase", section="§3.1.2", equations=("20",),
       statement="A_theta_k cos theta_k + B_theta_k sin theta_k = (A^2 + B^2)^(1/2) sin(theta_k + psi_k), psi_k = "
                 "tan^-1(A_theta_k / B_theta_k)",
       method="algebraic: the amplitude-phase form (atan2 as a (sin, cos) pair, the amplitude a root) against the "
              "symbolic gradient of the core's eps_FC, n = 3 planar; the printed form at 200 random grasps (witness)",
       printed=printed_eq20_phase)
def check_eq20_phase(printed) -> Finding:
    rng = seeded_rng("eq20-phase")
    symbols = planar_symbols(3)

    def using(form):
        def value(theta, t):
            A, B = force_closure_coefficients(np.asarray(theta)[..., None], t)
            return form(A, B, np.asarray(theta))
        return value

    def true_gradient(theta, t):
        return gradient_of(lambda x: force_closure_metric(x, t), theta)

    return combined_finding(
        "Eq 20's amplitude-phase form", [("plane n=3", compare(using(printed), true_gradient, symbols, rng, 200))],
        correction="psi_k = atan2(A_theta_k, B_theta_k) (the quadrant of (B, A)); with tan^-1(A/B) the sign of "
                   "the whole gradient flips wherever B_theta_k < 0",
        correction_results=[("plane n=3", compare(using(corrected_eq20_phase), true_gradient, symbols, rng, 200))],
        used_in=(f"{BEHAVIOURS}.force_closure", f"{REGULATORS}.sinusoid_regulator"))


def printed_unimodal(scan):
    """§3.1.2: the force-closure metric is a *unimodal* error function of each ``theta_k``:
    exactly one local minimum per period of a periodic scan (1-D array)."""
    scan = np.asarray(scan)
    left, right = np.roll(scan, 1), np.roll(scan, -1)
    return int(np.sum((scan < left) & (scan <= right))) == 1


@claim(id="eq20-unimodal", section="§3.1.2", equations=("20",),
       statement="the sufficiency metric employing the force closure model generates a unimodal error function",
       method="symbolic proof of d3eps/dx3 + deps/dx = 0 along every coordinate of the core's eps_FC; dense scans",
       printed=printed_unimodal)
def check_unimodal(printed, metric=None, label="the core's FC metric") -> Finding:
    """Symbolic proof that ``d3 eps / d x3 + d eps / d x == 0`` along every coordinate x of the
    core's FC metric (so the metric is ``c + R cos(x - x*)`` along x), and the printed
    predicate on dense scans along random coordinates.

    ``metric(psi, t)`` defaults to the core's FC metric; another metric (the exact square)
    must make the check fail.
    """
    rng = seeded_rng("eq20-unimodal")
    metric = metric or (lambda psi, t: sufficiency(first_harmonic_wrench(psi).w, t))
    proof = None
    spatial = True
    raised = None
    try:
        symbols = spatial_symbols(3)
        with quiet():
            values = symbols.symbolic()
            psi = spatial_psi(values["theta"], values["phi"])
            from drake_grasp.claims.models import variables_of

            variables = variables_of(psi)
            eps = metric(psi, values["t"])
            first = jacobian([eps], variables)[0]
            second = np.array([jacobian([first[i]], [variables[i]])[0, 0] for i in range(len(variables))])
            third = np.array([jacobian([second[i]], [variables[i]])[0, 0] for i in range(len(variables))])
            proof = prove_identity(third + first, np.zeros(len(variables)), symbols.ring)
    except (ValueError, TypeError, RuntimeError) as error:
        proof = None
        spatial = False
        raised = f"{type(error).__name__}: {str(error).splitlines()[0][:80]}" if str(error) else type(error).__name__
    failures = None
    lines = 0
    grid = np.linspace(0.0, 2.0 * math.pi, 4001)[:-1]
    for _ in range(60):
        n = int(rng.integers(2, 5))
        psi = np.stack([rng.uniform(0, 2 * math.pi, n), rng.uniform(-1.2, 1.2, n)], axis=-1) if spatial \
            else rng.uniform(0, 2 * math.pi, (n, 1))
        t = rng.uniform(-0.3, 0.3, 6 if spatial else 3)
        k, a = int(rng.integers(n)), int(rng.integers(psi.shape[-1]))
        batch = np.repeat(psi[None], grid.size, axis=0)
        batch[:, k, a] = grid
        scan = metric(batch, t)
        lines += 1
        if not printed(scan):
            left, right = np.roll(scan, 1), np.roll(scan, -1)
            minima = np.where((scan < left) & (scan <= right))[0]
            failures = {"psi": rounded(psi, 4), "t": rounded(t, 4), "contact": k, "coordinate": a,
                        "local_minima_at": rounded(grid[minima], 4)}
            break
    proved = proof is not None and proof.holds
    if failures is None and proved:
        return Finding(HOLDS, f"{label}: d3eps/dx3 + deps/dx = 0 proved symbolically for every theta_k and phi_k "
                       "(n=3, any t), so eps = c + R cos(x - x*) along each coordinate: one minimum per period "
                       f"(none if R = 0); {lines} dense scans agree", details={"scans": lines}, evidence_class=PROOF)
    if failures is None:
        if proof is None:
            why = f"the symbolic step raised ({raised}), so only the scans remain"
        elif proof.decided:
            why = ("d3eps/dx3 + deps/dx = 0 is refuted exactly, so the metric is not a sinusoid along a coordinate "
                   "and the proof of unimodality does not apply; only the scans remain")
        else:
            why = "d3eps/dx3 + deps/dx = 0 was not decided exactly, so only the scans remain"
        return Finding(HOLDS, f"{label}: one minimum per period on {lines} dense scans (no proof)",
                       details={"scans": lines}, evidence_class=NUMERICAL, why_numerical=why)
    return Finding(FAILS, f"{label}: not a sinusoid along a coordinate", counterexample=failures,
                   evidence_class=COUNTEREXAMPLE)


def printed_eq21(A, B):
    """Eq 21: ``theta_k* = -tan^-1(A_theta_k / B_theta_k)``."""
    return -np.arctan(A / B)


def corrected_minimizer(A, B):
    """Eq 21 and 24 corrected: ``x_k* = -atan2(A, B)``."""
    return -np.arctan2(A, B)


def _fc_psi(values):
    """``psi`` (n, d) from the symbols' ``theta`` (and ``phi``)."""
    theta = np.asarray(values["theta"])
    return theta[:, None] if "phi" not in values else spatial_psi(theta, values["phi"])


def minimizer_results(form, coefficients, coordinate: int, symbols: Symbols, rng, samples: int = 48) -> list:
    """Conditions (A) and (B) of §3.1.2 at ``x_k* = form(A_k, B_k)`` along ``coordinate`` of every contact.

    (A): the slope of the core's eps_FC vanishes there; (B): its curvature there is
    ``+(A_k^2 + B_k^2)^(1/2)``, the amplitude of the sinusoid (so ``x_k*`` is its minimum, not
    its maximum). Proved with ``x_k*`` substituted (an ``atan2`` as a ``(sin, cos)`` pair), or
    sampled with a witness.

    Args:
        form: the minimizer ``form(A, B)`` (printed or corrected).
        coefficients: ``coefficients(psi, t) -> (A, B)``, each (n,).
        coordinate: 0 (theta, Eq 21) or 1 (phi, Eq 24).
    """
    def at_minimizer(condition):
        def value(**values):
            psi, t = _fc_psi(values), values["t"]
            A, B = coefficients(psi, t)
            out = []
            for k in range(psi.shape[0]):
                slope, curvature = along_coordinate(
                    lambda p: sufficiency(first_harmonic_wrench(p).w, t), psi, (k, coordinate), form(A[k], B[k]))
                out.append(slope if condition == "A" else curvature - np.sqrt(A[k] * A[k] + B[k] * B[k]))
            return np.array(out, dtype=object)
        return value

    def zero(**values):
        return np.zeros(np.shape(values["theta"]))

    return [("(A) zero slope at x_k*", compare(at_minimizer("A"), zero, symbols, rng, samples)),
            ("(B) curvature (A^2 + B^2)^(1/2) > 0 at x_k*", compare(at_minimizer("B"), zero, symbols, rng, samples))]


def code_target_results(coefficients, coordinate: int, symbols: Symbols, rng) -> list:
    """The code's target (``force_closure``) is ``-atan2(A_k, B_k)``: equal sines and cosines."""
    def code(**values):
        target = force_closure(_fc_psi(values), values["t"]).target[:, coordinate]
        return np.concatenate([np.sin(target), np.cos(target)])

    def corrected(**values):
        A, B = coefficients(_fc_psi(values), values["t"])
        target = corrected_minimizer(A, B)
        return np.concatenate([np.sin(target), np.cos(target)])

    return [("the code's target (force_closure) = -atan2(A, B)", compare(code, corrected, symbols, rng))]


@claim(id="eq21-minimizer", section="§3.1.2", equations=("21",),
       statement="(A) d eps/d theta_k ~ sin(theta_k + psi_k) = 0, (B) d2 eps/d theta_k2 ~ cos(theta_k + psi_k) > 0; "
                 "the solution of (A) satisfying (B) is theta_k* = -tan^-1(A_theta_k / B_theta_k)",
       method="symbolic: the core's slope and curvature along theta_k at the minimizer substituted (atan2 as a "
              "(sin, cos) pair, roots as symbols), n = 3 planar; the code's target compared; witness for the printed "
              "form",
       printed=printed_eq21)
def check_eq21(printed) -> Finding:
    """Conditions (A) and (B) at the printed and at the corrected minimizer, proved (or a witness),
    and the code's target; with eq20-unimodal (the metric is a sinusoid along theta_k) they make
    the minimizer the minimum."""
    rng = seeded_rng("eq21-minimizer")
    symbols = planar_symbols(3)
    return combined_finding(
        "Eq 21 against the core's eps_FC along theta_k", minimizer_results(printed, force_closure_coefficients, 0,
                                                                           symbols, rng),
        correction="theta_k* = -atan2(A_theta_k, B_theta_k): conditions (A) and (B) hold there (the printed "
                   "-tan^-1(A/B) is the maximum where B < 0)",
        correction_results=(minimizer_results(corrected_minimizer, force_closure_coefficients, 0, symbols, rng)
                            + code_target_results(force_closure_coefficients, 0, symbols, rng)),
        used_in=(f"{BEHAVIOURS}.force_closure",),
        extra="the metric is a sinusoid along theta_k (eq20-unimodal), so (A) and (B) make it the minimum")


# ----------------------------------------------------------------------------
# Eq 22 and the floor of its denominator.


def _sign_agreement(gradient_fn, rng, count=300):
    """Largest violation of ``sign(regulator slope) == sign(true gradient)`` over sampled grasps."""
    worst = None
    for _ in range(count):
        n = int(rng.integers(2, 5))
        theta = rng.uniform(0, 2 * math.pi, n)
        t = rng.uniform(-0.3, 0.3, 3)
        model = first_harmonic_wrench(theta[:, None])
        true = sufficiency_gradient(model.G, residual(model.w, t))[:, 0]
        slope = gradient_fn(theta, t)
        bad = np.where((np.sign(slope) != np.sign(true)) & (np.abs(true) > 1e-9))[0]
        if bad.size and worst is None:
            k = int(bad[0])
            worst = {"theta": rounded(theta, 4), "t": rounded(t, 4), "contact": k,
                     "regulator_slope": rounded(slope[k], 6), "true_gradient": rounded(true[k], 6)}
    return worst


#: Offsets (rad) from the minimizer below the default floor of Eq 22's denominator (1e-6), both signs.
NEAR_EQUILIBRIUM = (-5e-7, -1e-7, 1e-7, 5e-7)


def _near_equilibrium_signs(rng, count: int = 40):
    """The sign of the code's regulator (``force_closure``) at grasps within the floor of the
    minimizer: contact ``k`` at ``theta_k* + offset`` (the minimizer depends on the other contacts
    only), for each offset of :data:`NEAR_EQUILIBRIUM`. Here the floor decides the denominator, so
    this exercises the floored path; the regulator must have the sign of the true gradient
    (``sufficiency_gradient``). Returns the first violation, or ``None``."""
    for _ in range(count):
        n = int(rng.integers(2, 5))
        theta = rng.uniform(0, 2 * math.pi, n)
        t = rng.uniform(-0.3, 0.3, 3)
        k = int(rng.integers(n))
        target = force_closure(theta[:, None], t).target[k, 0]
        for offset in NEAR_EQUILIBRIUM:
            point = theta.copy()
            point[k] = target + offset
            model = first_harmonic_wrench(point[:, None])
            true = sufficiency_gradient(model.G, residual(model.w, t))[k, 0]
            slope = force_closure(point[:, None], t).gradient[k, 0]
            if abs(true) > 0.0 and np.sign(slope) != np.sign(true):
                return {"theta": rounded(point, 9), "t": rounded(t, 4), "contact": k, "offset_from_minimizer": offset,
                        "regulator_slope": float(f"{slope:.3e}"), "true_gradient": float(f"{true:.3e}")}
    return None


def printed_eq22(excess, delta):
    """Eq 22: ``2 (eps - eps*) / (theta_k - theta_k*)``."""
    return 2.0 * excess / delta


def regulator_sign_results(rng) -> list:
    """The sign of the code's regulator (``sinusoid_regulator``) is the sign of the true slope.

    Along a coordinate ``x`` where the metric's slope is ``g = a cos x + b sin x`` and its
    curvature ``h = b cos x - a sin x`` (Eq 20, 23), the code takes ``delta = atan2(g, h)`` in
    (-pi, pi], ``excess = 2 R sin^2(delta/2)`` and the slope ``2 excess / delta`` (Eq 22, 24),
    ``R = (a^2 + b^2)^(1/2)``. Proved for generic ``a, b`` and angle ``x``: ``R sin(delta) = g``
    and ``excess = R - h`` (so ``excess >= 0``, zero only at the minimum); hence, by the range of
    atan2, ``sign(delta) = sign(g)`` and the slope has the sign of ``g`` wherever it is not zero.
    """
    from drake_grasp.model.regulators import sinusoid_regulator

    symbols = Symbols(angles={"x": ()}, reals={"a": ((), -1.0, 1.0), "b": ((), -1.0, 1.0)})

    def regulator(x, a, b):
        return sinusoid_regulator(a, b, np.cos(x), np.sin(x), x)

    def amplitude(a, b):
        return np.sqrt(a * a + b * b)

    return [("R sin(delta) = a cos x + b sin x (sinusoid_regulator)",
             compare(lambda x, a, b: amplitude(a, b) * np.sin(regulator(x, a, b)[2]),
                     lambda x, a, b: a * np.cos(x) + b * np.sin(x), symbols, rng)),
            ("excess = R - (b cos x - a sin x) >= 0 (sinusoid_regulator)",
             compare(lambda x, a, b: regulator(x, a, b)[3],
                     lambda x, a, b: amplitude(a, b) - (b * np.cos(x) - a * np.sin(x)), symbols, rng))]


@claim(id="eq22-regulator", section="§3.1.2, App B", equations=("22",),
       statement="d eps_S/d theta |_{theta_k}^{FC} = 2 (eps_S^FC - eps_S*) / (theta_k - theta_k*), a convex "
                 "(quadratic) controller with the same stable minima",
       method="algebraic: the slope at theta_k of the Appendix B quadratic (a rational identity), the code's "
              "quadratic_regulator_gradient, and the sign of the code's regulator (atan2 and its half angle as (sin, "
              "cos) pairs); signs of the code's regulator against the true gradient at 300 grasps (corroboration)",
       printed=printed_eq22)
def check_eq22(printed) -> Finding:
    """Eq 22 is the slope at theta_k of the Appendix B quadratic (the corrected Eq 51; rational
    identity), the code's regulator is Eq 22, and its sign is the true gradient's (proved for the
    code's sinusoid regulator: see :func:`regulator_sign_results`; sampled at grasps too)."""
    rng = seeded_rng("eq22-regulator")
    symbols = Symbols(reals={"theta_k": ((), -3.0, 3.0), "theta_star": ((), -3.0, 3.0),
                             "error": ((), 0.5, 1.0), "minimum": ((), 0.0, 0.4)})

    def printed_slope(theta_k, theta_star, error, minimum):
        return printed(error - minimum, theta_k - theta_star)

    def quadratic_slope(theta_k, theta_star, error, minimum):
        return derivative_at(lambda x: corrected_eq51(x, theta_k, theta_star, error, minimum), theta_k)

    def code_slope(theta_k, theta_star, error, minimum):
        return quadratic_regulator_gradient(error - minimum, theta_k - theta_star)

    results = [("the slope of the Appendix B quadratic at theta_k (theta_k != theta_k*)",
                compare(printed_slope, quadratic_slope, symbols, rng, 200)),
               ("the code's quadratic_regulator_gradient (|theta_k - theta_k*| above its floor)",
                compare(printed_slope, code_slope, symbols, rng))]
    results += regulator_sign_results(rng)
    worst = _sign_agreement(lambda theta, t: force_closure(theta[:, None], t).gradient[:, 0], rng)
    worst = worst or _near_equilibrium_signs(rng)
    code_equals_printed = True
    for _ in range(50):
        n = int(rng.integers(2, 5))
        out = force_closure(rng.uniform(0, 2 * math.pi, (n, 1)), rng.uniform(-0.3, 0.3, 3))
        big = np.abs(out.delta) > 1e-3
        if not np.allclose(out.gradient[big], printed(out.excess, out.delta)[big], rtol=1e-12, atol=1e-15):
            code_equals_printed = False
    details = {"slope_agrees": bool(results[0][1].identical), "code_is_eq22": code_equals_printed}
    if all(c.identical for _, c in results) and worst is None and code_equals_printed:
        evidence, why = evidence_of(results)
        return Finding(HOLDS, "Eq 22: " + summarize(results) + "; so the code's regulator has the sign of the true "
                       "gradient (delta = atan2 in (-pi, pi]) and descends to the same minima; 300 sampled grasps "
                       "agree (force_closure), and 160 within the floor of the minimizer (|delta| <= 5e-7, both signs)", details=details, evidence_class=evidence, why_numerical=why)
    failed = next(((label, c) for label, c in results if not c.identical), None)
    counterexample = worst or (failed and {"model": failed[0], **(failed[1].worst or {})}) or {
        "note": "the code's regulator is not Eq 22"}
    evidence = failed[1].evidence_class if failed else COUNTEREXAMPLE
    return Finding(FAILS, "Eq 22 is not the slope of the quadratic, or descends the wrong way",
                   counterexample=counterexample, details=details, evidence_class=evidence)


def printed_floor(delta, floor):
    """§3.1.2 after Eq 22: the denominator ``max(eps, theta_k - theta_k*)``."""
    return np.maximum(floor, delta)


@claim(id="eq22-floor", section="§3.1.2", equations=("22",),
       statement="stability is enhanced in the vicinity of the equilibrium if max(eps, (theta_k - theta_k*)) is used "
                 "in the denominator of Equation 22",
       method="a witness grasp for the printed floor; the sign of the code's regulator (proved, as for Eq 22) with the "
              "signed floor; signs of the floored regulator against the true gradient at 300 grasps (corroboration)",
       printed=printed_floor)
def check_floor(printed) -> Finding:
    rng = seeded_rng("eq22-floor")
    floor = 1e-6

    def slope_with(denominator):
        def slope(theta, t):
            out = force_closure(theta[:, None], t)
            return 2.0 * out.excess[:, 0] / denominator(out.delta[:, 0], floor)
        return slope

    worst_printed = _sign_agreement(slope_with(printed), rng) or _printed_floor_near_equilibrium(printed, floor)
    worst_corrected = _sign_agreement(slope_with(corrected_floor), seeded_rng("eq22-floor-corrected"))
    # The code's floored denominator is the correction, above and below the floor, both signs.
    deltas = np.array([-0.2, -1e-3, -5e-7, -1e-7, 1e-7, 5e-7, 1e-3, 0.2])
    code_uses = bool(np.allclose(quadratic_regulator_gradient(np.full(deltas.shape, 0.3), deltas, floor),
                                 2 * 0.3 / corrected_floor(deltas, floor), rtol=1e-12, atol=0.0))
    worst_code = _near_equilibrium_signs(seeded_rng("eq22-floor-near"))
    lemma = regulator_sign_results(rng)
    details = {"code_uses_signed_floor": code_uses, "code_signs_within_the_floor": worst_code is None}
    if worst_printed is None:
        return Finding(HOLDS, "the printed floor keeps the descent direction at every sampled grasp", details=details,
                       evidence_class=NUMERICAL, why_numerical="the sign agreement was only sampled")
    if worst_corrected is None and worst_code is None and code_uses and all(c.identical for _, c in lemma):
        evidence, why = evidence_of(lemma)
        return Finding(HOLDS_WITH_CORRECTION,
                       "with max(eps, theta_k - theta_k*) the regulator slope has the wrong sign for every "
                       "theta_k < theta_k* (a sampled grasp is the witness); sign(d) max(eps, |d|) has the sign of d "
                       "= delta, which is the sign of the true gradient (" + summarize(lemma) + "; see "
                       "eq22-regulator); the code's denominator is sign(d) max(eps, |d|) above and below the floor, and its "
                       "regulator has the sign of the true gradient at 300 sampled grasps and at 160 within the floor of "
                       "the minimizer (|d| <= 5e-7, both signs)",
                       correction="denominator sign(d) max(eps, |d|), d = theta_k - theta_k* wrapped to (-pi, pi]",
                       used_in=("drake_grasp.base.scalar.signed_floor", f"{REGULATORS}.quadratic_regulator_gradient"),
                       counterexample=worst_printed, details=details, evidence_class=evidence, why_numerical=why)
    return Finding(FAILS, "the floored regulator descends the wrong way, or the code's floor is not the correction",
                   counterexample=worst_code or worst_printed, details=details, evidence_class=COUNTEREXAMPLE)


def corrected_floor(delta, floor):
    """The corrected floor of Eq 22's denominator: ``sign(d) max(eps, |d|)`` (``sign(0) = +1``)."""
    delta = np.asarray(delta, dtype=float)
    return np.where(delta < 0.0, -1.0, 1.0) * np.maximum(floor, np.abs(delta))


def _printed_floor_near_equilibrium(printed, floor):
    """A witness for the printed floor within it: at ``d = -floor/2`` the slope ``2 excess / max(eps, d)``
    is positive while the true slope (the sign of ``d``) is negative."""
    d = -0.5 * floor
    slope = 2.0 * 0.3 / float(printed(np.array([d]), floor)[0])
    if slope > 0.0:
        return {"delta": d, "excess": 0.3, "floored_slope": float(f"{slope:.3e}"), "true_slope_sign": -1}
    return None


# ----------------------------------------------------------------------------
# Eq 23–24: the phi direction.


def printed_eq23(theta, phi, t):
    """Eq 23 as printed, (n,): ``(A^2 + B^2) sin(phi_k + tan^-1(A/B))`` with
    ``A = (2/n)(t_mz + sum_{i!=k} sin phi_i)``,
    ``B = -(2/n)(t_fx + t_fy + sum_{i!=k} cos(theta_i - theta_k) cos phi_i)``."""
    A, B = printed_eq23_coefficients(theta, phi, t)
    return (A * A + B * B) * np.sin(np.asarray(phi) + np.arctan(A / B))


def printed_eq23_coefficients(theta, phi, t):
    theta, phi, t = np.asarray(theta), np.asarray(phi), np.asarray(t)
    n = theta.shape[-1]
    A = (2.0 / n) * (t[5] + _others_sum(np.sin(phi)))
    coupling = np.cos(theta[None, :] - theta[:, None]) * np.cos(phi)[None, :]  # [k, i]
    others = coupling.sum(axis=-1) - np.cos(phi)  # drop i = k
    B = -(2.0 / n) * (t[0] + t[1] + others)
    return A, B


def corrected_eq23_coefficients(theta, phi, t):
    """``A_phi = (2/n)(t_fz + (1/n) sum_{i!=k} sin phi_i)``,
    ``B_phi = -(2/n)(t_fx cos theta_k + t_fy sin theta_k + (1/n) sum_{i!=k} cos(theta_i - theta_k) cos phi_i)``."""
    theta, phi, t = np.asarray(theta), np.asarray(phi), np.asarray(t)
    n = theta.shape[-1]
    A = (2.0 / n) * (t[2] + _others_sum(np.sin(phi)) / n)
    coupling = np.cos(theta[None, :] - theta[:, None]) * np.cos(phi)[None, :]
    others = coupling.sum(axis=-1) - np.cos(phi)
    B = -(2.0 / n) * (t[0] * np.cos(theta) + t[1] * np.sin(theta) + others / n)
    return A, B


def _phi_coefficients(psi, t):
    """Eq 23's corrected ``(A_phi, B_phi)`` from ``psi`` (n, 2)."""
    return corrected_eq23_coefficients(psi[:, 0], psi[:, 1], t)


@claim(id="eq23-phi-gradient", section="§3.1.2", equations=("23",),
       statement="d eps_FC/d phi_k = (A_phi^2 + B_phi^2) sin(phi_k + tan^-1(A_phi/B_phi)), A_phi = (2/n)(t_mz + "
                 "sum_{i!=k} sin phi_i), B_phi = -(2/n)(t_fx + t_fy + sum_{i!=k} cos(theta_i - theta_k) cos phi_i)",
       method="symbolic proof of the correction (A cos phi + B sin phi; the amplitude-phase form with atan2 as a "
              "(sin, cos) pair) against the derivative of the core's eps_FC, and of the code's phi target; the printed "
              "form evaluated at 200 random grasps (witness)",
       printed=printed_eq23)
def check_eq23(printed) -> Finding:
    rng = seeded_rng("eq23-phi-gradient")
    symbols = spatial_symbols(3)

    def true_gradient(theta, phi, t):
        return gradient_of(lambda x: sufficiency(first_harmonic_wrench(spatial_psi(theta, x)).w, t), phi)

    def corrected_sinusoid(theta, phi, t):
        A, B = corrected_eq23_coefficients(theta, phi, t)
        return A * np.cos(phi) + B * np.sin(phi)

    def corrected_amplitude_phase(theta, phi, t):
        A, B = corrected_eq23_coefficients(theta, phi, t)
        return np.sqrt(A * A + B * B) * np.sin(np.asarray(phi) + np.arctan2(A, B))

    def printed_coefficients_sinusoid(theta, phi, t):
        A, B = printed_eq23_coefficients(theta, phi, t)
        return A * np.cos(phi) + B * np.sin(phi)

    results = [("space n=3", compare(printed, true_gradient, symbols, rng, 200))]
    defects = {
        "printed_A_B_in_A cos + B sin": compare(printed_coefficients_sinusoid, true_gradient, symbols, rng).identical,
    }
    correction_results = [
        ("A cos phi + B sin phi, space n=3", compare(corrected_sinusoid, true_gradient, symbols, rng)),
        ("amplitude-phase form, space n=3", compare(corrected_amplitude_phase, true_gradient, symbols, rng, 200)),
    ] + [(f"{label}, space n=3", c) for label, c in code_target_results(_phi_coefficients, 1, symbols, rng)]
    return combined_finding(
        "Eq 23", results,
        correction="d eps/d phi_k = A cos phi_k + B sin phi_k = (A^2 + B^2)^(1/2) sin(phi_k + atan2(A, B)), "
                   "A = (2/n)(t_fz + (1/n) sum_{i!=k} sin phi_i), B = -(2/n)(t_fx cos theta_k + t_fy sin theta_k "
                   "+ (1/n) sum_{i!=k} cos(theta_i - theta_k) cos phi_i)",
        correction_results=correction_results, used_in=(f"{BEHAVIOURS}.force_closure",),
        details={"printed_coefficients_correct": defects["printed_A_B_in_A cos + B sin"]})


def printed_eq24(A, B):
    """Eq 23–24's minimizer: ``phi_k* = -tan^-1(A_phi / B_phi)`` (Eq 24 is then Eq 22's form in phi)."""
    return -np.arctan(A / B)


def _printed_phi_coefficients(psi, t):
    """Eq 23's printed ``(A_phi, B_phi)`` from ``psi`` (n, 2)."""
    return printed_eq23_coefficients(psi[:, 0], psi[:, 1], t)


@claim(id="eq24-phi-regulator", section="§3.1.2", equations=("23", "24"),
       statement="phi_k* = -tan^-1(A_phi / B_phi); d eps_S/d phi |_{phi_k}^{FC} = 2 (eps_S^FC - eps_S*)/(phi_k - "
                 "phi_k*)",
       method="symbolic: the core's slope and curvature along phi_k at the minimizer substituted (n = 3 in space), the "
              "code's phi target, and the sign of the code's Eq 24 slope (as for Eq 22); witness for the printed form",
       printed=printed_eq24)
def check_eq24(printed) -> Finding:
    """Conditions (A) and (B) along phi_k at the printed minimizer (with the printed A_phi, B_phi)
    and at -atan2 of the corrected ones; the code's target; the sign of the code's slope."""
    rng = seeded_rng("eq24-phi-regulator")
    symbols = spatial_symbols(3)
    correction_results = (minimizer_results(corrected_minimizer, _phi_coefficients, 1, symbols, rng)
                          + code_target_results(_phi_coefficients, 1, symbols, rng) + regulator_sign_results(rng))
    return combined_finding(
        "Eq 23-24 along phi_k of the core's eps_FC", minimizer_results(printed, _printed_phi_coefficients, 1, symbols,
                                                                       rng),
        correction="phi_k* = -atan2(A_phi, B_phi) with Eq 23's corrected A_phi, B_phi; Eq 24 is then "
                   "2 (eps - eps*)/(phi_k - phi_k*) with the signed floor",
        correction_results=correction_results, used_in=(f"{BEHAVIOURS}.force_closure",),
        extra="the metric is a sinusoid along phi_k (eq20-unimodal), so (A) and (B) make it the minimum, and the "
              "code's slope has the sign of the true one")


# ----------------------------------------------------------------------------
# Appendix B (Eq 48–51): the quadratic regulator.


def printed_eq48_50(theta_k, theta_star, error, minimum):
    """Eq 48–50: ``a = (eps - eps*)/(theta_k - theta_k*)^2``, ``b = -2 a theta_k*``, ``c = eps* + a theta_k*^2``."""
    a = (error - minimum) / ((theta_k - theta_star) * (theta_k - theta_star))
    return a, -2.0 * a * theta_star, minimum + a * theta_star * theta_star


#: The symbols of Appendix B: the coordinate, its minimizer, the metric there and at the minimizer.
APPENDIX_B_SYMBOLS = {"theta": ((), -3.0, 3.0), "theta_k": ((), -3.0, 3.0), "theta_star": ((), -3.0, 3.0),
                      "error": ((), 0.5, 1.0), "minimum": ((), 0.0, 0.4)}


@claim(id="eq48-50-coefficients", section="App B", equations=("48", "49", "50"),
       statement="a = (eps_S - eps_S*)/(theta_k - theta_k*)^2, b = -2 a theta_k*, c = eps_S* + a theta_k*^2",
       method="algebraic: the three conditions of Appendix B with Eq 48-50 substituted, denominators cleared",
       printed=printed_eq48_50)
def check_eq48_50(printed) -> Finding:
    """The three conditions of Appendix B with Eq 48–50 substituted: rational identities in
    theta_k, theta_k*, eps, eps* (theta_k != theta_k*), proved by clearing the denominators."""
    rng = seeded_rng("eq48-50")
    symbols = Symbols(reals={k: v for k, v in APPENDIX_B_SYMBOLS.items() if k != "theta"})

    def conditions(theta_k, theta_star, error, minimum):
        a, b, c = printed(theta_k, theta_star, error, minimum)
        return np.array([a * theta_k * theta_k + b * theta_k + c - error,
                         a * theta_star * theta_star + b * theta_star + c - minimum,
                         2.0 * a * theta_star + b], dtype=object)

    def zero(theta_k, theta_star, error, minimum):
        return np.zeros(3)

    return combined_finding(
        "f(theta_k) = eps, f(theta_k*) = eps*, f'(theta_k*) = 0 with Eq 48-50",
        [("the three conditions (theta_k != theta_k*)", compare(conditions, zero, symbols, rng, 200))])


def printed_eq51(theta, theta_k, theta_star, error, minimum):
    """Eq 51: ``f(theta) = (eps - eps*)/(theta_k - theta_k*)^2 (theta - theta_k*) + eps*``."""
    return (error - minimum) / ((theta_k - theta_star) * (theta_k - theta_star)) * (theta - theta_star) + minimum


def corrected_eq51(theta, theta_k, theta_star, error, minimum):
    """The quadratic regulator of Appendix B with Eq 48 substituted: ``a (theta - theta*)^2 + eps*``."""
    a = (error - minimum) / ((theta_k - theta_star) * (theta_k - theta_star))
    return a * (theta - theta_star) * (theta - theta_star) + minimum


@claim(id="eq51-quadratic", section="App B", equations=("51",),
       statement="f(theta) = (eps_S - eps_S*)/(theta_k - theta_k*)^2 (theta - theta_k*) + eps_S*",
       method="algebraic: comparison with a theta^2 + b theta + c of Eq 48-50 (rational identities, denominators "
              "cleared) and with the code's quadratic_regulator_value",
       printed=printed_eq51)
def check_eq51(printed) -> Finding:
    rng = seeded_rng("eq51-quadratic")
    symbols = Symbols(reals=APPENDIX_B_SYMBOLS)

    def from_coefficients(theta, theta_k, theta_star, error, minimum):  # a theta^2 + b theta + c, Eq 48-50
        a, b, c = printed_eq48_50(theta_k, theta_star, error, minimum)
        return a * theta * theta + b * theta + c

    from drake_grasp.model.regulators import quadratic_regulator_value

    def code(theta, theta_k, theta_star, error, minimum):
        return quadratic_regulator_value(theta - theta_star, error - minimum, theta_k - theta_star, minimum)

    results = [("a theta^2 + b theta + c of Eq 48-50", compare(printed, from_coefficients, symbols, rng))]
    correction_results = [
        ("a theta^2 + b theta + c of Eq 48-50", compare(corrected_eq51, from_coefficients, symbols, rng)),
        ("the code's quadratic_regulator_value (|theta_k - theta_k*| above its floor)",
         compare(corrected_eq51, code, symbols, rng)),
    ]
    return combined_finding("Eq 51", results,
                            correction="f(theta) = (eps - eps*)/(theta_k - theta_k*)^2 (theta - theta_k*)^2 + eps*",
                            correction_results=correction_results,
                            used_in=(f"{REGULATORS}.quadratic_regulator_value",
                                     f"{REGULATORS}.quadratic_regulator_gradient"))
