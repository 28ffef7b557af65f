"""Panels that the figures of an estimate and of the grasp in the loop share, each drawn once
on a matplotlib Axes from the data it shows: the behaviours' activation profile (Eq 34-35),
the force- and moment-closure errors (Eq 17, 26) with the exact metric (Eq 10), the contacts,
their paths and their inward normals (the contact forces) on a planar object or a solid, and the
events of a run (vertical lines).

The panels are used by :mod:`~drake_grasp.estimator.estimate_figures` (one estimate, planar
and spatial) and :mod:`~drake_grasp.hand.hand_figures` (the grasp in the loop); each caller
brings its own data (control steps or seconds, metres or millimetres) and words.
"""

from __future__ import annotations

import numpy as np


def plot_events(ax, events=()):
    """Vertical lines at the events of a run: ``events`` a sequence of ``(time, linestyle,
    label)`` (thin, black)."""
    for time, linestyle, label in events:
        ax.axvline(time, color="k", linestyle=linestyle, linewidth=0.8, label=label)


def plot_activation_profile(ax, times, activation_fc, activation_mc, labels=(r"$A_{FC}$", r"$A_{MC}$"),
                            events=(), xlabel: str = "control step",
                            title: str = "(c) activation profile (Luce's rule)", title_options=None):
    """The activations A_FC (Eq 34) and A_MC (Eq 35) over ``times`` ((k,) control steps or
    seconds), with the ``events`` of :func:`plot_events`.

    Args:
        ax: a matplotlib Axes.
        times: (k,) steps or s.
        activation_fc, activation_mc: (k,) activations in [0, 1].
        labels: the legend's names of the two curves.
        title_options: more ``Axes.set_title`` options (e.g. ``fontsize``).
    """
    ax.plot(times, activation_fc, color="C0", label=labels[0])
    ax.plot(times, activation_mc, color="C1", label=labels[1])
    plot_events(ax, events)
    ax.set_ylim(-0.05, 1.05)
    ax.set_xlabel(xlabel)
    ax.set_ylabel("activation")
    ax.legend(loc="best", fontsize=8)
    ax.set_title(title, **(title_options or {}))


def plot_closure_errors(ax, times, error_fc, error_mc, epsilon_exact=None, floor: float = 1e-18,
                        labels=(r"$\epsilon_{FC}$", r"$\epsilon_{MC}$"), moment_linestyle: str = "-", events=(),
                        xlabel: str = "control step", ylabel: str = "sufficiency error",
                        title: str = "(d) force- and moment-closure errors"):
    """The behaviours' errors epsilon_FC (Eq 17) and epsilon_MC (Eq 26) over ``times`` and,
    where given, the exact epsilon_S (Eq 10, dashed black), on a log scale (values below
    ``floor`` drawn at it), with the ``events`` of :func:`plot_events`.

    Args:
        ax: a matplotlib Axes.
        times: (k,) steps or s.
        error_fc, error_mc: (k,) errors.
        epsilon_exact: optional (k,) exact metric.
        moment_linestyle: the line style of epsilon_MC.
    """
    ax.semilogy(times, np.maximum(error_fc, floor), color="C0", label=labels[0])
    ax.semilogy(times, np.maximum(error_mc, floor), color="C1", linestyle=moment_linestyle, label=labels[1])
    if epsilon_exact is not None:
        ax.semilogy(times, np.maximum(epsilon_exact, floor), "k--", linewidth=1, label=r"$\epsilon_S$ (exact)")
    plot_events(ax, events)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.legend(loc="best", fontsize=8)
    ax.set_title(title)


def plot_contact_paths(ax, paths, linewidth: float = 2.0, alpha: float = 0.7, **options):
    """The paths of the contacts over a run, one colour each (C0, C1, ...): ``paths`` a sequence
    of (k, 2) points (planar Axes) or (k, 3) points (3-D Axes), one per contact; ``options``:
    more ``Axes.plot`` options."""
    for index, path in enumerate(paths):
        ax.plot(*np.asarray(path).T, "-", color=f"C{index}", linewidth=linewidth, alpha=alpha, **options)


def plot_contact_forces(ax, points, normals, color="k", marker: str = "o", label=None, arrow_length=None,
                        quiver_options=None, **point_options):
    """Contacts ``points`` (k, 2) and their inward unit normals ``normals`` (k, 2) (the
    directions of the contact forces) on planar Axes.

    The normals are drawn as arrows ``arrow_length`` long (data units) from each contact or,
    with ``quiver_options`` (``Axes.quiver`` options such as ``scale`` and ``width``), as one
    quiver scaled by the Axes. ``point_options``: more ``Axes.plot`` options of the points.
    """
    ax.plot(points[:, 0], points[:, 1], marker, color=color, label=label, **point_options)
    if quiver_options is not None:
        ax.quiver(points[:, 0], points[:, 1], normals[:, 0], normals[:, 1], color=color, **quiver_options)
        return
    for point, normal in zip(points, normals):
        ax.annotate("", xy=point + arrow_length * normal, xytext=point,
                    arrowprops=dict(arrowstyle="->", color=color, linewidth=1.5), zorder=3)


def plot_spatial_contact_forces(ax, points, normals, length: float, color="k", label=None, size: float = 30,
                                **scatter_options):
    """Contacts ``points`` (k, 3) and their inward unit normals ``normals`` (k, 3) as arrows
    ``length`` long (data units) on 3-D Axes; ``size``: the points' area (pt^2),
    ``scatter_options``: more ``Axes3D.scatter`` options."""
    ax.scatter(points[:, 0], points[:, 1], points[:, 2], color=color, s=size, label=label, **scatter_options)
    ax.quiver(points[:, 0], points[:, 1], points[:, 2], normals[:, 0], normals[:, 1], normals[:, 2],
              length=length, color=color, linewidth=1.5)
