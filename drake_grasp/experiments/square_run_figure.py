"""The paper's Fig 7: one run of the composition on the square, two contacts: the contacts, the
activation profile, the errors and the trajectory in the error plane with the switching line.
"""

from __future__ import annotations

import numpy as np

from drake_grasp.model.estimation_types import EstimatorParameters
from drake_grasp.estimator.loop import estimate
from drake_grasp.geometry.catalog import get_object
from drake_grasp.model.sufficiency import sufficiency
from drake_grasp.base.wrench import exact_wrench
from drake_grasp.experiments.error_surface_figures import activation_grid
from drake_grasp.experiments.figure_drawing import pyplot, tight_layout


def figure_square_dynamics(theta0=(0.3, 2.0), variant: str = "published"):
    """Fig 7: square, two contacts: (a) activation profile, (b) eps_FC and eps_MC,
    (c) the trajectory in the wrench-closure error plane with the switching line."""
    plt = pyplot()
    from matplotlib.lines import Line2D

    from drake_grasp.estimator.estimate_figures import add_scale_bar, grasp_legend_handles, plot_grasp
    from drake_grasp.estimator.figure_panels import plot_activation_profile, plot_contact_paths

    obj = get_object("square")
    parameters = EstimatorParameters(variant=variant)
    result = estimate(obj, np.asarray(theta0), parameters, record_trajectory=True)
    trajectory = result.trajectory
    steps = np.arange(len(trajectory.activation_fc))
    exact = sufficiency(exact_wrench(obj, trajectory.psi).w, np.zeros(3))
    figure, axes = plt.subplots(1, 4, figsize=(18, 4.3))
    ax = axes[0]
    plot_grasp(ax, obj, trajectory.psi[0, :, 0], color="0.6")
    plot_grasp(ax, obj, trajectory.psi[-1, :, 0], color="C3", show_outline=False)
    plot_contact_paths(ax, [obj.contact_point(trajectory.psi[:, k, 0]) for k in range(trajectory.psi.shape[1])],
                       alpha=0.6)
    add_scale_bar(ax, float(np.ptp(obj.outline(), axis=0).max()))
    ax.legend(handles=grasp_legend_handles(initial_color="0.6", paths="contact paths (one colour each)"),
              loc="upper center", bbox_to_anchor=(0.5, 0.0),
              ncol=2, fontsize=7, frameon=False)
    ax.set_title("initial (grey), final (red) contacts", fontsize=9)
    plot_activation_profile(axes[1], steps, trajectory.activation_fc, 1 - trajectory.activation_fc,
                            title="(a) activation profile", title_options={"fontsize": 9})
    ax = axes[2]
    floor = 1e-16
    ax.semilogy(steps, np.maximum(trajectory.error_fc, floor), label=r"$\epsilon_{FC}$ (Eq 17)")
    ax.semilogy(steps, np.maximum(trajectory.error_mc, floor), label=r"$\epsilon_{MC}$ (Eq 26)")
    ax.semilogy(steps, np.maximum(exact, floor), "k:", label=r"$\epsilon_S$ exact")
    ax.axhline(parameters.luce.r, color="0.5", linewidth=0.8, linestyle="--",
               label=f"r = {parameters.luce.r:g} of the switching line (App D)")
    ax.set_xlabel("control step")
    ax.legend(fontsize=8)
    ax.set_title("(b) force- and moment-closure sufficiency error", fontsize=9)
    ax = axes[3]
    extent = 1.1 * max(0.05, float(np.max(trajectory.error_mc)), float(np.max(trajectory.error_fc)))
    error_fc, error_mc, a_fc = activation_grid(parameters.luce, extent=extent, samples=801)
    shading = ax.contourf(error_fc, error_mc, a_fc, levels=np.linspace(0, 1, 11), cmap="coolwarm", alpha=0.5)
    figure.colorbar(shading, ax=ax, label=r"$A_{FC}$", fraction=0.05)
    ax.contour(error_fc, error_mc, a_fc, levels=[0.5], colors="k", linewidths=1.5)
    ax.plot(trajectory.error_fc, trajectory.error_mc, ".-", color="k", markersize=3, linewidth=0.8,
            label="trajectory (one dot a step)")
    ax.plot(trajectory.error_fc[0], trajectory.error_mc[0], "o", color="C2", label="start")
    ax.plot(trajectory.error_fc[-1], trajectory.error_mc[-1], "*", color="C3", markersize=12, label="end")
    ax.set_xlim(0, max(0.05, 1.05 * float(np.max(trajectory.error_fc))))
    ax.set_ylim(0, 1.05 * max(1e-3, float(np.max(trajectory.error_mc))))
    ax.set_xlabel(r"$\epsilon_{FC}$")
    ax.set_ylabel(r"$\epsilon_{MC}$")
    drawn, _ = ax.get_legend_handles_labels()
    ax.legend(handles=drawn + [Line2D([], [], color="k", linewidth=1.5, label=r"switching line $A_{FC}$ = 0.5")],
              fontsize=7)
    ax.set_title("(c) trajectory in the wrench-closure error plane", fontsize=9)
    figure.suptitle(f"Fig 7: square, two contacts from $\\theta$ = {tuple(round(t, 2) for t in theta0)} "
                    f"({variant}): {int(result.steps)} steps, final faces {result.faces.tolist()}, "
                    f"$\\epsilon_S$ = {float(result.epsilon):.1e}")
    tight_layout(figure)
    return figure
