"""Claims of §3.1.3: the moment-closure minimizers and the regulator (Eq 27, 28, 30, 31).

The minimizing surface coordinates (Eq 27's r_bar_theta, Eq 30's r*_phi)
are checked by the stationarity of the core's ``facet_wrench`` metric there
and against the behaviour's ``facet_minimizers``; the angles (Eq 27's
theta*, Eq 30's phi*) by scans of the core's metric and Fig 5's frame; the
regulators (Eq 28, 31) against the gradient of the core's exact metric and
the behaviours ``moment_closure`` (plane) and ``spatial_moment_closure``.
"""

from __future__ import annotations

import math

import numpy as np

from drake_grasp.model import behaviours
from drake_grasp.geometry.catalog import get_object
from drake_grasp.model.sufficiency import residual, sufficiency
from drake_grasp.base.wrench import exact_wrench, facet_model_wrench, facet_wrench
from drake_grasp.claims.compare import Comparison, clearly_worse, combined_finding, compare
from drake_grasp.claims.findings import BEHAVIOURS, COUNTEREXAMPLE, FAILS, HOLDS, HOLDS_WITH_CORRECTION, NUMERICAL, Finding, seeded_rng, REGULATORS
from drake_grasp.claims.models import facet_symbols, gradient_of, interior_angles, spatial_psi
from drake_grasp.claims.moment_closure_claims import cap_configuration, fig5_frame
from drake_grasp.claims.registry import claim
from drake_grasp.claims.symbolic import Symbols, rounded


# ----------------------------------------------------------------------------
# The minimizers: Eq 27 (r_bar_theta, theta*) and Eq 30 (r*_phi, phi*).


def _slope_at(theta0, phi0, r_theta, r_phi, t, k, coordinate):
    """``d eps_MC / d r_c,k`` at the given surface coordinates, from the core's Eq 11 (G_r, rho)."""
    from drake_grasp.model.sufficiency import sufficiency_gradient

    w, G = facet_wrench(theta0, r_theta, 1.0, phi0, r_phi)
    return sufficiency_gradient(G, residual(w, t))[k, coordinate]


def _minimizer_check(name, printed, coordinate, correction, correction_text, code_used_in) -> Finding:
    rng = seeded_rng(name)
    symbols = facet_symbols(3)

    def stationarity(form):
        def value(theta0, phi0, r_theta, r_phi, t):
            n = np.shape(theta0)[0]
            out = []
            for k in range(n):
                rt = np.array(r_theta, copy=True)
                rp = np.array(r_phi, copy=True)
                (rt if coordinate == 0 else rp)[k] = form(theta0, phi0, r_theta, r_phi, t, k)
                out.append(_slope_at(theta0, phi0, rt, rp, t, k, coordinate))
            return np.array(out, dtype=object)
        return value

    zero = lambda theta0, phi0, r_theta, r_phi, t: np.zeros(np.shape(theta0)[0])
    results = [("d eps_MC/d r at the printed minimizer, n=3", compare(stationarity(printed), zero, symbols, rng))]
    correction_results = None
    if correction is not None:
        correction_results = [("d eps_MC/d r at the corrected minimizer, n=3",
                               compare(stationarity(correction), zero, symbols, rng))]
    code = getattr(behaviours, "facet_minimizers", None)
    code_agrees = None
    if code is not None:
        def code_form(theta0, phi0, r_theta, r_phi, t):
            w, G = facet_wrench(theta0, r_theta, 1.0, phi0, r_phi)
            r = spatial_psi(r_theta, r_phi)
            return np.asarray(code(r, G, residual(w, t))[0])[:, coordinate]

        reference = correction if correction is not None else printed
        reference_form = lambda theta0, phi0, r_theta, r_phi, t: np.array(
            [reference(theta0, phi0, r_theta, r_phi, t, k) for k in range(np.shape(theta0)[0])])
        comparison = compare(reference_form, code_form, symbols, rng)
        code_agrees = comparison.identical
        if correction_results is not None:
            correction_results.append(("the code's facet_minimizers, n=3", comparison))
        else:
            results.append(("the code's facet_minimizers, n=3", comparison))
    return combined_finding(f"{name}: stationarity of the core's eps_MC (L = 1)", results, correction=correction_text,
                            correction_results=correction_results, used_in=code_used_in,
                            details={"code_facet_minimizers_agrees": code_agrees})


def _printed_brackets(theta0, phi0, r_theta, r_phi, t, k):
    """The brackets of Eq 27 and Eq 30 as printed (L = 1), ``[n t_mx + sum_{i!=k}(r_theta sin phi0 cos theta0
    - r_phi sin theta0)]``, ``[n t_my + sum_{i!=k}(r_theta sin phi0 sin theta0 + r_phi cos theta0)]`` and
    ``[n t_mz - sum_{i!=k} r_theta cos phi0]``, with ``(cos theta0, sin theta0, cos phi0, sin phi0)_k``."""
    theta0, phi0, r_theta, r_phi = (np.asarray(x) for x in (theta0, phi0, r_theta, r_phi))
    n = theta0.shape[-1]
    t = np.asarray(t)
    c0, s0, cp, sp = np.cos(theta0), np.sin(theta0), np.cos(phi0), np.sin(phi0)
    others = [i for i in range(n) if i != k]
    bracket_x = n * t[3] + sum(r_theta[i] * sp[i] * c0[i] - r_phi[i] * s0[i] for i in others)
    bracket_y = n * t[4] + sum(r_theta[i] * sp[i] * s0[i] + r_phi[i] * c0[i] for i in others)
    bracket_z = n * t[5] - sum(r_theta[i] * cp[i] for i in others)
    return bracket_x, bracket_y, bracket_z, (c0[k], s0[k], cp[k], sp[k])


def printed_eq27_r(theta0, phi0, r_theta, r_phi, t, k):
    """Eq 27's ``r_bar_theta,k`` as printed (unnormalized moments, L = 1)."""
    bracket_x, bracket_y, bracket_z, (c0, s0, cp, sp) = _printed_brackets(theta0, phi0, r_theta, r_phi, t, k)
    return -bracket_x * (sp * c0) - bracket_y * (sp * s0) + bracket_z * cp


@claim(id="eq27-r-theta-star", section="§3.1.3", equations=("27",),
       statement="r_bar_theta,k = -[n t_mx + sum_{i!=k}(r_theta sin phi0 cos theta0 - r_phi sin theta0)](sin phi0 cos "
                 "theta0)_k - [n t_my + sum_{i!=k}(r_theta sin phi0 sin theta0 + r_phi cos theta0)](sin phi0 sin "
                 "theta0)_k + [n t_mz - sum_{i!=k} r_theta cos phi0](cos phi0)_k",
       method="symbolic: the core's d eps_MC/d r_theta,k vanishes at the printed value (sin/cos reduction, n = 3); the "
              "code's facet_minimizers compared (a rational identity, denominators cleared)",
       printed=printed_eq27_r)
def check_eq27_r(printed) -> Finding:
    return _minimizer_check("eq27-r-theta-star", printed, 0, None, None, ())


def printed_eq27_theta(r_star, r0):
    """Eq 27: ``theta_k* = tan^-1(r*_theta,k / r0)``."""
    return np.arctan(r_star / r0)


def _polar_angle_of_minimizer(theta0, r_star, r0):
    """``(sin, cos)`` of the polar angle of the facet point ``p* = r0 n_hat + r* theta_hat`` (plane)."""
    c0, s0 = np.cos(theta0), np.sin(theta0)
    angle = np.arctan2(r0 * s0 + r_star * c0, r0 * c0 - r_star * s0)
    return np.array([np.sin(angle), np.cos(angle)], dtype=object)


def _sin_cos(angle):
    return np.array([np.sin(angle), np.cos(angle)], dtype=object)


def _scan_theta_targets(printed, rng):
    """Scans along theta_k of the core's planar facet metric on catalog polygons: how far above the
    scan's minimum the printed angle, theta0 + atan(r*/r0) and the code's target are."""
    largest, worst = -1.0, None
    corrected_excess = code_excess = 0.0
    for name in ("square", "irregular_pentagon", "regular_hexagon", "trapezoid"):
        obj = get_object(name)
        for _ in range(10):
            n = int(rng.integers(2, 4))
            theta = interior_angles(obj, rng, n, margin=0.1)
            t = np.array([0.0, 0.0, rng.uniform(-0.2, 0.2)])
            faces = obj.face_index(theta)
            theta0, r0 = obj.face_normal_angles[faces], obj.face_distances[faces]
            out = behaviours.moment_closure(obj, theta[:, None], t)
            metric = lambda x: sufficiency(facet_model_wrench(obj, x[..., None], reference=np.broadcast_to(
                theta, x.shape)).w, t)
            for k in range(n):
                grid = theta0[k] + np.linspace(-1.4, 1.4, 4001)
                batch = np.repeat(theta[None], grid.size, axis=0)
                batch[:, k] = grid
                best = float(metric(batch).min())

                def at(angle):
                    point = theta.copy()
                    point[k] = angle
                    return float(metric(point[None])[0])

                # r* along contact k: the root of the slope of the (quadratic) metric in r, from the core.
                r = r0 * np.tan(theta - theta0)
                w, G = facet_wrench(theta0, r, obj.moment_arm)
                from drake_grasp.model.sufficiency import sufficiency_gradient, sufficiency_hessian_diagonal

                rho = residual(w, t)
                r_star = r[k] - sufficiency_gradient(G, rho)[k, 0] / sufficiency_hessian_diagonal(G, None, rho)[k, 0]
                printed_angle = float(printed(r_star, r0[k]))
                excess = at(printed_angle) - best
                corrected_excess = max(corrected_excess, at(theta0[k] + math.atan(r_star / r0[k])) - best)
                code_excess = max(code_excess, at(float(out.target[k, 0])) - best)
                if clearly_worse(excess, largest):
                    largest = excess
                    worst = {"object": name, "theta": rounded(theta, 4), "t": rounded(t, 4), "contact": k,
                             "theta0": rounded(theta0[k], 4), "printed_theta_star": rounded(printed_angle, 4),
                             "metric_at_printed": rounded(at(printed_angle), 6), "scan_minimum": rounded(best, 6)}
    return largest, worst, corrected_excess, code_excess


@claim(id="eq27-theta-star", section="§3.1.3", equations=("27",),
       statement="theta_k* = tan^-1(r*_theta,k / r0)",
       method="algebraic: the polar angle of the minimizing facet point p* = r0 n_hat + r* theta_hat (atan2 and atan "
              "as (sin, cos) pairs, r0 > 0); scans along theta_k of the core's planar facet metric on 4 polygons "
              "(the code's target, corroboration)",
       printed=printed_eq27_theta)
def check_eq27_theta(printed) -> Finding:
    """eps_MC depends on theta_k through r_k = r0 tan(theta_k - theta0) only, increasing on the face,
    so its minimizer in theta is the polar angle of the minimizing point p* (r* from Eq 27's
    r_bar, eq27-r-theta-star): the printed angle and theta0 + atan(r*/r0) against it (identities
    on (sin, cos) pairs), and scans of the core's metric (the code's target)."""
    rng = seeded_rng("eq27-theta-star")
    symbols = Symbols(angles={"theta0": ()}, reals={"r_star": ((), -0.05, 0.05), "r0": ((), 0.02, 0.1)},
                      positive=("r0",))
    largest, worst, corrected_excess, code_excess = _scan_theta_targets(printed, rng)
    tolerance = 1e-9
    scans_agree = corrected_excess <= tolerance and code_excess <= tolerance
    details = {"corrected_excess": rounded(max(corrected_excess, 0.0), 9), "code_excess": rounded(max(code_excess, 0.0), 9),
               "printed_excess_on_scans": rounded(max(largest, 0.0), 6)}
    results = [("the polar angle of p*", compare(lambda theta0, r_star, r0: _sin_cos(printed(r_star, r0)),
                                                 _polar_angle_of_minimizer, symbols, rng))]
    correction_results = [("the polar angle of p*", compare(
        lambda theta0, r_star, r0: _sin_cos(theta0 + np.arctan(r_star / r0)), _polar_angle_of_minimizer, symbols,
        rng))]
    scans = Comparison(scans_agree, "sampled", max(corrected_excess, code_excess), 40,
                       None if scans_agree else {"corrected_excess": corrected_excess, "code_excess": code_excess})
    finding = combined_finding(
        "Eq 27's angle (eps_MC depends on theta_k through r_k = r0 tan(theta_k - theta0), increasing on the face: its "
        "minimizer is the polar angle of p*)", results,
        correction="theta_k* = theta0 + tan^-1(r*_theta,k / r0): the printed angle is measured from the face "
                   "perpendicular (in space: the direction of p* = r0 n + r_theta* theta_hat + r_phi* phi_hat)",
        correction_results=correction_results,
        correction_corroboration=[("the code's target and theta0 + atan(r*/r0) at the minimum of 40 scans of the "
                                   "core's facet metric on 4 polygons", scans)],
        used_in=(f"{BEHAVIOURS}.moment_closure", f"{BEHAVIOURS}.spatial_moment_closure"), details=details)
    if finding.verdict != HOLDS and worst is not None and largest > tolerance:
        finding.counterexample = {**finding.counterexample, "scan": worst}
    return finding


def printed_eq30_r(theta0, phi0, r_theta, r_phi, t, k):
    """The printed ``r*_phi,k`` (after Eq 29; L = 1)."""
    bracket_x, bracket_y, _, (c0, s0, _, _) = _printed_brackets(theta0, phi0, r_theta, r_phi, t, k)
    return -bracket_x * s0 - bracket_y * c0


def corrected_eq30_r(theta0, phi0, r_theta, r_phi, t, k):
    """``r*_phi,k = sin(theta0)_k [n t_mx + ...] - cos(theta0)_k [n t_my + ...]``."""
    bracket_x, bracket_y, _, (c0, s0, _, _) = _printed_brackets(theta0, phi0, r_theta, r_phi, t, k)
    return bracket_x * s0 - bracket_y * c0


@claim(id="eq30-r-phi-star", section="§3.1.3", equations=("29", "30"),
       statement="r*_phi,k = -[n t_mx + sum_{i!=k}(r_theta sin phi0 cos theta0 - r_phi sin theta0)](sin theta0)_k - [n "
                 "t_my + sum_{i!=k}(r_theta sin phi0 sin theta0 + r_phi cos theta0)](cos theta0)_k",
       method="symbolic: the core's d eps_MC/d r_phi,k at the printed value (sin/cos reduction, n = 3); the code's "
              "facet_minimizers compared (a rational identity, denominators cleared)",
       printed=printed_eq30_r)
def check_eq30_r(printed) -> Finding:
    return _minimizer_check(
        "eq30-r-phi-star", printed, 1, corrected_eq30_r,
        "r*_phi,k = sin(theta0)_k [n t_mx + sum_{i!=k}(r_theta sin phi0 cos theta0 - r_phi sin theta0)] - "
        "cos(theta0)_k [n t_my + sum_{i!=k}(r_theta sin phi0 sin theta0 + r_phi cos theta0)] (the sign of the "
        "first term; consistent with the corrected Eq 29)",
        (f"{BEHAVIOURS}.facet_minimizers",))


def printed_eq30_phi(r_star, r0):
    """Eq 30: ``phi_k* = tan^-1(r*_phi,k / r0)``."""
    return np.arctan(r_star / r0)


def _elevation_on_meridian(theta0, phi0, r_star, r0):
    """``(sin, cos^2)`` of the elevation of ``p* = r0 n_hat + r* phi_hat`` (Fig 5's frame, ``r_theta = 0``)."""
    f, _, phi_hat = fig5_frame(theta0, phi0)
    p = -r0 * f + r_star * phi_hat
    elevation = np.arctan2(p[2], np.sqrt(p[0] * p[0] + p[1] * p[1]))
    return np.array([np.sin(elevation), np.cos(elevation) ** 2], dtype=object)


@claim(id="eq30-phi-star", section="§3.1.3", equations=("30",),
       statement="phi_k* = tan^-1(r*_phi,k / r0)",
       method="algebraic: the elevation of the minimizing facet point p* in Fig 5's frame on the meridian (r_theta = "
              "0), atan2, atan and roots as symbols; its elevation off the meridian at 200 random facets (witness)",
       printed=printed_eq30_phi)
def check_eq30_phi(printed) -> Finding:
    """The elevation of the minimizing facet point ``p* = r0 n_hat + r_theta theta_hat + r*_phi phi_hat``
    (Fig 5's frame) against the printed angle and the perpendicular-relative ``phi0 + atan(r*/r0)``:
    an identity on the meridian (sin and cos^2; both angles lie in [-pi/2, pi/2]), a witness elsewhere."""
    rng = seeded_rng("eq30-phi-star")
    symbols = Symbols(angles={"theta0": (), "phi0": ()}, reals={"r_star": ((), -0.02, 0.02), "r0": ((), 0.02, 0.1)},
                      positive=("r0",))
    sin_cos2 = lambda angle: np.array([np.sin(angle), np.cos(angle) ** 2], dtype=object)
    results = [("the elevation of p* on the meridian", compare(
        lambda theta0, phi0, r_star, r0: sin_cos2(printed(r_star, r0)), _elevation_on_meridian, symbols, rng))]
    meridian = [("phi0 + atan(r*/r0) is the elevation of p* on the meridian (r_theta = 0)", compare(
        lambda theta0, phi0, r_star, r0: sin_cos2(phi0 + np.arctan(r_star / r0)), _elevation_on_meridian, symbols,
        rng))]
    relative_worst = 0.0
    for _ in range(200):
        theta0, phi0 = rng.uniform(0, 2 * math.pi), rng.uniform(-1.0, 1.0)
        r0, r_theta, r_star = 0.04, rng.uniform(-0.02, 0.02), rng.uniform(-0.02, 0.02)
        f, theta_hat, phi_hat = (np.asarray(v, dtype=float) for v in fig5_frame(np.array([theta0]), np.array([phi0])))
        p = -r0 * f[0] + r_theta * theta_hat[0] + r_star * phi_hat[0]
        elevation = math.atan2(p[2], math.hypot(p[0], p[1]))
        relative_worst = max(relative_worst, abs(phi0 + math.atan(r_star / r0) - elevation))
    details = {"perpendicular_relative_error_max": rounded(relative_worst, 4),
               "on_meridian_error_max": rounded(meridian[0][1].residual if meridian[0][1].method == "sampled" else 0.0,
                                                12)}
    code = getattr(behaviours, "spatial_moment_closure", None)
    finding = combined_finding(
        "Eq 30's angle", results,
        correction="phi_k* = atan2(p*_z, (p*_x^2 + p*_y^2)^(1/2)) of p* = r0 n_hat + r_theta theta_hat + r*_phi "
                   "phi_hat (= phi0 + tan^-1(r*_phi/r0) only when r_theta = 0)",
        correction_results=meridian if code is not None else None, used_in=(f"{BEHAVIOURS}.spatial_moment_closure",),
        details=details,
        extra=f"off the meridian phi0 + atan(r*/r0) misses the elevation by up to {relative_worst:.3f} rad (200 random "
              "facets)")
    return finding


# ----------------------------------------------------------------------------
# The regulators: Eq 28 (along theta) and Eq 31 (along phi).


#: Why Eq 28 rests on samples.
EQ28_WHY_NUMERICAL = ("the regulator is compared with the AutoDiffXd gradient of the exact metric of five catalog "
                      "polygons (piecewise: a facet model per face, kinks at the vertices) at sampled grasps; its "
                      "formula is Eq 22's (proved there), but its sign against those piecewise models is sampled")


def printed_eq28(excess, delta):
    """Eq 28: ``2 (eps_MC - eps*) / (theta_k - theta_k*)``."""
    return 2.0 * excess / delta


@claim(id="eq28-regulator", section="§3.1.3", equations=("28",),
       statement="d eps_S/d theta |_{theta_k}^{MC} = 2 (eps_S^MC - eps_S*)/(theta_k - theta_k*)",
       method="the code's MC regulator against the AutoDiffXd gradient of the core's exact metric at 150 grasps",
       printed=printed_eq28)
def check_eq28(printed) -> Finding:
    """The code's planar MC regulator is Eq 28 and has the sign of the true gradient of the core's
    facet metric along theta_k (AutoDiffXd) at sampled grasps of catalog polygons."""
    rng = seeded_rng("eq28-regulator")
    violation, mismatch, count = None, None, 0
    for name in ("square", "irregular_pentagon", "regular_hexagon", "trapezoid", "irregular_triangle"):
        obj = get_object(name)
        for _ in range(30):
            n = int(rng.integers(2, 5))
            theta = interior_angles(obj, rng, n, margin=0.02)
            t = np.array([0.0, 0.0, rng.uniform(-0.2, 0.2)])
            out = behaviours.moment_closure(obj, theta[:, None], t)
            true = gradient_of(lambda x: sufficiency(exact_wrench(obj, x[..., None]).w, t), theta)
            slope = out.gradient[:, 0]
            count += 1
            big = np.abs(out.delta[:, 0]) > 1e-3
            if mismatch is None and not np.allclose(slope[big], printed(out.excess[:, 0], out.delta[:, 0])[big],
                                                    rtol=1e-10, atol=1e-14):
                mismatch = {"object": name, "theta": rounded(theta, 4)}
            bad = np.where((np.sign(slope) != np.sign(true)) & (np.abs(true) > 1e-9))[0]
            if bad.size and violation is None:
                violation = {"object": name, "theta": rounded(theta, 4), "t": rounded(t, 4), "contact": int(bad[0]),
                             "regulator_slope": rounded(slope[bad[0]], 6), "true_gradient": rounded(true[bad[0]], 6)}
    if violation is None and mismatch is None:
        return Finding(HOLDS, f"the code's MC regulator is Eq 28 and has the sign of the AutoDiffXd gradient of the core's "
                       f"exact metric at {count} sampled grasps of 5 polygons (same minima along each face)",
                       evidence_class=NUMERICAL, why_numerical=EQ28_WHY_NUMERICAL)
    return Finding(FAILS, "the MC regulator is not Eq 28 or descends the wrong way",
                   counterexample=violation or mismatch, evidence_class=COUNTEREXAMPLE)


#: Why Eq 31's correction rests on samples.
#: A printed slope above this at the cap configuration is reported as unbounded: there
#: phi - phi* is zero up to rounding, so the printed quotient is inf or of order 1/eps.
UNBOUNDED_SLOPE = 1e9

EQ31_WHY_NUMERICAL = ("the correction's descent is a statement about the exact metric of one specific solid (the cube: "
                      "piecewise, one facet model per face, its edges and the poles), sampled near and far from the "
                      "targets; the divergence of the printed slope is an exact witness (the cap configuration)")


def printed_eq31(excess, delta):
    """Eq 31: ``d eps/d phi |_{phi_k}^{MC} = 2 (eps_MC - eps*) / (phi_k - phi_k*)``, per coordinate."""
    return 2.0 * excess / delta


@claim(id="eq31-regulator", section="§3.1.3", equations=("31",),
       statement="d eps_S/d phi |_{phi_k}^{MC} = 2 (eps_S^MC - eps_S*)/(phi_k - phi_k*)",
       method="the code's spatial moment closure on the cube: a constructed cap configuration, and descent of the "
              "exact metric (AutoDiffXd) at 60 random grasps",
       printed=printed_eq31)
def check_eq31(printed) -> Finding:
    """Eq 31 as printed on a solid (the cube), per coordinate with the code's excess and phi difference,
    against the code's 2-D regulator: near their targets the code's slopes descend the exact metric
    (AutoDiffXd); on a cap the printed phi slope divides a finite excess by a vanishing difference."""
    from drake_grasp.geometry.catalog import get_solid

    rng = seeded_rng("eq31-regulator")
    cube = get_solid("cube")
    near_failure, far_example = None, None
    near_count = far_ascents = far_count = 0
    for _ in range(60):
        n = int(rng.integers(1, 4))
        psi = np.stack([rng.uniform(0, 2 * math.pi, n), np.arcsin(rng.uniform(-0.95, 0.95, n))], axis=-1)
        t = np.concatenate([np.zeros(3), rng.uniform(-0.2, 0.2, 3)])
        first = behaviours.spatial_moment_closure(cube, psi, t)
        # Contact 0's target depends on the other contacts only: also place it close to that target.
        near_psi = psi.copy()
        near_psi[0] = np.asarray(first.target[0], dtype=float) + rng.normal(0.0, 0.05, 2)
        for point in (psi, near_psi):
            out = behaviours.spatial_moment_closure(cube, point, t)
            true = gradient_of(lambda x: sufficiency(exact_wrench(cube, x).w, t), point)
            gradient = np.asarray(out.gradient, dtype=float)
            for k in range(n):
                inner = float(gradient[k] @ true[k])
                ok = bool(np.all(np.isfinite(gradient[k]))) and inner >= -1e-12
                if float(np.max(np.abs(out.delta[k]))) < 0.2:
                    near_count += 1
                    if not ok and near_failure is None:
                        near_failure = {"psi": rounded(point, 4), "t": rounded(t, 4), "contact": k,
                                        "inner_product": rounded(inner, 9)}
                else:
                    far_count += 1
                    if not ok:
                        far_ascents += 1
                        if far_example is None:
                            far_example = {"psi": rounded(point, 4), "t": rounded(t, 4), "contact": k,
                                           "delta": rounded(out.delta[k], 4), "inner_product": rounded(inner, 6)}
    cube, psi, task = cap_configuration()
    out = behaviours.spatial_moment_closure(cube, psi, task)
    excess, delta = float(out.excess[0, 1]), float(out.delta[0, 1])
    code_slope = float(np.linalg.norm(out.gradient))
    with np.errstate(divide="ignore", invalid="ignore"):
        try:
            printed_slope = abs(float(printed(np.float64(excess), np.float64(delta))))
        except ZeroDivisionError:
            printed_slope = math.inf
    counterexample = {"object": "cube (top facet)", "psi": rounded(psi, 6), "task": rounded(task, 6),
                      "excess": rounded(excess, 6), "phi_minus_phi_star": rounded(delta, 12),
                      # Where phi - phi* is a rounding error (0 on one CPU, 1e-16 on another) the
                      # printed slope is infinite or ~1e15: the same verdict, so one word for both.
                      "printed_phi_slope": ("unbounded" if not printed_slope < UNBOUNDED_SLOPE
                                            else rounded(printed_slope, 3)),
                      "code_slope_norm": rounded(code_slope, 6)}
    diverges = not printed_slope < 1e3 * max(1.0, code_slope)
    details = {"contacts_near_target": near_count, "code_descends_near_target": near_failure is None,
               "contacts_far_from_target": far_count, "far_contacts_where_the_code_step_ascends": far_ascents,
               "far_example": far_example}
    numerical = {"evidence_class": NUMERICAL, "why_numerical": EQ31_WHY_NUMERICAL}
    if not diverges:
        return Finding(HOLDS, "the per-coordinate Eq 31 stays bounded at the cap configuration", details=details,
                       **numerical)
    if near_failure is None:
        return Finding(HOLDS_WITH_CORRECTION,
                       "on the cube's top facet, a target across the pole at the same elevation gives phi_k - phi_k* = "
                       f"0 with an excess {excess:.3g}: the printed slope is infinite; the code's 2-D Appendix B "
                       f"regulator has norm {code_slope:.3g} there and descends the exact metric (AutoDiffXd) at all "
                       f"{near_count} sampled cube contacts within 0.2 rad of their targets (farther away, near a pole, "
                       f"its step ascends at {far_ascents} of {far_count}: see details)",
                       correction="one 2-D quadratic regulator per contact, eps* + a (psi - psi*)^T M (psi - psi*) with "
                                  "M = J^T J of the facet metric pulled back to (theta, phi); Eq 28 in the plane",
                       used_in=(f"{REGULATORS}.metric_quadratic_regulator_gradient",
                                f"{BEHAVIOURS}.spatial_moment_closure"),
                       counterexample=counterexample, details=details, **numerical)
    return Finding(FAILS, "the printed Eq 31 diverges and the code's regulator does not descend near its target",
                   counterexample=near_failure, details=details, evidence_class=COUNTEREXAMPLE)
