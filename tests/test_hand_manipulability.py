"""The manipulability index (Eq 38-39) and the max-manipulability model (Fig 11)."""

import numpy as np
import pytest

from pydrake.autodiffutils import ExtractGradient, InitializeAutoDiff

from drake_grasp.hand.kinematics import DigitKinematics
from drake_grasp.hand.manipulability import (
    MaxManipulabilityModel, build_max_manipulability_model, load_or_build_max_manipulability_model,
    manipulability_index, model_key)
from drake_grasp.hand.parameters import ManipulabilityModelParameters, default_parameters


@pytest.fixture(scope="module")
def digits():
    hand = default_parameters().hand
    return {"finger": DigitKinematics.from_finger_parameters(hand.finger),
            "thumb": DigitKinematics.from_thumb_parameters(hand.thumb)}


@pytest.fixture(scope="module")
def models(digits, tmp_path_factory):
    directory = tmp_path_factory.mktemp("cache")
    return {kind: load_or_build_max_manipulability_model(digit, directory=directory)
            for kind, digit in digits.items()}


def test_index_is_the_product_of_singular_values():
    J = np.random.default_rng(1).normal(size=(6, 3, 4))
    expected = np.prod(np.linalg.svd(J, compute_uv=False), axis=-1)
    np.testing.assert_allclose(manipulability_index(J), expected, rtol=1e-10)
    # Rank-deficient: zero.
    J_singular = np.array([[1.0, 2, 3, 4], [2.0, 4, 6, 8], [0, 0, 1.0, 0]])
    assert manipulability_index(J_singular) == pytest.approx(0.0, abs=1e-7)


def test_index_is_scalar_generic(digits):
    digit = digits["finger"]
    theta = np.array([0.1, 0.3, 0.6, 0.4])
    m_ad = manipulability_index(digit.jacobian(InitializeAutoDiff(theta).ravel()))
    step = 1e-6
    numeric = [(manipulability_index(digit.jacobian(theta + step * e))
                - manipulability_index(digit.jacobian(theta - step * e))) / (2 * step) for e in np.eye(4)]
    np.testing.assert_allclose(ExtractGradient(np.array([m_ad])).ravel(), numeric, rtol=1e-6, atol=1e-12)
    # The index does not depend on the abduction (Section 3.2.2, medial plane).
    assert abs(ExtractGradient(np.array([m_ad]))[0, 0]) < 1e-14


@pytest.mark.parametrize("kind", ["finger", "thumb"])
def test_stored_configurations_reach_their_cells_with_the_stored_index(kind, digits, models):
    digit, model = digits[kind], models[kind]
    filled = np.argwhere(np.isfinite(model.index))
    assert len(filled) > 500
    rng = np.random.default_rng(2)
    for i, j in filled[rng.choice(len(filled), 200, replace=False)]:
        theta = np.array([0.0, *model.configuration[i, j]])
        p = digit.forward_kinematics(theta)
        assert tuple(model.cell_of(p[1], p[2])) == (i, j)
        assert manipulability_index(digit.jacobian(theta)) == pytest.approx(model.index[i, j], rel=1e-9)
        assert np.all(theta >= np.array(digit.lower_limits) - 1e-12)
        assert np.all(theta <= np.array(digit.upper_limits) + 1e-12)


@pytest.mark.parametrize("kind", ["finger", "thumb"])
def test_stored_index_is_the_cell_maximum(kind, digits, models):
    # Random configurations never beat the stored maximum of their cell by
    # more than the variation of the index across one enumeration step.
    digit, model = digits[kind], models[kind]
    rng = np.random.default_rng(4)
    theta = rng.uniform(digit.lower_limits, digit.upper_limits, (5000, 4))
    theta[:, 0] = 0.0
    p = digit.forward_kinematics(theta)
    m = manipulability_index(digit.jacobian(theta))
    i, j = model.cell_of(p[:, 1], p[:, 2])
    stored = model.index[i, j]
    assert np.all(np.isfinite(stored))
    assert np.mean(m <= stored + 1e-12) > 0.97
    assert np.all(m <= stored * 1.15 + 1e-9)


def test_smoothed_gradient_equals_finite_differences_and_autodiff(models):
    model = models["finger"]
    rng = np.random.default_rng(5)
    ys, rhos = model.cell_centers()
    filled = np.argwhere(np.isfinite(model.index))
    for i, j in filled[rng.choice(len(filled), 20, replace=False)]:
        y, rho = ys[i] + rng.uniform(-0.001, 0.001), rhos[j] + rng.uniform(-0.001, 0.001)
        m, dy, dr = model.value_and_gradient(y, rho)
        h = 1e-7
        fd_y = (model.value_and_gradient(y + h, rho)[0] - model.value_and_gradient(y - h, rho)[0]) / (2 * h)
        fd_r = (model.value_and_gradient(y, rho + h)[0] - model.value_and_gradient(y, rho - h)[0]) / (2 * h)
        np.testing.assert_allclose([dy, dr], [fd_y, fd_r], rtol=1e-5, atol=1e-9)
        point = InitializeAutoDiff(np.array([y, rho])).ravel()
        value = model.value_generic(point[0], point[1])
        assert value.value() == pytest.approx(float(m), rel=1e-12, abs=1e-15)
        np.testing.assert_allclose(value.derivatives(), [dy, dr], rtol=1e-9, atol=1e-13)


def test_smoothed_field_follows_the_tabulated_maximum(models):
    model = models["thumb"]
    ys, rhos = model.cell_centers()
    Y, R = np.meshgrid(ys, rhos, indexing="ij")
    smooth = model.value_and_gradient(Y, R)[0]
    filled = np.isfinite(model.index)
    correlation = np.corrcoef(smooth[filled], model.index[filled])[0, 1]
    assert correlation > 0.95
    # Far outside the workspace the field is zero.
    assert model.value_and_gradient(1.0, 1.0)[0] == 0.0


def test_spatial_gradient_equals_finite_differences(models, digits):
    model = models["finger"]
    digit = digits["finger"]
    p = digit.forward_kinematics(np.array([0.3, 0.3, 0.8, 0.5]))  # in the abduction taper
    m, gradient = model.spatial_value_and_gradient(p)
    h = 1e-7
    numeric = [(model.spatial_value_and_gradient(p + h * e)[0] - model.spatial_value_and_gradient(p - h * e)[0])
               / (2 * h) for e in np.eye(3)]
    np.testing.assert_allclose(gradient, numeric, rtol=1e-5, atol=1e-10)
    assert m > 0


def test_cache_is_keyed_by_the_inputs(digits, tmp_path):
    digit = digits["thumb"]
    coarse = ManipulabilityModelParameters(angle_step=np.radians(4.0))
    first = load_or_build_max_manipulability_model(digit, coarse, tmp_path)
    files = list(tmp_path.glob("*.npz"))
    assert len(files) == 1
    again = load_or_build_max_manipulability_model(digit, coarse, tmp_path)
    np.testing.assert_array_equal(first.index, again.index)
    assert model_key(digit, coarse) != model_key(digit, ManipulabilityModelParameters(angle_step=np.radians(3.0)))
    assert model_key(digit, coarse) != model_key(digits["finger"], coarse)
    loaded = MaxManipulabilityModel.load(files[0])
    np.testing.assert_array_equal(loaded.control, first.control)
