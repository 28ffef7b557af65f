"""The sources of the generated results, each with its summary and its tables: the one list
``analysis/docs_results.py`` runs, writes and renders from.

Sources and the tables each feeds:

* ``experiment`` -- the planar experiment (both compositions, measures, baselines):
  ``table1.md``, ``measures.md`` (:mod:`~drake_grasp.reports.experiment_tables`);
* ``sensitivity`` -- Table 1 over a grid of gains and tolerances: ``sensitivity.md``;
* ``sweep`` -- the Luce parameter sweep, both compositions: ``sweep.md``;
* ``spatial`` -- the experiment on the solids (both compositions): ``spatial.md``;
* ``reflex`` -- the inclined plane, both ascents, with and without the waist: ``reflex.md``;
* ``hand`` -- the grasp in the loop on every object, 2-4 fingers, both squeezes: ``hand.md``;
* ``spatial_grasps`` -- the same on every solid: ``spatial_grasps.md``
  (:mod:`~drake_grasp.reports.hand_grasps` holds both);
* ``claims`` -- the claims analysis: ``claims.md`` (:mod:`~drake_grasp.reports.claims_verdicts`);
* ``regrasp`` -- the published, normalized and regrasp variants, planar and on the solids:
  ``regrasp_planar.md``, ``regrasp_solids.md``, ``regrasp_multistart.md``;

and ``headline.md`` (the README's results) from all of them (:mod:`~drake_grasp.reports.headline`).
"""

from __future__ import annotations

import json

from drake_grasp.reports.claims_verdicts import render_claims, summarize_claims
from drake_grasp.reports.experiment_tables import render_measures, render_table1, summarize_experiment
from drake_grasp.reports.hand_grasps import (render_hand, spatial_grasps_table, summarize_hand,
                                             summarize_spatial_grasps, summary_text)
from drake_grasp.reports.headline import render_headline
from drake_grasp.reports.reflex import render_reflex, summarize_reflex
from drake_grasp.reports.regrasp import (render_regrasp_multistart, render_regrasp_planar, render_regrasp_solids,
                                         summarize_regrasp)
from drake_grasp.reports.sensitivity import render_sensitivity, summarize_sensitivity
from drake_grasp.reports.spatial import render_spatial, summarize_spatial
from drake_grasp.reports.sweep import render_sweep, summarize_sweep

#: ``{source: (summarize, {table: render})}``: a source's summary of its runs and its tables.
SOURCES = {
    "experiment": (summarize_experiment, {"table1": render_table1, "measures": render_measures}),
    "sensitivity": (summarize_sensitivity, {"sensitivity": render_sensitivity}),
    "sweep": (summarize_sweep, {"sweep": render_sweep}),
    "spatial": (summarize_spatial, {"spatial": render_spatial}),
    "reflex": (summarize_reflex, {"reflex": render_reflex}),
    "hand": (summarize_hand, {"hand": render_hand}),
    "spatial_grasps": (summarize_spatial_grasps, {"spatial_grasps": spatial_grasps_table}),
    "claims": (summarize_claims, {"claims": render_claims}),
    "regrasp": (summarize_regrasp, {"regrasp_planar": render_regrasp_planar,
                                    "regrasp_solids": render_regrasp_solids,
                                    "regrasp_multistart": render_regrasp_multistart}),
}


def source_text(source: str, summary) -> str:
    """The text of ``docs/results/data/<source>.json`` (the grasps on the solids one run a line)."""
    if source == "spatial_grasps":
        return summary_text(summary)
    return json.dumps(summary, indent=1, ensure_ascii=False) + "\n"


def rendered_tables(everything: dict) -> dict:
    """``{table: (source, text)}`` of every table of the summaries ``{source: summary or None}``
    (a source without one gives none), and the headline's, of source ``all``."""
    tables = {}
    for source, (_, renders) in SOURCES.items():
        if everything.get(source) is not None:
            for table, render in renders.items():
                tables[table] = (source, render(everything[source]))
    tables["headline"] = ("all", render_headline(everything))
    return tables
