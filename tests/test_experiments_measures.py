"""Standard grasp measures (drake_grasp.model.evaluation): equilibrium LP, friction force
closure with the Ferrari-Canny quality, exhaustive best residual."""

import itertools
import math

import numpy as np
import pytest

from drake_grasp.model.evaluation import (
    best_facet_residual,
    best_residual,
    ferrari_canny_quality,
    force_closure_quality,
    friction_cone_edges,
    frictionless_equilibrium,
    primitive_contact_wrenches,
)
from drake_grasp.geometry.catalog import get_object
from drake_grasp.model.sufficiency import sufficiency
from drake_grasp.base.wrench import exact_wrench

SQUARE = get_object("square")  # faces: 0 (+x), 1 (+y), 2 (-x), 3 (-y)


def _wrenches(obj, theta):
    return exact_wrench(obj, np.asarray(theta, dtype=float)[None, :, None]).w[0]


def _closure(obj, theta, friction):
    theta = np.asarray(theta, dtype=float)
    return force_closure_quality(obj.contact_point(theta), obj.inward_normal(theta), obj.centroid,
                                 obj.moment_arm, friction)


def _square_points(points, normals):
    """Four frictionless contacts on the square given as points and inward normals."""
    return force_closure_quality(np.asarray(points), np.asarray(normals), SQUARE.centroid, SQUARE.moment_arm, 0.0)


# ---------------------------------------------------------------------------
# Frictionless equilibrium.


def test_opposite_faces_through_the_centre_are_in_equilibrium():
    result = frictionless_equilibrium(_wrenches(SQUARE, [0.0, math.pi]))
    assert result.equilibrium
    assert result.net_wrench < 1e-12
    np.testing.assert_allclose(result.weights, [0.5, 0.5], atol=1e-9)


def test_a_contact_that_must_carry_nothing_breaks_strict_positivity():
    # +x, -x and +y faces: the +y contact can only balance with zero force.
    result = frictionless_equilibrium(_wrenches(SQUARE, [0.0, math.pi, math.pi / 2]))
    assert not result.equilibrium
    # Forced to carry a tenth of an equal share, it leaves that share as net force.
    assert result.net_wrench == pytest.approx(0.1 / 3, rel=1e-6)


@pytest.mark.parametrize("theta", [[0.0, 0.1], [0.0, math.pi / 2], [0.3]])
def test_same_or_adjacent_faces_and_single_contacts_are_not_in_equilibrium(theta):
    assert not frictionless_equilibrium(_wrenches(SQUARE, theta)).equilibrium


def test_opposite_faces_off_centre_leave_a_moment():
    # One contact above, one below the centre line: the forces cancel and make a couple.
    assert frictionless_equilibrium(_wrenches(SQUARE, [0.4, math.pi - 0.4])).equilibrium  # collinear
    result = frictionless_equilibrium(_wrenches(SQUARE, [0.4, math.pi + 0.4]))
    assert not result.equilibrium
    assert result.net_wrench > 0.1


def test_unequal_weights_balance_three_contacts_on_the_circle():
    # Three unit forces not in a half plane balance with positive (unequal)
    # weights although their equal-weight residual (Eq 10) is not zero.
    circle = get_object("circle")
    theta = np.array([0.0, 2.0, 4.0])
    assert sufficiency(_wrenches(circle, theta), np.zeros(3)) > 1e-3
    result = frictionless_equilibrium(_wrenches(circle, theta))
    assert result.equilibrium
    assert np.all(result.weights >= 0.1 / 3 - 1e-12)


def test_equilibrium_rejects_bad_input():
    with pytest.raises(ValueError):
        frictionless_equilibrium(np.zeros((0, 3)))
    with pytest.raises(ValueError):
        frictionless_equilibrium([[np.nan, 0, 0]])
    with pytest.raises(ValueError):
        frictionless_equilibrium(np.eye(3), minimum_share=0.0)


# ---------------------------------------------------------------------------
# Force closure with friction, Ferrari-Canny quality.


def test_planar_friction_cone_has_two_edges_at_the_friction_angle():
    edges = friction_cone_edges(np.array([[0.0, -1.0]]), friction=0.5)
    assert edges.shape == (1, 2, 2)
    for edge in edges[0]:
        angle = math.atan2(abs(edge[0]), abs(edge[1]))
        assert angle == pytest.approx(math.atan(0.5))
        assert edge[1] == pytest.approx(-1.0)  # unit normal component


def test_spatial_friction_cone_edges_lie_on_the_cone():
    normals = np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0]])
    edges = friction_cone_edges(normals, friction=0.3, edges=6)
    assert edges.shape == (2, 6, 3)
    for k in range(2):
        normal_part = edges[k] @ normals[k]
        tangential = np.linalg.norm(edges[k] - normal_part[:, None] * normals[k], axis=1)
        np.testing.assert_allclose(normal_part, 1.0)
        np.testing.assert_allclose(tangential, 0.3)


def test_two_antipodal_contacts_with_friction_are_force_closure():
    result = _closure(SQUARE, [0.0, math.pi], 0.5)
    assert result.force_closure
    assert result.quality > 0.05


def test_two_contacts_without_friction_are_never_force_closure_in_the_plane():
    assert not _closure(SQUARE, [0.0, math.pi], 0.0).force_closure
    assert _closure(SQUARE, [0.0, math.pi], 0.0).quality == 0.0


def test_adjacent_faces_are_not_force_closure_with_moderate_friction():
    result = _closure(SQUARE, [0.0, math.pi / 2], 0.5)
    assert not result.force_closure
    assert result.quality == 0.0


def test_four_frictionless_contacts_can_be_force_closure():
    a = 0.04
    points = [(a, 0.03), (-a, -0.01), (0.03, a), (0.0, -a)]
    normals = [(-1, 0), (1, 0), (0, -1), (0, 1)]
    assert _square_points(points, normals).force_closure
    # The same four normals through the centre span no moment: not force closure.
    centred = [(a, 0.0), (-a, 0.0), (0.0, a), (0.0, -a)]
    assert not _square_points(centred, normals).force_closure


def test_ferrari_canny_quality_is_the_distance_to_the_hull_boundary():
    # Independent check: for an interior origin, the quality is the minimum of
    # the support function h(u) = max_p u.p over unit directions u.
    rng = np.random.default_rng(7)
    theta = np.array([0.2, 2.3, 4.1])
    obj = get_object("irregular_pentagon")
    primitive = primitive_contact_wrenches(obj.contact_point(theta), obj.inward_normal(theta), obj.centroid,
                                           obj.moment_arm, 0.6)
    quality = ferrari_canny_quality(primitive)
    assert quality > 0
    directions = rng.normal(size=(200000, 3))
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    support = (directions @ primitive.T).max(axis=1)
    assert quality <= support.min() + 1e-12
    assert support.min() - quality < 5e-3


def test_quality_grows_with_friction():
    qualities = [_closure(SQUARE, [0.0, math.pi], mu).quality for mu in (0.2, 0.5, 1.0)]
    assert qualities[0] < qualities[1] < qualities[2]


# ---------------------------------------------------------------------------
# Best residual over face assignments.


def test_best_facet_residual_matches_a_grid_search():
    # Two contacts on faces 0 and 1 of the square: the forces leave 0.5; the
    # moments can cancel, so the best is exactly 0.5.
    obj = SQUARE
    best = best_residual(obj, 2)
    assert best.by_assignment[(0, 1)] == pytest.approx(0.5)
    grid = np.linspace(-math.pi / 4 + 1e-6, math.pi / 4 - 1e-6, 401)
    t1, t2 = np.meshgrid(grid, grid + math.pi / 2)
    psi = np.stack([t1.ravel(), t2.ravel()], axis=-1)[..., None]
    assert sufficiency(exact_wrench(obj, psi).w, np.zeros(3)).min() == pytest.approx(0.5, abs=1e-6)


@pytest.mark.parametrize("name,n,expected", [
    ("square", 2, 0.0), ("square", 3, 1.0 / 9.0), ("square", 4, 0.0),
    ("regular_triangle", 2, 0.25), ("regular_triangle", 3, 0.0), ("circle", 2, 0.0), ("circle", 1, 1.0),
])
def test_best_residual_of_simple_cases(name, n, expected):
    # Square, 3 contacts: three unit normals from {+-x, +-y} never sum to less
    # than one unit, so epsilon >= 1/9. Triangle, 2 contacts: two of the three
    # normals at 120 degrees sum to one unit: 1/4.
    assert best_residual(get_object(name), n).residual == pytest.approx(expected, abs=1e-12)


@pytest.mark.parametrize("name", ["irregular_pentagon", "trapezoid", "irregular_hexagon"])
def test_no_random_configuration_beats_the_exhaustive_best(name, rng):
    obj = get_object(name)
    for n in (2, 3):
        best = best_residual(obj, n)
        psi = rng.uniform(0, 2 * math.pi, (40000, n, 1))
        sampled = sufficiency(exact_wrench(obj, psi).w, np.zeros(3))
        assert sampled.min() >= best.residual - 1e-12
        # ... and the best configuration it reports reaches it.
        reached = sufficiency(exact_wrench(obj, best.theta[None, :, None]).w, np.zeros(3))[0]
        assert reached == pytest.approx(best.residual, abs=1e-9)


def test_best_residual_lists_every_optimal_assignment():
    best = best_residual(get_object("regular_hexagon"), 2)
    assert best.residual < 1e-20
    assert set(best.assignments) == {(0, 3), (1, 4), (2, 5)}


def test_best_facet_residual_respects_the_bounds():
    # One contact whose moment must reach 0.5 but may only go to 0.2.
    c = np.array([[-1.0, 0.0, 0.0]])
    J = np.array([[[0.0], [0.0], [1.0]]])
    result = best_facet_residual(c, J, [[-0.2]], [[0.2]], task_wrench=[-1.0, 0.0, 0.5])
    assert result.coordinates[0, 0] == pytest.approx(0.2)
    assert result.residual == pytest.approx(0.3 ** 2)


def test_best_residual_with_a_task_bias_on_the_circle():
    circle = get_object("circle")
    # (1/n) sum u_k fills the unit disk for n >= 2: a bias of length 0.5 is reachable.
    assert best_residual(circle, 3, task_wrench=[0.3, 0.4, 0.0]).residual == pytest.approx(0.0)
    assert best_residual(circle, 1, task_wrench=[0.3, 0.4, 0.0]).residual == pytest.approx(0.25)
    assert best_residual(circle, 2, task_wrench=[0.0, 0.0, 0.5]).residual == pytest.approx(0.25)


def test_best_residual_rejects_bad_counts():
    with pytest.raises(ValueError):
        best_residual(SQUARE, 0)


def test_exhaustive_search_covers_every_multiset():
    obj = get_object("regular_pentagon")
    best = best_residual(obj, 3)
    assert len(best.by_assignment) == len(list(itertools.combinations_with_replacement(range(5), 3)))


def test_reaching_the_best_residual_is_within_the_residual_tolerance():
    from drake_grasp.model.evaluation import RESIDUAL_TOLERANCE, reaches_best_residual

    best = 0.25
    assert reaches_best_residual(best + 0.5 * RESIDUAL_TOLERANCE, best) is True
    assert reaches_best_residual(best + 2.0 * RESIDUAL_TOLERANCE, best) is False
    flags = reaches_best_residual(np.array([0.0, best, best + 2.0 * RESIDUAL_TOLERANCE]), best)
    assert flags.dtype == bool and flags.tolist() == [True, True, False]


def test_best_residual_is_planar_and_names_the_solids_bound():
    from drake_grasp.geometry.catalog import get_solid
    from drake_grasp.model.evaluation import best_residual

    with pytest.raises(ValueError, match="planar objects.*not the solid cube.*force_residual_bound"):
        best_residual(get_solid("cube"), 3)
