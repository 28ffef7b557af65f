"""Does the grasp hold? Every catalog object with 2, 3 and 4 fingers,
for each squeeze direction: prints one line per run and writes a
JSON list under --out (rewritten after every run, so a long report can be
resumed with --resume).

Columns: estimator convergence (by its own criterion, in the loop) and
steps; exact epsilon_S of the measured contacts; the reflex's M_sys at the
start, when the grasp is formed, and for the formed contacts with the arm
where it started; the friction numbers (largest angle between a contact
normal and the internal squeeze line, against atan(mu); the Ferrari-Canny
quality of the measured contacts with friction mu); the fingertips' normal
forces and the largest share of the Coulomb cone used during the
perturbations; held, displacement and rotation; the real-time factor (CPU).

With --solids the objects are the solids of the catalog (grasped in space,
contacts (theta, phi), perturbed along and about every axis), and the
columns are: steps; exact epsilon_S of the measured contacts and the least
any contacts on their facets reach (the facet set's residual); the
Ferrari-Canny quality with the pads' friction as point contacts and as soft
fingers (with the pads' measured torsion coefficients, whose mean is given
in mm); the largest share of the Coulomb cone and of the pads' torsional
friction used during the perturbations; held, displacement, rotation and the
real-time factor (CPU). --figures DIR writes each run's figure
(fig15_<object>_<n>_<squeeze>.png), --markdown FILE the table of the runs
(the one docs/spatial-grasps.md shows), --summary FILE the runs reduced to
its columns (docs/results/data/spatial_grasps.json); the summary and the table
are drake_grasp.reports.hand_grasps'.

    python analysis/hand_grasp_report.py [--out results/hand_grasp.json]
        [--objects square ...] [--solids] [--fingers 2 3 4] [--squeeze normal internal] [--time-step S]
        [--contact-model hydroelastic_with_fallback|point] [--figures DIR] [--markdown FILE] [--summary FILE]
        [--regrasp K] [--resume] [--jobs N] [--scheduler local|tcp://host:8786]

--regrasp K runs the regrasp supervisor in the loop (at most K relocations, each moved finger
lifting and placing or sliding its contact); each run's "regrasp" is its tally.

The runs are independent: with --jobs they run in local worker processes, with --scheduler
on a Dask cluster (drake_grasp.experiments.execution); a line is printed as each run
arrives, and the rows are kept in the order of the runs, whatever the order they finish in.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
from pathlib import Path

try:  # the package installed, or this source tree
    import drake_grasp  # noqa: F401
except ImportError:  # pragma: no cover
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))


def _line(row: dict) -> str:
    cone = row["friction_cone_angle_deg"]
    return (f"{row['object']:19s} {row['fingers']} {row['squeeze_direction']:8s} "
            f"{'T' if row['converged'] else 'F'} {row['steps']:4d} {row['epsilon_measured']:8.2e} "
            f"{row['m_sys_before'] * 1e4:6.3f} {row['m_sys_after'] * 1e4:6.3f} {row['m_sys_without_reflex'] * 1e4:6.3f} "
            f"{max(row['grasp_line_angles_deg']):5.1f}/{cone:4.1f} {row['force_closure_quality']:5.3f} "
            f"{min(row['normal_forces_N']):4.2f} {row['friction_use_perturbations']:5.2f} "
            f"{str(row['held']):5s} {row['displacement_mm']:8.3g} {row['rotation_deg']:7.3g} "
            f"{row['cpu_real_time_factor']:5.2f}")


HEADER = ("object              n squeeze  c step eps_meas  M0e4   M1e4  M1e4* line/cone  FCq   "
          "Nmin  use  held  disp[mm] rot[deg]  RTF")

SPATIAL_HEADER = ("object                    n squeeze  c step eps_meas facet_min  FCq  soft  gamma "
                  "cone  torsion held  disp[mm] rot[deg]  RTF")


def _spatial_line(row: dict) -> str:
    def number(value, fmt):
        return format(value, fmt) if value is not None and math.isfinite(value) else "-".rjust(len(format(0.0, fmt)))

    gamma = row["torsion_coefficients_mm"]
    return (f"{row['object']:25s} {row['fingers']} {row['squeeze_direction']:8s} "
            f"{'T' if row['converged'] else 'F'} {row['steps']:4d} {row['epsilon_measured']:8.2e} "
            f"{number(row['facet_residual'], '9.2e')} {row['force_closure_quality']:5.3f} "
            f"{number(row['soft_finger_quality'], '5.3f')} {number(sum(gamma) / len(gamma) if gamma else None, '5.2f')} "
            f"{number(row['friction_use_perturbations'], '5.2f')} {number(row['torsion_use_perturbations'], '7.2f')} "
            f"{str(row['held']):5s} {number(row['displacement_mm'], '8.3g')} {number(row['rotation_deg'], '7.3g')} "
            f"{row['cpu_real_time_factor']:5.2f}"
            + (f"  relocations {row['regrasp']['relocations']}" if "regrasp" in row else ""))


def grasp_row(name: str, fingers: int, squeeze: str, time_step, contact_model=None, figures=None,
              regrasp=None) -> dict:
    """One run of the hand (a task: pure, of module scope): its report, with the figure written
    into ``figures`` when given."""
    from drake_grasp.model.estimation_types import EstimatorParameters
    from drake_grasp.hand.grasp import run_grasp
    from drake_grasp.hand.grasp_parameters import GraspParameters, default_plant_config

    plant_config = default_plant_config()
    if time_step is not None:
        plant_config.time_step = time_step
    if contact_model is not None:
        plant_config.contact_model = contact_model
    grasp = GraspParameters(plant_config=plant_config, squeeze_direction=squeeze)
    estimator = None if regrasp is None else EstimatorParameters(regrasp=regrasp)
    result = run_grasp(name, fingers, grasp=grasp, estimator=estimator)
    row = result.to_dict()
    row["time_step"] = grasp.plant_config.time_step
    row["contact_model"] = grasp.plant_config.contact_model
    if figures is not None:
        from drake_grasp.hand.hand_figures import figure_grasp, save

        row["figure"] = str(save(figure_grasp(result), Path(figures) / f"fig15_{name}_{fingers}_{squeeze}.png"))
    return row


def build_parser() -> argparse.ArgumentParser:
    from drake_grasp.hand.contact_geometry import SQUEEZE_DIRECTIONS

    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", type=Path, default=Path("results/hand_grasp.json"))
    parser.add_argument("--objects", nargs="+", default=None)
    parser.add_argument("--fingers", nargs="+", type=int, default=[2, 3, 4])
    parser.add_argument("--squeeze", nargs="+", choices=SQUEEZE_DIRECTIONS, default=list(SQUEEZE_DIRECTIONS))
    parser.add_argument("--resume", action="store_true", help="keep the runs already in --out")
    parser.add_argument("--time-step", type=float, default=None, help="plant time step, s (default: GraspParameters)")
    parser.add_argument("--contact-model", default=None, choices=("hydroelastic_with_fallback", "point"),
                        help="the plant's contact model (default: GraspParameters', soft hydroelastic pads; "
                             "'point': point contacts, no torsional friction)")
    parser.add_argument("--solids", action="store_true", help="the solids of the catalog (default: the planar objects)")
    parser.add_argument("--figures", type=Path, default=None, help="directory for a figure of each run")
    parser.add_argument("--markdown", type=Path, default=None, help="write the table of the runs on solids here")
    parser.add_argument("--regrasp", type=int, default=None, metavar="K",
                        help="at most K relocations by the regrasp supervisor in the loop (default: none)")
    parser.add_argument("--summary", type=Path, default=None,
                        help="write the runs on solids reduced to the table's columns here (strict JSON)")
    parser.add_argument("--jobs", type=int, default=1, help="worker processes (default 1: this process)")
    parser.add_argument("--scheduler", default=None, metavar="ADDRESS",
                        help="a Dask scheduler's address, or 'local' for a Dask cluster of --jobs workers")
    return parser


def main(argv=None) -> None:
    from drake_grasp.geometry.catalog import catalog_names, get_object, solid_names
    from drake_grasp.experiments.execution import run_tasks
    from drake_grasp.reports.hand_grasps import spatial_grasps_table, summary_rows, summary_text

    parser = build_parser()
    args = parser.parse_args(argv)
    if args.jobs < 1:
        parser.error(f"--jobs must be at least 1, got {args.jobs}")
    if args.regrasp is not None and args.regrasp < 0:
        parser.error(f"--regrasp must be a non-negative integer, got {args.regrasp}")
    rows = json.loads(args.out.read_text()) if args.resume and args.out.is_file() else []
    done = {(r["object"], r["fingers"], r["squeeze_direction"]) for r in rows}
    names = args.objects or (solid_names() if args.solids else catalog_names())
    spatial = get_object(names[0]).coordinate_dim == 2
    line = _spatial_line if spatial else _line
    print(SPATIAL_HEADER if spatial else HEADER)
    for row in rows:
        print(line(row))
    runs = [(name, n, squeeze) for squeeze in args.squeeze for name in names for n in args.fingers]
    order = {run: index for index, run in enumerate(runs)}

    def keep(run, row):  # the rows in the order of the runs (rows of other runs first)
        rows.append(row)
        rows.sort(key=lambda r: order.get((r["object"], r["fingers"], r["squeeze_direction"]), -1))
        print(line(row), flush=True)
        args.out.parent.mkdir(parents=True, exist_ok=True)
        temporary = args.out.with_name(args.out.name + ".tmp")
        temporary.write_text(json.dumps(rows, indent=1))
        os.replace(temporary, args.out)

    figures = None if args.figures is None else str(args.figures)
    pending = {run: (*run, args.time_step, args.contact_model, figures, args.regrasp)
               for run in runs if run not in done}
    try:
        run_tasks(grasp_row, pending, on_result=keep, jobs=args.jobs, scheduler=args.scheduler)
    except (OSError, ValueError) as error:  # a cluster that cannot run the work: one line
        parser.exit(2, f"{parser.prog}: error: {error}\n")
    for squeeze in args.squeeze:
        mine = [r for r in rows if r["squeeze_direction"] == squeeze]
        held = sum(r["held"] for r in mine)
        converged = sum(r["converged"] for r in mine)
        print(f"squeeze {squeeze}: held {held}/{len(mine)}, estimator converged {converged}/{len(mine)}, "
              f"real-time factor (CPU) min {min(r['cpu_real_time_factor'] for r in mine):.2f} "
              f"median {sorted(r['cpu_real_time_factor'] for r in mine)[len(mine) // 2]:.2f}"
              if mine else f"squeeze {squeeze}: no runs")
    if args.markdown is not None:
        args.markdown.parent.mkdir(parents=True, exist_ok=True)
        args.markdown.write_text(spatial_grasps_table(summary_rows(rows)))
        print(f"wrote {args.markdown}")
    if args.summary is not None:
        args.summary.parent.mkdir(parents=True, exist_ok=True)
        args.summary.write_text(summary_text(summary_rows(rows)))
        print(f"wrote {args.summary}")
    print(f"wrote {args.out}; friction cone half-angle atan(mu) = "
          f"{math.degrees(math.atan(rows[0]['friction'])) if rows else float('nan'):.1f} deg")


if __name__ == "__main__":
    main()
