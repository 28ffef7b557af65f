"""Behaviours in space: the force-closure phi regulator (Eq 23-24), the moment-closure
minimizers and targets on a facet (Eq 25-31), AutoDiffXd and symbolic evaluation, and the
planar restriction (phi = 0, rows f_x, f_y, m_z) of force closure, moment closure, one
control step and a whole estimate."""

import math

import numpy as np
import pytest

from drake_grasp.model.behaviours import (
    facet_minimizers,
    force_closure,
    force_closure_coefficients,
    moment_closure,
    spatial_moment_closure,
    wrench_closure_step,
)
from drake_grasp.model.regulators import metric_quadratic_regulator_gradient, quadratic_regulator_gradient
from drake_grasp.model.estimation_types import EstimatorParameters
from drake_grasp.estimator.loop import estimate
from drake_grasp.geometry.catalog import get_object, get_solid
from drake_grasp.model.sufficiency import residual, sufficiency
from drake_grasp.base.wrench import (
    PLANAR_WRENCH_ROWS,
    exact_wrench,
    facet_model_wrench,
    facet_surface_coordinates,
    facet_wrench,
    first_harmonic_wrench,
)
from scalar_helpers import (
    SYMBOLIC_FLAG_NOISE,
    autodiff_array,
    central_differences,
    derivatives,
    planar_twin,
    random_spatial_psi,
    symbolic_array,
    values,
)

ROWS = list(PLANAR_WRENCH_ROWS)


def _random_psi(rng, n, elevation=0.9):
    return random_spatial_psi(rng, n, elevation)


def _wrap(x):
    return np.angle(np.exp(1j * np.asarray(x)))


# ----------------------------------------------------------------------------
# Force closure along phi (Eq 23-24).


def _independent_phi_minimizer(psi, t, k):
    """The minimizer of Eq 17 along phi_k, derived without A and B.

    With the others fixed, eps = |rho_k + u_k / n|^2 + |t_m|^2 with
    rho_k = t_f + (1/n) sum_{i!=k} u_i and u_k = cos(phi) e1 + sin(phi) e3 on the great
    circle through the pole at azimuth theta_k: the minimum is at
    (cos phi*, sin phi*) = -(rho_k . e1, rho_k . e3) / norm.
    """
    n = len(psi)
    u = -first_harmonic_wrench(psi).w[:, :3]
    rho = t[:3] + (u.sum(axis=0) - u[k]) / n
    e1 = np.array([np.cos(psi[k, 0]), np.sin(psi[k, 0]), 0.0])
    return math.atan2(-rho[2], -(rho @ e1)), rho, e1


@pytest.mark.parametrize("n", [2, 3, 4])
def test_phi_regulator_target_is_the_minimum_along_phi(n, rng):
    for _ in range(5):
        psi = _random_psi(rng, n)
        t = np.concatenate([rng.uniform(-0.3, 0.3, 3), rng.uniform(-0.2, 0.2, 3)])
        out = force_closure(psi, t)
        eps = lambda p: sufficiency(first_harmonic_wrench(p).w, t)
        assert out.error == pytest.approx(eps(psi[None])[0])
        for k in range(n):
            phi_star, rho, e1 = _independent_phi_minimizer(psi, t, k)
            assert _wrap(out.target[k, 1] - phi_star) == pytest.approx(0, abs=1e-12)
            at_target = psi.copy()
            at_target[k, 1] = phi_star
            assert out.minimum[k, 1] == pytest.approx(eps(at_target[None])[0], abs=1e-14)
            # Eq 23 corrected: amplitude (A^2 + B^2)^(1/2) = (2/n) |(rho . e1, rho . e3)|.
            excess = out.excess[k, 1]
            amplitude = 2 / n * math.hypot(rho @ e1, rho[2])
            assert excess == pytest.approx(amplitude * (1 - math.cos(out.delta[k, 1])), abs=1e-14)
            # Eq 24: the slope of the quadratic regulator.
            assert out.gradient[k, 1] == pytest.approx(2 * excess / out.delta[k, 1], rel=1e-12, abs=1e-15)


def test_phi_regulator_descends_the_force_closure_metric(rng):
    psi = _random_psi(rng, 3)
    t = np.zeros(6)
    out = force_closure(psi, t)
    model = first_harmonic_wrench(autodiff_array(psi))
    true = derivatives(sufficiency(model.w, t), 6).reshape(3, 2)
    assert np.all(np.sign(out.gradient) == np.sign(true))


def test_printed_eq_23_coefficients_are_wrong_and_the_corrected_ones_hold(rng):
    n = 3
    psi = _random_psi(rng, n)
    t = np.array([0.2, -0.1, 0.15, 0.0, 0.0, 0.1])
    out = force_closure(psi, t)
    theta, phi = psi[:, 0], psi[:, 1]
    for k in range(n):
        others = [i for i in range(n) if i != k]
        corrected_a = 2 / n * (t[2] + np.sum(np.sin(phi[others])) / n)
        corrected_b = -2 / n * (t[0] * np.cos(theta[k]) + t[1] * np.sin(theta[k])
                                + np.sum(np.cos(theta[others] - theta[k]) * np.cos(phi[others])) / n)
        # The corrected phi* = -atan2(A, B) is the regulator's target.
        assert _wrap(out.target[k, 1] + math.atan2(corrected_a, corrected_b)) == pytest.approx(0, abs=1e-12)
        printed_a = 2 / n * (t[5] + np.sum(np.sin(phi[others])))
        printed_b = -2 / n * (t[0] + t[1] + np.sum(np.cos(theta[others] - theta[k]) * np.cos(phi[others])))
        printed_phi = -math.atan(printed_a / printed_b)
        # Neither branch of the printed phi* is the minimum (it is off by more than 0.01 rad).
        gap = min(abs(_wrap(printed_phi - out.target[k, 1])), abs(_wrap(printed_phi + math.pi - out.target[k, 1])))
        assert gap > 1e-2
    # With t = 0 the missing 1/n cancels in A/B: the printed phi* is then right up to its quadrant.
    out = force_closure(psi, np.zeros(6))
    for k in range(n):
        others = [i for i in range(n) if i != k]
        printed_phi = -math.atan(np.sum(np.sin(phi[others]))
                                 / -np.sum(np.cos(theta[others] - theta[k]) * np.cos(phi[others])))
        assert _wrap(2 * (printed_phi - out.target[k, 1])) == pytest.approx(0, abs=1e-12)


def test_eq_20_coefficients_in_space_are_right_as_printed(rng):
    n = 4
    psi = _random_psi(rng, n)
    t = np.array([0.1, -0.2, 0.05, 0, 0, 0])
    A, B = force_closure_coefficients(psi, t)
    theta, phi = psi[:, 0], psi[:, 1]
    for k in range(n):
        others = [i for i in range(n) if i != k]
        printed_a = 2 / n * (t[1] + np.sum(np.sin(theta[others]) * np.cos(phi[others])) / n) * np.cos(phi[k])
        printed_b = -2 / n * (t[0] + np.sum(np.cos(theta[others]) * np.cos(phi[others])) / n) * np.cos(phi[k])
        assert A[k] == pytest.approx(printed_a, abs=1e-15)
        assert B[k] == pytest.approx(printed_b, abs=1e-15)


# ----------------------------------------------------------------------------
# Moment closure on a facet (Eq 25-31).


def _facet_state(solid, psi, t):
    _, theta0, phi0, r0 = solid.faces_and_perpendiculars(psi)
    r, J, _ = facet_surface_coordinates(psi, theta0, phi0, r0)
    w, G_r = facet_wrench(theta0, r[:, 0], solid.moment_arm, phi0, r[:, 1])
    return theta0, phi0, r0, r, w, G_r, residual(w, t)


@pytest.mark.parametrize("name", ["octahedron", "regular_tetrahedron", "box"])
def test_facet_minimizers_are_the_joint_least_squares_minimum(name, rng):
    solid = get_solid(name)
    n = 3
    psi = _random_psi(rng, n)
    t = np.array([0, 0, 0, 0.05, -0.1, 0.08])
    theta0, phi0, r0, r, w, G_r, rho = _facet_state(solid, psi, t)
    r_star, excess = facet_minimizers(r, G_r, rho)
    for k in range(n):
        # eps(r_k + s) = |rho - (1/n) G_k s|^2: least squares over s (both coordinates).
        step, *_ = np.linalg.lstsq(G_r[k] / n, rho, rcond=None)
        np.testing.assert_allclose(r_star[k], r[k] + step, atol=1e-12)
        best = rho - G_r[k] @ step / n
        assert excess[k].sum() == pytest.approx(rho @ rho - best @ best, abs=1e-14)
        assert np.all(excess[k] >= 0)
    # The metric is isotropic in (r_theta, r_phi): orthogonal Jacobians of equal norm.
    np.testing.assert_allclose(np.einsum("kma,kmb->kab", G_r, G_r),
                               np.broadcast_to(np.eye(2) / solid.moment_arm**2, (n, 2, 2)), atol=1e-9)


def test_printed_eq_27_r_theta_holds_and_printed_eq_30_r_phi_has_a_wrong_sign(rng):
    solid = get_solid("octahedron")
    n = 3
    psi = _random_psi(rng, n)
    t = np.array([0, 0, 0, 0.05, -0.1, 0.08])
    _, theta0, phi0, r0 = solid.faces_and_perpendiculars(psi)
    r = facet_surface_coordinates(psi, theta0, phi0, r0)[0]
    # The paper's unnormalized moments: L = 1.
    w, G_r = facet_wrench(theta0, r[:, 0], 1.0, phi0, r[:, 1])
    r_star, _ = facet_minimizers(r, G_r, residual(w, t))
    c0, s0, cp, sp = np.cos(theta0), np.sin(theta0), np.cos(phi0), np.sin(phi0)
    rt, rp = r[:, 0], r[:, 1]
    for k in range(n):
        o = [i for i in range(n) if i != k]
        sum_x = np.sum(rt[o] * sp[o] * c0[o] - rp[o] * s0[o])
        sum_y = np.sum(rt[o] * sp[o] * s0[o] + rp[o] * c0[o])
        sum_z = np.sum(rt[o] * cp[o])
        printed_27 = (-(n * t[3] + sum_x) * sp[k] * c0[k] - (n * t[4] + sum_y) * sp[k] * s0[k]
                      + (n * t[5] - sum_z) * cp[k])
        assert r_star[k, 0] == pytest.approx(printed_27, abs=1e-14)
        printed_30 = -(n * t[3] + sum_x) * s0[k] - (n * t[4] + sum_y) * c0[k]
        corrected_30 = (n * t[3] + sum_x) * s0[k] - (n * t[4] + sum_y) * c0[k]
        assert r_star[k, 1] == pytest.approx(corrected_30, abs=1e-14)
        assert abs(r_star[k, 1] - printed_30) > 1e-3


@pytest.mark.parametrize("name", ["octahedron", "cube", "prism_irregular_pentagon", "regular_tetrahedron"])
def test_moment_closure_target_is_the_minimizing_surface_point(name, rng):
    solid = get_solid(name)
    n = 3
    t = np.zeros(6)
    for _ in range(3):
        psi = _random_psi(rng, n, elevation=0.8)
        psi[0] = psi[0, 0] + np.pi, np.pi - psi[0, 1]  # one contact written past the pole
        out = spatial_moment_closure(solid, psi, t)
        assert out.error == pytest.approx(sufficiency(exact_wrench(solid, psi).w, t))
        theta0, phi0, r0, r, w, G_r, rho = _facet_state(solid, psi, t)
        r_star, excess = facet_minimizers(r, G_r, rho)
        # Ray-cast the target on the same facet: its surface coordinates are r*.
        back = facet_surface_coordinates(out.target, theta0, phi0, r0)[0]
        np.testing.assert_allclose(back, r_star, atol=1e-12)
        np.testing.assert_allclose(out.excess[:, 0], excess.sum(axis=1), atol=1e-15)
        # The target is written on the contact's branch: delta is the wrapped difference.
        np.testing.assert_allclose(out.delta, _wrap(psi - out.target), atol=1e-12)
        assert np.all(np.abs(out.delta) <= np.pi)
        np.testing.assert_allclose(out.minimum[:, 0], out.error - excess.sum(axis=1), atol=1e-15)


def test_moment_closure_target_minimizes_the_facet_metric_on_a_grid(rng):
    solid = get_solid("octahedron")
    t = np.zeros(6)
    psi = np.array([[0.6, 0.45], [2.4, -0.5], [4.1, 0.4]])
    out = spatial_moment_closure(solid, psi, t)
    for k in range(3):
        grid = np.linspace(-0.08, 0.08, 161)
        batch = np.repeat(psi[None], grid.size**2, axis=0)
        tt, pp = np.meshgrid(grid, grid, indexing="ij")
        batch[:, k, 0] = out.target[k, 0] + tt.ravel()
        batch[:, k, 1] = out.target[k, 1] + pp.ravel()
        reference = np.broadcast_to(psi, batch.shape)  # faces fixed: the facet model
        eps = sufficiency(facet_model_wrench(solid, batch, reference).w, t)
        best = np.unravel_index(np.argmin(eps), tt.shape)
        assert abs(grid[best[0]]) <= 1e-3 and abs(grid[best[1]]) <= 1e-3
        assert eps.min() >= out.minimum[k, 0] - 1e-15


def test_printed_targets_are_off_on_a_tilted_facet_but_right_on_a_vertical_one(rng):
    t = np.zeros(6)
    octahedron = get_solid("octahedron")  # every facet tilted
    worst = np.zeros(3)
    for _ in range(20):
        psi = _random_psi(rng, 3)
        out = spatial_moment_closure(octahedron, psi, t)
        theta0, phi0, r0, r, w, G_r, rho = _facet_state(octahedron, psi, t)
        r_star, _ = facet_minimizers(r, G_r, rho)
        printed_theta = np.arctan(r_star[:, 0] / r0)  # Eq 27 as printed
        from_perpendicular = theta0 + np.arctan(r_star[:, 0] / r0)
        printed_phi = phi0 + np.arctan(r_star[:, 1] / r0)  # Eq 30, measured from the perpendicular
        gaps = [np.abs(_wrap(a - b)).max() for a, b in ((printed_theta, out.target[:, 0]),
                                                        (from_perpendicular, out.target[:, 0]),
                                                        (printed_phi, out.target[:, 1]))]
        worst = np.maximum(worst, gaps)
    assert np.all(worst > 0.05)
    # On a vertical facet (prism side, phi0 = 0) theta0 + atan(r*/r0) is the target azimuth.
    prism = get_solid("prism_square")
    psi = np.array([[0.3, 0.1], [2.9, -0.2], [4.5, 0.05]])  # all on side facets
    out = spatial_moment_closure(prism, psi, t)
    theta0, phi0, r0, r, w, G_r, rho = _facet_state(prism, psi, t)
    r_star, _ = facet_minimizers(r, G_r, rho)
    np.testing.assert_allclose(_wrap(theta0 + np.arctan(r_star[:, 0] / r0) - out.target[:, 0]), 0, atol=1e-12)


def test_moment_closure_regulator_descends_and_matches_the_gradient_near_the_target(rng):
    solid = get_solid("octahedron")
    t = np.zeros(6)
    psi = np.array([[0.6, 0.45], [2.4, -0.5], [4.1, 0.4]])

    def true_gradient(p):
        model = facet_model_wrench(solid, autodiff_array(p), reference=psi)
        return derivatives(sufficiency(model.w, t), p.size).reshape(p.shape)

    out = spatial_moment_closure(solid, psi, t)
    assert np.all(np.einsum("ka,ka->k", out.gradient, true_gradient(psi)) > 0)
    # Move contact 0 next to its target (others fixed): the regulator is the gradient to first order.
    for offset in (1e-3, 1e-4):
        near = psi.copy()
        near[0] = out.target[0] + offset * np.array([0.6, -0.8])
        regulator = spatial_moment_closure(solid, near, t, reference=psi).gradient[0]
        exact = true_gradient(near)[0]
        assert np.linalg.norm(regulator - exact) <= 20 * offset * np.linalg.norm(exact)


def test_metric_regulator_is_eq_28_in_one_coordinate_and_floors_the_norm():
    excess = np.array([0.3, 0.3, 0.2])
    delta = np.array([[0.2], [-1e-9], [0.0]])
    metric = np.full((3, 1, 1), 7.0)
    np.testing.assert_allclose(metric_quadratic_regulator_gradient(excess, delta, metric, 1e-6)[:, 0],
                               quadratic_regulator_gradient(excess, delta[:, 0], 1e-6), rtol=1e-15)
    # Two coordinates: the slope is along M delta, with 2 (eps - eps*) / (delta^T M delta).
    metric = np.array([[[2.0, 0.5], [0.5, 1.0]]])
    delta = np.array([[0.1, -0.3]])
    g = metric_quadratic_regulator_gradient(np.array([0.4]), delta, metric)
    m_delta = metric[0] @ delta[0]
    np.testing.assert_allclose(g[0], 2 * 0.4 * m_delta / (delta[0] @ m_delta))
    # A singular metric with delta in its null space gives no slope (not a division by zero).
    assert np.all(metric_quadratic_regulator_gradient(np.array([0.1]), np.array([[1.0, 0.0]]),
                                                      np.array([[[0.0, 0.0], [0.0, 1.0]]])) == 0)


def test_spatial_regulators_under_autodiff_equal_finite_differences(rng):
    solid = get_solid("cube")
    psi = _random_psi(rng, 3, elevation=0.7)
    t = np.zeros(6)
    for behaviour in (lambda p, ref: force_closure(p, t).gradient,
                      lambda p, ref: moment_closure(solid, p, t, reference=ref).gradient):
        ad = behaviour(autodiff_array(psi), psi)
        np.testing.assert_allclose(values(ad), behaviour(psi, psi), atol=1e-15)
        jacobian = derivatives(ad, 6).reshape(6, 6)
        numeric = central_differences(lambda x: behaviour(x, psi), psi, h=1e-6)
        np.testing.assert_allclose(jacobian, numeric, atol=1e-5 * max(1.0, np.abs(numeric).max()))


@SYMBOLIC_FLAG_NOISE
def test_spatial_regulators_evaluate_symbolically(rng):
    solid = get_solid("octahedron")
    psi = _random_psi(rng, 2)
    psi_sym, variables = symbolic_array("psi", (2, 2))
    env = dict(zip(variables, psi.ravel()))
    t = np.array([0.0, 0.1, 0.0, 0.0, 0.0, 0.05])
    for sym, num in ((force_closure(psi_sym, t), force_closure(psi, t)),
                     (moment_closure(solid, psi_sym, t, reference=psi), moment_closure(solid, psi, t))):
        for field in ("gradient", "target", "delta", "excess"):
            evaluated = np.vectorize(lambda e: e.Evaluate(env))(getattr(sym, field))
            np.testing.assert_allclose(evaluated, getattr(num, field), atol=1e-12)
        assert np.asarray(sym.error).item().Evaluate(env) == pytest.approx(float(num.error))


# ----------------------------------------------------------------------------
# The planar restriction.


def _planar_task(t3):
    return np.array([t3[0], t3[1], 0.0, 0.0, 0.0, t3[2]])


def test_force_closure_at_zero_elevation_is_the_planar_one(rng):
    t3 = np.array([0.05, -0.1, 0.02])
    for n in (2, 3, 4):
        theta = rng.uniform(0, 2 * np.pi, (20, n))
        planar = force_closure(theta[..., None], t3)
        spatial = force_closure(np.stack([theta, 0 * theta], -1), _planar_task(t3))
        np.testing.assert_allclose(spatial.error, planar.error, atol=1e-15)
        for field in ("gradient", "target", "delta", "excess"):
            np.testing.assert_allclose(getattr(spatial, field)[..., 0], getattr(planar, field)[..., 0],
                                       rtol=1e-12, atol=1e-14)


@pytest.mark.parametrize("name", ["square", "irregular_pentagon", "trapezoid", "regular_hexagon", "circle"])
def test_moment_closure_at_zero_elevation_on_a_prism_is_the_planar_one(name, rng):
    prism = get_solid(f"prism_{name}")
    twin = get_object("circle") if name == "circle" else planar_twin(prism)
    assert twin.moment_arm == prism.moment_arm
    t3 = np.array([0.0, 0.0, 0.03])
    theta = rng.uniform(0, 2 * np.pi, (30, 3))
    planar = moment_closure(twin, theta[..., None], t3)
    spatial = moment_closure(prism, np.stack([theta, 0 * theta], -1), _planar_task(t3))
    np.testing.assert_allclose(spatial.error, planar.error, rtol=1e-12, atol=1e-15)
    for field in ("gradient", "delta", "excess"):
        np.testing.assert_allclose(getattr(spatial, field)[..., 0], getattr(planar, field)[..., 0],
                                   rtol=1e-10, atol=1e-13)
    # The same target angle (the planar one is written as theta0 + atan(r*/r0)).
    np.testing.assert_allclose(_wrap(spatial.target[..., 0] - planar.target[..., 0]), 0, atol=1e-12)
    # Nothing moves the contacts off the plane.
    np.testing.assert_array_equal(spatial.gradient[..., 1], 0.0)
    np.testing.assert_array_equal(spatial.target[..., 1], 0.0)


@pytest.mark.parametrize("name, theta0", [("square", [0.1, 3.0]), ("irregular_hexagon", [0.3, 2.0, 4.4]),
                                          ("trapezoid", [0.5, 2.5, 3.7, 5.5]), ("circle", [0.2, 2.3, 4.4])])
def test_a_whole_estimate_at_zero_elevation_on_a_prism_is_the_planar_one(name, theta0):
    prism = get_solid(f"prism_{name}")
    twin = get_object("circle") if name == "circle" else planar_twin(prism)
    theta0 = np.array(theta0)
    step_planar = wrench_closure_step(twin, theta0[:, None], np.zeros(3), 0.1,
                                      EstimatorParameters().composition())
    step_spatial = wrench_closure_step(prism, np.stack([theta0, 0 * theta0], -1), np.zeros(6), 0.1,
                                       EstimatorParameters().composition())
    np.testing.assert_allclose(step_spatial.step[:, 0], step_planar.step[:, 0], rtol=1e-12, atol=1e-15)
    planar = estimate(twin, theta0, record_trajectory=True)
    spatial = estimate(prism, np.stack([theta0, 0 * theta0], -1), record_trajectory=True)
    assert int(spatial.steps) == int(planar.steps) and bool(spatial.converged)
    np.testing.assert_allclose(spatial.trajectory.psi[..., 0], planar.trajectory.psi[..., 0], atol=1e-10)
    np.testing.assert_array_equal(spatial.trajectory.psi[..., 1], 0.0)
    np.testing.assert_allclose(spatial.trajectory.error_mc, planar.trajectory.error_mc, atol=1e-12)
    np.testing.assert_allclose(spatial.epsilon, planar.epsilon, atol=1e-12)
    np.testing.assert_array_equal(spatial.faces, planar.faces)


# ----------------------------------------------------------------------------
# The compositions on solids.


def test_improved_composition_on_solids_is_published_on_polyhedra_and_ends_the_sphere_stall():
    psi0 = np.array([[0.3, 0.2], [2.8, -0.4], [1.7, 1.1]])
    cube = get_solid("cube")
    published = estimate(cube, psi0, EstimatorParameters(variant="published"), record_trajectory=True)
    improved = estimate(cube, psi0, EstimatorParameters(variant="improved"), record_trajectory=True)
    np.testing.assert_array_equal(improved.trajectory.psi, published.trajectory.psi)
    sphere = get_solid("sphere")
    published = estimate(sphere, psi0, EstimatorParameters(variant="published"))
    improved = estimate(sphere, psi0, EstimatorParameters(variant="improved"))
    # Published: force closure switches off near eps_FC ~ r and the tangent-plane model has
    # no slope left (every moment is zero), as on the circle.
    assert published.converged and published.epsilon > 1e-3
    assert improved.converged and improved.epsilon < 1e-4


def test_per_coordinate_eq_31_diverges_on_a_cap_where_the_2d_regulator_does_not():
    # One contact on the cube's top facet at surface coordinates (r_theta, r_phi) = (0.01, -0.01);
    # a task moment puts the facet metric's minimum at (0.01, +0.01): the same elevation, seen
    # across the pole. Along phi the printed regulator then divides a finite excess by zero.
    # The task is the facet wrench at the target (n = 1: the minimizer makes rho = 0).
    from drake_grasp.claims.moment_closure_claims import cap_configuration

    cube, psi, task = cap_configuration()
    out = spatial_moment_closure(cube, psi, task)
    assert out.excess[0, 0] > 1e-2
    assert abs(out.delta[0, 1]) < 1e-12  # no change of elevation to the target ...
    assert abs(out.delta[0, 0]) > 1.0  # ... it lies across the pole in azimuth
    assert np.all(np.isfinite(out.gradient)) and np.linalg.norm(out.gradient) < 10.0
    printed_phi_slope = quadratic_regulator_gradient(out.excess[0, 1], out.delta[0, 1])  # Eq 31 as printed
    assert abs(printed_phi_slope) > 1e3
