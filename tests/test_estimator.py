"""The estimator loop: convergence, batching, parameters, results."""

import numpy as np
import pytest

from drake_grasp.model.composition import LuceParameters
from drake_grasp.model.estimation_types import (
    EstimatorParameters,
    contact_configuration,
    random_contact_configuration,
)
from drake_grasp.estimator.loop import estimate
from drake_grasp.geometry.catalog import get_object


def test_two_contacts_on_the_square_converge_to_opposite_faces():
    square = get_object("square")
    result = estimate(square, [0.1, 3.0])
    assert bool(result.converged)
    assert float(result.epsilon) < 1e-6
    faces = sorted(result.faces.tolist())
    assert faces == [0, 2]  # the right and the left face
    # Frictionless equilibrium on opposite faces: the contacts face each other
    # (same height), so the forces are collinear and the moment vanishes.
    points = square.contact_point(result.theta_final)
    assert abs(points[0, 1] - points[1, 1]) < 1e-3 * square.moment_arm


def test_a_batch_gives_the_same_results_as_single_runs(rng):
    obj = get_object("irregular_hexagon")
    theta = random_contact_configuration(obj, 3, rng, batch=6)[..., 0]
    batch = estimate(obj, theta)
    for i in range(6):
        single = estimate(obj, theta[i])
        assert batch.record(i) == single.record()


def test_step_cap_reports_not_converged():
    result = estimate(get_object("square"), [0.1, 2.0], EstimatorParameters(max_steps=3))
    assert int(result.steps) == 3 and not bool(result.converged)


def test_steps_count_every_update_and_the_run_stops_below_tolerance():
    obj = get_object("regular_pentagon")
    params = EstimatorParameters()
    result = estimate(obj, [0.3, 2.5, 4.0], params, record_trajectory=True)
    path = result.trajectory.psi[..., 0]
    assert len(path) == int(result.steps) + 1
    moves = np.abs(np.diff(path, axis=0)).max(axis=1)
    assert moves[-1] < params.tolerance
    assert np.all(moves[:-1] >= params.tolerance)


@pytest.mark.parametrize("kwargs, message", [
    ({"gain": 0.0}, "gain"), ({"gain": float("nan")}, "gain"), ({"tolerance": -1.0}, "tolerance"),
    ({"max_steps": 0}, "max_steps"), ({"variant": "x"}, "variant"), ({"task_wrench": (2.0, 0, 0)}, "[-1, 1]"),
    ({"floor": 0.0}, "floor"),
])
def test_parameters_are_validated(kwargs, message):
    with pytest.raises(ValueError, match=message.replace("[", r"\[").replace("]", r"\]")):
        EstimatorParameters(**kwargs)


def test_parameters_round_trip_through_a_dict():
    params = EstimatorParameters(gain=0.2, luce=LuceParameters(r=0.02), task_wrench=(0.1, 0, 0))
    assert EstimatorParameters.from_dict(params.to_dict()) == params


@pytest.mark.parametrize("theta, message", [
    ([0.1, float("nan")], "finite"), ([], "at least one"), ([[0.1, 0.2, 0.3]], None),
])
def test_contact_configuration_validation(theta, message):
    square = get_object("square")
    if message is None:
        assert contact_configuration(square, theta).shape == (1, 3, 1)
    else:
        with pytest.raises(ValueError, match=message):
            contact_configuration(square, theta)
    with pytest.raises(ValueError, match="3 contacts requested"):
        contact_configuration(square, [0.1, 0.2], num_contacts=3)


def test_task_wrench_biases_the_grasp():
    square = get_object("square")
    params = EstimatorParameters(task_wrench=(0.3, 0.0, 0.0))
    result = estimate(square, [0.5, 2.0, 4.0], params)
    w = result.epsilon
    # With a bias along +f_x the net contact force must point along +f_x: some
    # contacts end on the left face (inward normal +x).
    assert 2 in result.faces.tolist()
    assert float(w) < 0.2


def test_improved_variant_converges_on_the_circle_where_the_published_one_stalls():
    circle = get_object("circle")
    published = estimate(circle, [0.1, 2.0])
    improved = estimate(circle, [0.1, 2.0], EstimatorParameters(variant="improved"))
    assert float(published.epsilon) > 1e-3  # stalls near the switching line eps_FC ~ r
    assert float(improved.epsilon) < 1e-6


def test_contact_faces_of_planar_and_spatial_configurations():
    from drake_grasp.model.estimation_types import contact_faces
    from drake_grasp.geometry.catalog import get_solid

    square = get_object("square")  # faces: 0 (+x), 1 (+y), 2 (-x), 3 (-y)
    psi = np.array([[[0.1], [1.6]], [[3.2], [4.7]]])
    assert contact_faces(square, psi).tolist() == [[0, 1], [2, 3]]
    cube = get_solid("cube")
    psi = np.array([[0.0, 0.0], [0.0, 1.5]])  # the +x face centre and the top
    np.testing.assert_array_equal(contact_faces(cube, psi), cube.face_index(psi))
    assert len(set(contact_faces(cube, psi).tolist())) == 2
