"""The paper's Figs 18-20: the activation surface A_FC over the error plane for several values of
one Luce parameter (App D).
"""

from __future__ import annotations

import math

from drake_grasp.model.composition import LuceParameters
from drake_grasp.experiments.error_surface_figures import activation_grid
from drake_grasp.experiments.figure_drawing import pyplot, tight_layout


def figure_luce_parameter(which: str):
    """Figs 18-20: the activation surface A_FC over the error plane for several
    values of one Luce parameter (App D, Eq 56-64).

    ``which``: ``"theta"`` (Fig 18: r = 0, sigma = 0.5), ``"r"`` (Fig 19:
    theta = -pi/4, sigma = 0.5) or ``"sigma"`` (Fig 20: theta = -pi/4, r = 0).
    """
    plt = pyplot()
    settings = {
        "theta": ("18", [LuceParameters(r=0.0, theta=t, sigma=0.5) for t in (-math.pi / 8, -math.pi / 4,
                                                                          -3 * math.pi / 8)],
                  lambda p: rf"$\theta$ = {p.theta / math.pi:+.3f}$\pi$", r"$r = 0, \sigma = 0.5$"),
        "r": ("19", [LuceParameters(r=r, theta=-math.pi / 4, sigma=0.5) for r in (0.0, 0.5, 1.0)],
              lambda p: f"r = {p.r:g}", r"$\theta = -\pi/4, \sigma = 0.5$"),
        "sigma": ("20", [LuceParameters(r=0.0, theta=-math.pi / 4, sigma=s) for s in (0.5, 2.0, 10.0)],
                  lambda p: rf"$\sigma$ = {p.sigma:g}", r"$\theta = -\pi/4, r = 0$"),
    }
    if which not in settings:
        raise ValueError(f"unknown Luce parameter {which!r}")
    number, parameter_list, label, fixed = settings[which]
    figure = plt.figure(figsize=(15, 4.6))
    for column, parameters in enumerate(parameter_list):
        ax = figure.add_subplot(1, len(parameter_list), column + 1, projection="3d")
        error_fc, error_mc, a_fc = activation_grid(parameters, extent=3.0, samples=41)
        ax.plot_surface(error_fc, error_mc, a_fc, cmap="coolwarm", linewidth=0.2, edgecolor="0.4",
                        alpha=0.9, vmin=0, vmax=1)
        ax.contour(error_fc, error_mc, a_fc, levels=[0.5], colors="k", linewidths=2, offset=0.0)
        ax.set_xlabel(r"$\epsilon_{FC}$")
        ax.set_ylabel(r"$\epsilon_{MC}$")
        ax.set_zlabel(r"$A_{FC}$")
        ax.set_zlim(0, 1)
        ax.set_title(label(parameters), fontsize=10)
        ax.view_init(elev=28, azim=-125)
    figure.suptitle(f"Fig {number}: influence of {dict(theta='θ', r='r', sigma='σ')[which]} on the decision "
                    f"surface ({fixed}); black: the switching line A = 1/2")
    tight_layout(figure)
    return figure
