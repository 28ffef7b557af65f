"""Spatial wrench models: the exact 6-D model (Eq 6), the first-harmonic model (Eq 16, 18-19)
and the facet model (Eq 25, 29) against AutoDiffXd and symbolic derivatives, and their
restriction to the plane (phi = 0, rows f_x, f_y, m_z)."""

import numpy as np
import pytest
from pydrake.symbolic import Jacobian

from drake_grasp.geometry.catalog import get_object, get_solid, solid_names
from drake_grasp.base.wrench import (
    PLANAR_WRENCH_ROWS,
    contact_wrench,
    exact_wrench,
    facet_model_wrench,
    facet_surface_coordinate,
    facet_surface_coordinates,
    facet_wrench,
    first_harmonic_wrench,
)
from scalar_helpers import (
    SYMBOLIC_FLAG_NOISE,
    autodiff_array,
    derivatives,
    planar_twin,
    random_spatial_psi,
    symbolic_array,
    values,
)

ROWS = list(PLANAR_WRENCH_ROWS)


def _random_psi(rng, n):
    return random_spatial_psi(rng, n, elevation=0.95)


@pytest.mark.parametrize("name", solid_names())
def test_exact_wrench_is_eq_6_at_the_ray_cast_contact(name, rng):
    solid = get_solid(name)
    psi = _random_psi(rng, 150).reshape(50, 3, 2)
    psi[::2, :, 0] += np.pi  # half of them written past the pole
    psi[::2, :, 1] = np.pi - psi[::2, :, 1]
    model = exact_wrench(solid, psi)
    eq6 = contact_wrench(solid.contact_point(psi), solid.inward_normal(psi), solid.centroid, solid.moment_arm)
    np.testing.assert_allclose(model.w, eq6, atol=1e-13)
    assert np.all(np.abs(model.w) <= 1 + 1e-12)  # normalized wrenches (docs/design.md)


@pytest.mark.parametrize("name", ["cube", "octahedron", "prism_irregular_pentagon", "prism_circle", "sphere",
                                  "regular_tetrahedron"])
def test_exact_wrench_jacobians_equal_autodiff(name, rng):
    solid = get_solid(name)
    n = 4
    psi = _random_psi(rng, n)
    if name == "prism_circle":  # two on the curved side, two on the caps
        psi[:2, 1] = [0.2, -0.3]
        psi[2:, 1] = [1.2, -1.3]
    psi[1] = psi[1, 0] + np.pi, np.pi - psi[1, 1]  # written past the pole
    model = exact_wrench(solid, psi)
    model_ad = exact_wrench(solid, autodiff_array(psi))
    d_w = derivatives(model_ad.w, 2 * n).reshape(n, 6, n, 2)
    d_G = derivatives(model_ad.G, 2 * n).reshape(n, 6, 2, n, 2)
    np.testing.assert_allclose(values(model_ad.w), model.w, atol=1e-15)
    for i in range(n):
        np.testing.assert_allclose(model.G[i], d_w[i, :, i, :], atol=1e-12)
        np.testing.assert_allclose(model.H[i], d_G[i, :, :, i, :], atol=1e-12)
        others = [j for j in range(n) if j != i]
        np.testing.assert_allclose(d_w[i][:, others], 0)


@SYMBOLIC_FLAG_NOISE
def test_first_harmonic_jacobians_equal_the_symbolic_derivatives_eq_18_19(rng):
    psi_sym, variables = symbolic_array("psi", (3, 2))
    model = first_harmonic_wrench(psi_sym)
    psi = _random_psi(rng, 3)
    env = dict(zip(variables, psi.ravel()))
    exact = first_harmonic_wrench(psi)
    for i in range(3):
        jac = Jacobian(model.w[i], variables[2 * i:2 * i + 2])
        np.testing.assert_allclose(np.vectorize(lambda e: e.Evaluate(env))(jac), exact.G[i], atol=1e-14)
        theta, phi = psi[i]
        eq18 = [np.sin(theta) * np.cos(phi), -np.cos(theta) * np.cos(phi), 0, 0, 0, 0]
        eq19 = [np.cos(theta) * np.sin(phi), np.sin(theta) * np.sin(phi), -np.cos(phi), 0, 0, 0]
        np.testing.assert_allclose(exact.G[i, :, 0], eq18, atol=1e-15)  # Eq 18 as printed
        np.testing.assert_allclose(exact.G[i, :, 1], eq19, atol=1e-15)  # Eq 19 as printed


@SYMBOLIC_FLAG_NOISE
@pytest.mark.parametrize("name", ["octahedron", "box"])
def test_facet_model_derivatives_equal_the_symbolic_ones(name, rng):
    solid = get_solid(name)
    psi = _random_psi(rng, 2)
    psi_sym, variables = symbolic_array("psi", (2, 2))
    env = dict(zip(variables, psi.ravel()))
    model_sym = facet_model_wrench(solid, psi_sym, reference=psi)
    model = facet_model_wrench(solid, psi)
    evaluate = np.vectorize(lambda e: e.Evaluate(env))
    np.testing.assert_allclose(evaluate(model_sym.w), model.w, atol=1e-14)
    for i in range(2):
        own = variables[2 * i:2 * i + 2]
        jac = Jacobian(model_sym.w[i], own)
        np.testing.assert_allclose(evaluate(jac), model.G[i], atol=1e-12)
        for a in range(2):
            second = Jacobian(model_sym.G[i, :, a], own)
            np.testing.assert_allclose(evaluate(second), model.H[i, :, a, :], atol=1e-11)


def test_surface_coordinates_reconstruct_the_contact_point(rng):
    solid = get_solid("octahedron")  # every facet tilted (phi0 = +-35.3 deg)
    psi = _random_psi(rng, 100)
    faces, theta0, phi0, r0 = solid.faces_and_perpendiculars(psi)
    r, J, K = facet_surface_coordinates(psi, theta0, phi0, r0)
    n_hat = solid.face_normals[faces]
    theta_hat = np.stack([-np.sin(theta0), np.cos(theta0), 0 * theta0], -1)
    phi_hat = np.cross(n_hat, theta_hat)
    point = r0[:, None] * n_hat + r[:, :1] * theta_hat + r[:, 1:] * phi_hat
    np.testing.assert_allclose(point, solid.contact_point(psi) - solid.centroid, atol=1e-13)
    # J and K by central differences.
    h = 1e-6
    for a in range(2):
        step = np.zeros(2)
        step[a] = h
        plus = facet_surface_coordinates(psi + step, theta0, phi0, r0)
        minus = facet_surface_coordinates(psi - step, theta0, phi0, r0)
        np.testing.assert_allclose((plus[0] - minus[0]) / (2 * h), J[..., a], atol=1e-8)
        np.testing.assert_allclose((plus[1] - minus[1]) / (2 * h), K[..., a], atol=1e-7)


def test_facet_model_sign_of_eq_29_against_autodiff_of_r_cross_f(rng):
    solid = get_solid("octahedron")
    psi = _random_psi(rng, 1)
    _, theta0, phi0, r0 = solid.faces_and_perpendiculars(psi)
    r = facet_surface_coordinates(psi, theta0, phi0, r0)[0]
    r_ad = autodiff_array(r)
    w_ad, G_r = facet_wrench(theta0, r_ad[:, 0], 1.0, phi0, r_ad[:, 1])
    np.testing.assert_allclose(derivatives(w_ad, 2)[0], values(G_r[0]), atol=1e-15)
    printed_eq29 = np.array([0, 0, 0, -np.sin(theta0[0]), np.cos(theta0[0]), 0])
    np.testing.assert_allclose(derivatives(w_ad, 2)[0][:, 1], -printed_eq29, atol=1e-15)


# ----------------------------------------------------------------------------
# The planar restriction: phi = 0 and the rows (f_x, f_y, m_z).


def test_surface_coordinates_at_zero_elevation_are_the_planar_ones(rng):
    theta = rng.uniform(0, 2 * np.pi, 20)
    theta0 = theta + rng.uniform(-1.2, 1.2, 20)
    r0 = rng.uniform(0.02, 0.05, 20)
    r, J, K = facet_surface_coordinates(np.stack([theta, 0 * theta], -1), theta0, 0 * theta0, r0)
    planar_r, planar_dr, planar_d2r = facet_surface_coordinate(theta, theta0, r0)
    np.testing.assert_allclose(r[:, 0], planar_r, atol=1e-15)
    np.testing.assert_allclose(J[:, 0, 0], planar_dr, rtol=1e-13)
    np.testing.assert_allclose(K[:, 0, 0, 0], planar_d2r, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(r[:, 1], 0, atol=1e-15)
    np.testing.assert_allclose(J[:, 1, 0], 0, atol=1e-15)  # r_phi does not move with theta
    np.testing.assert_allclose(J[:, 0, 1], 0, atol=1e-15)  # nor r_theta with phi, at phi = 0


@pytest.mark.parametrize("name", ["square", "irregular_hexagon", "trapezoid", "circle"])
def test_exact_and_facet_models_at_zero_elevation_are_the_planar_ones(name, rng):
    prism = get_solid(f"prism_{name}")
    twin = planar_twin(prism) if name != "circle" else get_object("circle")
    assert twin.moment_arm == prism.moment_arm
    theta = rng.uniform(0, 2 * np.pi, (30, 3))
    psi = np.stack([theta, 0 * theta], -1)
    for spatial, planar in ((exact_wrench(prism, psi), exact_wrench(twin, theta[..., None])),
                            (facet_model_wrench(prism, psi), facet_model_wrench(twin, theta[..., None]))):
        np.testing.assert_allclose(spatial.w[..., ROWS], planar.w, atol=1e-15)
        np.testing.assert_allclose(spatial.w[..., [2, 3, 4]], 0, atol=1e-15)
        np.testing.assert_allclose(spatial.G[..., ROWS, 0], planar.G[..., 0], rtol=1e-13, atol=1e-15)
        np.testing.assert_allclose(spatial.H[..., ROWS, 0, 0], planar.H[..., 0, 0], rtol=1e-12, atol=1e-14)


@SYMBOLIC_FLAG_NOISE
@pytest.mark.parametrize("name, psi", [("prism_circle", [[0.4, 0.2], [2.0, -1.2]]),
                                       ("sphere", [[0.4, 0.2], [2.0, -1.2]])])
def test_exact_wrench_of_curved_solids_equals_the_symbolic_derivatives(name, psi):
    solid = get_solid(name)
    psi = np.array(psi)
    psi_sym, variables = symbolic_array("psi", (2, 2))
    env = dict(zip(variables, psi.ravel()))
    evaluate = np.vectorize(lambda e: e.Evaluate(env) if hasattr(e, "Evaluate") else float(e))
    model_sym = exact_wrench(solid, psi_sym, reference=psi)
    model = exact_wrench(solid, psi)
    np.testing.assert_allclose(evaluate(model_sym.w), model.w, atol=1e-14)
    for i in range(2):
        own = variables[2 * i:2 * i + 2]
        np.testing.assert_allclose(evaluate(Jacobian(model_sym.w[i], own)), model.G[i], atol=1e-12)
        for a in range(2):
            np.testing.assert_allclose(evaluate(Jacobian(model_sym.G[i, :, a], own)), model.H[i, :, a, :],
                                       atol=1e-11)
