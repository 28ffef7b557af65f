"""The estimator's parameters, its contact configurations and its results (math core).

:class:`EstimatorParameters` configure a run (the gain ``K_WC`` of Eq 37, the
stopping rule, the switching surface of Luce's rule, the composition and the
task bias); :func:`contact_configuration` validates initial coordinates;
:class:`EstimateResult` and :class:`Trajectory` hold what a run found, with
one error and one activation per behaviour (reported under the behaviours'
keys: ``epsilon_fc``, ``activation_fc``, ...). The
batched loop (:mod:`drake_grasp.estimator.loop`) and the Diagram
(:mod:`drake_grasp.systems.diagrams`) both produce these, so the systems and the
builders depend on this module and not on the loop.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

import numpy as np

from drake_grasp.model.composition import LuceParameters, make_composition
from drake_grasp.model.regulators import DEFAULT_DENOMINATOR_FLOOR
from drake_grasp.base.scalar import TWO_PI
from drake_grasp.geometry.solids import canonical_coordinates


@dataclass(frozen=True)
class EstimatorParameters:
    """Parameters of the grasp estimator.

    Attributes:
        gain: ``K_WC`` of Eq 37 (> 0).
        tolerance: convergence threshold on ``max_k |Delta psi_k|``, rad (> 0).
        max_steps: cap on the number of control steps (>= 1).
        luce: the switching surface ``(r, theta, sigma)`` (App D).
        variant: the composition (:data:`~drake_grasp.model.composition.COMPOSITIONS`):
            ``"published"`` (Eq 32–35), ``"improved"`` (the exact-slope rule,
            :class:`~drake_grasp.model.composition.ExactSlopeLuceComposition`) or
            ``"gradient_weighted"`` (:class:`~drake_grasp.model.composition.GradientWeightedLuceComposition`).
        floor: denominator floor of the regulators (Eq 22), rad (> 0).
        task_wrench: the task bias ``t`` (Eq 10), elements in [-1, 1]; empty
            means zero.
        regrasp: the most relocations the regrasp supervisor may make
            (:mod:`drake_grasp.model.regrasp`; >= 0); None: the variant's default
            (:attr:`~drake_grasp.model.composition.LuceComposition.default_relocations`:
            0, no supervisor, except for ``"regrasp"``). Left out of :meth:`to_dict`
            when None.
    """

    gain: float = 0.1
    tolerance: float = 1e-4
    max_steps: int = 2000
    luce: LuceParameters = field(default_factory=LuceParameters)
    variant: str = "published"
    floor: float = DEFAULT_DENOMINATOR_FLOOR
    task_wrench: tuple = ()
    regrasp: int | None = None

    def __post_init__(self):
        for name in ("gain", "tolerance", "floor"):
            value = getattr(self, name)
            if not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
                raise ValueError(f"{name} must be a positive number, got {value!r}")
        if isinstance(self.max_steps, bool) or not isinstance(self.max_steps, (int, np.integer)) \
                or self.max_steps < 1:
            raise ValueError(f"max_steps must be a positive integer, got {self.max_steps!r}")
        if not isinstance(self.luce, LuceParameters):
            raise ValueError("luce must be LuceParameters")
        make_composition(self.variant, self.luce)  # validates the variant
        task = tuple(float(x) for x in self.task_wrench)
        if not all(math.isfinite(x) for x in task):
            raise ValueError("task wrench elements must be finite numbers")
        if any(abs(x) > 1.0 for x in task):
            raise ValueError("task wrench elements must lie in [-1, 1] (normalized wrenches, Eq 10)")
        object.__setattr__(self, "task_wrench", task)
        if self.regrasp is not None and (isinstance(self.regrasp, bool) or not isinstance(
                self.regrasp, (int, np.integer)) or self.regrasp < 0):
            raise ValueError(f"regrasp (the most relocations) must be a non-negative integer, "
                             f"got {self.regrasp!r}")

    def composition(self):
        return make_composition(self.variant, self.luce)

    @property
    def relocation_budget(self) -> int:
        """The most relocations of the regrasp supervisor: ``regrasp``, or the variant's default."""
        if self.regrasp is not None:
            return int(self.regrasp)
        return int(self.composition().default_relocations)

    def task_wrench_for(self, obj) -> np.ndarray:
        """The task bias as an (m,) array for ``obj`` (zeros when not given)."""
        m = obj.wrench_dim
        if not self.task_wrench:
            return np.zeros(m)
        if len(self.task_wrench) != m:
            raise ValueError(f"the task wrench needs {m} elements for {obj.name}, "
                             f"got {len(self.task_wrench)}")
        return np.asarray(self.task_wrench, dtype=float)

    def to_dict(self) -> dict:
        data = asdict(self)
        data["task_wrench"] = list(self.task_wrench)
        if self.regrasp is None:
            del data["regrasp"]
        return data

    @classmethod
    def from_dict(cls, data: dict) -> "EstimatorParameters":
        data = dict(data)
        if "luce" in data and not isinstance(data["luce"], LuceParameters):
            data["luce"] = LuceParameters(**data["luce"])
        if "task_wrench" in data:
            data["task_wrench"] = tuple(data["task_wrench"])
        return cls(**data)


def contact_configuration(obj, theta, num_contacts: int | None = None) -> np.ndarray:
    """Validate initial contact coordinates and shape them (..., n, d).

    Args:
        obj: the object (its ``coordinate_dim`` is d).
        theta: (n,), (batch, n) or (..., n, d) angles, rad.
        num_contacts: expected n, if known.

    Raises:
        ValueError: for non-finite angles, no contacts, or a wrong count.
    """
    try:
        psi = np.array(theta, dtype=float)
    except (TypeError, ValueError):
        raise ValueError("contact angles must be numbers") from None
    d = obj.coordinate_dim
    if psi.ndim < 2 or psi.shape[-1] != d:  # per-contact coordinates: (..., n) angles in the plane
        psi = np.asarray(obj.configuration(psi), dtype=float)
    if psi.ndim < 2 or psi.shape[-1] != d:
        raise ValueError(f"contact coordinates for {obj.name} need {d} values per contact")
    n = psi.shape[-2]
    if n < 1:
        raise ValueError("at least one contact is needed")
    if num_contacts is not None and n != num_contacts:
        raise ValueError(f"{num_contacts} contacts requested but {n} initial angles given")
    if not np.all(np.isfinite(psi)):
        raise ValueError("contact angles must be finite (no NaN or infinity)")
    return psi


def one_turn_configuration(psi) -> np.ndarray:
    """Float contact coordinates (..., n, d) on the branch the results report: ``theta`` in
    [0, 2 pi) (``theta mod 2 pi``, as :attr:`EstimateResult.theta_initial`) and, for solids
    (d = 2), ``phi`` in [-pi/2, pi/2], the direction's
    :func:`~drake_grasp.geometry.solids.canonical_coordinates`.

    A run from the reduced coordinates is the run that is reported: from ``theta = 1e300``
    the estimator's steps would vanish against the angle. Coordinates already on the branch
    are kept bit for bit.
    """
    psi = np.array(psi, dtype=float)
    theta = psi[..., 0]
    on_branch = (theta >= 0.0) & (theta < TWO_PI)
    if psi.shape[-1] == 2:
        on_branch &= np.abs(psi[..., 1]) <= 0.5 * math.pi
        reduced = canonical_coordinates(psi)
    else:
        reduced = np.mod(psi, TWO_PI)
    return np.where(on_branch[..., None], psi, _below_one_turn(reduced))


def _below_one_turn(directions):
    """``directions`` (..., d) with a ``theta`` that ``mod 2 pi`` rounded up to 2 pi (a tiny
    negative angle) set to 0, the same direction: ``theta`` in [0, 2 pi)."""
    directions = np.array(directions, dtype=float)
    directions[..., 0] = np.where(directions[..., 0] >= TWO_PI, 0.0, directions[..., 0])
    return directions


def random_contact_configuration(obj, num_contacts: int, rng, batch: int | None = None) -> np.ndarray:
    """Uniformly random contact coordinates: theta in [0, 2 pi) (and phi, for solids).

    Returns (n, d) or (batch, n, d).
    """
    if num_contacts < 1:
        raise ValueError(f"the number of contacts must be at least 1, got {num_contacts}")
    shape = (num_contacts,) if batch is None else (batch, num_contacts)
    return obj.random_coordinates(rng, shape)


def contact_step_lengths(psi, step, measure: str = "coordinates") -> np.ndarray:
    """How far a control step moves each contact, (..., n), for the stopping rule.

    ``"coordinates"``: the largest change of a contact's coordinates,
    ``max_a |Delta psi_a|`` (the published rule). ``"sphere"``: the arc the
    contact's direction moves, to first order ``((cos phi Delta theta)^2 +
    Delta phi^2)^(1/2)`` on a solid (near a pole a change of ``theta`` hardly moves
    the contact) and ``|Delta theta|`` in the plane.

    Args:
        psi: (..., n, d) float contact coordinates before the step.
        step: (..., n, d) the step.
        measure: ``"coordinates"`` or ``"sphere"``
            (:attr:`~drake_grasp.model.composition.LuceComposition.step_measure`).
    """
    step = np.asarray(step, dtype=float)
    if measure == "coordinates" or step.shape[-1] == 1:
        return np.abs(step).max(axis=-1)
    if measure != "sphere":
        raise ValueError(f"unknown step measure {measure!r}; choose coordinates or sphere")
    along_theta = np.cos(np.asarray(psi, dtype=float)[..., 1]) * step[..., 0]
    return np.sqrt(along_theta * along_theta + step[..., 1] * step[..., 1])


def largest_contact_step(psi, step, measure: str = "coordinates") -> np.ndarray:
    """The largest :func:`contact_step_lengths` over the contacts, (...): the step the
    stopping rule compares with the tolerance."""
    return contact_step_lengths(psi, step, measure).max(axis=-1)


@dataclass
class RegraspRecord:
    """What the regrasp supervisor did in each trial (:mod:`drake_grasp.model.regrasp`), arrays (...).

    Attributes:
        relocations: relocations made (each moves one or two contacts).
        moved_contacts: contacts moved, over all relocations (finger motions).
        lifts: moved contacts lifted and placed on a face not adjacent to theirs.
        slides: moved contacts slid over an edge to an adjacent face (or along a
            curved face).
        candidates: candidate face assignments scored (one bounded least-squares
            problem of the facet model each).
    """

    relocations: np.ndarray
    moved_contacts: np.ndarray
    lifts: np.ndarray
    slides: np.ndarray
    candidates: np.ndarray

    FIELDS = ("relocations", "moved_contacts", "lifts", "slides", "candidates")

    def record(self, pick) -> dict:
        return {name: int(pick(getattr(self, name))) for name in self.FIELDS}

    def reshaped(self, shape) -> "RegraspRecord":
        return RegraspRecord(**{name: np.asarray(getattr(self, name)).reshape(shape) for name in self.FIELDS})


#: The keys of the behaviours a result reports, in order (force closure, moment closure).
WRENCH_CLOSURE_KEYS = ("fc", "mc")


class _PerBehaviour:
    """Reads the per-behaviour arrays of a result (last axis, in the order of ``keys``) by key."""

    keys: tuple

    def _index(self, key: str) -> int:
        if key not in self.keys:
            raise ValueError(f"no behaviour {key!r} in this result (behaviours: {', '.join(self.keys)})")
        return self.keys.index(key)


@dataclass
class Trajectory(_PerBehaviour):
    """Per-step record of a run: index 0 is the initial configuration.

    Attributes:
        psi: (steps + 1, ..., n, d) contact coordinates.
        errors: (steps + 1, ..., B) each behaviour's error (Eq 17, Eq 26).
        activations: (steps + 1, ..., B) each behaviour's activation (Eq 34–35).
        keys: the behaviours' keys, in the order of the last axis.
    """

    psi: np.ndarray
    errors: np.ndarray
    activations: np.ndarray
    keys: tuple = WRENCH_CLOSURE_KEYS

    def error(self, key: str) -> np.ndarray:
        return self.errors[..., self._index(key)]

    def activation(self, key: str) -> np.ndarray:
        return self.activations[..., self._index(key)]

    @property
    def error_fc(self):
        return self.error("fc")

    @property
    def error_mc(self):
        return self.error("mc")

    @property
    def activation_fc(self):
        return self.activation("fc")


@dataclass
class EstimateResult(_PerBehaviour):
    """The outcome of the estimator for one trial or a batch (leading axes).

    Angles in ``psi_final`` are the integrated coordinates (unwrapped);
    :attr:`theta_final` wraps them to [0, 2 pi). On a solid, a coordinate
    integrated past a pole names the direction of ``(theta + pi, pi - phi)``:
    :attr:`theta_final` / :attr:`phi_final` give the same direction with
    ``phi`` in [-pi/2, pi/2] (:func:`drake_grasp.geometry.solids.canonical_coordinates`).

    ``errors`` and ``activations`` (..., B) hold each behaviour's final error
    and activation, in the order of ``keys``; ``epsilon_fc``, ``epsilon_mc``
    and ``activation_fc`` read them. The leading axes ``...`` are the batch's
    (none for one trial, ``(trials,)`` for a batch).

    Attributes:
        object_name: the object's name.
        psi_initial: (..., n, d) initial contact coordinates, rad (d = 1 in the plane:
            ``theta``; d = 2 on a solid: ``(theta, phi)``).
        psi_final: (..., n, d) final contact coordinates, rad, as integrated (unwrapped).
        steps: (...) control steps taken (Eq 37), ints.
        converged: (...) whether the largest contact step fell below the tolerance before the
            step cap, bools.
        epsilon: (...) the exact residual epsilon_S of the final configuration (Eq 10 with the
            exact wrench, Eq 6), dimensionless.
        errors: (..., B) each behaviour's final error (Eq 17, Eq 26).
        activations: (..., B) each behaviour's final activation (Eq 34-35), in [0, 1].
        faces: (..., n) the face of each final contact, ints.
        parameters: the :class:`EstimatorParameters` of the run.
        trajectory: every control step (:class:`Trajectory`), or None (the batched loop
            records it only when asked).
        keys: the behaviours' keys, in the order of the last axis of ``errors``.
        regrasp: what the regrasp supervisor did (:class:`RegraspRecord`), or None without it.
    """

    object_name: str
    psi_initial: np.ndarray
    psi_final: np.ndarray
    steps: np.ndarray
    converged: np.ndarray
    epsilon: np.ndarray  # exact epsilon_S (Eq 10 with the exact model)
    errors: np.ndarray
    activations: np.ndarray
    faces: np.ndarray
    parameters: EstimatorParameters
    trajectory: Trajectory | None = None
    keys: tuple = WRENCH_CLOSURE_KEYS
    regrasp: RegraspRecord | None = None

    @property
    def epsilon_fc(self):
        """(...) the force-closure error epsilon_FC at the end (Eq 17)."""
        return self.errors[..., self._index("fc")]

    @property
    def epsilon_mc(self):
        """(...) the moment-closure error epsilon_MC at the end (Eq 26)."""
        return self.errors[..., self._index("mc")]

    @property
    def activation_fc(self):
        """(...) the force-closure activation A_FC at the end (Eq 34), in [0, 1]."""
        return self.activations[..., self._index("fc")]

    @property
    def num_contacts(self) -> int:
        """n, the number of contacts."""
        return self.psi_final.shape[-2]

    @staticmethod
    def _directions(psi):
        directions = canonical_coordinates(psi) if psi.shape[-1] == 2 else np.mod(psi, TWO_PI)
        return _below_one_turn(directions)

    @property
    def theta_initial(self):
        """(..., n) initial angles theta in [0, 2 pi), rad."""
        return self._directions(self.psi_initial)[..., 0]

    @property
    def theta_final(self):
        """(..., n) final angles theta in [0, 2 pi), rad."""
        return self._directions(self.psi_final)[..., 0]

    @property
    def phi_initial(self):
        """(..., n) initial elevations phi (solids), in [-pi/2, pi/2], rad."""
        return self._directions(self.psi_initial)[..., 1]

    @property
    def phi_final(self):
        """(..., n) final elevations phi (solids), in [-pi/2, pi/2], rad."""
        return self._directions(self.psi_final)[..., 1]

    def record(self, index=None) -> dict:
        """A JSON-ready dict of one trial (``index`` into the batch; None when unbatched)."""
        pick = (lambda a: a) if index is None else (lambda a: a[index])
        data = {
            "object": self.object_name,
            "contacts": self.num_contacts,
            "theta_initial": pick(self.theta_initial).tolist(),
            "theta_final": pick(self.theta_final).tolist(),
            "steps": int(pick(self.steps)),
            "converged": bool(pick(self.converged)),
            "epsilon": float(pick(self.epsilon)),
            "epsilon_fc": float(pick(self.epsilon_fc)),
            "epsilon_mc": float(pick(self.epsilon_mc)),
            "activation_fc": float(pick(self.activation_fc)),
            "faces": [int(f) for f in pick(self.faces)],
        }
        if self.psi_final.shape[-1] == 2:
            data["phi_initial"] = pick(self.phi_initial).tolist()
            data["phi_final"] = pick(self.phi_final).tolist()
        if self.regrasp is not None:
            data.update(self.regrasp.record(pick))
        return data




def contact_faces(obj, psi) -> np.ndarray:
    """The face of every contact of the float configuration ``psi`` (..., n, d): (..., n) ints
    (:meth:`~drake_grasp.geometry.convex_object.ConvexObject.contact_faces`)."""
    return obj.contact_faces(psi)
