"""Scenarios of the hand/arm: the inclined plane of Fig 12-13.

Fig 12-13: the hand moves along x expecting a plane parallel to the y-z
plane (its fingertips preshaped on such a plane, each near its
max-manipulability region); it meets a plane inclined at 45 deg, all four
fingertips comply onto it, and the manipulability reflex re-postures the arm
with the fingertips held where they touch. The paper observes that the
observed plane is brought into registration with the model plane.

Two measures of the hand-plane relation are reported. The palm-plane angle
compares the palm's approach axis x_H with the plane's normal (0: the palm
faces the plane, as it faced the expected plane the preshape was made on;
``palm_plane_pitch`` is its signed form in the palm's x_H-z_H plane). The
registration angle compares the plane with the hand's model plane
(:func:`~drake_grasp.hand.reflex.model_plane`), the plane through the
digits' max-manipulability points, where the reflex's objective M_sys is
largest: for this hand that plane is tilted from the palm by
``model_plane.tilt`` (about 30 deg, from where the fingers and the thumb are
mounted on the palm), so registration with it is not a palm-plane angle of 0.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Optional

import numpy as np

from drake_grasp.hand.parameters import FINGER_NAMES, HandArmParameters, default_parameters
from drake_grasp.hand.plant import add_hand_arm, add_visualization, make_hand_arm_plant
from drake_grasp.hand.reflex import ModelPlane, ReflexCore, ReflexParameters, load_models, model_plane, plane_pitch_in_palm, preshape
from drake_grasp.hand.hand_systems import ManipulabilityReflex, ReflexStatus

__all__ = [
    "DEFAULT_ARM_POSTURE",
    "INCLINED_PLANE_REFLEX",
    "InclinedPlaneResult",
    "run_inclined_plane",
]

#: Arm posture before the encounter (waist, shoulder, elbow, wrist), rad:
#: elbow up, the palm's approach axis x_H along world +x.
DEFAULT_ARM_POSTURE = (0.0, -0.5, 1.0, -0.5)

#: The reflex of the inclined-plane scenario. The scene is symmetric about
#: the arm's vertical plane and the plane is inclined about the world y
#: axis, as in the (planar) Fig 13: the waist is held. With the waist free
#: (``--all-arm-joints``) the maximum breaks the symmetry a little (waist
#: +-0.03 rad, M_sys 0.07 % higher, the palm-plane angle 7.9 instead of 7.7
#: deg); the scalar normalized gain then stalls on the sideways ridge at
#: 39 deg, the curvature-normalized one does not.
INCLINED_PLANE_REFLEX = ReflexParameters(active_arm_joints=(False, True, True, True))


@dataclass
class InclinedPlaneResult:
    """What the inclined-plane run (Fig 12-13) measured.

    Attributes:
        angle: rad, the plane's inclination from the expected (y-z) plane.
        plane_point, plane_normal: the plane (normal towards the hand).
        targets: (n, 3) fingertip contacts on the plane (world), m.
        times: (k,) s; postures: (k, 20) q of the hand/arm.
        manipulability: (k, 1 + n) M_sys and the m_i over time.
        fingertip_drift: m, the largest distance between a fingertip and its
            contact over the run.
        m_sys_before, m_sys_after: M_sys at the first and last posture.
        palm_plane_angle_before, palm_plane_angle_after: rad, angle between
            the palm (the plane normal to x_H) and the contacted plane.
        steps: reflex steps taken; settled: whether the reflex settled.
        fingertips_in_hand: (k, n, 3) contacts in the palm frame (Fig 12).
        model_plane: the hand's model plane (in the palm frame).
        palm_plane_pitch_before, palm_plane_pitch_after: rad, the direction
            into the plane in the palm frame, from x_H towards z_H
            (:func:`~drake_grasp.hand.reflex.plane_pitch_in_palm`; its size
            is the palm-plane angle when the plane's normal lies in the
            palm's x_H-z_H plane).
    """

    angle: float
    plane_point: np.ndarray
    plane_normal: np.ndarray
    targets: np.ndarray
    times: np.ndarray
    postures: np.ndarray
    manipulability: np.ndarray
    fingertip_drift: float
    m_sys_before: float
    m_sys_after: float
    palm_plane_angle_before: float
    palm_plane_angle_after: float
    steps: int
    settled: bool
    fingertips_in_hand: np.ndarray
    digits: tuple = FINGER_NAMES
    html: Optional[str] = None
    hand_arm: object = field(default=None, repr=False)
    model_plane: Optional[ModelPlane] = None
    palm_plane_pitch_before: float = math.nan
    palm_plane_pitch_after: float = math.nan

    @property
    def registration_angle_before(self) -> float:
        """rad, the plane's pitch in the palm frame less the model plane's
        tilt: 0 in registration with the hand's model plane."""
        return self.palm_plane_pitch_before - self.model_plane.tilt

    @property
    def registration_angle_after(self) -> float:
        """rad, as :attr:`registration_angle_before`, at the last posture."""
        return self.palm_plane_pitch_after - self.model_plane.tilt

    def to_dict(self) -> dict:
        return {
            "scenario": "inclined_plane",
            "plane_angle_deg": math.degrees(self.angle),
            "digits": list(self.digits),
            "steps": int(self.steps),
            "settled": bool(self.settled),
            "fingertip_drift_mm": 1000.0 * self.fingertip_drift,
            "m_sys_before": self.m_sys_before,
            "m_sys_after": self.m_sys_after,
            "m_i_before": self.manipulability[0, 1:].tolist(),
            "m_i_after": self.manipulability[-1, 1:].tolist(),
            "palm_plane_angle_before_deg": math.degrees(self.palm_plane_angle_before),
            "palm_plane_angle_after_deg": math.degrees(self.palm_plane_angle_after),
            "palm_plane_pitch_before_deg": math.degrees(self.palm_plane_pitch_before),
            "palm_plane_pitch_after_deg": math.degrees(self.palm_plane_pitch_after),
            "model_plane_tilt_deg": math.degrees(self.model_plane.tilt),
            "m_sys_model_plane": self.model_plane.m_sys,
            "registration_angle_before_deg": math.degrees(self.registration_angle_before),
            "registration_angle_after_deg": math.degrees(self.registration_angle_after),
            "arm_before": self.postures[0, :4].tolist(),
            "arm_after": self.postures[-1, :4].tolist(),
            "simulated_time": float(self.times[-1]),
        }


def _palm_rotation(hand_arm, context) -> np.ndarray:
    X_WH = hand_arm.plant.CalcRelativeTransform(context, hand_arm.plant.world_frame(), hand_arm.palm_frame())
    return X_WH.rotation().matrix()


def _palm_plane_angle(hand_arm, context, normal) -> float:
    approach = _palm_rotation(hand_arm, context)[:, 0]
    return float(math.acos(min(1.0, abs(float(approach @ normal)))))


def run_inclined_plane(angle: float = math.radians(45.0), parameters: Optional[HandArmParameters] = None,
                       reflex: Optional[ReflexParameters] = None, arm_posture=DEFAULT_ARM_POSTURE,
                       max_duration: float = 60.0, meshcat=None, record_html: bool = False
                       ) -> InclinedPlaneResult:
    """The Fig 12-13 experiment, run as a Diagram with Drake's Simulator.

    Args:
        angle: rad, inclination of the plane about the world y axis.
        parameters: hand/arm parameters (the committed models use the
            defaults).
        reflex: reflex gains (default :data:`INCLINED_PLANE_REFLEX`).
        arm_posture: (4,) arm joints before the encounter, rad.
        max_duration: s of simulated time at most.
        meshcat: an optional ``pydrake.geometry.Meshcat`` to draw in.
        record_html: record the run and return ``Meshcat.StaticHtml()``.
    """
    from pydrake.geometry import Box, SceneGraph
    from pydrake.math import RigidTransform, RotationMatrix
    from pydrake.multibody.plant import MultibodyPlant
    from pydrake.systems.analysis import Simulator
    from pydrake.systems.framework import DiagramBuilder, EventStatus
    from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput
    from pydrake.systems.rendering import MultibodyPositionToGeometryPose

    parameters = parameters or default_parameters()
    reflex = reflex or INCLINED_PLANE_REFLEX
    digits = FINGER_NAMES
    builder = DiagramBuilder()
    scene_graph = builder.AddNamedSystem("scene_graph", SceneGraph())
    plant = MultibodyPlant(0.0)
    plant.RegisterAsSourceForSceneGraph(scene_graph)
    arm, hand = add_hand_arm(plant, parameters=parameters)

    plane_thickness = 0.01
    # A kinematic plant of its own (the same models, so the same q) holds
    # the reflex's queries; ``plant`` only draws.
    probe = make_hand_arm_plant(parameters)
    models = load_models(probe)
    core = ReflexCore(probe, models, digits, reflex)
    d, p_H, _ = preshape(probe, models, digits)
    q = np.zeros(probe.plant.num_positions())
    q[probe.arm_position_indices] = arm_posture
    probe.plant.SetPositions(core.context, q)
    X_WH = probe.plant.CalcRelativeTransform(core.context, probe.plant.world_frame(), probe.palm_frame())
    p_W_preshape = X_WH.multiply(p_H.T).T
    approach = X_WH.rotation().matrix()[:, 0]
    # The plane: inclined about world y; the hand stops when the centroid of
    # the preshaped fingertips reaches it; each fingertip complies along
    # the approach axis onto the plane.
    normal = np.array([-math.cos(angle), 0.0, math.sin(angle)])
    plane_point = p_W_preshape.mean(axis=0)
    travel = ((plane_point - p_W_preshape) @ normal) / (approach @ normal)
    targets = p_W_preshape + travel[:, None] * approach[None, :]
    q_initial, residual = core.solve_fingers(q, targets)
    if residual > 1e-6:
        raise ValueError(f"the inclined plane at {math.degrees(angle):.1f} deg is out of the fingers' reach")

    R_WP = RotationMatrix.MakeFromOneVector(normal, 2)
    X_WP = RigidTransform(R_WP, plane_point - (plane_thickness / 2 + 1e-4) * normal)
    plant.RegisterVisualGeometry(plant.world_body(), X_WP, Box(0.4, 0.4, plane_thickness), "inclined_plane",
                                 np.array([0.6, 0.8, 0.6, 0.5]))
    plant.Finalize()

    system = builder.AddSystem(ManipulabilityReflex(probe, models, digits, q_initial, reflex))
    source = builder.AddNamedSystem("fingertip_targets", ConstantVectorSource(targets.reshape(-1)))
    builder.Connect(source.get_output_port(), system.GetInputPort("fingertip_targets"))
    to_pose = builder.AddNamedSystem("posture_to_geometry", MultibodyPositionToGeometryPose(plant))
    builder.Connect(system.GetOutputPort("posture"), to_pose.get_input_port())
    builder.Connect(to_pose.get_output_port(), scene_graph.get_source_pose_port(plant.get_source_id()))
    posture_log = LogVectorOutput(system.GetOutputPort("posture"), builder, reflex.period)
    manipulability_log = LogVectorOutput(system.GetOutputPort("manipulability"), builder, reflex.period)
    visualizer = None
    if meshcat is not None:
        visualizer = add_visualization(builder, scene_graph, meshcat)
    diagram = builder.Build()
    diagram.set_name("manipulability_reflex_inclined_plane")

    simulator = Simulator(diagram)
    root = simulator.get_mutable_context()
    status_port = system.GetOutputPort("status")

    def monitor(context):
        if ReflexStatus(status_port.Eval(system.GetMyContextFromRoot(context))).settled:
            return EventStatus.ReachedTermination(system, "settled")
        return EventStatus.Succeeded()

    simulator.set_monitor(monitor)
    if visualizer is not None and record_html:
        visualizer.StartRecording()
    simulator.Initialize()
    simulator.AdvanceTo(max_duration)
    # One more log sample of the final state.
    diagram.ForcedPublish(root)
    html = None
    if visualizer is not None and record_html:
        visualizer.StopRecording()
        visualizer.PublishRecording()
        html = meshcat.StaticHtml()

    log = posture_log.FindLog(root)
    times, postures = log.sample_times(), log.data().T
    manipulability = manipulability_log.FindLog(root).data().T
    status = ReflexStatus(status_port.Eval(system.GetMyContextFromRoot(root)))

    drift = 0.0
    in_hand = np.zeros((len(postures), len(digits), 3))
    context = probe.plant.CreateDefaultContext()
    for k, q_k in enumerate(postures):
        probe.plant.SetPositions(context, q_k)
        drift = max(drift, float(np.max(np.linalg.norm(probe.fingertip_positions(context, digits) - targets, axis=1))))
        X_HW = probe.plant.CalcRelativeTransform(context, probe.palm_frame(), probe.plant.world_frame())
        in_hand[k] = X_HW.multiply(targets.T).T
    probe.plant.SetPositions(context, postures[0])
    angle_before = _palm_plane_angle(probe, context, normal)
    pitch_before = plane_pitch_in_palm(_palm_rotation(probe, context), normal)
    probe.plant.SetPositions(context, postures[-1])
    angle_after = _palm_plane_angle(probe, context, normal)
    pitch_after = plane_pitch_in_palm(_palm_rotation(probe, context), normal)
    return InclinedPlaneResult(
        angle=angle, plane_point=plane_point, plane_normal=normal, targets=targets, times=times,
        postures=postures, manipulability=manipulability, fingertip_drift=drift,
        m_sys_before=float(manipulability[0, 0]), m_sys_after=float(manipulability[-1, 0]),
        palm_plane_angle_before=angle_before, palm_plane_angle_after=angle_after,
        steps=int(status.steps), settled=bool(status.settled), fingertips_in_hand=in_hand, digits=digits,
        html=html, hand_arm=probe, model_plane=model_plane(parameters, models, digits),
        palm_plane_pitch_before=pitch_before, palm_plane_pitch_after=pitch_after)
