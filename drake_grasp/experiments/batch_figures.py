"""The figures of the batch experiments' results: Fig 9 (grasp types), Fig 10 (step
histograms), the most frequent grasp type of every solid (the spatial counterpart of Fig 9)
and the Luce parameter sweep.
"""

from __future__ import annotations

import math

import numpy as np

from drake_grasp.model.composition import LuceParameters
from drake_grasp.geometry.catalog import get_object
from drake_grasp.experiments.figure_drawing import pyplot, tight_layout


def _records(results, variant, name, n):
    return [r for r in results["trials"] if r["variant"] == variant and r["object"] == name and r["contacts"] == n]


def figure_step_histograms(results, objects=("regular_pentagon", "irregular_pentagon")):
    """Fig 10: histograms of the steps to convergence, n = 2, 3, 4 (rows: objects)."""
    plt = pyplot()
    from matplotlib.ticker import MaxNLocator
    contacts = [n for n in (2, 3, 4) if n in results["config"]["contacts"]]
    objects = [o for o in objects if o in results["config"]["objects"]]
    if not objects or not contacts:
        raise ValueError("the results have none of the objects or contact counts of Fig 10")
    variants = results["config"]["variants"]
    from drake_grasp.experiments.published import published_lookup

    try:
        published = published_lookup()
    except ValueError:
        published = {}
    figure, axes = plt.subplots(len(objects), len(contacts), figsize=(4.2 * len(contacts), 3.4 * len(objects)),
                                squeeze=False)
    letters = "abcdefghijkl"
    for row, name in enumerate(objects):
        for column, n in enumerate(contacts):
            ax = axes[row, column]
            data = {v: np.array([r["steps"] for r in _records(results, v, name, n)]) for v in variants}
            top = max(int(d.max()) for d in data.values() if d.size)
            bins = np.linspace(0, top + 1, 26)
            for index, variant in enumerate(variants):
                if data[variant].size:
                    ax.hist(data[variant], bins=bins, histtype="stepfilled" if index == 0 else "step",
                            alpha=0.45 if index == 0 else 1.0, linewidth=1.5, color=f"C{index}",
                            label=f"{variant}: {data[variant].mean():.0f} ± {data[variant].std(ddof=1):.0f}")
            paper = published.get((name, n))
            if paper is not None:
                ax.axvline(paper.mean_steps, color="k", linestyle="--", linewidth=1.2,
                           label=f"paper mean {paper.mean_steps:.0f} ± {paper.std_steps:.0f}")
            ax.set_xlabel("steps to convergence")
            ax.set_ylabel("trials")
            ax.yaxis.set_major_locator(MaxNLocator(integer=True))  # counts of trials
            ax.legend(fontsize=7)
            ax.set_title(f"({letters[row * len(contacts) + column]}) "
                         f"{get_object(name).display_name}, {n} contacts", fontsize=9)
    figure.suptitle("Fig 10: number of steps until convergence")
    tight_layout(figure)
    return figure


def figure_grasp_types(results, variant: str = "published", per_cell: int = 3):
    """Fig 9: the distinct final grasp types per object and n, with the
    fraction of trials that reached each and the residual at convergence.

    One row per object; for each n, the ``per_cell`` most frequent types
    (object outline, contacts at the type's best trial, inward force arrows),
    labelled with the faces, the fraction and the mean epsilon_S; types
    beyond those are summed in the last panel's label. Green labels mark the
    types whose mean residual is the object's best (exhaustive search, within
    :data:`~drake_grasp.model.evaluation.RESIDUAL_TOLERANCE`).
    """
    plt = pyplot()
    from drake_grasp.estimator.estimate_figures import plot_grasp

    summary = [e for e in results["summary"]["estimator"] if e["variant"] == variant]
    if not summary:
        raise ValueError(f"the results have no trials of the {variant} variant")
    objects = [o for o in results["config"]["objects"]]
    contacts = list(results["config"]["contacts"])
    columns = len(contacts) * per_cell
    # Drawn at twice a page's width (a column of 6.5 in): the labels' 14 pt read as 7 pt there.
    figure, axes = plt.subplots(len(objects), columns, figsize=(1.45 * columns + 1.0, 2.05 * len(objects) + 0.8),
                                squeeze=False)
    for row, name in enumerate(objects):
        obj = get_object(name)
        for block, n in enumerate(contacts):
            entry = next((e for e in summary if e["object"] == name and e["contacts"] == n), None)
            types = entry["grasp_types"] if entry else []
            for slot in range(per_cell):
                ax = axes[row, block * per_cell + slot]
                ax.axis("off")
                if slot >= len(types):
                    continue
                kind = types[slot]
                plot_grasp(ax, obj, np.asarray(kind["example_theta"]), color="C3")
                ax.axis("off")
                rest = ""
                if slot == per_cell - 1 and len(types) > per_cell:
                    others = sum(t["fraction"] for t in types[per_cell:])
                    rest = f"\n+{len(types) - per_cell} more: {others:.0%}"
                ax.set_title(f"{kind['fraction']:.0%}\n$\\epsilon_S$ {kind['epsilon_mean']:.1e}{rest}", fontsize=14,
                             color="C2" if kind.get("reaches_best") else "k", pad=2, linespacing=1.1)
            axes[row, block * per_cell].text(-0.06, 0.5, f"n = {n}", transform=axes[row, block * per_cell].transAxes,
                                             rotation=90, va="center", ha="right", fontsize=13)
        axes[row, 0].text(-0.32, 0.5, obj.display_name.replace(" ", "\n", 1), transform=axes[row, 0].transAxes,
                          rotation=90, va="center", ha="right", fontsize=14, weight="bold", linespacing=1.0)
    figure.suptitle(f"Fig 9: grasp types ({variant} composition): share of trials and mean $\\epsilon_S$ at "
                    f"convergence\n(green: the object's best residual for that n; +k more: the rarer types' share)",
                    fontsize=16)
    tight_layout(figure, rect=(0.03, 0, 1, 0.985))
    return figure


def figure_sweep(sweep: dict):
    """The Luce parameter sweep: average and worst-case score over (r, theta) for each sigma."""
    plt = pyplot()
    points = sweep["points"]
    rs = sorted({p["r"] for p in points})
    thetas = sorted({p["theta"] for p in points})
    sigmas = sorted({p["sigma"] for p in points})
    figure, axes = plt.subplots(2, len(sigmas), figsize=(3.4 * len(sigmas) + 1.5, 7.0), squeeze=False,
                                layout="constrained")
    best = sweep["best"]
    published = LuceParameters()
    for column, sigma in enumerate(sigmas):
        for row, key in enumerate(("average_score", "worst_score")):
            grid = np.full((len(thetas), len(rs)), np.nan)
            for p in points:
                if p["sigma"] == sigma:
                    grid[thetas.index(p["theta"]), rs.index(p["r"])] = p[key]
            ax = axes[row, column]
            image = ax.imshow(grid, origin="lower", vmin=0, vmax=1, cmap="viridis", aspect="auto")
            for i in range(len(thetas)):
                for j in range(len(rs)):
                    if not np.isnan(grid[i, j]):
                        ax.text(j, i, f"{grid[i, j]:.2f}", ha="center", va="center", fontsize=7,
                                color="w" if grid[i, j] < 0.6 else "k")
            ax.set_xticks(range(len(rs)))
            ax.set_xticklabels([f"{r:g}" for r in rs], fontsize=7)
            ax.set_yticks(range(len(thetas)))
            if column == 0:
                ax.set_yticklabels([f"{math.degrees(t):+.0f}°" for t in thetas], fontsize=7)
                ax.set_ylabel("θ (deg)")
            else:
                ax.set_yticklabels([])
            ax.set_xlabel("r")
            ax.set_title(f"{'average' if row == 0 else 'worst-case'} score, σ = {sigma:g}", fontsize=9)
            for marker, params, color in (("*", best, "r"), ("s", published.__dict__, "m")):
                if params["sigma"] == sigma and params["r"] in rs and params["theta"] in thetas:
                    ax.plot(rs.index(params["r"]), thetas.index(params["theta"]), marker, color=color,
                            markersize=13, markerfacecolor="none", markeredgewidth=2)
    from matplotlib.lines import Line2D

    figure.colorbar(image, ax=axes, shrink=0.6, label="fraction of trials reaching the best residual")
    figure.legend(handles=[
        Line2D([], [], color="r", marker="*", markersize=13, markerfacecolor="none", markeredgewidth=2,
               linestyle="none", label=f"best: r = {best['r']:g}, θ = {math.degrees(best['theta']):.1f}°, "
                                       f"σ = {best['sigma']:g}"),
        Line2D([], [], color="m", marker="s", markersize=13, markerfacecolor="none", markeredgewidth=2,
               linestyle="none", label=f"published: r = {published.r:g}, θ = {math.degrees(published.theta):g}°, "
                                       f"σ = {published.sigma:g}")], loc="outside lower center", ncol=2, fontsize=9)
    figure.suptitle(f"Luce parameter sweep ({sweep['config']['variant']}, {sweep['config']['trials']} trials "
                    f"per object and n)", fontsize=10)
    return figure


def spatial_grasp_types_figure(results, num_contacts: int, variant: str = "published", columns: int = 5):
    """The most frequent grasp type of every solid with ``num_contacts`` contacts (the spatial
    counterpart of Fig 9): one final grasp of that type, its share of the trials and residual.

    Args:
        results: the dictionary of :func:`drake_grasp.experiments.spatial.run_spatial_experiment`.
        num_contacts: n.
        variant: the composition whose trials are shown.
    """
    plt = pyplot()
    from drake_grasp.estimator.estimate_figures import plot_solid, plot_spatial_grasp
    from drake_grasp.experiments.tables import result_solids

    solids = result_solids(results)
    rows = [r for r in results["summary"] if r["contacts"] == num_contacts and r["variant"] == variant]
    if not rows:
        raise ValueError(f"no results for n = {num_contacts} and the {variant} composition")
    count = len(rows)
    grid_rows = (count + columns - 1) // columns
    figure = plt.figure(figsize=(3.2 * min(columns, count), 3.3 * grid_rows))
    for index, row in enumerate(rows):
        solid = solids[row["object"]]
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
    from drake_grasp.estimator.estimate_figures import grasp_legend_handles

    figure.legend(handles=grasp_legend_handles(centroid=False)[1:3], labels=["final contacts",
                  "contact forces (inward normals)"], loc="lower center", ncol=2, fontsize=9)
    figure.suptitle(f"Most frequent grasp type per solid, n = {num_contacts} ({variant} composition)")
    tight_layout(figure, rect=(0, 0.04, 1, 1))
    return figure
