"""Behaviours: force closure (Eq 17-24), moment closure (Eq 25-28), Luce (Eq 32-36, App D)."""

import math

import numpy as np
import pytest

from drake_grasp.model.composition import (
    GradientWeightedLuceComposition,
    LuceComposition,
    LuceParameters,
    composite_gradient,
    control_step,
    luce_rule,
    make_composition,
)
from drake_grasp.model.behaviours import (
    force_closure,
    force_closure_coefficients,
    moment_closure,
    wrench_closure_step,
)
from drake_grasp.model.regulators import quadratic_regulator_gradient
from drake_grasp.geometry.catalog import get_object
from drake_grasp.base.scalar import signed_floor
from drake_grasp.model.sufficiency import sufficiency
from drake_grasp.base.wrench import exact_wrench, facet_model_wrench, first_harmonic_wrench
from scalar_helpers import (
    SYMBOLIC_FLAG_NOISE,
    autodiff_array,
    derivatives,
    interior_angles,
    symbolic_array,
    values,
)


def _scan(metric, psi, k, a=0, samples=20001, half_width=math.pi):
    """The metric along coordinate (k, a) on a dense grid around psi."""
    grid = psi[k, a] + np.linspace(-half_width, half_width, samples)
    batch = np.repeat(psi[None], samples, axis=0)
    batch[:, k, a] = grid
    return grid, metric(batch)


@pytest.mark.parametrize("n", [2, 3, 4])
def test_force_closure_target_is_the_minimum_along_each_coordinate(n, rng):
    t = np.array([0.2, -0.1, 0.0])
    for _ in range(5):
        psi = rng.uniform(0, 2 * np.pi, (n, 1))
        out = force_closure(psi, t)
        metric = lambda batch: sufficiency(first_harmonic_wrench(batch).w, t)
        assert out.error == pytest.approx(metric(psi[None])[0])
        for k in range(n):
            grid, eps = _scan(metric, psi, k)
            best = grid[np.argmin(eps)]
            assert np.angle(np.exp(1j * (out.target[k, 0] - best))) == pytest.approx(0, abs=1e-3)
            # The closed form is the true minimum: at or below the grid's best, close to it.
            assert eps.min() - 1e-7 <= out.minimum[k, 0] <= eps.min() + 1e-13
            assert out.excess[k, 0] >= 0


def test_force_closure_gradient_is_eq_22_of_the_quadratic_regulator(rng):
    t = np.zeros(3)
    psi = rng.uniform(0, 2 * np.pi, (3, 1))
    out = force_closure(psi, t)
    expected = 2 * out.excess / out.delta  # Eq 22 (no floor needed here)
    np.testing.assert_allclose(out.gradient, expected)
    # The regulator slope has the sign of the true gradient (descends the same way).
    model = first_harmonic_wrench(psi)
    from drake_grasp.model.sufficiency import residual, sufficiency_gradient

    true = sufficiency_gradient(model.G, residual(model.w, t))
    assert np.all(np.sign(true) == np.sign(out.gradient))


def test_eq_20_coefficients_match_the_printed_closed_form(rng):
    n = 4
    t = np.array([0.1, -0.3, 0.0])
    theta = rng.uniform(0, 2 * np.pi, n)
    A, B = force_closure_coefficients(theta[:, None], t)
    for k in range(n):
        others = [i for i in range(n) if i != k]
        printed_A = (2 / n) * (t[1] + np.sum(np.sin(theta[others])) / n)
        printed_B = -(2 / n) * (t[0] + np.sum(np.cos(theta[others])) / n)
        assert A[k] == pytest.approx(printed_A)
        assert B[k] == pytest.approx(printed_B)


def test_eq_21_needs_atan2_the_printed_arctan_finds_the_maximum_when_b_is_negative():
    # Two contacts, the other at theta = 0 gives B > 0 ... place it at pi so B < 0.
    n = 2
    t = np.zeros(3)
    psi = np.array([[0.7], [0.2]])
    A, B = force_closure_coefficients(psi, t)
    out = force_closure(psi, t)
    metric = lambda th: sufficiency(first_harmonic_wrench(np.array([[th], [psi[1, 0]]])).w, t)
    printed = -math.atan(A[0] / B[0])
    assert B[0] < 0
    assert metric(out.target[0, 0]) < metric(printed) - 0.1  # the printed one is the maximum
    assert metric(out.target[0, 0]) == pytest.approx(0.0, abs=1e-15)


def test_signed_floor_keeps_the_sign_of_the_denominator():
    np.testing.assert_allclose(signed_floor(np.array([-1e-9, 1e-9, -0.5, 0.0]), 1e-6),
                               [-1e-6, 1e-6, -0.5, 1e-6])
    # The printed max(eps, d) would flip the descent for negative differences:
    g = quadratic_regulator_gradient(np.array([0.3]), np.array([-0.2]), 1e-6)
    assert g[0] < 0
    assert 2 * 0.3 / max(1e-6, -0.2) > 0


@pytest.mark.parametrize("name", ["square", "irregular_pentagon", "regular_hexagon", "trapezoid"])
def test_moment_closure_target_minimizes_the_facet_metric_along_the_face(name, rng):
    obj = get_object(name)
    t = np.zeros(3)
    for _ in range(3):
        theta = interior_angles(obj, rng, 3, margin=0.1)
        psi = theta[:, None]
        out = moment_closure(obj, psi, t)
        assert out.error == pytest.approx(sufficiency(exact_wrench(obj, psi).w, t))
        reference = theta  # faces fixed at the current ones
        metric = lambda batch: sufficiency(
            facet_model_wrench(obj, batch, reference=np.broadcast_to(reference, batch.shape[:-1])).w, t)
        for k in range(3):
            grid, eps = _scan(metric, psi, k, half_width=1.2, samples=24001)
            valid = np.abs(np.angle(np.exp(1j * (grid - obj.face_normal_angles[obj.face_index(theta[k])])))) < 1.5
            best = grid[valid][np.argmin(eps[valid])]
            assert np.angle(np.exp(1j * (out.target[k, 0] - best))) == pytest.approx(0, abs=2e-4)
            assert eps[valid].min() - 1e-7 <= out.minimum[k, 0] <= eps[valid].min() + 1e-13


def test_moment_closure_r_star_matches_the_printed_eq_27_closed_form(rng):
    obj = get_object("irregular_hexagon")
    n = 3
    t = np.array([0.0, 0.0, 0.05])
    theta = interior_angles(obj, rng, n, margin=0.1)
    out = moment_closure(obj, theta[:, None], t)
    faces = obj.face_index(theta)
    theta0, r0 = obj.face_normal_angles[faces], obj.face_distances[faces]
    r = r0 * np.tan(theta - theta0)
    L = obj.moment_arm
    for k in range(n):
        others = [i for i in range(n) if i != k]
        # Eq 27's r_bar (planar, phi0 = 0) in normalized moments m = r / L:
        r_bar = L * (n * t[2] - np.sum(r[others]) / L)
        expected = theta0[k] + math.atan(r_bar / r0[k])
        assert out.target[k, 0] == pytest.approx(expected)


def test_moment_closure_has_no_gradient_on_the_circle(rng):
    circle = get_object("circle")
    theta = rng.uniform(0, 2 * np.pi, (3, 1))
    out = moment_closure(circle, theta, np.zeros(3))
    np.testing.assert_allclose(out.gradient, 0, atol=1e-15)
    assert out.error == pytest.approx(sufficiency(exact_wrench(circle, theta).w, np.zeros(3)))


def test_regulators_are_scalar_generic_and_agree_with_floats(rng):
    obj = get_object("irregular_pentagon")
    theta = interior_angles(obj, rng, 3)
    t = np.array([0.05, 0.0, 0.0])
    for behaviour in (lambda p: force_closure(p, t), lambda p: moment_closure(obj, p, t)):
        out = behaviour(theta[:, None])
        ad = behaviour(autodiff_array(theta[:, None]))
        np.testing.assert_allclose(values(ad.gradient), out.gradient)
        np.testing.assert_allclose(values(np.atleast_1d(ad.error)), np.atleast_1d(out.error))
        # The error's AutoDiff derivative is the true gradient of the behaviour's metric.
        assert derivatives(np.atleast_1d(ad.error), 3).shape == (1, 3)


@SYMBOLIC_FLAG_NOISE
def test_regulators_evaluate_symbolically(rng):
    obj = get_object("square")
    theta = interior_angles(obj, rng, 2)
    psi_sym, variables = symbolic_array("theta", (2, 1))
    env = dict(zip(variables, theta))
    for behaviour in (lambda p, ref: force_closure(p, np.zeros(3)),
                      lambda p, ref: moment_closure(obj, p, np.zeros(3), reference=ref)):
        out = behaviour(theta[:, None], theta)
        sym = behaviour(psi_sym, theta)
        evaluated = np.array([g.Evaluate(env) for g in sym.gradient.ravel()])
        np.testing.assert_allclose(evaluated, out.gradient.ravel(), rtol=1e-12)


def test_luce_coefficients_reproduce_appendix_d():
    p = LuceParameters(r=0.01, theta=0.0, sigma=500.0)
    K0, K1, b0, b1 = p.coefficients()
    assert (K0, K1, b0, b1) == pytest.approx((2000.0, 0.0, -10.0, 10.0))
    # Published surface: the switching line is eps_FC = r, for every eps_MC.
    comp = LuceComposition(p)
    a, _ = comp.activations([np.array([0.01, 0.01]), np.array([0.0, 0.7])])
    np.testing.assert_allclose(a, 0.5)
    a_high, _ = comp.activations([0.02, 0.0])
    a_low, _ = comp.activations([0.0, 0.5])
    assert a_high > 0.99999 and a_low < 1e-8


@pytest.mark.parametrize("theta", [-math.pi / 4, 0.3, 1.2])
def test_luce_switching_line_and_gradient_magnitude_sigma(theta):
    p = LuceParameters(r=0.05, theta=theta, sigma=3.0)
    comp = LuceComposition(p)
    for s in (-0.2, 0.0, 0.4):  # points on the line cos eps0 + sin eps1 = r
        e = p.r * np.array([math.cos(theta), math.sin(theta)]) + s * np.array([-math.sin(theta), math.cos(theta)])
        errors = autodiff_array(e)
        a_fc, a_mc = comp.activations([errors[0], errors[1]])
        assert a_fc.value() == pytest.approx(0.5)
        grad = a_fc.derivatives()
        assert np.linalg.norm(grad) == pytest.approx(p.sigma)  # Eq 64 without the minus sign
        # A_FC increases along the constructor direction r_hat:
        assert grad @ np.array([math.cos(theta), math.sin(theta)]) == pytest.approx(p.sigma)
        assert (a_fc + a_mc).value() == pytest.approx(1.0)


def test_luce_rule_is_a_normalized_exponential_and_equals_eq_34_for_two():
    gammas = np.array([[3.0, 1.0], [-700.0, 800.0]])
    a = luce_rule(gammas)
    np.testing.assert_allclose(a.sum(axis=-1), 1.0)
    np.testing.assert_allclose(a[0, 0], math.exp(2.0) / (1 + math.exp(2.0)))
    assert np.all(np.isfinite(a))


def test_luce_parameters_are_validated():
    with pytest.raises(ValueError, match="sigma"):
        LuceParameters(sigma=0.0)
    with pytest.raises(ValueError, match="finite"):
        LuceParameters(r=float("nan"))
    with pytest.raises(ValueError, match="unknown composition"):
        make_composition("bogus")


def test_composite_gradient_and_controller_eq_36_37(rng):
    g_fc, g_mc = rng.normal(size=(2, 3, 1)), rng.normal(size=(2, 3, 1))
    a = np.array([0.25, 1.0])
    composite = composite_gradient([a, 1.0 - a], [g_fc, g_mc])
    np.testing.assert_allclose(composite[0], 0.25 * g_fc[0] + 0.75 * g_mc[0])
    np.testing.assert_allclose(composite[1], g_fc[1])
    np.testing.assert_allclose(control_step(composite, 0.1), -0.1 * composite)


def test_gradient_weighted_composition_keeps_force_closure_where_moment_closure_is_idle():
    circle = get_object("circle")
    psi = np.array([[0.0], [3.0]])  # eps_FC below r = 0.01: the published rule hands over to MC
    step_published = wrench_closure_step(circle, psi, np.zeros(3), 0.1, LuceComposition())
    step_improved = wrench_closure_step(circle, psi, np.zeros(3), 0.1, GradientWeightedLuceComposition())
    assert step_published.force_closure.error < 0.01
    assert step_published.activation_fc < 0.2
    assert step_improved.activation_fc == pytest.approx(1.0)
    assert np.abs(step_improved.step).max() > 5 * np.abs(step_published.step).max()


@pytest.mark.parametrize("d", [1, 2])
def test_closed_form_coefficients_equal_the_generic_gradient_and_hessian_diagonal(d, rng):
    """Eq 20 / 23's sinusoid equals Eq 11 (slope) and Eq 14's diagonal (curvature)."""
    from drake_grasp.model.behaviours import _force_closure_parts
    from drake_grasp.model.sufficiency import residual, sufficiency_gradient, sufficiency_hessian_diagonal

    n = 4
    m = 3 if d == 1 else 6
    t = np.zeros(m)
    t[:3] = rng.uniform(-0.3, 0.3, 3)
    psi = rng.uniform(0, 2 * np.pi, (n, d))
    if d == 2:
        psi[:, 1] = rng.uniform(-1.2, 1.2, n)
    model = first_harmonic_wrench(psi)
    rho = residual(model.w, t)
    slope = sufficiency_gradient(model.G, rho)
    curvature = sufficiency_hessian_diagonal(model.G, model.H, rho)
    error, coordinates = _force_closure_parts(psi, t)
    assert error == pytest.approx(float(rho @ rho))
    for a, (A, B, c, s, x, _) in enumerate(coordinates):
        np.testing.assert_allclose(A * c + B * s, slope[:, a], atol=1e-14)
        np.testing.assert_allclose(B * c - A * s, curvature[:, a], atol=1e-14)
    out = force_closure(psi, t)
    np.testing.assert_allclose(out.delta, np.arctan2(slope, curvature), atol=1e-14)


def test_moment_closure_closed_form_equals_the_generic_facet_metric(rng):
    from drake_grasp.model.sufficiency import residual, sufficiency_gradient, sufficiency_hessian_diagonal
    from drake_grasp.base.wrench import facet_surface_coordinate, facet_wrench

    obj = get_object("irregular_triangle")
    t = np.array([0.05, -0.1, 0.02])
    theta = interior_angles(obj, rng, 3, margin=0.1)
    faces, theta0, r0 = obj.faces_and_perpendiculars(theta)
    r, _, _ = facet_surface_coordinate(theta, theta0, r0)
    w, G_r = facet_wrench(theta0, r, obj.moment_arm)
    rho = residual(w, t)
    slope = sufficiency_gradient(G_r, rho)[:, 0]
    curvature = sufficiency_hessian_diagonal(G_r, None, rho)[:, 0]
    r_star = r - slope / curvature
    out = moment_closure(obj, theta[:, None], t)
    assert out.error == pytest.approx(float(rho @ rho))
    np.testing.assert_allclose(out.target[:, 0], theta0 + np.arctan(r_star / r0), atol=1e-13)
    np.testing.assert_allclose(out.excess[:, 0], slope**2 / (2 * curvature), atol=1e-15)
