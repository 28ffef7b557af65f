"""Baselines: local optimization of the exact sufficiency metric (the "real"
error surface of Fig 2) from the estimator's initial configurations.

* :func:`gradient_descent` -- ``Delta psi = -K grad epsilon_S`` with the exact
  wrench model (Eq 6, 10, 11--12: ``sufficiency_gradient`` of
  ``exact_wrench``), batched over trials, with the estimator's stopping rule
  (``max_k |Delta psi_k| < tolerance``) and step cap: the planar face of
  :func:`exact_metric_descent`, which the experiments on solids run too.
* :func:`scipy_local_search` -- ``scipy.optimize.minimize`` from each initial
  configuration (a multistart over the trials): Nelder--Mead (values only)
  or BFGS (values and the analytic gradient of Eq 12).

Every metric evaluation goes through the math core
(:func:`~drake_grasp.base.wrench.exact_wrench`, :mod:`~drake_grasp.model.sufficiency`);
``evaluations`` counts calls of the metric (a BFGS call returns the value and
the gradient together and counts once, as does one gradient-descent step).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from drake_grasp.model.estimation_types import EstimatorParameters
from drake_grasp.estimator.loop import iterate_until_converged
from drake_grasp.base.scalar import TWO_PI
from drake_grasp.model.sufficiency import residual, sufficiency_gradient
from drake_grasp.base.wrench import exact_wrench

#: Gain of gradient descent on the exact metric (see :func:`gradient_descent`).
GRADIENT_DESCENT_GAIN = 0.5

#: The baselines, in the order the tables list them: ``{method: (name, abbreviation)}``, the one
#: statement of their names.
BASELINES = {"gradient_descent": ("gradient descent", "GD"), "nelder_mead": ("Nelder–Mead", "NM"),
             "bfgs": ("BFGS", "BFGS")}
BASELINE_METHODS = tuple(BASELINES)

#: The estimator's defaults: the stopping rule the baselines share.
_DEFAULTS = EstimatorParameters()


@dataclass
class BaselineResult:
    """Final configurations of a baseline over a batch of trials.

    Attributes:
        method: one of :data:`BASELINE_METHODS`.
        theta_final: (trials, n) final contact angles in [0, 2 pi).
        epsilon: (trials,) exact ``epsilon_S`` at the end.
        evaluations: (trials,) metric evaluations used.
        converged: (trials,) the method's own stopping test was met.
    """

    method: str
    theta_final: np.ndarray
    epsilon: np.ndarray
    evaluations: np.ndarray
    converged: np.ndarray


def _task_wrench(obj, task):
    """The (m,) task bias, zeros when None."""
    return np.zeros(obj.wrench_dim) if task is None else np.asarray(task, dtype=float)


def exact_metric_and_gradient(obj, psi, task):
    """Exact ``epsilon_S`` (Eq 10) and its gradient (Eq 12) at ``psi`` (..., n, 1)."""
    model = exact_wrench(obj, psi)
    rho = residual(model.w, task)
    return (rho * rho).sum(axis=-1), sufficiency_gradient(model.G, rho)


@dataclass
class DescentResult:
    """Gradient descent on the exact metric over a batch of trials."""

    psi_final: np.ndarray  # (trials, n, d)
    epsilon: np.ndarray
    steps: np.ndarray
    converged: np.ndarray


def exact_metric_descent(obj, psi0, gain: float = GRADIENT_DESCENT_GAIN, tolerance: float = _DEFAULTS.tolerance,
                         max_steps: int = _DEFAULTS.max_steps, task=None) -> DescentResult:
    """``Delta psi = -K d epsilon_S / d psi`` with the exact wrench (Eq 6, 10, 11--12), batched.

    Same loop and stopping rule as the estimator
    (:func:`~drake_grasp.estimator.loop.iterate_until_converged`:
    ``max |Delta psi| < tolerance`` or ``max_steps``), on planar objects and solids.

    Args:
        obj: the object.
        psi0: (trials, n, d) initial contact coordinates, rad.
        gain, tolerance, max_steps: as for the estimator.
        task: (m,) task bias (default zero).
    """
    psi = np.array(psi0, dtype=float)
    if psi.ndim != 3 or psi.shape[-1] != obj.coordinate_dim:
        raise ValueError(f"psi0 must be (trials, n, {obj.coordinate_dim})")
    task = _task_wrench(obj, task)

    def descent(current, active):
        _, gradient = exact_metric_and_gradient(obj, current, task)
        return -gain * gradient

    steps, converged = iterate_until_converged(psi, descent, tolerance, max_steps)
    epsilon, _ = exact_metric_and_gradient(obj, psi, task)
    return DescentResult(psi, epsilon, steps, converged)


def gradient_descent(obj, theta0, task=None, gain: float = GRADIENT_DESCENT_GAIN,
                     tolerance: float = _DEFAULTS.tolerance, max_steps: int = _DEFAULTS.max_steps) -> BaselineResult:
    """Gradient descent on the exact metric, batched over trials (:func:`exact_metric_descent`).

    The gain is larger than the estimator's ``K_WC`` because the exact
    gradient ``(2/n) G^T rho`` is small near a minimum where the regulators'
    slopes (Eq 22, 28) are not; ``K = 1`` keeps every run of the catalog
    stable (the step never exceeds a few hundredths of a radian) and
    converging in a few hundred steps.

    Args:
        obj: the object.
        theta0: (trials, n) initial angles, rad.
        task: (m,) task bias (default zero).
        gain, tolerance, max_steps: as for the estimator.
    """
    psi = np.array(theta0, dtype=float)[..., None]
    if psi.ndim != 3:
        raise ValueError("theta0 must be a (trials, n) array")
    outcome = exact_metric_descent(obj, psi, gain, tolerance, max_steps, task)
    return BaselineResult("gradient_descent", np.mod(outcome.psi_final[..., 0], TWO_PI), outcome.epsilon,
                          outcome.steps + 1, outcome.converged)


def scipy_local_search(obj, theta0, method: str, task=None, tolerance: float = _DEFAULTS.tolerance,
                       max_evaluations: int = 4000) -> BaselineResult:
    """``scipy.optimize.minimize`` of the exact metric from each initial configuration.

    Args:
        obj: the object.
        theta0: (trials, n) initial angles, rad.
        method: ``"nelder_mead"`` (``xatol = tolerance``, ``fatol = 1e-8``)
            or ``"bfgs"`` (analytic gradient, ``gtol = 1e-8``).
        task: (m,) task bias (default zero).
        tolerance: Nelder--Mead's simplex size tolerance, rad.
        max_evaluations: cap on metric evaluations per trial.
    """
    from scipy.optimize import minimize

    theta0 = np.asarray(theta0, dtype=float)
    if theta0.ndim != 2:
        raise ValueError("theta0 must be a (trials, n) array")
    if method not in ("nelder_mead", "bfgs"):
        raise ValueError(f"unknown local search {method!r}; choose nelder_mead or bfgs")
    task = _task_wrench(obj, task)
    trials, n = theta0.shape
    count = [0]

    def value(x):
        count[0] += 1
        epsilon, _ = exact_metric_and_gradient(obj, x.reshape(1, n, 1), task)
        return float(epsilon[0])

    def value_and_gradient(x):
        count[0] += 1
        epsilon, gradient = exact_metric_and_gradient(obj, x.reshape(1, n, 1), task)
        return float(epsilon[0]), gradient.reshape(n)

    theta_final = np.empty_like(theta0)
    epsilon = np.empty(trials)
    evaluations = np.empty(trials, dtype=int)
    converged = np.empty(trials, dtype=bool)
    for trial in range(trials):
        count[0] = 0
        if method == "nelder_mead":
            solution = minimize(value, theta0[trial], method="Nelder-Mead",
                                options={"xatol": tolerance, "fatol": 1e-8,
                                         "maxfev": max_evaluations})
        else:
            solution = minimize(value_and_gradient, theta0[trial], jac=True, method="BFGS",
                                options={"gtol": 1e-8, "maxiter": max_evaluations})
        theta_final[trial] = np.mod(solution.x, TWO_PI)
        epsilon[trial] = value(solution.x)
        count[0] -= 1  # the final re-evaluation is bookkeeping, not search
        evaluations[trial] = count[0]
        converged[trial] = bool(solution.success)
    return BaselineResult(method, theta_final, epsilon, evaluations, converged)


def run_baseline(obj, theta0, method: str, parameters: EstimatorParameters = _DEFAULTS) -> BaselineResult:
    """Run one of :data:`BASELINE_METHODS` from ``theta0`` (trials, n) on the estimator's metric:
    the task bias and the stopping rule (``tolerance``, ``max_steps``) of ``parameters``."""
    task = parameters.task_wrench_for(obj)
    if method == "gradient_descent":
        return gradient_descent(obj, theta0, task, tolerance=parameters.tolerance, max_steps=parameters.max_steps)
    return scipy_local_search(obj, theta0, method, task, tolerance=parameters.tolerance)

