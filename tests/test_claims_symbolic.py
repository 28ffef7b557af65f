"""The symbolic tools of the claims analysis: trigonometric identities and SOS certificates."""

import math
from fractions import Fraction

import numpy as np
import pytest
from pydrake.symbolic import Variable, atan2, cos, sin, sqrt

from drake_grasp.claims.compare import compare
from drake_grasp.claims.models import gradient_of, hessian_of
from drake_grasp.claims.certificates import verify
from drake_grasp.claims.sos import certify_nonnegative, identity_certificate, order_of_magnitude
from drake_grasp.claims.symbolic import NotPolynomial, Symbols, TrigonometricRing, prove_identity
from scalar_helpers import SYMBOLIC_FLAG_NOISE


def test_identities_that_need_the_circle_relation_are_proved():
    x, y = Variable("x"), Variable("y")
    ring = TrigonometricRing([x, y])
    assert prove_identity([sin(x) ** 2 + cos(x) ** 2], [1.0], ring).holds
    assert prove_identity([sin(x - y)], [sin(x) * cos(y) - cos(x) * sin(y)], ring).holds
    assert prove_identity([cos(2 * x)], [1 - 2 * sin(x) ** 2], ring).holds


def test_a_false_identity_is_refuted_with_its_residual():
    x = Variable("x")
    ring = TrigonometricRing([x])
    proof = prove_identity([cos(x) ** 2], [1 - sin(x) ** 2 + 1e-3 * cos(x)], ring)
    assert not proof.holds
    assert proof.residual == pytest.approx(1e-3)
    assert proof.terms == 1


def test_other_variables_are_indeterminates():
    x, t = Variable("x"), Variable("t")
    ring = TrigonometricRing([x])
    assert prove_identity([(t + cos(x)) ** 2], [t * t + 2 * t * cos(x) + 1 - sin(x) ** 2], ring).holds
    assert not prove_identity([t * cos(x)], [cos(x)], ring).holds


@pytest.mark.parametrize("make", [lambda x: atan2(sin(x), 2.0), lambda x: sqrt(2 + cos(x)), lambda x: 1 / (2 + cos(x))])
def test_non_polynomials_are_refused_before_drake_sees_them(make):
    x = Variable("x")
    ring = TrigonometricRing([x])
    with pytest.raises(NotPolynomial):
        ring.reduce(make(x))


@SYMBOLIC_FLAG_NOISE
def test_compare_falls_back_to_sampling_and_reports_the_worst_point():
    rng = np.random.default_rng(0)
    symbols = Symbols(angles={"a": (2,)})
    same = compare(lambda a: np.sin(np.arcsin(np.sin(a))), lambda a: np.sin(a), symbols, rng)
    assert same.identical and same.method == "sampled"
    phase = compare(lambda a: np.sin(np.arctan2(np.sin(a), np.cos(a))), lambda a: np.sin(a), symbols, rng)
    assert phase.identical and phase.method == "algebraic"  # a phase is a (sin, cos) pair: proved
    different = compare(lambda a: np.sin(a), lambda a: np.cos(a), symbols, rng)
    assert not different.identical and different.method == "symbolic"
    assert different.worst["printed"] != different.worst["derived"]


@SYMBOLIC_FLAG_NOISE
def test_gradient_and_hessian_agree_between_symbolic_and_float_paths():
    symbols = Symbols(angles={"x": (2,)})
    f = lambda x, reference=None: np.sin(x[0]) * np.cos(x[1]) ** 2
    point = np.array([0.3, -1.1])
    g_float = gradient_of(lambda x: f(x), point)
    g_sym = gradient_of(lambda x: f(x), symbols.symbolic()["x"])
    env = symbols.environment({"x": point})
    np.testing.assert_allclose(g_float, [float(e.Evaluate(env)) for e in g_sym], atol=1e-14)
    h = hessian_of(f, point)
    expected = [[-math.sin(0.3) * math.cos(-1.1) ** 2, -math.cos(0.3) * math.sin(-2.2)],
                [-math.cos(0.3) * math.sin(-2.2), -2 * math.sin(0.3) * math.cos(-2.2)]]
    np.testing.assert_allclose(h, expected, atol=1e-14)


def test_sos_certifies_an_arc_exactly_and_refuses_a_wider_one():
    d = Variable("d")
    ring = TrigonometricRing([d])
    certificate = certify_nonnegative(0.25 - cos(d), ring, {0: (math.pi / 2, 3 * math.pi / 2)})
    assert certificate.certified and verify(certificate.to_dict("p"))["certified"]
    assert certificate.data["constraints"][0]["constraint"] == [[0, 1, "-1"]]  # g = -cos d, exactly the arc
    assert all(isinstance(x, str) for row in certificate.data["free"]["gram"] for x in row)
    assert not certify_nonnegative(0.25 - cos(d), ring, {0: (math.pi / 3, 4 * math.pi / 3)}).certified


def test_a_polynomial_that_touches_zero_has_the_identity_as_its_certificate():
    d, y1, y2 = Variable("d"), Variable("y1"), Variable("y2")
    ring = TrigonometricRing([d])
    form = -(cos(d) / 2) * (y1 - y2) ** 2
    # No strictly feasible Gram matrix: the rounded solver's solution is no exact certificate ...
    assert not certify_nonnegative(form, ring, {0: (math.pi / 2, 3 * math.pi / 2)}, quadratic_in=[y1, y2]).certified
    # ... the explicit square is: p = (1/2) g (y1 - y2)^2 with g = -cos d.
    half = Fraction(1, 2)
    square = [[half, -half], [-half, half]]
    exact = identity_certificate(form, ring, [(-cos(d), square, [y1, y2])], quadratic_in=[y1, y2])
    assert exact.certified and verify(exact.to_dict("p"))["certified"]
    wrong = [[half, half], [half, half]]  # (1/2)(y1 + y2)^2: PSD, but not the identity
    assert not identity_certificate(form, ring, [(-cos(d), wrong, [y1, y2])], quadratic_in=[y1, y2]).certified
    assert not identity_certificate(form - 9e-7, ring, [(-cos(d), square, [y1, y2])],
                                    quadratic_in=[y1, y2]).certified


def test_sos_certifies_a_positive_trigonometric_polynomial_on_the_whole_circle():
    d = Variable("d")
    ring = TrigonometricRing([d])
    assert certify_nonnegative(1.0 + 0.5 * cos(2 * d) + 0.3 * sin(d), ring, {}).certified
    assert not certify_nonnegative(0.2 + cos(d), ring, {}).certified


def test_order_of_magnitude_rounds_up_to_a_power_of_ten():
    assert order_of_magnitude(3e-9) == pytest.approx(1e-8)
    assert order_of_magnitude(1e-9) == pytest.approx(1e-9)
    assert order_of_magnitude(0.0) == pytest.approx(1e-12)


def test_identities_are_decided_exactly_with_no_tolerance():
    x = Variable("x")
    ring = TrigonometricRing([x])
    near = prove_identity([sin(x) ** 2 + cos(x) ** 2], [1 + 1e-10], ring)
    assert not near.holds and near.terms == 1
    assert not near.decided  # 1 + 1e-10 is no simple rational: its failure is not called a refutation
    # 0.333...3 stands for 1/3: three thirds are one, exactly.
    assert prove_identity([cos(x) / 3 + cos(x) / 3 + cos(x) / 3], [cos(x)], ring).holds
    tiny = prove_identity([sin(x) ** 2 + cos(x) ** 2], [1 + 2.0**-10], ring)
    assert not tiny.holds and tiny.decided  # 1025/1024 is a rational of a small denominator


def test_constants_are_read_as_the_rationals_their_doubles_round():
    from fractions import Fraction

    from drake_grasp.claims.exact import decode, from_text, to_text

    assert decode(1 / 3) == (Fraction(1, 3), True)
    assert decode(2 / 9) == (Fraction(2, 9), True)
    assert decode(1 + 1e-10)[1] is False and decode(1 + 1e-10)[0] == Fraction(1 + 1e-10)
    assert from_text(to_text(-2 / 9)) == Fraction(-2, 9) and to_text(3.0) == "3"
    with pytest.raises(ValueError, match="string"):
        from_text(0.5)
