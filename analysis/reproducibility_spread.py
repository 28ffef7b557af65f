"""How far the committed results move on other machines: recompute the rows the tests recompute
(``analysis/recomputed_rows.py``) under the numerical environments an x86-64 machine may give,
and write the relative spread of every quantity to ``docs/results/data/spread.json``, which the
tests' tolerances come from (docs/design.md, "Reproducibility").

The environments, each in a subprocess of its own (the variables are set there only; the tests
and CI never set them):

* this machine as it is (the baseline: the committed results are made in it);
* the OpenBLAS kernels another CPU runs (``OPENBLAS_CORETYPE`` = Haswell, SandyBridge, Nehalem,
  Prescott: with and without AVX2, FMA and AVX);
* numpy's ufuncs without their AVX2/FMA code paths (``NPY_DISABLE_CPU_FEATURES=X86_V3``) and
  Drake's without its AVX2 ones (``DRAKE_DISABLE_CPU_FEATURES=AVX2``) on the oldest of those
  kernels, as on a CPU of fifteen years ago;
* ``--overlay NAME=DIR``: other package versions installed into DIR
  (``pip install --no-deps --target DIR drake==1.50.0 numpy==2.3.0 scipy==1.16.0 trimesh==4.6.0``,
  the lowest versions of ``pyproject.toml``'s ranges; the highest are the lock's);
* ``--reference COMMIT``: the summaries committed at COMMIT, made on another machine (compared
  for the rows whose code has not changed since; not the claims, whose examples it chose anew).

A discrete quantity that differs anywhere is a finding, printed as such (the tests compare
discrete quantities exactly whatever this script measures). Usage::

    .venv/bin/python analysis/reproducibility_spread.py                     # every row, every kernel
    .venv/bin/python analysis/reproducibility_spread.py --overlay lowest=/tmp/lowest --reference 8b43aaa
    .venv/bin/python analysis/reproducibility_spread.py --rows reflex_inclined_plane --no-write
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "analysis"))
sys.path.insert(0, str(ROOT))

import recomputed_rows  # noqa: E402
from recomputed_rows import ROWS, SPREAD, kind, leaves, relative_difference, tolerance  # noqa: E402

#: ``(label, variables)`` of the environments of this machine.
KERNELS = ("Haswell", "SandyBridge", "Nehalem", "Prescott")
ENVIRONMENTS = ((("this machine", {}),)
                + tuple((f"OPENBLAS_CORETYPE={k}", {"OPENBLAS_CORETYPE": k}) for k in KERNELS)
                + (("OPENBLAS_CORETYPE=Prescott NPY_DISABLE_CPU_FEATURES=X86_V3 DRAKE_DISABLE_CPU_FEATURES=AVX2",
                    {"OPENBLAS_CORETYPE": "Prescott", "NPY_DISABLE_CPU_FEATURES": "X86_V3",
                     "DRAKE_DISABLE_CPU_FEATURES": "AVX2"}),))
#: The variables of :data:`ENVIRONMENTS`, never inherited by a child from this process.
VARIABLES = ("OPENBLAS_CORETYPE", "NPY_DISABLE_CPU_FEATURES", "DRAKE_DISABLE_CPU_FEATURES")


def child(rows: list) -> dict:
    """The recomputed rows of this process's environment (``--child``)."""
    from drake_grasp.base.environment import numerical_environment

    out = {"environment": numerical_environment(), "rows": {}, "seconds": {}}
    for row in rows:
        started = time.perf_counter()
        recomputed, _ = recomputed_rows.recompute(row)
        out["rows"][row] = leaves(recomputed)
        out["seconds"][row] = round(time.perf_counter() - started, 1)
    return out


def run_child(rows: list, variables: dict, pythonpath: str | None = None) -> dict:
    env = {key: value for key, value in os.environ.items() if key not in VARIABLES}
    env.update(variables, MPLBACKEND="Agg")
    if pythonpath:
        env["PYTHONPATH"] = pythonpath + os.pathsep + str(ROOT)
    done = subprocess.run([sys.executable, str(Path(__file__).resolve()), "--child", *rows], env=env, cwd=ROOT,
                          capture_output=True, text=True)
    if done.returncode != 0:
        raise RuntimeError(f"the rows failed under {variables or 'this machine'}{' with ' + pythonpath if pythonpath else ''}:"
                           f"\n{done.stderr[-2000:]}")
    return json.loads(done.stdout.strip().splitlines()[-1])


def reference_rows(commit: str, rows: list) -> dict:
    """``{row: leaves}`` of the values committed at ``commit`` (the claims excepted)."""
    out = {}
    for row in rows:
        source, select, _ = ROWS[row]
        if source == "claims":
            continue
        text = subprocess.run(["git", "show", f"{commit}:docs/results/data/{source}.json"], cwd=ROOT,
                              capture_output=True, text=True, check=True).stdout
        out[row] = leaves(select(json.loads(text)))
    return out


def spreads(baseline: dict, others: dict) -> tuple:
    """``({row: {path: relative spread}}, [(environment, row, path, baseline, other)] of discrete flips)``."""
    spread, flips = {}, []
    for label, rows in others.items():
        for row, values in rows.items():
            for path, reference in baseline.get(row, {}).items():
                if path not in values:
                    flips.append((label, row, path, reference, "missing"))
                    continue
                d = relative_difference(values[path], reference)
                if d == 0:
                    continue
                if kind(path, reference) == "discrete":  # never a spread: the tests compare it by its kind
                    if d > tolerance(path, reference, {}):
                        flips.append((label, row, path, reference, values[path]))
                    continue
                spread.setdefault(row, {})[path] = max(spread.get(row, {}).get(path, 0.0), d)
    return spread, flips


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--rows", nargs="+", choices=tuple(ROWS), default=list(ROWS), metavar="ROW",
                        help=f"rows to recompute (default all: {', '.join(ROWS)})")
    parser.add_argument("--overlay", action="append", default=[], metavar="NAME=DIR",
                        help="also run with DIR first on PYTHONPATH (other package versions installed there)")
    parser.add_argument("--reference", metavar="COMMIT", help="also compare the summaries committed at COMMIT")
    parser.add_argument("--no-write", action="store_true", help=f"print only; do not write {SPREAD.relative_to(ROOT)}")
    parser.add_argument("--child", nargs="+", metavar="ROW", help=argparse.SUPPRESS)
    return parser


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.child:
        print(json.dumps(child(args.child)))
        return 0
    overlays = []
    for item in args.overlay:
        name, _, folder = item.partition("=")
        if not name or not folder or not Path(folder).is_dir():
            parser.error(f"--overlay {item}: give NAME=DIR with an existing DIR")
        overlays.append((name, folder))
    started = time.perf_counter()
    results, environments = {}, {}
    runs = [(label, variables, None) for label, variables in ENVIRONMENTS] + [
        (f"{name} ({folder})", {}, folder) for name, folder in overlays]
    for label, variables, folder in runs:
        print(f"{label}: ", end="", flush=True)
        out = run_child(args.rows, variables, folder)
        results[label], environments[label] = out["rows"], {"variables": variables, **out["environment"]}
        print(", ".join(f"{row} {seconds:g} s" for row, seconds in out["seconds"].items()), flush=True)
    baseline_label = ENVIRONMENTS[0][0]
    baseline = results.pop(baseline_label)
    if args.reference:
        results[f"committed at {args.reference}"] = reference_rows(args.reference, args.rows)
        environments[f"committed at {args.reference}"] = {"variables": {}, "note": "made on another machine"}
    spread, flips = spreads(baseline, results)
    print(f"\nrelative spread against {baseline_label} over {len(results)} environments "
          f"({time.perf_counter() - started:.0f} s):")
    for row in args.rows:
        values = spread.get(row, {})
        largest = sorted(values.items(), key=lambda item: -item[1])[:5]
        print(f"  {row}: {len(values)} of {len(baseline[row])} quantities move; largest "
              + (", ".join(f"{path} {d:.1e}" for path, d in largest) if largest else "none"))
    for label, row, path, reference, other in flips:
        print(f"  FINDING: a discrete quantity differs under {label}: {row} {path}: {reference!r} here, {other!r} there")
    if not flips:
        print("  no discrete quantity differs in any environment")
    if not args.no_write:
        previous = json.loads(SPREAD.read_text()) if SPREAD.is_file() else {}
        if previous.get("made_in", {}).get("blas_kernel") not in (None, environments[baseline_label]["blas_kernel"]):
            previous = {}  # measured against another baseline: start anew
        labels = [label for label in environments if label != baseline_label]
        data = {"made_in": environments[baseline_label],
                "environments": {**previous.get("environments", {}), **environments},
                "rows": {**previous.get("rows", {}),
                         **{row: {"environments": [label for label in labels if row in results.get(label, {})],
                                  "spread": dict(sorted(spread.get(row, {}).items()))} for row in args.rows}},
                "discrete_differences": [*[d for d in previous.get("discrete_differences", []) if d[1] not in args.rows],
                                         *[list(map(str, flip)) for flip in flips]]}
        temporary = SPREAD.with_suffix(".json.tmp")
        temporary.write_text(json.dumps(data, indent=1, ensure_ascii=False) + "\n")
        os.replace(temporary, SPREAD)
        print(f"wrote {SPREAD.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
