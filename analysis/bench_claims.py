"""Benchmark: the wall-clock time of the whole claims analysis (``drake-grasp convexity``).

Runs every registered claim and the closed-loop analysis in a fresh Python
process (imports of pydrake included), as ``drake-grasp convexity`` does, and
prints the total, the import time, the slowest checks and how many verdicts
rest on each class of evidence. Target: the whole analysis in at most 60 s on
this machine (2 cores). With ``--mutants`` it times the mutation test instead
(every mutant of ``drake_grasp.claims.mutants.MUTANTS`` against the committed
verdicts, as ``analysis/claims_mutants.py`` runs it), in a fresh process too.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

TARGET_SECONDS = 60.0

_CHILD = r"""
import json, sys, time
start = time.perf_counter()
from drake_grasp.claims.continuum_claims import closed_loop_rows
from drake_grasp.claims.registry import all_claims, get_claim
import pydrake.all  # noqa: F401 (the import cost the command pays)
imported = time.perf_counter()
ids = json.loads(sys.argv[1])
claims = all_claims() if ids is None else [get_claim(i) for i in ids]
timings = {}
if ids is None or "sec314-continuum" in ids:
    t0 = time.perf_counter(); closed_loop_rows(); timings["closed loop (30 grasps)"] = time.perf_counter() - t0
classes = {}
for claim in claims:
    t0 = time.perf_counter(); finding = claim.run(); timings[claim.id] = time.perf_counter() - t0
    classes[finding.evidence_class] = classes.get(finding.evidence_class, 0) + 1
print(json.dumps({"imports": imported - start, "total": time.perf_counter() - start, "timings": timings,
                  "evidence_classes": classes}))
"""


_MUTANTS_CHILD = r"""
import json, sys, time
start = time.perf_counter()
from drake_grasp.claims.mutants import mutation_run, references_from_json
import pydrake.all  # noqa: F401
imported = time.perf_counter()
references = references_from_json(json.load(open("analysis/claims.json")))
run = mutation_run(references=references)
print(json.dumps({"imports": imported - start, "total": time.perf_counter() - start, "caught": run["caught"],
                  "mutants": run["total"], "claims": len(run["per_claim"])}))
"""


def measure_mutants() -> dict:
    """Run the mutation test in a fresh interpreter; returns the seconds it took and its score."""
    start = time.perf_counter()
    output = subprocess.run([sys.executable, "-c", _MUTANTS_CHILD], check=True, capture_output=True, text=True,
                            cwd=ROOT).stdout
    result = json.loads(output.strip().splitlines()[-1])
    result["wall"] = time.perf_counter() - start
    return result


def measure(claim_ids=None) -> dict:
    """Run the analysis in a fresh interpreter; returns the seconds it took (and per check)."""
    start = time.perf_counter()
    output = subprocess.run([sys.executable, "-c", _CHILD, json.dumps(claim_ids)], check=True,
                            capture_output=True, text=True, cwd=ROOT).stdout
    result = json.loads(output.strip().splitlines()[-1])
    result["wall"] = time.perf_counter() - start
    return result


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--claims", default=None, metavar="ID,ID,...", help="time only these claims")
    parser.add_argument("--top", type=int, default=8, help="how many of the slowest checks to list")
    parser.add_argument("--mutants", action="store_true", help="time the mutation test of the claims instead")
    return parser


def main(argv=None):
    args = build_parser().parse_args(argv)
    if args.mutants:
        result = measure_mutants()
        print(f"mutation test of the claims: {result['wall']:.1f} s wall clock in a fresh process (imports "
              f"{result['imports']:.1f} s); {result['caught']}/{result['mutants']} mutants caught over "
              f"{result['claims']} claims")
        return result
    ids = None if args.claims is None else [c.strip() for c in args.claims.split(",") if c.strip()]
    result = measure(ids)
    what = "whole claims analysis" if ids is None else f"{len(ids)} of the claims ({', '.join(ids)})"
    print(f"{what}: {result['wall']:.1f} s wall clock in a fresh process "
          f"(imports {result['imports']:.1f} s, checks {result['total'] - result['imports']:.1f} s; "
          f"{len(result['timings'])} check{'' if len(result['timings']) == 1 else 's'})")
    for name, seconds in sorted(result["timings"].items(), key=lambda item: -item[1])[: args.top]:
        print(f"  {seconds:6.2f} s  {name}")
    print("evidence: " + ", ".join(f"{name} {count}" for name, count in sorted(result["evidence_classes"].items())))
    if ids is None:
        print(f"target: <= {TARGET_SECONDS:.0f} s, {'met' if result['wall'] <= TARGET_SECONDS else 'missed'}")
    else:
        claims = "claim" if len(ids) == 1 else "claims"
        print(f"target: <= {TARGET_SECONDS:.0f} s for the whole analysis (not judged on {len(ids)} {claims})")
    return result


if __name__ == "__main__":
    main()
