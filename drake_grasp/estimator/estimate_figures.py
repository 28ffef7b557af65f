"""Figures of a single estimate: the grasp on the object, the contact trajectory
and the activation profile (in the manner of the paper's Fig 4 and Fig 7), on a
planar object and on a solid (matplotlib, 3-D axes)."""

from __future__ import annotations

import numpy as np

from drake_grasp.estimator.figure_panels import (plot_activation_profile, plot_closure_errors, plot_contact_forces,
                                                 plot_contact_paths, plot_spatial_contact_forces)
from drake_grasp.geometry.solids import canonical_coordinates
from drake_grasp.model.sufficiency import sufficiency
from drake_grasp.base.wrench import exact_wrench


def plot_grasp(ax, obj, theta, arrow_scale: float | None = None, color="C3", label=None,
               show_outline: bool = True, marker="o"):
    """Draw ``obj`` with contacts at ``theta`` and their (inward) contact forces.

    Args:
        ax: a matplotlib Axes.
        obj: planar object.
        theta: (n,) contact angles, rad.
        arrow_scale: length of the force arrows (default: a third of the size).
    """
    theta = np.asarray(theta, dtype=float)
    outline = obj.outline()
    size = float(np.ptp(outline, axis=0).max())
    arrow_scale = arrow_scale or size / 3.0
    if show_outline:
        ax.fill(outline[:, 0], outline[:, 1], color="0.92", edgecolor="0.3", linewidth=1.2, zorder=1)
    points = obj.contact_point(theta)
    normals = obj.inward_normal(theta)
    plot_contact_forces(ax, points, normals, color=color, marker=marker, label=label, arrow_length=arrow_scale,
                        markersize=7, zorder=4, markeredgecolor="k")
    ax.plot(*obj.centroid, "+", color="0.3", markersize=8)
    ax.set_aspect("equal")
    margin = 0.15 * size
    ax.set_xlim(outline[:, 0].min() - margin, outline[:, 0].max() + margin)
    ax.set_ylim(outline[:, 1].min() - margin, outline[:, 1].max() + margin)
    ax.set_xticks([])
    ax.set_yticks([])
    return points


def add_scale_bar(ax, size: float, location: str = "lower left"):
    """A scale bar on ``ax`` whose data are metres: the roundest length in mm (1, 2, 5 times a power
    of ten) at most a third of ``size`` m, labelled in mm."""
    from mpl_toolkits.axes_grid1.anchored_artists import AnchoredSizeBar

    third = 1000.0 * size / 3.0
    power = 10.0 ** np.floor(np.log10(third))
    length = max(step * power for step in (1.0, 2.0, 5.0) if step * power <= third)
    bar = AnchoredSizeBar(ax.transData, length / 1000.0, f"{length:g} mm", location, pad=0.4, sep=3,
                          frameon=False, size_vertical=size / 150.0, fontproperties={"size": 8})
    ax.add_artist(bar)
    return length


def grasp_legend_handles(initial_color="0.55", final_color="C3", centroid: bool = True,
                         paths: str = "contact paths (colours of (b))") -> list:
    """Legend entries of a grasp drawing: initial and final contacts, their forces, the paths and
    (``centroid``) the centroid."""
    from matplotlib.lines import Line2D

    handles = [Line2D([], [], color=initial_color, marker="o", markeredgecolor="k", linestyle="none",
                      label="initial contacts"),
               Line2D([], [], color=final_color, marker="o", markeredgecolor="k", linestyle="none",
                      label="final contacts"),
               Line2D([], [], color=final_color, marker=r"$\rightarrow$", markersize=14, linestyle="none",
                      label="contact forces (inward normals)"),
               Line2D([], [], color="C0", linewidth=2, alpha=0.7, label=paths)]
    if centroid:
        handles.append(Line2D([], [], color="0.3", marker="+", markersize=8, linestyle="none", label="centroid"))
    return handles


def _recorded_trajectory(result):
    """The trajectory an estimate recorded (``result.trajectory``); a ValueError if it has none."""
    if result.trajectory is None:
        raise ValueError("the estimate has no recorded trajectory")
    return result.trajectory


def estimate_figure(obj, result, title: str | None = None):
    """A figure of one estimate with a recorded trajectory (``result.trajectory``).

    Panels: (a) initial (hollow) and final (filled) contacts with their forces
    and the contact paths; (b) the contact angles over the steps; (c) the
    activation A_FC (Eq 34) and (d) epsilon_FC, epsilon_MC (Eq 17, 26) and the
    exact epsilon_S (Eq 10) over the steps.
    """
    import matplotlib.pyplot as plt

    trajectory = _recorded_trajectory(result)
    theta_path = trajectory.psi[..., 0]  # (steps + 1, n)
    steps = np.arange(len(theta_path))
    figure, axes = plt.subplots(2, 2, figsize=(10, 8))
    ax = axes[0, 0]
    plot_grasp(ax, obj, theta_path[0], color="0.55", label="initial", marker="o")
    plot_grasp(ax, obj, theta_path[-1], color="C3", label="final", show_outline=False)
    plot_contact_paths(ax, [obj.contact_point(theta_path[:, k]) for k in range(theta_path.shape[1])], zorder=2)
    add_scale_bar(ax, float(np.ptp(obj.outline(), axis=0).max()))
    ax.legend(handles=grasp_legend_handles(), loc="upper center", bbox_to_anchor=(0.5, 0.0), ncol=2, fontsize=7,
              frameon=False)
    ax.set_title("(a) contacts: initial, final and paths")
    ax = axes[0, 1]
    for k in range(theta_path.shape[1]):
        ax.plot(steps, np.degrees(np.mod(theta_path[:, k], 2 * np.pi)), color=f"C{k}", label=f"contact {k + 1}")
    ax.set_xlabel("control step")
    ax.set_ylabel(r"$\theta_k$ (deg)")
    ax.legend(fontsize=8)
    ax.set_title("(b) contact coordinates")
    plot_activation_profile(axes[1, 0], steps, trajectory.activation_fc, 1 - trajectory.activation_fc)
    task = result.parameters.task_wrench_for(obj)
    plot_closure_errors(axes[1, 1], steps, trajectory.error_fc, trajectory.error_mc,
                        sufficiency(exact_wrench(obj, trajectory.psi).w, task))
    figure.suptitle(title or estimate_title(obj, theta_path.shape[1], result))
    figure.tight_layout()
    return figure


def estimate_title(obj, num_contacts: int, result) -> str:
    """The title of an estimate's figure: object, contacts, steps and the exact epsilon_S."""
    return (f"{obj.display_name}: {num_contacts} contacts, {int(result.steps)} steps, "
            f"exact $\\epsilon_S$ = {float(result.epsilon):.2e}")


# ----------------------------------------------------------------------------
# Solids.


def _surface_grid(obj, samples: int = 48):
    theta = np.linspace(0.0, 2.0 * np.pi, 2 * samples)
    phi = np.linspace(-0.5 * np.pi, 0.5 * np.pi, samples)
    tt, pp = np.meshgrid(theta, phi, indexing="ij")
    return obj.contact_point(np.stack([tt, pp], axis=-1))


def plot_solid(ax, obj, color="0.85", alpha=0.25):
    """Draw the solid's surface and its edges (the faces' outlines) on 3-D axes."""
    points = _surface_grid(obj)
    ax.plot_surface(points[..., 0], points[..., 1], points[..., 2], color=color, alpha=alpha,
                    linewidth=0, antialiased=False, shade=True)
    for face in range(obj.num_faces):
        corners = obj.face_outline(face)
        if len(corners):
            loop = np.vstack([corners, corners[:1]])
            ax.plot(loop[:, 0], loop[:, 1], loop[:, 2], color="0.35", linewidth=0.8)
    extent = np.ptp(points.reshape(-1, 3), axis=0).max() / 2
    center = obj.centroid
    for setter, c in zip((ax.set_xlim, ax.set_ylim, ax.set_zlim), center):
        setter(c - extent, c + extent)
    ax.set_box_aspect((1, 1, 1))
    return extent


def plot_spatial_grasp(ax, obj, psi, color="C3", label=None, arrow_scale=None, marker="o"):
    """Contacts at ``psi`` (n, 2) and their inward unit forces on 3-D axes."""
    psi = np.asarray(psi, dtype=float)
    points = obj.contact_point(psi)
    normals = obj.inward_normal(psi)
    scale = arrow_scale or 0.4 * obj.moment_arm
    plot_spatial_contact_forces(ax, points, normals, scale, color=color, label=label, size=30, depthshade=False,
                                edgecolor="k", marker=marker)
    return points


def spatial_estimate_figure(obj, result, title: str | None = None):
    """One estimate on a solid with a recorded trajectory: (a) the solid with the initial
    (grey) and final (red) contacts, their forces and paths; (b) the contact coordinates
    (theta solid, phi dashed) over the steps; (c) the activation A_FC (Eq 34); (d) the
    errors epsilon_FC, epsilon_MC (Eq 17, 26) and the exact epsilon_S (Eq 10)."""
    import matplotlib.pyplot as plt

    trajectory = _recorded_trajectory(result)
    psi_path = trajectory.psi  # (steps + 1, n, 2)
    steps = np.arange(len(psi_path))
    n = psi_path.shape[1]
    figure = plt.figure(figsize=(11, 8.5))
    ax = figure.add_subplot(2, 2, 1, projection="3d")
    plot_solid(ax, obj)
    plot_spatial_grasp(ax, obj, psi_path[0], color="0.55", label="initial")
    plot_spatial_grasp(ax, obj, psi_path[-1], color="C3", label="final")
    plot_contact_paths(ax, [obj.contact_point(psi_path[:, k]) for k in range(n)], linewidth=1.8, alpha=0.8)
    ax.set_axis_off()
    size = float(np.ptp(_surface_grid(obj).reshape(-1, 3), axis=0).max())
    ax.legend(handles=grasp_legend_handles(centroid=False), loc="upper center", bbox_to_anchor=(0.5, 0.06),
              ncol=2, fontsize=7, frameon=False, title=f"object {1000.0 * size:.0f} mm across", title_fontsize=7)
    ax.set_title("(a) contacts: initial, final and paths")
    ax = figure.add_subplot(2, 2, 2)
    canonical = canonical_coordinates(psi_path)
    for k in range(n):
        ax.plot(steps, np.degrees(canonical[:, k, 0]), color=f"C{k}", label=rf"$\theta_{k + 1}$")
        ax.plot(steps, np.degrees(canonical[:, k, 1]), "--", color=f"C{k}", label=rf"$\phi_{k + 1}$")
    ax.set_xlabel("control step")
    ax.set_ylabel("contact coordinate (deg)")
    ax.legend(fontsize=7, ncol=2)
    ax.set_title(r"(b) contact coordinates ($\theta$ solid, $\phi$ dashed)")
    plot_activation_profile(figure.add_subplot(2, 2, 3), steps, trajectory.activation_fc, 1 - trajectory.activation_fc)
    task = result.parameters.task_wrench_for(obj)
    plot_closure_errors(figure.add_subplot(2, 2, 4), steps, trajectory.error_fc, trajectory.error_mc,
                        sufficiency(exact_wrench(obj, psi_path).w, task))
    figure.suptitle(title or estimate_title(obj, n, result))
    figure.tight_layout()
    return figure
