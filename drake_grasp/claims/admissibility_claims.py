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

from ..sufficiency import residual
from ..wrench import first_harmonic_wrench
from .compare import quiet
from .findings import FAILS, HOLDS, Finding, seeded_rng
from .models import facet_metric, force_closure_metric, hessian_of, planar_symbols
from .registry import claim
from .symbolic import Symbols, prove_identity, rounded


def printed_sylvester(H):
    """Theorem A.1: H is positive definite iff the n leading principal minors are all positive."""
    H = np.asarray(H, dtype=float)
    return all(np.linalg.det(H[:k, :k]) > 0.0 for k in range(1, H.shape[0] + 1))


@claim(id="thmA1-sylvester", section="App A.1", equations=("43", "Theorem A.1"),
       statement="H in R^n x R^n is positive definite iff the n leading principal minors D_1..D_n are all positive; "
                 "the converse is not true: the function need not be negative definite if all n determinants are "
                 "negative",
       method="eigenvalues versus leading minors on 4000 random symmetric matrices (sampled)",
       printed=printed_sylvester)
def check_sylvester(printed) -> Finding:
    """Random symmetric matrices (sizes 1–5; definite, semi-definite, indefinite and near-singular):
    the printed test against the eigenvalue test; the converse remark with all minors negative."""
    rng = seeded_rng("thmA1-sylvester")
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
    if disagreement is None and converse_ok:
        return Finding(HOLDS, f"the printed test agrees with the eigenvalues on {count} random symmetric matrices "
                       "(sizes 1-5, sampled); the converse remark holds: diag(-1, 1) has D1 = D2 = -1 < 0 and is "
                       "indefinite (negative definiteness needs alternating signs). Note: non-negative leading minors "
                       "do not give semi-definiteness (diag(0, -1))", details=details)
    return Finding(FAILS, "the printed test disagrees with the eigenvalues", counterexample=disagreement or
                   {"converse_witness": rounded(converse, 1)}, details=details)


def printed_closure(c1, c2, class_of_f1, class_of_f2):
    """A.1: for c1, c2 > 0, c1 F1 + c2 F2 stays convex / harmonic / sub-harmonic when F1, F2 are
    (Hessians and Laplacians are linear; the classes are cones). Returns the class predicate of
    the combination from those of F1, F2 (True: in the class)."""
    return bool(c1 > 0 and c2 > 0 and class_of_f1 and class_of_f2)


@claim(id="A1-closure", section="App A.1", equations=("43",),
       statement="all of these Hessian-based constraints (convex, harmonic, sub-harmonic) are closed under linear "
                 "composition: c1 F1 + c2 F2 stays in the class for c1, c2 > 0",
       method="symbolic linearity of the Hessian and Laplacian of the core's metrics; sampled cone property",
       printed=printed_closure)
def check_closure(printed) -> Finding:
    """Symbolic linearity of the Hessian and the Laplacian (on the core's eps_FC and eps_MC), and
    the cone property at random matrices / Laplacian values, with the printed rule."""
    from pydrake.symbolic import Variable

    from .symbolic import hessian as symbolic_hessian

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
               "rule_refuses_negative_coefficients": bool(negative),
               "terminology": "the paper's 'sub-harmonic' (Laplacian <= 0) is called super-harmonic in the usual "
                              "terminology; the closure holds for either sign convention"}
    if linear.holds and laplacian.holds and failures is None and negative:
        return Finding(HOLDS, "Hessian and Laplacian of c1 F1 + c2 F2 are c1 H1 + c2 H2 and c1 L1 + c2 L2 (proved "
                       "symbolically on the core's eps_FC and eps_MC); PSD matrices and Laplacians <= 0 are cones "
                       "(2000 sampled combinations); with a negative coefficient the closure is lost", details=details)
    return Finding(FAILS, "a positive combination leaves the class", counterexample=failures or {"linearity": False},
                   details=details)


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
                       counterexample={"note": "identity refuted"}, details=details)
    if printed(at_minimum) and printed(at_maximum):
        return Finding(HOLDS, "eps_FC is (sub-)harmonic at the sampled points", details=details)
    return Finding(FAILS,
                   "Laplacian of the core's eps_FC = 2/n - 2 |rho_xy|^2 + 2 t_xy . rho_xy (proved symbolically, n=3, "
                   f"any t); with t = 0 it is 2(1/n - eps): {at_minimum:.4f} > 0 at a sufficient grasp, "
                   f"{at_maximum:.4f} < 0 at the maximum, zero only on the level set eps = 1/n: neither harmonic nor "
                   "sub-harmonic",
                   counterexample={"theta": rounded(sufficient, 4), "t": [0.0, 0.0, 0.0],
                                   "laplacian": rounded(at_minimum, 6)},
                   correction="Laplacian of eps_FC = 2/n - 2|rho_xy|^2 + 2 t_xy . rho_xy (t = 0: 2(1/n - eps_FC))",
                   details=details)
