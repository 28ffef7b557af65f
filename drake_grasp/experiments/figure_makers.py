"""The figures of the experiments by name: the makers (picklable callables, so that worker
processes can draw them) of the figures that need no results (Fig 2-4, 6, 7, 18-20), of those
drawn from an experiment's results (Fig 9, Fig 10; the solids' grasp types) and of the Luce
sweep, and the names of the figures drawn from results.
"""

from __future__ import annotations

from functools import partial

from drake_grasp.experiments.batch_figures import (figure_grasp_types, figure_step_histograms, figure_sweep,
                                                   spatial_grasp_types_figure)
from drake_grasp.experiments.error_surface_figures import (figure_circle_three_contacts, figure_decision_surface,
                                                           figure_wrench_model)
from drake_grasp.experiments.luce_parameter_figures import figure_luce_parameter
from drake_grasp.experiments.square_run_figure import figure_square_dynamics


#: The names of the figures drawn from results (``{variant}`` and ``{n}`` filled in by each run).
GRASP_TYPES_FIGURE = "fig09_grasp_types_{variant}"
STEP_HISTOGRAMS_FIGURE = "fig10_step_histograms"
SPATIAL_GRASP_TYPES_FIGURE = "spatial_grasp_types_{variant}_n{n}"
SWEEP_FIGURE = "luce_sweep"


def figure_files(*names) -> tuple:
    """Glob patterns of the PNG files of the figures ``names`` (a template's fields match any
    text): the figures a run of some kind may write (e.g. to remove an earlier run's)."""
    import re

    return tuple(re.sub(r"\{\w+\}", "*", name) + ".png" for name in names)


def model_figures():
    """``{name: callable}`` of the figures that need no experiment results (picklable, so
    that worker processes can draw them)."""
    return {
        "fig02_square_force_model": partial(figure_wrench_model, "square", smoothed=False),
        "fig03_square_first_harmonic": partial(figure_wrench_model, "square", smoothed=True),
        "fig04_circle_three_contacts": partial(figure_circle_three_contacts),
        "fig06_decision_surface": partial(figure_decision_surface),
        "fig07_square_dynamics": partial(figure_square_dynamics),
        "fig18_luce_theta": partial(figure_luce_parameter, "theta"),
        "fig19_luce_r": partial(figure_luce_parameter, "r"),
        "fig20_luce_sigma": partial(figure_luce_parameter, "sigma"),
    }


def result_figures(results):
    """``{name: callable}`` of the figures drawn from experiment results (Fig 9, Fig 10; picklable)."""
    out = {}
    for variant in results["config"]["variants"]:
        out[GRASP_TYPES_FIGURE.format(variant=variant)] = partial(figure_grasp_types, results, variant)
    if {"regular_pentagon", "irregular_pentagon"} & set(results["config"]["objects"]):
        out[STEP_HISTOGRAMS_FIGURE] = partial(figure_step_histograms, results)
    return out


def spatial_result_figures(results):
    """``{name: callable}`` of the figures of an experiment on solids: the most frequent grasp
    type of every solid, per variant and n (``spatial_grasp_types_<variant>_n<n>``; picklable)."""
    return {SPATIAL_GRASP_TYPES_FIGURE.format(variant=variant, n=n): partial(spatial_grasp_types_figure, results, n,
                                                                             variant)
            for variant in results["config"]["variants"] for n in results["config"]["contacts"]}


def sweep_figures(sweep):
    """``{name: callable}`` of the figure of a Luce sweep (``luce_sweep``; picklable)."""
    return {SWEEP_FIGURE: partial(figure_sweep, sweep)}
