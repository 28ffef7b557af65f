"""Drake systems and the estimator Diagram: scalar conversion, ports, trajectory equality."""

import numpy as np
import pytest
from pydrake.autodiffutils import AutoDiffXd
from pydrake.symbolic import Expression, Variable

from drake_grasp.model.behaviours import force_closure, moment_closure, wrench_closure_step
from drake_grasp.systems.diagrams import build_estimator_diagram, simulate_estimator
from drake_grasp.model.estimation_types import EstimatorParameters
from drake_grasp.estimator.loop import estimate
from drake_grasp.geometry.catalog import get_object
from drake_grasp.systems.behaviour_systems import (
    ContactConfigurationIntegrator_,
    ForceClosureBehaviour_,
    LuceCompositionSystem_,
    MomentClosureBehaviour_,
)
from scalar_helpers import (
    SYMBOLIC_FLAG_NOISE,
    autodiff_array,
    central_differences,
    derivatives,
    one_control_step,
)


def _evaluate(system, inputs):
    context = system.CreateDefaultContext()
    for name, value in inputs.items():
        system.GetInputPort(name).FixValue(context, value)
    return context


@pytest.mark.parametrize("T", [float, AutoDiffXd, Expression])
def test_behaviour_systems_exist_for_every_scalar_type(T):
    obj = get_object("square")
    for system in (ForceClosureBehaviour_[T](2), MomentClosureBehaviour_[T](obj, 2, reference=[0.1, 3.0]),
                   LuceCompositionSystem_[T](2), ContactConfigurationIntegrator_[T](2)):
        assert system.num_input_ports() >= 1 and system.num_output_ports() >= 1


def test_behaviour_system_outputs_equal_the_math_core(rng):
    obj = get_object("irregular_pentagon")
    psi = rng.uniform(0, 2 * np.pi, (3, 1))
    task = np.array([0.05, -0.02, 0.01])
    for system, core in ((ForceClosureBehaviour_[None](3), force_closure(psi, task)),
                         (MomentClosureBehaviour_[None](obj, 3), moment_closure(obj, psi, task))):
        context = _evaluate(system, {"psi": psi.ravel(), "task_wrench": task})
        np.testing.assert_array_equal(system.GetOutputPort("gradient").Eval(context), core.gradient.ravel())
        np.testing.assert_array_equal(system.GetOutputPort("error").Eval(context), [core.error])
        np.testing.assert_array_equal(system.GetOutputPort("target").Eval(context), core.target.ravel())


def test_fc_system_converted_to_autodiff_gives_the_regulator_jacobian(rng):
    system = ForceClosureBehaviour_[None](3).ToAutoDiffXd()
    psi = rng.uniform(0, 2 * np.pi, 3)
    context = system.CreateDefaultContext()
    system.GetInputPort("psi").FixValue(context, autodiff_array(psi))
    system.GetInputPort("task_wrench").FixValue(context, np.array([AutoDiffXd(0.0)] * 3))
    gradient = system.GetOutputPort("gradient").Eval(context)
    jacobian = derivatives(gradient, 3)
    # Finite differences of the float regulator.
    numeric = central_differences(lambda x: force_closure(x[:, None], np.zeros(3)).gradient, psi)
    np.testing.assert_allclose(jacobian, numeric, atol=1e-6)


def test_diagram_trajectory_equals_the_math_core_to_1e_12():
    for name, theta0 in (("square", [0.1, 3.0]), ("irregular_hexagon", [0.3, 2.0, 4.4]),
                         ("circle", [0.2, 1.0, 2.0, 5.0])):
        obj = get_object(name)
        diagram_run = simulate_estimator(obj, theta0)
        direct = estimate(obj, theta0, record_trajectory=True)
        assert int(diagram_run.steps) == int(direct.steps)
        assert diagram_run.trajectory.psi.shape == direct.trajectory.psi.shape
        np.testing.assert_allclose(diagram_run.trajectory.psi, direct.trajectory.psi, atol=1e-12, rtol=0)
        np.testing.assert_allclose(diagram_run.trajectory.error_fc, direct.trajectory.error_fc, atol=1e-12)
        np.testing.assert_allclose(diagram_run.trajectory.error_mc, direct.trajectory.error_mc, atol=1e-12)
        np.testing.assert_allclose(diagram_run.trajectory.activation_fc, direct.trajectory.activation_fc,
                                   atol=1e-12)
        assert diagram_run.record() == direct.record()


def test_diagram_converts_to_autodiff_and_symbolic_and_evaluates_one_step(rng):
    obj = get_object("square")
    theta = np.array([0.2, 2.9])
    handles = build_estimator_diagram(obj, theta, reference=theta, with_loggers=False)
    float_step = wrench_closure_step(obj, theta[:, None], np.zeros(3), 0.1,
                                     EstimatorParameters().composition())
    expected = theta + float_step.step.ravel()

    new_psi = one_control_step(handles.diagram.ToAutoDiffXd(), autodiff_array(theta))
    np.testing.assert_allclose([x.value() for x in new_psi], expected, atol=1e-15)
    jacobian = derivatives(new_psi, 2)
    numeric = central_differences(lambda x: x + wrench_closure_step(
        obj, x[:, None], np.zeros(3), 0.1, EstimatorParameters().composition()).step.ravel(), theta)
    np.testing.assert_allclose(jacobian, numeric, atol=1e-6)


@SYMBOLIC_FLAG_NOISE
def test_diagram_converts_to_symbolic_and_evaluates_one_step():
    obj = get_object("square")
    theta = np.array([0.2, 2.9])
    handles = build_estimator_diagram(obj, theta, reference=theta, with_loggers=False)
    variables = [Variable("theta0"), Variable("theta1")]
    new_psi = one_control_step(handles.diagram.ToSymbolic(), np.array([Expression(v) for v in variables]))
    env = dict(zip(variables, theta))
    float_step = wrench_closure_step(obj, theta[:, None], np.zeros(3), 0.1,
                                     EstimatorParameters().composition())
    np.testing.assert_allclose([e.Evaluate(env) for e in new_psi], theta + float_step.step.ravel(),
                               atol=1e-14)
    assert all(len(e.GetVariables()) > 0 for e in new_psi)


def test_integrator_starts_from_the_measured_configuration_when_connected():
    integrator = ContactConfigurationIntegrator_[None](2, gain=0.5, psi0=[0.0, 0.0])
    context = integrator.CreateDefaultContext()
    integrator.GetInputPort("gradient").FixValue(context, [1.0, -2.0])
    update = integrator.EvalUniquePeriodicDiscreteUpdate(context)
    np.testing.assert_allclose(update.get_vector(0).value(), [-0.5, 1.0])
    integrator.GetInputPort("psi_measured").FixValue(context, [1.0, 1.0])
    update = integrator.EvalUniquePeriodicDiscreteUpdate(context)
    np.testing.assert_allclose(update.get_vector(0).value(), [0.5, 2.0])
    np.testing.assert_allclose(update.get_vector(1).value(), [1.0, 0.0])  # one step, not converged


def test_integrator_holds_after_convergence():
    integrator = ContactConfigurationIntegrator_[None](1, gain=1.0, tolerance=1e-3, psi0=[0.3])
    context = integrator.CreateDefaultContext()
    integrator.GetInputPort("gradient").FixValue(context, [1e-4])
    update = integrator.EvalUniquePeriodicDiscreteUpdate(context)
    np.testing.assert_allclose(update.get_vector(1).value(), [1.0, 1.0])
    context.SetDiscreteState(1, [1.0, 1.0])
    update = integrator.EvalUniquePeriodicDiscreteUpdate(context)
    np.testing.assert_allclose(update.get_vector(0).value(), [0.3])


@pytest.mark.parametrize("T", [float, AutoDiffXd, Expression])
def test_the_behaviour_instances_convert_with_their_parameters(T):
    from drake_grasp.systems.behaviour_systems import ForceClosureBehaviour, MomentClosureBehaviour

    obj = get_object("square")
    for template, system in ((ForceClosureBehaviour_, ForceClosureBehaviour(3, floor=0.01)),
                             (MomentClosureBehaviour_, MomentClosureBehaviour(obj, 3, floor=0.02,
                                                                              reference=[[0.1], [2.0], [4.0]]))):
        converted = system.ToScalarType[T]() if T is not float else system
        assert isinstance(converted, template[T])
        assert (converted.num_contacts, converted.floor, converted.behaviour) == \
            (system.num_contacts, system.floor, system.behaviour)
        assert [converted.get_input_port(i).get_name() for i in range(converted.num_input_ports())] == \
            ["psi", "task_wrench"]


def test_the_integrator_status_is_read_by_name():
    from drake_grasp.systems.behaviour_systems import IntegratorStatus

    integrator = ContactConfigurationIntegrator_[None](1, gain=1.0, tolerance=1e-3, psi0=[0.3])
    context = integrator.CreateDefaultContext()
    integrator.GetInputPort("gradient").FixValue(context, [1e-4])
    status = IntegratorStatus(integrator.EvalUniquePeriodicDiscreteUpdate(context).get_vector(1).value())
    assert (status.steps, status.converged) == (1.0, 1.0)
    assert integrator.GetOutputPort("status").size() == len(IntegratorStatus.get_fields())


def test_optional_inputs_read_unconnected_as_declared():
    from drake_grasp.systems.behaviour_systems import optional_input

    integrator = ContactConfigurationIntegrator_[None](1, psi0=[0.3])
    context = integrator.CreateDefaultContext()
    port = integrator.GetInputPort("paused")
    assert optional_input(port, context) is None
    assert optional_input(port, context, "unconnected") == "unconnected"
    port.FixValue(context, [1.0])
    np.testing.assert_array_equal(optional_input(port, context, "unconnected"), [1.0])


def test_the_handle_records_are_built_with_keywords():
    from drake_grasp.hand.grasp_diagram import GraspDiagram
    from drake_grasp.systems.diagrams import EstimatorDiagram, WrenchClosureSystems

    for record, size in ((GraspDiagram, 22), (EstimatorDiagram, 8), (WrenchClosureSystems, 3)):
        with pytest.raises(TypeError):
            record(*([None] * size))
    handles = build_estimator_diagram(get_object("square"), np.array([0.3, 2.5]), with_loggers=False)
    assert handles.systems.behaviours["fc"].get_name() == "force_closure"
