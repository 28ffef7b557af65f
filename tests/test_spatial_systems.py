"""The estimator Diagram on solids: same trajectory as the batched loop, scalar conversion
(ToAutoDiffXd, ToSymbolic) of a Diagram whose contacts have (theta, phi) and 6-D wrenches."""

import numpy as np
import pytest
from pydrake.symbolic import Expression, Variable

from drake_grasp.model.behaviours import wrench_closure_step
from drake_grasp.systems.diagrams import build_estimator_diagram, simulate_estimator
from drake_grasp.model.estimation_types import EstimatorParameters
from drake_grasp.estimator.loop import estimate
from drake_grasp.geometry.catalog import get_solid
from drake_grasp.systems.behaviour_systems import ForceClosureBehaviour_, MomentClosureBehaviour_
from scalar_helpers import (
    SYMBOLIC_FLAG_NOISE,
    autodiff_array,
    central_differences,
    derivatives,
    one_control_step,
)


def test_spatial_behaviour_systems_equal_the_math_core(rng):
    solid = get_solid("octahedron")
    psi = np.stack([rng.uniform(0, 2 * np.pi, 3), rng.uniform(-1, 1, 3)], -1)
    task = np.array([0.05, -0.02, 0.01, 0.0, 0.03, -0.01])
    from drake_grasp.model.behaviours import force_closure, moment_closure

    for system, core in ((ForceClosureBehaviour_[None](3, 2, 6), force_closure(psi, task)),
                         (MomentClosureBehaviour_[None](solid, 3), moment_closure(solid, psi, task))):
        context = system.CreateDefaultContext()
        system.GetInputPort("psi").FixValue(context, psi.ravel())
        system.GetInputPort("task_wrench").FixValue(context, task)
        np.testing.assert_array_equal(system.GetOutputPort("gradient").Eval(context), core.gradient.ravel())
        np.testing.assert_array_equal(system.GetOutputPort("target").Eval(context), core.target.ravel())
        np.testing.assert_array_equal(system.GetOutputPort("error").Eval(context), [core.error])


@pytest.mark.parametrize("name, psi0", [
    ("cube", [[0.3, 0.2], [2.8, -0.4], [1.7, 1.1], [4.6, -0.9]]),
    ("octahedron", [[0.2, 0.5], [3.0, -0.3], [4.4, 0.8]]),
    ("prism_circle", [[0.1, 0.1], [2.2, -0.2], [4.0, 1.2]]),
])
def test_diagram_trajectory_equals_the_loop_on_solids(name, psi0):
    solid = get_solid(name)
    parameters = EstimatorParameters(max_steps=400)
    diagram_run = simulate_estimator(solid, psi0, parameters)
    direct = estimate(solid, psi0, parameters, record_trajectory=True)
    assert int(diagram_run.steps) == int(direct.steps)
    np.testing.assert_allclose(diagram_run.trajectory.psi, direct.trajectory.psi, atol=1e-12, rtol=0)
    np.testing.assert_allclose(diagram_run.trajectory.error_mc, direct.trajectory.error_mc, atol=1e-12)
    assert diagram_run.record() == direct.record()
    record = direct.record()
    assert len(record["phi_initial"]) == len(record["phi_final"]) == len(psi0)


def _float_step(solid, psi):
    return wrench_closure_step(solid, psi, np.zeros(6), 0.1, EstimatorParameters().composition()).step


def test_spatial_diagram_converts_to_autodiff_and_gives_the_step_jacobian():
    solid = get_solid("cube")
    psi = np.array([[0.3, 0.2], [2.8, -0.4], [1.7, 1.1]])
    handles = build_estimator_diagram(solid, psi, reference=psi, with_loggers=False)
    new_psi = one_control_step(handles.diagram.ToAutoDiffXd(), autodiff_array(psi.ravel()))
    np.testing.assert_allclose([x.value() for x in new_psi], (psi + _float_step(solid, psi)).ravel(), atol=1e-15)
    jacobian = derivatives(new_psi, 6)
    numeric = central_differences(lambda x: x + _float_step(solid, x), psi)
    np.testing.assert_allclose(jacobian, numeric, atol=1e-6)


@SYMBOLIC_FLAG_NOISE
def test_spatial_diagram_converts_to_symbolic_and_evaluatesone_control_step():
    solid = get_solid("octahedron")
    psi = np.array([[0.2, 0.5], [3.0, -0.3]])
    handles = build_estimator_diagram(solid, psi, reference=psi, with_loggers=False)
    variables = [Variable(f"psi{i}") for i in range(4)]
    new_psi = one_control_step(handles.diagram.ToSymbolic(), np.array([Expression(v) for v in variables]))
    env = dict(zip(variables, psi.ravel()))
    np.testing.assert_allclose([e.Evaluate(env) for e in new_psi], (psi + _float_step(solid, psi)).ravel(),
                               atol=1e-13)
    assert all(len(e.GetVariables()) > 0 for e in new_psi)


def test_improved_composition_diagram_on_the_sphere_equals_the_loop():
    solid = get_solid("sphere")
    psi0 = [[0.3, 0.2], [2.8, -0.4], [1.7, 1.1]]
    parameters = EstimatorParameters(variant="improved", max_steps=500)
    diagram_run = simulate_estimator(solid, psi0, parameters)
    direct = estimate(solid, psi0, parameters, record_trajectory=True)
    assert int(diagram_run.steps) == int(direct.steps)
    np.testing.assert_allclose(diagram_run.trajectory.psi, direct.trajectory.psi, atol=1e-12, rtol=0)
