"""The claims' report: the counts of the verdicts of ``analysis/claims.json`` and the summary table
of ``analysis/claims_report.md`` (both written by ``drake-grasp convexity --out analysis``)."""

from __future__ import annotations

from drake_grasp.claims.findings import VERDICTS


def summarize_claims(files: tuple) -> dict:
    """The counts of the verdicts (``analysis/claims.json``) and the summary table of the claims
    report (``analysis/claims_report.md``, the verdicts by evidence class), as written."""
    entries, report = files
    summary = report.split("## Summary\n", 1)[1].split("\n## ", 1)[0].strip() + "\n"
    return {"verdicts": {verdict: sum(e["verdict"] == verdict for e in entries) for verdict in VERDICTS},
            "claims": len(entries), "summary": summary}


def render_claims(data: dict) -> str:
    return (f"{data['claims']} claims: the verdicts by evidence class, the summary of "
            "`analysis/claims_report.md` (written with `analysis/claims.json` by "
            "`.venv/bin/drake-grasp convexity --out analysis`).\n\n" + data["summary"])
