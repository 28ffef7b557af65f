"""Behaviours keyed by data: one behaviour signature, Luce's rule (Eq 32) and the composite
gradient (Eq 36) for any number of behaviours, and the systems built from a list of them."""

import numpy as np
import pytest
from pydrake.autodiffutils import AutoDiffXd
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from drake_grasp.model.behaviours import (
    FORCE_CLOSURE,
    MOMENT_CLOSURE,
    WRENCH_CLOSURE_BEHAVIOURS,
    NamedBehaviour,
    force_closure,
    force_closure_of,
    moment_closure,
    wrench_closure_step,
)
from drake_grasp.geometry.catalog import get_object
from drake_grasp.model.composition import (
    COMPOSITIONS,
    LuceComposition,
    LuceParameters,
    composite_gradient,
    luce_activations,
    luce_rule,
    make_composition,
)
from drake_grasp.systems.diagrams import add_wrench_closure
from drake_grasp.model.estimation_types import EstimatorParameters
from drake_grasp.systems.behaviour_systems import BehaviourSystem, BehaviourSystem_, LuceCompositionSystem

#: A third behaviour for the tests: force closure again, under another key.
ECHO = NamedBehaviour("echo", "force_closure_echo", force_closure_of)
THREE_GAINS = ((2000.0, -10.0), (0.0, 10.0), (-50.0, 1.0))


def test_both_wrench_closure_behaviours_have_one_signature(rng):
    obj = get_object("irregular_pentagon")
    psi = rng.uniform(0, 2 * np.pi, (3, 1))
    task = np.array([0.05, -0.02, 0.01])
    assert [b.key for b in WRENCH_CLOSURE_BEHAVIOURS] == ["fc", "mc"]
    for behaviour, direct in ((FORCE_CLOSURE, force_closure(psi, task, 1e-5)),
                              (MOMENT_CLOSURE, moment_closure(obj, psi, task, 1e-5, psi[:, 0]))):
        out = behaviour(obj, psi, task, 1e-5, psi[:, 0])
        for field in ("error", "gradient", "target", "delta", "excess"):
            np.testing.assert_array_equal(getattr(out, field), getattr(direct, field))


@pytest.mark.parametrize("count", [1, 3, 4])
def test_luce_activations_are_eq_32_for_any_number_of_behaviours(count, rng):
    gammas = rng.normal(scale=30.0, size=(count, 5))
    activations = luce_activations(list(gammas))
    np.testing.assert_allclose(np.stack(activations, -1), luce_rule(gammas.T), rtol=1e-12, atol=1e-300)
    np.testing.assert_allclose(sum(activations), 1.0, rtol=1e-12)
    # Any scalar type: the derivatives of Eq 32, dA_i/dgamma_j = A_i (delta_ij - A_j).
    values = gammas[:, 0]
    autodiff = [AutoDiffXd(v, np.eye(count)[i]) for i, v in enumerate(values)]
    expected = luce_rule(values)
    for i, a in enumerate(luce_activations(autodiff)):
        assert a.value() == pytest.approx(expected[i], rel=1e-12, abs=1e-300)
        np.testing.assert_allclose(a.derivatives(), expected[i] * (np.eye(count)[i] - expected),
                                   rtol=1e-9, atol=1e-300)


def test_two_behaviours_use_eq_34_and_the_gains_of_the_switching_line():
    parameters = LuceParameters(r=0.02, theta=0.4, sigma=30.0)
    k0, k1, b0, b1 = parameters.coefficients()
    assert parameters.gains() == ((k0, b0), (k1, b1))
    composition = LuceComposition(parameters)
    errors = [np.array([0.01, 0.3]), np.array([0.2, 0.001])]
    a_fc, a_mc = composition.activations(errors)
    switching = (k0 * errors[0] + b0) - (k1 * errors[1] + b1)
    np.testing.assert_array_equal(a_fc, 0.5 * (1.0 + np.tanh(0.5 * switching)))  # Eq 34 without overflow
    np.testing.assert_array_equal(a_mc, 1.0 - a_fc)  # Eq 35
    np.testing.assert_allclose(a_fc, luce_rule(np.stack(composition.strengths(errors), -1))[:, 0], rtol=1e-12)


def test_gains_compose_any_number_of_behaviours_and_their_count_is_checked():
    composition = LuceComposition(gains=THREE_GAINS)
    errors = [np.array([0.01]), np.array([0.2]), np.array([0.05])]
    strengths = [k * e + b for (k, b), e in zip(THREE_GAINS, errors)]
    np.testing.assert_allclose(np.stack(composition.activations(errors), -1),
                               luce_rule(np.stack(strengths, -1)), rtol=1e-12)
    with pytest.raises(ValueError, match="3 behaviours, got 2 errors"):
        composition.activations(errors[:2])
    with pytest.raises(ValueError, match="composes force closure and moment closure"):
        make_composition("improved", gains=THREE_GAINS).activations(errors, configuration=())


def test_composite_gradient_is_the_sum_of_activated_gradients(rng):
    gradients = [rng.normal(size=(2, 3, 1)) for _ in range(3)]
    activations = [np.array([0.2, 0.0]), np.array([0.5, 1.0]), np.array([0.3, 0.0])]
    composite = composite_gradient(activations, gradients)
    np.testing.assert_allclose(composite[0], 0.2 * gradients[0][0] + 0.5 * gradients[1][0] + 0.3 * gradients[2][0])
    np.testing.assert_allclose(composite[1], gradients[1][1])


def test_a_control_step_of_three_behaviours(rng):
    obj = get_object("trapezoid")
    psi = rng.uniform(0, 2 * np.pi, (4, 3, 1))
    behaviours = WRENCH_CLOSURE_BEHAVIOURS + (ECHO,)
    step = wrench_closure_step(obj, psi, np.zeros(3), 0.1, LuceComposition(gains=THREE_GAINS),
                               behaviours=behaviours)
    assert [b.key for b in step.behaviours] == ["fc", "mc", "echo"]
    np.testing.assert_array_equal(step.output("echo").gradient, step.force_closure.gradient)
    expected = sum(a[..., None, None] * out.gradient for a, out in zip(step.activations, step.outputs))
    np.testing.assert_allclose(step.step, -0.1 * expected, rtol=1e-12, atol=1e-18)
    with pytest.raises(ValueError, match="no behaviour 'xx'"):
        step.output("xx")


def test_the_composition_system_names_its_ports_from_the_behaviour_keys():
    published = LuceCompositionSystem(3)
    names = [published.get_input_port(i).get_name() for i in range(published.num_input_ports())]
    assert names == ["error_fc", "error_mc", "gradient_fc", "gradient_mc"]
    three = LuceCompositionSystem(3, 1, "published", LuceParameters(), None, None,
                                  WRENCH_CLOSURE_BEHAVIOURS + (ECHO,), THREE_GAINS)
    assert three.HasInputPort("error_echo") and three.HasInputPort("gradient_echo")
    assert three.GetOutputPort("activations").size() == 3
    with pytest.raises(ValueError, match="gains for 2 behaviours, 3 given"):
        LuceCompositionSystem(3, 1, "published", LuceParameters(), None, None, WRENCH_CLOSURE_BEHAVIOURS + (ECHO,))


def test_a_wrench_closure_branch_of_three_behaviours_matches_the_math_core(rng):
    obj = get_object("irregular_hexagon")
    psi = rng.uniform(0, 2 * np.pi, (3, 1))
    behaviours = WRENCH_CLOSURE_BEHAVIOURS + (ECHO,)
    builder = DiagramBuilder()
    systems = add_wrench_closure(builder, obj, 3, EstimatorParameters(), behaviours=behaviours, gains=THREE_GAINS)
    assert list(systems.behaviours) == ["fc", "mc", "echo"]
    source = builder.AddSystem(ConstantVectorSource(psi.ravel()))
    for port in systems.psi_inputs:
        builder.Connect(source.get_output_port(), port)
    builder.ExportOutput(systems.gradient_output, "gradient")
    builder.ExportOutput(systems.composition.GetOutputPort("activations"), "activations")
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    step = wrench_closure_step(obj, psi, np.zeros(3), 1.0, LuceComposition(gains=THREE_GAINS), behaviours=behaviours)
    np.testing.assert_array_equal(diagram.GetOutputPort("gradient").Eval(context), step.gradient.ravel())
    np.testing.assert_array_equal(diagram.GetOutputPort("activations").Eval(context),
                                  np.array(step.activations).ravel())
    diagram.ToAutoDiffXd()
    diagram.ToSymbolic()


def test_a_generic_behaviour_system_converts_scalar_types(rng):
    obj = get_object("square")
    system = BehaviourSystem(MOMENT_CLOSURE, obj, 2, reference=[0.1, 3.0])
    assert isinstance(system, BehaviourSystem_[float])
    for converted in (system.ToAutoDiffXd(), system.ToSymbolic()):
        assert converted.behaviour is MOMENT_CLOSURE and converted.object is obj
        np.testing.assert_array_equal(converted.reference, [0.1, 3.0])


def test_command_line_variants_are_the_composition_registry():
    import argparse

    from drake_grasp.commands.common import add_estimator_arguments

    parser = argparse.ArgumentParser()
    add_estimator_arguments(parser)
    variant = next(action for action in parser._actions if action.dest == "variant")
    assert tuple(variant.choices) == tuple(COMPOSITIONS)
