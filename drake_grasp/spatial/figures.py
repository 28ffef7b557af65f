"""Figures of grasps on solids (matplotlib, 3-D axes)."""

from __future__ import annotations

import numpy as np

from ..figures import estimate_title, plot_activation_profile, plot_closure_errors
from ..solids import ConvexPolyhedron, canonical_coordinates
from ..sufficiency import sufficiency
from ..wrench import exact_wrench


def _surface_grid(obj, samples: int = 48):
    theta = np.linspace(0.0, 2.0 * np.pi, 2 * samples)
    phi = np.linspace(-0.5 * np.pi, 0.5 * np.pi, samples)
    tt, pp = np.meshgrid(theta, phi, indexing="ij")
    return obj.contact_point(np.stack([tt, pp], axis=-1))


def plot_solid(ax, obj, color="0.85", alpha=0.25):
    """Draw the solid's surface (and a polyhedron's edges) on 3-D axes."""
    points = _surface_grid(obj)
    ax.plot_surface(points[..., 0], points[..., 1], points[..., 2], color=color, alpha=alpha,
                    linewidth=0, antialiased=False, shade=True)
    if isinstance(obj, ConvexPolyhedron):
        for indices in obj.face_vertices:
            loop = obj.vertices[list(indices) + [indices[0]]]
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
    ax.scatter(points[:, 0], points[:, 1], points[:, 2], color=color, s=30, depthshade=False,
               edgecolor="k", label=label, marker=marker)
    ax.quiver(points[:, 0], points[:, 1], points[:, 2], normals[:, 0], normals[:, 1], normals[:, 2],
              length=scale, color=color, linewidth=1.5)
    return points


def spatial_estimate_figure(obj, result, title: str | None = None):
    """One estimate on a solid with a recorded trajectory: (a) the solid with the initial
    (grey) and final (red) contacts, their forces and paths; (b) the contact coordinates
    (theta solid, phi dashed) over the steps; (c) the activation A_FC (Eq 34); (d) the
    errors epsilon_FC, epsilon_MC (Eq 17, 26) and the exact epsilon_S (Eq 10)."""
    import matplotlib.pyplot as plt

    trajectory = result.trajectory
    if trajectory is None:
        raise ValueError("the estimate has no recorded trajectory")
    psi_path = trajectory.psi  # (steps + 1, n, 2)
    steps = np.arange(len(psi_path))
    n = psi_path.shape[1]
    figure = plt.figure(figsize=(11, 8.5))
    ax = figure.add_subplot(2, 2, 1, projection="3d")
    plot_solid(ax, obj)
    plot_spatial_grasp(ax, obj, psi_path[0], color="0.55", label="initial")
    plot_spatial_grasp(ax, obj, psi_path[-1], color="C3", label="final")
    for k in range(n):
        path = obj.contact_point(psi_path[:, k])
        ax.plot(path[:, 0], path[:, 1], path[:, 2], "-", color=f"C{k}", linewidth=1.8, alpha=0.8)
    ax.set_axis_off()
    ax.legend(loc="upper right", fontsize=8)
    ax.set_title("(a) contacts: initial, final and paths")
    ax = figure.add_subplot(2, 2, 2)
    canonical = canonical_coordinates(psi_path)
    for k in range(n):
        ax.plot(steps, np.degrees(canonical[:, k, 0]), color=f"C{k}", label=rf"$\theta_{k}$")
        ax.plot(steps, np.degrees(canonical[:, k, 1]), "--", color=f"C{k}", label=rf"$\phi_{k}$")
    ax.set_xlabel("control step")
    ax.set_ylabel("deg")
    ax.legend(fontsize=7, ncol=2)
    ax.set_title(r"(b) contact coordinates ($\theta$ solid, $\phi$ dashed)")
    plot_activation_profile(figure.add_subplot(2, 2, 3), steps, trajectory.activation_fc)
    task = result.parameters.task_wrench_for(obj)
    plot_closure_errors(figure.add_subplot(2, 2, 4), steps, trajectory,
                        sufficiency(exact_wrench(obj, psi_path).w, task))
    figure.suptitle(title or estimate_title(obj, n, result))
    figure.tight_layout()
    return figure


def spatial_grasp_types_figure(results, num_contacts: int, variant: str = "published", columns: int = 5):
    """The most frequent grasp type of every solid with ``num_contacts`` contacts (the spatial
    counterpart of Fig 9): one final grasp of that type, its share of the trials and residual.

    Args:
        results: the dictionary of :func:`drake_grasp.spatial.experiments.run_spatial_experiment`.
        num_contacts: n.
        variant: the composition whose trials are shown.
    """
    import matplotlib.pyplot as plt

    from ..catalog import get_solid

    rows = [r for r in results["summary"] if r["contacts"] == num_contacts and r["variant"] == variant]
    if not rows:
        raise ValueError(f"no results for n = {num_contacts} and the {variant} composition")
    count = len(rows)
    grid_rows = (count + columns - 1) // columns
    figure = plt.figure(figsize=(3.2 * min(columns, count), 3.3 * grid_rows))
    for index, row in enumerate(rows):
        solid = get_solid(row["object"])
        top = row["grasp_types"][0]
        trial = next(t for t in results["trials"] if t["object"] == row["object"] and t["contacts"] == num_contacts
                     and t["variant"] == variant and t["grasp_type"] == top["type"])
        psi = np.stack([trial["theta_final"], trial["phi_final"]], axis=-1)
        ax = figure.add_subplot(grid_rows, min(columns, count), index + 1, projection="3d")
        plot_solid(ax, solid)
        plot_spatial_grasp(ax, solid, psi)
        ax.set_axis_off()
        ax.set_title(f"{solid.display_name}\n{top['type']}: {100 * top['fraction']:.0f}%, "
                     f"$\\epsilon_S$ {top['epsilon_mean']:.1e}", fontsize=8)
    figure.suptitle(f"Most frequent grasp type per solid, n = {num_contacts} ({variant} composition)")
    figure.tight_layout()
    return figure
