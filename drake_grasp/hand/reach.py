"""Whether the hand reaches a relocation the regrasp supervisor considers: :class:`FingertipReach`.

The regrasp supervisor (:mod:`drake_grasp.model.regrasp`) knows the object, not the hand. In the hand's
loop a relocation the facet model prefers can ask a finger to slide a quarter turn round the
object, where it cannot follow with the arm where it is: the fingertip lags its target, pushes
the object away and the grasp is lost. :class:`FingertipReach` is the hand's ``admissible``
predicate of :meth:`~drake_grasp.model.regrasp.RegraspSupervisor.decide`: it solves the fingers'
inverse kinematics (:meth:`~drake_grasp.hand.reflex.ReflexCore.solve_each_finger`, the
Appendix C Jacobians of Eq 53 / 55 from the max-manipulability model's start, as the reflex
solves them at every control period) for the moved fingertips' targets at waypoints of their way
(:func:`~drake_grasp.hand.contact_geometry.relocation_waypoint`, the way
:class:`~drake_grasp.hand.hand_systems.FingertipTargets` moves them, the end included), and refuses a
relocation whose targets any moved fingertip misses by more than a tolerance.

The arm is held at the posture the reflex commands when the supervisor decides. The reflex moves
it by at most ``GraspParameters.reflex_max_step`` per control period while it climbs M_sys
(Eq 40-42), not to chase the targets: over a relocation (``relocation_time``, 0.6 s) the fingers
must follow their targets from about where the arm is. A relocation reachable only after the arm
has moved is one the fingers cannot track on the way.
"""

from __future__ import annotations

import numpy as np
from drake_grasp.hand.contact_geometry import contact_coordinates, fingertip_centres, relocation_waypoint

__all__ = ["FingertipReach"]


class FingertipReach:
    """The hand's reach of the fingertip targets of a candidate relocation (see the module docstring).

    A callable ``reach(psi, relocation, u) -> bool`` for
    :class:`~drake_grasp.systems.behaviour_systems.RegraspSupervisorSystem` (its ``reach``): ``u`` is its
    ``reach_input``, the reflex's posture (the 20 joints of ``core.hand_arm``) and the plant's
    state (where the object is).

    Args:
        core: a :class:`~drake_grasp.hand.reflex.ReflexCore` of the engaged digits (its own
            context: not the reflex system's).
        plant, object_body: the loop's plant (float, finalized) and the object's body in it.
        obj: the object.
        tip_radius: m, scalar or (n,); standoff, contact_height, lift_height: m (those of
            :class:`~drake_grasp.hand.hand_systems.FingertipTargets`).
        tolerance: m, the largest fingertip miss of a reachable relocation.
        waypoints: shares of the way (0, 1] at which the targets are checked (1: the end).
    """

    def __init__(self, core, plant, object_body, obj, tip_radius, standoff: float, contact_height: float,
                 lift_height: float, tolerance: float, waypoints):
        self.core = core
        self.plant, self.object_body = plant, object_body
        self._context = plant.CreateDefaultContext()
        self.object = obj
        self.tip_radius = tip_radius
        self.standoff, self.contact_height, self.lift_height = float(standoff), float(contact_height), float(lift_height)
        self.num_q = core.hand_arm.plant.num_positions()
        self.input_size = self.num_q + plant.num_multibody_states()
        self.tolerance = float(tolerance)
        self.waypoints = tuple(float(share) for share in waypoints)

    def misses(self, psi, relocation, inputs) -> np.ndarray:
        """(waypoints, k) how far each moved fingertip's target lies beyond the fingers' reach at each
        waypoint, m (the fingertip IK's residual, the arm held)."""
        obj = self.object
        inputs = np.asarray(inputs, float)
        q = inputs[:self.num_q]
        self.plant.SetPositionsAndVelocities(self._context, inputs[self.num_q:])
        X_WO = self.plant.EvalBodyPoseInWorld(self._context, self.object_body)
        R_OW = X_WO.rotation().inverse().matrix()
        n = len(relocation.psi)
        start, end = (contact_coordinates(obj, np.asarray(x, float).reshape(-1), n) for x in (psi, relocation.psi))
        kinds = np.zeros(n)
        for contact, kind in zip(relocation.contacts, relocation.kinds):
            kinds[contact] = 1.0 if kind == "slide" else 2.0
        centres = fingertip_centres(obj, end, self.tip_radius, self.standoff)
        moved = list(relocation.contacts)
        out = np.empty((len(self.waypoints), len(moved)))
        for row, share in enumerate(self.waypoints):
            way = relocation_waypoint(obj, centres, start, end, kinds, share, self.tip_radius, self.standoff,
                                      self.lift_height, R_OW)
            world = X_WO.multiply(obj.in_space(way, self.contact_height).T).T
            _, residuals = self.core.solve_each_finger(q, world)
            out[row] = residuals[moved]
        return out

    def __call__(self, psi, relocation, inputs) -> bool:
        """Whether every moved fingertip reaches its targets along the way within :attr:`tolerance`."""
        return bool(self.misses(psi, relocation, inputs).max() <= self.tolerance)
