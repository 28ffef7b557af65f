"""Claims of §3.1.3: the moment-closure facet model, its Jacobians, metric and convexity (Eq 25, 26, 29).

Derivations are the core's ``facet_wrench`` (Eq 25, with ``moment_arm = 1``,
the paper's unnormalized moment ``r x f``), its metric (Eq 10 → Eq 26) and
symbolic derivatives of it: the metric is convex in the surface coordinates
(r_theta, r_phi), not in the contact angles. The minimizers and the
regulator (Eq 27, 28, 30, 31) are in
:mod:`~drake_grasp.claims.moment_closure_gradient_claims`.
"""

from __future__ import annotations

import math

import numpy as np

from drake_grasp.geometry.catalog import get_object
from drake_grasp.model.sufficiency import residual, sufficiency, sufficiency_hessian
from drake_grasp.base.wrench import facet_model_wrench, facet_wrench
from drake_grasp.claims.compare import combined_finding, compare, quiet, refutation_evidence
from drake_grasp.claims.findings import (
    BEHAVIOURS,
    COUNTEREXAMPLE,
    FAILS,
    HOLDS,
    HOLDS_WITH_CORRECTION,
    NUMERICAL,
    PROOF,
    Finding,
    seeded_rng,
)
from drake_grasp.claims.models import (
    facet_metric,
    facet_symbols,
    gradient_of,
    hessian_of,
    interior_angles,
    second_derivatives_of,
    spatial_psi,
)
from drake_grasp.claims.registry import claim
from drake_grasp.claims.symbolic import Symbols, jacobian, prove_identity, rounded


def _moments(theta0, phi0, r_theta, r_phi):
    """Eq 25's ``(m_x, m_y, m_z)`` per contact as printed (the printed Eq 25 and Eq 26 use them)."""
    c0, s0, cp, sp = np.cos(theta0), np.sin(theta0), np.cos(phi0), np.sin(phi0)
    return (-r_theta * sp * c0 + r_phi * s0, -r_theta * sp * s0 - r_phi * c0, r_theta * cp)


# ----------------------------------------------------------------------------
# Eq 25, its Jacobians (Eq 25's G_r_theta, Eq 29) and the metric (Eq 26).


def fig5_frame(theta0, phi0):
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
        f, theta_hat, phi_hat = fig5_frame(theta0, phi0)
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
        used_in=("drake_grasp.base.wrench.facet_wrench",))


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
        used_in=("drake_grasp.model.sufficiency.sufficiency_hessian", f"{BEHAVIOURS}.moment_closure"))


def printed_globally_convex(hessian):
    """§3.1.3: the moment-closure metric is "globally convex" in the surface coordinates:
    its Hessian is positive semi-definite at every point (smallest eigenvalue >= 0 up to round-off)."""
    return float(np.linalg.eigvalsh(np.asarray(hessian, dtype=float)).min()) >= -1e-12


def _gram_form(theta0, phi0, r_theta, r_phi, t, y):
    """``y^T H y`` of the core's eps_MC Hessian in r and ``(2/n^2) |G y|^2`` (``G`` the core's G_r columns)."""
    hessian = _facet_hessian_in_r(theta0, phi0, r_theta, r_phi, t)
    _, G = facet_wrench(theta0, r_theta, 1.0, phi0, r_phi)  # (n, 6, 2)
    n = G.shape[0]
    columns = np.concatenate([G[i] for i in range(n)], axis=-1)  # (6, 2n)
    Gy = columns @ np.asarray(y)
    return np.asarray(y) @ hessian @ np.asarray(y), (2.0 / n**2) * (Gy @ Gy)


@claim(id="mc-globally-convex", section="§3.1.3", equations=("25", "26", "29"),
       statement="this result immediately establishes global convexity for the moment closure sufficiency metric; "
                 "dG^T/dr_phi = 0 establishes that the metric is globally convex",
       method="symbolic: the Hessian in r does not depend on r, and y^T H y = (2/n^2)|G y|^2 (a sum of squares); the "
              "printed predicate at sampled points",
       printed=printed_globally_convex)
def check_globally_convex(printed) -> Finding:
    """The Hessian in r is constant (its r-derivatives vanish identically) and its quadratic form
    is (2/n^2) |G y|^2, a sum of squares (proved); the printed predicate at sampled points."""
    rng = seeded_rng("mc-globally-convex")
    symbols = facet_symbols(2)
    with quiet():
        values = symbols.symbolic()
        hessian = _facet_hessian_in_r(**values)
        r_vars = [v for name in ("r_theta", "r_phi") for v in np.ravel(symbols.variables[name])]
        derivative = jacobian(hessian, r_vars)
        proof = prove_identity(derivative, np.zeros(derivative.shape), symbols.ring)
    form_symbols = facet_symbols(2)
    form_symbols = type(form_symbols)(angles=form_symbols.angles, reals={**form_symbols.reals,
                                                                         "y": ((4,), -1.0, 1.0)})
    gram = compare(lambda **v: _gram_form(**v)[0], lambda **v: _gram_form(**v)[1], form_symbols, rng)
    failure = None
    for _ in range(100):
        point = symbols.sample(rng)
        with quiet():
            h = np.asarray(_facet_hessian_in_r(**point), dtype=float)
        if not printed(h) and failure is None:
            failure = {"point": {k: rounded(v, 4) for k, v in point.items()},
                       "smallest_eigenvalue": rounded(np.linalg.eigvalsh(h).min(), 9)}
    proved = proof.holds and gram.identical and gram.method != "sampled"
    details = {"hessian_independent_of_r": bool(proof.holds), "quadratic_form_is_a_sum_of_squares": bool(proved)}
    if proved and failure is None:
        return Finding(HOLDS, "the Hessian of the core's eps_MC in (r_theta, r_phi) is independent of r and its "
                       "quadratic form is y^T H y = (2/n^2)|G y|^2, a sum of squares (both proved symbolically, n=2, "
                       "any facets and t): PSD everywhere, convex in the surface coordinates; the printed predicate "
                       "holds at 100 sampled points", details=details, evidence_class=PROOF)
    return Finding(FAILS, "the MC metric is not convex in r (or its Hessian depends on r)",
                   counterexample=failure or {"note": "the Hessian in r depends on r"}, details=details,
                   **({"evidence_class": COUNTEREXAMPLE} if failure else refutation_evidence(proof, gram)))


def printed_positive_definite(hessian):
    """§3.1.3: "This extremum is a global minimum since the metric is convex (positive definite)";
    "the product of any matrix with itself is trivially positive definite": smallest eigenvalue > 0."""
    return float(np.linalg.eigvalsh(np.asarray(hessian, dtype=float)).min()) > 0.0


def _planar_facet_hessian(theta0, r, t, L):
    """The core's planar eps_MC Hessian in r (n, n) for facet angles theta0 and moment arm L."""
    w, G = facet_wrench(theta0, r, L)
    return sufficiency_hessian(G, np.zeros(G.shape + (1,)), residual(w, t))[:, 0, :, 0]


def _null_vector(theta0, phi0):
    """A null vector of the core's G_r (6 x 2n) in space, supported on the first two contacts: the
    generalized cross product of the four moment columns (their 3 x 3 minors, alternating signs)."""
    _, G = facet_wrench(theta0, 0.0 * np.asarray(theta0), 1.0, phi0, 0.0 * np.asarray(phi0))
    block = np.concatenate([G[0, 3:], G[1, 3:]], axis=-1)  # (3, 4) moment rows of contacts 1, 2
    minors = []
    for j in range(4):
        m = np.delete(block, j, axis=1)
        minors.append((-1) ** j * (m[0, 0] * (m[1, 1] * m[2, 2] - m[1, 2] * m[2, 1])
                                   - m[0, 1] * (m[1, 0] * m[2, 2] - m[1, 2] * m[2, 0])
                                   + m[0, 2] * (m[1, 0] * m[2, 1] - m[1, 1] * m[2, 0])))
    n = np.shape(theta0)[0]
    return np.concatenate([np.array(minors, dtype=object), np.zeros(2 * n - 4)])


@claim(id="mc-positive-definite", section="§3.1.3", equations=("27", "30"),
       statement="this extremum is a global minimum since the metric is convex (positive definite); the product of any "
                 "matrix with itself is trivially positive definite",
       method="symbolic: the core's MC Hessian in r is (2/(n L)^2) 1 1^T in the plane with the null vector (1, -1); "
              "in space its force rows vanish and a null vector is exhibited (n = 3); the printed predicate at examples",
       printed=printed_positive_definite)
def check_positive_definite(printed) -> Finding:
    """Singular everywhere (explicit null vectors, proved), positive semi-definite (Gram form, see
    mc-globally-convex); the printed predicate at two contacts on the square and a sampled facet
    configuration in space."""
    rng = seeded_rng("mc-positive-definite")
    square = get_object("square")
    plane_symbols = Symbols(angles={"theta0": (2,)}, reals={"r": ((2,), -0.05, 0.05), "t": ((3,), -0.4, 0.4),
                                                            "L": ((), 0.02, 0.2)}, positive=("L",))
    n = 2
    plane_results = [
        ("plane: H = (2/(n L)^2) 1 1^T, n=2, any facets, L and t",
         compare(lambda theta0, r, t, L: _planar_facet_hessian(theta0, r, t, L),
                 lambda theta0, r, t, L: (2.0 / (n * n * L * L)) * np.ones((2, 2)), plane_symbols, rng)),
        ("plane: H (1, -1) = 0", compare(lambda theta0, r, t, L: _planar_facet_hessian(theta0, r, t, L) @ np.array(
            [1.0, -1.0]), lambda theta0, r, t, L: np.zeros(2), plane_symbols, rng))]
    symbols = facet_symbols(3)
    space_results = [
        ("space: the force rows of G_r vanish, n=3",
         compare(lambda theta0, phi0, r_theta, r_phi, t: facet_wrench(theta0, r_theta, 1.0, phi0, r_phi)[1][:, :3],
                 lambda theta0, phi0, r_theta, r_phi, t: np.zeros((3, 3, 2)), symbols, rng)),
        ("space: H v = 0 for the generalized cross product v of two contacts' moment columns, n=3",
         compare(lambda theta0, phi0, r_theta, r_phi, t: _facet_hessian_in_r(theta0, phi0, r_theta, r_phi, t) @
                 _null_vector(theta0, phi0), lambda theta0, phi0, r_theta, r_phi, t: np.zeros(6), symbols, rng))]
    theta0 = np.array([0.0, math.pi])
    L = square.moment_arm
    plane = _planar_facet_hessian(theta0, np.array([0.01, -0.005]), np.zeros(3), L)
    eigenvalues, vectors = np.linalg.eigh(plane)
    null = vectors[:, 0]
    point = symbols.sample(rng)
    with quiet():
        space = np.asarray(_facet_hessian_in_r(**point), dtype=float)
    witness = np.asarray(_null_vector(point["theta0"], point["phi0"]), dtype=float)
    rank = int(np.sum(np.linalg.eigvalsh(space) > 1e-9 * np.abs(space).max()))
    details = {"plane_hessian": rounded(plane, 6), "plane_eigenvalues": rounded(eigenvalues, 6),
               "expected_plane_nonzero_eigenvalue_2_over_n_L2": rounded(2.0 / (n * L * L), 6),
               "space_rank_n3": rank, "space_size": 6, "space_null_vector_norm": rounded(np.linalg.norm(witness), 6)}
    proofs = plane_results + space_results
    proved = all(c.identical and c.method != "sampled" for _, c in proofs) and np.linalg.norm(witness) > 1e-6
    if printed(plane) and printed(space):
        evidence = PROOF if proved else NUMERICAL
        return Finding(HOLDS, "the MC Hessians at the examples satisfy the printed predicate" + (
            "; PSD with the null vectors proved" if proved else ""), details=details, evidence_class=evidence,
            why_numerical=None if proved else "the null vectors were not proved")
    if not proved:
        return Finding(HOLDS_WITH_CORRECTION if rank < 6 else FAILS,
                       "the MC Hessians at the examples are singular (eigenvalues)",
                       correction="positive semi-definite", used_in=(f"{BEHAVIOURS}.moment_closure",),
                       counterexample={"hessian": rounded(plane, 6)}, details=details, evidence_class=NUMERICAL,
                       why_numerical="the null vectors were not proved")
    return Finding(
        HOLDS_WITH_CORRECTION,
        f"the core's MC Hessian in r is (2/(n L)^2) 1 1^T in the plane with H (1, -1) = 0, and in space its force rows "
        f"vanish and H v = 0 for an explicit v != 0 (all proved symbolically: singular everywhere, rank {rank} of 6 "
        f"at a sample, n=3); eigenvalues {eigenvalues[0]:.1f} and {eigenvalues[1]:.1f} for two contacts on the square: "
        "only semi-definite (Gram form, mc-globally-convex); moving contacts along null(H) (e.g. opposite slides) "
        "leaves eps_MC unchanged",
        correction="positive semi-definite, rank <= 3 (rank 1 in the plane): the extremum is a global minimum, "
                   "unique along each coordinate (curvature (2/n^2)|G_r,k|^2 > 0) but a continuum jointly",
        used_in=(f"{BEHAVIOURS}.moment_closure", f"{BEHAVIOURS}.facet_minimizers"),
        counterexample={"object": "square", "theta0": [0.0, 3.1416], "hessian": rounded(plane, 6),
                        "null_vector": rounded(null * np.sign(null[0]), 4)},
        details=details, evidence_class=PROOF)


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
                       "convex in r (see mc-globally-convex); the witness proves the non-convexity",
                       details={"example": worst}, evidence_class=COUNTEREXAMPLE)
    if found:
        return Finding(FAILS, f"the printed convexity in theta fails at a sampled grasp (d2 eps_MC/d theta_k2 = "
                       f"{smallest:.3g} < 0)", counterexample={"example": worst}, evidence_class=COUNTEREXAMPLE)
    return Finding(FAILS, "no non-convex point in theta was found", counterexample={"smallest": rounded(smallest, 6)},
                   evidence_class=NUMERICAL, why_numerical="a search of sampled grasps found no negative curvature")


# ----------------------------------------------------------------------------
# The cube's cap: a target across the pole (Eq 31's check and the behaviour tests use it).


def cap_configuration():
    """One contact on the cube's top facet at (r_theta, r_phi) = (0.01, -0.01) with a task wrench whose
    facet minimizer is (0.01, +0.01): the same elevation, across the pole in azimuth."""
    from drake_grasp.geometry.catalog import get_solid
    from drake_grasp.base.wrench import facet_frame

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
