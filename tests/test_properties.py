"""Properties of the math core on random convex polygons and polyhedra (slivers, nearly
collinear vertices, huge and tiny scales included) and random contacts (hypothesis): wrench
elements in [-1, 1], epsilon_S >= 0 and at most its bound, gradients equal to the AutoDiffXd
ones, symmetric Hessians, finite control steps and estimates that end with finite results;
and the polygon symmetry search equal to the exhaustive one.

The default profile runs a few derandomized examples per property;
``DRAKE_GRASP_HYPOTHESIS=thorough`` runs many more (tests/conftest.py)."""

import math
import warnings

import numpy as np
from hypothesis import assume, given
from hypothesis import strategies as st

from drake_grasp.model.composition import COMPOSITIONS
from drake_grasp.model.behaviours import wrench_closure_step
from drake_grasp.model.estimation_types import EstimatorParameters
from drake_grasp.estimator.loop import estimate
from drake_grasp.geometry.polygons import ConvexPolygon, _polygon_symmetry
from drake_grasp.geometry.solids import ConvexPolyhedron
from drake_grasp.model.sufficiency import residual, sufficiency, sufficiency_gradient, sufficiency_hessian
from drake_grasp.base.wrench import exact_wrench
from property_strategies import (
    brute_force_polygon_symmetry,
    build,
    contacts,
    polygon_vertices,
    polyhedron_vertices,
    sufficiency_bound,
    symmetric_polygon_vertices,
    task_wrenches,
)
from scalar_helpers import autodiff_array

polygons = polygon_vertices().map(lambda v: build(ConvexPolygon, v))
polyhedra = polyhedron_vertices().map(lambda v: build(ConvexPolyhedron, v))
objects = st.one_of(polygons, polyhedra)


@st.composite
def object_contacts_task(draw, max_contacts: int = 4):
    obj = draw(objects)
    assume(obj is not None)
    return obj, draw(contacts(obj.coordinate_dim, max_contacts)), draw(task_wrenches(obj.wrench_dim))


def quietly(function, *args, **kwargs):
    """``function(...)``, failing on any warning (overflow, invalid value, ...)."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        return function(*args, **kwargs)


@given(st.one_of(polygon_vertices().map(lambda v: (ConvexPolygon, v)),
                 polyhedron_vertices().map(lambda v: (ConvexPolyhedron, v))))
def test_vertices_build_an_object_or_a_one_line_refusal(case):
    make, vertices = case
    try:
        obj = quietly(make, vertices)
    except ValueError as error:
        assert str(error) and "\n" not in str(error)
        return
    size = obj.area if obj.coordinate_dim == 1 else obj.volume
    assert size > 0 and np.all(np.isfinite(obj.centroid)) and obj.moment_arm > 0
    assert obj.symmetry.rotation_order >= 1 and obj.symmetry.face_permutations[0] == tuple(range(obj.num_faces))


@given(object_contacts_task())
def test_wrench_elements_lie_in_the_unit_box_and_sufficiency_within_its_bound(case):
    obj, psi, t = case
    model = quietly(exact_wrench, obj, psi)
    assert np.all(np.isfinite(model.w)) and np.all(np.abs(model.w) <= 1.0 + 1e-9)
    forces = model.w[:, :2] if obj.wrench_dim == 3 else model.w[:, :3]
    np.testing.assert_allclose(np.linalg.norm(forces, axis=-1), 1.0, rtol=1e-9)
    epsilon = float(quietly(sufficiency, model.w, t))
    assert 0.0 <= epsilon <= sufficiency_bound(t, obj.wrench_dim) * (1 + 1e-12)


@given(object_contacts_task())
def test_gradients_equal_the_autodiff_derivatives_and_hessians_are_symmetric(case):
    obj, psi, t = case
    model = quietly(exact_wrench, obj, psi)
    rho = residual(model.w, t)
    gradient = sufficiency_gradient(model.G, rho)
    automatic = sufficiency(exact_wrench(obj, autodiff_array(psi)).w, t)  # faces chosen on the values
    expected = automatic.derivatives().reshape(psi.shape)
    np.testing.assert_allclose(gradient, expected, rtol=1e-7, atol=1e-9 * (1.0 + np.max(np.abs(expected))))
    hessian = sufficiency_hessian(model.G, model.H, rho).reshape(psi.size, psi.size)
    assert np.all(np.isfinite(hessian))
    np.testing.assert_allclose(hessian, hessian.T, rtol=0, atol=1e-12 * (1.0 + np.max(np.abs(hessian))))


@given(object_contacts_task(), st.sampled_from(sorted(COMPOSITIONS)))
def test_one_control_step_is_finite(case, variant):
    obj, psi, t = case
    parameters = EstimatorParameters(variant=variant)
    step = quietly(wrench_closure_step, obj, psi, t, parameters.gain, parameters.composition(), parameters.floor)
    assert np.all(np.isfinite(step.step)) and step.step.shape == psi.shape
    activations = np.array([np.asarray(a, dtype=float) for a in step.activations])
    assert np.all((activations >= 0) & (activations <= 1)) and math.isclose(activations.sum(), 1.0)


@given(object_contacts_task(max_contacts=3), st.sampled_from(sorted(COMPOSITIONS)))
def test_an_estimate_ends_with_finite_results(case, variant):
    obj, psi, t = case
    parameters = EstimatorParameters(variant=variant, max_steps=60, task_wrench=tuple(t))
    theta0 = psi[:, 0] if obj.coordinate_dim == 1 else psi
    result = quietly(estimate, obj, theta0, parameters)
    assert 1 <= int(result.steps) <= 60
    for values in (result.psi_final, result.epsilon, result.errors, result.activations):
        assert np.all(np.isfinite(values))
    assert 0.0 <= float(result.epsilon) <= sufficiency_bound(t, obj.wrench_dim) * (1 + 1e-12)
    record = result.record()
    assert all(0.0 <= theta < 2 * math.pi for theta in record["theta_final"])


@given(st.one_of(symmetric_polygon_vertices(), polygon_vertices(max_vertices=8)))
def test_the_symmetry_search_equals_the_exhaustive_one(vertices):
    polygon = build(ConvexPolygon, vertices)
    assume(polygon is not None)
    # (Within the tolerance of a symmetry, 1e-7 of the size, both may find a set of rotations
    # that is not a group: a square with a vertex moved by 1e-7 keeps its quarter turns but not
    # its half turn.)
    assert _polygon_symmetry(polygon._centered) == brute_force_polygon_symmetry(polygon._centered)


def test_the_symmetries_of_regular_polygons_and_of_the_catalog():
    from drake_grasp.geometry.catalog import catalog

    for obj in catalog():
        if isinstance(obj, ConvexPolygon):
            assert _polygon_symmetry(obj._centered) == brute_force_polygon_symmetry(obj._centered), obj.name
    for m in (3, 4, 7, 12):
        angles = 0.3 + 2 * math.pi * np.arange(m) / m
        polygon = ConvexPolygon(np.stack([np.cos(angles), np.sin(angles)], axis=-1))
        symmetry = polygon.symmetry
        assert (symmetry.rotation_order, symmetry.has_reflection) == (m, True)
        assert len(set(symmetry.face_permutations)) == 2 * m  # the dihedral group
        assert symmetry == brute_force_polygon_symmetry(polygon._centered)
