"""The reports of the grasp in the loop (``analysis/hand_grasp_report.py``): on the planar objects,
one row per (object, fingers) with the formation and each squeeze's hold
(``docs/results/data/hand.json``, ``hand.md``); on the solids, the runs reduced to their table's
columns (``docs/results/data/spatial_grasps.json``, one run a line) and the table of
``docs/spatial-grasps.md``."""

from __future__ import annotations

import json
import math
import statistics

from drake_grasp.experiments.tables import markdown_table
from drake_grasp.geometry.catalog import catalog_names, get_object, solid_names
from drake_grasp.hand.contact_geometry import SQUEEZE_DIRECTIONS
from drake_grasp.reports.cells import display

# ----------------------------------------------------------------------------
# The planar objects.

#: What a grasp's row keeps of the formation (the same whatever the squeeze) and of the hold.
HAND_FORMATION_KEYS = ("converged", "steps", "epsilon_measured", "m_sys_before", "m_sys_after",
                       "m_sys_without_reflex", "force_closure_quality", "friction", "fingertip_drift_mm")
HAND_HOLD_KEYS = ("held", "displacement_mm", "rotation_deg", "friction_use_perturbations", "cpu_real_time_factor")


def _finite_or_none(value):
    return None if isinstance(value, float) and not math.isfinite(value) else value


def summarize_hand(rows: list) -> dict:
    """One row per (object, fingers): the formation (of the first squeeze's run; ``same_formation``
    says whether every squeeze's run formed the grasp alike, as it should: the squeeze comes after)
    and, per squeeze direction, the hold."""
    order = {name: i for i, name in enumerate(catalog_names())}
    grouped = {}
    for row in rows:
        formation = {k: _finite_or_none(row[k]) for k in HAND_FORMATION_KEYS}
        formation["largest_grasp_line_angle_deg"] = max(row["grasp_line_angles_deg"])
        entry = grouped.setdefault((row["object"], row["fingers"]), {
            "object": row["object"], "fingers": row["fingers"], "formation": formation, "same_formation": True,
            "squeeze": {}})
        entry["same_formation"] &= formation == entry["formation"]
        entry["squeeze"][row["squeeze_direction"]] = {k: row[k] for k in HAND_HOLD_KEYS}
    return {"rows": [grouped[key] for key in sorted(grouped, key=lambda k: (order.get(k[0], len(order)), k[1]))]}


def held_counts(data: dict) -> dict:
    """``{squeeze: grasps held}`` of the planar summary."""
    return {s: sum(e["squeeze"][s]["held"] for e in data["rows"] if s in e["squeeze"]) for s in SQUEEZE_DIRECTIONS}


def _hand_hold(hold: dict) -> str:
    verdict = "yes" if hold["held"] else "**no**"
    return f"{verdict}, {hold['displacement_mm']:.1f}, {hold['rotation_deg']:.1f}"


def _short_number(value: float) -> str:
    return f"{value:.2g}" if value >= 1e-3 else f"{value:.2g}".replace("e-0", "e-")


def render_hand(data: dict) -> str:
    rows = []
    for entry in data["rows"]:
        formation, hold = entry["formation"], entry["squeeze"]
        without = formation["m_sys_without_reflex"]
        m_sys = (f"{formation['m_sys_before'] * 1e4:.2f} → {formation['m_sys_after'] * 1e4:.2f} "
                 f"({'—' if without is None else f'{without * 1e4:.2f}'})")
        rows.append([display(entry["object"]) + ("" if entry["same_formation"] else " ‡"), entry["fingers"],
                     f"{formation['steps']}{'' if formation['converged'] else ' (not converged)'}",
                     _short_number(formation["epsilon_measured"]), m_sys,
                     f"{formation['largest_grasp_line_angle_deg']:.1f}°",
                     f"{formation['force_closure_quality']:.2f}"]
                    + [_hand_hold(hold[s]) if s in hold else "–" for s in SQUEEZE_DIRECTIONS]
                    + [" / ".join(f"{hold[s]['cpu_real_time_factor']:.2f}" for s in SQUEEZE_DIRECTIONS if s in hold)])
    grasps = len(data["rows"])
    runs = [hold for entry in data["rows"] for hold in entry["squeeze"].values()]
    held = held_counts(data)
    factors = [run["cpu_real_time_factor"] for run in runs]
    converged = sum(e["formation"]["converged"] for e in data["rows"])
    summary = (f"{grasps} grasps, each run with both squeezes ({len(runs)} runs): the estimator converged in the "
               f"loop for {converged} of the {grasps} grasps; held with the normal squeeze {held['normal']} / "
               f"{grasps}, with the internal squeeze {held['internal']} / {grasps}; real-time factor on CPU "
               f"time {min(factors):.1f}–{max(factors):.1f}×, median {statistics.median(factors):.1f}× "
               "(`.venv/bin/python analysis/hand_grasp_report.py`, one run each).")
    if not all(e["same_formation"] for e in data["rows"]):
        summary += " ‡: the two runs formed different grasps; the columns up to FC quality are the first's."
    header = ["object", "n", "steps", "ε_S", "M_sys ×10⁴", "angle", "FC quality", "normal squeeze",
              "internal squeeze", "RTF normal / internal"]
    return summary + "\n\n" + markdown_table(header, rows)


# ----------------------------------------------------------------------------
# The solids.

#: The columns of a run on a solid that its table needs (:func:`summary_rows`, :func:`spatial_grasps_table`).
SUMMARY_KEYS = ("object", "fingers", "squeeze_direction", "converged", "steps", "epsilon_measured", "faces",
                "facet_residual", "force_closure_quality", "soft_finger_quality", "torsion_coefficients_mm",
                "held", "lost", "displacement_mm", "rotation_deg", "hold_displacement_mm", "hold_rotation_deg",
                "friction_use_hold", "torsion_use_hold", "friction_use_perturbations", "torsion_use_perturbations",
                "grasp_line_angles_deg", "normal_forces_N", "cpu_real_time_factor")


def summary_rows(rows) -> list:
    """The runs on solids reduced to :data:`SUMMARY_KEYS`, non-finite numbers as None (strict JSON)."""
    def strict(value):
        if isinstance(value, float) and not math.isfinite(value):
            return None
        if isinstance(value, list):
            return [strict(item) for item in value]
        return value

    return [{key: strict(row[key]) for key in SUMMARY_KEYS} for row in rows if "facet_residual" in row]


def summarize_spatial_grasps(rows: list) -> list:
    """The rows of ``hand_grasp_report.py --summary`` as they are (the runs reduced to the table's columns)."""
    return rows


def summary_text(rows) -> str:
    """Summary rows as a JSON list, one run a line."""
    return "[\n" + ",\n".join(json.dumps(row) for row in rows) + "\n]\n"


def spatial_grasps_table(rows) -> str:
    """The runs on solids as a Markdown table, one line per solid and number of fingers, both
    squeezes side by side: held, displacement (mm), rotation (deg), and the largest share of the
    Coulomb cones / of the pads' torsional friction used under the perturbations; for a grasp
    that did not hold, what lost it and the same numbers in the gravity hold before."""
    order = {name: k for k, name in enumerate(solid_names())}
    by_key = {(r["object"], r["fingers"], r["squeeze_direction"]): r for r in rows}
    keys = sorted({(r["object"], r["fingers"]) for r in rows},
                  key=lambda key: (order.get(key[0], len(order)), key[0], key[1]))

    def number(value, fmt):
        return "—" if value is None or not math.isfinite(value) else format(value, fmt)

    def squeezed(row):
        if row is None:
            return "—"
        if row["held"]:
            return (f"yes, {number(row['displacement_mm'], '.2g')} mm, {number(row['rotation_deg'], '.2g')}°; use "
                    f"{number(row['friction_use_perturbations'], '.2f')} / {number(row['torsion_use_perturbations'], '.2f')}")
        lost = row.get("lost") or "?"
        lost = "knocked away, the solver stopped" if lost.startswith("the simulation failed") else f"lost under {lost}"
        return (f"**no**, {lost}; in the gravity hold {number(row['hold_displacement_mm'], '.2g')} mm, "
                f"{number(row['hold_rotation_deg'], '.2g')}°, use {number(row['friction_use_hold'], '.2f')} / "
                f"{number(row['torsion_use_hold'], '.2f')}")

    lines = ["| solid | n | steps | ε_S | facets' min | FC q. point / soft | γ mm | normal squeeze | internal squeeze "
             "| RTF |", "|---|---|---|---|---|---|---|---|---|---|"]
    for name, n in keys:
        normal, internal = by_key.get((name, n, "normal")), by_key.get((name, n, "internal"))
        row = normal or internal
        gamma = row["torsion_coefficients_mm"]
        steps = f"{row['steps']}" + ("" if row["converged"] else " (not conv.)")
        rtf = min(r["cpu_real_time_factor"] for r in (normal, internal) if r is not None)
        lines.append(
            f"| {get_object(name).display_name} | {n} | {steps} | {number(row['epsilon_measured'], '.2g')} "
            f"| {number(row['facet_residual'], '.2g')} | {row['force_closure_quality']:.3f} / "
            f"{number(row['soft_finger_quality'], '.3f')} | {number(sum(gamma) / len(gamma) if gamma else None, '.1f')} "
            f"| {squeezed(normal)} | {squeezed(internal)} | {rtf:.2f} |")
    return "\n".join(lines) + "\n"
