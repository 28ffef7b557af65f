"""Claims of §3.1.1: the sufficiency metric's gradient and Hessian (Eq 11–15, Fig 2).

The derivation is always the math core's metric (``sufficiency`` of a core
wrench model) differentiated by ``pydrake.symbolic.Jacobian`` (proofs) or
``AutoDiffXd`` (sampled, for the exact polygon model whose face choice is
discrete); each printed formula is encoded just above its check, from the
core's model quantities ``G`` (Eq 11) and ``H = dG/dtheta``.
"""

from __future__ import annotations

import math

import numpy as np

from drake_grasp.geometry.catalog import get_object
from drake_grasp.model.sufficiency import residual, sufficiency, sufficiency_gradient, sufficiency_hessian
from drake_grasp.base.wrench import exact_wrench, facet_wrench, first_harmonic_wrench
from drake_grasp.claims.compare import combined_finding, compare
from drake_grasp.claims.findings import COUNTEREXAMPLE, FAILS, HOLDS, NUMERICAL, PROOF, Finding, seeded_rng
from drake_grasp.claims.models import (
    exact_metric,
    facet_metric,
    facet_symbols,
    force_closure_metric,
    gradient_of,
    hessian_of,
    jet_symbols,
    jet_wrench,
    planar_symbols,
    spatial_psi,
    spatial_symbols,
)
from drake_grasp.claims.registry import claim
from drake_grasp.claims.sos import order_of_magnitude
from drake_grasp.claims.symbolic import Symbols, rounded

#: Polygons of the catalog on which the exact-model checks are sampled.
SAMPLED_POLYGONS = ("square", "irregular_pentagon", "trapezoid")


def _planar_model_parts(model, t):
    """(G, dG, rho) of a planar wrench model: (n, m), (n, m), (m,)."""
    return model.G[..., 0], model.H[..., 0, 0], residual(model.w, t)


# ----------------------------------------------------------------------------
# Eq 11–12: the gradient.


def printed_eq11(G, rho):
    """Eq 11–12 as printed: ``d eps / d theta_i = -(2/n) G_i^T rho`` (G: (n, m, d), rho: (m,))."""
    G = np.asarray(G)
    n = G.shape[-3]
    return (-2.0 / n) * (G * np.asarray(rho)[..., None, :, None]).sum(axis=-2)


@claim(id="eq11-12-gradient", section="§3.1.1", equations=("11", "12"),
       statement="d eps_S / d theta_i = -(2/n) (t - (1/n) sum w_i)^T d w_i/d theta_i = -(2/n) G_i^T rho; d eps_S / d "
                 "theta = -(2/n) G^T rho",
       method="symbolic Jacobian of the core's epsilon_S (first-harmonic and facet models, and a generic wrench model "
              "whose value and derivatives at the point are indeterminates) with sin/cos reduction; AutoDiffXd on the "
              "exact polygon models (corroboration)",
       printed=printed_eq11)
def check_gradient(printed) -> Finding:
    rng = seeded_rng("eq11-12-gradient")
    results = []

    def fc_printed(theta, t):
        model = first_harmonic_wrench(np.asarray(theta)[..., None])
        return printed(model.G, residual(model.w, t))[..., 0]

    def fc_derived(theta, t):
        return gradient_of(lambda x: force_closure_metric(x, t), theta)

    results.append(("FC model plane n=3",
                    compare(fc_printed, fc_derived, planar_symbols(3), rng)))

    def spatial_printed(theta, phi, t):
        model = first_harmonic_wrench(spatial_psi(theta, phi))
        return printed(model.G, residual(model.w, t))

    def spatial_derived(theta, phi, t):
        return gradient_of(lambda x: sufficiency(first_harmonic_wrench(x).w, t), spatial_psi(theta, phi))

    results.append(("FC model space n=2",
                    compare(spatial_printed, spatial_derived, spatial_symbols(2), rng)))

    def facet_printed(theta0, phi0, r_theta, r_phi, t):
        w, G = facet_wrench(theta0, r_theta, 1.0, phi0, r_phi)
        return printed(G, residual(w, t))

    def facet_derived(theta0, phi0, r_theta, r_phi, t):
        r = spatial_psi(r_theta, r_phi)
        return gradient_of(lambda x: facet_metric(theta0, x[..., 0], t, phi0, x[..., 1]), r)

    results.append(("facet model (r_theta, r_phi) n=2",
                    compare(facet_printed, facet_derived, facet_symbols(2), rng)))

    def jet_printed(x, a, b, t):
        model = jet_wrench(x, a, b)
        return printed(model.G, residual(model.w, t))

    def jet_derived(x, a, b, t):
        return gradient_of(lambda y: sufficiency(jet_wrench(y, a, b).w, t), x)

    results.append(("any wrench model (generic first-order jets, d = 2) n=3",
                    compare(jet_printed, jet_derived, jet_symbols(3, d=2), rng)))

    def code_gradient(x, a, b, t):
        model = jet_wrench(x, a, b)
        return sufficiency_gradient(model.G, residual(model.w, t))

    results.append(("the core's sufficiency_gradient (generic first-order jets, d = 2) n=3",
                    compare(jet_printed, code_gradient, jet_symbols(3, d=2), rng)))
    corroboration = []
    for name in SAMPLED_POLYGONS:
        obj = get_object(name)

        def exact_printed(theta, t, obj=obj):
            model = exact_wrench(obj, np.asarray(theta)[..., None])
            return printed(model.G, residual(model.w, t))[..., 0]

        def exact_derived(theta, t, obj=obj):
            return gradient_of(lambda x: exact_metric(obj, x, t), theta)

        corroboration.append((f"the core's exact {name.replace('_', ' ')} n=3 (AutoDiffXd)",
                              compare(exact_printed, exact_derived, planar_symbols(3), rng, symbolic=False)))
    return combined_finding("Eq 11-12 against the derivative of the core's epsilon_S", results,
                            corroboration=corroboration)


# ----------------------------------------------------------------------------
# Eq 13–15: the Hessian.


def _hessian_results(printed_matrix, rng):
    """Printed Hessian forms against the second derivatives of the core metric (planar).

    ``printed_matrix(model, t, drho)`` gets the core's wrench model, the bias and
    ``d rho / d theta`` (m, n), the derivative of the core's residual. Returns
    ``(results, corroboration)``: the proofs (the first-harmonic model, and a
    generic model whose value and first two derivatives at the point are
    indeterminates) and the samples of the core's exact polygon models.
    """
    results, corroboration = [], []

    def fc_printed(theta, t):
        model = first_harmonic_wrench(np.asarray(theta)[..., None])
        drho = gradient_of(lambda x: residual(first_harmonic_wrench(x[..., None]).w, t), theta)
        return printed_matrix(model, t, drho)

    def fc_derived(theta, t):
        return hessian_of(lambda x, reference=None: force_closure_metric(x, t), theta)

    results.append(("FC model plane n=3", compare(fc_printed, fc_derived, planar_symbols(3), rng)))

    def jet_printed(x, a, b, c, t):
        model = jet_wrench(x, a, b, c)
        drho = gradient_of(lambda y: residual(jet_wrench(y[:, None], a, b, c).w, t), x[:, 0])
        return printed_matrix(model, t, drho)

    def jet_derived(x, a, b, c, t):
        return hessian_of(lambda y, reference=None: sufficiency(jet_wrench(y[:, None], a, b, c).w, t), x[:, 0])

    results.append(("any wrench model (generic second-order jets) n=3",
                    compare(jet_printed, jet_derived, jet_symbols(3, quadratic=True), rng)))
    for name in SAMPLED_POLYGONS:
        obj = get_object(name)

        def exact_printed(theta, t, obj=obj):
            model = exact_wrench(obj, np.asarray(theta)[..., None])
            drho = gradient_of(lambda x: residual(exact_wrench(obj, x[..., None]).w, t), theta)
            return printed_matrix(model, t, drho)

        def exact_derived(theta, t, obj=obj):
            return hessian_of(lambda x, reference=None: exact_metric(obj, x, t, reference), theta)

        corroboration.append((f"the core's exact {name.replace('_', ' ')} n=3",
                              compare(exact_printed, exact_derived, planar_symbols(3), rng, samples=16,
                                      symbolic=False)))
    return results, corroboration


def printed_eq14(G, dG, rho, drho):
    """Eq 14 as printed (planar, one theta per contact), an (n, n) matrix.

    Diagonal, first line: ``-(2/n) [dG_i^T/dtheta_i rho + G_i^T drho/dtheta_i]``;
    off-diagonal: ``(2/n^2) G_i^T G_j``.

    Args:
        G, dG: (n, m) the contact wrench Jacobians and their derivatives.
        rho: (m,) residual; drho: (m, n) its derivatives ``d rho / d theta_i``.
    """
    G, dG, drho = np.asarray(G), np.asarray(dG), np.asarray(drho)
    n = G.shape[0]
    out = np.empty((n, n), dtype=np.result_type(G, dG, drho, object if G.dtype == object else float))
    for i in range(n):
        for j in range(n):
            if i == j:
                out[i, i] = (-2.0 / n) * ((dG[i] * rho).sum() + (G[i] * drho[:, i]).sum())
            else:
                out[i, j] = (2.0 / n**2) * (G[i] * G[j]).sum()
    return out


def printed_eq14_second_line(G, dG, rho):
    """Eq 14's diagonal, second line: ``(2/n) [G_i^T G_i / n - dG_i^T/dtheta_i rho]``, (n,)."""
    G, dG = np.asarray(G), np.asarray(dG)
    n = G.shape[0]
    return np.array([(2.0 / n) * ((G[i] * G[i]).sum() / n - (dG[i] * rho).sum()) for i in range(n)],
                    dtype=object if G.dtype == object else float)


@claim(id="eq13-14-hessian-entries", section="§3.1.1", equations=("13", "14"),
       statement="d2 eps/d theta_i2 = -(2/n)[dG_i^T/d theta_i rho + G_i^T d rho/d theta_i] = (2/n)[G_i^T G_i / n - "
                 "dG_i^T/d theta_i rho]; d2 eps/d theta_i d theta_j = (2/n^2) G_i^T G_j",
       method="symbolic second derivatives of the core's epsilon_S (proofs for the first-harmonic model and for a "
              "generic model whose value and first two derivatives are indeterminates; evaluated at samples for the "
              "exact polygon models, corroboration)",
       printed=(printed_eq14, printed_eq14_second_line))
def check_hessian_entries(printed) -> Finding:
    rng = seeded_rng("eq13-14-hessian-entries")
    first_line, second_line = printed

    def matrix(model, t, drho):
        G, dG, rho = _planar_model_parts(model, t)
        return first_line(G, dG, rho, drho)

    def second(model, t, drho):
        G, dG, rho = _planar_model_parts(model, t)
        out = np.array(first_line(G, dG, rho, drho), dtype=object)
        diagonal = second_line(G, dG, rho)
        for i in range(len(diagonal)):
            out[i, i] = diagonal[i]
        return out

    results, corroboration = _hessian_results(matrix, rng)
    second_results, second_corroboration = _hessian_results(second, rng)
    results += [(label + ", diagonal second line", c) for label, c in second_results]

    def printed_entries(x, a, b, c, t):
        model = jet_wrench(x, a, b, c)
        drho = gradient_of(lambda y: residual(jet_wrench(y[:, None], a, b, c).w, t), x[:, 0])
        return second(model, t, drho)

    def code_entries(x, a, b, c, t):
        model = jet_wrench(x, a, b, c)
        return sufficiency_hessian(model.G, model.H, residual(model.w, t))[:, 0, :, 0]

    results.append(("the core's sufficiency_hessian (generic second-order jets) n=3",
                    compare(printed_entries, code_entries, jet_symbols(3, quadratic=True), rng)))
    corroboration += [(label + ", diagonal second line", c) for label, c in second_corroboration]
    return combined_finding("Eq 13-14 (both lines of the diagonal, off-diagonal) against the second "
                            "derivatives of the core's epsilon_S", results, corroboration=corroboration)


def printed_eq15(G, dG, rho):
    """Eq 15 as printed: ``(2/n^2) G^T G - (2/n) diag(dG_i^T/dtheta_i rho)``, (n, n)."""
    G, dG = np.asarray(G), np.asarray(dG)
    n = G.shape[0]
    gram = np.array([[(G[i] * G[j]).sum() for j in range(n)] for i in range(n)])
    diagonal = np.array([(dG[i] * rho).sum() for i in range(n)])
    return (2.0 / n**2) * gram - (2.0 / n) * np.diag(diagonal)


@claim(id="eq15-split", section="§3.1.1", equations=("15",),
       statement="d2 eps / d theta2 = (2/n^2) [G_i^T G_j] - (2/n) diag(dG_i^T/d theta_i rho)",
       method="symbolic second derivatives of the core's epsilon_S (first-harmonic and generic second-order models; "
              "exact polygon models sampled, corroboration); the core's sufficiency_hessian compared",
       printed=printed_eq15)
def check_eq15(printed) -> Finding:
    rng = seeded_rng("eq15-split")

    def matrix(model, t, drho):
        G, dG, rho = _planar_model_parts(model, t)
        return printed(G, dG, rho)

    results, corroboration = _hessian_results(matrix, rng)

    def code_split(theta, t):
        model = first_harmonic_wrench(np.asarray(theta)[:, None])
        return sufficiency_hessian(model.G, model.H, residual(model.w, t))[:, 0, :, 0]

    def printed_split(theta, t):
        model = first_harmonic_wrench(np.asarray(theta)[:, None])
        G, dG, rho = _planar_model_parts(model, t)
        return printed(G, dG, rho)

    # The core's sufficiency_hessian is this split.
    results.append(("the core's sufficiency_hessian (FC model plane n=3)",
                    compare(printed_split, code_split, planar_symbols(3), rng)))
    return combined_finding("Eq 15 against the second derivatives of the core's epsilon_S", results,
                            corroboration=corroboration)


def printed_gram_is_psd(G):
    """Eq 15, first term: ``G^T G`` "is positive (semi)definite": its smallest eigenvalue >= 0."""
    G = np.asarray(G, dtype=float)
    return float(np.linalg.eigvalsh(G.T @ G).min())


@claim(id="eq15-gram-psd", section="§3.1.1", equations=("15",),
       statement="The first term in Equation 15 is the product of two matrices, G^T G, and is therefore positive "
                 "(semi)definite",
       method="symbolic identity x^T (n^2/2) H_Gram x = |sum_i x_i G_i|^2 for the core's Gram term with a generic G "
              "(indeterminate entries); the printed predicate at 300 sampled grasps of 5 objects",
       printed=printed_gram_is_psd)
def check_gram_psd(printed) -> Finding:
    """G^T G >= 0: the core's Gram term of Eq 15 is a sum of squares, x^T (n^2/2) H x = |G x|^2,
    for a generic G (indeterminate entries), and the printed predicate (smallest eigenvalue >= 0)
    holds at samples of every catalog object (it is what a wrong predicate fails on)."""
    rng = seeded_rng("eq15-gram-psd")
    n, m = 3, 3
    symbols = Symbols(reals={"G": ((n, m, 1), -1.0, 1.0), "rho": ((m,), -1.0, 1.0), "x": ((n,), -1.0, 1.0)})

    def gram_form(G, rho, x):  # the Gram term of the core's Hessian, (2/n^2) G^T G, times n^2/2
        gram = (n * n / 2.0) * sufficiency_hessian(G, np.zeros(G.shape + (1,)), rho)[:, 0, :, 0]
        return x @ gram @ x

    def square(G, rho, x):
        Gx = (G[:, :, 0] * np.asarray(x)[:, None]).sum(axis=0)
        return Gx @ Gx

    proof = compare(gram_form, square, symbols, rng)
    worst = None
    smallest = math.inf
    for name in ("square", "irregular_pentagon", "trapezoid", "regular_hexagon", "circle"):
        obj = get_object(name)
        for n in (2, 3, 4):
            for _ in range(20):
                theta = rng.uniform(0.0, 2.0 * math.pi, n)
                G = exact_wrench(obj, theta[:, None]).G[:, :, 0].T  # (m, n)
                value = printed(G)
                if value < smallest:
                    smallest = value
                    worst = {"object": name, "theta": rounded(theta, 4), "smallest_eigenvalue": rounded(value, 6)}
    details = {"smallest_eigenvalue_above": -order_of_magnitude(smallest), "gram_identity_proved": bool(
        proof.identical and proof.method != "sampled")}
    tolerance = 1e-12
    if smallest >= -tolerance and details["gram_identity_proved"]:
        return Finding(HOLDS, "x^T (n^2/2) H_Gram x = |sum_i x_i G_i|^2 proved symbolically for the core's Gram term of "
                       "Eq 15 with a generic G (n=3, m=3, indeterminate entries): a sum of squares, so PSD for every "
                       f"model; smallest eigenvalue over 300 sampled grasps of 5 objects >= "
                       f"-{order_of_magnitude(smallest):.0e}; singular when n d > m", details=details,
                       evidence_class=PROOF)
    return Finding(FAILS, "a Gram matrix with a negative eigenvalue was found", counterexample=worst,
                   details=details, evidence_class=COUNTEREXAMPLE)


# ----------------------------------------------------------------------------
# Fig 2: the attractors of the exact square metric.


#: Why Fig 2's attractors rest on a scan.
FIG2_WHY_NUMERICAL = ("a count of the local minima of one specific model (the exact square metric, piecewise: one "
                      "rational function per face, kinks at the vertices) along a whole circle; each face's piece could "
                      "be proved, but the count over the faces and vertices is a scan (no interval arithmetic here)")


def printed_fig2_attractors():
    """Fig 2: with one contact fixed at theta = 0 on the square (t = 0), the metric of the
    other has four separate attractors, and only the global minimum is sufficient."""
    return {"attractors": 4, "sufficient": 1}


@claim(id="fig2-square-attractors", section="§3.1.1", equations=("10", "Fig 2"),
       statement="a contact at theta = 0 on the square: the moving contact migrates toward one of four separate "
                 "attractors; only the global minimum is sufficient",
       method="dense scan of the core's exact metric (Eq 6, 10) along the second contact",
       printed=printed_fig2_attractors)
def check_fig2(printed) -> Finding:
    """Dense scan of the exact metric (core, Eq 6) of the second contact; its local minima."""
    expected = printed()
    square = get_object("square")
    grid = np.linspace(0.0, 2.0 * math.pi, 36001)[:-1]
    theta = np.stack([np.zeros_like(grid), grid], axis=-1)
    eps = sufficiency(exact_wrench(square, theta[..., None]).w, np.zeros(3))
    left, right = np.roll(eps, 1), np.roll(eps, -1)
    minima = np.where((eps < left) & (eps <= right))[0]
    values = eps[minima]
    sufficient = int(np.sum(values < 1e-9))
    details = {"minima_theta": rounded(grid[minima], 4), "minima_epsilon": rounded(values, 6)}
    found = {"attractors": int(len(minima)), "sufficient": sufficient}
    if found == expected:
        return Finding(HOLDS, f"dense scan (36000 points) of the core's exact square metric: {len(minima)} local "
                       f"minima, at theta = {', '.join(f'{v:.4f}' for v in grid[minima])}, epsilon = "
                       f"{', '.join(f'{v:.3g}' for v in rounded(values, 9))}; only one is zero", details=details,
                       evidence_class=NUMERICAL, why_numerical=FIG2_WHY_NUMERICAL)
    return Finding(FAILS, f"dense scan finds {found['attractors']} local minima, {sufficient} sufficient",
                   counterexample={"printed": expected, "found": found}, details=details, evidence_class=NUMERICAL,
                   why_numerical=FIG2_WHY_NUMERICAL)
