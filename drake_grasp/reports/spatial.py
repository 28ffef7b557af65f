"""The report of the experiment on the solids: the summary of its ``spatial_results.json``
(``docs/results/data/spatial.json``) with the counts of grasps the findings cite, and its page's
tables, whose per-variant tables are :mod:`drake_grasp.experiments.tables`'."""

from __future__ import annotations

from drake_grasp.experiments.tables import markdown_table, spatial_compact_table_markdown


def summarize_spatial(results: dict) -> dict:
    """The settings, the solids' names, every (solid, n, variant) row and the counts of grasps
    the findings cite, per variant (null space reached, with friction, in equilibrium)."""
    counts = {}
    for variant in results["config"]["variants"]:
        trials = [t for t in results["trials"] if t["variant"] == variant]
        sufficient = [t for t in trials if t["sufficient"]]
        balanced = [t for t in trials if t["equilibrium"] and not t["sufficient"]]
        counts[variant] = {
            "trials": len(trials),
            "frictionless_force_closure": sum(t["frictionless_force_closure"] for t in trials),
            "sufficient": len(sufficient),
            "sufficient_force_closure": sum(t["force_closure"] for t in sufficient),
            "sufficient_frictionless_force_closure": sum(t["frictionless_force_closure"] for t in sufficient),
            "sufficient_ranks": sorted({t["rank"] for t in sufficient}),
            "equilibrium_not_sufficient": len(balanced),
            "equilibrium_not_sufficient_sphere": sum(t["object"] == "sphere" for t in balanced),
        }
    return {
        "config": results["config"],
        "objects": [{"name": o["name"], "display_name": o["display_name"]} for o in results["objects"]],
        "summary": results["summary"],
        "counts": counts,
    }


def render_spatial(data: dict) -> str:
    config = data["config"]
    results = {"summary": data["summary"], "objects": data["objects"], "config": config}
    text = (f"{config['trials']} seeded random starts per solid and n, `K_WC = {config['gain']:g}`, stop at "
            f"`max |Δψ| < {config['tolerance']:g}` or {config['max_steps']} steps; measures on the exact 6-D "
            f"wrenches, Coulomb friction μ = {config['friction']:g}.\n")
    for variant in config["variants"]:
        text += f"\n{variant}:\n\n" + spatial_compact_table_markdown(results, variant)
    header = ["variant", "trials", "FC μ = 0", "ε_S ≤ 1e-4", "of which FC μ = "
              f"{config['friction']:g}", "of which FC μ = 0", "their grasp-matrix ranks",
              "in equilibrium with ε_S > 1e-4", "of which on the sphere"]
    rows = [[variant, c["trials"], c["frictionless_force_closure"], c["sufficient"], c["sufficient_force_closure"],
             c["sufficient_frictionless_force_closure"], ", ".join(str(r) for r in c["sufficient_ranks"]),
             c["equilibrium_not_sufficient"], c["equilibrium_not_sufficient_sphere"]]
            for variant, c in data["counts"].items()]
    return text + "\nGrasps counted over every solid and n:\n\n" + markdown_table(header, rows)
