"""The algebraic identities of the claims analysis: denominators cleared, roots, phases and exponentials."""

import math

import numpy as np
import pytest
from pydrake.symbolic import Variable, atan, atan2, cos, exp, sin, sqrt, tan, tanh

from drake_grasp.claims.algebraic import NotAlgebraic, prove_algebraic_identity
from drake_grasp.claims.compare import compare
from drake_grasp.claims.symbolic import Symbols, TrigonometricRing
from scalar_helpers import SYMBOLIC_FLAG_NOISE

x, y, a, b, theta = (Variable(name) for name in ("x", "y", "a", "b", "theta"))
RING = TrigonometricRing([theta])


def test_a_rational_identity_is_proved_and_a_wrong_one_refuted_for_good():
    assert prove_algebraic_identity([(x * x - y * y) / (x - y)], [x + y], RING).holds
    wrong = prove_algebraic_identity([(x * x - y * y) / (x - y)], [x + y + 0.1], RING)
    assert not wrong.holds and wrong.decided and wrong.residual == pytest.approx(0.1)


def test_the_phase_of_atan2_and_its_amplitude_make_a_sinusoid():
    amplitude = sqrt(a * a + b * b)
    proof = prove_algebraic_identity([amplitude * sin(theta + atan2(a, b))], [a * cos(theta) + b * sin(theta)], RING)
    assert proof.holds and proof.roots > 0
    # With the other quadrant the identity is not there (and, with a root, only a witness can tell).
    other = prove_algebraic_identity([amplitude * sin(theta + atan2(-a, -b))], [a * cos(theta) + b * sin(theta)], RING)
    assert not other.holds and not other.decided


def test_half_a_phase_has_a_non_negative_cosine():
    delta = atan2(a, b)
    radius = sqrt(a * a + b * b)
    assert prove_algebraic_identity([2 * radius * sin(0.5 * delta) ** 2], [radius - b], RING).holds
    assert prove_algebraic_identity([cos(0.5 * delta) ** 2], [(1 + b / radius) / 2], RING).holds


def test_exponentials_are_symbols_and_the_logistic_is_luces_rule():
    g0, g1 = Variable("g0"), Variable("g1")
    luce = exp(g0) / (exp(g0) + exp(g1))
    assert prove_algebraic_identity([0.5 * (1 + tanh(0.5 * (g0 - g1)))], [luce], RING).holds
    assert prove_algebraic_identity([luce.Differentiate(g0)], [luce * (1 - luce)], RING).holds
    wrong = prove_algebraic_identity([luce.Differentiate(g0)], [-luce * (1 - luce)], RING)
    assert not wrong.holds and not wrong.decided


def test_exponents_are_reduced_on_the_circle_before_they_become_symbols():
    assert prove_algebraic_identity([exp(x * cos(theta) ** 2) * exp(x * sin(theta) ** 2)], [exp(x)], RING).holds


def test_atan_of_a_quotient_needs_the_sign_of_the_denominator():
    with pytest.raises(NotAlgebraic):
        prove_algebraic_identity([sin(atan(x / y))], [x / sqrt(x * x + y * y)], RING)
    assert prove_algebraic_identity([tan(atan(x / y))], [x / y], RING, positive=[y]).holds
    assert prove_algebraic_identity([sin(atan(x / y))], [x / sqrt(x * x + y * y)], RING, positive=[y]).holds


def test_an_angle_outside_sin_and_cos_is_refused():
    with pytest.raises(NotAlgebraic):
        prove_algebraic_identity([atan2(a, b)], [atan2(a, b)], RING)
    with pytest.raises(NotAlgebraic):
        prove_algebraic_identity([theta * cos(theta)], [0.0], RING)


@SYMBOLIC_FLAG_NOISE
def test_compare_proves_algebraically_and_finds_a_witness_for_a_wrong_quadrant():
    rng = np.random.default_rng(1)
    symbols = Symbols(angles={"t": ()}, reals={"a": ((), -1.0, 1.0), "b": ((), -1.0, 1.0)})
    sinusoid = lambda t, a, b: a * np.cos(t) + b * np.sin(t)
    proved = compare(lambda t, a, b: np.sqrt(a * a + b * b) * np.sin(t + np.arctan2(a, b)), sinusoid, symbols, rng)
    assert proved.identical and proved.method == "algebraic" and proved.evidence_class == "proof"
    printed = compare(lambda t, a, b: np.sqrt(a * a + b * b) * np.sin(t + np.arctan(a / b)), sinusoid, symbols, rng)
    assert not printed.identical and printed.method == "sampled" and printed.evidence_class == "counterexample"
    assert printed.worst["point"]["b"] < 0
    floats_only = compare(lambda t, a, b: math.hypot(a, b) * math.sin(t + math.atan2(a, b)), sinusoid, symbols, rng)
    assert floats_only.identical and floats_only.evidence_class == "numerical" and floats_only.unproved_because
