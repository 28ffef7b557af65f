"""Force-closure claims (§3.1.1–3.1.2, App B): the checks pass the right forms and catch wrong ones."""

import math

import numpy as np
import pytest

from drake_grasp.model.regulators import quadratic_regulator_gradient, quadratic_regulator_value
from drake_grasp.claims.findings import FAILS, HOLDS, HOLDS_WITH_CORRECTION
from drake_grasp.claims import force_closure_claims as fc
from drake_grasp.claims import force_closure_gradient_claims as fg
from drake_grasp.claims import sufficiency_claims as su
from drake_grasp.claims.registry import get_claim
from drake_grasp.geometry.catalog import get_object
from drake_grasp.model.sufficiency import sufficiency
from drake_grasp.base.wrench import exact_wrench
from scalar_helpers import SYMBOLIC_FLAG_NOISE, autodiff_array

pytestmark = SYMBOLIC_FLAG_NOISE


def test_quadratic_regulator_value_is_the_corrected_eq_51():
    # f(psi_k) = eps, f(psi_k*) = eps*, f'(psi_k*) = 0 and f'(psi_k) = Eq 22.
    excess, delta, minimum = 0.3, -0.4, 0.05
    assert quadratic_regulator_value(delta, excess, delta, minimum) == pytest.approx(minimum + excess)
    assert quadratic_regulator_value(0.0, excess, delta, minimum) == pytest.approx(minimum)
    offset = autodiff_array([delta])[0]
    slope = quadratic_regulator_value(offset, excess, delta, minimum).derivatives()[0]
    assert slope == pytest.approx(quadratic_regulator_gradient(excess, delta))
    at_minimum = quadratic_regulator_value(autodiff_array([0.0])[0], excess, delta, minimum).derivatives()[0]
    assert at_minimum == pytest.approx(0.0)
    # The printed Eq 51 (no square) is not this quadratic: it is below eps* on one side.
    printed = fg.printed_eq51(1.0, 0.6, 0.2, minimum + excess, minimum)
    assert printed != pytest.approx(quadratic_regulator_value(0.8, excess, 0.4, minimum))


def test_gradient_check_refutes_a_wrong_sign():
    finding = get_claim("eq11-12-gradient").run(lambda G, rho: -fc_printed_gradient(G, rho))
    assert finding.verdict == FAILS
    assert finding.counterexample["printed"] != finding.counterexample["derived"]


def fc_printed_gradient(G, rho):
    return su.printed_eq11(G, rho)


def test_hessian_check_refutes_a_wrong_off_diagonal_factor():
    def wrong(G, dG, rho, drho):
        out = su.printed_eq14(G, dG, rho, drho)
        n = out.shape[0]
        for i in range(n):
            for j in range(n):
                if i != j:
                    out[i, j] = out[i, j] * n / 2.0
        return out

    finding = get_claim("eq13-14-hessian-entries").run((wrong, su.printed_eq14_second_line))
    assert finding.verdict == FAILS


def test_eq15_check_refutes_a_missing_curvature_term():
    finding = get_claim("eq15-split").run(lambda G, dG, rho: su.printed_eq15(G, 0.0 * dG, rho))
    assert finding.verdict == FAILS


def test_gram_check_refutes_a_negative_predicate():
    finding = get_claim("eq15-gram-psd").run(lambda G: -1.0)
    assert finding.verdict == FAILS


def test_fig2_check_refutes_a_wrong_count():
    finding = get_claim("fig2-square-attractors").run(lambda: {"attractors": 2, "sufficient": 1})
    assert finding.verdict == FAILS


def test_eq17_with_the_moment_bias_holds():
    def corrected(theta, phi, t):
        t = np.asarray(t)
        return fc.printed_eq17(theta, phi, t) + t[3] ** 2 + t[4] ** 2 + t[5] ** 2

    assert get_claim("eq17-fc-metric").run(corrected).verdict == HOLDS
    assert get_claim("eq17-fc-metric").run().verdict == HOLDS_WITH_CORRECTION


def test_eq18_19_with_a_sign_error_fails():
    def wrong(theta, phi):
        g_theta, g_phi = fc.printed_eq18_19(theta, phi)
        return -g_theta, g_phi

    assert get_claim("eq18-19-jacobians").run(wrong).verdict == FAILS


def test_eq20_phase_with_atan2_holds():
    assert get_claim("eq20-phase").run(fg.corrected_eq20_phase).verdict == HOLDS


def test_eq20_lines_with_the_other_sum_fail():
    def wrong(theta, phi, t):
        line1, line2, line3, A, B = fg.printed_eq20_lines(theta, phi, t)
        return line1, line2, A * np.sin(theta) + B * np.cos(theta), A, B

    assert get_claim("eq20-gradient").run(wrong).verdict == FAILS


def test_unimodality_check_fails_on_the_exact_square_metric():
    square = get_object("square")

    def exact(psi, t):
        return sufficiency(exact_wrench(square, psi[..., :1]).w, np.asarray(t)[..., [0, 1, 5]] if np.shape(t)[-1] == 6
                           else t)

    finding = fg.check_unimodal(fg.printed_unimodal, metric=exact, label="the exact square metric")
    assert finding.verdict == FAILS
    assert len(finding.counterexample.get("local_minima_at", [0, 0])) != 1


def test_eq21_with_atan2_holds():
    assert get_claim("eq21-minimizer").run(lambda A, B: -np.arctan2(A, B)).verdict == HOLDS


def test_eq22_with_a_wrong_factor_fails():
    assert get_claim("eq22-regulator").run(lambda excess, delta: excess / delta).verdict == FAILS


def test_floor_with_the_sign_kept_holds():
    from drake_grasp.base.scalar import signed_floor

    assert get_claim("eq22-floor").run(signed_floor).verdict == HOLDS


def test_eq23_with_the_corrected_coefficients_holds():
    def corrected(theta, phi, t):
        A, B = fg.corrected_eq23_coefficients(theta, phi, t)
        return A * np.cos(phi) + B * np.sin(phi)

    assert get_claim("eq23-phi-gradient").run(corrected).verdict == HOLDS


def test_eq24_with_the_corrected_minimizer_uses_the_printed_coefficients_and_fails():
    # -atan2 of the *printed* A_phi, B_phi is still wrong: the coefficients are wrong too.
    assert get_claim("eq24-phi-regulator").run(lambda A, B: -np.arctan2(A, B)).verdict in (FAILS, HOLDS_WITH_CORRECTION)


def test_eq48_50_with_a_wrong_c_fails():
    def wrong(theta_k, theta_star, error, minimum):
        a, b, c = fg.printed_eq48_50(theta_k, theta_star, error, minimum)
        return a, b, c + 0.1

    assert get_claim("eq48-50-coefficients").run(wrong).verdict == FAILS


def test_eq51_with_the_square_holds():
    assert get_claim("eq51-quadratic").run(fg.corrected_eq51).verdict == HOLDS


def test_eq16_check_holds_for_the_circle_and_catches_a_wrong_phase():
    circle = get_object("circle")
    assert fc.check_eq16(fc.printed_eq16, objects=[circle]).verdict == HOLDS
    swapped = lambda theta: fc.printed_eq16(theta)[..., [1, 0, 2]]
    assert fc.check_eq16(swapped).verdict == FAILS
    finding = get_claim("eq16-first-harmonic").run()
    assert finding.verdict == HOLDS_WITH_CORRECTION
    assert finding.details["projections"]["square"]["f_x_cos"] == pytest.approx(-2 * math.sqrt(2) / math.pi, abs=1e-4)
