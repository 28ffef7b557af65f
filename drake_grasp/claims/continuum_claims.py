"""The claim of §3.1.4 on distinct solutions, each realized by infinitely many geometric solutions,
checked symbolically on the moment-closure metric and on the closed loop's linearization."""

from __future__ import annotations

import functools

import numpy as np

from drake_grasp.claims.closed_loop import analyze_catalog, describe
from drake_grasp.claims.compare import quiet
from drake_grasp.claims.findings import FAILS, HOLDS, NUMERICAL, PROOF, Finding
from drake_grasp.claims.models import gradient_of
from drake_grasp.claims.registry import claim
from drake_grasp.claims.symbolic import Symbols, prove_identity, rounded

#: Symbolic and AutoDiffXd Jacobians closer than this are reported as agreeing to it.
SYMBOLIC_AGREEMENT_BOUND = 1e-12


@functools.lru_cache(maxsize=1)
def closed_loop_results() -> tuple:
    """The closed-loop analysis of the catalog (computed once per process)."""
    return tuple(analyze_catalog())


def closed_loop_rows(results=None) -> list[dict]:
    """JSON-ready rows of the closed-loop analysis (rounded for deterministic reports)."""
    results = closed_loop_results() if results is None else results
    rows = []
    for e in results:
        row = e.to_dict()
        row["spectral_radius"] = round(e.spectral_radius, 9)
        row["creep"] = float(f"{e.creep:.1e}")
        row["continuum_alignment"] = round(e.continuum_alignment, 4)
        # Agreement at rounding level is recorded as the bound 1e-12: the exact
        # rounding residue differs between builds and would make the report unstable.
        row["symbolic_difference"] = None if e.symbolic_difference is None else float(
            f"{max(e.symbolic_difference, SYMBOLIC_AGREEMENT_BOUND):.0e}")
        row["explanation"] = describe(e)
        rows.append(row)
    return rows


def printed_infinitely_many():
    """§3.1.4: "the value of the equilibrium error can be used to identify topologically distinct
    solutions, each of which can be realized in an infinite number of geometric solutions"."""
    return True


@claim(id="sec314-continuum", section="§3.1.4", equations=("25", "26", "37"),
       statement="the proposed composition of convex controllers generates a number of distinct solutions; the value "
                 "of the equilibrium error identifies topologically distinct solutions, each of which can be realized "
                 "in an infinite number of geometric solutions",
       method="symbolic partial derivatives of the core's facet metric; eigenvectors of the closed loop's Jacobian "
              "(ToAutoDiffXd of the estimator Diagram) at 30 converged grasps",
       printed=printed_infinitely_many)
def check_infinitely_many(printed, results=None) -> Finding:
    """(a) Symbolic: the core's planar facet metric depends on the surface coordinates through
    sum_i r_i only (all d eps/d r_i are equal), so with the faces fixed its level sets are
    hyperplanes of dimension n - 1 (every point of one has the same error). (b) The closed loop:
    at every converged polygon grasp the eigenvector of the largest eigenvalue of dF/dpsi lies in
    that continuum."""
    from drake_grasp.model.sufficiency import sufficiency
    from drake_grasp.base.wrench import facet_wrench

    symbols = Symbols(angles={"theta0": (3,)}, reals={"r": ((3,), -1.0, 1.0), "t": ((3,), -0.4, 0.4)})
    with quiet():
        values = symbols.symbolic()
        derivative = gradient_of(lambda r: sufficiency(facet_wrench(values["theta0"], r, 0.05)[0], values["t"]),
                                 values["r"])
        proof = prove_identity(derivative[1:], np.repeat(derivative[:1], 2), symbols.ring)
    results = closed_loop_results() if results is None else results
    polygons = [e for e in results if e.object != "circle"]
    aligned = [e for e in polygons if e.continuum_alignment > 0.99]
    worst = min(polygons, key=lambda e: e.continuum_alignment) if polygons else None
    expected = printed()
    details = {"equal_partial_derivatives_proved": bool(proof.holds),
               "polygon_grasps": len(polygons), "leading_eigenvector_in_continuum": len(aligned)}
    if proof.holds and len(aligned) == len(polygons) and expected:
        return Finding(HOLDS, "d eps_MC/d r_i are all equal (proved symbolically, n = 3, any faces and t): eps_MC depends "
                       "on sum_i r_i only, so each converged error is shared by an (n-1)-dimensional continuum of "
                       f"contact placements on the same faces; corroborated: at all {len(polygons)} converged polygon "
                       "grasps the closed loop's leading eigenvector lies in that continuum (alignment > 0.99)",
                       details=details, evidence_class=PROOF)
    counterexample = {"object": worst.object, "contacts": worst.contacts,
                      "alignment": rounded(worst.continuum_alignment, 4)} if worst else {"proof": False}
    return Finding(FAILS, "an equilibrium is isolated or the MC metric is not a function of sum r_i",
                   counterexample=counterexample, details=details,
                   evidence_class=PROOF if not proof.holds else NUMERICAL,
                   why_numerical=None if not proof.holds else "the closed loop's eigenvectors at converged grasps are "
                   "numbers of the estimator Diagram's linearization (AutoDiffXd) at those grasps")
