"""Does the grasp hold? Every catalog object with 2, 3 and 4 fingers
(item 7): prints one line per run and writes a JSON list under --out.

    python analysis/hand_grasp_report.py [--out results/hand_grasp.json]
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

try:  # the package installed, or this source tree
    import drake_grasp  # noqa: F401
except ImportError:  # pragma: no cover
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))


def main() -> None:
    from drake_grasp.hand.grasp import run_grasp
    from drake_grasp.objects import catalog_names

    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", type=Path, default=Path("results/hand_grasp.json"))
    parser.add_argument("--objects", nargs="+", default=None)
    parser.add_argument("--fingers", nargs="+", type=int, default=[2, 3, 4])
    args = parser.parse_args()
    rows = []
    print(f"{'object':20s} n conv steps  eps_S    held  disp[mm] rot[deg] track[mm] RTF")
    for name in args.objects or catalog_names():
        for n in args.fingers:
            result = run_grasp(name, n)
            row = result.to_dict()
            rows.append(row)
            print(f"{name:20s} {n} {str(row['converged'])[0]:4s} {row['steps']:5d} {row['epsilon']:8.2e} "
                  f"{str(row['held']):5s} {row['displacement_mm']:8.3g} {row['rotation_deg']:8.3g} "
                  f"{row['fingertip_drift_mm']:8.3g} {row['real_time_factor']:5.2f}", flush=True)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(rows, indent=2))
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
