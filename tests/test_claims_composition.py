"""Luce composition claims (§3.1.4, App D): right forms pass, printed sign errors are caught."""

import math

import numpy as np
import pytest

from drake_grasp.claims.findings import FAILS, HOLDS, HOLDS_WITH_CORRECTION
from drake_grasp.claims import composition_claims as co
from drake_grasp.claims.registry import get_claim


def test_eq32_35_hold_and_a_swapped_activation_fails():
    assert get_claim("eq32-35-luce").run().verdict == HOLDS

    def swapped(gamma_fc, gamma_mc):
        general, a_fc, a_mc = co.printed_eq32_35(gamma_fc, gamma_mc)
        return general, a_mc, a_fc

    assert get_claim("eq32-35-luce").run(swapped).verdict == FAILS


def test_boundary_with_the_wrong_intercept_fails():
    assert get_claim("appD-boundary").run().verdict == HOLDS
    wrong = lambda k0, k1, b0, b1, e1: (k1 / k0) * e1 + (b0 - b1) / k0
    assert get_claim("appD-boundary").run(wrong).verdict == FAILS


def test_intercepts_with_the_wrong_sign_fail():
    wrong = lambda k0, k1, b0, b1, r: (-r * k1 / (b0 - b1), r * k0 / (b1 - b0), -k1 / k0)
    assert get_claim("eq56-57-intercepts").run(wrong).verdict == FAILS


def test_sigma_is_the_gradient_magnitude_not_its_square_root():
    finding = get_claim("eq58-sigma").run()
    assert finding.verdict == HOLDS_WITH_CORRECTION
    assert finding.counterexample["grad_A0_norm"] == pytest.approx(finding.counterexample["sigma"])
    corrected = lambda gradient: (float(np.linalg.norm(gradient)), float(np.linalg.norm(gradient)))
    assert get_claim("eq58-sigma").run(corrected).verdict == HOLDS


def test_eq60_63_with_the_wrong_sign_of_the_second_derivative_fail():
    def wrong(k0, k1, b0, b1, e0, e1):
        out = list(co.printed_eq59_63(k0, k1, b0, b1, e0, e1))
        out[4] = -out[4]
        return tuple(out)

    assert get_claim("eq59-63-derivatives").run(wrong).verdict == FAILS


def test_gradient_norm_and_eq64_without_the_minus_sign_hold():
    assert get_claim("appD-gradient-norm").run(lambda a0, a1, k0, k1: a0 * a1 * math.hypot(k0, k1)).verdict == HOLDS
    assert get_claim("eq64-sigma-boundary").run(lambda k0, k1: math.hypot(k0, k1) / 4.0).verdict == HOLDS
    assert get_claim("eq64-sigma-boundary").run(lambda k0, k1: math.hypot(k0, k1) / 2.0).verdict == FAILS


def test_coefficients_with_the_positive_root_fail():
    def positive_root(r, theta, sigma):
        k0, k1, b0, b1 = co.printed_coefficients(r, theta, sigma)
        return -k0, -k1, -b0, -b1

    assert get_claim("appD-coefficients").run(positive_root).verdict == FAILS


def test_the_published_surface_is_not_a_line_at_another_distance():
    assert get_claim("published-boundary").run().verdict == HOLDS
    assert get_claim("published-boundary").run(lambda: {"boundary_eps_fc": 0.02,
                                                         "independent_of_eps_mc": True}).verdict == FAILS
