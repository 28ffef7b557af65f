"""Wrench models (Eq 6, 16, 18-19, 25, 29) and the grasp matrix SVD (Eq 7-9)."""

import numpy as np
import pytest

from drake_grasp.geometry.catalog import catalog, get_object
from drake_grasp.base.wrench import (
    PLANAR_WRENCH_ROWS,
    analyze_grasp_matrix,
    contact_wrench,
    exact_wrench,
    facet_wrench,
    first_harmonic_wrench,
    grasp_matrix,
)
from scalar_helpers import autodiff_array, derivatives, interior_angles, values


def test_svd_of_the_grasp_matrix_of_eq_7_reproduces_eq_8_and_9():
    W = np.array([
        [1, 0, -1, 0],
        [0, 0.707, 0, 0.707],
        [0, 0, 0, 0],
        [0, 0, 0, 0],
        [0, 0, 0, 0],
        [0, -0.707, 0, 0.707],
    ])
    analysis = analyze_grasp_matrix(W)
    np.testing.assert_allclose(analysis.singular_values, [1.414, 1.0, 1.0, 0.0], atol=1e-3)
    assert analysis.rank == 3
    null = analysis.null_space[:, 0]
    null = null / null[np.argmax(np.abs(null))]
    np.testing.assert_allclose(null, [1, 0, 1, 0], atol=1e-12)  # proportional to w1 + w3 (Eq 9)
    np.testing.assert_allclose(W @ analysis.null_space, 0, atol=1e-12)
    # The span: -f_x, f_y and m_z, nothing in f_z, m_x, m_y (Eq 8's U).
    np.testing.assert_allclose(analysis.span[[2, 3, 4]], 0, atol=1e-12)
    np.testing.assert_allclose(np.abs(analysis.span[0]), [1, 0, 0], atol=1e-12)


def test_grasp_matrix_of_two_opposed_square_contacts_has_a_null_space():
    square = get_object("square")
    w = exact_wrench(square, np.array([[0.0], [np.pi]])).w
    analysis = analyze_grasp_matrix(grasp_matrix(w))
    assert analysis.rank == 1
    np.testing.assert_allclose(np.abs(analysis.null_space[:, 0]), [2**-0.5, 2**-0.5])
    analysis = analyze_grasp_matrix(grasp_matrix(exact_wrench(square, np.array([[0.0], [1.6]])).w))
    assert analysis.null_space.shape[1] == 0


def test_exact_wrench_is_eq_6_at_the_ray_cast_contact(rng):
    for obj in catalog():
        theta = rng.uniform(0, 2 * np.pi, size=(50, 3))
        model = exact_wrench(obj, theta[..., None])
        eq6 = contact_wrench(obj.contact_point(theta), obj.inward_normal(theta), obj.centroid,
                             obj.moment_arm)
        np.testing.assert_allclose(model.w, eq6, atol=1e-14)


@pytest.mark.parametrize("name", ["square", "irregular_pentagon", "trapezoid", "circle"])
def test_exact_wrench_jacobians_equal_autodiff(name, rng):
    obj = get_object(name)
    theta = interior_angles(obj, rng, 4)
    psi = autodiff_array(theta[:, None])
    model_ad = exact_wrench(obj, psi)
    model = exact_wrench(obj, theta[:, None])
    d_w = derivatives(model_ad.w, 4)  # (n, m, 4)
    d_G = derivatives(model_ad.G, 4)
    for i in range(4):
        np.testing.assert_allclose(model.G[i, :, 0], d_w[i, :, i], atol=1e-12)
        np.testing.assert_allclose(model.H[i, :, 0, 0], d_G[i, :, 0, i], atol=1e-12)
        others = [j for j in range(4) if j != i]
        np.testing.assert_allclose(d_w[i][:, others], 0)
    np.testing.assert_allclose(values(model_ad.w), model.w)


def test_first_harmonic_model_jacobians_are_eq_18_and_19(rng):
    psi = np.stack([rng.uniform(0, 2 * np.pi, 5), rng.uniform(-1.5, 1.5, 5)], axis=-1)
    model = first_harmonic_wrench(psi)
    theta, phi = psi[:, 0], psi[:, 1]
    eq18 = np.stack([np.sin(theta) * np.cos(phi), -np.cos(theta) * np.cos(phi)] + [0 * theta] * 4, -1)
    eq19 = np.stack([np.cos(theta) * np.sin(phi), np.sin(theta) * np.sin(phi), -np.cos(phi)]
                    + [0 * theta] * 3, -1)
    np.testing.assert_allclose(model.G[..., 0], eq18)
    np.testing.assert_allclose(model.G[..., 1], eq19)
    ad = first_harmonic_wrench(autodiff_array(psi))
    d_w = derivatives(ad.w, 10).reshape(5, 6, 5, 2)
    d_G = derivatives(ad.G, 10).reshape(5, 6, 2, 5, 2)
    for i in range(5):
        np.testing.assert_allclose(d_w[i, :, i, :], model.G[i], atol=1e-12)
        np.testing.assert_allclose(d_G[i, :, :, i, :], model.H[i], atol=1e-12)


def test_planar_first_harmonic_model_is_the_spatial_one_at_zero_elevation(rng):
    theta = rng.uniform(0, 2 * np.pi, (7, 3))
    planar = first_harmonic_wrench(theta[..., None])
    spatial = first_harmonic_wrench(np.stack([theta, 0 * theta], -1))
    rows = list(PLANAR_WRENCH_ROWS)
    np.testing.assert_array_equal(planar.w, spatial.w[..., rows])
    np.testing.assert_array_equal(planar.G[..., 0], spatial.G[..., rows, 0])
    np.testing.assert_array_equal(planar.H[..., 0, 0], spatial.H[..., rows, 0, 0])
    np.testing.assert_allclose(spatial.w[..., [2, 3, 4]], 0)


def test_facet_model_moment_is_r_cross_f_with_the_corrected_eq_29_sign(rng):
    theta0, phi0 = rng.uniform(0, 2 * np.pi), rng.uniform(-1, 1)
    r_theta, r_phi, r0, arm = 0.3, -0.2, 0.7, 1.5
    w, G_r = facet_wrench(np.array([theta0]), np.array([r_theta]), arm, np.array([phi0]),
                          np.array([r_phi]))
    f = -np.array([np.cos(theta0) * np.cos(phi0), np.sin(theta0) * np.cos(phi0), np.sin(phi0)])
    theta_hat = np.array([-np.sin(theta0), np.cos(theta0), 0])
    phi_hat = np.array([-np.sin(phi0) * np.cos(theta0), -np.sin(phi0) * np.sin(theta0), np.cos(phi0)])
    point = -r0 * f + r_theta * theta_hat + r_phi * phi_hat
    np.testing.assert_allclose(w[0], np.concatenate([f, np.cross(point, f) / arm]), atol=1e-14)
    printed_eq29 = np.array([0, 0, 0, -np.sin(theta0), np.cos(theta0), 0]) / arm
    np.testing.assert_allclose(G_r[0, :, 1], -printed_eq29, atol=1e-15)
    # Planar restriction: phi0 = 0, r_phi = 0 gives rows (f_x, f_y, m_z).
    planar, _ = facet_wrench(np.array([theta0]), np.array([r_theta]), arm)
    spatial, _ = facet_wrench(np.array([theta0]), np.array([r_theta]), arm, np.array([0.0]),
                              np.array([0.0]))
    np.testing.assert_allclose(planar, spatial[:, list(PLANAR_WRENCH_ROWS)], atol=1e-15)
