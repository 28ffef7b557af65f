"""The paper's figures, recomputed: Fig 2, 3 (square: wrench models, the
sufficiency metric over the second contact, attractors), Fig 4 (three
contacts on the circle and their force span), Fig 6 (decision surface),
Fig 7 (square, two contacts: activation, errors, trajectory in the error
plane), Fig 9 (grasp types), Fig 10 (step histograms), Figs 18-20 (influence
of the Luce parameters) and the Luce sweep.

Every curve is computed by the math core (wrench models, sufficiency, the
behaviours and their composition); nothing is re-derived here. Each function
returns a matplotlib Figure; :func:`write_figures` saves them atomically.
"""

from __future__ import annotations

import math
from functools import partial

import numpy as np

from drake_grasp.model.composition import LuceComposition, LuceParameters
from drake_grasp.model.estimation_types import EstimatorParameters
from drake_grasp.estimator.loop import estimate
from drake_grasp.geometry.catalog import get_object
from drake_grasp.model.sufficiency import residual, sufficiency, sufficiency_gradient
from drake_grasp.base.wrench import exact_wrench, first_harmonic_wrench

TWO_PI = 2.0 * math.pi
_WRENCH_LABELS = (r"$f_x$", r"$f_y$", r"$m_z$")

#: zlib level of the figures' PNG files: 1 encodes several times faster than Pillow's
#: default (6), for files a few per cent larger; the pixels are the same.
PNG_COMPRESSION = 1


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def tight_layout(figure, **options):
    """``figure.tight_layout(**options)`` that leaves no layout engine on the figure, so that
    saving it does not draw it once more only to lay it out again, and that measures each
    Axes once (the same picture).

    Matplotlib's tight layout measures every Axes twice (a second pass to fit the grid into
    ``rect``) while nothing moves in between; here the second pass reuses the first's
    measures.
    """
    from matplotlib.layout_engine import TightLayoutEngine

    measured = {}

    def measure_once(ax, measure):
        def get_tightbbox(renderer=None, *args, **kwargs):
            key = (id(ax), id(renderer), args, tuple(sorted(kwargs.items())))
            if key not in measured:
                measured[key] = measure(renderer, *args, **kwargs)
            return measured[key]

        return get_tightbbox

    axes = list(figure.axes)
    for ax in axes:
        ax.get_tightbbox = measure_once(ax, ax.get_tightbbox)
    try:
        TightLayoutEngine(**options).execute(figure)
    finally:
        for ax in axes:
            del ax.get_tightbbox


def _angle_axis(ax, label=r"$\theta$ (rad)"):
    ax.set_xlim(0, TWO_PI)
    ax.set_xticks([0, math.pi / 2, math.pi, 3 * math.pi / 2, TWO_PI])
    ax.set_xticklabels(["0", r"$\pi/2$", r"$\pi$", r"$3\pi/2$", r"$2\pi$"])
    ax.set_xlabel(label)


def second_contact_scan(model, fixed_theta: float = 0.0, samples: int = 2001):
    """The metric over the second contact's angle with the first fixed (Fig 2, 3).

    Args:
        model: ``psi -> WrenchModel`` (``exact_wrench`` bound to an object, or
            ``first_harmonic_wrench``).
        fixed_theta: the first contact's angle.

    Returns:
        ``(theta, epsilon)``: (samples,) angles of the second contact and the
        sufficiency metric (Eq 10, t = 0) there.
    """
    theta = np.linspace(0.0, TWO_PI, samples, endpoint=False)
    psi = np.stack([np.full_like(theta, fixed_theta), theta], axis=-1)[..., None]
    return theta, sufficiency(model(psi).w, np.zeros(3))


def second_contact_attractors(model, fixed_theta: float = 0.0, starts: int = 72, gain: float = 0.5,
                              steps: int = 3000):
    """Where the second contact settles under descent of the metric (first fixed).

    Gradient descent (Eq 12, the second contact's coordinate only) from
    ``starts`` evenly spaced angles; the distinct end points are the
    attractors. Returns a list of ``(theta, epsilon, basin_fraction)``.
    """
    theta = np.linspace(0.0, TWO_PI, starts, endpoint=False) + math.pi / starts
    psi = np.stack([np.full_like(theta, fixed_theta), theta], axis=-1)[..., None]
    mask = np.array([0.0, 1.0])[None, :, None]
    for _ in range(steps):
        m = model(psi)
        gradient = sufficiency_gradient(m.G, residual(m.w, np.zeros(3)))
        psi = psi - gain * gradient * mask
    final = np.mod(psi[:, 1, 0], TWO_PI)
    epsilon = sufficiency(model(psi).w, np.zeros(3))
    attractors = []
    for angle, value in zip(final, epsilon):
        for entry in attractors:
            if abs(math.remainder(angle - entry[0], TWO_PI)) < 1e-2:
                entry[2] += 1
                break
        else:
            attractors.append([float(angle), float(value), 1])
    return [(a, e, count / starts) for a, e, count in sorted(attractors)]


def _attractor_handles(attractors) -> list:
    """Legend entries of the ``attractors`` of Fig 2-3 drawn: sufficient (green), a local minimum (red)."""
    from matplotlib.lines import Line2D

    kinds = {value < 1e-6 for _, value, _ in attractors}
    return [Line2D([], [], color="C2" if sufficient else "C3", marker="o", markersize=9, markeredgecolor="k",
                   linestyle="none", label=r"attractor, $\epsilon_S$ = 0 (sufficient)" if sufficient
                   else "attractor, a local minimum") for sufficient in (True, False) if sufficient in kinds]


def figure_wrench_model(obj_name: str = "square", smoothed: bool = False):
    """Fig 2 (``smoothed=False``) and Fig 3 (``smoothed=True``) for the square.

    Top: ``f_x, f_y, m_z`` over theta for the exact model (Eq 6; dashed in
    Fig 3) and the first-harmonic model (Eq 16, Fig 3). Bottom: the metric
    with the first contact fixed at theta = 0 (t = 0) over the second
    contact's angle, with its attractors; in Fig 3 the smoothed metric
    (Eq 17) with the original (Eq 10) superimposed and the convex interval
    [pi/2, 3 pi/2] of Appendix A.2 shaded.
    """
    plt = _plt()
    obj = get_object(obj_name)
    exact = lambda psi: exact_wrench(obj, psi)
    theta = np.linspace(0.0, TWO_PI, 2001, endpoint=False)
    figure, axes = plt.subplots(1, 3, figsize=(15, 4.3))
    ax = axes[0]
    w_exact = exact(theta[:, None, None]).w[:, 0, :]
    w_smooth = first_harmonic_wrench(theta[:, None, None]).w[:, 0, :]
    for j in range(3):
        if smoothed:
            ax.plot(theta, w_smooth[:, j], color=f"C{j}", label=_WRENCH_LABELS[j] + " first harmonic")
            ax.plot(theta, w_exact[:, j], ":", color=f"C{j}", linewidth=1, label=_WRENCH_LABELS[j] + " exact")
        else:
            ax.plot(theta, w_exact[:, j], ".", color=f"C{j}", markersize=1.5, label=_WRENCH_LABELS[j])
    _angle_axis(ax)
    ax.set_ylim(-1.15, 1.15)
    ax.set_ylabel("normalized wrench")
    ax.legend(fontsize=8, ncol=2 if smoothed else 3, loc="lower left", markerscale=1 if smoothed else 8)
    ax.set_title("(a) " + ("first-harmonic force model (Eq 16)" if smoothed else "exact wrench model (Eq 6)"))

    ax = axes[1]
    scan_theta, scan_exact = second_contact_scan(exact)
    ax.plot(scan_theta, scan_exact, ".", color="0.55" if smoothed else "k", markersize=1.5,
            label=r"$\epsilon_S$ exact (Eq 10)")
    if smoothed:
        _, scan_smooth = second_contact_scan(first_harmonic_wrench)
        ax.plot(scan_theta, scan_smooth, color="C0", linewidth=2, label=r"$\epsilon_S^{FC}$ smoothed (Eq 17)")
        ax.axvspan(math.pi / 2, 3 * math.pi / 2, color="C0", alpha=0.08, label="convex (App A.2)")
        attractors = second_contact_attractors(first_harmonic_wrench)
    else:
        attractors = second_contact_attractors(exact)
    for angle, value, basin in attractors:
        sufficient = value < 1e-6
        ax.plot(angle, value, "o", markersize=9, color="C2" if sufficient else "C3",
                markeredgecolor="k", zorder=5)
        ax.annotate(f"$\\epsilon_S$ = {value:.2f}\nbasin {basin:.0%}",
                    (angle, value), textcoords="offset points", xytext=(6, 10) if angle < 0.5 else (0, 12),
                    ha="left" if angle < 0.5 else "center", fontsize=9)
    _angle_axis(ax, r"$\theta_2$ (rad), contact 1 fixed at $\theta_1 = 0$")
    ax.set_ylim(-0.05, 1.5)
    ax.set_ylabel(r"sufficiency metric ($\vec t = 0$)")
    drawn, _ = ax.get_legend_handles_labels()
    ax.legend(handles=drawn + _attractor_handles(attractors), fontsize=8, loc="upper center", markerscale=1)
    ax.set_title("(b) metric over the second contact, attractors")

    ax = axes[2]
    from drake_grasp.estimator.estimate_figures import plot_grasp

    from matplotlib.lines import Line2D

    plot_grasp(ax, obj, [0.0], color="k")
    for angle, value, _ in attractors:
        point = obj.contact_point(np.array([angle]))[0]
        ax.plot(*point, "o", markersize=10, color="C2" if value < 1e-6 else "C3", markeredgecolor="k", zorder=6)
    ax.legend(handles=[Line2D([], [], color="k", marker="o", linestyle="none", label=r"contact 1 at $\theta_1 = 0$"),
                       Line2D([], [], color="k", marker=r"$\rightarrow$", markersize=12, linestyle="none",
                              label="its force (inward normal)"), *_attractor_handles(attractors),
                       Line2D([], [], color="0.3", marker="+", markersize=8, linestyle="none", label="centroid")],
              fontsize=8, loc="upper center", bbox_to_anchor=(0.5, 0.0), ncol=2, frameon=False)
    ax.set_title("(c) contact 1 and the attractors of contact 2")
    figure.suptitle(f"Fig {'3' if smoothed else '2'}: {obj.display_name}, "
                    + ("the approximate (first-harmonic) force model and its metric"
                       if smoothed else "the force model, the sufficiency metric and its attractors"))
    tight_layout(figure)
    return figure


def zonotope(vectors) -> np.ndarray:
    """Vertices (counter-clockwise) of ``{sum_i lambda_i v_i : 0 <= lambda_i <= 1}`` for 2-D ``v_i``."""
    from scipy.spatial import ConvexHull

    vectors = np.asarray(vectors, dtype=float)
    corners = np.array([[(mask >> i) & 1 for i in range(len(vectors))] for mask in range(2 ** len(vectors))],
                       dtype=float) @ vectors
    try:
        hull = ConvexHull(corners)
        return corners[hull.vertices]
    except Exception:  # degenerate (collinear forces): the segment's end points
        order = np.argsort(corners @ np.array([1.0, 0.3]))
        return corners[[order[0], order[-1]]]


def figure_circle_three_contacts(theta0=(0.3, 1.1, 2.2), variant: str = "improved", panels: int = 4):
    """Fig 4: three contacts on the circle driven by the force-closure regulator (Eq 22).

    On the circle the improved composition is force closure alone (the
    moment-closure model has no slope there), which is the controller of the
    paper's figure. Top row: contacts at successive control steps with their
    inward forces; bottom row: the convex set of forces the contacts can
    apply, ``{sum_i lambda_i f_i, 0 <= lambda_i <= 1}``, in the (f_x, f_y)
    task basis; the configuration is a null space grasp when the origin is
    interior and the net force of equal pushes (the dot) is zero.
    """
    plt = _plt()
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    from drake_grasp.estimator.estimate_figures import add_scale_bar, grasp_legend_handles, plot_grasp

    obj = get_object("circle")
    result = estimate(obj, np.asarray(theta0), EstimatorParameters(variant=variant), record_trajectory=True)
    path = result.trajectory.psi[..., 0]
    indices = np.unique(np.round(np.geomspace(1, len(path), panels) - 1).astype(int))
    indices[0] = 0
    figure, axes = plt.subplots(2, len(indices), figsize=(3.4 * len(indices), 6.6))
    for column, index in enumerate(indices):
        theta = path[index]
        ax = axes[0, column]
        plot_grasp(ax, obj, theta, color="C3")
        for k in range(path.shape[1]):
            trace = obj.contact_point(path[: index + 1, k])
            ax.plot(trace[:, 0], trace[:, 1], "-", color=f"C{k}", linewidth=2, alpha=0.6)
        epsilon = float(sufficiency(exact_wrench(obj, theta[None, :, None]).w, np.zeros(3))[0])
        ax.set_title(f"step {index}: $\\epsilon_S$ = {epsilon:.1e}", fontsize=9)
        if column == 0:
            add_scale_bar(ax, float(np.ptp(obj.outline(), axis=0).max()), location="lower right")
            ax.legend(handles=grasp_legend_handles()[1:], loc="lower left", fontsize=6.5,
                      labels=["contacts", "contact forces (inward normals)", "contact paths so far", "centroid"])
        ax = axes[1, column]
        forces = exact_wrench(obj, theta[:, None]).w[:, :2]
        region = zonotope(forces)
        ax.fill(region[:, 0], region[:, 1], color="C0", alpha=0.25, edgecolor="C0")
        for k, f in enumerate(forces):
            ax.annotate("", xy=f, xytext=(0, 0), arrowprops=dict(arrowstyle="->", color=f"C{k}", linewidth=1.5))
        mean = forces.mean(axis=0)
        ax.plot(*mean, "o", color="k", markersize=5, label="net force / n")
        ax.plot(0, 0, "+", color="k", markersize=12)
        ax.set_xlim(-2.2, 2.2)
        ax.set_ylim(-2.2, 2.2)
        ax.set_aspect("equal")
        ax.set_xlabel(r"$\hat f_x$")
        ax.set_ylabel(r"$\hat f_y$")
        ax.grid(alpha=0.3)
        if column == 0:
            drawn, _ = ax.get_legend_handles_labels()
            ax.legend(handles=[Line2D([], [], color="C0", marker=r"$\rightarrow$", markersize=12, linestyle="none",
                                      label="contact forces (one colour each)"),
                               Patch(facecolor="C0", alpha=0.25, edgecolor="C0", label="forces they can apply"),
                               *drawn,
                               Line2D([], [], color="k", marker="+", markersize=10, linestyle="none", label="origin")],
                      fontsize=6.5, loc="upper left")
    figure.suptitle(f"Fig 4: three contacts on the circle ({variant} composition: the force-closure "
                    f"regulator, Eq 22); {int(result.steps)} steps, final $\\epsilon_S$ = {float(result.epsilon):.1e}")
    tight_layout(figure)
    return figure


def _activation_grid(parameters: LuceParameters, extent: float = 0.03, samples: int = 301):
    e = np.linspace(0.0, extent, samples)
    error_fc, error_mc = np.meshgrid(e, e)
    a_fc, _ = LuceComposition(parameters).activations([error_fc, error_mc])
    return error_fc, error_mc, a_fc


def figure_decision_surface(parameters: LuceParameters = LuceParameters(), extent: float = 0.03):
    """Fig 6: the activation A_FC (Eq 34) over the error plane and the switching line."""
    plt = _plt()
    error_fc, error_mc, a_fc = _activation_grid(parameters, extent)
    figure, axes = plt.subplots(1, 2, figsize=(11, 4.6))
    ax = axes[0]
    mesh = ax.contourf(error_fc, error_mc, a_fc, levels=np.linspace(0, 1, 21), cmap="coolwarm")
    ax.contour(error_fc, error_mc, a_fc, levels=[0.5], colors="k", linewidths=2)
    figure.colorbar(mesh, ax=ax, label=r"$A_{FC}$")
    ax.set_xlabel(r"$\epsilon_{FC}$")
    ax.set_ylabel(r"$\epsilon_{MC}$")
    ax.set_title(f"(a) $A_{{FC}}$; switching line (black): r = {parameters.r:g}, "
                 f"$\\theta$ = {parameters.theta:g}, $\\sigma$ = {parameters.sigma:g}", fontsize=9)
    ax.text(0.75 * extent, 0.5 * extent, "force closure", ha="center", color="w", fontsize=10)
    ax.text(0.2 * extent, 0.5 * extent, "moment\nclosure", ha="center", color="w", fontsize=10)
    ax = axes[1]
    e = np.linspace(0, extent, 601)
    for value in (0.0, 0.5 * extent, extent):
        a, _ = LuceComposition(parameters).activations([e, np.full_like(e, value)])
        ax.plot(e, a, linewidth=4 - 1.2 * (value > 0) - 1.2 * (value == extent),
                label=rf"$\epsilon_{{MC}}$ = {value:g}")
    ax.axvline(parameters.r, color="k", linestyle=":", linewidth=1)
    ax.set_xlabel(r"$\epsilon_{FC}$")
    ax.set_ylabel(r"$A_{FC}$")
    ax.legend(fontsize=8, title="(curves coincide when θ = 0)" if parameters.theta == 0 else None,
              title_fontsize=7)
    ax.set_title(r"(b) switching profile across the line (slope $\sigma$ at $A = 1/2$)", fontsize=9)
    figure.suptitle("Fig 6: the decision surface separating force-closure and moment-closure activation")
    tight_layout(figure)
    return figure


def figure_square_dynamics(theta0=(0.3, 2.0), variant: str = "published"):
    """Fig 7: square, two contacts: (a) activation profile, (b) eps_FC and eps_MC,
    (c) the trajectory in the wrench-closure error plane with the switching line."""
    plt = _plt()
    from matplotlib.lines import Line2D

    from drake_grasp.estimator.estimate_figures import add_scale_bar, grasp_legend_handles, plot_grasp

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
    for k in range(trajectory.psi.shape[1]):
        trace = obj.contact_point(trajectory.psi[:, k, 0])
        ax.plot(trace[:, 0], trace[:, 1], "-", color=f"C{k}", linewidth=2, alpha=0.6)
    add_scale_bar(ax, float(np.ptp(obj.outline(), axis=0).max()))
    ax.legend(handles=grasp_legend_handles(initial_color="0.6", paths="contact paths (one colour each)"),
              loc="upper center", bbox_to_anchor=(0.5, 0.0),
              ncol=2, fontsize=7, frameon=False)
    ax.set_title("initial (grey), final (red) contacts", fontsize=9)
    ax = axes[1]
    ax.plot(steps, trajectory.activation_fc, label=r"$A_{FC}$")
    ax.plot(steps, 1 - trajectory.activation_fc, label=r"$A_{MC}$")
    ax.set_xlabel("control step")
    ax.set_ylabel("activation")
    ax.set_ylim(-0.05, 1.05)
    ax.legend(fontsize=8)
    ax.set_title("(a) activation profile", fontsize=9)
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
    error_fc, error_mc, a_fc = _activation_grid(parameters.luce, extent=extent, samples=801)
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


def figure_luce_parameter(which: str):
    """Figs 18-20: the activation surface A_FC over the error plane for several
    values of one Luce parameter (App D, Eq 56-64).

    ``which``: ``"theta"`` (Fig 18: r = 0, sigma = 0.5), ``"r"`` (Fig 19:
    theta = -pi/4, sigma = 0.5) or ``"sigma"`` (Fig 20: theta = -pi/4, r = 0).
    """
    plt = _plt()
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
        error_fc, error_mc, a_fc = _activation_grid(parameters, extent=3.0, samples=41)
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


def _records(results, variant, name, n):
    return [r for r in results["trials"] if r["variant"] == variant and r["object"] == name and r["contacts"] == n]


def figure_step_histograms(results, objects=("regular_pentagon", "irregular_pentagon")):
    """Fig 10: histograms of the steps to convergence, n = 2, 3, 4 (rows: objects)."""
    plt = _plt()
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
    plt = _plt()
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
    plt = _plt()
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
    plt = _plt()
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


def prepare_drawing() -> None:
    """Import what the figures draw with and lay out some text once (fonts, mathtext), so that
    worker processes forked afterwards start with it (the pictures do not change)."""
    import io

    import mpl_toolkits.mplot3d  # noqa: F401 - the 3-D figures
    import scipy.spatial  # noqa: F401 - zonotope

    plt = _plt()
    figure, ax = plt.subplots(figsize=(1, 1))
    ax.set_title(r"$\epsilon_S$ 1.0")
    figure.savefig(io.BytesIO(), format="png", dpi=10)
    plt.close(figure)


def render_figure(make, dpi: int = 110, float_errors=None) -> bytes:
    """The PNG of the figure ``make()`` (then closed).

    ``float_errors``: numpy's handling of floating-point errors while the figure is saved
    (``numpy.errstate`` arguments; e.g. mplot3d's projection of far points overflows).
    """
    import io

    plt = _plt()
    figure = make()
    buffer = io.BytesIO()
    try:
        with np.errstate(**(float_errors or {})):
            figure.savefig(buffer, format="png", dpi=dpi, pil_kwargs={"compress_level": PNG_COMPRESSION})
    finally:
        plt.close(figure)
    return buffer.getvalue()


def figure_cache_directory():
    """Where the pictures of the figures that depend on the code alone are kept between runs:
    ``$DRAKE_GRASP_FIGURE_CACHE``, else ``$DRAKE_GRASP_CACHE/figures`` (default
    ``~/.cache/drake_grasp/figures``)."""
    import os
    from pathlib import Path

    if os.environ.get("DRAKE_GRASP_FIGURE_CACHE"):
        return Path(os.environ["DRAKE_GRASP_FIGURE_CACHE"])
    return Path(os.environ.get("DRAKE_GRASP_CACHE", Path.home() / ".cache" / "drake_grasp")) / "figures"


def _drawing_environment() -> bytes:
    """What a picture depends on besides its maker: this drake_grasp (version and source), Python,
    matplotlib (its settings, FreeType, the default font), numpy and scipy."""
    import sys

    import matplotlib
    import scipy
    from matplotlib import ft2font
    from matplotlib.font_manager import FontProperties, findfont

    from drake_grasp.experiments.execution import package_version

    _plt()  # pyplot settles some settings on import
    settings = sorted((key, repr(value)) for key, value in matplotlib.rcParams.items()
                      if not key.startswith(("backend", "interactive", "toolbar")))
    return repr((package_version(), sys.version, matplotlib.__version__, ft2font.__freetype_version__,
                 findfont(FontProperties()), np.__version__, scipy.__version__, settings)).encode()


def _picture_key(make, dpi, float_errors) -> str:
    import hashlib
    import pickle

    data = pickle.dumps((make, dpi, float_errors), protocol=4) + _drawing_environment()
    return hashlib.sha256(data).hexdigest()[:24]


def _cached_picture(name: str, key: str):
    try:
        return (figure_cache_directory() / f"{name}-{key}.png").read_bytes()
    except OSError:
        return None


def _keep_picture(name: str, key: str, data: bytes) -> None:
    """Keep the picture of ``name`` for later runs (one per figure: older ones removed)."""
    from drake_grasp.base.io import atomic_write_bytes

    folder = figure_cache_directory()
    try:
        folder.mkdir(parents=True, exist_ok=True)
        for old in folder.glob(f"{name}-*.png"):
            old.unlink(missing_ok=True)
        atomic_write_bytes(folder / f"{name}-{key}.png", data)
    except OSError:  # no cache: the figure is drawn again next time
        pass


class FigureDrawing:
    """Figures being drawn (:meth:`start`), written into a folder when done (:meth:`finish`);
    see :func:`write_figures`."""

    def __init__(self, makers: dict, dpi: int = 110, float_errors=None, execution=None, reusable=()):
        self.makers, self.dpi, self.float_errors, self.execution = dict(makers), dpi, float_errors, execution
        self.pictures, self.keys, self.group = {}, {}, None
        for name in reusable:
            if name in self.makers:
                key = _picture_key(self.makers[name], dpi, float_errors)
                data = _cached_picture(name, key)
                if data is None:
                    self.keys[name] = key
                else:
                    self.pictures[name] = data

    def start(self) -> "FigureDrawing":
        """Submit the figures to draw (with an ``execution``, its workers start drawing them)."""
        from drake_grasp.experiments.execution import Execution

        execution = self.execution if self.execution is not None else Execution()
        # The figures of results first: they are the largest.
        order = [name for name in self.makers if name not in self.pictures and name not in self.keys]
        order += [name for name in self.makers if name in self.keys]
        self._execution = execution
        self.group = execution.submit(render_figure, {name: (self.makers[name], self.dpi, self.float_errors)
                                                      for name in order})
        return self

    def finish(self, out_dir, progress=None) -> dict:
        """Write every picture into ``out_dir/<name>.png`` as it is done; ``{name: path}`` in
        the order of the makers."""
        from pathlib import Path

        from drake_grasp.base.io import atomic_write_bytes

        paths = {}

        def store(name, data):
            paths[name] = str(atomic_write_bytes(Path(out_dir) / f"{name}.png", data))
            if name in self.keys:
                _keep_picture(name, self.keys[name], data)
            if progress is not None:
                progress(name)

        for name, data in self.pictures.items():
            store(name, data)
        self._execution.gather(self.group, on_result=store)
        return {name: paths[name] for name in self.makers}


def write_figures(makers: dict, out_dir, progress=None, dpi: int = 110, float_errors=None, execution=None,
                  reusable=()) -> dict:
    """Draw and save every figure of ``makers`` as ``out_dir/<name>.png`` (atomically);
    returns ``{name: path}`` in the order of ``makers``.

    With ``execution`` (an open :class:`~drake_grasp.experiments.execution.Execution`) the
    figures are drawn in parallel by its workers (``makers`` must then be picklable, as those
    of :func:`model_figures` are) and written here as they arrive; the pictures are the same.
    The figures named in ``reusable`` depend on the code alone (:func:`model_figures`): their
    pictures are kept in :func:`figure_cache_directory` and reused while the code, matplotlib
    and its settings are the same. ``float_errors``: see :func:`render_figure`.
    """
    drawing = FigureDrawing(makers, dpi, float_errors, execution, reusable).start()
    return drawing.finish(out_dir, progress)
