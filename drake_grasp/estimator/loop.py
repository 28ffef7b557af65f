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

The Drake Diagram (:mod:`drake_grasp.systems.diagrams`) runs exactly these
functions, one periodic update per step, and reproduces this loop's
trajectory.
"""

from __future__ import annotations

import numpy as np

from drake_grasp.model.behaviours import behaviour_index, behaviours_of, wrench_closure_step
from drake_grasp.model.composition import control_step
from drake_grasp.model.estimation_types import (
    EstimateResult,
    EstimatorParameters,
    RegraspRecord,
    Trajectory,
    contact_configuration,
    contact_faces,
    largest_contact_step,
)
from drake_grasp.model.regrasp import HOLD_BIAS, RegraspSupervisor
from drake_grasp.model.sufficiency import sufficiency
from drake_grasp.base.wrench import exact_wrench


def iterate_until_converged(psi, step, tolerance: float, max_steps: int, step_measure: str = "coordinates",
                            restart=None):
    """The batched loop of steps and its stopping rule (Eq 37's loop; every descent's).

    Each pass applies ``psi[active] += step(psi[active], active)`` to the trials
    still running. A trial stops at the first step whose largest contact step is
    below ``tolerance`` (:func:`~drake_grasp.model.estimation_types.largest_contact_step`; with
    the published measure ``max_k |Delta psi_k| < tolerance``; it is then
    converged, and that step is applied and counted) or after ``max_steps`` steps.

    Args:
        psi: (trials, n, d) float array, updated in place.
        step: ``step(current, active) -> Delta psi``, (len(active), n, d), for
            ``current = psi[active]``; ``active`` holds the indices of the
            running trials.
        tolerance: threshold on the largest contact step, rad.
        max_steps: cap on the number of steps of a trial.
        step_measure: how a contact's step is measured (``"coordinates"``, ``"sphere"``).
        restart: optional ``restart(indices) -> (len(indices),) bool``, called with the
            trials that have just converged below ``max_steps`` steps; those it returns True
            for (it may have changed their ``psi`` in place: a relocation) run on, not
            converged.

    Returns:
        ``(steps, converged)``: (trials,) int and bool arrays.
    """
    trials = psi.shape[0]
    steps = np.zeros(trials, dtype=int)
    converged = np.zeros(trials, dtype=bool)
    active = np.arange(trials)
    while active.size:
        current = psi[active]
        delta = step(current, active)
        psi[active] = current + delta
        steps[active] += 1
        small = largest_contact_step(current, delta, step_measure) < tolerance
        converged[active[small]] = True
        running = active[~small]
        if restart is not None and np.any(small):
            finished = active[small]
            finished = finished[steps[finished] < max_steps]
            again = np.asarray(restart(finished), dtype=bool) if finished.size else np.zeros(0, dtype=bool)
            converged[finished[again]] = False
            running = np.sort(np.concatenate([running, finished[again]]))
        active = running[steps[running] < max_steps]
    return steps, converged


class _Supervised:
    """The regrasp supervisor's side of the batched loop: the trials' tallies and held face
    choices, the strength offsets of the composition and the restart of converged trials."""

    def __init__(self, obj, task, parameters, composition, psi):
        self.object, self.task, self.floor = obj, task, parameters.floor
        self.budget = parameters.relocation_budget
        self.behaviours = behaviours_of(composition)
        self.psi = psi
        trials = psi.shape[0]
        self.gain = parameters.gain
        self.held_faces = np.full(psi.shape[:2], -1, dtype=int)
        self.counts = np.zeros((trials, len(RegraspRecord.FIELDS)), dtype=int)
        self.supervisor = RegraspSupervisor(obj, task)
        self._hold = behaviour_index(self.behaviours, "fc")
        self._error = self.behaviours[behaviour_index(self.behaviours, "mc")]

    def bias(self, active):
        """The strength offsets of the trials ``active`` (:data:`~drake_grasp.model.regrasp.HOLD_BIAS`
        on force closure where a face choice is held)."""
        hold = np.where(self.held_faces[active, 0] >= 0, HOLD_BIAS, 0.0)
        return [hold if index == self._hold else np.zeros(len(active)) for index in range(len(self.behaviours))]

    def step(self, current, active, result):
        """The control step (Eq 37) of the trials ``active`` at ``current``, the contacts of held
        trials kept on their faces (:meth:`~drake_grasp.model.regrasp.RegraspSupervisor.hold_gradient`)."""
        held = self.held_faces[active, 0] >= 0
        if not np.any(held):
            return result.step
        step = np.array(result.step, dtype=float)
        gradient = self.supervisor.hold_gradient(current[held], np.asarray(result.gradient)[held],
                                                 self.held_faces[active[held]], self.gain)
        step[held] = control_step(gradient, self.gain)
        return step

    def restart(self, indices):
        again = np.zeros(len(indices), dtype=bool)
        eligible = np.flatnonzero(self.counts[indices, 0] < self.budget)
        if eligible.size == 0:
            return again
        trials = indices[eligible]
        errors = self._error(self.object, self.psi[trials], self.task, self.floor).error
        for position, trial, error in zip(eligible, trials, errors):
            decision = self.supervisor.decide(self.psi[trial], error)
            self.counts[trial] += decision.counts()
            if decision.relocation is not None:
                self.psi[trial] = decision.relocation.psi
                self.held_faces[trial] = self.object.contact_faces(decision.relocation.psi)
                again[position] = True
        return again

    def record(self) -> RegraspRecord:
        return RegraspRecord(**{name: self.counts[:, i] for i, name in enumerate(RegraspRecord.FIELDS)})


def _evaluate_final(obj, psi, parameters, task, composition, bias=None):
    step = wrench_closure_step(obj, psi, task, parameters.gain, composition, parameters.floor,
                               strength_bias=bias)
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
    supervised = _Supervised(obj, task, parameters, composition, psi) if parameters.relocation_budget else None

    def control(current, active):
        bias = None if supervised is None else supervised.bias(active)
        result = wrench_closure_step(obj, current, task, parameters.gain, composition, parameters.floor,
                                     strength_bias=bias)
        if record_trajectory:
            history.append((psi.copy(), active, result))
        return result.step if supervised is None else supervised.step(current, active, result)

    steps, converged = iterate_until_converged(
        psi, control, parameters.tolerance, parameters.max_steps, composition.step_measure,
        None if supervised is None else supervised.restart)
    final, epsilon, faces = _evaluate_final(obj, psi, parameters, task, composition,
                                            None if supervised is None else supervised.bias(np.arange(trials)))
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
        regrasp=None if supervised is None else supervised.record().reshaped(batch_shape),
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
