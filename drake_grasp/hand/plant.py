"""The hand/arm in a ``MultibodyPlant``: loading, handles, the kinematic
queries the reflex needs (fingertip positions, finger frames, arm Jacobians),
the arm posture that puts the palm at a pose, and the Meshcat visualizer of
the hand's Diagrams.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Dict, Optional, Sequence

import numpy as np

from drake_grasp.hand.kinematics import DigitKinematics
from drake_grasp.hand.model_files import HAND_ARM_DIRECTIVES_URL, configure_parser
from drake_grasp.hand.parameters import FINGER_NAMES, HandArmParameters, default_parameters

__all__ = ["HandArm", "add_contact_visualization", "add_hand_arm", "add_visualization", "frame_camera",
           "make_hand_arm_plant", "recording_meshcat", "solve_arm_for_palm",
           "ARM_JOINT_NAMES", "DIGIT_JOINT_SUFFIXES"]

ARM_JOINT_NAMES = ("arm_waist", "arm_shoulder", "arm_elbow", "arm_wrist_pitch")
DIGIT_JOINT_SUFFIXES = ("abduction", "flexion_1", "flexion_2", "flexion_3")


@dataclass
class HandArm:
    """Handles of the hand/arm in a finalized plant.

    Attributes:
        plant: the ``MultibodyPlant`` (float).
        arm_instance, hand_instance: model instances.
        arm_position_indices: (4,) indices of the arm joints in q.
        digit_position_indices: digit name -> (4,) indices in q.
        digits: digit name -> :class:`DigitKinematics` (Appendix C).
        parameters: the parameters the models were generated from.
    """

    plant: object
    arm_instance: object
    hand_instance: object
    parameters: HandArmParameters
    arm_position_indices: np.ndarray = field(init=False)
    digit_position_indices: Dict[str, np.ndarray] = field(init=False)
    digits: Dict[str, DigitKinematics] = field(init=False)

    def __post_init__(self):
        plant = self.plant
        self.arm_position_indices = np.array(
            [plant.GetJointByName(name, self.arm_instance).position_start() for name in ARM_JOINT_NAMES]
        )
        self.digit_position_indices = {
            digit: np.array([
                plant.GetJointByName(f"{digit}_{suffix}", self.hand_instance).position_start()
                for suffix in DIGIT_JOINT_SUFFIXES
            ])
            for digit in FINGER_NAMES
        }
        hand = self.parameters.hand
        self.digits = {
            digit: (DigitKinematics.from_thumb_parameters(hand.thumb) if digit == "thumb"
                    else DigitKinematics.from_finger_parameters(hand.finger))
            for digit in FINGER_NAMES
        }

    # Frames ---------------------------------------------------------------
    def base_frame(self, digit: str):
        return self.plant.GetFrameByName(f"{digit}_base", self.hand_instance)

    def tip_frame(self, digit: str):
        return self.plant.GetFrameByName(f"{digit}_tip", self.hand_instance)

    def palm_frame(self):
        return self.plant.GetFrameByName("palm", self.hand_instance)

    @property
    def hand_arm_position_indices(self) -> np.ndarray:
        """(20,) indices: arm joints, then the digits in FINGER_NAMES order."""
        return np.concatenate([self.arm_position_indices] + [self.digit_position_indices[d] for d in FINGER_NAMES])

    # Kinematic queries (float) -------------------------------------------
    def fingertip_positions(self, context, digits: Sequence[str]) -> np.ndarray:
        """(n, 3) fingertip positions p_WT in the world."""
        world = self.plant.world_frame()
        return np.array([
            self.plant.CalcPointsPositions(context, self.tip_frame(d), np.zeros(3), world).ravel() for d in digits
        ])

    def base_pose(self, context, digit: str):
        """X_WF, the pose of a digit's base frame in the world."""
        return self.plant.CalcRelativeTransform(context, self.plant.world_frame(), self.base_frame(digit))

    def points_in_digit_frame(self, context, digit: str, p_W) -> np.ndarray:
        """p_F = X_FW p_W for (3,) or (k, 3) world points."""
        X_WF = self.base_pose(context, digit)
        p_W = np.asarray(p_W, float)
        return (X_WF.inverse().multiply(p_W.T)).T if p_W.ndim == 2 else X_WF.inverse().multiply(p_W)

    def held_point_arm_jacobian(self, context, digit: str, p_W) -> np.ndarray:
        """d p_F / d q_arm for a world point p_W held fixed (3, 4).

        The finger frame F moves with the arm; a point fixed in the world
        moves in F by  d p_F = R_FW ( p_WP x w_WF ... ):

            d p_F / d q_arm = R_FW ( [r]x J_w - J_v ),   r = p_W - p_WFo,

        where (J_w; J_v) is the spatial-velocity Jacobian of F (about its
        origin, in W) with respect to the arm joints. The translational part
        is the arm Jacobian of Eq 41; the rotational part is what the printed
        Eq 41 leaves out (``f_i R_w dX_i/d theta`` moves the finger origin
        only and has the opposite sign, since the fingertip is held and the
        finger frame moves).
        """
        from pydrake.multibody.tree import JacobianWrtVariable

        plant = self.plant
        world = plant.world_frame()
        J_V_WF = plant.CalcJacobianSpatialVelocity(
            context, JacobianWrtVariable.kQDot, self.base_frame(digit), np.zeros(3), world, world
        )[:, self.arm_position_indices]
        J_w, J_v = J_V_WF[:3], J_V_WF[3:]
        X_WF = self.base_pose(context, digit)
        r = np.asarray(p_W, float) - X_WF.translation()
        r_cross = np.array([[0, -r[2], r[1]], [r[2], 0, -r[0]], [-r[1], r[0], 0]])
        return X_WF.rotation().matrix().T @ (r_cross @ J_w - J_v)


def add_hand_arm(plant, parser=None, parameters: Optional[HandArmParameters] = None):
    """Load the hand/arm directives into ``plant`` (not finalized), from the
    models of ``parameters`` (default: the committed ``models/``).

    Returns:
        (arm_instance, hand_instance)
    """
    from pydrake.multibody.parsing import Parser

    parser = configure_parser(parser or Parser(plant), parameters)
    parser.AddModels(url=HAND_ARM_DIRECTIVES_URL)
    return plant.GetModelInstanceByName("arm"), plant.GetModelInstanceByName("hand")


def make_hand_arm_plant(parameters: Optional[HandArmParameters] = None, time_step: float = 0.0) -> HandArm:
    """A finalized plant with only the hand/arm (for kinematics)."""
    from pydrake.multibody.plant import MultibodyPlant

    parameters = parameters or default_parameters()
    plant = MultibodyPlant(time_step)
    arm, hand = add_hand_arm(plant, parameters=parameters)
    plant.Finalize()
    return HandArm(plant, arm, hand, parameters)


def solve_arm_for_palm(hand_arm, context, p_WH, R_WH, q_guess):
    """Arm joints that put the palm frame at (p_WH, R_WH), in least squares
    (4 joints cannot match every pose; orientation is weighted by 0.1 m)."""
    from scipy.optimize import least_squares

    plant = hand_arm.plant
    arm = hand_arm.arm_position_indices
    q = np.array(q_guess, float)
    lower, upper = plant.GetPositionLowerLimits()[arm], plant.GetPositionUpperLimits()[arm]

    def residual(q_arm):
        q[arm] = q_arm
        plant.SetPositions(context, q)
        X = plant.CalcRelativeTransform(context, plant.world_frame(), hand_arm.palm_frame())
        return np.concatenate([X.translation() - p_WH, 0.1 * (X.rotation().matrix() - R_WH).ravel()])

    solution = least_squares(residual, np.clip(q[arm], lower, upper), bounds=(lower, upper))
    q[arm] = solution.x
    plant.SetPositions(context, q)
    return q


def add_visualization(builder, scene_graph, meshcat):
    """A MeshcatVisualizer on ``scene_graph`` (illustration role)."""
    from pydrake.geometry import MeshcatVisualizer, MeshcatVisualizerParams

    params = MeshcatVisualizerParams()
    params.publish_period = 1.0 / 30.0
    return MeshcatVisualizer.AddToBuilder(builder, scene_graph, meshcat, params)


#: N per m of arrow: the contact forces drawn by :func:`add_contact_visualization` (a 2 N grip, 4 cm).
CONTACT_FORCE_SCALE = 50.0


def add_contact_visualization(builder, plant, meshcat, period: float = 1.0 / 30.0):
    """Drake's ``ContactVisualizer`` on ``plant``'s contact results: an arrow per contact force
    (hydroelastic patches and point pairs) in ``meshcat``, :data:`CONTACT_FORCE_SCALE` N per m,
    published (and recorded) every ``period``."""
    from pydrake.multibody.meshcat import ContactVisualizer, ContactVisualizerParams

    params = ContactVisualizerParams()
    params.publish_period = period
    params.newtons_per_meter = CONTACT_FORCE_SCALE
    params.newton_meters_per_meter = CONTACT_FORCE_SCALE / 10.0
    params.force_threshold = 0.05
    return ContactVisualizer.AddToBuilder(builder, plant, meshcat, params)


def recording_meshcat():
    """A ``Meshcat`` to record into (``StaticHtml``): Drake's Meshcat always runs a server, so
    this one listens on localhost only, on an ephemeral port (port 0), and nothing is told to
    open it."""
    import logging

    from pydrake.geometry import Meshcat, MeshcatParams

    logger = logging.getLogger("drake")
    level = logger.level
    logger.setLevel(logging.WARNING)  # no "listening for connections": nobody is meant to connect
    try:
        return Meshcat(MeshcatParams(host="localhost", port=0, show_stats_plot=False))
    finally:
        logger.setLevel(level)


def frame_camera(meshcat, points, direction=(1.0, -1.3, 0.75), margin: float = 1.6, fov_deg: float = 75.0):
    """Point ``meshcat``'s camera at the centre of ``points`` (k, 3) world, m (the palm, the
    fingertips and the object), from ``direction`` (towards the camera, world), far enough for
    a sphere holding them, times ``margin``, to fit in the default camera's field of view
    ``fov_deg`` (Meshcat's is 75 deg)."""
    import math

    points = np.asarray(points, float).reshape(-1, 3)
    target = 0.5 * (points.min(axis=0) + points.max(axis=0))
    radius = max(float(np.max(np.linalg.norm(points - target, axis=1))), 0.02)
    direction = np.asarray(direction, float) / np.linalg.norm(direction)
    distance = margin * radius / math.sin(math.radians(fov_deg) / 2.0)
    meshcat.SetCameraPose(target + distance * direction, target)
    return target, distance
