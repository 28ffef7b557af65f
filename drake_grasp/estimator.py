"""The grasp estimator run as a loop over control steps (the float path, batched).

One control step adjusts all n contacts once (Eq 37). The run stops, per
trial, at the first step whose largest coordinate change is below the
tolerance (``max_k |Delta psi_k| < tolerance``), or after ``max_steps`` steps
(then ``converged`` is False). ``steps`` counts the control steps applied,
the last (sub-tolerance) one included.

Defaults: ``K_WC = 0.1`` and ``tolerance = 1e-4`` rad. With these the
two-contact square converges in 40–80 steps (the paper's Table 1: 60 ± 20)
and the residual left by the tolerance is ``epsilon_S ~ 1e-7``; see
docs/experiments.md for how they were chosen and how the step counts depend on them.

The Drake Diagram (:mod:`drake_grasp.diagrams`) runs exactly these
functions, one periodic update per step, and reproduces this loop's
trajectory.
"""

from __future__ import annotations

import numpy as np

from .behaviours import wrench_closure_step
from .estimation import (  # noqa: F401 - re-exported: the estimator's types, for existing callers
    EstimateResult,
    EstimatorParameters,
    Trajectory,
    contact_configuration,
    contact_faces,
    random_contact_configuration,
)
from .sufficiency import sufficiency
from .wrench import exact_wrench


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
    errors, activations = _per_behaviour(final)
    count = len(final.behaviours)
    out = EstimateResult(
        object_name=obj.name,
        psi_initial=psi0,
        psi_final=reshape(psi, (n, d)),
        steps=reshape(steps),
        converged=reshape(converged),
        epsilon=reshape(epsilon),
        errors=reshape(errors, (count,)),
        activations=reshape(activations, (count,)),
        faces=reshape(faces, (n,)),
        parameters=parameters,
        trajectory=trajectory,
        keys=trajectory.keys if trajectory is not None else tuple(b.key for b in final.behaviours),
    )
    if trajectory is not None and not batch_shape:
        out.trajectory = Trajectory(trajectory.psi[:, 0], trajectory.errors[:, 0], trajectory.activations[:, 0],
                                    trajectory.keys)
    return out


def _per_behaviour(step):
    """``(errors, activations)`` of a control step, each (..., B) in the order of its behaviours."""
    return (np.stack([output.error for output in step.outputs], axis=-1),
            np.stack([np.asarray(a) for a in step.activations], axis=-1))


def _trajectory_from_history(history, psi_final, final, trials):
    """Stack per-step records; a converged trial keeps its last values."""
    count = len(history) + 1
    behaviours = len(final.behaviours)
    psi = np.empty((count,) + psi_final.shape)
    errors = np.empty((count, trials, behaviours))
    activations = np.empty((count, trials, behaviours))
    last_errors = np.full((trials, behaviours), np.nan)
    last_activations = np.full((trials, behaviours), np.nan)
    for k, (psi_k, active, result) in enumerate(history):
        psi[k] = psi_k
        last_errors[active], last_activations[active] = _per_behaviour(result)
        errors[k], activations[k] = last_errors, last_activations
    psi[-1] = psi_final
    errors[-1], activations[-1] = _per_behaviour(final)
    return Trajectory(psi, errors, activations, tuple(b.key for b in final.behaviours))
