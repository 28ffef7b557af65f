"""Baselines on the exact metric: gradient descent, Nelder-Mead, BFGS."""

import math

import numpy as np
import pytest

from drake_grasp.experiments.baselines import (
    exact_metric_and_gradient,
    gradient_descent,
    scipy_local_search,
)
from drake_grasp.geometry.catalog import get_object
from scalar_helpers import central_differences


def test_gradient_descent_follows_the_exact_gradient():
    obj = get_object("irregular_hexagon")
    psi = np.array([[[0.3], [2.9], [4.4]]])
    _, gradient = exact_metric_and_gradient(obj, psi, np.zeros(3))
    numeric = central_differences(lambda x: exact_metric_and_gradient(obj, x, np.zeros(3))[0], psi, h=1e-6)
    for k in range(3):
        assert gradient[0, k, 0] == pytest.approx(numeric[0, k], rel=1e-5, abs=1e-10)


def test_descent_on_the_real_surface_stops_in_the_local_minima_of_fig_2():
    # First contact at theta = 0 on the square's +x face; the second starts on
    # the +y face: descent on the exact metric centres it there (epsilon = 0.5)
    # and never reaches the opposite face.
    square = get_object("square")
    result = gradient_descent(square, np.array([[0.0, math.pi / 2 + 0.3], [0.0, math.pi - 0.3]]))
    assert result.converged.all()
    assert result.epsilon[0] == pytest.approx(0.5, abs=1e-6)
    assert result.epsilon[1] < 1e-6
    assert np.all(result.evaluations >= 2)


@pytest.mark.parametrize("method", ["nelder_mead", "bfgs"])
def test_scipy_local_search_counts_evaluations_and_stays_local(method):
    square = get_object("square")
    result = scipy_local_search(square, np.array([[0.0, math.pi / 2 + 0.3], [0.2, math.pi - 0.3]]), method)
    assert np.all(result.evaluations > 1)
    assert result.epsilon[0] == pytest.approx(0.5, abs=1e-4)
    assert result.epsilon[1] < 1e-4
    recomputed, _ = exact_metric_and_gradient(square, result.theta_final[..., None], np.zeros(3))
    np.testing.assert_allclose(result.epsilon, recomputed, atol=1e-12)


def test_every_local_method_solves_the_circle():
    circle = get_object("circle")
    theta0 = np.random.default_rng(2).uniform(0, 2 * math.pi, (5, 3))
    for outcome in (gradient_descent(circle, theta0), scipy_local_search(circle, theta0, "nelder_mead"),
                    scipy_local_search(circle, theta0, "bfgs")):
        assert np.all(outcome.epsilon < 1e-4), outcome.method


def test_unknown_local_search_is_rejected():
    with pytest.raises(ValueError):
        scipy_local_search(get_object("square"), np.zeros((1, 2)), "simplex")
