"""What decides whether a grasp in the loop holds a solid: the pads' torsional friction (soft
fingers), the Ferrari--Canny quality with it, and the smallest residual of the grasp's facets.

* :func:`pad_patches` -- the hydroelastic pressure patch of each fingertip pad on the object
  (Drake's ``ContactResults``): its net force, its normal, the moment it transmits about the
  normal (torsion) and the largest torsional friction its pressure allows,
  ``mu sum_i p_i A_i |rho_i|`` over the patch's polygons (``rho_i`` the polygon centroid's
  offset from the patch centroid in the patch plane). Their ratio to the normal force is the
  pad's *torsion coefficient* ``gamma`` (m), the soft-finger contact's ``|tau| <= gamma f_n``.
* :func:`soft_finger_quality` -- the Ferrari--Canny L1 quality
  (:func:`drake_grasp.model.evaluation.ferrari_canny_quality`) of soft-finger contacts: the
  polyhedral Coulomb cones of :func:`drake_grasp.model.evaluation.primitive_contact_wrenches`,
  each edge with a torsion ``+- gamma n`` about the contact normal (friction and torsion
  limited independently, the linear soft-finger model). Two point contacts with friction
  cannot resist a torque about the line through them (quality 0); two soft fingers can,
  as far as their torsion coefficients allow.
* :func:`facet_set_residual` -- the smallest ``epsilon_S`` (Eq 10, exact wrench Eq 6) any
  contacts on the given flat facets reach, a convex quadratic program over the contact points
  within their facets' polygons (Drake's ``MathematicalProgram``): where a grasp has no null
  space, how far its facets are from one.

Wrenches are those of the rest of the package (docs/design.md): unit inward normal forces,
moments ``(r x f) / L``.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from drake_grasp.model.evaluation import DEFAULT_CONE_EDGES, ferrari_canny_quality, primitive_contact_wrenches
from drake_grasp.base.wrench import contact_wrench

__all__ = [
    "PadPatches",
    "facet_set_residual",
    "pad_patches",
    "soft_finger_quality",
    "torsion_use",
]


class PadPatches(NamedTuple):
    """The pressure patches of the fingertip pads on the object, one row per fingertip (zero
    where a pad does not touch it), world frame.

    Attributes:
        force: (n, 3) N, the force each pad applies on the object.
        normal_force: (n,) N, its component along the patch normal (into the object).
        torsion: (n,) N m, the moment the pad transmits about the patch normal.
        capacity: (n,) N m, the largest torsional friction the patch's pressure allows,
            ``mu sum_i p_i A_i |rho_i|``.
        area: (n,) m^2, of the patch.
    """

    force: np.ndarray
    normal_force: np.ndarray
    torsion: np.ndarray
    capacity: np.ndarray
    area: np.ndarray

    @property
    def torsion_coefficients(self) -> np.ndarray:
        """(n,) m: ``gamma = capacity / normal force`` (0 where a pad does not press)."""
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(self.normal_force > 0, self.capacity / self.normal_force, 0.0)


def pad_patches(plant, plant_context, object_body, tip_bodies, friction: float) -> PadPatches:
    """The hydroelastic patches between each fingertip pad (``tip_bodies``, in contact order)
    and ``object_body``, from the plant's contact results (see :class:`PadPatches`)."""
    results = plant.get_contact_results_output_port().Eval(plant_context)
    n = len(tip_bodies)
    force, normal_force, torsion, capacity, area = (np.zeros((n, 3)), np.zeros(n), np.zeros(n), np.zeros(n),
                                                     np.zeros(n))
    if results.num_hydroelastic_contacts() == 0:
        return PadPatches(force, normal_force, torsion, capacity, area)
    row_of = {body.index(): k for k, body in enumerate(tip_bodies)}
    target = object_body.index()
    inspector = plant.get_geometry_query_input_port().Eval(plant_context).inspector()
    centre_of_object = plant.EvalBodyPoseInWorld(plant_context, object_body).multiply(object_body.default_com())
    for i in range(results.num_hydroelastic_contacts()):
        info = results.hydroelastic_contact_info(i)
        surface = info.contact_surface()
        body_m = plant.GetBodyFromFrameId(inspector.GetFrameId(surface.id_M())).index()
        body_n = plant.GetBodyFromFrameId(inspector.GetFrameId(surface.id_N())).index()
        if body_m == target and body_n in row_of:
            k, sign = row_of[body_n], 1.0  # F_Ac_W acts on M, the object
        elif body_n == target and body_m in row_of:
            k, sign = row_of[body_m], -1.0
        else:
            continue
        faces = range(surface.num_faces())
        areas = np.array([surface.area(f) for f in faces])
        centroids = np.array([surface.centroid(f) for f in faces])
        normals = np.array([surface.face_normal(f) for f in faces])
        field = surface.tri_e_MN() if surface.is_triangle() else surface.poly_e_MN()
        pressures = np.array([field.EvaluateCartesian(f, centroids[f]) for f in faces])
        centre = surface.centroid()
        normal = (areas[:, None] * normals).sum(axis=0)
        normal /= np.linalg.norm(normal)
        if normal @ (centre_of_object - centre) < 0:
            normal = -normal  # into the object
        offsets = centroids - centre
        offsets -= np.outer(offsets @ normal, normal)
        spatial = info.F_Ac_W()
        on_object = sign * spatial.translational()
        force[k] += on_object
        normal_force[k] += on_object @ normal
        torsion[k] += abs(float(spatial.rotational() @ normal))
        capacity[k] += friction * float(np.sum(pressures * areas * np.linalg.norm(offsets, axis=1)))
        area[k] += float(areas.sum())
    return PadPatches(force, normal_force, torsion, capacity, area)


def torsion_use(patches: PadPatches) -> np.ndarray:
    """(n,) ``|tau| / capacity`` of each pad (1: at the edge of its torsional friction; inf for
    a torsion without pressure, 0 without either)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(patches.capacity > 0, patches.torsion / patches.capacity,
                        np.where(patches.torsion > 0, np.inf, 0.0))


def soft_finger_quality(points, normals, centroid, moment_arm, friction: float, torsion_coefficients,
                        edges: int = DEFAULT_CONE_EDGES) -> float:
    """Ferrari--Canny L1 quality of soft-finger contacts (see the module docstring).

    Args:
        points: (n, 3) contact points, object frame.
        normals: (n, 3) unit inward normals.
        centroid: (3,) the volume centroid (the origin of the moments).
        moment_arm: the normalization ``L``.
        friction: Coulomb ``mu``.
        torsion_coefficients: (n,) ``gamma`` of each contact, m (0: a point contact).
        edges: edges of each friction cone.
    """
    normals = np.asarray(normals, float)
    primitive = primitive_contact_wrenches(points, normals, centroid, moment_arm, friction, edges)
    per_contact = primitive.shape[0] // len(normals)
    torsion = (np.asarray(torsion_coefficients, float)[:, None] * normals / moment_arm)
    torsion = np.repeat(torsion, per_contact, axis=0)  # (n e, 3): one per cone edge (unit normal force)
    soft = np.concatenate([primitive + np.pad(torsion, ((0, 0), (3, 0))),
                           primitive - np.pad(torsion, ((0, 0), (3, 0)))])
    return ferrari_canny_quality(soft)


def facet_set_residual(obj, faces, task_wrench=None) -> float:
    """The smallest ``epsilon_S`` (Eq 10 with the exact wrench, Eq 6) of contacts on the flat
    facets ``faces`` (one per contact; a facet may repeat), each contact anywhere on its facet's
    polygon (:meth:`~drake_grasp.geometry.convex_object.ConvexObject.face_outline`).

    On a flat facet the wrench is affine in the contact point, ``w_k = w_k(v) + J_k r_k`` in
    the facet-plane coordinates ``r_k`` from a vertex ``v``, so ``epsilon_S`` is a convex
    quadratic in ``r`` and the polygons are linear constraints: a quadratic program, solved
    with Drake's ``MathematicalProgram``. NaN when a facet is curved (no vertex loop: the
    sphere, the side and the caps of a cylinder).

    Args:
        obj: a solid (``coordinate_dim == 2``).
        faces: (n,) facet indices.
        task_wrench: (6,) the task bias ``t`` (default zero).
    """
    from pydrake.solvers import MathematicalProgram, Solve

    faces = [int(face) for face in np.ravel(faces)]
    n = len(faces)
    t = np.zeros(obj.wrench_dim) if task_wrench is None else np.asarray(task_wrench, float)
    prog = MathematicalProgram()
    r = prog.NewContinuousVariables(2 * n, "r")
    constant = np.zeros(obj.wrench_dim)
    jacobian = np.zeros((obj.wrench_dim, 2 * n))
    for k, face in enumerate(faces):
        loop = np.asarray(obj.face_outline(face), float)
        if len(loop) < 3:
            return math.nan
        outward = np.cross(loop[1] - loop[0], loop[2] - loop[0])
        outward /= np.linalg.norm(outward)
        u1 = (loop[1] - loop[0]) / np.linalg.norm(loop[1] - loop[0])
        basis = np.stack([u1, np.cross(outward, u1)], axis=1)  # (3, 2) in the facet plane
        wrench = lambda p: np.asarray(contact_wrench(p, -outward, obj.centroid, obj.moment_arm), float)
        origin = wrench(loop[0])
        constant += origin
        jacobian[:, 2 * k:2 * k + 2] = np.stack([wrench(loop[0] + basis[:, a]) - origin for a in range(2)], axis=1)
        # Inside the polygon: left of every edge (counter-clockwise seen from outside).
        inward = np.cross(outward, np.roll(loop, -1, axis=0) - loop)  # (k, 3)
        A = inward @ basis  # inward . (v0 + B r - v_i) >= 0
        prog.AddLinearConstraint(A, (inward * (loop - loop[0])).sum(axis=1), np.full(len(loop), np.inf),
                                 r[2 * k:2 * k + 2])
    A, b = jacobian / n, t - constant / n
    prog.Add2NormSquaredCost(A, b, r)
    result = Solve(prog)
    if not result.is_success():  # pragma: no cover - the polygons are never empty
        raise RuntimeError(f"the facet residual of {obj.name} on facets {faces} failed: {result.get_solution_result()}")
    rho = b - A @ result.GetSolution(r)
    return float(rho @ rho)
