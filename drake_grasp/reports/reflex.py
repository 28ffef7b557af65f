"""The reflex's report: the inclined-plane runs of ``drake-grasp reflex --json`` (both ascents,
with and without the waist), their summary (``docs/results/data/reflex.json``) and table."""

from __future__ import annotations

from drake_grasp.experiments.tables import markdown_table
from drake_grasp.reports.cells import power

#: The inclined-plane runs, in the table's order: (name, options of ``drake-grasp reflex``).
REFLEX_RUNS = (("newton", ()), ("newton_all_arm_joints", ("--all-arm-joints",)),
               ("gradient", ("--ascent", "gradient")),
               ("gradient_all_arm_joints", ("--ascent", "gradient", "--all-arm-joints")))
#: What a row keeps of a report.
REFLEX_KEYS = ("plane_angle_deg", "ascent", "steps", "settled", "m_sys_before", "m_sys_after",
               "palm_plane_angle_before_deg", "palm_plane_angle_after_deg", "registration_angle_before_deg",
               "registration_angle_after_deg", "fingertip_drift_mm")


def reflex_row(name: str, report: dict) -> dict:
    """What the reflex table shows of one ``drake-grasp reflex --json`` report."""
    return {"run": name, "all_arm_joints": name.endswith("all_arm_joints"), **{k: report[k] for k in REFLEX_KEYS}}


def summarize_reflex(runs: dict) -> dict:
    """The rows of the runs ``{name: report}`` of :data:`REFLEX_RUNS`."""
    return {"rows": [reflex_row(name, runs[name]) for name, _ in REFLEX_RUNS]}


def render_reflex(data: dict) -> str:
    rows = []
    for row in data["rows"]:
        ascent = "curvature-normalized" if row["ascent"] == "newton" else "scalar normalized gradient"
        rows.append([ascent, "waist too" if row["all_arm_joints"] else "shoulder, elbow, wrist",
                     f"{row['steps']}, {'settled' if row['settled'] else 'not settled'}",
                     f"{power(row['m_sys_before'])} → {power(row['m_sys_after'])}",
                     f"{row['palm_plane_angle_before_deg']:.1f}° → {row['palm_plane_angle_after_deg']:.1f}°",
                     f"{row['registration_angle_before_deg']:+.1f}° → {row['registration_angle_after_deg']:+.1f}°",
                     f"{row['fingertip_drift_mm']:.0e} mm"])
    angle = data["rows"][0]["plane_angle_deg"]
    return (f"The plane inclined at {angle:g}°; `.venv/bin/drake-grasp reflex --json` with the options of each row.\n\n"
            + markdown_table(["ascent", "arm joints", "steps", "M_sys", "palm–plane angle",
                              "registration (model plane)", "fingertip drift"], rows))
