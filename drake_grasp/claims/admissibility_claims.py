"""Claims of Appendix A (admissible controllers) and of Fig 3 / §3.1.2 on convex regions.

A.1: Sylvester's criterion, closure of the convex / harmonic / sub-harmonic
classes under positive combinations, and the Laplacian of the force-closure
metric. A.2: the planar force-closure Hessian (its entries, Eq 45, the
conditions 46–47, semi-definiteness on an interval, its eigenvalues) and the
interval of Fig 3. The Rimon–Koditschek properties of the force-closure
metric (analytic, polar, Morse).

Every Hessian is the core's: ``sufficiency_hessian`` of the first-harmonic
model, or symbolic second derivatives of the core's metric. Regions are
certified by sum-of-squares programs (:mod:`~drake_grasp.claims.sos`).
"""

from __future__ import annotations

import math

import numpy as np

from ..sufficiency import residual, sufficiency_hessian
from ..wrench import first_harmonic_wrench
from .compare import combined_finding, compare, quiet
from .findings import FAILS, HOLDS, HOLDS_ON_REGION, Finding, seeded_rng
from .models import facet_metric, force_closure_metric, hessian_of, planar_symbols
from .registry import claim
from .sos import certify_nonnegative
from .symbolic import Symbols, evaluate, expression_array, prove_identity, rounded

PI = math.pi
#: The interval of A.2 and Fig 3 for theta_1 - theta_2 (and for the moving contact of Fig 3).
INTERVAL = (PI / 2, 3 * PI / 2)


def _core_hessian(theta, t):
    """The core's Hessian of eps_FC in the plane, (n, n) (Eq 15 of the first-harmonic model)."""
    model = first_harmonic_wrench(np.asarray(theta)[..., None])
    return sufficiency_hessian(model.G, model.H, residual(model.w, t))[..., 0, :, 0]


def _relative_hessian(n: int, t=None):
    """The core's planar Hessian with theta_n = 0, as expressions in ``n - 1`` angle variables.

    Returns ``(hessian (n, n), symbols)``; the symbols' angles are ``delta`` (n - 1,),
    ``delta_i = theta_i - theta_n``.
    """
    symbols = Symbols(angles={"delta": (n - 1,)})
    with quiet():
        delta = symbols.symbolic()["delta"]
        theta = np.concatenate([delta, expression_array([0.0])])
        hessian = _core_hessian(theta, np.zeros(3) if t is None else t)
    return hessian, symbols


def rotation_invariance_proof(n: int):
    """Proof that, for t = 0, the core's Hessian depends on the differences theta_i - theta_n only."""
    symbols = Symbols(angles={"delta": (n - 1,), "base": ()})
    with quiet():
        values = symbols.symbolic()
        base = np.asarray(values["base"]).item()
        theta = np.concatenate([values["delta"] + base, expression_array([base])])
        rotated = _core_hessian(theta, np.zeros(3))
        reference = _core_hessian(np.concatenate([values["delta"], expression_array([0.0])]), np.zeros(3))
        return prove_identity(rotated, reference, symbols.ring)


# ----------------------------------------------------------------------------
# A.1.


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
    sufficient = np.array([0.0, 2 * PI / 3, 4 * PI / 3])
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


# ----------------------------------------------------------------------------
# A.2.


def printed_planar_model(theta, t):
    """A.2: w = (-cos theta, -sin theta, 0); rho (Eq 44); G_theta,i = (sin, -cos, 0); dG/dtheta = (cos, sin, 0)."""
    theta, t = np.asarray(theta), np.asarray(t)
    n = theta.shape[-1]
    c, s = np.cos(theta), np.sin(theta)
    z = 0.0 * c
    w = np.stack([-c, -s, z], -1)
    rho = np.stack([t[0] - (-c).sum() / n, t[1] - (-s).sum() / n, t[2] + 0.0 * c[0]])
    return w, rho, np.stack([s, -c, z], -1), np.stack([c, s, z], -1)


@claim(id="A2-planar-model", section="App A.2", equations=("16", "44"),
       statement="w = (-cos theta, -sin theta, 0); rho = (t_fx - (1/n) sum -cos theta_i, t_fy - (1/n) sum -sin "
                 "theta_i, t_mz); G_theta,i = (sin theta_i, -cos theta_i, 0); dG_theta,i/d theta_i = (cos theta_i, sin "
                 "theta_i, 0)",
       method="symbolic identity with the core's planar first-harmonic model",
       printed=printed_planar_model)
def check_planar_model(printed) -> Finding:
    rng = seeded_rng("A2-planar-model")
    symbols = planar_symbols(3)

    def flat_printed(theta, t):
        return np.concatenate([np.ravel(x) for x in printed(theta, t)])

    def core(theta, t):
        model = first_harmonic_wrench(np.asarray(theta)[..., None])
        return np.concatenate([np.ravel(model.w), np.ravel(residual(model.w, t)), np.ravel(model.G[..., 0]),
                               np.ravel(model.H[..., 0, 0])])

    return combined_finding("A.2's planar model, Eq 44, G and dG/dtheta",
                            [("the core's first-harmonic model (d = 1), n=3", compare(flat_printed, core, symbols, rng))])


def printed_A2_diagonal(theta, t):
    """A.2's diagonal term, last expression: ``1/n - (t_fx - (1/n) sum -cos theta_i) cos theta_k -
    (t_fy - (1/n) sum -sin theta_i) sin theta_k``, (n,)."""
    theta, t = np.asarray(theta), np.asarray(t)
    n = theta.shape[-1]
    rho_x = t[0] - (-np.cos(theta)).sum() / n
    rho_y = t[1] - (-np.sin(theta)).sum() / n
    return 1.0 / n - rho_x * np.cos(theta) - rho_y * np.sin(theta)


def corrected_A2_diagonal(theta, t):
    theta, t = np.asarray(theta), np.asarray(t)
    n = theta.shape[-1]
    rho_x = t[0] + np.cos(theta).sum() / n
    rho_y = t[1] + np.sin(theta).sum() / n
    return 2.0 / n**2 - (2.0 / n) * (rho_x * np.cos(theta) + rho_y * np.sin(theta))


@claim(id="A2-diagonal", section="App A.2", equations=("14",),
       statement="d2 eps/d theta_k2 = (2/n)(G_k^T G_k / n - dG_k^T/d theta_k rho) = 1/n - (t_fx - (1/n) sum -cos "
                 "theta_i) cos theta_k - (t_fy - (1/n) sum -sin theta_i) sin theta_k",
       method="symbolic identity with the core's Hessian diagonal, n = 2, 3, 4",
       printed=printed_A2_diagonal)
def check_A2_diagonal(printed) -> Finding:
    rng = seeded_rng("A2-diagonal")

    def core(theta, t):
        return np.diagonal(np.asarray(_core_hessian(theta, t), dtype=object))

    results, corrections = [], []
    for n in (2, 3, 4):
        symbols = planar_symbols(n)
        results.append((f"n={n}", compare(printed, core, symbols, rng)))
        corrections.append((f"n={n}", compare(corrected_A2_diagonal, core, symbols, rng)))
    finding = combined_finding(
        "A.2 diagonal term against the core's Hessian", results,
        correction="d2 eps / d theta_k2 = 2/n^2 - (2/n)[rho_x cos theta_k + rho_y sin theta_k] (the printed "
                   "1/n - rho_x cos - rho_y sin is this for n = 2 only)",
        correction_results=corrections, used_in=("drake_grasp.sufficiency.sufficiency_hessian_diagonal",
                                                 "drake_grasp.sufficiency.sufficiency_hessian"))
    finding.details["printed_holds_for"] = [label for label, c in results if c.identical]
    return finding


def printed_A2_off_diagonal(theta):
    """A.2: ``d2 eps / d theta_j d theta_k = (2/n^2)(sin theta_j sin theta_k + cos theta_j cos theta_k)``."""
    theta = np.asarray(theta)
    n = theta.shape[-1]
    return (2.0 / n**2) * (np.sin(theta)[:, None] * np.sin(theta)[None, :]
                           + np.cos(theta)[:, None] * np.cos(theta)[None, :])


@claim(id="A2-off-diagonal", section="App A.2", equations=("14",),
       statement="d2 eps/d theta_j d theta_k = (2/n^2) G_j^T G_k = (2/n^2)(sin theta_j sin theta_k + cos theta_j cos "
                 "theta_k)",
       method="symbolic identity with the core's Hessian, n = 3",
       printed=printed_A2_off_diagonal)
def check_A2_off_diagonal(printed) -> Finding:
    rng = seeded_rng("A2-off-diagonal")
    symbols = planar_symbols(3)
    mask = ~np.eye(3, dtype=bool)

    def core(theta, t):
        return np.asarray(_core_hessian(theta, t), dtype=object)[mask]

    return combined_finding("A.2 off-diagonal terms",
                            [("the core's Hessian, n=3", compare(lambda theta, t: np.asarray(printed(theta))[mask],
                                                                 core, symbols, rng))])


def printed_eq45(delta):
    """Eq 45 (n = 2, t = 0): ``[[-cos d, cos d], [cos d, -cos d]]``, ``d = theta_1 - theta_2``."""
    c = np.cos(delta)
    return np.array([[-c, c], [c, -c]])


@claim(id="eq45-hessian", section="App A.2", equations=("45",),
       statement="n = 2, t = 0: d2 eps/d theta2 = [[-cos(theta1 - theta2), cos(theta1 - theta2)], [cos(theta1 - "
                 "theta2), -cos(theta1 - theta2)]]",
       method="symbolic identity with the core's Hessian",
       printed=printed_eq45)
def check_eq45(printed) -> Finding:
    rng = seeded_rng("eq45-hessian")
    symbols = Symbols(angles={"theta": (2,)})

    def core(theta):
        return _core_hessian(theta, np.zeros(3))

    def as_printed(theta):
        return printed(np.asarray(theta)[0] - np.asarray(theta)[1])

    def corrected(theta):
        return 0.5 * printed_eq45(np.asarray(theta)[0] - np.asarray(theta)[1])

    return combined_finding("Eq 45", [("the core's Hessian, n=2, t=0", compare(as_printed, core, symbols, rng))],
                            correction="d2 eps/d theta2 = (1/2) [[-cos(theta1 - theta2), cos(theta1 - theta2)], "
                                       "[cos(theta1 - theta2), -cos(theta1 - theta2)]] (Eq 15 with n = 2)",
                            correction_results=[("the core's Hessian, n=2, t=0", compare(corrected, core, symbols, rng))],
                            used_in=("drake_grasp.sufficiency.sufficiency_hessian",))


def printed_eq46(delta):
    """Eq 46: ``-cos(theta_1 - theta_2) > 0``, "satisfied when pi/2 <= theta_1 - theta_2 <= 3 pi/2"."""
    return -np.cos(delta) > 0.0


@claim(id="eq46-condition", section="App A.2", equations=("46",),
       statement="Sylvester's theorem requires -cos(theta1 - theta2) > 0; the first condition is satisfied when pi/2 "
                 "<= (theta1 - theta2) <= 3 pi/2",
       method="SOS certificate (Clarabel) on the interval; scan of the strict inequality",
       printed=printed_eq46)
def check_eq46(printed) -> Finding:
    """SOS certificate that the core's H11 (= -cos(d)/2, the printed entry up to Eq 45's factor) is
    >= 0 on the closed interval; the printed strict predicate on and outside it."""
    hessian, symbols = _relative_hessian(2)
    certificate = certify_nonnegative(2.0 * hessian[0, 0], symbols.ring, {0: INTERVAL})
    grid = np.linspace(0.0, 2 * PI, 3601)
    inside = (grid > INTERVAL[0] + 1e-9) & (grid < INTERVAL[1] - 1e-9)
    holds = np.array([bool(printed(d)) for d in grid])
    interior_ok = bool(np.all(holds[inside]))
    endpoints = [rounded(-math.cos(INTERVAL[0]), 12), rounded(-math.cos(INTERVAL[1]), 12)]
    outside_fails = not np.any(holds[(grid < INTERVAL[0] - 1e-9) | (grid > INTERVAL[1] + 1e-9)])
    details = {"sos": certificate.describe(), "minus_cos_at_endpoints": endpoints}
    if certificate.certified and interior_ok and outside_fails:
        return Finding(HOLDS_ON_REGION,
                       f"{certificate.describe()} for the core's 2 H11 = -cos(d) >= 0 on [pi/2, 3 pi/2]; the strict "
                       "inequality holds on the open interval (3600-point scan) and fails at the endpoints (= 0) "
                       "and outside",
                       region="pi/2 < theta_1 - theta_2 < 3 pi/2 (mod 2 pi), open: -cos = 0 at the endpoints",
                       details=details)
    return Finding(FAILS, "condition 46 does not hold on the printed interval",
                   counterexample={"sos": certificate.describe(), "interior_ok": interior_ok}, details=details)


def _determinant_proof():
    hessian, symbols = _relative_hessian(2)
    with quiet():
        determinant = hessian[0, 0] * hessian[1, 1] - hessian[0, 1] * hessian[1, 0]
        return prove_identity([determinant], [0.0], symbols.ring), hessian, symbols


def printed_eq47(hessian):
    """Eq 47: the determinant of the Hessian is positive."""
    return float(np.linalg.det(np.asarray(hessian, dtype=float))) > 0.0


@claim(id="eq47-determinant", section="App A.2", equations=("47",),
       statement="Sylvester's theorem requires det [[-cos, cos], [cos, -cos]] > 0",
       method="symbolic determinant of the core's Hessian",
       printed=printed_eq47)
def check_eq47(printed) -> Finding:
    proof, hessian, symbols = _determinant_proof()
    invariance = rotation_invariance_proof(2)
    rng = seeded_rng("eq47-determinant")
    first = None
    for d in rng.uniform(0, 2 * PI, 200):
        value = evaluate(hessian, symbols.environment({"delta": np.array([d])}))
        if not printed(value):
            first = {"theta_1_minus_theta_2": rounded(d, 4), "determinant": rounded(np.linalg.det(value), 12)}
            break
    details = {"determinant_identically_zero": bool(proof.holds), "rotation_invariance": bool(invariance.holds)}
    if first is None:
        return Finding(HOLDS, "the determinant is positive at every sampled point", details=details)
    return Finding(FAILS, "the core's Hessian (n=2, t=0) has det = 0 identically (proved symbolically; it depends on "
                   "theta_1 - theta_2 only, also proved), so condition 47 (> 0) never holds and Sylvester's test for "
                   "definiteness fails everywhere", counterexample=first, details=details)


def printed_det_zero(determinant):
    """A.2: "The determinant of the Hessian is identically zero"."""
    return abs(determinant) <= 1e-12


@claim(id="A2-determinant-zero", section="App A.2", equations=("45",),
       statement="the determinant of the Hessian is identically zero",
       method="symbolic determinant of the core's Hessian (n = 2, t = 0)",
       printed=printed_det_zero)
def check_det_zero(printed) -> Finding:
    proof, hessian, symbols = _determinant_proof()
    rng = seeded_rng("A2-determinant-zero")
    biased = None
    for _ in range(20):  # with a task bias the determinant is not zero
        theta, t = rng.uniform(0, 2 * PI, 2), np.array([rng.uniform(-0.4, 0.4), rng.uniform(-0.4, 0.4), 0.0])
        value = float(np.linalg.det(np.asarray(_core_hessian(theta, t), dtype=float)))
        if not printed(value):
            biased = {"theta": rounded(theta, 4), "t": rounded(t, 4), "determinant": rounded(value, 6)}
            break
    samples_ok = all(printed(float(np.linalg.det(evaluate(hessian, symbols.environment({"delta": np.array([d])})))))
                     for d in rng.uniform(0, 2 * PI, 50))
    details = {"with_task_bias": biased}
    if proof.holds and samples_ok:
        return Finding(HOLDS, "det of the core's Hessian (n=2, t=0) is 0 identically (proved symbolically); with a "
                       "task bias t != 0 it is not (example in details)", details=details)
    return Finding(FAILS, "the determinant is not identically zero",
                   counterexample={"proof_residual": rounded(proof.residual, 9)}, details=details)


def _psd_interval_certificate():
    from pydrake.symbolic import Variable

    hessian, symbols = _relative_hessian(2)
    y = [Variable(f"y{i}") for i in range(2)]
    with quiet():
        Y = expression_array(y)
        quadratic = Y @ hessian @ Y
    return certify_nonnegative(quadratic, symbols.ring, {0: INTERVAL}, quadratic_in=y), hessian, symbols


def printed_psd_on_interval(hessian):
    """A.2: the Hessian (n = 2, t = 0) "is positive semi-definite in this interval" pi/2 <= theta_1 - theta_2 <= 3 pi/2."""
    return float(np.linalg.eigvalsh(np.asarray(hessian, dtype=float)).min()) >= -1e-12


@claim(id="A2-psd-interval", section="App A.2", equations=("45", "46", "47"),
       statement="the Hessian is, therefore, positive semi-definite in this interval (pi/2 <= theta1 - theta2 <= 3 "
                 "pi/2)",
       method="SOS certificate (Clarabel) of y^T H y >= 0 on the interval; scan outside",
       printed=printed_psd_on_interval)
def check_psd_interval(printed) -> Finding:
    certificate, hessian, symbols = _psd_interval_certificate()
    grid = np.linspace(0.0, 2 * PI, 3601)
    values = [evaluate(hessian, symbols.environment({"delta": np.array([d])})) for d in grid]
    inside = (grid >= INTERVAL[0]) & (grid <= INTERVAL[1])
    ok_inside = all(printed(v) for v, i in zip(values, inside) if i)
    outside = [(d, v) for d, v, i in zip(grid, values, inside) if not i and not printed(v)]
    exact = len(outside) == int(np.sum(~inside))
    details = {"sos": certificate.describe(), "interval_is_exact": bool(exact)}
    if certificate.certified and ok_inside:
        return Finding(HOLDS, f"{certificate.describe()} for y^T H y >= 0 with the core's Hessian (n=2, t=0) on "
                       "[pi/2, 3 pi/2]; outside the interval H has the eigenvalue -cos(d) < 0 (3600-point scan), so "
                       "the interval is exact. Sylvester's strict criterion cannot give this (det = 0): the conclusion "
                       "holds by the eigenvalues", details=details)
    return Finding(FAILS, "the Hessian is not PSD on the interval",
                   counterexample={"sos": certificate.describe()}, details=details)


def printed_single_positive_eigenvalue(eigenvalues):
    """A.2: the Hessian has "a single positive eigenvalue" in the interval (the other is zero)."""
    eigenvalues = np.sort(np.asarray(eigenvalues, dtype=float))
    return abs(eigenvalues[0]) <= 1e-12 and eigenvalues[1] > 0.0


@claim(id="A2-single-positive-eigenvalue", section="App A.2", equations=("45",),
       statement="(positive semi-definite in this interval) with a single positive eigenvalue",
       method="symbolic trace and determinant of the core's Hessian; scan of the eigenvalues",
       printed=printed_single_positive_eigenvalue)
def check_single_positive_eigenvalue(printed) -> Finding:
    hessian, symbols = _relative_hessian(2)
    with quiet():
        delta = symbols.symbolic()["delta"][0]
        trace = hessian[0, 0] + hessian[1, 1]
        trace_proof = prove_identity([trace], [-np.cos(delta)], symbols.ring)
    determinant_proof, _, _ = _determinant_proof()
    grid = np.linspace(INTERVAL[0], INTERVAL[1], 1801)[1:-1]
    failure = None
    for d in grid:
        eigenvalues = np.linalg.eigvalsh(evaluate(hessian, symbols.environment({"delta": np.array([d])})))
        if not printed(eigenvalues) and failure is None:
            failure = {"theta_1_minus_theta_2": rounded(d, 4), "eigenvalues": rounded(eigenvalues, 9)}
    details = {"trace_is_minus_cos": bool(trace_proof.holds), "determinant_zero": bool(determinant_proof.holds)}
    if trace_proof.holds and determinant_proof.holds and failure is None:
        return Finding(HOLDS, "trace = -cos(d) and det = 0 (proved symbolically for the core's Hessian, n=2, t=0): "
                       "eigenvalues 0 and -cos(d), one positive on the open interval (1800-point scan)", details=details)
    return Finding(FAILS, "the eigenvalues are not {0, positive} on the interval",
                   counterexample=failure or {"proofs": details}, details=details)


def printed_fig3_convex(second_derivative):
    """Fig 3 / §3.1.2: with a contact fixed at theta = 0 (t = 0) "the resulting sufficiency metric
    is convex in the interval [pi/2, 3 pi/2]" of the moving contact: d2 eps / d theta2 >= 0 there."""
    return second_derivative >= -1e-12


@claim(id="fig3-convex-interval", section="§3.1.2", equations=("17", "Fig 3"),
       statement="a contact fixed at theta = 0 (t = 0): the resulting sufficiency metric is convex in the interval "
                 "[pi/2, 3 pi/2]",
       method="SOS certificate (Clarabel) of the core's second derivative on the interval; scan outside",
       printed=printed_fig3_convex)
def check_fig3(printed) -> Finding:
    """SOS certificate of the core's d2 eps_FC / d theta_2^2 >= 0 (theta_1 = 0) on the interval; exactness."""
    symbols = Symbols(angles={"theta": ()})
    from pydrake.symbolic import Variable

    with quiet():
        theta = symbols.symbolic()["theta"]
        moving = expression_array([theta])
        second = hessian_of(lambda x, reference=None: force_closure_metric(
            np.concatenate([expression_array([0.0]), x]), np.zeros(3)), moving)[0, 0]
    ring = symbols.ring
    certificate = certify_nonnegative(second, ring, {0: INTERVAL})
    grid = np.linspace(0.0, 2 * PI, 3601)
    values = np.array([float(second.Evaluate(symbols.environment({"theta": np.array(g)}))) for g in grid])
    inside = (grid >= INTERVAL[0]) & (grid <= INTERVAL[1])
    ok_inside = all(printed(v) for v in values[inside])
    exact = not any(printed(v) and v > 1e-9 for v in values[~inside])
    details = {"sos": certificate.describe(), "interval_is_exact": bool(exact)}
    if certificate.certified and ok_inside:
        return Finding(HOLDS, f"{certificate.describe()} for the core's d2 eps_FC/d theta2 = -cos(theta)/2 >= 0 "
                       "(theta_1 = 0, t = 0) on [pi/2, 3 pi/2]; negative everywhere outside (exact interval)",
                       details=details)
    worst = int(np.argmin(np.where(inside, values, np.inf)))
    return Finding(FAILS, "the metric is not convex on the interval",
                   counterexample={"theta": rounded(grid[worst], 4), "second_derivative": rounded(values[worst], 6)},
                   details=details)


def _three_contact_min_eigenvalue(half_width, count=101):
    grid = np.linspace(-half_width, half_width, count)
    a, b = np.meshgrid(2 * PI / 3 + grid, 4 * PI / 3 + grid)
    theta = np.stack([a.ravel(), b.ravel(), np.zeros(a.size)], -1)
    return float(np.linalg.eigvalsh(_core_hessian(theta, np.zeros(3))).min())


#: Half-width (rad) of the box about the optimal three-contact grasp that the SOS program certifies.
THREE_CONTACT_BOX = 0.3


def printed_fc_convex_portion():
    """§3.1.2: the force-closure model "yields a convex sufficiency metric over a portion of the
    contact configuration space in the planar case when t = 0" (Appendix A.2)."""
    return True


@claim(id="sec312-fc-convex-region", section="§3.1.2, App A.2", equations=("17", "45"),
       statement="this wrench model yields a convex sufficiency metric over a portion of the contact configuration "
                 "space in the planar case when t = 0",
       method="SOS certificates (Clarabel) of the core's Hessian: n = 2 band, n = 3 box about the optimal grasp; "
              "sampled extent",
       printed=printed_fc_convex_portion)
def check_fc_convex_portion(printed) -> Finding:
    from pydrake.symbolic import Variable

    certificate_2, _, _ = _psd_interval_certificate()
    hessian_3, symbols_3 = _relative_hessian(3)
    invariance_3 = rotation_invariance_proof(3)
    y = [Variable(f"y{i}") for i in range(3)]
    with quiet():
        Y = expression_array(y)
        quadratic = Y @ hessian_3 @ Y
    h = THREE_CONTACT_BOX
    box = {0: (2 * PI / 3 - h, 2 * PI / 3 + h), 1: (4 * PI / 3 - h, 4 * PI / 3 + h)}
    certificate_3 = certify_nonnegative(quadratic, symbols_3.ring, box, quadratic_in=y)
    # Sampled extent of the PSD box (bisection on the smallest eigenvalue over a 101 x 101 grid).
    low, high = h, 1.5
    for _ in range(12):
        middle = 0.5 * (low + high)
        if _three_contact_min_eigenvalue(middle) >= -1e-12:
            low = middle
        else:
            high = middle
    details = {"n2_sos": certificate_2.describe(), "n3_sos": certificate_3.describe(),
               "n3_rotation_invariance": bool(invariance_3.holds), "n3_sampled_psd_half_width": rounded(low, 3)}
    expected = printed()
    if certificate_2.certified and certificate_3.certified and invariance_3.holds and expected:
        return Finding(HOLDS_ON_REGION,
                       f"SOS certificates (Clarabel) of the core's planar Hessian, t = 0: n = 2 on the band "
                       f"|theta_1 - theta_2 - pi| <= pi/2; n = 3 on the box of half-width {h} rad about the "
                       f"120-degree grasp (the Hessian depends on differences only, proved); sampled PSD up to a "
                       f"half-width of about {low:.3f} rad",
                       region=f"n = 2: pi/2 <= theta_1 - theta_2 <= 3 pi/2; n = 3: |theta_i - theta_3 - 2 pi i/3| <= "
                              f"{h} (i = 1, 2), t = 0",
                       details=details)
    return Finding(FAILS, "no certified convex region", counterexample={"n2": certificate_2.describe(),
                                                                        "n3": certificate_3.describe()}, details=details)


# ----------------------------------------------------------------------------
# Rimon–Koditschek properties of eps_FC.


def printed_analytic(expression_is_trigonometric_polynomial):
    """App A (Rimon–Koditschek 1): the control function is analytic on the domain."""
    return bool(expression_is_trigonometric_polynomial)


@claim(id="rk-analytic", section="App A", equations=("17",),
       statement="a navigation function is analytic on the domain (applied to eps_FC)",
       method="symbolic reduction of the core's eps_FC to a polynomial in sin/cos",
       printed=printed_analytic)
def check_rk_analytic(printed) -> Finding:
    symbols = planar_symbols(3)
    from .symbolic import NotPolynomial

    with quiet():
        values = symbols.symbolic()
        try:
            symbols.ring.reduce(force_closure_metric(values["theta"], values["t"]))
            polynomial = True
        except NotPolynomial:
            polynomial = False
    if printed(polynomial):
        return Finding(HOLDS, "the core's eps_FC is a polynomial in sin/cos of the angles and in t (reduced "
                       "symbolically, n = 3): analytic on the whole torus")
    return Finding(FAILS, "not a trigonometric polynomial", counterexample={"polynomial": polynomial})


def _critical_points_two_contacts():
    """Critical points of the core's eps_FC for n = 2, t = 0 on theta_2 = 0 (gradient zero checked)."""
    points = []
    for d in (0.0, PI):
        theta = np.array([d, 0.0])
        model = first_harmonic_wrench(theta[:, None])
        rho = residual(model.w, np.zeros(3))
        from ..sufficiency import sufficiency, sufficiency_gradient

        gradient = sufficiency_gradient(model.G, rho)[:, 0]
        if np.max(np.abs(gradient)) < 1e-12:
            points.append((_core_hessian(theta, np.zeros(3)), float(sufficiency(model.w, np.zeros(3)))))
    return points


def printed_rk_property(critical_points):
    """App A (Rimon–Koditschek, applied to eps_FC): polar — a unique critical point; Morse —
    every critical point has a non-singular Hessian. ``critical_points``: list of (hessian, value)."""
    unique = len(critical_points) == 1
    morse = all(abs(np.linalg.det(np.asarray(h, dtype=float))) > 1e-9 for h, _ in critical_points)
    return {"polar": unique, "morse": morse}


@claim(id="rk-polar", section="App A", equations=("17",),
       statement="a navigation function is polar: a unique position where the gradient vanishes (applied to eps_FC)",
       method="the core's gradient and Hessian at the critical points, n = 2, t = 0",
       printed=printed_rk_property)
def check_rk_polar(printed) -> Finding:
    points = _critical_points_two_contacts()
    verdict = printed(points)["polar"]
    details = {"critical_values": [rounded(v, 6) for _, v in points],
               "hessian_eigenvalues": [rounded(np.linalg.eigvalsh(h), 6) for h, _ in points]}
    if verdict:
        return Finding(HOLDS, "a single critical point", details=details)
    return Finding(FAILS, "n = 2, t = 0: the core's eps_FC has zero gradient at theta_1 - theta_2 = 0 (the maximum, "
                   "eps = 1) and = pi (the minimum, eps = 0), each a whole circle of critical points (common "
                   "rotations): not polar",
                   counterexample={"critical_points_theta": [[0.0, 0.0], [3.1416, 0.0]],
                                   "values": [rounded(v, 6) for _, v in points]}, details=details)


@claim(id="rk-morse", section="App A", equations=("17",),
       statement="a navigation function is Morse: non-singular Hessian at the critical points (applied to eps_FC)",
       method="symbolic H 1 = 0 for the core's Hessian (n = 3, t = 0); Hessians at the critical points",
       printed=printed_rk_property)
def check_rk_morse(printed) -> Finding:
    points = _critical_points_two_contacts()
    symbols = Symbols(angles={"theta": (3,)})
    with quiet():
        hessian = _core_hessian(symbols.symbolic()["theta"], np.zeros(3))
        row_sums = prove_identity(hessian.sum(axis=1), np.zeros(3), symbols.ring)
    verdict = printed(points)["morse"]
    details = {"hessian_times_ones_is_zero_n3": bool(row_sums.holds)}
    if verdict and not row_sums.holds:
        return Finding(HOLDS, "non-singular Hessians at the critical points", details=details)
    return Finding(FAILS, "with t = 0 the core's Hessian satisfies H 1 = 0 identically (proved symbolically, n = 3; "
                   "rotating all contacts together leaves eps_FC unchanged), so every critical point is degenerate: "
                   "not Morse",
                   counterexample={"theta": [3.1416, 0.0], "t": [0.0, 0.0, 0.0],
                                   "hessian": rounded(points[-1][0], 6) if points else None},
                   details=details)


