"""Local stability of the closed loop: the Jacobian of one control step at converged grasps.

One periodic update of the estimator Diagram (``drake_grasp.systems.diagrams``) is
the map ``psi -> F(psi) = psi - K_WC g(psi)`` (Eq 37 with the composite
gradient of Eq 36). For every catalog object and n = 2, 3, 4 contacts:

1. the float estimator (``drake_grasp.estimator.loop.estimate``) runs from a
   seeded random configuration to convergence (``max |Delta psi| < 1e-4``);
2. the Diagram is converted with ``ToAutoDiffXd()``; the integrator's state
   is set to an ``AutoDiffXd`` vector seeded with the identity at the
   converged configuration (and its status to (0, 0), since a converged
   integrator holds); one ``EvalUniquePeriodicDiscreteUpdate`` gives ``F``
   and its Jacobian ``dF/dpsi``;
3. its spectral radius classifies the converged grasp: *stable* (< 1),
   *unstable* (> 1) or *marginal* (= 1 within ``UNIT_TOLERANCE``). The
   eigenvector of the largest eigenvalue is compared with the tangent space
   of the equilibrium set of the dominant behaviour
   (:func:`continuum_tangent`): moment closure on a polygon depends on the
   contacts through ``sum_i r_i`` only, so its equilibria form a continuum
   of dimension n - 1, along which only the force-closure term (weighted
   by ``A_FC``) acts; an eigenvalue at 1 is that continuum;
4. the same Jacobian from ``ToSymbolic()`` (faces fixed by ``reference``;
   not for the circle, whose facet follows the contact) is compared with
   the ``AutoDiffXd`` one.

The converged grasp is where the estimator stopped, not necessarily a fixed
point: ``creep = |F(psi) - psi|`` is reported.

At a fixed point the regulators' slope ``2 (eps - eps*) / (psi - psi*)``
(Eq 22, 28) is a removable 0/0: within the denominator floor it is flat, and
at the exact fixed point ``AutoDiffXd`` differentiates the floored form. The
Jacobian at ``psi*`` is therefore the mean of the ``AutoDiffXd`` (and
symbolic) Jacobians at ``psi* +- eta u`` (``eta = JACOBIAN_OFFSET``, ``u`` a
fixed unit vector): the first-order terms cancel, the error is
``O(eta^2)``, and every difference ``psi_k - psi_k*`` there is far above the
floor (set to 1e-12 rad for the linearization).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from drake_grasp.model.estimation_types import EstimatorParameters, random_contact_configuration
from drake_grasp.estimator.loop import estimate
from drake_grasp.geometry.catalog import catalog
from drake_grasp.model.sufficiency import sufficiency
from drake_grasp.base.wrench import exact_wrench
from drake_grasp.claims.symbolic import rounded

#: |lambda| within this of 1 counts as 1 (marginal).
UNIT_TOLERANCE = 1e-8
#: A converged grasp with ``|F(psi) - psi|`` below this is a fixed point.
FIXED_POINT_TOLERANCE = 1e-9
#: Offset of the symmetric Jacobian evaluation about a fixed point, rad.
JACOBIAN_OFFSET = 1e-6
CONTACTS = (2, 3, 4)


class ClosedLoopMap:
    """One control step of the estimator Diagram and its Jacobian (``ToAutoDiffXd``)."""

    def __init__(self, obj, psi, parameters: EstimatorParameters):
        from drake_grasp.systems.diagrams import build_estimator_diagram

        psi = np.asarray(psi, dtype=float).reshape(-1)
        self.object = obj
        self.parameters = parameters
        self.reference = np.mod(psi, 2.0 * math.pi)
        # Faces chosen on the float values, as the estimator does (a circle's facet follows its contact).
        handles = build_estimator_diagram(obj, psi, parameters, with_loggers=False)
        self.diagram = handles.diagram.ToAutoDiffXd()
        self.context = self.diagram.CreateDefaultContext()
        self.integrator = self.diagram.GetSubsystemByName("contact_configuration")
        self.integrator_context = self.integrator.GetMyMutableContextFromRoot(self.context)
        self.size = psi.size
        direction = np.random.default_rng(self.size).normal(size=self.size)
        self.direction = direction / np.linalg.norm(direction)

    def jacobian(self, psi):
        """``(F(psi), dF/dpsi)`` with the Jacobian the mean of those at ``psi +- eta u`` (module docstring)."""
        psi = np.asarray(psi, dtype=float).reshape(-1)
        value, _ = self(psi)
        offset = JACOBIAN_OFFSET * self.direction
        return value, 0.5 * (self(psi + offset)[1] + self(psi - offset)[1])

    def __call__(self, psi):
        """``(F(psi), dF/dpsi)`` at float ``psi`` (n,)."""
        from pydrake.autodiffutils import AutoDiffXd, ExtractGradient, ExtractValue, InitializeAutoDiff

        x = InitializeAutoDiff(np.asarray(psi, dtype=float).reshape(-1)).reshape(-1)
        self.integrator_context.get_mutable_discrete_state(0).SetFromVector(x)
        self.integrator_context.get_mutable_discrete_state(1).SetFromVector(
            np.array([AutoDiffXd(0.0), AutoDiffXd(0.0)]))
        updated = self.diagram.EvalUniquePeriodicDiscreteUpdate(self.context)
        value = updated.get_vector(0).CopyToVector()
        return ExtractValue(value).reshape(-1), ExtractGradient(value).reshape(self.size, self.size)

    def symbolic_jacobian(self, psi):
        """``dF/dpsi`` at ``psi`` from the ``ToSymbolic()`` Diagram (faces fixed by the reference), as the
        mean of the symbolic Jacobian evaluated at ``psi +- eta u``."""
        from pydrake.symbolic import Expression, Jacobian, Variable

        from drake_grasp.systems.diagrams import build_estimator_diagram
        from drake_grasp.claims.compare import quiet

        if not self.object.facet_model_is_exact:
            return None  # a fixed reference would freeze a circle's facet: another map
        handles = build_estimator_diagram(self.object, self.reference, self.parameters, reference=self.reference,
                                          with_loggers=False)
        diagram = handles.diagram.ToSymbolic()
        context = diagram.CreateDefaultContext()
        integrator = diagram.GetSubsystemByName("contact_configuration")
        integrator_context = integrator.GetMyMutableContextFromRoot(context)
        variables = [Variable(f"psi_{i}") for i in range(self.size)]
        with quiet():
            integrator_context.get_mutable_discrete_state(0).SetFromVector(
                np.array([Expression(v) for v in variables]))
            integrator_context.get_mutable_discrete_state(1).SetFromVector(
                np.array([Expression(0.0), Expression(0.0)]))
            updated = diagram.EvalUniquePeriodicDiscreteUpdate(context).get_vector(0).CopyToVector()
            jacobian = Jacobian(updated, variables)
            values = []
            for sign in (1.0, -1.0):
                point = np.asarray(psi, dtype=float).reshape(-1) + sign * JACOBIAN_OFFSET * self.direction
                env = dict(zip(variables, point))
                values.append(np.array([[entry.Evaluate(env) for entry in row] for row in jacobian]))
            return 0.5 * (values[0] + values[1])


@dataclass
class Equilibrium:
    """The linearization of the closed loop at one converged grasp.

    Attributes:
        fixed_point: ``creep = |F(psi) - psi| < FIXED_POINT_TOLERANCE`` at the converged grasp.
        spectral_radius: of ``dF/dpsi`` there.
        slow_modes: eigenvalues within ``SLOW_MODE_TOLERANCE`` of 1.
        continuum_dimension: the dimension of the equilibrium set of the dominant behaviour
            (moment closure on a polygon: ``n - 1``, the directions that keep ``sum r_i``;
            the circle: 1, common rotations).
        continuum_alignment: how much of the eigenvector of the largest eigenvalue lies in the
            tangent space of that set (1: entirely).
        classification: ``stable`` (radius < 1 - UNIT_TOLERANCE), ``unstable`` (> 1 + UNIT_TOLERANCE)
            or ``marginal``.
    """

    object: str
    contacts: int
    theta_initial: list
    theta: list
    faces: list
    steps: int
    converged: bool
    epsilon: float
    activation_fc: float
    fixed_point: bool
    creep: float
    eigenvalues: list
    spectral_radius: float
    slow_modes: int
    continuum_dimension: int
    continuum_alignment: float
    classification: str
    symbolic_difference: float | None
    notes: list = field(default_factory=list)

    def to_dict(self) -> dict:
        return dict(self.__dict__)


#: Eigenvalues within this of 1 are slow modes (time constants above 1000 steps).
SLOW_MODE_TOLERANCE = 1e-3


def _classify(eigenvalues) -> tuple[str, float]:
    radius = float(np.abs(eigenvalues).max())
    if radius > 1.0 + UNIT_TOLERANCE:
        return "unstable", radius
    if radius < 1.0 - UNIT_TOLERANCE:
        return "stable", radius
    return "marginal", radius


def continuum_tangent(obj, psi):
    """An orthonormal basis (n, k) of the tangent space of the dominant behaviour's equilibrium set.

    Polygon (moment closure in the plane): ``eps_MC`` depends on the contact angles through
    ``sum_i r_i`` only (Eq 25–26: constant forces per face), so the set is
    ``{sum_i r_i = const}`` with normal ``w_k = dr_k / dtheta_k = r0_k sec^2(theta_k - theta0_k)``.
    Circle (moment closure has no gradient; force closure with t = 0): common rotations, ``1``.
    """
    psi = np.asarray(psi, dtype=float).reshape(-1)
    n = psi.size
    if not obj.facet_model_is_exact:
        return np.ones((n, 1)) / math.sqrt(n)
    faces = obj.face_index(np.mod(psi, 2 * math.pi))
    theta0, r0 = obj.face_normal_angles[faces], obj.face_distances[faces]
    normal = r0 / np.cos(psi - theta0) ** 2
    normal = normal / np.linalg.norm(normal)
    basis = np.linalg.svd(np.eye(n) - np.outer(normal, normal))[0][:, : n - 1]
    return basis


def analyze_equilibrium(obj, contacts: int, seed: int, parameters: EstimatorParameters | None = None) -> Equilibrium:
    """Estimate from a seeded random configuration, refine the fixed point, linearize, classify."""
    parameters = parameters or EstimatorParameters()
    rng = np.random.default_rng(seed)
    theta0 = random_contact_configuration(obj, contacts, rng)[:, 0]
    result = estimate(obj, theta0, parameters)
    psi = result.psi_final.reshape(-1)
    linear = replace(parameters, floor=1e-12)
    step = ClosedLoopMap(obj, psi, linear)
    psi_star = psi
    value, jacobian = step.jacobian(psi)
    residual = float(np.max(np.abs(value - psi)))
    task = parameters.task_wrench_for(obj)
    faces_after = obj.face_index(np.mod(psi, 2 * math.pi))
    notes = []
    eigenvalues, vectors = np.linalg.eig(jacobian)
    order = np.argsort(-np.abs(eigenvalues), kind="stable")
    eigenvalues, vectors = eigenvalues[order], vectors[:, order]
    classification, radius = _classify(eigenvalues)
    tangent = continuum_tangent(obj, psi_star)
    leading = np.real(vectors[:, 0])
    leading = leading / np.linalg.norm(leading)
    alignment = float(np.linalg.norm(tangent.T @ leading))
    symbolic = step.symbolic_jacobian(psi_star)
    epsilon = float(sufficiency(exact_wrench(obj, psi_star.reshape(-1, 1)[None]).w, task)[0])
    return Equilibrium(
        object=obj.name, contacts=contacts, theta_initial=rounded(np.mod(theta0, 2 * math.pi), 4),
        theta=rounded(np.mod(psi_star, 2 * math.pi), 4), faces=[int(f) for f in faces_after],
        steps=int(result.steps), converged=bool(result.converged), epsilon=rounded(epsilon, 6),
        activation_fc=rounded(float(result.activation_fc), 6), fixed_point=bool(residual < FIXED_POINT_TOLERANCE),
        creep=float(residual),
        eigenvalues=[rounded(float(e.real), 6) if abs(e.imag) < 1e-12 else [rounded(float(e.real), 6),
                                                                           rounded(float(e.imag), 6)]
                     for e in eigenvalues],
        spectral_radius=radius, slow_modes=int(np.sum(np.abs(eigenvalues - 1.0) < SLOW_MODE_TOLERANCE)),
        continuum_dimension=int(tangent.shape[1]), continuum_alignment=alignment, classification=classification,
        symbolic_difference=None if symbolic is None else float(np.max(np.abs(symbolic - jacobian))), notes=notes)


def seed_for(name: str, contacts: int) -> int:
    """The seed of the random initial configuration of (object, n): fixed, distinct per case."""
    import zlib

    return zlib.crc32(f"closed-loop/{name}/{contacts}".encode("utf-8"))


def analyze_catalog(contacts=CONTACTS, objects=None, progress=None) -> list[Equilibrium]:
    """:func:`analyze_equilibrium` for every catalog object (or ``objects``) and contact count."""
    objects = objects if objects is not None else catalog()
    out = []
    for obj in objects:
        for n in contacts:
            out.append(analyze_equilibrium(obj, n, seed_for(obj.name, n)))
            if progress is not None:
                progress()
    return out


def describe(equilibrium: Equilibrium) -> str:
    """One line: classification and why."""
    e = equilibrium
    where = "a fixed point" if e.fixed_point else f"moves {e.creep:.0e} rad/step"
    if e.classification == "marginal":
        return (f"marginal ({where}): {e.slow_modes} slow mode(s) for a continuum of dimension {e.continuum_dimension}; "
                f"the leading eigenvector lies {100 * e.continuum_alignment:.1f} % in the continuum")
    return f"{e.classification} ({where}): spectral radius {e.spectral_radius:.9f}"
