"""The sufficiency metric, gradient (Eq 11-12) and Hessian (Eq 13-15) on every scalar type."""

import numpy as np
import pytest
from pydrake.symbolic import Jacobian

from drake_grasp.geometry.catalog import get_object
from drake_grasp.model.sufficiency import (
    residual,
    sufficiency,
    sufficiency_gradient,
    sufficiency_hessian,
    sufficiency_hessian_diagonal,
)
from drake_grasp.base.wrench import exact_wrench, first_harmonic_wrench
from scalar_helpers import SYMBOLIC_FLAG_NOISE, autodiff_array, derivatives, interior_angles, symbolic_array

OBJECTS = ["square", "regular_triangle", "irregular_hexagon", "trapezoid", "circle"]


def _task(rng, scale=0.3):
    return rng.uniform(-scale, scale, 3)


def test_sufficiency_is_zero_for_opposed_contacts_and_positive_otherwise():
    square = get_object("square")
    assert sufficiency(exact_wrench(square, np.array([[0.0], [np.pi]])).w, np.zeros(3)) < 1e-30
    assert sufficiency(exact_wrench(square, np.array([[0.0], [1.0]])).w, np.zeros(3)) > 0.1


def test_sufficiency_is_batched(rng):
    square = get_object("square")
    theta = rng.uniform(0, 2 * np.pi, (6, 3, 1))
    batched = sufficiency(exact_wrench(square, theta).w, np.zeros(3))
    single = [sufficiency(exact_wrench(square, t).w, np.zeros(3)) for t in theta]
    np.testing.assert_allclose(batched, single)


@pytest.mark.parametrize("name", OBJECTS)
@pytest.mark.parametrize("n", [2, 3, 4])
def test_gradient_equals_the_autodiff_derivative(name, n, rng):
    obj = get_object(name)
    t = _task(rng)
    for _ in range(3):
        theta = interior_angles(obj, rng, n)
        model = exact_wrench(obj, theta[:, None])
        gradient = sufficiency_gradient(model.G, residual(model.w, t))[:, 0]
        eps_ad = sufficiency(exact_wrench(obj, autodiff_array(theta[:, None])).w, t)
        np.testing.assert_allclose(gradient, eps_ad.derivatives(), atol=1e-12)


@SYMBOLIC_FLAG_NOISE
@pytest.mark.parametrize("name", OBJECTS)
@pytest.mark.parametrize("n", [2, 3])
def test_hessian_equals_the_symbolic_second_derivative(name, n, rng):
    obj = get_object(name)
    t = _task(rng)
    theta_sym, variables = symbolic_array("theta", (n, 1))
    for _ in range(2):
        theta = interior_angles(obj, rng, n)
        eps = sufficiency(exact_wrench(obj, theta_sym, reference=theta).w, t)
        hessian_sym = Jacobian(Jacobian([eps], variables)[0], variables)
        env = dict(zip(variables, theta))
        hessian_sym = np.array([[h.Evaluate(env) for h in row] for row in hessian_sym])
        model = exact_wrench(obj, theta[:, None])
        hessian = sufficiency_hessian(model.G, model.H, residual(model.w, t))[:, 0, :, 0]
        np.testing.assert_allclose(hessian, hessian_sym, atol=1e-11)
        diagonal = sufficiency_hessian_diagonal(model.G, model.H, residual(model.w, t))[:, 0]
        np.testing.assert_allclose(diagonal, np.diag(hessian_sym), atol=1e-11)


def test_spatial_hessian_of_the_first_harmonic_model_equals_autodiff_of_the_gradient(rng):
    t = np.concatenate([rng.uniform(-0.3, 0.3, 3), np.zeros(3)])
    psi = np.stack([rng.uniform(0, 2 * np.pi, 3), rng.uniform(-1.2, 1.2, 3)], -1)
    model = first_harmonic_wrench(psi)
    hessian = sufficiency_hessian(model.G, model.H, residual(model.w, t)).reshape(6, 6)
    ad = first_harmonic_wrench(autodiff_array(psi))
    gradient_ad = sufficiency_gradient(ad.G, residual(ad.w, t)).reshape(-1)
    np.testing.assert_allclose(derivatives(gradient_ad, 6), hessian, atol=1e-12)
    np.testing.assert_allclose(hessian, hessian.T, atol=1e-14)


def test_hessian_splits_into_a_gram_matrix_minus_a_diagonal_term(rng):
    """Eq 15: (2/n^2) G^T G - (2/n) diag(dG_i^T rho); the Gram part is PSD."""
    obj = get_object("irregular_pentagon")
    theta = interior_angles(obj, rng, 4)
    model = exact_wrench(obj, theta[:, None])
    rho = residual(model.w, np.zeros(3))
    hessian = sufficiency_hessian(model.G, model.H, rho)[:, 0, :, 0]
    G = model.G[:, :, 0].T  # (m, n)
    diagonal = np.einsum("im,m->i", model.H[:, :, 0, 0], rho)
    np.testing.assert_allclose(hessian, (2 / 16) * G.T @ G - (2 / 4) * np.diag(diagonal), atol=1e-14)
    assert np.linalg.eigvalsh(G.T @ G).min() >= -1e-14
