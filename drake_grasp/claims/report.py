"""Running the claims analysis and writing its report (Markdown) and results (JSON).

:func:`run_analysis` checks every registered claim and the closed loop;
with a ``checkpoint`` folder it saves each finished claim atomically and,
run again with unchanged sources, resumes from there. The report and the
JSON are deterministic (fixed seeds, rounded numbers, no dates or timings),
so the committed ``analysis/claims_report.md`` can be regenerated and
compared. Every claim carries its evidence class; the certificates the
verdicts rest on are written in full beside the report, in rationals
(``claims_certificates.json``, checked again exactly by
:func:`~drake_grasp.claims.certificates.verify`), and ``claims.json`` names
them with how they check.
"""

from __future__ import annotations

import hashlib
import json
import sys
from dataclasses import dataclass
from pathlib import Path

from drake_grasp.claims.certificates import summary as certificate_summary
from drake_grasp.claims.continuum_claims import SYMBOLIC_AGREEMENT_BOUND
from drake_grasp.claims.findings import EVIDENCE_CLASSES, FAILS, HOLDS, NUMERICAL, VERDICTS

REPORT_NAME = "claims_report.md"
JSON_NAME = "claims.json"
CERTIFICATES_NAME = "claims_certificates.json"
CHECKPOINT_NAME = ".claims_checkpoint.json"
CLOSED_LOOP_CLAIM = "sec314-continuum"


def source_fingerprint() -> str:
    """A hash of every Python source of the package (a checkpoint is reused only if it matches)."""
    root = Path(__file__).resolve().parents[1]
    digest = hashlib.sha256()
    for path in sorted(root.rglob("*.py")):
        digest.update(str(path.relative_to(root)).encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()[:24]


@dataclass
class ClaimsAnalysis:
    """The outcome of :func:`run_analysis`.

    Attributes:
        entries: one JSON-ready dict per claim: ``id``, ``section``,
            ``equations``, ``statement``, ``method``, ``verdict``, ``evidence``
            and, as the verdict needs, ``correction``, ``used_in``, ``region``,
            ``counterexample``, ``reason``, ``details``.
        closed_loop: one row per (object, contacts) of the closed-loop analysis.
    """

    entries: list
    closed_loop: list

    def counts(self) -> dict:
        return {v: sum(1 for e in self.entries if e["verdict"] == v) for v in VERDICTS}

    def class_counts(self) -> dict:
        """``{evidence class: number of claims}``."""
        return {c: sum(1 for e in self.entries if e.get("evidence_class") == c) for c in EVIDENCE_CLASSES}

    def verdicts_by_class(self) -> dict:
        """``{verdict: {evidence class: number of claims}}``."""
        return {v: {c: sum(1 for e in self.entries if e["verdict"] == v and e.get("evidence_class") == c)
                    for c in EVIDENCE_CLASSES} for v in VERDICTS}

    def certificates(self) -> dict:
        """``{claim id: [certificate data]}`` of the certificates the verdicts rest on."""
        return {e["id"]: e["certificates"] for e in self.entries if e.get("certificates")}

    def to_json(self) -> list:
        """The JSON list (the closed-loop rows are the details of the closed-loop claim; each
        certificate is named with how it checks, its numbers are in :data:`CERTIFICATES_NAME`)."""
        out = []
        for entry in self.entries:
            entry = dict(entry)
            if entry["id"] == CLOSED_LOOP_CLAIM and self.closed_loop:
                entry["details"] = {**entry.get("details", {}), "closed_loop": self.closed_loop}
            if entry.get("certificates"):
                entry["certificates"] = [{**certificate_summary(c), "file": CERTIFICATES_NAME}
                                         for c in entry["certificates"]]
            out.append(entry)
        return out


def _load_checkpoint(path: Path, fingerprint: str) -> dict:
    try:
        data = json.loads(path.read_text())
    except (OSError, ValueError):
        return {}
    if data.get("fingerprint") != fingerprint:
        return {}
    return data


def _save_checkpoint(path: Path, data: dict) -> None:
    from drake_grasp.base.io import atomic_write_json

    atomic_write_json(path, data)


def run_analysis(claim_ids=None, progress: bool = False, checkpoint=None, fresh: bool = False) -> ClaimsAnalysis:
    """Check the claims (all, or those in ``claim_ids``) and analyze the closed loop.

    Args:
        claim_ids: ids to check (default: every registered claim).
        progress: show a tqdm progress bar on stderr.
        checkpoint: folder for the resumable checkpoint (none when None).
        fresh: ignore an existing checkpoint.
    """
    from tqdm import tqdm

    from drake_grasp.claims.continuum_claims import closed_loop_rows
    from drake_grasp.claims.registry import all_claims, get_claim

    claims = all_claims() if claim_ids is None else [get_claim(i) for i in claim_ids]
    fingerprint = source_fingerprint()
    path = None if checkpoint is None else Path(checkpoint) / CHECKPOINT_NAME
    state = {} if (path is None or fresh) else _load_checkpoint(path, fingerprint)
    done = dict(state.get("claims", {}))
    closed_loop = state.get("closed_loop")
    want_closed_loop = any(c.id == CLOSED_LOOP_CLAIM for c in claims)
    bar = tqdm(total=len(claims) + (1 if want_closed_loop else 0), disable=not progress, file=sys.stderr,
               desc="claims", unit="check")
    try:
        if want_closed_loop:
            if closed_loop is None:
                bar.set_postfix_str("closed loop")
                closed_loop = closed_loop_rows()
                if path is not None:
                    _save_checkpoint(path, {"fingerprint": fingerprint, "claims": done, "closed_loop": closed_loop})
            bar.update(1)
        entries = []
        for claim in claims:
            bar.set_postfix_str(claim.id)
            if claim.id not in done:
                finding = claim.run()
                done[claim.id] = {**claim.header(), **finding.to_dict()}
                if path is not None:
                    _save_checkpoint(path, {"fingerprint": fingerprint, "claims": done, "closed_loop": closed_loop})
            entries.append(done[claim.id])
            bar.update(1)
    finally:
        bar.close()
    return ClaimsAnalysis(entries, closed_loop or [])


# ----------------------------------------------------------------------------
# Writers.


def _cell(text) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def _equations(entry) -> str:
    return ", ".join(entry["equations"])


def _by_class(counts: dict) -> str:
    return ", ".join(f"{c} {counts[c]}" for c in EVIDENCE_CLASSES if counts[c])


def summary_table(analysis: ClaimsAnalysis) -> str:
    """A plain-text table: claim, equations, verdict, evidence class, evidence (one line each),
    then the verdicts, the evidence classes and the verdicts by class."""
    rows = [("claim", "equations", "verdict", "class", "evidence")]
    rows += [(e["id"], _equations(e), e["verdict"], e.get("evidence_class") or "-", e["evidence"])
             for e in analysis.entries]
    widths = [max(len(r[i]) for r in rows) for i in range(4)]
    lines = []
    for index, row in enumerate(rows):
        lines.append("  ".join(row[i].ljust(widths[i]) for i in range(4)) + "  " + row[4])
        if index == 0:
            lines.append("  ".join("-" * w for w in widths) + "  " + "-" * 8)
    counts = analysis.counts()
    lines.append("")
    lines.append("verdicts: " + ", ".join(f"{v} {counts[v]}" for v in VERDICTS))
    lines.append("evidence: " + ", ".join(f"{c} {n}" for c, n in analysis.class_counts().items()))
    by_class = analysis.verdicts_by_class()
    lines.append("verdicts by evidence: " + "; ".join(f"{v}: {_by_class(by_class[v])}" for v in VERDICTS
                                                      if counts[v]))
    return "\n".join(lines)


def _json_inline(value) -> str:
    return "`" + json.dumps(value, sort_keys=True).replace("`", "'") + "`"


def markdown_report(analysis: ClaimsAnalysis) -> str:
    """The Markdown report (deterministic)."""
    counts = analysis.counts()
    out = ["# Claims of the paper, checked", "",
           "Generated by `drake-grasp convexity --out analysis` (do not edit by hand; a test regenerates it). Each "
           "claim of *On-Line Grasp Estimator* about its error surfaces is encoded as printed and checked against the "
           "package's math core: exact proofs of identities of `pydrake.symbolic` expressions (polynomials in "
           "sin/cos pairs with rational coefficients reduced modulo s^2 + c^2 = 1; rational identities with their "
           "denominators cleared, square roots, the phases of atan2 and the exponentials of Luce's rule as "
           "symbols), `AutoDiffXd` derivatives, exact certificates of non-negativity on intervals, and dense "
           "sampling where marked (weaker evidence).", "",
           "Verdicts: `holds`; `holds_with_correction` (the corrected statement and where the code uses it); "
           "`holds_on_region` (the certified region); `fails` (a counterexample); `unverified` (why).", "",
           "Evidence classes, the strongest class the whole verdict rests on (samples that only corroborate a proof "
           "do not lower it): `proof` (identities proved or refuted in exact rational arithmetic, with no "
           "tolerance; for `holds_with_correction` the correction is proved and the printed form refuted by a proof "
           "or a witness); `certificate` (certificates of non-negativity, rational Gram matrices and monomial bases "
           f"in `{CERTIFICATES_NAME}`, checked again exactly: `drake_grasp.claims.certificates.verify`); `counterexample` (a single exact witness, which proves a "
           "failure or a statement that something fails); `numerical` (scans, samples, `AutoDiffXd` at points: "
           "the report says why no proof).", "",
           "## Summary", "",
           "| verdict | claims | " + " | ".join(EVIDENCE_CLASSES) + " |", "|---|---|" + "---|" * len(EVIDENCE_CLASSES)]
    by_class = analysis.verdicts_by_class()
    out += [f"| `{v}` | {counts[v]} | " + " | ".join(str(by_class[v][c]) for c in EVIDENCE_CLASSES) + " |"
            for v in VERDICTS]
    classes = analysis.class_counts()
    out += [f"| all | {len(analysis.entries)} | " + " | ".join(str(classes[c]) for c in EVIDENCE_CLASSES) + " |"]
    out += ["", "## Claims", "", "| claim | section | equations | verdict | evidence class | evidence |",
            "|---|---|---|---|---|---|"]
    for e in analysis.entries:
        out.append(f"| `{e['id']}` | {_cell(e['section'])} | {_cell(_equations(e))} | `{e['verdict']}` | "
                   f"`{e.get('evidence_class') or '-'}` | {_cell(e['evidence'])} |")
    out += ["", "## Verdicts other than `holds`", ""]
    for e in analysis.entries:
        if e["verdict"] == HOLDS:
            continue
        line = f"- **`{e['id']}`** (Eq {_equations(e)}): `{e['verdict']}`."
        if e["verdict"] == FAILS:
            line += f" Evidence: {e['evidence']}."
        if "correction" in e:
            line += f" Corrected: {e['correction']}."
        if "region" in e:
            line += f" Region: {e['region']}."
        if e.get("used_in"):
            line += " Used in: " + ", ".join(f"`{u}`" for u in e["used_in"]) + "."
        if "reason" in e:
            line += f" Why: {e['reason']}."
        out.append(line)
    out += ["", "## Closed loop", "",
            "Jacobian of one control step of the estimator Diagram (`ToAutoDiffXd()`, the integrator's state seeded "
            "with the identity at the converged grasp of a seeded random start; `ToSymbolic()` agrees where "
            "applicable) for every catalog object and n = 2, 3, 4 contacts, published composition. `creep` is "
            "|F(psi) - psi| at the converged grasp; `slow` counts eigenvalues within 1e-3 of 1; `continuum` is the "
            "dimension of the moment-closure equilibrium set (sum r_i constant; the circle: common rotations) and "
            "`aligned` the part of the leading eigenvector in its tangent space.", "",
            "| object | n | eps | A_FC | creep | spectral radius | slow | continuum | aligned | class | symbolic |",
            "|---|---|---|---|---|---|---|---|---|---|---|"]
    for row in analysis.closed_loop:
        difference = row["symbolic_difference"]
        symbolic = "n/a" if difference is None else (
            f"≤ {SYMBOLIC_AGREEMENT_BOUND:.0e}" if difference <= SYMBOLIC_AGREEMENT_BOUND
            else f"{difference:.0e}")
        out.append(f"| {row['object']} | {row['contacts']} | {row['epsilon']:.6f} | {row['activation_fc']:.4f} | "
                   f"{row['creep']:.1e} | {row['spectral_radius']:.9f} | {row['slow_modes']} | "
                   f"{row['continuum_dimension']} | {row['continuum_alignment']:.4f} | {row['classification']} | "
                   f"{symbolic} |")
    if analysis.closed_loop:
        classes = {}
        for row in analysis.closed_loop:
            classes[row["classification"]] = classes.get(row["classification"], 0) + 1
        out += ["", "Classes: " + ", ".join(f"{k} {v}" for k, v in sorted(classes.items())) + "."]
    out += ["", "## Numerical evidence, and why", "",
            "The claims whose verdict rests on numbers: statements about specific numerical models (the exact "
            "metric of catalog objects, the hand's fields, one solid), or checks no identity decides.", ""]
    numerical = [e for e in analysis.entries if e.get("evidence_class") == NUMERICAL]
    out += [f"- **`{e['id']}`** (`{e['verdict']}`): {e.get('why_numerical', '')}." for e in numerical] or ["- none"]
    out += ["", "## Certificates", "",
            f"Each certificate is in `{CERTIFICATES_NAME}` (claim id -> list), every number a rational written as a "
            "string: the polynomial, the constraints with their Gram matrices and monomial bases, the circle "
            "constraints with their multipliers and the free Gram matrix, exponents listed in the order of "
            "`variables`. `drake_grasp.claims.certificates.verify(certificate)` checks the identity and the "
            "Gram matrices in exact rational arithmetic (an exact LDL^T), with no solver and no tolerance.", "",
            "| claim | certificate | method | identity | Gram matrices |", "|---|---|---|---|---|"]
    for claim_id, certificates in analysis.certificates().items():
        for c in map(certificate_summary, certificates):
            out.append(f"| `{claim_id}` | {_cell(c['name'])} | {c['method']} | {c['identity']} | {c['gram']} |")
    out += ["", "## Details", ""]
    for e in analysis.entries:
        out += [f"### `{e['id']}` — {e['section']}, Eq {_equations(e)}", "",
                f"- Statement as printed: {e['statement']}",
                f"- Method: {e['method']}",
                f"- Verdict: `{e['verdict']}`",
                f"- Evidence class: `{e.get('evidence_class') or '-'}`",
                f"- Evidence: {e['evidence']}"]
        for key, label in (("why_numerical", "Why numerical"), ("correction", "Correction"), ("region", "Region"),
                           ("reason", "Why unverified")):
            if key in e:
                out.append(f"- {label}: {e[key]}")
        if e.get("used_in"):
            out.append("- Used in: " + ", ".join(f"`{u}`" for u in e["used_in"]))
        if e.get("certificates"):
            out.append(f"- Certificates (in `{CERTIFICATES_NAME}`): " + "; ".join(
                f"{c['name']} ({c['method']}; identity {c['identity']}, Gram matrices {c['gram']})"
                for c in map(certificate_summary, e["certificates"])))
        if "counterexample" in e:
            out.append(f"- Counterexample: {_json_inline(e['counterexample'])}")
        if e.get("details"):
            out.append(f"- Details: {_json_inline(e['details'])}")
        out.append("")
    return "\n".join(out).rstrip() + "\n"


def certificates_json(analysis: ClaimsAnalysis) -> str:
    """The certificates file: ``{claim id: [certificate, ...]}``, one certificate per line."""
    lines = []
    for claim_id, certificates in analysis.certificates().items():
        body = ",\n    ".join(json.dumps(c) for c in certificates)
        lines.append(f"  {json.dumps(claim_id)}: [\n    {body}\n  ]")
    return "{\n" + ",\n".join(lines) + "\n}\n"


def write_results(analysis: ClaimsAnalysis, directory) -> dict:
    """Write the report and the JSON into ``directory`` atomically; returns their paths."""
    from drake_grasp.base.io import atomic_write_json, atomic_write_text, ensure_directory

    directory = ensure_directory(directory)
    report = atomic_write_text(directory / REPORT_NAME, markdown_report(analysis))
    results = atomic_write_json(directory / JSON_NAME, analysis.to_json())
    certificates = atomic_write_text(directory / CERTIFICATES_NAME, certificates_json(analysis))
    return {"report": report, "json": results, "certificates": certificates}
