"""Claims of Appendix A.1: the classes of admissible controllers (Eq 43, Theorem A.1).

Sylvester's criterion for definiteness, the closure of the convex /
harmonic / sub-harmonic classes under positive combinations (checked on the
core's ``epsilon_S^FC`` and ``epsilon_S^MC``), and the Laplacian of the
force-closure metric. A.2 and the convex regions of Fig 3, where these tests
are applied to the planar force-closure Hessian, are in
:mod:`~drake_grasp.claims.force_closure_hessian_claims`.
"""

from __future__ import annotations

import math

import numpy as np

from drake_grasp.model.sufficiency import residual
from drake_grasp.base.wrench import first_harmonic_wrench
from drake_grasp.claims.compare import compare, quiet, refutation_evidence, summarize
from drake_grasp.claims.findings import COUNTEREXAMPLE, FAILS, HOLDS, NUMERICAL, PROOF, Finding, seeded_rng
from drake_grasp.claims.models import facet_metric, force_closure_metric, hessian_of, planar_symbols
from drake_grasp.claims.registry import claim
from drake_grasp.claims.symbolic import Symbols, prove_identity, rounded


def printed_sylvester(H):
    """Theorem A.1: H is positive definite iff the n leading principal minors are all positive."""
    H = np.asarray(H, dtype=float)
    return all(np.linalg.det(H[:k, :k]) > 0.0 for k in range(1, H.shape[0] + 1))


def _determinant(M):
    """The determinant of a small square object array (Laplace expansion; any scalar type)."""
    size = M.shape[0]
    if size == 1:
        return M[0, 0]
    return sum((-1) ** j * M[0, j] * _determinant(np.delete(M[1:], j, axis=1)) for j in range(size))


def _adjugate_column(M):
    """The last column of the adjugate of ``M``: ``M adj(M) e_k = det(M) e_k``."""
    size = M.shape[0]
    if size == 1:
        return np.array([1.0], dtype=object)
    return np.array([(-1) ** (i + size - 1) * _determinant(np.delete(np.delete(M, size - 1, axis=0), i, axis=1))
                     for i in range(size)], dtype=object)


def _symmetric(h):
    return 0.5 * (h + h.T)


def sylvester_results(size: int, rng) -> list:
    """Theorem A.1 for ``size`` x ``size`` symmetric H (indeterminate entries), as polynomial identities.

    Sufficiency: ``x^T H x = sum_k u_k^2 / (D_(k-1) D_k)`` with ``u_k = sum_(j >= k) M_jk x_j``,
    ``M_jk`` the minor of H on the rows ``1..k-1, j`` and the columns ``1..k`` (``M_kk = D_k``,
    ``D_0 = 1``): the LDL^T decomposition, so positive minors make the form a positive sum of
    squares of the triangular (hence independent) ``u_k``. Necessity: ``z_k^T H z_k = D_(k-1) D_k``
    for ``z_k = adj(H_k) e_k`` (padded), ``H_k`` the leading k x k block; with ``z_k`` non-zero (its
    k-th entry is ``D_(k-1)``), a positive definite H gives ``D_(k-1) D_k > 0``, so every
    ``D_k > 0`` by induction from ``D_1 = H_11 > 0``.
    """
    symbols = Symbols(reals={"h": ((size, size), -1.0, 1.0), "x": ((size,), -1.0, 1.0)})

    def parts(h, x):
        H = _symmetric(np.asarray(h))
        minors = [1.0] + [_determinant(H[:k, :k]) for k in range(1, size + 1)]
        columns = []
        for k in range(1, size + 1):
            z = np.zeros(size, dtype=object)
            z[:k] = _adjugate_column(H[:k, :k])
            columns.append(z)
        return H, minors, columns

    def form(h, x):
        H, _, _ = parts(h, x)
        return np.asarray(x) @ H @ np.asarray(x)

    def decomposition(h, x):
        H, minors, _ = parts(h, x)
        total = 0.0
        for k in range(1, size + 1):
            u = sum(_determinant(H[np.ix_(list(range(k - 1)) + [j], list(range(k)))]) * np.asarray(x)[j]
                    for j in range(k - 1, size))
            total = total + u * u / (minors[k - 1] * minors[k])
        return total

    def necessity(h, x):
        H, _, columns = parts(h, x)
        return np.array([z @ H @ z for z in columns], dtype=object)

    def minor_products(h, x):
        _, minors, _ = parts(h, x)
        return np.array([minors[k - 1] * minors[k] for k in range(1, size + 1)], dtype=object)

    return [(f"x^T H x = sum_k u_k^2/(D_(k-1) D_k), n={size}", compare(form, decomposition, symbols, rng)),
            (f"z_k^T H z_k = D_(k-1) D_k, n={size}", compare(necessity, minor_products, symbols, rng))]


#: Why Theorem A.1 rests on samples beyond n = 3.
SYLVESTER_WHY_NUMERICAL = ("proof (n <= 3) + numerical: the theorem is proved for n = 2 and 3 (identities in the entries "
                           "of a generic symmetric H, exact), and only sampled for n = 4, 5 (the printed test against "
                           "the eigenvalues); the induction over n is not an identity of fixed-size matrices")


@claim(id="thmA1-sylvester", section="App A.1", equations=("43", "Theorem A.1"),
       statement="H in R^n x R^n is positive definite iff the n leading principal minors D_1..D_n are all positive; "
                 "the converse is not true: the function need not be negative definite if all n determinants are "
                 "negative",
       method="algebraic: the 2x2 and 3x3 cases as identities in the entries of a generic symmetric H (an LDL^T sum of "
              "squares and z^T H z = D_(k-1) D_k, denominators cleared); the printed test against the eigenvalues on "
              "4000 random symmetric matrices of sizes 1-5 (corroboration); a witness for the converse remark",
       printed=printed_sylvester)
def check_sylvester(printed) -> Finding:
    """The theorem for n = 2, 3 as identities (:func:`sylvester_results`); random symmetric matrices
    (sizes 1–5; definite, semi-definite, indefinite and near-singular): the printed test against the
    eigenvalue test; the converse remark with all minors negative."""
    rng = seeded_rng("thmA1-sylvester")
    proofs = sylvester_results(2, rng) + sylvester_results(3, rng)
    disagreement, count = None, 0
    margin = 1e-9
    for _ in range(4000):
        size = int(rng.integers(1, 6))
        kind = rng.integers(4)
        Q = np.linalg.qr(rng.normal(size=(size, size)))[0]
        if kind == 0:
            eigenvalues = rng.uniform(0.05, 2.0, size)
        elif kind == 1:  # nearly singular, definite or not
            eigenvalues = rng.uniform(0.05, 2.0, size)
            eigenvalues[rng.integers(size)] = rng.choice([-1.0, 1.0]) * 1e-3
        elif kind == 2:
            eigenvalues = rng.uniform(-2.0, 2.0, size)
        else:
            eigenvalues = rng.uniform(0.05, 2.0, size)
            eigenvalues[rng.integers(size)] = -rng.uniform(0.05, 1.0)
        H = (Q * eigenvalues) @ Q.T
        H = 0.5 * (H + H.T)
        smallest = float(np.linalg.eigvalsh(H).min())
        if abs(smallest) < margin:
            continue  # the determinant test and eigvalsh disagree only by round-off there
        count += 1
        if printed(H) != (smallest > 0.0) and disagreement is None:
            disagreement = {"matrix": rounded(H, 6), "smallest_eigenvalue": rounded(smallest, 6),
                            "leading_minors": rounded([np.linalg.det(H[:k, :k]) for k in range(1, size + 1)], 6)}
    converse = np.diag([-1.0, 1.0])  # D1 = -1 < 0, D2 = -1 < 0, yet indefinite
    converse_ok = np.linalg.det(converse[:1, :1]) < 0 and np.linalg.det(converse) < 0 and \
        np.linalg.eigvalsh(converse).max() > 0
    details = {"matrices": count, "converse_witness": rounded(converse, 1), "converse_witness_ok": bool(converse_ok)}
    proved = all(c.identical and c.method != "sampled" for _, c in proofs)
    if disagreement is None and converse_ok and proved:
        return Finding(HOLDS, "Theorem A.1, proved for n = 2 and 3: " + summarize(proofs) + " (so positive minors give a "
                       "positive sum of squares, and a positive definite H has positive minors); the printed test "
                       f"agrees with the eigenvalues on {count} random symmetric matrices (sizes 1-5, sampled); the "
                       "converse remark holds: diag(-1, 1) has D1 = D2 = -1 < 0 and is indefinite (negative "
                       "definiteness needs alternating signs). Note: non-negative leading minors do not give "
                       "semi-definiteness (diag(0, -1))", details=details, evidence_class=NUMERICAL,
                       why_numerical=SYLVESTER_WHY_NUMERICAL)
    return Finding(FAILS, "the printed test disagrees with the eigenvalues", counterexample=disagreement or
                   {"converse_witness": rounded(converse, 1)}, details=details, evidence_class=COUNTEREXAMPLE)


def quadratic_forms_add(rng, size: int = 3):
    """``y^T (c1 H1 + c2 H2) y = c1 y^T H1 y + c2 y^T H2 y`` for generic symmetric ``H1, H2`` and
    coefficients (a polynomial identity): the cones of PSD and PD matrices are closed under positive
    combinations."""
    symbols = Symbols(reals={"h1": ((size, size), -1.0, 1.0), "h2": ((size, size), -1.0, 1.0),
                             "c": ((2,), 0.0, 1.0), "y": ((size,), -1.0, 1.0)})

    def combined(h1, h2, c, y):
        return y @ (c[0] * _symmetric(h1) + c[1] * _symmetric(h2)) @ y

    def separate(h1, h2, c, y):
        return c[0] * (y @ _symmetric(h1) @ y) + c[1] * (y @ _symmetric(h2) @ y)

    return compare(combined, separate, symbols, rng)


def printed_closure(c1, c2, class_of_f1, class_of_f2):
    """A.1: for c1, c2 > 0, c1 F1 + c2 F2 stays convex / harmonic / sub-harmonic when F1, F2 are
    (Hessians and Laplacians are linear; the classes are cones). Returns the class predicate of
    the combination from those of F1, F2 (True: in the class)."""
    return bool(c1 > 0 and c2 > 0 and class_of_f1 and class_of_f2)


@claim(id="A1-closure", section="App A.1", equations=("43",),
       statement="all of these Hessian-based constraints (convex, harmonic, sub-harmonic) are closed under linear "
                 "composition: c1 F1 + c2 F2 stays in the class for c1, c2 > 0",
       method="symbolic linearity of the Hessian and Laplacian of the core's metrics, and of quadratic forms (the cone "
              "property); the printed rule on sampled combinations",
       printed=printed_closure)
def check_closure(printed) -> Finding:
    """Symbolic linearity of the Hessian and the Laplacian (on the core's eps_FC and eps_MC) and of
    quadratic forms in generic symmetric matrices (so PSD matrices and Laplacians <= 0 are cones),
    and the printed rule at random matrices / Laplacian values."""
    from pydrake.symbolic import Variable

    from drake_grasp.claims.symbolic import hessian as symbolic_hessian

    rng = seeded_rng("A1-closure")
    symbols = Symbols(angles={"theta": (2,), "theta0": (2,)})
    c1, c2 = Variable("c1"), Variable("c2")
    with quiet():
        values = symbols.symbolic()
        theta = values["theta"]
        f1 = force_closure_metric(theta, np.zeros(3))
        # eps_MC with the contact angle entering through r_theta = sin(theta) (a smooth surface coordinate).
        f2 = facet_metric(values["theta0"], np.sin(theta), np.zeros(6), 0.0 * theta, 0.0 * theta)
        variables = list(symbols.variables["theta"])
        h1, h2 = symbolic_hessian(f1, variables), symbolic_hessian(f2, variables)
        h12 = symbolic_hessian(c1 * f1 + c2 * f2, variables)
        linear = prove_identity(h12, c1 * h1 + c2 * h2, symbols.ring)
        laplacian = prove_identity([np.trace(h12)], [c1 * np.trace(h1) + c2 * np.trace(h2)], symbols.ring)
    cone = quadratic_forms_add(rng)
    failures = None
    for _ in range(2000):
        size = int(rng.integers(1, 6))
        A = rng.normal(size=(size, size))
        B = rng.normal(size=(size, size))
        A, B = A @ A.T, B @ B.T
        a, b = rng.uniform(0.01, 3.0, 2)
        convex = np.linalg.eigvalsh(a * A + b * B).min() >= -1e-10
        la, lb = -abs(rng.normal()), -abs(rng.normal())  # Laplacians <= 0 (the paper's sub-harmonic)
        sub = a * la + b * lb <= 0.0
        if not (printed(a, b, True, True) and convex and sub) and failures is None:
            failures = {"c": rounded([a, b], 4), "combination_convex": bool(convex), "combination_subharmonic": bool(sub)}
    negative = not printed(1.0, -1.0, True, True)
    details = {"hessian_linear": bool(linear.holds), "laplacian_linear": bool(laplacian.holds),
               "quadratic_forms_add": bool(cone.identical), "rule_refuses_negative_coefficients": bool(negative),
               "terminology": "the paper's 'sub-harmonic' (Laplacian <= 0) is called super-harmonic in the usual "
                              "terminology; the closure holds for either sign convention"}
    proved = linear.holds and laplacian.holds and cone.identical and cone.method != "sampled"
    if proved and failures is None and negative:
        return Finding(HOLDS, "Hessian and Laplacian of c1 F1 + c2 F2 are c1 H1 + c2 H2 and c1 L1 + c2 L2 (proved "
                       "symbolically on the core's eps_FC and eps_MC), and y^T (c1 H1 + c2 H2) y = c1 y^T H1 y + c2 y^T "
                       "H2 y (proved for generic symmetric H1, H2): PSD matrices and Laplacians <= 0 are cones; the "
                       "printed rule agrees on 2000 sampled combinations; with a negative coefficient the closure is "
                       "lost", details=details, evidence_class=PROOF)
    return Finding(FAILS, "a positive combination leaves the class", counterexample=failures or {"linearity": False},
                   details=details, **({"evidence_class": COUNTEREXAMPLE} if failures or not negative
                                       else refutation_evidence(linear, laplacian, cone)))


def printed_fc_harmonic(laplacian_value):
    """A.1 (applied to eps_FC): a harmonic (Laplacian = 0) or sub-harmonic (Laplacian <= 0) control
    function: the predicate on a value of the Laplacian."""
    return laplacian_value <= 1e-12


@claim(id="A1-fc-laplacian", section="App A.1, §3.1.2", equations=("17", "43"),
       statement="harmonic: nabla^2 F = 0; sub-harmonic: nabla^2 F <= 0 (applied to the force-closure metric eps_FC)",
       method="symbolic Laplacian of the core's eps_FC in closed form (sin/cos reduction)",
       printed=printed_fc_harmonic)
def check_fc_laplacian(printed) -> Finding:
    """The Laplacian of the core's planar eps_FC in closed form (symbolic proof), then the printed
    predicate at a sufficient grasp and at the maximum."""
    symbols = planar_symbols(3)
    with quiet():
        values = symbols.symbolic()
        theta, t = values["theta"], values["t"]
        hessian = hessian_of(lambda x, reference=None: force_closure_metric(x, t), theta)
        laplacian = np.trace(hessian)
        model = first_harmonic_wrench(theta[:, None])
        rho = residual(model.w, t)
        n = 3
        closed_form = 2.0 / n - 2.0 * (rho[0] * rho[0] + rho[1] * rho[1]) + 2.0 * (t[0] * rho[0] + t[1] * rho[1])
        proof = prove_identity([laplacian], [closed_form], symbols.ring)
    sufficient = np.array([0.0, 2 * math.pi / 3, 4 * math.pi / 3])
    aligned = np.zeros(3)
    lap = lambda th: float(np.trace(np.asarray(hessian_of(lambda x, reference=None: force_closure_metric(
        x, np.zeros(3)), th), dtype=float)))
    at_minimum, at_maximum = lap(sufficient), lap(aligned)
    details = {"laplacian_identity_proved": bool(proof.holds), "laplacian_at_sufficient_grasp": rounded(at_minimum, 6),
               "laplacian_at_maximum": rounded(at_maximum, 6)}
    if not proof.holds:
        return Finding(FAILS, "the closed form of the Laplacian does not hold",
                       counterexample={"note": "identity refuted" if proof.decided else "identity not proved"},
                       details=details, evidence_class=PROOF if proof.decided else NUMERICAL,
                       why_numerical=None if proof.decided else "the identity was not decided exactly")
    if printed(at_minimum) and printed(at_maximum):
        return Finding(HOLDS, "eps_FC is (sub-)harmonic at the sampled points", details=details,
                       evidence_class=NUMERICAL, why_numerical="the predicate was only evaluated at two grasps")
    return Finding(FAILS,
                   "Laplacian of the core's eps_FC = 2/n - 2 |rho_xy|^2 + 2 t_xy . rho_xy (proved symbolically, n=3, "
                   f"any t); with t = 0 it is 2(1/n - eps): {at_minimum:.4f} > 0 at a sufficient grasp, "
                   f"{at_maximum:.4f} < 0 at the maximum, zero only on the level set eps = 1/n: neither harmonic nor "
                   "sub-harmonic",
                   counterexample={"theta": rounded(sufficient, 4), "t": [0.0, 0.0, 0.0],
                                   "laplacian": rounded(at_minimum, 6)},
                   correction="Laplacian of eps_FC = 2/n - 2|rho_xy|^2 + 2 t_xy . rho_xy (t = 0: 2(1/n - eps_FC))",
                   details=details, evidence_class=COUNTEREXAMPLE)
