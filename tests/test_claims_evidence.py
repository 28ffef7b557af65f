"""Evidence classes of the claims analysis and the exact certificates written beside the report."""

import copy
import json
from fractions import Fraction
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from drake_grasp.claims.certificates import verify
from drake_grasp.claims.findings import (
    CERTIFICATE,
    COUNTEREXAMPLE,
    EVIDENCE_CLASSES,
    FAILS,
    HOLDS,
    HOLDS_WITH_CORRECTION,
    NUMERICAL,
    PROOF,
    Finding,
    weakest,
)
from drake_grasp.claims.report import CERTIFICATES_NAME, certificates_json, summary_table
from drake_grasp.cli import main
from claims_helpers import entries_by_id, full_analysis

ROOT = Path(__file__).resolve().parents[1]

#: Claims that are statements about specific numerical models (they may stay numerical): the models of
#: catalog objects, the hand's fields, the core's float Luce surfaces, and Theorem A.1 beyond n = 3.
NUMERICAL_MODELS = {"fig2-square-attractors", "eq16-first-harmonic", "eq28-regulator", "eq31-regulator",
                    "sec32-convex-fields", "fig13-registration", "appD-boundary", "eq58-sigma",
                    "eq59-63-derivatives", "thmA1-sylvester"}


def test_every_finding_names_its_evidence_class_and_numerical_ones_say_why():
    for entry in full_analysis().entries:
        assert entry["evidence_class"] in EVIDENCE_CLASSES, entry["id"]
        if entry["evidence_class"] == NUMERICAL:
            assert entry["why_numerical"], entry["id"]
        if entry["evidence_class"] == CERTIFICATE:
            assert entry["certificates"], entry["id"]


def test_algebraic_verdicts_rest_on_proofs_or_certificates():
    by_id = entries_by_id()
    numerical = {i for i, e in by_id.items() if e["evidence_class"] == NUMERICAL}
    assert numerical <= NUMERICAL_MODELS, sorted(numerical - NUMERICAL_MODELS)
    for claim_id in ("eq48-50-coefficients", "eq51-quadratic", "eq22-regulator", "eq22-floor", "eq32-35-luce",
                     "eq56-57-intercepts", "appD-gradient-norm", "eq64-sigma-boundary", "appD-coefficients",
                     "eq20-phase", "eq21-minimizer", "eq24-phi-regulator", "eq27-theta-star", "eq30-phi-star",
                     "mc-positive-definite"):
        assert by_id[claim_id]["evidence_class"] == PROOF, claim_id
    # Proved for n <= 3 only, and sampled beyond: the class says so.
    assert by_id["thmA1-sylvester"]["why_numerical"].startswith("proof (n <= 3) + numerical")


def test_a_finding_refuses_a_class_without_what_it_needs():
    with pytest.raises(ValueError, match="evidence class"):
        Finding(HOLDS, "no class")
    with pytest.raises(ValueError, match="unknown evidence class"):
        Finding(HOLDS, "a guess", evidence_class="intuition")
    with pytest.raises(ValueError, match="not a proof"):
        Finding(HOLDS, "sampled", evidence_class=NUMERICAL)
    with pytest.raises(ValueError, match="certificates"):
        Finding(HOLDS, "certified", evidence_class=CERTIFICATE)
    assert weakest([PROOF, CERTIFICATE]) == CERTIFICATE and weakest([PROOF, NUMERICAL, COUNTEREXAMPLE]) == NUMERICAL


def test_the_summary_counts_verdicts_by_class_in_the_text_and_the_report():
    analysis = full_analysis()
    by_class = analysis.verdicts_by_class()
    assert sum(sum(row.values()) for row in by_class.values()) == len(analysis.entries)
    text = summary_table(analysis)
    classes = analysis.class_counts()
    assert "evidence: " + ", ".join(f"{c} {classes[c]}" for c in EVIDENCE_CLASSES) in text
    assert "verdicts by evidence:" in text
    report = (ROOT / "analysis" / "claims_report.md").read_text()
    row = f"| `{FAILS}` | {analysis.counts()[FAILS]} | " + " | ".join(str(by_class[FAILS][c]) for c in EVIDENCE_CLASSES)
    assert row in report


def test_the_command_prints_the_class_in_the_table_and_the_json(capsys):
    assert main(["convexity", "--claims", "eq51-quadratic,eq46-condition", "--json", "--quiet"]) == 0
    printed = json.loads(capsys.readouterr().out)
    assert [e["evidence_class"] for e in printed] == [PROOF, CERTIFICATE]
    assert printed[0]["verdict"] == HOLDS_WITH_CORRECTION
    assert printed[1]["certificates"][0]["file"] == CERTIFICATES_NAME
    assert main(["convexity", "--claims", "eq51-quadratic", "--quiet"]) == 0
    out = capsys.readouterr().out
    assert " class " in out.splitlines()[0] and "evidence: proof 1" in out


def _committed_certificates():
    return json.loads((ROOT / "analysis" / CERTIFICATES_NAME).read_text())


def test_the_committed_certificates_are_those_of_the_analysis():
    analysis = full_analysis()
    assert (ROOT / "analysis" / CERTIFICATES_NAME).read_text() == certificates_json(analysis)
    names = {(i, c["name"]) for i, certs in _committed_certificates().items() for c in certs}
    for entry in analysis.to_json():
        for summary in entry.get("certificates", ()):
            assert (entry["id"], summary["name"]) in names


def _with_constant(certificate, constant: str):
    """The certificate of ``p + constant >= 0`` (the same Gram matrices)."""
    bad = copy.deepcopy(certificate)
    size = len(bad["variables"])
    bad["polynomial"].append([0] * size + [constant])
    return bad


def test_every_certificate_checks_exactly_and_no_perturbation_passes():
    certificates = [c for certs in _committed_certificates().values() for c in certs]
    assert len(certificates) >= 5
    for certificate in certificates:
        check = verify(certificate)
        assert check["certified"] and check["identity"] and check["psd"], certificate["name"]
        # A one-sided perturbation of a Gram matrix (not symmetric, and the identity breaks).
        for term in certificate["constraints"]:
            bad = copy.deepcopy(certificate)
            gram = next(t for t in bad["constraints"] if t["basis"] == term["basis"])["gram"]
            gram[0][-1] = str(Fraction(gram[0][-1]) + Fraction(9, 10**7))
            assert not verify(bad)["certified"], certificate["name"]
        # A symmetric perturbation keeps the matrix PSD but breaks the identity.
        bad = copy.deepcopy(certificate)
        gram = bad["constraints"][0]["gram"]
        gram[0][0] = str(Fraction(gram[0][0]) + Fraction(1, 10**12))
        assert not verify(bad)["identity"], certificate["name"]
        # A false statement with the same certificate: p - 9e-7 >= 0.
        assert not verify(_with_constant(certificate, "-9/10000000"))["certified"], certificate["name"]
        # Floats are refused: the certificates keep their numbers exact.
        bad = copy.deepcopy(certificate)
        bad["polynomial"][0][-1] = float(Fraction(bad["polynomial"][0][-1]))
        assert not verify(bad)["certified"], certificate["name"]


def test_the_exact_semidefiniteness_check_accepts_singular_matrices_and_rejects_near_misses():
    from drake_grasp.claims.certificates import is_positive_semidefinite

    half = Fraction(1, 2)
    assert is_positive_semidefinite([[half, -half], [-half, half]])  # rank one, a zero pivot
    assert is_positive_semidefinite([[Fraction(0), Fraction(0)], [Fraction(0), Fraction(2)]])
    # The smallest eigenvalue of each is about -3.5e-9 or less: rejected, whatever its size.
    eps = Fraction(7, 10**9)
    assert not is_positive_semidefinite([[half, -half - eps], [-half - eps, half]])
    assert not is_positive_semidefinite([[Fraction(0), eps], [eps, Fraction(1)]])
    assert not is_positive_semidefinite([[Fraction(1), Fraction(0)], [eps, Fraction(1)]])  # one-sided


def test_the_certificate_check_imports_no_solver():
    code = ("import json, sys; from drake_grasp.claims.certificates import verify; "
            f"data = json.load(open({str(ROOT / 'analysis' / CERTIFICATES_NAME)!r})); "
            "assert all(verify(c)['certified'] for certs in data.values() for c in certs); "
            "assert not any(m.startswith('pydrake') for m in sys.modules), 'pydrake imported'")
    subprocess.run([sys.executable, "-c", code], check=True, cwd=ROOT, capture_output=True, text=True)


def _eq48_50_wrong_c(theta_k, theta_star, error, minimum):
    from drake_grasp.claims.force_closure_gradient_claims import printed_eq48_50

    a, b, c = printed_eq48_50(theta_k, theta_star, error, minimum)
    return a, b, c + 0.1


def _luce_swapped(gamma_fc, gamma_mc):
    from drake_grasp.claims.composition_claims import printed_eq32_35

    general, a_fc, a_mc = printed_eq32_35(gamma_fc, gamma_mc)
    return general, a_mc, a_fc


def _eq59_63_wrong_sign(*arguments):
    from drake_grasp.claims.composition_claims import printed_eq59_63

    out = list(printed_eq59_63(*arguments))
    out[3] = -out[3]
    return tuple(out)


def _positive_root(r, theta, sigma):
    from drake_grasp.claims.composition_claims import printed_coefficients

    return tuple(-x for x in printed_coefficients(r, theta, sigma))


#: (claim, a right encoding written with numpy (None: the printed one), a wrong one): the proofs
#: must tell them apart, the right one as a proof (sampled on the core's float surfaces for App D).
PROOF_CASES = [
    ("eq48-50-coefficients", None, _eq48_50_wrong_c),
    ("eq51-quadratic", "corrected_eq51", None),
    ("eq22-regulator", None, lambda excess, delta: excess / delta),
    ("eq20-phase", "corrected_eq20_phase", lambda A, B, theta: np.sqrt(A * A + B * B) * np.sin(theta + np.arctan2(B, A))),
    ("eq21-minimizer", "corrected_minimizer", lambda A, B: np.arctan2(A, B)),
    ("eq32-35-luce", None, _luce_swapped),
    ("appD-boundary", None, lambda k0, k1, b0, b1, e1: (k1 / k0) * e1 + (b0 - b1) / k0),
    ("eq56-57-intercepts", None, lambda k0, k1, b0, b1, r: (-r * k1 / (b0 - b1), r * k0 / (b1 - b0), -k1 / k0)),
    ("eq58-sigma", lambda g: (np.sqrt(g[0] * g[0] + g[1] * g[1]),) * 2, None),
    ("eq59-63-derivatives", None, _eq59_63_wrong_sign),
    ("eq64-sigma-boundary", lambda k0, k1: np.sqrt(k0 * k0 + k1 * k1) / 4.0,
     lambda k0, k1: np.sqrt(k0 * k0 + k1 * k1) / 2.0),
    ("appD-coefficients", None, _positive_root),
    ("mc-positive-definite", lambda h: float(np.linalg.eigvalsh(np.asarray(h, dtype=float)).min()) >= -1e-9, None),
]


@pytest.mark.filterwarnings("ignore:invalid value encountered:RuntimeWarning")
@pytest.mark.parametrize("claim_id, right, wrong", PROOF_CASES, ids=[c[0] for c in PROOF_CASES])
def test_proofs_tell_a_right_encoding_from_a_wrong_one(claim_id, right, wrong):
    from drake_grasp.claims import composition_claims, force_closure_gradient_claims
    from drake_grasp.claims.registry import get_claim

    claim = get_claim(claim_id)
    if isinstance(right, str):
        right = getattr(force_closure_gradient_claims, right, None) or getattr(composition_claims, right)
    finding = claim.run(right)
    # The App D claims are proved for generic coefficients and sampled on the core's float surfaces.
    expected = NUMERICAL if claim_id in NUMERICAL_MODELS else PROOF
    assert finding.verdict == HOLDS and finding.evidence_class == expected, finding.evidence
    finding = claim.run(wrong)
    assert finding.verdict in (FAILS, HOLDS_WITH_CORRECTION) and finding.counterexample, finding.evidence
    assert finding.evidence_class in (PROOF, COUNTEREXAMPLE) + ((NUMERICAL,) if claim_id in NUMERICAL_MODELS else ())
