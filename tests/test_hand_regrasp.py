"""The regrasp supervisor in the hand loop (``simulate --regrasp K``): a relocated finger lifts
and places (or slides) its contact while the estimator waits, and the grasp it ends on."""

import numpy as np
import pytest

from drake_grasp.geometry.catalog import get_object, get_solid
from drake_grasp.cli import main
from drake_grasp.model.estimation_types import EstimatorParameters
from drake_grasp.hand.contact_geometry import fingertip_centres, relocation_centres, resting_facets
from drake_grasp.hand.grasp import run_grasp
from drake_grasp.hand.grasp_diagram import initial_object_pose
from drake_grasp.hand.grasp_parameters import GraspParameters
from drake_grasp.hand.parameters import default_parameters
from drake_grasp.model.regrasp import RegraspSupervisor

RADIUS, CLEARANCE, LIFT = 0.008, 0.004, 0.02


def _gap(obj, centres):
    """Each centre's distance from the surface."""
    closest, _ = obj.nearest_surface_point(centres)
    return np.linalg.norm(centres - closest, axis=-1)


@pytest.mark.parametrize("name", ["cube", "square"])
def test_a_lifted_finger_leaves_the_surface_and_places_on_its_new_contact(name):
    obj = get_object(name)
    # From one face to the opposite one (a lift) and to the next one (a slide).
    old = np.array([[0.3, 0.1]]) if obj.coordinate_dim == 2 else np.array([[0.3]])
    far, near = old.copy(), old.copy()
    far[0, 0] += np.pi
    near[0, 0] += 0.5 * np.pi
    for new, lifted in ((far, True), (near, False)):
        ends = [relocation_centres(obj, old, new, [lifted], share, RADIUS, CLEARANCE, LIFT)[0] for share in (0, 1)]
        np.testing.assert_allclose(ends[0], fingertip_centres(obj, obj.coordinates(old), RADIUS, CLEARANCE)[0])
        np.testing.assert_allclose(ends[1], fingertip_centres(obj, obj.coordinates(new), RADIUS, CLEARANCE)[0],
                                   atol=1e-12)
        path = np.array([relocation_centres(obj, old, new, [lifted], share, RADIUS, CLEARANCE, LIFT)[0]
                         for share in np.linspace(0.0, 1.0, 41)])
        gaps = _gap(obj, path)
        # Never into the object (the estimator's targets' guard: the pad's radius and 1 mm).
        assert gaps.min() >= RADIUS + 0.001 - 1e-9
        steps = np.linalg.norm(np.diff(path, axis=0), axis=1)
        assert steps.max() < 0.2 * np.linalg.norm(ends[1] - ends[0])  # no jump
        if lifted:  # clear of the surface by the lift while it turns (less where it rounds an edge)
            assert gaps[15:26].min() >= RADIUS + CLEARANCE + 0.75 * LIFT
            assert gaps[20] >= RADIUS + CLEARANCE + LIFT - 1e-6
        else:
            assert gaps.max() < RADIUS + CLEARANCE + 0.015


def test_no_contact_is_relocated_onto_the_facet_a_solid_rests_on():
    parameters, grasp = default_parameters(), GraspParameters()
    cube = get_solid("cube")
    R_WO = initial_object_pose(cube, parameters, grasp).rotation().matrix()
    (bottom,) = resting_facets(cube, R_WO)
    down = R_WO.T @ np.array([0.0, 0.0, -1.0])
    assert np.allclose(cube.facet_normals()[bottom], down)
    assert resting_facets(get_solid("sphere"), np.eye(3)) == () and resting_facets(get_object("square"), np.eye(3)) == ()
    supervisor = RegraspSupervisor(cube, excluded_faces=(bottom,))
    faces = [f for f in range(cube.num_faces) if f != bottom][:3]
    candidates = list(supervisor.candidates(faces))
    assert candidates and all(bottom not in new for _, new in candidates)
    assert any(bottom in new for _, new in RegraspSupervisor(cube).candidates(faces))


def test_fingers_bound_for_one_face_take_its_places_in_the_order_that_moves_them_least():
    sphere = get_solid("sphere")
    # Three fingers round the sphere's equator as the hand measured them at the estimator's
    # convergence (thumb at -x, eps_MC 8.06e-3): the supervisor moves the thumb and finger_3.
    psi = np.array([[-3.141442714379794, 0.0002527095000564731], [0.8831091593542594, 0.00023114076832860027],
                    [-0.8832646467733688, 0.00023049955496678444]])
    error = 0.008063103281870803
    plain = RegraspSupervisor(sphere).decide(psi, error).relocation
    least = RegraspSupervisor(sphere, least_motion=True).decide(psi, error).relocation
    assert plain.contacts == least.contacts and len(least.contacts) == 2 and least.predicted == plain.predicted

    def motion(relocation):
        return [sphere.direction_distance(psi[k], relocation.psi[k]) for k in relocation.contacts]

    # The same places (the same residual), taken by the nearer contacts: in the candidate's
    # order the thumb and finger_3 would cross the sphere to each other's side.
    places = sorted(map(tuple, np.round(plain.psi[list(plain.contacts)], 12)))
    assert sorted(map(tuple, np.round(least.psi[list(least.contacts)], 12))) == places
    assert max(motion(least)) < 0.5 < 1.5 < min(motion(plain))


@pytest.fixture(scope="module")
def hexagon_three_fingers():
    """The hexagonal prism with three fingers, formation only: the estimator alone ends on three
    faces with a gap between two of them (eps_S 1/9, no null space on those faces)."""
    alone = run_grasp("prism_regular_hexagon", 3, test_hold=False)
    supervised = run_grasp("prism_regular_hexagon", 3, estimator=EstimatorParameters(regrasp=2), test_hold=False)
    return alone, supervised


def test_regrasp_in_the_hand_relocates_and_ends_no_worse(hexagon_three_fingers):
    alone, supervised = hexagon_three_fingers
    assert alone.formation.regrasp is None and "regrasp" not in alone.to_dict()
    tally = supervised.formation.regrasp
    assert 1 <= tally.relocations <= 2 and tally.moved_contacts == tally.lifts + tally.slides >= 1
    assert supervised.to_dict()["regrasp"] == tally.to_dict()
    assert alone.formation.converged and supervised.formation.converged
    # The estimator alone stops on faces that allow no better; the relocation reaches other faces
    # and a null space on them, read back from the plant.
    assert alone.measures.epsilon_measured > 0.1 and alone.solid.facet_residual > 0.1
    assert supervised.measures.epsilon_measured <= alone.measures.epsilon_measured
    assert supervised.measures.epsilon_measured < 1e-4 and supervised.solid.facet_residual < 1e-9
    assert sorted(supervised.solid.faces.tolist()) != sorted(alone.solid.faces.tolist())


def test_the_estimator_waits_while_a_finger_is_in_transit(hexagon_three_fingers):
    _, supervised = hexagon_three_fingers
    _, paused = supervised.logs["paused"]
    _, status = supervised.logs["status"]
    _, targets = supervised.logs["fingertip_targets"]
    paused = paused[0] > 0.5
    assert paused.any() and not paused[-1]
    first = int(np.argmax(paused))
    last = first + int(np.argmin(paused[first:]))  # the first sample after the transit
    # No step is taken (nor counted) in transit; the moved fingertip's target moves smoothly.
    assert np.all(status[0, first:last] == status[0, first])
    assert status[0, -1] > status[0, first]
    motion = np.linalg.norm(np.diff(targets[:, first - 1:last + 1].reshape(3, 3, -1), axis=2), axis=1)
    assert motion.max() > 0 and motion.max() < 0.01  # m per control period


@pytest.fixture(scope="module")
def trapezoid_four_fingers():
    """The trapezoid with four fingers, formation only: the facet model prefers the parallel faces;
    the relocation it ranks first slides the thumb a quarter turn round the object, beyond the
    fingers' reach with the arm where it is."""
    alone = run_grasp("trapezoid", 4, test_hold=False)
    supervised = run_grasp("trapezoid", 4, estimator=EstimatorParameters(regrasp=2), test_hold=False)
    return alone, supervised


def test_regrasp_in_the_hand_chooses_only_relocations_the_fingers_reach(trapezoid_four_fingers):
    alone, supervised = trapezoid_four_fingers
    tally = supervised.formation.regrasp
    # The unreachable relocation is refused (counted) and the run ends converged, no worse than
    # the estimator alone: on a relocation the fingers could follow, or on the grasp it had.
    assert tally.refused >= 1
    assert tally.relocations + tally.declined >= 1 and tally.relocations <= 2
    assert supervised.to_dict()["regrasp"] == tally.to_dict()
    assert alone.formation.converged and supervised.formation.converged
    assert supervised.measures.epsilon_measured <= alone.measures.epsilon_measured


def test_the_reach_tolerance_and_waypoints_are_checked():
    for bad in ({"reach_tolerance": 0.0}, {"reach_tolerance": -0.001}, {"reach_waypoints": 0},
                {"reach_waypoints": 2.5}):
        with pytest.raises(ValueError, match="reach_"):
            GraspParameters(**bad)


def test_simulate_refuses_a_negative_regrasp_budget(capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(["simulate", "--object", "cube", "--fingers", "3", "--regrasp", "-1"])
    assert exit_info.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--regrasp" in err[0]
