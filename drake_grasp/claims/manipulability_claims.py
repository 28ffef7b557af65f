"""Claims of §3.2: the system manipulability M_sys = sum_i m_i and convexity (Eq 41, Fig 11).

The fields m_i are the hand package's max-manipulability models of the
Utah/MIT finger and thumb (Appendix C kinematics, Eq 38–39 index, Fig 11
table smoothed into a C2 B-spline) as the manipulability reflex uses them;
the index itself (``manipulability_index`` of the Appendix C Jacobian) is
used for the symbolic checks.
"""

from __future__ import annotations

import numpy as np

from .compare import quiet
from .findings import COUNTEREXAMPLE, FAILS, HOLDS, NUMERICAL, PROOF, Finding, seeded_rng
from .registry import claim
from .symbolic import Symbols, hessian, prove_identity, rounded


def _digits():
    from ..hand.kinematics import DigitKinematics
    from ..hand.parameters import default_parameters

    parameters = default_parameters()
    return ({"finger": DigitKinematics.from_finger_parameters(parameters.hand.finger),
             "thumb": DigitKinematics.from_thumb_parameters(parameters.hand.thumb)}, parameters.manipulability)


def _models():
    from ..hand.manipulability import load_or_build_max_manipulability_model

    digits, parameters = _digits()
    return {kind: load_or_build_max_manipulability_model(digit, parameters) for kind, digit in digits.items()}


def printed_msys(m):
    """§3.2.2 / Eq 41: ``M_sys = sum_i m_i``, hence ``dM_sys / dm_i = 1``."""
    return sum(m)


@claim(id="sec32-msys-sum", section="§3.2.2", equations=("41",),
       statement="M_sys = sum_i m_i  =>  dM_sys / dm_i = 1",
       method="symbolic Jacobian",
       printed=printed_msys)
def check_msys(printed) -> Finding:
    from pydrake.symbolic import Variable

    from .symbolic import expression_array, jacobian

    m = [Variable(f"m{i}") for i in range(4)]
    with quiet():
        total = printed(expression_array(m))
        derivative = jacobian([total], m)[0]
        proof = prove_identity(derivative, np.ones(4), Symbols().ring)
        sum_proof = prove_identity([total], [sum(expression_array(m))], Symbols().ring)
    if proof.holds and sum_proof.holds:
        return Finding(HOLDS, "d(sum_i m_i)/dm_i = 1 (symbolic, 4 digits); the reflex's system_manipulability sums the "
                       "digits' m_i and adds their gradients with weight 1", evidence_class=PROOF)
    return Finding(FAILS, "dM_sys/dm_i is not 1", counterexample={"derivative": str(derivative)}, evidence_class=PROOF)


def printed_sum_convex(hessians):
    """§3.2.2: "the sum of convex functions is itself a convex function" (footnote: positive definite
    Hessians sum to positive definite Hessians): PSD Hessians sum to a PSD Hessian."""
    total = sum(np.asarray(h, dtype=float) for h in hessians)
    return float(np.linalg.eigvalsh(total).min()) >= -1e-10


@claim(id="sec32-sum-convex", section="§3.2.2", equations=("41",),
       statement="the summation in Equation 41 yields a convex composition since the sum of convex functions is itself "
                 "a convex function (positive definite Hessians sum to positive definite Hessians)",
       method="symbolic linearity of the Hessian on Appendix C fields; 2000 sampled PSD sums",
       printed=printed_sum_convex)
def check_sum_convex(printed) -> Finding:
    """Linearity of the Hessian proved symbolically on two trigonometric-polynomial fields of the
    Appendix C kinematics (the fingertip heights of finger and thumb, in the same joint angles),
    then the printed rule on sampled PSD/PD matrices."""
    digits, _ = _digits()
    symbols = Symbols(angles={"q": (4,)})
    with quiet():
        q = symbols.symbolic()["q"]
        fields = [digit.forward_kinematics(q)[1] for digit in digits.values()]
        variables = list(symbols.variables["q"])
        h_sum = hessian(fields[0] + fields[1], variables)
        h_parts = hessian(fields[0], variables) + hessian(fields[1], variables)
        linear = prove_identity(h_sum, h_parts, symbols.ring)
    rng = seeded_rng("sec32-sum-convex")
    from .admissibility_claims import quadratic_forms_add

    cone = quadratic_forms_add(rng)
    failure = None
    for _ in range(2000):
        size = int(rng.integers(1, 6))
        parts = []
        for _ in range(int(rng.integers(2, 5))):
            B = rng.normal(size=(size, size))
            parts.append(B @ B.T + (rng.uniform(0, 0.1) if rng.uniform() < 0.5 else 0.0) * np.eye(size))
        if not printed(parts) and failure is None:
            failure = {"sizes": size, "parts": len(parts)}
    details = {"hessian_linear": bool(linear.holds), "quadratic_forms_add": bool(cone.identical)}
    if linear.holds and cone.identical and cone.method != "sampled" and failure is None:
        return Finding(HOLDS, "the Hessian of a sum of Appendix C fields (finger and thumb fingertip heights) is the sum "
                       "of their Hessians, and y^T (H1 + H2) y = y^T H1 y + y^T H2 y for generic symmetric H1, H2 "
                       "(both proved symbolically): a sum of PSD (PD) Hessians is PSD (PD); the printed rule holds on "
                       "2000 sampled sums", details=details, evidence_class=PROOF)
    return Finding(FAILS, "a sum of convex functions was not convex", counterexample=failure or details, details=details,
                   evidence_class=COUNTEREXAMPLE if failure else PROOF)


def field_convexity(model, printed, margin_cells: int = 3):
    """Classify the smoothed field's Hessian (central differences of its analytic gradient) at every
    reachable cell at least ``margin_cells`` from an unreachable one: fractions convex / concave."""
    from scipy.ndimage import binary_erosion

    reachable = np.isfinite(model.index)
    interior = binary_erosion(reachable, iterations=margin_cells)
    y_centres, rho_centres = model.cell_centers()
    rows, columns = np.nonzero(interior)
    y, rho = y_centres[rows], rho_centres[columns]
    h = 0.25 * model.cell_size
    _, gy_plus, gr_y_plus = model.value_and_gradient(y + h, rho)
    _, gy_minus, gr_y_minus = model.value_and_gradient(y - h, rho)
    _, gy_rplus, gr_plus = model.value_and_gradient(y, rho + h)
    _, gy_rminus, gr_minus = model.value_and_gradient(y, rho - h)
    h_yy = (gy_plus - gy_minus) / (2 * h)
    h_rr = (gr_plus - gr_minus) / (2 * h)
    h_yr = 0.5 * ((gr_y_plus - gr_y_minus) / (2 * h) + (gy_rplus - gy_rminus) / (2 * h))
    hessians = np.stack([np.stack([h_yy, h_yr], -1), np.stack([h_yr, h_rr], -1)], -2)
    eigenvalues = np.linalg.eigvalsh(hessians)
    convex = np.array([printed(H) for H in hessians])
    concave = eigenvalues[:, 1] <= 0.0
    worst = int(np.argmin(eigenvalues[:, 0]))
    return {"cells": int(len(y)), "convex_fraction": float(convex.mean()), "concave_fraction": float(concave.mean()),
            "worst": {"y": rounded(y[worst], 4), "rho": rounded(rho[worst], 4),
                      "hessian_eigenvalues": rounded(eigenvalues[worst], 4)}}


#: Why the manipulability fields rest on numbers.
FIELDS_WHY_NUMERICAL = ("the fields are the hand's max-manipulability models: a table of Fig 11 over the workspace, "
                        "smoothed into a B-spline; their Hessians at the cells (central differences of the spline's "
                        "gradient) are numbers of that numerical model, not of a closed form")


def printed_convex_fields(hessian_2x2):
    """§3.2.2: "the system manipulability is a convex composition of independent, convex fields" (the
    paper's note: only a portion of the field is convex for the Utah/MIT finger, even less for the
    thumb): the predicate "convex at this point of the field"."""
    return float(np.linalg.eigvalsh(np.asarray(hessian_2x2, dtype=float)).min()) >= 0.0


@claim(id="sec32-convex-fields", section="§3.2.2", equations=("41", "Fig 11"),
       statement="the system manipulability is a convex composition of independent, convex fields (only a portion of "
                 "the manipulability field is convex for the Utah/MIT finger kinematics, even less for the thumb)",
       method="Hessians (central differences of the analytic B-spline gradient) of the hand's max-manipulability "
              "models at every interior reachable cell",
       printed=printed_convex_fields)
def check_convex_fields(printed) -> Finding:
    models = _models()
    summary = {kind: field_convexity(model, printed) for kind, model in models.items()}
    details = {kind: {"interior_cells": s["cells"], "convex_fraction": rounded(s["convex_fraction"], 3),
                      "concave_fraction": rounded(s["concave_fraction"], 3)} for kind, s in summary.items()}
    finger, thumb = summary["finger"], summary["thumb"]
    note_convex = finger["convex_fraction"] < 1.0 and thumb["convex_fraction"] < finger["convex_fraction"]
    note_concave = 0.0 < finger["concave_fraction"] < 1.0 and thumb["concave_fraction"] < finger["concave_fraction"]
    details["paper_note_holds_read_as_convex"] = bool(note_convex)
    details["paper_note_holds_read_as_concave"] = bool(note_concave)
    numerical = {"evidence_class": NUMERICAL, "why_numerical": FIELDS_WHY_NUMERICAL}
    if finger["convex_fraction"] == 1.0 and thumb["convex_fraction"] == 1.0:
        return Finding(HOLDS, "both manipulability fields are convex at every interior cell", details=details,
                       **numerical)
    return Finding(
        FAILS,
        f"Hessians of the hand's smoothed max-manipulability fields (Fig 11) at the interior reachable cells: convex "
        f"(PSD) at {100 * finger['convex_fraction']:.1f} % (finger) and {100 * thumb['convex_fraction']:.1f} % (thumb), "
        f"concave at {100 * finger['concave_fraction']:.1f} % / {100 * thumb['concave_fraction']:.1f} %; read as "
        f"'concave' (what gradient ascent needs) the note 'only a portion, less for the thumb' "
        f"{'holds' if note_concave else 'does not hold'}",
        counterexample={"digit": "finger", **finger["worst"]}, details=details, **numerical)
