"""Figures: the computed content behind them (attractors, force span, grasp types)."""

import math

import numpy as np
import pytest

from drake_grasp.experiments.batch_figures import figure_grasp_types, figure_step_histograms
from drake_grasp.experiments.error_surface_figures import (
    figure_decision_surface,
    second_contact_attractors,
    second_contact_scan,
    zonotope,
)
from drake_grasp.experiments.luce_parameter_figures import figure_luce_parameter
from drake_grasp.experiments.runner import ExperimentConfig, run_experiment
from drake_grasp.geometry.catalog import get_object
from drake_grasp.base.wrench import exact_wrench, first_harmonic_wrench


def test_fig_2_the_square_has_four_attractors_and_only_one_is_sufficient():
    square = get_object("square")
    attractors = second_contact_attractors(lambda psi: exact_wrench(square, psi))
    angles = [a for a, _, _ in attractors]
    values = [e for _, e, _ in attractors]
    np.testing.assert_allclose(angles, [0.0, math.pi / 2, math.pi, 3 * math.pi / 2], atol=1e-3)
    np.testing.assert_allclose(values, [1.0, 0.5, 0.0, 0.5], atol=1e-6)
    np.testing.assert_allclose([b for _, _, b in attractors], 0.25)


def test_fig_3_the_smoothed_metric_has_one_attractor_and_is_convex_on_half_the_circle():
    attractors = second_contact_attractors(first_harmonic_wrench)
    assert len(attractors) == 1 and attractors[0][0] == pytest.approx(math.pi, abs=1e-3)
    theta, epsilon = second_contact_scan(first_harmonic_wrench, samples=4000)
    curvature = np.gradient(np.gradient(epsilon, theta), theta)
    inside = (theta > math.pi / 2 + 0.05) & (theta < 3 * math.pi / 2 - 0.05)
    outside = (theta < math.pi / 2 - 0.05) | (theta > 3 * math.pi / 2 + 0.05)
    assert np.all(curvature[inside] > 0) and np.all(curvature[outside] < 0)


def test_the_force_span_contains_the_origin_inside_only_for_a_null_space_grasp():
    from matplotlib.path import Path as PolygonPath

    def inside(forces):
        return PolygonPath(zonotope(forces)).contains_point((0.0, 0.0), radius=-1e-9)

    regular = np.array([[-math.cos(a), -math.sin(a)] for a in (0.0, 2 * math.pi / 3, 4 * math.pi / 3)])
    clustered = np.array([[-math.cos(a), -math.sin(a)] for a in (0.0, 0.4, 0.8)])
    assert inside(regular) and not inside(clustered)


@pytest.fixture(scope="module")
def small_results():
    return run_experiment(ExperimentConfig(objects=("regular_pentagon", "irregular_pentagon"), contacts=(2, 3),
                                           trials=5, variants=("published", "improved"), measures=False))


def test_result_figures_draw(small_results):
    import matplotlib.pyplot as plt

    for figure in (figure_grasp_types(small_results, "published"), figure_step_histograms(small_results)):
        assert len(figure.axes) >= 4
        plt.close(figure)
    with pytest.raises(ValueError):
        figure_grasp_types(small_results, "gradient_weighted")


def test_model_figures_draw():
    import matplotlib.pyplot as plt

    for figure in (figure_decision_surface(), figure_luce_parameter("r")):
        assert figure.axes
        plt.close(figure)
    with pytest.raises(ValueError):
        figure_luce_parameter("gain")
