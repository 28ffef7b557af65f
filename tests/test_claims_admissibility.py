"""Appendix A claims, Fig 3 and §3.2: SOS-certified regions, the A.2 Hessian, admissibility."""

import math

import numpy as np
import pytest

from drake_grasp.claims.findings import FAILS, HOLDS, HOLDS_ON_REGION, HOLDS_WITH_CORRECTION
from drake_grasp.claims import force_closure_hessian_claims as fh
from drake_grasp.claims import manipulability_claims as ma
from drake_grasp.claims.registry import get_claim
from scalar_helpers import SYMBOLIC_FLAG_NOISE

pytestmark = SYMBOLIC_FLAG_NOISE


def test_sylvester_with_non_strict_minors_fails():
    assert get_claim("thmA1-sylvester").run().verdict == HOLDS
    weak = lambda H: all(np.linalg.det(np.asarray(H)[:k, :k]) >= 0 for k in range(1, len(H) + 1))
    wrong = lambda H: weak(H) or float(np.asarray(H)[0, 0]) > 0  # also "definite" when only D1 > 0
    assert get_claim("thmA1-sylvester").run(wrong).verdict == FAILS


def test_closure_rule_that_allows_negative_coefficients_fails():
    assert get_claim("A1-closure").run(lambda c1, c2, a, b: bool(a and b)).verdict == FAILS


def test_fc_laplacian_is_neither_harmonic_nor_subharmonic():
    finding = get_claim("A1-fc-laplacian").run()
    assert finding.verdict == FAILS
    assert finding.details["laplacian_identity_proved"]
    # A predicate that accepts any value cannot fail: the check uses the printed predicate.
    assert get_claim("A1-fc-laplacian").run(lambda value: True).verdict == HOLDS


def test_a2_diagonal_holds_only_for_two_contacts():
    finding = get_claim("A2-diagonal").run()
    assert finding.verdict == HOLDS_WITH_CORRECTION
    assert finding.details["printed_holds_for"] == ["n=2"]
    assert get_claim("A2-diagonal").run(fh.corrected_A2_diagonal).verdict == HOLDS


def test_a2_off_diagonal_with_the_wrong_factor_fails():
    assert get_claim("A2-off-diagonal").run(lambda theta: 2.0 * fh.printed_A2_off_diagonal(theta)).verdict == FAILS


def test_eq45_needs_the_factor_one_half():
    assert get_claim("eq45-hessian").run().verdict == HOLDS_WITH_CORRECTION
    assert get_claim("eq45-hessian").run(lambda d: 0.5 * fh.printed_eq45(d)).verdict == HOLDS


def test_eq46_is_certified_on_the_open_interval_and_a_wrong_sign_fails():
    finding = get_claim("eq46-condition").run()
    assert finding.verdict == HOLDS_ON_REGION
    assert finding.details["minus_cos_at_endpoints"] == [0.0, 0.0]
    assert get_claim("eq46-condition").run(lambda d: np.cos(d) > 0.0).verdict == FAILS


def test_condition_47_never_holds_and_the_determinant_is_zero():
    assert get_claim("eq47-determinant").run().verdict == FAILS
    assert get_claim("A2-determinant-zero").run().verdict == HOLDS
    assert get_claim("A2-determinant-zero").run(lambda det: det > 1.0).verdict == FAILS


def test_psd_interval_and_eigenvalues():
    assert get_claim("A2-psd-interval").run().verdict == HOLDS
    strict = lambda H: float(np.linalg.eigvalsh(np.asarray(H, dtype=float)).min()) > 1e-6
    assert get_claim("A2-psd-interval").run(strict).verdict == FAILS
    assert get_claim("A2-single-positive-eigenvalue").run().verdict == HOLDS
    two = lambda eigenvalues: bool(np.all(np.asarray(eigenvalues) > 0))
    assert get_claim("A2-single-positive-eigenvalue").run(two).verdict == FAILS


def test_fig3_interval_is_certified_and_exact():
    finding = get_claim("fig3-convex-interval").run()
    assert finding.verdict == HOLDS
    assert finding.details["interval_is_exact"]
    assert get_claim("fig3-convex-interval").run(lambda value: value > 1e-3).verdict == FAILS


def test_sos_refuses_the_three_contact_box_where_sampling_finds_a_negative_eigenvalue():
    from pydrake.symbolic import Variable

    from drake_grasp.claims.compare import quiet
    from drake_grasp.claims.sos import certify_nonnegative
    from drake_grasp.claims.symbolic import expression_array

    half_width = 0.6
    assert fh._three_contact_min_eigenvalue(half_width) < -1e-3
    hessian, symbols = fh._relative_hessian(3)
    y = [Variable(f"y{i}") for i in range(3)]
    with quiet():
        form = expression_array(y) @ hessian @ expression_array(y)
    box = {0: (2 * math.pi / 3 - half_width, 2 * math.pi / 3 + half_width),
           1: (4 * math.pi / 3 - half_width, 4 * math.pi / 3 + half_width)}
    assert not certify_nonnegative(form, symbols.ring, box, quadratic_in=y).certified


def test_rimon_koditschek_properties():
    assert get_claim("rk-analytic").run().verdict == HOLDS
    assert get_claim("rk-polar").run().verdict == FAILS
    assert get_claim("rk-morse").run().verdict == FAILS
    # Two isolated non-degenerate critical points are not polar but are Morse:
    points = [(np.eye(2), 0.0), (-np.eye(2), 1.0)]
    assert fh.printed_rk_property(points) == {"polar": False, "morse": True}


def test_manipulability_sum_and_fields():
    assert get_claim("sec32-msys-sum").run().verdict == HOLDS
    assert get_claim("sec32-msys-sum").run(lambda m: 2 * sum(m)).verdict == FAILS
    assert get_claim("sec32-sum-convex").run().verdict == HOLDS
    assert get_claim("sec32-sum-convex").run(lambda hessians: False).verdict == FAILS
    finding = get_claim("sec32-convex-fields").run()
    assert finding.verdict == FAILS
    assert finding.details["finger"]["interior_cells"] > 100
    # The same cells, read for concavity, give the fractions the finding reports.
    model = ma._models()["finger"]
    concave = lambda H: float(np.linalg.eigvalsh(np.asarray(H, dtype=float)).max()) <= 0.0
    summary = ma.field_convexity(model, concave)
    assert summary["convex_fraction"] == pytest.approx(finding.details["finger"]["concave_fraction"], abs=1e-3)
