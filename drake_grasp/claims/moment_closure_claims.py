"""Claims of §3.1.3: the moment-closure model, metric, convexity and minimizers (Eq 25–31).

Derivations are the core's ``facet_wrench`` (Eq 25, with ``moment_arm = 1``,
the paper's unnormalized moment ``r x f``), its metric (Eq 10 → Eq 26),
symbolic derivatives of it, and the behaviours ``moment_closure`` (plane)
and ``facet_minimizers`` (the minimizing surface coordinates, Eq 27 / 30).
"""

from __future__ import annotations

import math

import numpy as np

from .. import behaviours
from ..objects import get_object
from ..sufficiency import residual, sufficiency, sufficiency_hessian
from ..wrench import exact_wrench, facet_model_wrench, facet_wrench
from .compare import combined_finding, compare, quiet
from .findings import BEHAVIOURS, FAILS, HOLDS, HOLDS_WITH_CORRECTION, Finding, seeded_rng
from .models import (
    facet_metric,
    facet_symbols,
    gradient_of,
    hessian_of,
    interior_angles,
    second_derivatives_of,
    spatial_psi,
)
from .registry import claim
from .symbolic import jacobian, prove_identity, rounded


def _moments(theta0, phi0, r_theta, r_phi):
    """Eq 25's ``(m_x, m_y, m_z)`` per contact as printed (the printed Eq 25 and Eq 26 use them)."""
    c0, s0, cp, sp = np.cos(theta0), np.sin(theta0), np.cos(phi0), np.sin(phi0)
    return (-r_theta * sp * c0 + r_phi * s0, -r_theta * sp * s0 - r_phi * c0, r_theta * cp)


# ----------------------------------------------------------------------------
# Eq 25, its Jacobians (Eq 25's G_r_theta, Eq 29) and the metric (Eq 26).


def _fig5_frame(theta0, phi0):
    """Fig 5's printed unit vectors ``(f_hat, theta_hat, phi_hat)``, each (n, 3)."""
    c0, s0, cp, sp = np.cos(theta0), np.sin(theta0), np.cos(phi0), np.sin(phi0)
    z = 0.0 * c0
    return (np.stack([-c0 * cp, -s0 * cp, -sp], -1), np.stack([-s0, c0, z], -1),
            np.stack([-sp * c0, -sp * s0, cp], -1))


def printed_eq25(theta0, phi0, r_theta, r_phi):
    """Eq 25: ``w = (-c0 cphi0, -s0 cphi0, -sphi0, -r_theta sphi0 c0 + r_phi s0,
    -r_theta sphi0 s0 - r_phi c0, r_theta cphi0)`` per contact, (n, 6)."""
    c0, s0, cp, sp = np.cos(theta0), np.sin(theta0), np.cos(phi0), np.sin(phi0)
    m_x, m_y, m_z = _moments(theta0, phi0, r_theta, r_phi)
    return np.stack([-c0 * cp, -s0 * cp, -sp, m_x, m_y, m_z], axis=-1)


@claim(id="eq25-facet-model", section="§3.1.3", equations=("25", "Fig 5"),
       statement="w = (-cos theta0 cos phi0, -sin theta0 cos phi0, -sin phi0, -r_theta sin phi0 cos theta0 + r_phi sin "
                 "theta0, -r_theta sin phi0 sin theta0 - r_phi cos theta0, r_theta cos phi0)",
       method="symbolic identity with the core's facet_wrench (L = 1) and with p x f in Fig 5's frame",
       printed=printed_eq25)
def check_eq25(printed) -> Finding:
    rng = seeded_rng("eq25-facet-model")
    symbols = facet_symbols(3)

    def core(theta0, phi0, r_theta, r_phi, t):
        return facet_wrench(theta0, r_theta, 1.0, phi0, r_phi)[0]

    def geometry(theta0, phi0, r_theta, r_phi, t):
        # The contact point p = r0 n_hat + r_theta theta_hat + r_phi phi_hat and m = p x f
        # (the r0 n_hat term has no moment: n_hat x f = 0); Fig 5's vectors.
        f, theta_hat, phi_hat = _fig5_frame(theta0, phi0)
        p = theta_hat * np.asarray(r_theta)[..., None] + phi_hat * np.asarray(r_phi)[..., None]
        m = np.stack([p[..., 1] * f[..., 2] - p[..., 2] * f[..., 1], p[..., 2] * f[..., 0] - p[..., 0] * f[..., 2],
                      p[..., 0] * f[..., 1] - p[..., 1] * f[..., 0]], -1)
        return np.concatenate([f, m], axis=-1)

    strip = lambda fn: (lambda theta0, phi0, r_theta, r_phi, t: fn(theta0, phi0, r_theta, r_phi))
    results = [("the core's facet_wrench (L = 1), n=3", compare(strip(printed), core, symbols, rng)),
               ("m = p x f with Fig 5's frame, n=3", compare(strip(printed), geometry, symbols, rng))]
    return combined_finding("Eq 25", results)


def printed_g_r_theta(theta0, phi0):
    """Eq 25's ``G_r_theta^T = (0, 0, 0, -sphi0 c0, -sphi0 s0, cphi0)`` and ``dG/dr_theta = 0``."""
    c0, s0, cp, sp = np.cos(theta0), np.sin(theta0), np.cos(phi0), np.sin(phi0)
    z = 0.0 * c0
    return np.stack([z, z, z, -sp * c0, -sp * s0, cp], -1), np.zeros(np.shape(c0) + (6,))


@claim(id="eq25-g-rtheta", section="§3.1.3", equations=("25",),
       statement="G_r_theta^T = [0, 0, 0, -sin phi0 cos theta0, -sin phi0 sin theta0, cos phi0] and dG_r_theta^T / "
                 "dr_theta = 0",
       method="symbolic first and second derivatives of the core's Eq 25",
       printed=printed_g_r_theta)
def check_g_r_theta(printed) -> Finding:
    rng = seeded_rng("eq25-g-rtheta")
    symbols = facet_symbols(2)

    def derived(theta0, phi0, r_theta, r_phi, t):
        r = spatial_psi(r_theta, r_phi)
        wrench = lambda x: facet_wrench(theta0, x[..., 0], 1.0, phi0, x[..., 1])[0]
        full = gradient_of(wrench, r)
        n = r.shape[0]
        first = np.array([full[i, :, i, 0] for i in range(n)])
        second = second_derivatives_of(wrench, r)  # (n, 6, n, 2, n, 2)
        return np.concatenate([np.ravel(first), np.ravel(second[:, :, :, 0, :, :])])

    def printed_flat(theta0, phi0, r_theta, r_phi, t):
        g, dg = printed(theta0, phi0)
        n = np.shape(theta0)[0]
        return np.concatenate([np.ravel(g), np.zeros(n * 6 * n * n * 2)])

    return combined_finding("G_r_theta and dG_r_theta/dr_theta = 0",
                            [("the core's Eq 25, n=2", compare(printed_flat, derived, symbols, rng))])


def printed_eq29(theta0, phi0):
    """Eq 29: ``G_r_phi,k^T = (0, 0, 0, -sin theta0, cos theta0, 0)`` (and ``dG/dr_phi = 0``)."""
    c0, s0 = np.cos(theta0), np.sin(theta0)
    z = 0.0 * c0
    return np.stack([z, z, z, -s0, c0, z], -1)


def corrected_eq29(theta0, phi0):
    c0, s0 = np.cos(theta0), np.sin(theta0)
    z = 0.0 * c0
    return np.stack([z, z, z, s0, -c0, z], -1)


@claim(id="eq29-g-rphi", section="§3.1.3", equations=("29",),
       statement="G_r_phi,k^T = [0, 0, 0, -sin theta0, cos theta0, 0]",
       method="symbolic derivative of the core's Eq 25 in r_phi",
       printed=printed_eq29)
def check_eq29(printed) -> Finding:
    rng = seeded_rng("eq29-g-rphi")
    symbols = facet_symbols(2)

    def derived(theta0, phi0, r_theta, r_phi, t):
        r = spatial_psi(r_theta, r_phi)
        full = gradient_of(lambda x: facet_wrench(theta0, x[..., 0], 1.0, phi0, x[..., 1])[0], r)
        return np.array([full[i, :, i, 1] for i in range(r.shape[0])])

    def code(theta0, phi0, r_theta, r_phi, t):
        return facet_wrench(theta0, r_theta, 1.0, phi0, r_phi)[1][..., 1]

    wrap = lambda fn: (lambda theta0, phi0, r_theta, r_phi, t: fn(theta0, phi0))
    return combined_finding(
        "Eq 29", [("d w / d r_phi of the core's Eq 25, n=2", compare(wrap(printed), derived, symbols, rng))],
        correction="G_r_phi,k^T = (0, 0, 0, sin theta0, -cos theta0, 0) = (phi_hat x f)^T, the derivative of Eq 25",
        correction_results=[("d w / d r_phi of the core's Eq 25, n=2",
                             compare(wrap(corrected_eq29), derived, symbols, rng)),
                            ("the core's G_r (facet_wrench)", compare(wrap(corrected_eq29), code, symbols, rng))],
        used_in=("drake_grasp.wrench.facet_wrench",))


def printed_eq26(theta0, phi0, r_theta, r_phi, t):
    """Eq 26 as printed: the six squared residual rows with Eq 25's wrenches summed over i."""
    theta0, phi0 = np.asarray(theta0), np.asarray(phi0)
    n = theta0.shape[-1]
    t = np.asarray(t)
    c0, s0, cp, sp = np.cos(theta0), np.sin(theta0), np.cos(phi0), np.sin(phi0)
    m_x, m_y, m_z = _moments(theta0, phi0, r_theta, r_phi)
    rows = [t[0] - (-c0 * cp).sum() / n, t[1] - (-s0 * cp).sum() / n, t[2] - (-sp).sum() / n,
            t[3] - m_x.sum() / n, t[4] - m_y.sum() / n, t[5] - m_z.sum() / n]
    return sum(r * r for r in rows)


@claim(id="eq26-mc-metric", section="§3.1.3", equations=("26",),
       statement="eps_S^MC = [t_fx - (1/n) sum (-cos theta0 cos phi0)]^2 + ... + [t_mz - (1/n) sum r_theta cos phi0]^2",
       method="symbolic identity with Eq 10 of the core's Eq 25",
       printed=printed_eq26)
def check_eq26(printed) -> Finding:
    rng = seeded_rng("eq26-mc-metric")
    symbols = facet_symbols(3)

    def derived(theta0, phi0, r_theta, r_phi, t):
        return facet_metric(theta0, r_theta, t, phi0, r_phi)

    return combined_finding("Eq 26", [("Eq 10 of the core's Eq 25, n=3", compare(printed, derived, symbols, rng))])


# ----------------------------------------------------------------------------
# Convexity in the surface coordinates.


def _facet_hessian_in_r(theta0, phi0, r_theta, r_phi, t):
    """The core's epsilon_MC Hessian in (r_theta_1, r_phi_1, ..., r_theta_n, r_phi_n), (2n, 2n)."""
    r = spatial_psi(r_theta, r_phi)
    n = r.shape[0]
    hessian = hessian_of(lambda x, reference=None: facet_metric(theta0, x[..., 0], t, phi0, x[..., 1]), r)
    return np.asarray(hessian).reshape(2 * n, 2 * n)


def _gram_of_facets(theta0, phi0, r_theta, r_phi):
    """``G^T G`` with ``G`` (6, 2n) the columns G_r_theta,i, G_r_phi,i of the core's Eq 25."""
    _, G = facet_wrench(theta0, r_theta, 1.0, phi0, r_phi)  # (n, 6, 2)
    n = G.shape[0]
    columns = np.concatenate([G[i] for i in range(n)], axis=-1)  # (6, 2n)
    return columns.T @ columns


def printed_mc_hessian(theta0, phi0, r_theta, r_phi):
    """§3.1.3: "the second term in Equation 15 is zero and the resulting Hessian is just G^T G"."""
    return _gram_of_facets(theta0, phi0, r_theta, r_phi)


@claim(id="mc-hessian-gram", section="§3.1.3", equations=("15", "25", "26"),
       statement="the second term in Equation 15 is zero and the resulting Hessian is just G^T G",
       method="symbolic Hessian of the core's eps_MC in (r_theta, r_phi)",
       printed=printed_mc_hessian)
def check_mc_hessian(printed) -> Finding:
    rng = seeded_rng("mc-hessian-gram")
    symbols = facet_symbols(2)

    def printed_form(theta0, phi0, r_theta, r_phi, t):
        return printed(theta0, phi0, r_theta, r_phi)

    def corrected(theta0, phi0, r_theta, r_phi, t):
        n = np.shape(theta0)[0]
        return (2.0 / n**2) * _gram_of_facets(theta0, phi0, r_theta, r_phi)

    def core_generic(theta0, phi0, r_theta, r_phi, t):  # the core's sufficiency_hessian with H = 0
        w, G = facet_wrench(theta0, r_theta, 1.0, phi0, r_phi)
        n = G.shape[0]
        return sufficiency_hessian(G, np.zeros(G.shape + (2,)), residual(w, t)).reshape(2 * n, 2 * n)

    return combined_finding(
        "the MC Hessian in (r_theta, r_phi)",
        [("Hessian of the core's eps_MC, n=2", compare(printed_form, _facet_hessian_in_r, symbols, rng))],
        correction="d2 eps_MC / dr2 = (2/n^2) G^T G (Eq 15's factor; the second term vanishes)",
        correction_results=[("Hessian of the core's eps_MC, n=2", compare(corrected, _facet_hessian_in_r, symbols, rng)),
                            ("the core's sufficiency_hessian, n=2", compare(corrected, core_generic, symbols, rng))],
        used_in=("drake_grasp.sufficiency.sufficiency_hessian", f"{BEHAVIOURS}.moment_closure"))


def printed_globally_convex(hessian):
    """§3.1.3: the moment-closure metric is "globally convex" in the surface coordinates:
    its Hessian is positive semi-definite at every point (smallest eigenvalue >= 0 up to round-off)."""
    return float(np.linalg.eigvalsh(np.asarray(hessian, dtype=float)).min()) >= -1e-12


@claim(id="mc-globally-convex", section="§3.1.3", equations=("25", "26", "29"),
       statement="this result immediately establishes global convexity for the moment closure sufficiency metric; "
                 "dG^T/dr_phi = 0 establishes that the metric is globally convex",
       method="symbolic: the Hessian in r does not depend on r; Gram form; sampled eigenvalues",
       printed=printed_globally_convex)
def check_globally_convex(printed) -> Finding:
    """The Hessian in r is constant (its r-derivatives vanish identically) and equal to
    (2/n^2) G^T G, PSD by the Gram identity; sampled eigenvalues confirm."""
    rng = seeded_rng("mc-globally-convex")
    symbols = facet_symbols(2)
    with quiet():
        values = symbols.symbolic()
        hessian = _facet_hessian_in_r(**values)
        r_vars = [v for name in ("r_theta", "r_phi") for v in np.ravel(symbols.variables[name])]
        derivative = jacobian(hessian, r_vars)
        proof = prove_identity(derivative, np.zeros(derivative.shape), symbols.ring)
    failure = None
    for _ in range(100):
        point = symbols.sample(rng)
        h = np.asarray(_facet_hessian_in_r(**point), dtype=float)
        if not printed(h) and failure is None:
            failure = {"point": {k: rounded(v, 4) for k, v in point.items()},
                       "smallest_eigenvalue": rounded(np.linalg.eigvalsh(h).min(), 9)}
    details = {"hessian_independent_of_r": bool(proof.holds)}
    if proof.holds and failure is None:
        return Finding(HOLDS, "the Hessian of the core's eps_MC in (r_theta, r_phi) is independent of r (proved "
                       "symbolically, n=2, any facets and t) and PSD (Gram form; 100 sampled points, smallest "
                       "eigenvalue >= -1e-12): convex in the surface coordinates", details=details)
    return Finding(FAILS, "the MC metric is not convex in r (or its Hessian depends on r)",
                   counterexample=failure or {"note": "the Hessian in r depends on r"}, details=details)


def printed_positive_definite(hessian):
    """§3.1.3: "This extremum is a global minimum since the metric is convex (positive definite)";
    "the product of any matrix with itself is trivially positive definite": smallest eigenvalue > 0."""
    return float(np.linalg.eigvalsh(np.asarray(hessian, dtype=float)).min()) > 0.0


@claim(id="mc-positive-definite", section="§3.1.3", equations=("27", "30"),
       statement="this extremum is a global minimum since the metric is convex (positive definite); the product of any "
                 "matrix with itself is trivially positive definite",
       method="eigenvalues of the core's MC Hessian in r (plane: two contacts on the square; space: rank, n = 3)",
       printed=printed_positive_definite)
def check_positive_definite(printed) -> Finding:
    rng = seeded_rng("mc-positive-definite")
    square = get_object("square")
    # Plane: two contacts on opposite faces of the square (the core's facet model in r).
    theta0 = np.array([0.0, math.pi])
    L = square.moment_arm
    w, G = facet_wrench(theta0, np.array([0.01, -0.005]), L)
    n = 2
    plane = sufficiency_hessian(G, np.zeros(G.shape + (1,)), residual(w, np.zeros(3)))[:, 0, :, 0]
    eigenvalues, vectors = np.linalg.eigh(plane)
    null = vectors[:, 0]
    # Space: rank of the Hessian (2n x 2n) of the facet metric, n = 3.
    symbols = facet_symbols(3)
    point = symbols.sample(rng)
    space = np.asarray(_facet_hessian_in_r(**point), dtype=float)
    rank = int(np.sum(np.linalg.eigvalsh(space) > 1e-9 * np.abs(space).max()))
    details = {"plane_hessian": rounded(plane, 6), "plane_eigenvalues": rounded(eigenvalues, 6),
               "expected_plane_nonzero_eigenvalue_2_over_n_L2": rounded(2.0 / (n * L * L), 6),
               "space_rank_n3": rank, "space_size": 6}
    if printed(plane) and printed(space):
        return Finding(HOLDS, "the MC Hessians sampled are positive definite", details=details)
    return Finding(
        HOLDS_WITH_CORRECTION,
        f"the core's MC Hessian in r is (2/(n L)^2) 1 1^T in the plane (eigenvalues {eigenvalues[0]:.1f} and "
        f"{eigenvalues[1]:.1f} for two contacts on the square) and has rank {rank} of 6 in space (n=3): only "
        "semi-definite; moving contacts along null(H) (e.g. opposite slides) leaves eps_MC unchanged",
        correction="positive semi-definite, rank <= 3 (rank 1 in the plane): the extremum is a global minimum, "
                   "unique along each coordinate (curvature (2/n^2)|G_r,k|^2 > 0) but a continuum jointly",
        used_in=(f"{BEHAVIOURS}.moment_closure", f"{BEHAVIOURS}.facet_minimizers"),
        counterexample={"object": "square", "theta0": [0.0, 3.1416], "hessian": rounded(plane, 6),
                        "null_vector": rounded(null * np.sign(null[0]), 4)},
        details=details)


def printed_not_convex_in_theta():
    """§3.1.3: "d G_r_theta^T / d theta is not generally convex, but d G_r_theta^T / d r_theta is":
    the MC metric is convex in r_theta but not in the contact angle theta."""
    return True


@claim(id="mc-theta-not-convex", section="§3.1.3", equations=("25",),
       statement="dG_r_theta^T / d theta is not generally convex, but dG_r_theta^T / dr_theta is",
       method="symbolic second derivatives in theta of the core's facet metric at 100 grasps of 4 polygons",
       printed=printed_not_convex_in_theta)
def check_not_convex_in_theta(printed) -> Finding:
    """Search sampled grasps of catalog polygons (the core's facet model of each face, with a
    moment bias) for a negative second derivative along theta_k."""
    rng = seeded_rng("mc-theta-not-convex")
    expected_nonconvex = printed()
    worst, smallest = None, math.inf
    for name in ("square", "regular_hexagon", "irregular_pentagon", "trapezoid"):
        obj = get_object(name)
        for _ in range(25):
            n = int(rng.integers(2, 4))
            theta = interior_angles(obj, rng, n, margin=0.05)
            t = np.array([0.0, 0.0, rng.uniform(-0.9, 0.9)])
            metric = lambda x, reference=None, obj=obj, t=t: sufficiency(
                facet_model_wrench(obj, np.asarray(x)[..., None], reference).w, t)
            h = np.asarray(hessian_of(metric, theta), dtype=float)
            k = int(np.argmin(np.diag(h)))
            if h[k, k] < smallest:
                smallest = float(h[k, k])
                worst = {"object": name, "theta": rounded(theta, 4), "t": rounded(t, 4), "contact": k,
                         "d2eps_dtheta2": rounded(h[k, k], 6)}
    found = smallest < 0.0
    if found == expected_nonconvex:
        return Finding(HOLDS, f"a sampled grasp has d2 eps_MC/d theta_k2 = {smallest:.3g} < 0 (symbolic second "
                       f"derivative of the core's facet metric, {worst['object']}): not convex in theta, while it is "
                       "convex in r (see mc-globally-convex)", details={"example": worst})
    return Finding(FAILS, "no non-convex point in theta was found", counterexample={"smallest": rounded(smallest, 6)})


# ----------------------------------------------------------------------------
# The minimizers: Eq 27 (r_bar_theta, theta*) and Eq 30 (r*_phi, phi*).


def _slope_at(theta0, phi0, r_theta, r_phi, t, k, coordinate):
    """``d eps_MC / d r_c,k`` at the given surface coordinates, from the core's Eq 11 (G_r, rho)."""
    from ..sufficiency import sufficiency_gradient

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
        comparison = compare(reference_form, code_form, symbols, rng, symbolic=False)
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
              "code's facet_minimizers compared",
       printed=printed_eq27_r)
def check_eq27_r(printed) -> Finding:
    return _minimizer_check("eq27-r-theta-star", printed, 0, None, None, ())


def printed_eq27_theta(r_star, r0):
    """Eq 27: ``theta_k* = tan^-1(r*_theta,k / r0)``."""
    return np.arctan(r_star / r0)


@claim(id="eq27-theta-star", section="§3.1.3", equations=("27",),
       statement="theta_k* = tan^-1(r*_theta,k / r0)",
       method="scans along theta_k of the core's planar facet metric on 4 polygons",
       printed=printed_eq27_theta)
def check_eq27_theta(printed) -> Finding:
    """Scans of the core's planar facet metric along theta_k (faces fixed) on catalog polygons:
    the printed theta_k*, theta0 + atan(r*/r0) and the code's target against the scan's minimum."""
    rng = seeded_rng("eq27-theta-star")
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
                from ..sufficiency import sufficiency_gradient, sufficiency_hessian_diagonal

                rho = residual(w, t)
                r_star = r[k] - sufficiency_gradient(G, rho)[k, 0] / sufficiency_hessian_diagonal(G, None, rho)[k, 0]
                printed_angle = float(printed(r_star, r0[k]))
                excess = at(printed_angle) - best
                corrected_excess = max(corrected_excess, at(theta0[k] + math.atan(r_star / r0[k])) - best)
                code_excess = max(code_excess, at(float(out.target[k, 0])) - best)
                if excess > largest:
                    largest = excess
                    worst = {"object": name, "theta": rounded(theta, 4), "t": rounded(t, 4), "contact": k,
                             "theta0": rounded(theta0[k], 4), "printed_theta_star": rounded(printed_angle, 4),
                             "metric_at_printed": rounded(at(printed_angle), 6), "scan_minimum": rounded(best, 6)}
    tolerance = 1e-9
    details = {"corrected_excess": rounded(max(corrected_excess, 0.0), 9), "code_excess": rounded(max(code_excess, 0.0), 9)}
    if largest <= tolerance:
        return Finding(HOLDS, "the printed theta_k* is the minimum on every scan", details=details)
    if corrected_excess <= tolerance and code_excess <= tolerance:
        return Finding(HOLDS_WITH_CORRECTION,
                       "scans along theta_k of the core's facet metric (4 polygons, 40 grasps): the printed angle is "
                       "off by the face's theta0 (the metric there exceeds the scan's minimum); theta0 + atan(r*/r0) "
                       "and the code's target are at or below the minimum on every scan",
                       correction="theta_k* = theta0 + tan^-1(r*_theta,k / r0): the printed angle is measured from the "
                                  "face perpendicular (in space: the direction of p* = r0 n + r_theta* theta_hat + "
                                  "r_phi* phi_hat)",
                       used_in=(f"{BEHAVIOURS}.moment_closure", f"{BEHAVIOURS}.spatial_moment_closure"),
                       counterexample=worst, details=details)
    return Finding(FAILS, "neither the printed nor the corrected angle is the minimum", counterexample=worst,
                   details=details)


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
              "facet_minimizers compared",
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


@claim(id="eq30-phi-star", section="§3.1.3", equations=("30",),
       statement="phi_k* = tan^-1(r*_phi,k / r0)",
       method="elevation of the minimizing facet point in Fig 5's frame at 250 random facets",
       printed=printed_eq30_phi)
def check_eq30_phi(printed) -> Finding:
    """The elevation of the minimizing facet point ``p* = r0 n_hat + r_theta theta_hat + r*_phi phi_hat``
    (Fig 5's frame) against the printed angle and the perpendicular-relative ``phi0 + atan(r*/r0)``."""
    rng = seeded_rng("eq30-phi-star")
    largest, worst, relative_worst = -1.0, None, 0.0
    for _ in range(200):
        theta0, phi0 = rng.uniform(0, 2 * math.pi), rng.uniform(-1.0, 1.0)
        r0, r_theta, r_star = 0.04, rng.uniform(-0.02, 0.02), rng.uniform(-0.02, 0.02)
        f, theta_hat, phi_hat = (np.asarray(v, dtype=float) for v in _fig5_frame(np.array([theta0]), np.array([phi0])))
        p = -r0 * f[0] + r_theta * theta_hat[0] + r_star * phi_hat[0]
        elevation = math.atan2(p[2], math.hypot(p[0], p[1]))
        error = abs(float(printed(r_star, r0)) - elevation)
        relative_worst = max(relative_worst, abs(phi0 + math.atan(r_star / r0) - elevation))
        if error > largest:
            largest = error
            worst = {"theta0": rounded(theta0, 4), "phi0": rounded(phi0, 4), "r0": r0, "r_theta": rounded(r_theta, 5),
                     "r_phi_star": rounded(r_star, 5), "printed_phi_star": rounded(printed(r_star, r0), 4),
                     "elevation_of_p_star": rounded(elevation, 4)}
    on_meridian = 0.0
    for _ in range(50):  # r_theta = 0: phi0 + atan(r*/r0) is exact
        theta0, phi0 = rng.uniform(0, 2 * math.pi), rng.uniform(-1.0, 1.0)
        r0, r_star = 0.04, rng.uniform(-0.02, 0.02)
        f, theta_hat, phi_hat = (np.asarray(v, dtype=float) for v in _fig5_frame(np.array([theta0]), np.array([phi0])))
        p = -r0 * f[0] + r_star * phi_hat[0]
        on_meridian = max(on_meridian, abs(phi0 + math.atan(r_star / r0) - math.atan2(p[2], math.hypot(p[0], p[1]))))
    details = {"perpendicular_relative_error_max": rounded(relative_worst, 4),
               "on_meridian_error_max": rounded(on_meridian, 12)}
    if largest < 1e-9:
        return Finding(HOLDS, "the printed phi* is the elevation of p*", details=details)
    code = getattr(behaviours, "spatial_moment_closure", None)
    if code is not None:
        return Finding(
            HOLDS_WITH_CORRECTION,
            f"200 random facets: the printed angle misses the elevation of p* by up to {largest:.3f} rad; "
            f"phi0 + atan(r*/r0) is exact on the meridian (r_theta = 0, error <= {max(on_meridian, 1e-12):.0e}) "
            f"but off by up to {relative_worst:.3f} rad elsewhere",
            correction="phi_k* = atan2(p*_z, (p*_x^2 + p*_y^2)^(1/2)) of p* = r0 n_hat + r_theta theta_hat + r*_phi "
                       "phi_hat (= phi0 + tan^-1(r*_phi/r0) only when r_theta = 0)",
            used_in=(f"{BEHAVIOURS}.spatial_moment_closure",), counterexample=worst, details=details)
    return Finding(FAILS, f"the printed angle misses the elevation of p* by up to {largest:.3f} rad",
                   counterexample=worst, correction="phi_k* = elevation of p* = r0 n + r_theta theta_hat + r*_phi phi_hat",
                   details=details)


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
                       f"exact metric at {count} sampled grasps of 5 polygons (same minima along each face)")
    return Finding(FAILS, "the MC regulator is not Eq 28 or descends the wrong way",
                   counterexample=violation or mismatch)


def cap_configuration():
    """One contact on the cube's top facet at (r_theta, r_phi) = (0.01, -0.01) with a task wrench whose
    facet minimizer is (0.01, +0.01): the same elevation, across the pole in azimuth."""
    from ..solids import get_solid
    from ..wrench import facet_frame

    cube = get_solid("cube")
    top = int(np.argmax(cube.face_normal_angles[:, 1]))
    theta0, phi0 = cube.face_normal_angles[top]
    normal, theta_hat, phi_hat = (np.array(v, dtype=float) for v in facet_frame(theta0, phi0))
    r0, arm = cube.face_distances[top], cube.moment_arm
    point = r0 * normal + 0.01 * theta_hat - 0.01 * phi_hat
    psi = np.array([[math.atan2(point[1], point[0]), math.atan2(point[2], math.hypot(point[0], point[1]))]])
    f = -normal
    task = np.concatenate([f, np.cross(0.01 * theta_hat + 0.01 * phi_hat, f) / arm])
    return cube, psi, task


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
    from ..solids import get_solid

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
                      "printed_phi_slope": "infinite" if not math.isfinite(printed_slope) else rounded(printed_slope, 3),
                      "code_slope_norm": rounded(code_slope, 6)}
    diverges = not printed_slope < 1e3 * max(1.0, code_slope)
    details = {"contacts_near_target": near_count, "code_descends_near_target": near_failure is None,
               "contacts_far_from_target": far_count, "far_contacts_where_the_code_step_ascends": far_ascents,
               "far_example": far_example}
    if not diverges:
        return Finding(HOLDS, "the per-coordinate Eq 31 stays bounded at the cap configuration", details=details)
    if near_failure is None:
        return Finding(HOLDS_WITH_CORRECTION,
                       "on the cube's top facet, a target across the pole at the same elevation gives phi_k - phi_k* = "
                       f"0 with an excess {excess:.3g}: the printed slope is infinite; the code's 2-D Appendix B "
                       f"regulator has norm {code_slope:.3g} there and descends the exact metric (AutoDiffXd) at all "
                       f"{near_count} sampled cube contacts within 0.2 rad of their targets (farther away, near a pole, "
                       f"its step ascends at {far_ascents} of {far_count}: see details)",
                       correction="one 2-D quadratic regulator per contact, eps* + a (psi - psi*)^T M (psi - psi*) with "
                                  "M = J^T J of the facet metric pulled back to (theta, phi); Eq 28 in the plane",
                       used_in=(f"{BEHAVIOURS}.metric_quadratic_regulator_gradient",
                                f"{BEHAVIOURS}.spatial_moment_closure"),
                       counterexample=counterexample, details=details)
    return Finding(FAILS, "the printed Eq 31 diverges and the code's regulator does not descend near its target",
                   counterexample=near_failure, details=details)
