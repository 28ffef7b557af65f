"""Claims of §3.1.2: the force-closure wrench model, its metric and Jacobians (Eq 16–19).

Derivations are the core's: ``first_harmonic_wrench`` (Eq 16, against the
first harmonic of ``exact_wrench``), the metric ``sufficiency`` of it
(Eq 10 → Eq 17), its symbolic Jacobian, and the error of the behaviour
``force_closure``. The gradient along each coordinate, its minimizers and
the regulator (Eq 20–24, 48–51) are in
:mod:`~drake_grasp.claims.force_closure_gradient_claims`.
"""

from __future__ import annotations

import math

import numpy as np

from drake_grasp.model.behaviours import force_closure
from drake_grasp.geometry.catalog import catalog
from drake_grasp.model.sufficiency import sufficiency
from drake_grasp.base.wrench import exact_wrench, first_harmonic_wrench
from drake_grasp.claims.compare import clearly_worse, combined_finding, compare
from drake_grasp.claims.findings import BEHAVIOURS, FAILS, HOLDS, HOLDS_WITH_CORRECTION, NUMERICAL, Finding, seeded_rng
from drake_grasp.claims.models import gradient_of, spatial_psi, spatial_symbols
from drake_grasp.claims.registry import claim
from drake_grasp.claims.symbolic import Symbols, rounded


# ----------------------------------------------------------------------------
# Eq 16: the first-harmonic projection of the exact wrench.


def _first_harmonic(values, grid):
    """Cosine and sine coefficients ``(a, b)`` of ``values(grid)`` over one period, per column."""
    c, s = np.cos(grid), np.sin(grid)
    return 2.0 * (values * c[:, None]).mean(axis=0), 2.0 * (values * s[:, None]).mean(axis=0)


#: Why Eq 16's projections rest on quadrature.
EQ16_WHY_NUMERICAL = ("Fourier coefficients of the exact wrench of specific objects (the catalog's polygons, "
                      "piecewise rational in sin and cos with kinks at the vertices) by a 7200-point quadrature; the "
                      "integrals have closed forms per face, but the amplitudes are numbers of those shapes, not "
                      "an identity")


def printed_eq16(theta):
    """Eq 16 in the plane: ``(f_x, f_y, m_z) = (-cos theta, -sin theta, 0)``, the first-harmonic
    projection of the object's force and moment diagrams (cosine and sine coefficients)."""
    theta = np.asarray(theta)
    return np.stack([-np.cos(theta), -np.sin(theta), 0.0 * theta], axis=-1)


@claim(id="eq16-first-harmonic", section="§3.1.2", equations=("16",),
       statement="the force and moment diagrams of n-fold symmetric objects projected onto the 1st harmonic basis "
                 "yield f_x = -cos theta cos phi, f_y = -sin theta cos phi, f_z = -sin phi, m = 0 (moment diagrams "
                 "have n cycles / 2 pi and are ignored)",
       method="first-harmonic Fourier projection (7200-point quadrature) of the core's exact wrench of the 10 catalog "
              "objects",
       printed=printed_eq16)
def check_eq16(printed, objects=None) -> Finding:
    """First-harmonic projection (7200-point quadrature) of the core's exact wrench of the
    symmetric catalog objects (rotation order != 1; or ``objects``) against the printed Eq 16."""
    grid = (np.arange(7200) + 0.5) * (2.0 * math.pi / 7200)
    model_a, model_b = _first_harmonic(printed(grid), grid)  # per row: cos and sin coefficients
    objects = objects if objects is not None else [o for o in catalog() if o.symmetry.rotation_order != 1]
    rows, worst, worst_moment, proportional = {}, None, 0.0, True
    largest = -1.0
    for obj in objects:
        exact = exact_wrench(obj, grid[:, None, None]).w[:, 0, :]  # (samples, 3)
        a, b = _first_harmonic(exact, grid)
        rows[obj.name] = {"rotation_order": obj.symmetry.rotation_order,
                          "f_x_cos": rounded(a[0], 4), "f_x_sin": rounded(b[0], 4),
                          "f_y_cos": rounded(a[1], 4), "f_y_sin": rounded(b[1], 4),
                          "m_z_first_harmonic": rounded(math.hypot(a[2], b[2]), 4)}
        worst_moment = max(worst_moment, math.hypot(a[2], b[2]))
        difference = float(max(np.max(np.abs(a - model_a)), np.max(np.abs(b - model_b))))
        # Same phase, positive amplitude: each row of the projection is a positive multiple of the printed one.
        for row in range(2):
            p = np.array([model_a[row], model_b[row]])
            q = np.array([a[row], b[row]])
            if np.linalg.norm(p) < 1e-9 or abs(p[0] * q[1] - p[1] * q[0]) > 1e-6 or p @ q <= 0:
                proportional = False
        if clearly_worse(difference, largest):
            largest = difference
            worst = {"object": obj.name, "printed": {"f_x_cos": rounded(model_a[0], 4), "f_y_sin": rounded(model_b[1], 4)},
                     "projected": rows[obj.name]}
    details = {"projections": rows}
    numerical = {"evidence_class": NUMERICAL, "why_numerical": EQ16_WHY_NUMERICAL}
    moments_vanish = worst_moment < 1e-9 and abs(model_a[2]) < 1e-9 and abs(model_b[2]) < 1e-9
    if largest <= 1e-3 and moments_vanish:
        return Finding(HOLDS, f"the first-harmonic projection of the core's exact wrench of {len(objects)} symmetric "
                       "object(s) is the printed model, with no moment", details=details, **numerical)
    if moments_vanish and proportional:
        square = rows.get("square", next(iter(rows.values())))
        rectangle = rows.get("rectangle")
        extra = (f"; rectangle {-rectangle['f_x_cos']:.4f} in x, {-rectangle['f_y_sin']:.4f} in y" if rectangle else "")
        return Finding(
            HOLDS_WITH_CORRECTION,
            "projection of the core's exact wrench (7200-point quadrature): m_z's first harmonic vanishes for every "
            f"symmetric object (<= {max(worst_moment, 1e-12):.0e}) and the forces have Eq 16's phase, but not its "
            f"amplitude (square {-square['f_x_cos']:.4f} = 2 sqrt(2)/pi{extra})",
            correction="the projection is (-a_x cos theta, -a_y sin theta, 0) with object-dependent a_x, a_y <= 1 "
                       "(a_x = a_y for rotation order >= 3; circle a = 1); Eq 16 is it rescaled to unit amplitude, "
                       "which moves no minimizer of Eq 17 when t = 0",
            used_in=("drake_grasp.base.wrench.first_harmonic_wrench",), counterexample=worst, details=details, **numerical)
    return Finding(FAILS, "the projection is not the printed model (phase or moment)", counterexample=worst,
                   details=details, **numerical)


# ----------------------------------------------------------------------------
# Eq 17–19.


def printed_eq17(theta, phi, t):
    """Eq 17, second line: ``[t_fx + (1/n) sum cos theta_i cos phi_i]^2 +
    [t_fy + (1/n) sum sin theta_i cos phi_i]^2 + [t_fz + (1/n) sum sin phi_i]^2``."""
    theta, phi = np.asarray(theta), np.asarray(phi)
    n = theta.shape[-1]
    t = np.asarray(t)
    x = t[0] + (np.cos(theta) * np.cos(phi)).sum(axis=-1) / n
    y = t[1] + (np.sin(theta) * np.cos(phi)).sum(axis=-1) / n
    z = t[2] + np.sin(phi).sum(axis=-1) / n
    return x * x + y * y + z * z


@claim(id="eq17-fc-metric", section="§3.1.2", equations=("17",),
       statement="eps_S^FC = [t_fx + (1/n) sum cos theta_i cos phi_i]^2 + [t_fy + (1/n) sum sin theta_i cos phi_i]^2 + "
                 "[t_fz + (1/n) sum sin phi_i]^2",
       method="symbolic identity (sin/cos reduction) with Eq 10 of the core's Eq 16 and with the error of the core's "
              "force_closure, t in R^6",
       printed=printed_eq17)
def check_eq17(printed) -> Finding:
    rng = seeded_rng("eq17-fc-metric")
    symbols = spatial_symbols(3)

    def metric(theta, phi, t):  # Eq 10 applied to Eq 16 (core)
        return sufficiency(first_harmonic_wrench(spatial_psi(theta, phi)).w, t)

    def behaviour(theta, phi, t):  # the error the code's force-closure behaviour reports
        return force_closure(spatial_psi(theta, phi), t).error

    def corrected(theta, phi, t):
        t = np.asarray(t)
        return printed(theta, phi, t) + t[3] * t[3] + t[4] * t[4] + t[5] * t[5]

    results = [("Eq 10 of the FC model, n=3", compare(printed, metric, symbols, rng)),
               ("force_closure().error, n=3", compare(printed, behaviour, symbols, rng))]
    correction_results = [("Eq 10 of the FC model, n=3", compare(corrected, metric, symbols, rng)),
                          ("force_closure().error, n=3", compare(corrected, behaviour, symbols, rng))]
    return combined_finding(
        "Eq 17's expansion", results,
        correction="eps_FC = [t_fx + (1/n) sum cos theta_i cos phi_i]^2 + [t_fy + ...]^2 + [t_fz + ...]^2 "
                   "+ t_mx^2 + t_my^2 + t_mz^2 (the first line of Eq 17: the model has no moment, the bias' moments "
                   "stay in the residual as a constant)",
        correction_results=correction_results, used_in=(f"{BEHAVIOURS}.force_closure",))


def printed_eq18_19(theta, phi):
    """Eq 18 and Eq 19: rows ``G_theta,i^T`` and ``G_phi,i^T``, (n, 6) each."""
    theta, phi = np.asarray(theta), np.asarray(phi)
    ct, st, cp, sp = np.cos(theta), np.sin(theta), np.cos(phi), np.sin(phi)
    z = 0.0 * theta
    g_theta = np.stack([st * cp, -ct * cp, z, z, z, z], axis=-1)
    g_phi = np.stack([ct * sp, st * sp, -cp, z, z, z], axis=-1)
    return g_theta, g_phi


@claim(id="eq18-19-jacobians", section="§3.1.2", equations=("18", "19"),
       statement="G_theta,i^T = [sin theta_i cos phi_i, -cos theta_i cos phi_i, 0, 0, 0, 0]; G_phi,i^T = [cos theta_i "
                 "sin phi_i, sin theta_i sin phi_i, -cos phi_i, 0, 0, 0]",
       method="symbolic Jacobian of the core's Eq 16 and the core's G",
       printed=printed_eq18_19)
def check_eq18_19(printed) -> Finding:
    rng = seeded_rng("eq18-19-jacobians")
    symbols = Symbols(angles={"theta": (3,), "phi": (3,)})

    def printed_flat(theta, phi):
        g_theta, g_phi = printed(theta, phi)
        return np.concatenate([np.ravel(g_theta), np.ravel(g_phi)])

    def derived(theta, phi):  # d w_i / d theta_i, d w_i / d phi_i of the core's Eq 16
        psi = spatial_psi(theta, phi)
        full = gradient_of(lambda x: first_harmonic_wrench(x).w, psi)  # (n, 6, n, 2)
        n = psi.shape[0]
        g_theta = np.array([full[i, :, i, 0] for i in range(n)])
        g_phi = np.array([full[i, :, i, 1] for i in range(n)])
        return np.concatenate([np.ravel(g_theta), np.ravel(g_phi)])

    def core_model(theta, phi):
        G = first_harmonic_wrench(spatial_psi(theta, phi)).G  # (n, 6, 2)
        return np.concatenate([np.ravel(G[..., 0]), np.ravel(G[..., 1])])

    results = [("Jacobian of the core's Eq 16, n=3", compare(printed_flat, derived, symbols, rng)),
               ("the core's G, n=3", compare(printed_flat, core_model, symbols, rng))]
    return combined_finding("Eq 18-19", results)
