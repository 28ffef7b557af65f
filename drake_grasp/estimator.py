"""The grasp estimator run as a loop over control steps (the float path, batched).

One control step adjusts all n contacts once (Eq 37). The run stops, per
trial, at the first step whose largest coordinate change is below the
tolerance (``max_k |Delta psi_k| < tolerance``), or after ``max_steps`` steps
(then ``converged`` is False). ``steps`` counts the control steps applied,
the last (sub-tolerance) one included.

Defaults: ``K_WC = 0.1`` and ``tolerance = 1e-4`` rad. With these the
two-contact square converges in 40–80 steps (the paper's Table 1: 60 ± 20)
and the residual left by the tolerance is ``epsilon_S ~ 1e-7``; see the
README for how they were chosen and how the step counts depend on them.

The Drake Diagram (:mod:`drake_grasp.diagrams`) runs exactly these
functions, one periodic update per step, and reproduces this loop's
trajectory.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, asdict

import numpy as np

from .behaviours import (
    DEFAULT_DENOMINATOR_FLOOR,
    LuceParameters,
    make_composition,
    wrench_closure_step,
)
from .scalar import TWO_PI
from .sufficiency import sufficiency
from .wrench import exact_wrench


@dataclass(frozen=True)
class EstimatorParameters:
    """Parameters of the grasp estimator.

    Attributes:
        gain: ``K_WC`` of Eq 37 (> 0).
        tolerance: convergence threshold on ``max_k |Delta psi_k|``, rad (> 0).
        max_steps: cap on the number of control steps (>= 1).
        luce: the switching surface ``(r, theta, sigma)`` (App D).
        variant: the composition (:data:`~drake_grasp.behaviours.COMPOSITIONS`):
            ``"published"`` (Eq 32–35), ``"improved"`` (the exact-slope rule,
            :class:`~drake_grasp.behaviours.ExactSlopeLuceComposition`) or
            ``"gradient_weighted"`` (:class:`~drake_grasp.behaviours.GradientWeightedLuceComposition`).
        floor: denominator floor of the regulators (Eq 22), rad (> 0).
        task_wrench: the task bias ``t`` (Eq 10), elements in [-1, 1]; empty
            means zero.
    """

    gain: float = 0.1
    tolerance: float = 1e-4
    max_steps: int = 2000
    luce: LuceParameters = field(default_factory=LuceParameters)
    variant: str = "published"
    floor: float = DEFAULT_DENOMINATOR_FLOOR
    task_wrench: tuple = ()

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

    def composition(self):
        return make_composition(self.variant, self.luce)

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
    if d == 1 and (psi.ndim < 2 or psi.shape[-1] != 1):
        psi = psi[..., None]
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


def random_contact_configuration(obj, num_contacts: int, rng, batch: int | None = None) -> np.ndarray:
    """Uniformly random contact coordinates: theta in [0, 2 pi) (and phi, for solids).

    Returns (n, d) or (batch, n, d).
    """
    if num_contacts < 1:
        raise ValueError(f"the number of contacts must be at least 1, got {num_contacts}")
    shape = (num_contacts,) if batch is None else (batch, num_contacts)
    theta = rng.uniform(0.0, TWO_PI, size=shape)
    if obj.coordinate_dim == 1:
        return theta[..., None]
    sample_phi = getattr(obj, "sample_elevation", None)
    phi = sample_phi(rng, shape) if sample_phi else np.arcsin(rng.uniform(-1.0, 1.0, size=shape))
    return np.stack([theta, phi], axis=-1)


@dataclass
class Trajectory:
    """Per-step record of a run: index 0 is the initial configuration."""

    psi: np.ndarray  # (steps + 1, ..., n, d)
    error_fc: np.ndarray  # (steps + 1, ...)
    error_mc: np.ndarray
    activation_fc: np.ndarray


@dataclass
class EstimateResult:
    """The outcome of the estimator for one trial or a batch (leading axes).

    Angles in ``psi_final`` are the integrated coordinates (unwrapped);
    :attr:`theta_final` wraps them to [0, 2 pi). On a solid, a coordinate
    integrated past a pole names the direction of ``(theta + pi, pi - phi)``:
    :attr:`theta_final` / :attr:`phi_final` give the same direction with
    ``phi`` in [-pi/2, pi/2] (:func:`drake_grasp.solids.canonical_coordinates`).
    """

    object_name: str
    psi_initial: np.ndarray
    psi_final: np.ndarray
    steps: np.ndarray
    converged: np.ndarray
    epsilon: np.ndarray  # exact epsilon_S (Eq 10 with the exact model)
    epsilon_fc: np.ndarray
    epsilon_mc: np.ndarray
    activation_fc: np.ndarray
    faces: np.ndarray
    parameters: EstimatorParameters
    trajectory: Trajectory | None = None

    @property
    def num_contacts(self) -> int:
        return self.psi_final.shape[-2]

    @staticmethod
    def _directions(psi):
        if psi.shape[-1] == 2:
            from .solids import canonical_coordinates

            return canonical_coordinates(psi)
        return np.mod(psi, TWO_PI)

    @property
    def theta_initial(self):
        return self._directions(self.psi_initial)[..., 0]

    @property
    def theta_final(self):
        return self._directions(self.psi_final)[..., 0]

    @property
    def phi_initial(self):
        """Initial elevations (solids), in [-pi/2, pi/2]."""
        return self._directions(self.psi_initial)[..., 1]

    @property
    def phi_final(self):
        """Final elevations (solids), in [-pi/2, pi/2]."""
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
        return data


def iterate_until_converged(psi, step, tolerance: float, max_steps: int):
    """The batched loop of steps and its stopping rule (Eq 37's loop; every descent's).

    Each pass applies ``psi[active] += step(psi[active], active)`` to the trials
    still running. A trial stops at the first step whose largest coordinate
    change is below ``tolerance`` (``max_k |Delta psi_k| < tolerance``; it is
    then converged, and that step is applied and counted) or after
    ``max_steps`` steps.

    Args:
        psi: (trials, n, d) float array, updated in place.
        step: ``step(current, active) -> Delta psi``, (len(active), n, d), for
            ``current = psi[active]``; ``active`` holds the indices of the
            running trials.
        tolerance: threshold on ``max_k |Delta psi_k|``, rad.
        max_steps: cap on the number of steps.

    Returns:
        ``(steps, converged)``: (trials,) int and bool arrays.
    """
    trials = psi.shape[0]
    steps = np.zeros(trials, dtype=int)
    converged = np.zeros(trials, dtype=bool)
    active = np.arange(trials)
    for _ in range(max_steps):
        current = psi[active]
        delta = step(current, active)
        psi[active] = current + delta
        steps[active] += 1
        small = np.abs(delta).reshape(len(active), -1).max(axis=1) < tolerance
        converged[active[small]] = True
        active = active[~small]
        if active.size == 0:
            break
    return steps, converged


def _evaluate_final(obj, psi, parameters, task, composition):
    step = wrench_closure_step(obj, psi, task, parameters.gain, composition, parameters.floor)
    epsilon = sufficiency(exact_wrench(obj, psi).w, task)
    return step, epsilon, contact_faces(obj, psi)


def contact_faces(obj, psi) -> np.ndarray:
    """The face of every contact of the float configuration ``psi`` (..., n, d): (..., n) ints
    (the planar face index takes theta alone)."""
    return obj.face_index(psi[..., 0]) if obj.is_planar else obj.face_index(psi)


def estimate(obj, theta0, parameters: EstimatorParameters | None = None,
             record_trajectory: bool = False) -> EstimateResult:
    """Run the estimator from ``theta0`` to convergence (the math core, no Diagram).

    Args:
        obj: the object.
        theta0: initial contact angles, (n,) for one trial or (batch, n)
            (solids: (n, 2) / (batch, n, 2) with phi).
        parameters: estimator parameters (defaults when None).
        record_trajectory: keep every step (memory grows with steps x batch).
    """
    parameters = parameters or EstimatorParameters()
    psi0 = contact_configuration(obj, theta0)
    task = parameters.task_wrench_for(obj)
    composition = parameters.composition()
    batch_shape = psi0.shape[:-2]
    psi = psi0.reshape((-1,) + psi0.shape[-2:]).copy()
    trials = psi.shape[0]
    history = []

    def control(current, active):
        result = wrench_closure_step(obj, current, task, parameters.gain, composition, parameters.floor)
        if record_trajectory:
            history.append((psi.copy(), active, result))
        return result.step

    steps, converged = iterate_until_converged(psi, control, parameters.tolerance, parameters.max_steps)
    final, epsilon, faces = _evaluate_final(obj, psi, parameters, task, composition)
    trajectory = None
    if record_trajectory:
        trajectory = _trajectory_from_history(history, psi, final, trials)
    reshape = lambda a, extra=(): np.asarray(a).reshape(batch_shape + extra)
    n, d = psi.shape[-2:]
    out = EstimateResult(
        object_name=obj.name,
        psi_initial=psi0,
        psi_final=reshape(psi, (n, d)),
        steps=reshape(steps),
        converged=reshape(converged),
        epsilon=reshape(epsilon),
        epsilon_fc=reshape(final.force_closure.error),
        epsilon_mc=reshape(final.moment_closure.error),
        activation_fc=reshape(final.activation_fc),
        faces=reshape(faces, (n,)),
        parameters=parameters,
        trajectory=trajectory,
    )
    if trajectory is not None and not batch_shape:
        out.trajectory = Trajectory(trajectory.psi[:, 0], trajectory.error_fc[:, 0],
                                    trajectory.error_mc[:, 0], trajectory.activation_fc[:, 0])
    return out


def _trajectory_from_history(history, psi_final, final, trials):
    """Stack per-step records; a converged trial keeps its last values."""
    count = len(history) + 1
    shape = psi_final.shape
    psi = np.empty((count,) + shape)
    error_fc = np.empty((count, trials))
    error_mc = np.empty((count, trials))
    activation = np.empty((count, trials))
    last_fc = np.full(trials, np.nan)
    last_mc = np.full(trials, np.nan)
    last_a = np.full(trials, np.nan)
    for k, (psi_k, active, result) in enumerate(history):
        psi[k] = psi_k
        last_fc[active] = result.force_closure.error
        last_mc[active] = result.moment_closure.error
        last_a[active] = result.activation_fc
        error_fc[k], error_mc[k], activation[k] = last_fc, last_mc, last_a
    psi[-1] = psi_final
    error_fc[-1] = final.force_closure.error
    error_mc[-1] = final.moment_closure.error
    activation[-1] = final.activation_fc
    return Trajectory(psi, error_fc, error_mc, activation)
