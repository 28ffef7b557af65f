"""The mutation test of the claims: every claim's check against wrong versions of the code it is about.

Runs the mutants of :data:`drake_grasp.claims.mutants.MUTANTS` (at least one per claim: a sign, a
factor, a dropped term, the paper's misprint itself, patched into the math core or the printed
encoding for the duration of one check; the working tree is never touched) and prints, per claim,
how many its check catches, then the score overall. The unchanged verdicts are those of the
committed ``analysis/claims.json`` (``--recheck`` checks every claim unchanged first instead).
Exit status 1 when a mutant survives.

    .venv/bin/python analysis/claims_mutants.py
    .venv/bin/python analysis/claims_mutants.py --claims eq22-floor,eq22-regulator --json
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:  # the package installed, or this source tree
    sys.path.insert(0, str(ROOT))

from drake_grasp.claims.mutants import MUTANTS, mutation_run, references_from_json  # noqa: E402

CLAIMS_JSON = ROOT / "analysis" / "claims.json"


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--claims", default=None, metavar="ID,ID,...", help="run only the mutants of these claims")
    parser.add_argument("--recheck", action="store_true",
                        help="check every claim unchanged first (instead of reading analysis/claims.json)")
    parser.add_argument("--json", action="store_true", help="print the outcomes as JSON")
    return parser


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    ids = None if args.claims is None else [c.strip() for c in args.claims.split(",") if c.strip()]
    known = {m.claim for m in MUTANTS}
    unknown = sorted(set(ids or ()) - known)
    if unknown:
        print(f"claims_mutants: --claims: no mutants for {', '.join(unknown)}", file=sys.stderr)
        return 2
    references = None if args.recheck else references_from_json(json.loads(CLAIMS_JSON.read_text()))
    start = time.perf_counter()
    run = mutation_run(references=references, claim_ids=ids)
    seconds = time.perf_counter() - start
    if args.json:
        print(json.dumps({"outcomes": [o.to_dict() for o in run["outcomes"]], "caught": run["caught"],
                          "total": run["total"], "score": run["score"]}, indent=1))
    else:
        print("| claim | mutant | unchanged | with the mutant | caught |")
        print("|---|---|---|---|---|")
        for o in run["outcomes"]:
            after = o.error if o.outcome is None else " / ".join(o.outcome)
            print(f"| `{o.mutant.claim}` | {o.mutant.name} | {' / '.join(o.reference)} | {after} | "
                  f"{'yes' if o.caught else 'NO'} |")
        claims = run["per_claim"]
        full = sum(1 for caught, total in claims.values() if caught == total)
        print(f"\nmutation score: {run['caught']}/{run['total']} mutants caught ({100 * run['score']:.0f} %); "
              f"{full}/{len(claims)} claims catch all their mutants; {seconds:.1f} s")
    return 0 if run["caught"] == run["total"] else 1


if __name__ == "__main__":
    sys.exit(main())
