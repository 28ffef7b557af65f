"""The grasp in the loop (Fig 14-15) and the hold test (item 7)."""

import json
import math

import numpy as np
import pytest

from drake_grasp.cli import main
from drake_grasp.hand.grasp import (
    ENGAGED_DIGITS, GraspParameters, build_grasp_diagram, project_on_boundary, run_grasp)
from drake_grasp.objects import get_object
from drake_grasp.sufficiency import sufficiency
from drake_grasp.wrench import exact_wrench


def test_projection_on_the_boundary():
    square = get_object("square")
    vertices = np.asarray(square.vertices)
    half = np.max(np.abs(vertices[:, 0] - square.centroid[0]))
    c = np.asarray(square.centroid)
    points = np.array([c + [half + 0.01, 0.002], c + [0.003, -half - 0.02], c + [half + 0.01, half + 0.01]])
    closest, theta = project_on_boundary(square, points)
    np.testing.assert_allclose(closest[0], c + [half, 0.002], atol=1e-12)
    np.testing.assert_allclose(closest[1], c + [0.003, -half], atol=1e-12)
    np.testing.assert_allclose(closest[2], c + [half, half], atol=1e-12)
    assert theta[0] == pytest.approx(math.atan2(0.002, half))
    # A point on the boundary projects onto itself with its own coordinate.
    on_boundary = square.contact_point(np.array([0.7]))
    closest, theta = project_on_boundary(square, on_boundary)
    np.testing.assert_allclose(closest, on_boundary, atol=1e-12)
    assert theta[0] == pytest.approx(0.7)
    circle = get_object("circle")
    _, theta = project_on_boundary(circle, np.array([[0.0, 2 * circle.radius]]) + circle.centroid)
    assert theta[0] == pytest.approx(math.pi / 2)


@pytest.mark.parametrize("fingers", [3, 4])
def test_the_same_diagram_serves_three_and_four_fingers(fingers):
    from pydrake.systems.analysis import Simulator

    handles = build_grasp_diagram("square", fingers)
    assert handles.digits == ENGAGED_DIGITS[fingers]
    assert handles.integrator.GetInputPort("psi_measured").size() == fingers
    assert handles.reflex.GetInputPort("fingertip_targets").size() == 3 * fingers
    # Every input of the Diagram is connected inside it.
    assert handles.diagram.num_input_ports() == 0
    simulator = Simulator(handles.diagram)
    root = simulator.get_mutable_context()
    plant_context = handles.plant.GetMyMutableContextFromRoot(root)
    q = handles.q_initial
    handles.plant.SetPositions(plant_context, handles.plant.GetModelInstanceByName("arm"), q[:4])
    handles.plant.SetPositions(plant_context, handles.plant.GetModelInstanceByName("hand"), q[4:20])
    handles.plant.SetFreeBodyPose(plant_context, handles.object_body, handles.X_WO_initial)
    measured = handles.measurement.GetOutputPort("psi_measured").Eval(handles.measurement.GetMyContextFromRoot(root))
    # The fingertips start on their targets: measured = initial configuration.
    np.testing.assert_allclose(np.angle(np.exp(1j * (measured - handles.psi0))), 0.0, atol=0.02)


@pytest.fixture(scope="module")
def pentagon_two_fingers():
    return run_grasp("irregular_pentagon", 2)


def test_two_fingered_grasp_of_the_irregular_pentagon(pentagon_two_fingers):
    result = pentagon_two_fingers
    assert result.converged and result.steps > 5
    # The estimator used the plant's contact configuration: it ends near it.
    gap = np.angle(np.exp(1j * (result.psi_final - result.logs["psi_measured"][1][:, 0])))
    assert np.all(np.isfinite(gap))
    _, psi_log = result.logs["psi"]
    _, measured_log = result.logs["psi_measured"]
    k = np.searchsorted(result.logs["psi"][0], result.convergence_time) - 1
    assert np.max(np.abs(np.angle(np.exp(1j * (psi_log[:, k] - measured_log[:, k]))))) < 0.05
    # Exact eps_S of the final configuration is what the result reports.
    expected = float(np.asarray(sufficiency(exact_wrench(get_object("irregular_pentagon"),
                                                         result.psi_final.reshape(1, -1, 1)).w,
                                            np.zeros(3))).ravel()[0])
    assert result.epsilon == pytest.approx(expected)
    assert result.fingertip_drift < 0.01
    # Item 7: the object stays in the hand under gravity and perturbations.
    assert result.held
    assert result.max_displacement <= 0.005 and result.max_rotation <= math.radians(3.0)
    report = result.to_dict()
    for key in ("fingertip_drift_mm", "m_sys_before", "m_sys_after", "steps", "epsilon", "held", "displacement_mm"):
        assert key in report


def test_grasp_figure(pentagon_two_fingers, tmp_path):
    from drake_grasp.hand.figures import figure_grasp, save

    path = save(figure_grasp(pentagon_two_fingers), tmp_path / "fig15.png")
    assert path.stat().st_size > 5000


def test_a_grasp_with_point_contacts_and_no_squeeze_is_not_held():
    # Without the hold the result says nothing about holding.
    result = run_grasp("square", 2, grasp=GraspParameters(max_estimation_time=0.4), test_hold=False)
    assert not result.held and math.isnan(result.max_displacement)


def test_simulate_command(capsys, tmp_path):
    assert main(["simulate", "--object", "irregular_pentagon", "--fingers", "2", "--no-hold", "--json",
                 "--out", str(tmp_path)]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["object"] == "irregular_pentagon" and report["fingers"] == 2
    for key in ("fingertip_drift_mm", "m_sys_before", "m_sys_after", "steps", "epsilon", "held", "displacement_mm"):
        assert key in report
    assert (tmp_path / "fig15_irregular_pentagon_2.png").is_file()


def test_simulate_command_rejects_bad_input(capsys):
    assert main(["simulate", "--object", "dodecahedron", "--fingers", "2"]) == 2
    assert "unknown object" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exit_info:
        main(["simulate", "--object", "square", "--fingers", "5"])
    assert exit_info.value.code == 2
