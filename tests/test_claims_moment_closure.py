"""Moment-closure claims (§3.1.3, Eq 25–31): right forms pass, printed errors are caught."""

import numpy as np

from drake_grasp.claims.findings import FAILS, HOLDS, HOLDS_WITH_CORRECTION
from drake_grasp.claims import moment_closure_claims as mc
from drake_grasp.claims import moment_closure_gradient_claims as mg
from drake_grasp.claims.registry import get_claim
from scalar_helpers import SYMBOLIC_FLAG_NOISE

pytestmark = SYMBOLIC_FLAG_NOISE


def test_eq25_with_a_wrong_moment_sign_fails():
    def wrong(theta0, phi0, r_theta, r_phi):
        w = mc.printed_eq25(theta0, phi0, r_theta, r_phi)
        w[..., 5] = -w[..., 5]
        return w

    assert get_claim("eq25-facet-model").run(wrong).verdict == FAILS
    assert get_claim("eq25-facet-model").run().verdict == HOLDS


def test_eq29_with_the_sign_of_eq_25_holds():
    assert get_claim("eq29-g-rphi").run(mc.corrected_eq29).verdict == HOLDS
    printed = get_claim("eq29-g-rphi").run()
    assert printed.verdict == HOLDS_WITH_CORRECTION
    assert "drake_grasp.base.wrench.facet_wrench" in printed.used_in


def test_g_r_theta_with_the_r_phi_column_fails():
    assert get_claim("eq25-g-rtheta").run(lambda theta0, phi0: (mc.corrected_eq29(theta0, phi0), None)).verdict == FAILS


def test_eq26_without_the_moment_rows_fails():
    def wrong(theta0, phi0, r_theta, r_phi, t):
        return mc.printed_eq26(theta0, phi0, 0.0 * np.asarray(r_theta), 0.0 * np.asarray(r_phi), t)

    assert get_claim("eq26-mc-metric").run(wrong).verdict == FAILS


def test_the_mc_hessian_with_the_factor_two_over_n_squared_holds():
    def corrected(theta0, phi0, r_theta, r_phi):
        n = np.shape(theta0)[0]
        return (2.0 / n**2) * mc.printed_mc_hessian(theta0, phi0, r_theta, r_phi)

    assert get_claim("mc-hessian-gram").run(corrected).verdict == HOLDS


def test_positive_definiteness_becomes_semidefiniteness():
    finding = get_claim("mc-positive-definite").run()
    assert finding.verdict == HOLDS_WITH_CORRECTION
    null = np.array(finding.counterexample["null_vector"])
    hessian = np.array(finding.counterexample["hessian"])
    np.testing.assert_allclose(hessian @ null, 0.0, atol=1e-9)
    semidefinite = lambda h: float(np.linalg.eigvalsh(np.asarray(h, dtype=float)).min()) >= -1e-9
    assert get_claim("mc-positive-definite").run(semidefinite).verdict == HOLDS


def test_globally_convex_check_catches_a_strict_predicate():
    strict = lambda h: float(np.linalg.eigvalsh(np.asarray(h, dtype=float)).min()) > 1e-6
    assert get_claim("mc-globally-convex").run(strict).verdict == FAILS


def test_theta_convexity_claim_is_checked_both_ways():
    assert get_claim("mc-theta-not-convex").run().verdict == HOLDS
    assert get_claim("mc-theta-not-convex").run(lambda: False).verdict == FAILS


def test_eq27_r_bar_holds_and_a_sign_error_fails():
    assert get_claim("eq27-r-theta-star").run().verdict == HOLDS

    def wrong(theta0, phi0, r_theta, r_phi, t, k):
        return -mg.printed_eq27_r(theta0, phi0, r_theta, r_phi, t, k)

    assert get_claim("eq27-r-theta-star").run(wrong).verdict == FAILS


def test_eq30_r_phi_with_the_corrected_sign_holds():
    assert get_claim("eq30-r-phi-star").run(mg.corrected_eq30_r).verdict == HOLDS
    assert get_claim("eq30-r-phi-star").run().verdict == HOLDS_WITH_CORRECTION


def test_eq27_theta_from_the_face_perpendicular_holds():
    assert get_claim("eq27-theta-star").run().verdict == HOLDS_WITH_CORRECTION
    # The check scans the metric: a far-off angle cannot pass.
    assert get_claim("eq27-theta-star").run(lambda r_star, r0: np.arctan(r_star / r0) + 1.0).verdict in (
        FAILS, HOLDS_WITH_CORRECTION)


def test_eq30_phi_is_exact_only_on_the_meridian():
    finding = get_claim("eq30-phi-star").run()
    assert finding.verdict == HOLDS_WITH_CORRECTION
    assert finding.details["on_meridian_error_max"] < 1e-9
    assert finding.details["perpendicular_relative_error_max"] > 1e-3


def test_eq28_with_the_wrong_sign_fails():
    assert get_claim("eq28-regulator").run(lambda excess, delta: -2.0 * excess / delta).verdict == FAILS


def test_eq31_diverges_on_a_cap_and_a_bounded_slope_would_pass():
    finding = get_claim("eq31-regulator").run()
    assert finding.verdict == HOLDS_WITH_CORRECTION
    assert finding.counterexample["printed_phi_slope"] == "unbounded"  # inf, or ~1e15 where delta rounds to 1e-16
    assert finding.details["code_descends_near_target"]
    assert get_claim("eq31-regulator").run(lambda excess, delta: 0.0 * excess).verdict == HOLDS
