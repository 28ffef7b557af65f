"""``drake-grasp convexity``: check the paper's derivative and convexity claims, claim by claim."""

from __future__ import annotations

import sys

from drake_grasp.commands.common import add_list_argument, non_empty, print_json, writable_folder


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "convexity",
        help="check every derivative and convexity claim of the paper (symbolic, AutoDiffXd, SOS)",
        description="Check the paper's claims about its error surfaces (gradients, Hessians, convexity, the "
                    "switching surface, the closed loop) against the math core, and report a verdict per claim with "
                    "the class of its evidence (proof, certificate, counterexample, numerical).",
    )
    add_list_argument(parser, "--claims", default=None, metavar="ID,ID,...",
                      help="check only these claims (default: all; see the report for the ids)")
    parser.add_argument("--json", action="store_true",
                        help="print the results as one JSON list (each claim with its verdict and evidence class)")
    parser.add_argument("--out", type=non_empty, default=None, metavar="DIR",
                        help="write claims_report.md, claims.json and claims_certificates.json into DIR (resumes an "
                             "interrupted run there)")
    parser.add_argument("--fresh", action="store_true", help="ignore a checkpoint left in DIR by an interrupted run")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    parser.set_defaults(handler=run)


def _claim_ids(claims):
    """The claim ids of ``--claims`` (a list option's items), once each, or None (all claims)."""
    if claims is None:
        return None
    ids = list(dict.fromkeys(str(item).strip() for item in claims))
    if not ids:
        raise ValueError("--claims is empty")
    return ids


def run(args) -> int:
    ids = _claim_ids(args.claims)
    from drake_grasp.claims.registry import get_claim
    from drake_grasp.claims.report import CHECKPOINT_NAME, run_analysis, summary_table, write_results

    if ids is not None:
        for claim_id in ids:
            get_claim(claim_id)  # ValueError naming the unknown id
    out_dir = None
    if args.out is not None:
        from drake_grasp.base.io import ensure_directory

        out_dir = ensure_directory(writable_folder(args.out, "--out"))  # the checkpoint is kept there
    progress = not args.quiet and sys.stderr.isatty()
    analysis = run_analysis(ids, progress=progress, checkpoint=out_dir, fresh=args.fresh)
    paths = {}
    if out_dir is not None:
        paths = write_results(analysis, out_dir)
        checkpoint = out_dir / CHECKPOINT_NAME
        if checkpoint.exists():
            checkpoint.unlink()
    if args.json:
        print_json(analysis.to_json())
    else:
        print(summary_table(analysis))
        for name, path in paths.items():
            print(f"{name}: {path}")
    return 0
