"""The closed loop: Jacobians of one control step of the estimator Diagram (ToAutoDiffXd, ToSymbolic)."""

import math

import numpy as np
import pytest

from drake_grasp.model.composition import LuceComposition
from drake_grasp.model.behaviours import wrench_closure_step
from drake_grasp.claims import closed_loop as cl
from drake_grasp.model.estimation_types import EstimatorParameters
from drake_grasp.estimator.loop import estimate
from drake_grasp.geometry.catalog import get_object
from claims_helpers import full_analysis
from scalar_helpers import SYMBOLIC_FLAG_NOISE, central_differences

pytestmark = SYMBOLIC_FLAG_NOISE


@pytest.fixture(scope="module")
def square_grasp():
    square = get_object("square")
    result = estimate(square, np.array([0.3, 2.0, 4.1]))
    return square, result.psi_final.reshape(-1)


def test_one_update_of_the_diagram_is_one_control_step_of_the_core(square_grasp):
    square, psi = square_grasp
    parameters = EstimatorParameters()
    step = cl.ClosedLoopMap(square, psi, parameters)
    point = psi + np.array([0.01, -0.02, 0.015])
    value, _ = step(point)
    core = wrench_closure_step(square, point[:, None], np.zeros(3), parameters.gain, LuceComposition(),
                               parameters.floor)
    np.testing.assert_allclose(value, point + core.step[:, 0], atol=1e-14)


def test_autodiff_jacobian_equals_finite_differences_and_the_symbolic_jacobian(square_grasp):
    square, psi = square_grasp
    step = cl.ClosedLoopMap(square, psi, EstimatorParameters(floor=1e-12))
    _, jacobian = step.jacobian(psi)
    numeric = central_differences(lambda x: step(x)[0], psi, h=1e-6)
    np.testing.assert_allclose(jacobian, numeric, atol=1e-6)
    np.testing.assert_allclose(step.symbolic_jacobian(psi), jacobian, atol=1e-10)


def test_continuum_tangent_is_orthogonal_to_the_moment_direction(square_grasp):
    square, psi = square_grasp
    tangent = cl.continuum_tangent(square, psi)
    faces = square.face_index(np.mod(psi, 2 * math.pi))
    normal = square.face_distances[faces] / np.cos(psi - square.face_normal_angles[faces]) ** 2
    assert tangent.shape == (3, 2)
    np.testing.assert_allclose(tangent.T @ normal, 0.0, atol=1e-12)
    np.testing.assert_allclose(tangent.T @ tangent, np.eye(2), atol=1e-12)
    circle = cl.continuum_tangent(get_object("circle"), np.array([0.1, 2.0, 4.0]))
    np.testing.assert_allclose(circle[:, 0], 1 / math.sqrt(3))


def test_classification_thresholds():
    assert cl._classify(np.array([0.5, 0.9]))[0] == "stable"
    assert cl._classify(np.array([1.0, 0.3]))[0] == "marginal"
    assert cl._classify(np.array([1.0 + 1e-4, 0.3]))[0] == "unstable"
    assert cl._classify(np.array([np.exp(0.5j), 0.2]))[0] == "marginal"


def test_rotating_all_contacts_of_the_circle_is_a_unit_eigenvalue():
    equilibrium = cl.analyze_equilibrium(get_object("circle"), 2, cl.seed_for("circle", 2))
    assert abs(equilibrium.spectral_radius - 1.0) < 1e-9
    assert equilibrium.classification == "marginal"
    assert equilibrium.continuum_alignment > 0.999
    assert equilibrium.symbolic_difference is None  # a frozen facet would be another map


def test_catalog_rows_cover_every_object_and_contact_count():
    rows = full_analysis().closed_loop
    assert len(rows) == 30
    assert {(r["object"], r["contacts"]) for r in rows} == {
        (name, n) for name in {r["object"] for r in rows} for n in (2, 3, 4)}
    for row in rows:
        assert row["classification"] in ("stable", "marginal", "unstable")
        if row["symbolic_difference"] is not None:
            assert row["symbolic_difference"] < 1e-9
        radius = row["spectral_radius"]
        assert (row["classification"] == "stable") == (radius < 1 - cl.UNIT_TOLERANCE)
        # Every polygon grasp: the slowest mode lies in the moment-closure continuum.
        if row["object"] != "circle":
            assert row["continuum_dimension"] == row["contacts"] - 1
            assert row["continuum_alignment"] > 0.99
