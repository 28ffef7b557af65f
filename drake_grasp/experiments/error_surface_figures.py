"""The paper's figures of the metric and the activation over their spaces: Fig 2, 3 (square:
wrench models, the sufficiency metric over the second contact, attractors), Fig 4 (three
contacts on the circle and their force span) and Fig 6 (the decision surface over the error
plane).

Every curve is computed by the math core (wrench models, sufficiency, the behaviours and
their composition); nothing is re-derived here. Each function returns a matplotlib Figure.
"""

from __future__ import annotations

import math

import numpy as np

from drake_grasp.model.composition import LuceComposition, LuceParameters
from drake_grasp.model.estimation_types import EstimatorParameters
from drake_grasp.estimator.loop import estimate
from drake_grasp.geometry.catalog import get_object
from drake_grasp.model.sufficiency import residual, sufficiency, sufficiency_gradient
from drake_grasp.base.wrench import exact_wrench, first_harmonic_wrench
from drake_grasp.experiments.figure_drawing import pyplot, tight_layout

TWO_PI = 2.0 * math.pi
_WRENCH_LABELS = (r"$f_x$", r"$f_y$", r"$m_z$")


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
    plt = pyplot()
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
    plt = pyplot()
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


def activation_grid(parameters: LuceParameters, extent: float = 0.03, samples: int = 301):
    """``(error_fc, error_mc, a_fc)``: (samples, samples) grids of the error plane [0, extent]^2 and
    the activation A_FC (Eq 34) of the composition with ``parameters`` there."""
    e = np.linspace(0.0, extent, samples)
    error_fc, error_mc = np.meshgrid(e, e)
    a_fc, _ = LuceComposition(parameters).activations([error_fc, error_mc])
    return error_fc, error_mc, a_fc


def figure_decision_surface(parameters: LuceParameters = LuceParameters(), extent: float = 0.03):
    """Fig 6: the activation A_FC (Eq 34) over the error plane and the switching line."""
    plt = pyplot()
    error_fc, error_mc, a_fc = activation_grid(parameters, extent)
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
