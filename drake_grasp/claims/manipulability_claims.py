"""Claims of §3.2: the system manipulability M_sys = sum_i m_i and convexity (Eq 41, Fig 11).

The fields m_i are the hand package's max-manipulability models of the
Utah/MIT finger and thumb (Appendix C kinematics, Eq 38–39 index, Fig 11
table smoothed into a C2 B-spline) as the manipulability reflex uses them;
the index itself (``manipulability_index`` of the Appendix C Jacobian) is
used for the symbolic checks. The reflex's registration of the observed plane
with the model plane (Fig 13) is checked on the inclined-plane scenario of the
hand package (a coarse scan here; the full one is
``analysis/reflex_registration.py``).
"""

from __future__ import annotations

import functools
import math

import numpy as np

from drake_grasp.claims.compare import quiet, refutation_evidence
from drake_grasp.claims.findings import COUNTEREXAMPLE, FAILS, HOLDS, NUMERICAL, PROOF, Finding, seeded_rng
from drake_grasp.claims.registry import claim
from drake_grasp.claims.symbolic import Symbols, hessian, prove_identity, rounded


def _digits():
    from drake_grasp.hand.kinematics import DigitKinematics
    from drake_grasp.hand.parameters import default_parameters

    parameters = default_parameters()
    return ({"finger": DigitKinematics.from_finger_parameters(parameters.hand.finger),
             "thumb": DigitKinematics.from_thumb_parameters(parameters.hand.thumb)}, parameters.manipulability)


def _models():
    from drake_grasp.hand.manipulability import load_or_build_max_manipulability_model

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

    from drake_grasp.claims.symbolic import expression_array, jacobian

    m = [Variable(f"m{i}") for i in range(4)]
    with quiet():
        total = printed(expression_array(m))
        derivative = jacobian([total], m)[0]
        proof = prove_identity(derivative, np.ones(4), Symbols().ring)
        sum_proof = prove_identity([total], [sum(expression_array(m))], Symbols().ring)
    if proof.holds and sum_proof.holds:
        return Finding(HOLDS, "d(sum_i m_i)/dm_i = 1 (symbolic, 4 digits); the reflex's system_manipulability sums the "
                       "digits' m_i and adds their gradients with weight 1", evidence_class=PROOF)
    return Finding(FAILS, "dM_sys/dm_i is not 1", counterexample={"derivative": str(derivative)},
                   **refutation_evidence(proof, sum_proof))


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
    from drake_grasp.claims.admissibility_claims import quadratic_forms_add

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
                   **({"evidence_class": COUNTEREXAMPLE} if failure else refutation_evidence(linear, cone)))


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


#: Plane inclinations (deg) of the registration check (a coarse scan: every run is a simulation).
REGISTRATION_ANGLES_DEG = (0.0, 20.0, 45.0)
#: What "approximately equivalent" (Fig 13) is read as: within this angle of the model plane, rad.
REGISTRATION_TOLERANCE = math.radians(5.0)
REGISTRATION_WHY_NUMERICAL = ("the reflex is a simulated gradient ascent (Drake Simulator) on tabulated, smoothed "
                              "max-manipulability fields; its end posture is computed, not derived")


@functools.lru_cache(maxsize=None)
def registration_scan(angles_deg=REGISTRATION_ANGLES_DEG):
    """The inclined-plane scenario (Fig 12-13, waist held, curvature-normalized gain) at ``angles_deg``:
    (the model plane's tilt (rad), its M_sys, rows of the final relation per angle)."""
    from drake_grasp.hand.scenarios import run_inclined_plane

    rows = []
    tilt = m_model = None
    for angle in angles_deg:
        result = run_inclined_plane(math.radians(angle))
        arm = result.postures[-1][result.hand_arm.arm_position_indices]
        tilt, m_model = result.model_plane.tilt, result.model_plane.m_sys
        rows.append({"angle_deg": float(angle), "steps": int(result.steps), "settled": bool(result.settled),
                     "m_sys_before": result.m_sys_before, "m_sys_after": result.m_sys_after,
                     "palm_plane_pitch": result.palm_plane_pitch_after,
                     "registration": result.registration_angle_after, "elbow": float(arm[2]),
                     "palm_pitch_world": result.angle + result.palm_plane_pitch_after})
    return tilt, m_model, tuple(rows)


def printed_registration(angle):
    """§3.2.2, Fig 13: "the new posture has transformed the observed plane into the model plane ... the hand
    plane relationship is now approximately equivalent to that expected" -- the observed plane ends within
    :data:`REGISTRATION_TOLERANCE` of the model plane (``angle``, rad, between them)."""
    return abs(angle) <= REGISTRATION_TOLERANCE


@claim(id="fig13-registration", section="§3.2.2", equations=("41", "42", "Fig 13"),
       statement="the reflex brings the observed plane into registration with the model plane (Fig 13: the new "
                 "posture has transformed the observed plane into the model plane; the hand-plane relationship is "
                 "approximately equivalent to that expected during planning)",
       method="numerical: the inclined-plane scenario (Fig 12-13; Drake Simulator, curvature-normalized reflex, "
              "waist held) at 0, 20 and 45 deg, the final plane read against the plane the preshape expected (palm "
              "normal to it) and against the hand's model plane (through the digits' max-manipulability points, "
              "where M_sys is largest); the full scan is analysis/reflex_registration.py",
       printed=printed_registration)
def check_registration(printed) -> Finding:
    tilt, m_model, rows = registration_scan()
    expected = [bool(printed(r["palm_plane_pitch"])) for r in rows]
    model = [bool(printed(r["registration"])) for r in rows]
    angles = ", ".join(f"{r['angle_deg']:g}" for r in rows)
    to_model = ", ".join(f"{math.degrees(r['registration']):+.1f}" for r in rows)
    to_expected = ", ".join(f"{math.degrees(r['palm_plane_pitch']):+.1f}" for r in rows)
    world = [math.degrees(r["palm_pitch_world"]) for r in rows]
    elbow = max(abs(r["elbow"]) for r in rows)
    details = {
        "model_plane_tilt_deg": rounded(math.degrees(tilt), 2), "m_sys_model_plane": rounded(m_model, 8),
        "runs": [{"plane_deg": r["angle_deg"], "steps": r["steps"], "settled": r["settled"],
                  "m_sys_before": rounded(r["m_sys_before"], 8), "m_sys_after": rounded(r["m_sys_after"], 8),
                  "to_expected_plane_deg": rounded(math.degrees(r["palm_plane_pitch"]), 2),
                  "to_model_plane_deg": rounded(math.degrees(r["registration"]), 2),
                  "palm_pitch_world_deg": rounded(math.degrees(r["palm_pitch_world"]), 2),
                  "elbow_rad": rounded(r["elbow"], 6)} for r in rows],
        "registered_with_expected_plane": expected, "registered_with_model_plane": model,
    }
    numbers = (f"inclined plane at {angles} deg: the final plane lies {to_model} deg from the hand's model plane "
               f"(tilted {math.degrees(tilt):.1f} deg from the palm) and {to_expected} deg from the plane the "
               f"preshape expected (palm normal to it)")
    if all(model) or all(expected):
        reading = "model plane" if all(model) else "expected plane"
        return Finding(HOLDS, f"{numbers}: registered with the {reading} at every angle", details=details,
                       evidence_class=NUMERICAL, why_numerical=REGISTRATION_WHY_NUMERICAL)
    worst = max(rows, key=lambda r: abs(r["registration"]))
    if elbow < 1e-6:
        why = (f"the end posture is the arm's reach, not registration: the elbow ends straight (|elbow| < 1e-6 rad) "
               f"and the palm's pitch in the world at {min(world):.1f} to {max(world):.1f} deg whatever the plane")
    else:
        why = f"the elbow ends at up to {elbow:.3f} rad"
    return Finding(
        FAILS,
        f"{numbers}; {why}; M_sys ends at {min(r['m_sys_after'] for r in rows):.4e} to "
        f"{max(r['m_sys_after'] for r in rows):.4e}, the model plane's is {m_model:.4e}",
        counterexample={"plane_deg": worst["angle_deg"],
                        "to_model_plane_deg": rounded(math.degrees(worst["registration"]), 2),
                        "to_expected_plane_deg": rounded(math.degrees(worst["palm_plane_pitch"]), 2),
                        "elbow_rad": rounded(worst["elbow"], 6)},
        details=details, evidence_class=NUMERICAL, why_numerical=REGISTRATION_WHY_NUMERICAL)
