"""The grasp in the loop (Fig 14-15) and the hold test."""

import json
import math

import numpy as np
import pytest

from drake_grasp.model.behaviours import wrench_closure_step
from drake_grasp.cli import main
from drake_grasp.model.estimation_types import EstimatorParameters
from drake_grasp.hand.contact_geometry import (
    INITIAL_CONTACT_ANGLES, VERTEX_CLEARANCE, VERTEX_ROUNDING, fingertip_centres, friction_use, grasp_line_angles,
    initial_contact_angles, squeeze_displacements)
from drake_grasp.hand.grasp import run_grasp
from drake_grasp.hand.grasp_diagram import build_grasp_diagram, desired_state_selector, set_initial_state
from drake_grasp.hand.grasp_parameters import ENGAGED_DIGITS, PERTURBATIONS, GraspParameters
from drake_grasp.hand.hand_systems import PerturbationSchedule
from drake_grasp.geometry.catalog import get_object
from drake_grasp.model.sufficiency import sufficiency
from drake_grasp.base.wrench import exact_wrench


@pytest.mark.parametrize("fingers", [3, 4])
def test_the_same_diagram_serves_three_and_four_fingers(fingers):
    from pydrake.systems.analysis import Simulator

    handles = build_grasp_diagram("square", fingers)
    assert handles.digits == ENGAGED_DIGITS[fingers]
    assert handles.measurement.GetOutputPort("psi_measured").size() == fingers
    assert handles.reflex.GetInputPort("fingertip_targets").size() == 3 * fingers
    # No input of the Diagram is left for a caller.
    assert handles.diagram.num_input_ports() == 0
    simulator = Simulator(handles.diagram)
    root = simulator.get_mutable_context()
    set_initial_state(handles, root)
    measured = handles.measurement.GetOutputPort("psi_measured").Eval(handles.measurement.GetMyContextFromRoot(root))
    # The fingertips start on their targets: measured = initial configuration.
    np.testing.assert_allclose(np.angle(np.exp(1j * (measured - handles.psi0))), 0.0, atol=0.02)
    # The behaviours read the configuration measured in the plant, not the
    # integrator's own state.
    force_closure = handles.wrench_closure.force_closure
    seen = force_closure.GetInputPort("psi").Eval(force_closure.GetMyContextFromRoot(root))
    np.testing.assert_array_equal(seen, measured)
    assert not handles.integrator.GetInputPort("psi_measured").HasValue(handles.integrator.GetMyContextFromRoot(root))


def test_initial_contacts_leave_the_vertices():
    hexagon = get_object("regular_hexagon")
    # (pi, 0) lies on two vertices of the hexagon: each contact moves into the
    # face that starts at its vertex (the face the vertex belongs to).
    theta = initial_contact_angles(hexagon, 2)
    np.testing.assert_allclose(theta, [math.pi + VERTEX_CLEARANCE, VERTEX_CLEARANCE])
    assert list(hexagon.face_index(theta)) == [3, 0]
    distance = np.abs(np.angle(np.exp(1j * (theta[:, None] - hexagon.vertex_angles[None, :]))))
    assert distance.min() >= VERTEX_CLEARANCE - 1e-12
    # Angles away from the vertices, and the circle, are left as they are.
    np.testing.assert_array_equal(initial_contact_angles(get_object("square"), 2), [math.pi, 0.0])
    np.testing.assert_array_equal(initial_contact_angles(get_object("circle"), 4), INITIAL_CONTACT_ANGLES[4])


def test_squeeze_directions():
    square = get_object("square")
    theta = np.array([math.pi, 0.3, -0.4])
    points, normals = square.contact_point(theta), square.inward_normal(theta)
    normal = squeeze_displacements(points, normals, 0.008, "normal")
    np.testing.assert_allclose(normal, 0.008 * normals)
    internal = squeeze_displacements(points, normals, 0.008, "internal")
    # An internal force: the displacements sum to zero, point towards the
    # contacts' centroid and have mean length squeeze_depth.
    np.testing.assert_allclose(internal.sum(axis=0), 0.0, atol=1e-15)
    towards = points.mean(axis=0) - points
    assert np.all(np.einsum("ij,ij->i", internal, towards) > 0)
    assert np.mean(np.linalg.norm(internal, axis=1)) == pytest.approx(0.008)
    # Two contacts: along the line joining them.
    two = squeeze_displacements(points[:2], normals[:2], 0.008, "internal")
    line = (points[1] - points[0]) / np.linalg.norm(points[1] - points[0])
    np.testing.assert_allclose(two[0], 0.008 * line, atol=1e-15)
    with pytest.raises(ValueError):
        squeeze_displacements(points, normals, 0.008, "sideways")
    with pytest.raises(ValueError):
        GraspParameters(squeeze_direction="sideways")


def test_grasp_parameters_hold_the_plant_config_whole():
    from pydrake.multibody.plant import ContactModel, DiscreteContactApproximation, MultibodyPlantConfig

    plant_config = GraspParameters().plant_config
    assert (plant_config.time_step, plant_config.contact_model, plant_config.discrete_contact_approximation) == (
        0.002, "hydroelastic_with_fallback", "sap")
    # Bad settings: a ValueError naming the field (the names checked by Drake).
    for bad in ({"contact_model": "soft"}, {"discrete_contact_approximation": "fast"}, {"time_step": 0.0},
                {"time_step": math.nan}, {"penetration_allowance": -1.0}, {"stiction_tolerance": -1.0},
                {"sap_near_rigid_threshold": -1.0}):
        with pytest.raises(ValueError, match="GraspParameters.plant_config"):
            GraspParameters(plant_config=MultibodyPlantConfig(**{"time_step": 0.002, **bad}))
    with pytest.raises(ValueError, match="GraspParameters.control_period"):
        GraspParameters(plant_config=MultibodyPlantConfig(time_step=0.05))
    with pytest.raises(ValueError, match="MultibodyPlantConfig"):
        GraspParameters(plant_config={"time_step": 0.002})
    # The Diagram's plant is made from the configuration as it is given.
    point = MultibodyPlantConfig(time_step=0.004, contact_model="point", discrete_contact_approximation="lagged")
    plant = build_grasp_diagram("square", 2, grasp=GraspParameters(plant_config=point)).plant
    assert plant.time_step() == 0.004
    assert plant.get_contact_model() == ContactModel.kPoint
    assert plant.get_discrete_contact_approximation() == DiscreteContactApproximation.kLagged


def test_fingertip_centres_touch_the_surface():
    # Contacts further than VERTEX_ROUNDING from the vertices.
    pentagon = get_object("square")
    theta = np.array([math.pi - 0.2, 0.1])
    radii = np.array([0.009, 0.008])
    centres = fingertip_centres(pentagon, theta, radii, 0.004)
    points, normals = pentagon.contact_point(theta), pentagon.inward_normal(theta)
    np.testing.assert_allclose(centres, points - (radii + 0.004)[:, None] * normals)
    # The centre projects back onto its contact point and coordinate.
    closest, measured = pentagon.nearest_surface_point(centres)
    np.testing.assert_allclose(closest, points, atol=1e-12)
    np.testing.assert_allclose(measured, np.angle(np.exp(1j * theta)), atol=1e-12)
    squeezed = fingertip_centres(pentagon, theta, radii, 0.0, 0.008, "internal")
    np.testing.assert_allclose(squeezed, points - radii[:, None] * normals
                               + squeeze_displacements(points, normals, 0.008, "internal"))


@pytest.mark.parametrize("name", ["regular_triangle", "irregular_triangle", "square", "trapezoid", "circle"])
def test_fingertip_targets_go_round_the_corners(name):
    # The fingertip (radius 9 mm, 4 mm off the surface) moving in straight
    # lines between the targets of contact steps of 0.05 rad never reaches
    # into the object, also where a contact crosses a vertex (on a triangle
    # the inward normal turns by 120 deg there).
    planar_object = get_object(name)
    radius = 0.009
    theta = np.arange(0.0, 2 * math.pi + 0.05, 0.05)
    centres = fingertip_centres(planar_object, theta, radius, 0.004)
    path = np.concatenate([np.linspace(a, b, 40) for a, b in zip(centres[:-1], centres[1:])])
    closest, _ = planar_object.nearest_surface_point(path)
    assert np.min(np.linalg.norm(path - closest, axis=1)) > radius
    # Away from the vertices the targets sit on the faces' normals.
    normals = planar_object.rounded_normals(theta, VERTEX_ROUNDING)
    np.testing.assert_allclose(np.linalg.norm(normals, axis=1), 1.0)
    np.testing.assert_allclose(centres, planar_object.contact_point(theta) - (radius + 0.004) * normals, atol=1e-15)
    vertices = planar_object.contact_point(planar_object.coordinates(planar_object.vertex_coordinates()))
    points = planar_object.contact_point(theta)
    gaps = np.linalg.norm(points[:, None, :] - vertices[None], axis=-1)
    far = np.min(gaps, axis=1, initial=np.inf) > 0.0151
    np.testing.assert_allclose(normals[far], planar_object.inward_normal(theta)[far], atol=1e-12)
    assert np.all(far) == (len(vertices) == 0)  # the circle has no vertex


def test_grasp_line_angles_and_friction_use():
    # Opposite faces: the normals lie on the grasp line; two faces of the
    # regular triangle: 30 deg off it (inside a cone of atan(0.8) = 38.7 deg).
    np.testing.assert_allclose(grasp_line_angles(get_object("square"), np.array([math.pi, 0.0])), 0.0, atol=1e-12)
    np.testing.assert_allclose(grasp_line_angles(get_object("regular_triangle"), np.array([math.pi, 0.0])),
                               math.radians(30.0), atol=1e-9)
    normals = np.array([[1.0, 0, 0], [0, 1.0, 0], [0, 0, 1.0]])
    forces = np.array([[2.0, 0, 0], [0.8, 1.0, 0], [0, 0, -1.0]])
    normal, angle, use = friction_use(forces, normals, 0.8)
    np.testing.assert_allclose(normal, [2.0, 1.0, -1.0])
    np.testing.assert_allclose(angle[:2], [0.0, math.atan(0.8)])
    np.testing.assert_allclose(use[:2], [0.0, 1.0])
    assert use[2] == math.inf  # pulling, not pushing


def test_perturbation_schedule_and_desired_state_selector():
    schedule = PerturbationSchedule(None, PERTURBATIONS, 0.25)
    start = 3.0
    assert schedule.active(math.inf, 5.0) == -1 and schedule.active(start, 2.9) == -1
    assert schedule.active(start, 3.0) == 0 and schedule.active(start, 3.2) == 0
    assert schedule.active(start, 3.3) == -1  # the rest after the first
    assert schedule.active(start, 3.5) == 1 and schedule.active(start, 3.0 + 7 * 0.5 + 0.1) == 7
    assert schedule.active(start, 3.0 + 8 * 0.5 + 0.1) == -1  # all done
    selector = desired_state_selector([5, 2], 7)
    np.testing.assert_array_equal(selector @ np.arange(7.0), [5.0, 2.0, 0.0, 0.0])


@pytest.fixture(scope="module")
def pentagon_two_fingers():
    return run_grasp("irregular_pentagon", 2)


def test_two_fingered_grasp_of_the_irregular_pentagon(pentagon_two_fingers):
    result = pentagon_two_fingers
    # The estimator converges by its own criterion (default tolerance) on
    # the contacts read back from the plant.
    assert result.formation.converged and result.formation.steps > 5
    handles = result.handles
    integrator = handles.integrator
    assert integrator.tolerance == EstimatorParameters().tolerance
    # The behaviours evaluate the measured configuration.
    assert result.estimator_loop == "gradient_at_measured"
    times, measured_log = result.logs["psi_measured"]
    _, psi_log = result.logs["psi"]
    k = np.searchsorted(times, result.formation.convergence_time) - 1
    assert np.max(np.abs(np.angle(np.exp(1j * (psi_log[:, k] - measured_log[:, k]))))) < 0.05
    # At convergence the gradient of the measured contacts is below the
    # tolerance over the gain (one step smaller than the tolerance).
    pentagon = get_object("irregular_pentagon")
    step = wrench_closure_step(pentagon, result.formation.psi_measured.reshape(-1, 1), np.zeros(3), 0.1,
                               EstimatorParameters().composition(), EstimatorParameters().floor)
    assert np.max(np.abs(step.step)) < 5 * EstimatorParameters().tolerance
    # Exact eps_S of the final configurations are what the result reports.
    for theta, value in ((result.formation.psi_final, result.measures.epsilon),
                         (result.formation.psi_measured, result.measures.epsilon_measured)):
        expected = float(np.asarray(sufficiency(exact_wrench(pentagon, theta.reshape(1, -1, 1)).w,
                                                np.zeros(3))).ravel()[0])
        assert value == pytest.approx(expected)
    assert result.measures.fingertip_drift < 0.01
    # The arm is held once the grasp is formed: the palm does not move in
    # the world during the hold and the perturbations.
    plant_times, states = result.logs["plant_state"]
    after = plant_times > result.formation.formation_time + 0.05
    arm = handles.hand_arm.arm_position_indices
    assert np.ptp(states[arm][:, after], axis=1).max() < 2e-3
    # Item 7: the object stays in the hand under gravity and perturbations,
    # with the fingertips pressing (positive normal forces) inside their
    # friction cones.
    assert result.hold.held and math.isfinite(result.hold.perturbation_start_time)
    assert result.hold.max_displacement <= 0.005 and result.hold.max_rotation <= math.radians(3.0)
    assert np.all(result.hold.normal_forces > 0.1)
    assert result.hold.gravity.friction_use < 1.0
    report = result.to_dict()
    for key in ("fingertip_drift_mm", "m_sys_before", "m_sys_after", "steps", "epsilon", "held", "displacement_mm",
                "grasp_line_angles_deg", "friction_cone_angle_deg", "normal_forces_N"):
        assert key in report
    assert report["friction_cone_angle_deg"] == pytest.approx(math.degrees(math.atan(result.friction)))


def test_the_planar_loop_is_the_restriction_of_the_spatial_one(pentagon_two_fingers):
    # The irregular pentagon's prism, from the planar loop's initial contacts on its equator
    # (phi = 0): the 3-D loop -- contacts (theta, phi), 6-D wrenches, the same Diagram with
    # d = 2 -- reaches the planar loop's faces (side facet j is polygon face j) and residual,
    # its contacts staying on the mid-plane.
    planar = pentagon_two_fingers
    prism = get_object("prism_irregular_pentagon")
    start = np.column_stack([planar.psi_initial, np.zeros(2)])
    spatial = run_grasp(prism.name, 2, theta0=start, test_hold=False)
    assert spatial.formation.converged and spatial.coordinate_dim == 2
    measured = spatial.formation.psi_measured.reshape(2, 2)
    pentagon = get_object("irregular_pentagon")
    assert list(prism.face_index(measured)) == list(pentagon.face_index(planar.formation.psi_measured))
    assert np.max(np.abs(measured[:, 1])) < 0.02
    np.testing.assert_allclose(np.angle(np.exp(1j * (measured[:, 0] - planar.formation.psi_measured))), 0.0,
                               atol=0.02)
    assert spatial.measures.epsilon_measured == pytest.approx(planar.measures.epsilon_measured, abs=1e-3)
    assert spatial.solid.facet_residual == pytest.approx(spatial.measures.epsilon_measured, abs=1e-3)


def test_the_result_holds_only_the_records_that_apply(pentagon_two_fingers):
    # A planar grasp without the supervisor: no solid record, no regrasp tally; the report is
    # flat, and a run without the hold test reports the same keys with nothing held.
    import dataclasses

    from drake_grasp.hand.grasp_result import RegraspTally

    result = pentagon_two_fingers
    assert result.solid is None and result.formation.regrasp is None and result.hold is not None
    assert result.hold.perturbations is not None and result.hold.torsion_coefficients is None
    report = result.to_dict()
    assert all(not isinstance(value, dict) for value in report.values())
    assert report["displacement_mm"] == 1000 * result.hold.max_displacement
    assert report["cpu_real_time_factor"] == result.timing.cpu_real_time_factor
    untested = dataclasses.replace(result, hold=None).to_dict()
    assert list(untested) == list(report)
    assert untested["held"] is False and untested["perturbation_start_time"] == math.inf
    assert all(math.isnan(untested[key]) for key in ("displacement_mm", "hold_rotation_deg", "friction_use_hold"))
    assert len(untested["normal_forces_N"]) == 2 and all(math.isnan(f) for f in untested["normal_forces_N"])
    tally = RegraspTally(relocations=1, moved_contacts=1, lifts=0, slides=1, candidates=7)
    supervised = dataclasses.replace(result, formation=dataclasses.replace(result.formation, regrasp=tally))
    assert list(supervised.to_dict())[-1] == "regrasp"
    assert supervised.to_dict()["regrasp"] == {"relocations": 1, "moved_contacts": 1, "lifts": 0, "slides": 1,
                                               "candidates": 7}
    assert list(dataclasses.replace(tally, declined=0, refused=2).to_dict())[-2:] == ["declined", "refused"]


def test_grasp_figure(pentagon_two_fingers, tmp_path):
    from drake_grasp.hand.hand_figures import figure_grasp, save

    figure = figure_grasp(pentagon_two_fingers)
    assert len(figure.axes) == 3
    # (C): one line per arm joint over grasp formation (and half a second).
    lines = figure.axes[2].get_lines()
    times = pentagon_two_fingers.logs["plant_state"][0]
    assert len(lines) >= 4
    formed = pentagon_two_fingers.formation.formation_time
    assert len(lines[0].get_xdata()) == np.count_nonzero(times <= formed + 0.5)
    path = save(figure, tmp_path / "fig15.png")
    assert path.stat().st_size > 5000
    # Every mark in a legend; mm, degrees, the digits as the docs name them, epsilon_S in Greek.
    legends = [[text.get_text() for text in axes.get_legend().get_texts()] for axes in figure.axes]
    assert legends[0] == ["arm", "thumb", "fingers", "start (dotted)", "formed (solid)", "object"]
    assert legends[1] == ["object (top view)", "contacts (estimator)", "inward normals (contact forces)",
                          "thumb tip", "finger tips"]
    assert legends[2][:4] == ["waist", "shoulder", "elbow", "wrist"]
    assert [axes.get_xlabel() for axes in figure.axes] == ["x (mm)", "x (mm)", "t (s)"]
    assert figure.axes[2].get_ylabel() == "arm joint angle (deg)"
    assert r"$\epsilon_S$" in figure.axes[1].get_title()
    assert "finger 2" in figure._suptitle.get_text() and "finger_2" not in figure._suptitle.get_text()


def test_without_a_squeeze_the_object_falls():
    # The hold test can fail: fingertips that only touch (a squeeze of a
    # micrometre) do not hold the prism once the table is taken away.
    import dataclasses

    from drake_grasp.hand.parameters import ContactParameters, default_parameters

    parameters = dataclasses.replace(default_parameters(), contact=ContactParameters(squeeze_depth=1e-6))
    grasp = GraspParameters(max_estimation_time=0.2, squeeze_time=0.1, hold_time=0.4, perturbation_duration=0.02)
    result = run_grasp("square", 2, parameters=parameters, grasp=grasp)
    assert not result.hold.held
    assert result.hold.gravity.displacement > 0.005


def test_the_grasp_runs_phase_by_phase():
    # run_grasp is its phases in order: each takes the simulation where the
    # one before left it, and together they give run_grasp's result.
    from drake_grasp.hand.grasp import form_grasp, hold, perturb, release, squeeze, start_grasp

    grasp = GraspParameters(max_estimation_time=0.2, squeeze_time=0.1, hold_time=0.1, perturbation_duration=0.02)
    handles = build_grasp_diagram("square", 2, grasp=grasp)
    simulation = start_grasp(handles, friction=0.8)
    formation = form_grasp(simulation, grasp)
    assert simulation.time == formation.formation_time <= grasp.max_estimation_time + 1e-12
    squeeze(simulation, grasp, formation.formation_time)
    assert simulation.time == pytest.approx(formation.formation_time + grasp.squeeze_time)
    # Released: the table and the object no longer collide.
    plant, scene_graph = handles.plant, handles.scene_graph
    table = plant.GetCollisionGeometriesForBody(plant.GetBodyByName("table_top"))
    prism = plant.GetCollisionGeometriesForBody(handles.object_body)
    inspector = scene_graph.get_query_output_port().Eval(scene_graph.GetMyContextFromRoot(simulation.root)).inspector()
    assert not inspector.CollisionFiltered(table[0], prism[0])
    release(simulation)
    inspector = scene_graph.get_query_output_port().Eval(scene_graph.GetMyContextFromRoot(simulation.root)).inspector()
    assert inspector.CollisionFiltered(table[0], prism[0])
    released = simulation.time
    held = hold(simulation, grasp)
    assert simulation.time == pytest.approx(released + grasp.hold_time)
    assert held.gravity.displacement >= 0 and held.perturbations is None and not held.held
    perturbed = perturb(simulation, grasp, held)
    assert perturbed.perturbation_start_time == pytest.approx(released + grasp.hold_time)
    assert simulation.time == pytest.approx(
        perturbed.perturbation_start_time + 2 * grasp.perturbation_duration * len(PERTURBATIONS))
    assert perturbed.perturbations.displacement >= held.gravity.displacement
    result = run_grasp("square", 2, grasp=grasp)
    assert (result.formation.steps, result.formation.formation_time, result.formation.converged) == (
        formation.steps, formation.formation_time, formation.converged)
    np.testing.assert_array_equal(result.formation.psi_measured, formation.psi_measured)
    assert (result.hold.gravity.displacement, result.hold.perturbations.displacement, result.hold.held) == (
        held.gravity.displacement, perturbed.perturbations.displacement, perturbed.held)


def test_simulate_command(capsys, tmp_path):
    assert main(["simulate", "--object", "irregular_pentagon", "--fingers", "2", "--no-hold", "--squeeze", "internal",
                 "--json", "--out", str(tmp_path)]) == 0

    def no_constants(name):
        raise AssertionError(f"not strict JSON: {name}")

    report = json.loads(capsys.readouterr().out, parse_constant=no_constants)
    assert report["object"] == "irregular_pentagon" and report["fingers"] == 2
    assert report["squeeze_direction"] == "internal"
    for key in ("fingertip_drift_mm", "m_sys_before", "m_sys_after", "steps", "epsilon", "held", "displacement_mm"):
        assert key in report
    # Without the hold test nothing is said about holding.
    assert report["held"] is False and report["displacement_mm"] is None
    pentagon = get_object("irregular_pentagon")
    theta = np.array(report["theta_final"]).reshape(1, -1, 1)
    assert report["epsilon"] == pytest.approx(float(np.asarray(sufficiency(exact_wrench(pentagon, theta).w,
                                                                            np.zeros(3))).ravel()[0]))
    assert (tmp_path / "fig15_irregular_pentagon_2.png").is_file()
    saved = json.loads((tmp_path / "simulate_irregular_pentagon_2.json").read_text())
    assert saved["steps"] == report["steps"]


def test_simulate_command_rejects_bad_input(capsys):
    assert main(["simulate", "--object", "dodecahedron", "--fingers", "2"]) == 2
    assert "unknown object" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exit_info:
        main(["simulate", "--object", "square", "--fingers", "5"])
    assert exit_info.value.code == 2
