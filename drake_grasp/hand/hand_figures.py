"""Figures of the hand/arm: the max-manipulability models (Fig 11), the
fingertip trajectories relative to the hand (Fig 12), the hand/arm postures
before and after the reflex (Fig 13) and the grasp in the loop (Fig 15; on a
solid, :func:`figure_spatial_grasp`).

Figures are built on ``matplotlib.figure.Figure`` (no pyplot), so they work
headless whatever the backend.
"""

from __future__ import annotations

from pathlib import Path
from typing import Dict, Sequence

import numpy as np

from drake_grasp.estimator.figure_panels import (plot_activation_profile, plot_closure_errors, plot_contact_forces,
                                                 plot_events, plot_spatial_contact_forces)

__all__ = [
    "figure_max_manipulability",
    "figure_fingertip_trajectories",
    "figure_postures",
    "figure_grasp",
    "figure_spatial_grasp",
    "hand_arm_skeleton",
    "save",
]


def save(figure, path) -> Path:
    """Write ``figure`` to ``path`` (PNG, atomically; the folder is created)."""
    from drake_grasp.base.io import atomic_save_figure, ensure_directory

    path = Path(path)
    ensure_directory(path.parent)
    return atomic_save_figure(figure, path, dpi=120, bbox_inches="tight")


#: Millimetres per metre: the figures draw lengths in mm.
MM = 1000.0
#: How each digit is drawn where their traces may lie on one another: a colour, and a line
#: style and width (the widest below) so that a trace under another still shows.
DIGIT_STYLES = {"thumb": ("tab:red", "-", 3.2), "finger_1": ("tab:blue", "--", 2.4),
                "finger_2": ("tab:purple", "-.", 1.7), "finger_3": ("tab:cyan", ":", 1.4)}
#: The colours of the hand/arm drawings: the arm, the thumb, the fingers.
ARM_COLOR, THUMB_COLOR, FINGER_COLOR = "tab:orange", "tab:red", "tab:blue"


def digit_label(digit: str) -> str:
    """The name of a digit as the docs write it: ``finger_2`` is "finger 2"."""
    return digit.replace("_", " ")


def _digit_style(digit: str, index: int) -> tuple:
    return DIGIT_STYLES.get(digit, (f"C{index}", "-", 1.5))


def _posture_legend(axes, first: str = "start", last: str = "formed", loc="best", extra=()):
    """The legend of a hand/arm drawing: what the colours and the dotted and solid lines mean."""
    from matplotlib.lines import Line2D

    handles = [Line2D([], [], color=ARM_COLOR, linewidth=3, marker="o", label="arm"),
               Line2D([], [], color=THUMB_COLOR, linewidth=1.5, label="thumb"),
               Line2D([], [], color=FINGER_COLOR, linewidth=1.5, label="fingers"),
               Line2D([], [], color="k", linestyle=":", linewidth=1.5, label=f"{first} (dotted)"),
               Line2D([], [], color="k", linestyle="-", linewidth=1.5, label=f"{last} (solid)"), *extra]
    axes.legend(handles=handles, loc=loc, fontsize=8)


def coinciding_traces(paths, digits, tolerance: float = 0.5) -> list:
    """``(index, digits)`` of each distinct trace of ``paths`` (k, n, 2), the digits whose traces
    lie within ``tolerance`` of it at every sample (drawn once, named together)."""
    groups = []
    for k, digit in enumerate(digits):
        for first, members in groups:
            if np.max(np.abs(paths[:, k] - paths[:, first])) <= tolerance:
                members.append(digit)
                break
        else:
            groups.append((k, [digit]))
    return groups


def figure_max_manipulability(models: Dict[str, object]):
    """Fig 11: the max-manipulability index over the medial plane."""
    from matplotlib.figure import Figure

    figure = Figure(figsize=(5.0 * len(models), 4.4), layout="constrained")
    figure.suptitle("Max-manipulability models over the medial plane")
    for k, (name, model) in enumerate(models.items()):
        axes = figure.add_subplot(1, len(models), k + 1)
        ys, rhos = model.cell_centers()
        h = model.cell_size
        extent = [ys[0] - h / 2, ys[-1] + h / 2, rhos[0] - h / 2, rhos[-1] + h / 2]
        image = axes.imshow(np.ma.masked_invalid(model.index).T * 1e6, origin="lower",
                            extent=[MM * value for value in extent], cmap="viridis", aspect="equal")
        figure.colorbar(image, ax=axes, label=r"index $\sqrt{\det J J^T}$ (cm$^3$)")
        axes.plot(0, 0, "r+", markersize=10, label="digit frame origin")
        axes.set_xlabel("y (mm)")
        axes.set_ylabel(r"z ($\rho$) (mm)")
        axes.legend(loc="lower left", fontsize=8)
        axes.set_title(f"{name} ({h * MM:.0f} mm cells)")
    return figure


def figure_fingertip_trajectories(result):
    """Fig 12: fingertip contacts relative to the hand during the reflex, in mm
    (palm frame; x_H the approach axis, z_H towards the fingers)."""
    from matplotlib.figure import Figure

    from matplotlib.lines import Line2D

    figure = Figure(figsize=(6.0, 5.0))
    axes = figure.add_subplot(1, 1, 1)
    paths = MM * np.asarray(result.fingertips_in_hand)[..., [0, 2]]  # (k, n, 2) in the x_H-z_H plane
    for k, digits in coinciding_traces(paths, result.digits):
        path = paths[:, k, :]
        color, style, width = _digit_style(result.digits[k], k)
        label = " = ".join(digit_label(d) for d in digits) + (" (one path in this view)" if len(digits) > 1 else "")
        axes.plot(path[:, 0], path[:, 1], style, color=color, linewidth=width, label=label, zorder=5 - width)
        axes.plot(path[0, 0], path[0, 1], "o", color=color, fillstyle="none", markersize=4 + 2 * width)
        axes.plot(path[-1, 0], path[-1, 1], "o", color=color, markersize=2 + 2 * width, zorder=6 - width)
    axes.set_xlabel("$x_H$ (approach) (mm)")
    axes.set_ylabel("$z_H$ (mm)")
    axes.set_aspect("equal", adjustable="datalim")
    axes.set_title("Fingertip trajectories relative to the hand")
    handles, _ = axes.get_legend_handles_labels()
    handles += [Line2D([], [], color="0.3", marker="o", fillstyle="none", linestyle="none", label="start"),
                Line2D([], [], color="0.3", marker="o", linestyle="none", label="end")]
    axes.legend(handles=handles, loc="best", fontsize=8)
    return figure


def hand_arm_skeleton(hand_arm, context, digits: Sequence[str]):
    """World points of the arm chain and of each digit chain (for drawing)."""
    plant = hand_arm.plant
    world = plant.world_frame()

    def origin(body_name, instance):
        return plant.EvalBodyPoseInWorld(context, plant.GetBodyByName(body_name, instance)).translation()

    arm = [origin(name, hand_arm.arm_instance) for name in ("arm_base", "arm_upper_arm", "arm_forearm", "arm_wrist")]
    arm.append(plant.CalcPointsPositions(context, hand_arm.palm_frame(), np.zeros(3), world).ravel())
    chains = {}
    for digit in digits:
        points = [plant.CalcPointsPositions(context, hand_arm.base_frame(digit), np.zeros(3), world).ravel()]
        for link in ("proximal", "middle", "distal"):
            points.append(origin(f"{digit}_{link}", hand_arm.hand_instance))
        points.append(plant.CalcPointsPositions(context, hand_arm.tip_frame(digit), np.zeros(3), world).ravel())
        chains[digit] = np.array(points)
    return np.array(arm), chains


def _plot_postures(axes, hand_arm, postures, digits: Sequence[str], styles, coordinates=(0, 2),
                   tips: bool = False) -> list:
    """Draw the hand/arm at each of ``postures`` (q (20,)) in its line style of ``styles``: the
    arm (thick, its joints marked), the thumb and the fingers (``tips``: their tips marked),
    lengths in mm, the world coordinates ``coordinates`` (two: a projection; three: on 3-D
    Axes). Returns the drawn chains, (k, 3) world points in mm each."""
    context = hand_arm.plant.CreateDefaultContext()
    drawn = []
    for q, style in zip(postures, styles):
        hand_arm.plant.SetPositions(context, q)
        arm, chains = hand_arm_skeleton(hand_arm, context, digits)
        arm = MM * arm
        axes.plot(*(arm[:, c] for c in coordinates), style, color=ARM_COLOR, linewidth=3, marker="o")
        drawn.append(arm)
        for digit, chain in chains.items():
            chain = MM * chain
            color = THUMB_COLOR if digit == "thumb" else FINGER_COLOR
            axes.plot(*(chain[:, c] for c in coordinates), style, color=color, linewidth=1.5)
            if tips:
                axes.plot(*(chain[-1, c] for c in coordinates), ".", color=color)
            drawn.append(chain)
    return drawn



def _object_pose_at(handles, states):
    """``k -> X_WO`` at sample ``k`` of the logged plant state ``states`` (the object's free-body
    positions, :func:`~drake_grasp.hand.hand_systems.free_body_transform`)."""
    from drake_grasp.hand.hand_systems import free_body_transform

    start = handles.object_body.floating_positions_start()
    return lambda k: free_body_transform(states[start:start + 7, k])



def _fingertips_at(handles, state) -> np.ndarray:
    """(n, 3) m, the engaged digits' fingertip centres in the world at the plant state ``state``
    (one sample of the logged plant state)."""
    plant = handles.plant
    plant_context = plant.CreateDefaultContext()
    plant.SetPositionsAndVelocities(plant_context, state)
    return np.array([plant.CalcPointsPositions(plant_context, plant.GetFrameByName(f"{d}_tip"), np.zeros(3),
                                               plant.world_frame()).ravel() for d in handles.digits])


def _formation_events(result) -> list:
    """The events of grasp formation as :func:`~drake_grasp.estimator.figure_panels.plot_events`
    draws them: the estimator's convergence and, when later, the reflex's settling."""
    events = [(result.formation.convergence_time, "--", "estimator converged")]
    if result.formation.formation_time > result.formation.convergence_time:
        events.append((result.formation.formation_time, ":", "reflex settled"))
    return events


def figure_postures(hand_arm, postures, digits: Sequence[str], plane=None, labels=("initial", "final"),
                    title="Reflexive adjustment of the arm posture", projection=(0, 2), extra=None):
    """Fig 13 (and Fig 15 A): hand/arm postures, the first dotted, the last
    solid, projected on a world plane (default x-z).

    Args:
        hand_arm: :class:`~drake_grasp.hand.plant.HandArm`.
        postures: sequence of q (20,).
        digits: digits to draw.
        plane: optional (point, normal) of a plane to draw as a line.
        extra: optional callable(axes) drawing more (e.g. the object).
    """
    from matplotlib.figure import Figure

    figure = Figure(figsize=(7.0, 5.5))
    axes = figure.add_subplot(1, 1, 1)
    a, b = projection
    from matplotlib.lines import Line2D

    _plot_postures(axes, hand_arm, postures, digits, [":"] * (len(postures) - 1) + ["-"], projection, tips=True)
    more = []
    if plane is not None:
        point, normal = plane
        direction = np.cross(normal, [0.0, 1.0, 0.0]) if a == 0 and b == 2 else np.cross(normal, [0, 0, 1.0])
        direction = direction / np.linalg.norm(direction)
        segment = MM * np.array([point - 0.12 * direction, point + 0.12 * direction])
        axes.plot(segment[:, a], segment[:, b], "-", color="0.55", linewidth=4, zorder=0)
        more.append(Line2D([], [], color="0.55", linewidth=4, label="plane"))
    if extra is not None:
        extra(axes)
    names = "xyz"
    axes.set_xlabel(f"{names[a]} (mm)")
    axes.set_ylabel(f"{names[b]} (mm)")
    axes.set_aspect("equal", adjustable="datalim")
    axes.set_title(title)
    _posture_legend(axes, labels[0], labels[1], extra=more)
    return figure


def _object_outline_world(planar_object, X_WO, samples: int = 256):
    outline = np.asarray(planar_object.outline(samples), float)
    points = np.column_stack([outline, np.zeros(len(outline))])
    return X_WO.multiply(points.T).T


def figure_grasp(result):
    """Fig 15: (A) the hand-arm-object solution, (B) a detail of the grasp,
    (C) the arm angles during grasp formation; for a solid,
    :func:`figure_spatial_grasp`."""
    if result.handles.object.plane_normal is None:  # a solid: its contacts in no one plane
        return figure_spatial_grasp(result)
    from matplotlib.figure import Figure
    from matplotlib.patches import Circle

    handles, formation = result.handles, result.formation
    times, states = result.logs["plant_state"]
    hand_arm = handles.hand_arm
    until, held = _held_sample(result, times)  # formed; held (before the perturbations)

    X_WO_at = _object_pose_at(handles, states)

    from matplotlib.lines import Line2D

    figure = Figure(figsize=(15.0, 5.0), layout="constrained")
    # (A) hand/arm/object, side view (x-z) at the start and at convergence.
    axes_a = figure.add_subplot(1, 3, 1)
    _plot_postures(axes_a, hand_arm, [states[:20, 0], states[:20, until]], handles.digits, (":", "-"))
    outline = _object_outline_world(handles.object, X_WO_at(until))
    height = hand_arm.parameters.prism.height
    z = outline[:, 2].mean()
    axes_a.fill_between([MM * outline[:, 0].min(), MM * outline[:, 0].max()], MM * (z - height / 2),
                        MM * (z + height / 2), color="tab:green", alpha=0.5)
    axes_a.set_aspect("equal", adjustable="datalim")
    axes_a.set_xlabel("x (mm)")
    axes_a.set_ylabel("z (mm)")
    _posture_legend(axes_a, extra=[Line2D([], [], color="tab:green", alpha=0.5, linewidth=6, label="object")])
    axes_a.set_title("(A) hand-arm-object solution")
    figure.suptitle(f"{handles.object.display_name}, {result.num_contacts} fingers "
                    f"({', '.join(digit_label(d) for d in result.digits)})")
    # (B) detail: the object (top view) with the contacts of the estimator
    # and the measured fingertips.
    axes_b = figure.add_subplot(1, 3, 2)
    X_WO = X_WO_at(held)
    outline = _object_outline_world(handles.object, X_WO)
    axes_b.fill(MM * outline[:, 0], MM * outline[:, 1], color="tab:green", alpha=0.4, label="object (top view)")
    _, psi = result.logs["psi"]
    psi_final = psi[:, until]
    contacts = handles.object.contact_point(psi_final)
    normals = handles.object.inward_normal(psi_final)
    contacts_W = X_WO.multiply(np.column_stack([contacts, np.zeros(len(contacts))]).T).T
    normals_W = X_WO.rotation().multiply(np.column_stack([normals, np.zeros(len(normals))]).T).T
    plot_contact_forces(axes_b, MM * contacts_W[:, :2], normals_W[:, :2], label="contacts (estimator)",
                        quiver_options=dict(scale=15, width=0.006))
    tips = _fingertips_at(handles, states[:, held])
    radius = hand_arm.parameters.hand.finger.link_radius
    for tip, digit in zip(tips, handles.digits):
        axes_b.add_patch(Circle(MM * tip[:2], MM * radius, fill=False,
                                color=THUMB_COLOR if digit == "thumb" else FINGER_COLOR))
        axes_b.annotate(digit_label(digit), MM * tip[:2], fontsize=9)
    axes_b.set_aspect("equal", adjustable="datalim")
    axes_b.set_xlabel("x (mm)")
    axes_b.set_ylabel("y (mm)")
    axes_b.set_title(f"(B) detail{' (held)' if held > until else ''}, $\\epsilon_S$ = {result.measures.epsilon:.3g}")
    tip_handles = [Line2D([], [], color="k", marker=r"$\rightarrow$", markersize=14, linestyle="none",
                          label="inward normals (contact forces)"),
                   Line2D([], [], color=THUMB_COLOR, marker="o", fillstyle="none", markersize=10, linestyle="none",
                          label="thumb tip"),
                   Line2D([], [], color=FINGER_COLOR, marker="o", fillstyle="none", markersize=10, linestyle="none",
                          label="finger tips")]
    drawn, _ = axes_b.get_legend_handles_labels()
    axes_b.legend(handles=drawn + tip_handles, loc="best", fontsize=8)
    # (C) arm angles over time.
    axes_c = figure.add_subplot(1, 3, 3)
    names = ("waist", "shoulder", "elbow", "wrist")
    # Grasp formation and a little of what follows.
    shown = times <= formation.formation_time + 0.5
    for j, name in enumerate(names):
        axes_c.plot(times[shown], np.degrees(states[hand_arm.arm_position_indices[j]][shown]), label=name)
    plot_events(axes_c, _formation_events(result))
    axes_c.set_xlabel("t (s)")
    axes_c.set_ylabel("arm joint angle (deg)")
    axes_c.set_title("(C) arm angles during grasp formation")
    axes_c.legend(loc="best", fontsize=8)
    return figure


def _perturbation_start(result):
    """s, when the perturbations of ``result``'s hold test began; None when they did not (no
    hold test)."""
    return None if result.hold is None else result.hold.perturbation_start_time


def _held_sample(result, times) -> tuple:
    """(index of the formed grasp, index of the held grasp) in the plant-state log: the held
    grasp is the end of the gravity hold (before the perturbations), or the formed one when the
    hold was not run."""
    until = max(0, min(int(np.searchsorted(times, result.formation.formation_time, side="right")) - 1, len(times) - 1))
    held = until
    started = _perturbation_start(result)
    if started is not None:
        held = max(until, int(np.searchsorted(times, started, side="left")) - 1)
    return until, held


def _object_surface(obj, X_WO, samples: int = 36):
    """World points (samples, samples // 2, 3) of the object's surface on a grid of contact
    coordinates (through the object interface: any solid)."""
    theta = np.linspace(0.0, 2.0 * np.pi, samples)
    phi = np.linspace(-0.5 * np.pi + 1e-3, 0.5 * np.pi - 1e-3, samples // 2)
    grid = np.stack(np.meshgrid(theta, phi, indexing="ij"), axis=-1)
    points = obj.contact_point(grid.reshape(-1, 2))
    return X_WO.multiply(points.T).T.reshape(samples, samples // 2, 3)


def _draw_solid(axes, obj, X_WO, color="tab:green", scale: float = 1.0):
    """The object: its flat facets as polygons (their vertex loops) with their edges, and its
    curved surface (the facets without a vertex loop) as a grid of contact points; lengths
    times ``scale`` (``MM``: in millimetres)."""
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    loops = []
    for face in range(obj.num_faces):
        loop = obj.face_outline(face)
        if len(loop) >= 3:
            loops.append(scale * X_WO.multiply(np.asarray(loop, float).T).T)
    if loops:
        axes.add_collection3d(Poly3DCollection(loops, facecolor=color, edgecolor="darkgreen", linewidths=0.8,
                                               alpha=0.3))
    samples = 36
    theta = np.linspace(0.0, 2.0 * np.pi, samples)
    phi = np.linspace(-0.5 * np.pi + 1e-3, 0.5 * np.pi - 1e-3, samples // 2)
    grid = np.stack(np.meshgrid(theta, phi, indexing="ij"), axis=-1).reshape(-1, 2)
    curved = np.array([len(obj.face_outline(int(face))) < 3 for face in obj.face_index(grid)])
    if curved.any():
        surface = scale * X_WO.multiply(obj.contact_point(grid).T).T
        surface[~curved] = np.nan
        surface = surface.reshape(samples, samples // 2, 3)
        axes.plot_surface(surface[..., 0], surface[..., 1], surface[..., 2], color=color, alpha=0.3,
                          linewidth=0, shade=False)


def _equal_3d(axes, points, margin: float = 0.01):
    """Equal scales on the three axes of ``axes`` round ``points`` (k, 3)."""
    points = np.asarray(points, float).reshape(-1, 3)
    points = points[np.all(np.isfinite(points), axis=1)]
    if len(points) == 0:
        return
    centre = 0.5 * (points.min(axis=0) + points.max(axis=0))
    half = 0.5 * float(np.max(points.max(axis=0) - points.min(axis=0))) + margin
    axes.set_xlim(centre[0] - half, centre[0] + half)
    axes.set_ylim(centre[1] - half, centre[1] + half)
    axes.set_zlim(centre[2] - half, centre[2] + half)
    axes.set_box_aspect((1.0, 1.0, 1.0))


def figure_spatial_grasp(result):
    """The grasp in the loop of a solid: (A) the hand, the arm and the object when the grasp
    is formed (the start dotted); (B) a detail of the held grasp: the object, the estimator's
    contacts and their inward normals, the fingertips; (C) the activations A_FC and A_MC of
    the Luce composition (Eq 34-35) and (D) the behaviours' errors epsilon_FC (Eq 17) and
    epsilon_MC (Eq 26) during grasp formation."""
    from matplotlib.figure import Figure

    handles, formation = result.handles, result.formation
    obj = handles.object
    times, states = result.logs["plant_state"]
    hand_arm = handles.hand_arm
    until, held = _held_sample(result, times)

    X_WO_at = _object_pose_at(handles, states)

    from matplotlib.lines import Line2D

    figure = Figure(figsize=(16.0, 9.0), layout="constrained")
    figure.suptitle(f"{obj.display_name}, {result.num_contacts} fingers "
                    f"({', '.join(digit_label(d) for d in result.digits)}): "
                    f"{'converged' if formation.converged else 'not converged'} in {formation.steps} steps, "
                    f"exact $\\epsilon_S$ {result.measures.epsilon_measured:.3g}"
                    + (f", held: {'yes' if result.hold.held else 'no'}" if _perturbation_start(result) is not None
                       else ""), fontsize=13)
    # (A) hand, arm and object.
    axes_a = figure.add_subplot(2, 2, 1, projection="3d")
    drawn = _plot_postures(axes_a, hand_arm, [states[:20, 0], states[:20, until]], handles.digits, (":", "-"),
                           (0, 1, 2))
    _draw_solid(axes_a, obj, X_WO_at(until), scale=MM)
    _equal_3d(axes_a, np.vstack(drawn), margin=10.0)
    axes_a.set_xlabel("x (mm)")
    axes_a.set_ylabel("y (mm)")
    axes_a.set_zlabel("z (mm)")
    _posture_legend(axes_a, loc="upper left",
                    extra=[Line2D([], [], color="tab:green", alpha=0.5, linewidth=6, label="object")])
    axes_a.set_title("(A) hand, arm and object (start dotted, formed solid)")
    # (B) detail of the held grasp.
    axes_b = figure.add_subplot(2, 2, 2, projection="3d")
    X_WO = X_WO_at(held)
    _draw_solid(axes_b, obj, X_WO, scale=MM)
    psi = result.contact_coordinates(result.logs["psi"][1][:, min(until, result.logs["psi"][1].shape[1] - 1)])
    contacts_W = MM * X_WO.multiply(obj.contact_point(psi).T).T
    normals_W = X_WO.rotation().multiply(obj.inward_normal(psi).T).T
    surface = MM * _object_surface(obj, X_WO).reshape(-1, 3)
    length = 0.5 * float(np.ptp(surface, axis=0).max())
    plot_spatial_contact_forces(axes_b, contacts_W, normals_W, length, label="contacts (estimator)", size=25)
    tips = MM * _fingertips_at(handles, states[:, held])
    for tip, digit in zip(tips, handles.digits):
        axes_b.scatter(*tip, color=THUMB_COLOR if digit == "thumb" else FINGER_COLOR, s=60)
        axes_b.text(*tip, f" {digit_label(digit)}", fontsize=9)
    _equal_3d(axes_b, np.vstack([surface, tips]), margin=10.0)
    axes_b.set_xlabel("x (mm)")
    axes_b.set_ylabel("y (mm)")
    axes_b.set_zlabel("z (mm)")
    axes_b.set_title(f"(B) detail{' (held)' if held > until else ''}: faces "
                     f"{', '.join(str(int(f)) for f in obj.face_index(psi))}")
    drawn_b, _ = axes_b.get_legend_handles_labels()
    axes_b.legend(handles=drawn_b + [
        Line2D([], [], color="k", marker=r"$\rightarrow$", markersize=14, linestyle="none",
               label="inward normals (contact forces)"),
        Line2D([], [], color=THUMB_COLOR, marker="o", linestyle="none", label="thumb tip"),
        Line2D([], [], color=FINGER_COLOR, marker="o", linestyle="none", label="finger tips"),
        Line2D([], [], color="tab:green", alpha=0.5, linewidth=6, label="object")], loc="upper left", fontsize=8)
    # (C) activations and (D) errors over grasp formation.
    events = _formation_events(result)
    activation_times, activations = result.logs["activations"]
    shown = activation_times <= result.formation.formation_time + 1e-9
    plot_activation_profile(figure.add_subplot(2, 2, 3), activation_times[shown], activations[0][shown],
                            activations[1][shown], labels=(r"$A_{FC}$ (force closure)", r"$A_{MC}$ (moment closure)"),
                            events=events, xlabel="t (s)", title="(C) behaviour activations (Luce's rule)")
    error_times, error_fc = result.logs["error_fc"]
    _, error_mc = result.logs["error_mc"]
    shown = error_times <= result.formation.formation_time + 1e-9
    plot_closure_errors(figure.add_subplot(2, 2, 4), error_times[shown], error_fc[0][shown], error_mc[0][shown],
                        floor=1e-12, labels=(r"$\epsilon_{FC}$ (Eq 17)", r"$\epsilon_{MC}$ (Eq 26)"),
                        moment_linestyle="--", events=events, xlabel="t (s)", ylabel="error",
                        title="(D) force- and moment-closure errors")
    return figure
