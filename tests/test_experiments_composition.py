"""The improved composition (ExactSlopeLuceComposition): published on polygons,
force closure kept where the facet model has no slope (the circle); its system."""

import math

import numpy as np
import pytest

from drake_grasp.model.composition import (
    ExactSlopeLuceComposition,
    GradientWeightedLuceComposition,
    LuceComposition,
    make_composition,
    unmodelled_slope_share,
)
from drake_grasp.model.behaviours import wrench_closure_step
from drake_grasp.model.estimation_types import EstimatorParameters
from drake_grasp.estimator.loop import estimate
from drake_grasp.geometry.catalog import catalog, get_object
from scalar_helpers import autodiff_array, derivatives, values


def test_the_variants_are_named_and_the_published_one_is_the_default():
    assert isinstance(make_composition(), LuceComposition)
    assert type(make_composition("published")) is LuceComposition
    assert isinstance(make_composition("improved"), ExactSlopeLuceComposition)
    assert isinstance(make_composition("gradient_weighted"), GradientWeightedLuceComposition)
    assert EstimatorParameters().variant == "published"


@pytest.mark.parametrize("obj", [o for o in catalog() if o.name != "circle"], ids=lambda o: o.name)
def test_on_every_polygon_the_improved_step_is_the_published_step(obj, rng):
    psi = rng.uniform(0, 2 * math.pi, (50, 3, 1))
    published = wrench_closure_step(obj, psi, np.zeros(3), 0.1, LuceComposition())
    improved = wrench_closure_step(obj, psi, np.zeros(3), 0.1, ExactSlopeLuceComposition())
    np.testing.assert_array_equal(improved.activation_fc, published.activation_fc)
    np.testing.assert_array_equal(improved.step, published.step)
    assert np.all(unmodelled_slope_share(obj, psi, np.zeros(3)) == 0.0)


def test_on_the_circle_the_facet_model_sees_no_slope_and_force_closure_keeps_control(rng):
    circle = get_object("circle")
    psi = rng.uniform(0, 2 * math.pi, (20, 3, 1))
    share = unmodelled_slope_share(circle, psi, np.zeros(3))
    np.testing.assert_allclose(share, 1.0)
    step = wrench_closure_step(circle, psi, np.zeros(3), 0.1, ExactSlopeLuceComposition())
    np.testing.assert_allclose(step.activation_fc, 1.0)
    np.testing.assert_allclose(step.step, -0.1 * step.force_closure.gradient)


def test_at_a_sufficient_grasp_on_the_circle_the_improved_step_vanishes():
    circle = get_object("circle")
    regular = np.array([[[0.0], [2 * math.pi / 3], [4 * math.pi / 3]]])
    step = wrench_closure_step(circle, regular, np.zeros(3), 0.1, ExactSlopeLuceComposition())
    assert np.abs(step.step).max() < 1e-12


def test_the_share_is_between_zero_and_one_with_a_task_bias(rng):
    circle = get_object("circle")
    psi = rng.uniform(0, 2 * math.pi, (30, 2, 1))
    share = unmodelled_slope_share(circle, psi, np.array([0.1, -0.2, 0.3]))
    assert np.all((share >= 0.0) & (share <= 1.0))


def test_the_improved_composition_needs_the_configuration():
    with pytest.raises(ValueError, match="configuration"):
        ExactSlopeLuceComposition().activations([0.1, 0.1], [np.zeros((2, 1)), np.zeros((2, 1))])


def test_published_stalls_on_the_circle_and_improved_converges(rng):
    circle = get_object("circle")
    theta0 = rng.uniform(0, 2 * math.pi, (10, 3))
    published = estimate(circle, theta0, EstimatorParameters(variant="published"))
    improved = estimate(circle, theta0, EstimatorParameters(variant="improved"))
    # Published: force closure switched off below r = 0.01 and nothing moves the contacts.
    assert np.all(published.epsilon > 1e-3)
    assert np.all(published.epsilon_fc < 0.01)
    assert np.all(improved.converged)
    assert np.all(improved.epsilon < 1e-4)


def test_the_improved_share_differentiates_with_autodiff():
    circle = get_object("circle")
    theta = np.array([0.2, 2.5])
    psi = autodiff_array(theta[:, None])
    share = unmodelled_slope_share(circle, psi, np.zeros(3), reference=theta)
    assert values(np.asarray(share)) == pytest.approx(1.0)
    # The share is identically 1 near here: its derivative is 0.
    np.testing.assert_allclose(derivatives(np.asarray(share), 2), 0.0, atol=1e-12)


def test_the_diagram_runs_the_improved_composition_like_the_loop():
    from drake_grasp.systems.diagrams import build_estimator_diagram, simulate_estimator

    for name, theta0 in (("circle", [0.1, 2.0, 4.0]), ("square", [0.3, 2.0])):
        obj = get_object(name)
        parameters = EstimatorParameters(variant="improved")
        loop = estimate(obj, np.array(theta0), parameters)
        diagram = simulate_estimator(obj, np.array(theta0), parameters)
        assert int(diagram.steps) == int(loop.steps)
        np.testing.assert_allclose(diagram.psi_final, loop.psi_final, atol=1e-12)
    handles = build_estimator_diagram(get_object("circle"), [0.1, 2.0], EstimatorParameters(variant="improved"))
    composition = handles.systems.composition
    assert composition.HasInputPort("psi") and composition.HasInputPort("task_wrench")
    handles.diagram.ToAutoDiffXd()
    handles.diagram.ToSymbolic()


def test_the_published_composition_system_keeps_its_four_inputs():
    from drake_grasp.systems.behaviour_systems import LuceCompositionSystem

    system = LuceCompositionSystem(2)
    assert system.num_input_ports() == 4
    with pytest.raises(ValueError, match="object"):
        LuceCompositionSystem(2, 1, "improved")
