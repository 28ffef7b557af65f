"""Claims of Appendix A.2 and Fig 3 / §3.1.2 on the planar force-closure Hessian (Eq 44–47).

Its model and entries (Eq 44, 14, 45), the conditions of Sylvester's test
(Eq 46–47) and what holds instead (determinant zero, semi-definite on an
interval with a single positive eigenvalue), the convex interval of Fig 3
and the certified convex region of §3.1.2; then the Rimon–Koditschek
properties of ``epsilon_S^FC`` (analytic, polar, Morse) at its critical
points.

Every Hessian is the core's: ``sufficiency_hessian`` of the first-harmonic
model, or symbolic second derivatives of the core's metric. Regions are
certified by sum-of-squares programs (:mod:`~drake_grasp.claims.sos`).
"""

from __future__ import annotations

import functools
import math
from fractions import Fraction

import numpy as np

from drake_grasp.model.sufficiency import residual, sufficiency_hessian
from drake_grasp.base.wrench import first_harmonic_wrench
from drake_grasp.claims.compare import combined_finding, compare, quiet, refutation_evidence
from drake_grasp.claims.findings import (
    CERTIFICATE,
    COUNTEREXAMPLE,
    FAILS,
    HOLDS,
    HOLDS_ON_REGION,
    NUMERICAL,
    PROOF,
    Finding,
    seeded_rng,
)
from drake_grasp.claims.models import force_closure_metric, hessian_of, planar_symbols
from drake_grasp.claims.registry import claim
from drake_grasp.claims.sos import identity_certificate
from drake_grasp.claims.symbolic import Symbols, evaluate, expression_array, prove_identity, rounded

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
# A.2: the planar Hessian, Sylvester's conditions (Eq 46–47) and what holds instead.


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
        correction_results=corrections, used_in=("drake_grasp.model.sufficiency.sufficiency_hessian_diagonal",
                                                 "drake_grasp.model.sufficiency.sufficiency_hessian"))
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
                            used_in=("drake_grasp.model.sufficiency.sufficiency_hessian",))


def printed_eq46(delta):
    """Eq 46: ``-cos(theta_1 - theta_2) > 0``, "satisfied when pi/2 <= theta_1 - theta_2 <= 3 pi/2"."""
    return -np.cos(delta) > 0.0


@claim(id="eq46-condition", section="App A.2", equations=("46",),
       statement="Sylvester's theorem requires -cos(theta1 - theta2) > 0; the first condition is satisfied when pi/2 "
                 "<= (theta1 - theta2) <= 3 pi/2",
       method="exact certificate (-cos d = 1 * g with the arc constraint g = -cos d, rational) on the interval; scan of the strict inequality",
       printed=printed_eq46)
def check_eq46(printed) -> Finding:
    """Exact certificate that the core's H11 (= -cos(d)/2, the printed entry up to Eq 45's factor) is
    >= 0 on the closed interval; the printed strict predicate on and outside it."""
    certificate = _minus_cos_certificate()
    grid = np.linspace(0.0, 2 * PI, 3601)
    inside = (grid > INTERVAL[0] + 1e-9) & (grid < INTERVAL[1] - 1e-9)
    holds = np.array([bool(printed(d)) for d in grid])
    interior_ok = bool(np.all(holds[inside]))
    endpoints = [rounded(-math.cos(INTERVAL[0]), 12), rounded(-math.cos(INTERVAL[1]), 12)]
    outside_fails = not np.any(holds[(grid < INTERVAL[0] - 1e-9) | (grid > INTERVAL[1] + 1e-9)])
    details = {"sos": certificate.describe(), "minus_cos_at_endpoints": endpoints}
    if certificate.certified and interior_ok and outside_fails:
        return Finding(HOLDS_ON_REGION,
                       f"{certificate.describe()} for the core's 2 H11 = -cos(d) >= 0 on [pi/2, 3 pi/2], and -cos(d) "
                       "= 0 on the circle only at d = pi/2, 3 pi/2 (c = 0), so the strict inequality holds on the open "
                       "interval; it fails at the endpoints (= 0) and outside (3600-point scan of the printed "
                       "predicate)",
                       region="pi/2 < theta_1 - theta_2 < 3 pi/2 (mod 2 pi), open: -cos = 0 at the endpoints",
                       details=details, evidence_class=CERTIFICATE,
                       certificates=(certificate.to_dict(MINUS_COS_CERTIFICATE),))
    return Finding(FAILS, "condition 46 does not hold on the printed interval",
                   counterexample={"sos": certificate.describe(), "interior_ok": interior_ok}, details=details,
                   evidence_class=COUNTEREXAMPLE if not interior_ok or not outside_fails else NUMERICAL,
                   why_numerical=None if not interior_ok or not outside_fails else "the SOS program found no "
                   "certificate")


#: The name of the certificate of -cos(theta_1 - theta_2) >= 0 on the interval (eq46, A2-single-positive-eigenvalue).
MINUS_COS_CERTIFICATE = "2 H11 = -cos(theta_1 - theta_2) >= 0 on [pi/2, 3 pi/2] (n = 2, t = 0)"


@functools.lru_cache(maxsize=1)
def _minus_cos_certificate():
    """Exact certificate that the core's 2 H11 (= -cos(d), n = 2, t = 0) is >= 0 on the interval: the
    identity ``2 H11 = 1 * g`` with the arc constraint ``g = -cos d``."""
    hessian, symbols = _relative_hessian(2)
    with quiet():
        delta = symbols.symbolic()["delta"][0]
        return identity_certificate(2.0 * hessian[0, 0], symbols.ring, [(-np.cos(delta), [[1]], [1.0])])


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
        return Finding(HOLDS, "the determinant is positive at every sampled point", details=details,
                       evidence_class=NUMERICAL, why_numerical="the predicate was only evaluated at sampled points")
    return Finding(FAILS, "the core's Hessian (n=2, t=0) has det = 0 identically (proved symbolically; it depends on "
                   "theta_1 - theta_2 only, also proved), so condition 47 (> 0) never holds and Sylvester's test for "
                   "definiteness fails everywhere", counterexample=first, details=details,
                   evidence_class=PROOF if proof.holds else COUNTEREXAMPLE)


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
                       "task bias t != 0 it is not (example in details)", details=details, evidence_class=PROOF)
    return Finding(FAILS, "the determinant is not identically zero",
                   counterexample={"proof_residual": rounded(proof.residual, 9)}, details=details,
                   evidence_class=PROOF if not proof.holds else COUNTEREXAMPLE)


#: The name of the certificate of y^T H y >= 0 on the interval (A2-psd-interval, sec312-fc-convex-region).
PSD_CERTIFICATE = "y^T H y >= 0 on pi/2 <= theta_1 - theta_2 <= 3 pi/2 (n = 2, t = 0)"


@functools.lru_cache(maxsize=1)
def _psd_interval_certificate():
    from pydrake.symbolic import Variable

    hessian, symbols = _relative_hessian(2)
    y = [Variable(f"y{i}") for i in range(2)]
    with quiet():
        Y = expression_array(y)
        quadratic = Y @ hessian @ Y
        delta = symbols.symbolic()["delta"][0]
        # y^T H y = 1/2 (-cos d) (y_0 - y_1)^2: the arc constraint -cos d >= 0 times a square.
        certificate = identity_certificate(quadratic, symbols.ring,
                                           [(-np.cos(delta), _difference_square(Fraction(1, 2)), Y)], quadratic_in=y)
    return certificate, hessian, symbols


def _difference_square(weight: Fraction) -> list:
    """The Gram matrix of ``weight (y_i - y_j)^2`` in the basis ``(y_i, y_j)``."""
    return [[weight, -weight], [-weight, weight]]


def printed_psd_on_interval(hessian):
    """A.2: the Hessian (n = 2, t = 0) "is positive semi-definite in this interval" pi/2 <= theta_1 - theta_2 <= 3 pi/2."""
    return float(np.linalg.eigvalsh(np.asarray(hessian, dtype=float)).min()) >= -1e-12


@claim(id="A2-psd-interval", section="App A.2", equations=("45", "46", "47"),
       statement="the Hessian is, therefore, positive semi-definite in this interval (pi/2 <= theta1 - theta2 <= 3 "
                 "pi/2)",
       method="exact certificate of y^T H y >= 0 on the interval (y^T H y = (1/2) g (y_1 - y_2)^2, g = -cos d); scan outside",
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
                       "holds by the eigenvalues", details=details, evidence_class=CERTIFICATE,
                       certificates=(certificate.to_dict(PSD_CERTIFICATE),))
    return Finding(FAILS, "the Hessian is not PSD on the interval",
                   counterexample={"sos": certificate.describe()}, details=details,
                   evidence_class=COUNTEREXAMPLE if not ok_inside else NUMERICAL,
                   why_numerical=None if not ok_inside else "the SOS program found no certificate")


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
    certificate = _minus_cos_certificate()
    grid = np.linspace(INTERVAL[0], INTERVAL[1], 1801)[1:-1]
    failure = None
    for d in grid:
        eigenvalues = np.linalg.eigvalsh(evaluate(hessian, symbols.environment({"delta": np.array([d])})))
        if not printed(eigenvalues) and failure is None:
            failure = {"theta_1_minus_theta_2": rounded(d, 4), "eigenvalues": rounded(eigenvalues, 9)}
    details = {"trace_is_minus_cos": bool(trace_proof.holds), "determinant_zero": bool(determinant_proof.holds)}
    if trace_proof.holds and determinant_proof.holds and certificate.certified and failure is None:
        return Finding(HOLDS, "trace = -cos(d) and det = 0 (proved symbolically for the core's Hessian, n=2, t=0): "
                       f"eigenvalues 0 and -cos(d); {certificate.describe()} for -cos(d) >= 0 on [pi/2, 3 pi/2], zero "
                       "only at the endpoints (c = 0): one positive eigenvalue on the open interval (1800-point scan "
                       "of the printed predicate)", details=details, evidence_class=CERTIFICATE,
                       certificates=(certificate.to_dict(MINUS_COS_CERTIFICATE),))
    return Finding(FAILS, "the eigenvalues are not {0, positive} on the interval",
                   counterexample=failure or {"proofs": details}, details=details,
                   **({"evidence_class": COUNTEREXAMPLE} if failure else
                      refutation_evidence(trace_proof, determinant_proof)))


# ----------------------------------------------------------------------------
# Fig 3 and §3.1.2: the convex interval and the certified convex region.


def printed_fig3_convex(second_derivative):
    """Fig 3 / §3.1.2: with a contact fixed at theta = 0 (t = 0) "the resulting sufficiency metric
    is convex in the interval [pi/2, 3 pi/2]" of the moving contact: d2 eps / d theta2 >= 0 there."""
    return second_derivative >= -1e-12


@claim(id="fig3-convex-interval", section="§3.1.2", equations=("17", "Fig 3"),
       statement="a contact fixed at theta = 0 (t = 0): the resulting sufficiency metric is convex in the interval "
                 "[pi/2, 3 pi/2]",
       method="exact certificate of the core's second derivative on the interval (-cos(theta)/2 = (1/2) g, g = -cos theta); scan outside",
       printed=printed_fig3_convex)
def check_fig3(printed) -> Finding:
    """Exact certificate of the core's d2 eps_FC / d theta_2^2 >= 0 (theta_1 = 0) on the interval
    (``= (1/2) g``, ``g = -cos theta``); exactness of the interval."""
    symbols = Symbols(angles={"theta": ()})
    from pydrake.symbolic import Variable

    with quiet():
        theta = symbols.symbolic()["theta"]
        moving = expression_array([theta])
        second = hessian_of(lambda x, reference=None: force_closure_metric(
            np.concatenate([expression_array([0.0]), x]), np.zeros(3)), moving)[0, 0]
    ring = symbols.ring
    with quiet():
        certificate = identity_certificate(second, ring, [(-np.cos(theta), [[Fraction(1, 2)]], [1.0])])
    grid = np.linspace(0.0, 2 * PI, 3601)
    values = np.array([float(second.Evaluate(symbols.environment({"theta": np.array(g)}))) for g in grid])
    inside = (grid >= INTERVAL[0]) & (grid <= INTERVAL[1])
    ok_inside = all(printed(v) for v in values[inside])
    exact = not any(printed(v) and v > 1e-9 for v in values[~inside])
    details = {"sos": certificate.describe(), "interval_is_exact": bool(exact)}
    if certificate.certified and ok_inside:
        return Finding(HOLDS, f"{certificate.describe()} for the core's d2 eps_FC/d theta2 = -cos(theta)/2 >= 0 "
                       "(theta_1 = 0, t = 0) on [pi/2, 3 pi/2]; negative everywhere outside (exact interval)",
                       details=details, evidence_class=CERTIFICATE,
                       certificates=(certificate.to_dict("d2 eps_FC/d theta2 = -cos(theta)/2 >= 0 on [pi/2, 3 pi/2] "
                                                         "(theta_1 = 0, t = 0)"),))
    worst = int(np.argmin(np.where(inside, values, np.inf)))
    return Finding(FAILS, "the metric is not convex on the interval",
                   counterexample={"theta": rounded(grid[worst], 4), "second_derivative": rounded(values[worst], 6)},
                   details=details, evidence_class=COUNTEREXAMPLE if not ok_inside else NUMERICAL,
                   why_numerical=None if not ok_inside else "the SOS program found no certificate")


def _three_contact_min_eigenvalue(half_width, count=101):
    grid = np.linspace(-half_width, half_width, count)
    a, b = np.meshgrid(2 * PI / 3 + grid, 4 * PI / 3 + grid)
    theta = np.stack([a.ravel(), b.ravel(), np.zeros(a.size)], -1)
    return float(np.linalg.eigvalsh(_core_hessian(theta, np.zeros(3))).min())


#: Half-width (rad) of the box about the optimal three-contact grasp inside the certified region
#: (every two contacts at least pi/2 apart).
THREE_CONTACT_BOX = PI / 12


def printed_fc_convex_portion():
    """§3.1.2: the force-closure model "yields a convex sufficiency metric over a portion of the
    contact configuration space in the planar case when t = 0" (Appendix A.2)."""
    return True


@claim(id="sec312-fc-convex-region", section="§3.1.2, App A.2", equations=("17", "45"),
       statement="this wrench model yields a convex sufficiency metric over a portion of the contact configuration "
                 "space in the planar case when t = 0",
       method="exact certificates (identities with explicit squares, rational) of the core's Hessian: n = 2 band, "
              "n = 3 region where every two contacts are at least pi/2 apart; sampled extent about the optimal grasp",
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
    with quiet():
        d0, d1 = symbols_3.symbolic()["delta"]
        # y^T H y = (2/9) sum_{i<j} (-cos(theta_i - theta_j)) (y_i - y_j)^2 (theta_3 = 0).
        pairs = [(-np.cos(d0), (Y[0], Y[2])), (-np.cos(d1), (Y[1], Y[2])), (-np.cos(d0 - d1), (Y[0], Y[1]))]
        certificate_3 = identity_certificate(
            quadratic, symbols_3.ring, [(g, _difference_square(Fraction(2, 9)), list(basis)) for g, basis in pairs],
            quadratic_in=y)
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
                       "exact certificates of the core's planar Hessian, t = 0 (identities with explicit squares, "
                       "rational, checked exactly): n = 2, y^T H y = (1/2)(-cos d)(y_1 - y_2)^2 on the band "
                       "|theta_1 - theta_2 - pi| <= pi/2; n = 3, y^T H y = (2/9) sum_{i<j} (-cos(theta_i - theta_j)) "
                       "(y_i - y_j)^2 wherever every two contacts are at least pi/2 apart (this contains the box of "
                       f"half-width pi/12 about the 120-degree grasp; the Hessian depends on differences only, "
                       f"proved); sampled PSD up to a half-width of about {low:.3f} rad about that grasp",
                       region="n = 2: pi/2 <= theta_1 - theta_2 <= 3 pi/2; n = 3: cos(theta_i - theta_j) <= 0 for "
                              "every pair (every two contacts at least pi/2 apart), t = 0",
                       details=details, evidence_class=CERTIFICATE,
                       certificates=(certificate_2.to_dict(PSD_CERTIFICATE),
                                     certificate_3.to_dict("y^T H y >= 0 where cos(theta_i - theta_j) <= 0 for "
                                                           "every pair (n = 3, t = 0)")))
    return Finding(FAILS, "no certified convex region", counterexample={"n2": certificate_2.describe(),
                                                                        "n3": certificate_3.describe()}, details=details,
                   evidence_class=NUMERICAL, why_numerical="the SOS programs found no certificate")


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
    from drake_grasp.claims.symbolic import NotPolynomial

    with quiet():
        values = symbols.symbolic()
        try:
            symbols.ring.reduce(force_closure_metric(values["theta"], values["t"]))
            polynomial = True
        except NotPolynomial:
            polynomial = False
    if printed(polynomial):
        return Finding(HOLDS, "the core's eps_FC is a polynomial in sin/cos of the angles and in t (reduced "
                       "symbolically, n = 3): analytic on the whole torus", evidence_class=PROOF)
    return Finding(FAILS, "not a trigonometric polynomial", counterexample={"polynomial": polynomial},
                   evidence_class=PROOF)


def _critical_points_two_contacts():
    """Critical points of the core's eps_FC for n = 2, t = 0 on theta_2 = 0 (gradient zero checked)."""
    points = []
    for d in (0.0, PI):
        theta = np.array([d, 0.0])
        model = first_harmonic_wrench(theta[:, None])
        rho = residual(model.w, np.zeros(3))
        from drake_grasp.model.sufficiency import sufficiency, sufficiency_gradient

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
        return Finding(HOLDS, "a single critical point", details=details, evidence_class=NUMERICAL,
                       why_numerical="the critical points were only looked for on theta_2 = 0")
    return Finding(FAILS, "n = 2, t = 0: the core's eps_FC has zero gradient at theta_1 - theta_2 = 0 (the maximum, "
                   "eps = 1) and = pi (the minimum, eps = 0), each a whole circle of critical points (common "
                   "rotations): not polar",
                   counterexample={"critical_points_theta": [[0.0, 0.0], [3.1416, 0.0]],
                                   "values": [rounded(v, 6) for _, v in points]}, details=details,
                   evidence_class=COUNTEREXAMPLE)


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
        return Finding(HOLDS, "non-singular Hessians at the critical points", details=details,
                       evidence_class=NUMERICAL, why_numerical="the Hessians were only evaluated at two critical points")
    return Finding(FAILS, "with t = 0 the core's Hessian satisfies H 1 = 0 identically (proved symbolically, n = 3; "
                   "rotating all contacts together leaves eps_FC unchanged), so every critical point is degenerate: "
                   "not Morse",
                   counterexample={"theta": [3.1416, 0.0], "t": [0.0, 0.0, 0.0],
                                   "hessian": rounded(points[-1][0], 6) if points else None},
                   details=details, evidence_class=PROOF if row_sums.holds else COUNTEREXAMPLE)
