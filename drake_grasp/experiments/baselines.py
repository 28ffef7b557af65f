"""Baselines: local optimization of the exact sufficiency metric (the "real"
error surface of Fig 2) from the estimator's initial configurations.

* :func:`gradient_descent` -- ``Delta psi = -K grad epsilon_S`` with the exact
  wrench model (Eq 6, 10, 11--12: ``sufficiency_gradient`` of
  ``exact_wrench``), batched over trials, with the estimator's stopping rule
  (``max_k |Delta psi_k| < tolerance``) and step cap.
* :func:`scipy_local_search` -- ``scipy.optimize.minimize`` from each initial
  configuration (a multistart over the trials): Nelder--Mead (values only)
  or BFGS (values and the analytic gradient of Eq 12).

Every metric evaluation goes through the math core
(:func:`~drake_grasp.wrench.exact_wrench`, :mod:`~drake_grasp.sufficiency`);
``evaluations`` counts calls of the metric (a BFGS call returns the value and
the gradient together and counts once, as does one gradient-descent step).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..scalar import TWO_PI
from ..sufficiency import residual, sufficiency_gradient
from ..wrench import exact_wrench

#: Gain of gradient descent on the exact metric (see :func:`gradient_descent`).
GRADIENT_DESCENT_GAIN = 0.5

BASELINE_METHODS = ("gradient_descent", "nelder_mead", "bfgs")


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


def exact_metric_and_gradient(obj, psi, task):
    """Exact ``epsilon_S`` (Eq 10) and its gradient (Eq 12) at ``psi`` (..., n, 1)."""
    model = exact_wrench(obj, psi)
    rho = residual(model.w, task)
    return (rho * rho).sum(axis=-1), sufficiency_gradient(model.G, rho)


def gradient_descent(obj, theta0, task=None, gain: float = GRADIENT_DESCENT_GAIN,
                     tolerance: float = 1e-4, max_steps: int = 2000) -> BaselineResult:
    """Gradient descent on the exact metric, batched over trials.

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
    task = np.zeros(obj.wrench_dim) if task is None else np.asarray(task, dtype=float)
    trials = psi.shape[0]
    evaluations = np.zeros(trials, dtype=int)
    converged = np.zeros(trials, dtype=bool)
    active = np.arange(trials)
    for _ in range(max_steps):
        current = psi[active]
        _, gradient = exact_metric_and_gradient(obj, current, task)
        step = -gain * gradient
        psi[active] = current + step
        evaluations[active] += 1
        small = np.abs(step).reshape(len(active), -1).max(axis=1) < tolerance
        converged[active[small]] = True
        active = active[~small]
        if active.size == 0:
            break
    epsilon, _ = exact_metric_and_gradient(obj, psi, task)
    return BaselineResult("gradient_descent", np.mod(psi[..., 0], TWO_PI), epsilon, evaluations + 1,
                          converged)


def scipy_local_search(obj, theta0, method: str, task=None, tolerance: float = 1e-4,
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
    task = np.zeros(obj.wrench_dim) if task is None else np.asarray(task, dtype=float)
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


def run_baseline(obj, theta0, method: str, task=None, tolerance: float = 1e-4,
                 max_steps: int = 2000) -> BaselineResult:
    """Run one of :data:`BASELINE_METHODS` from ``theta0`` (trials, n)."""
    if method == "gradient_descent":
        return gradient_descent(obj, theta0, task, tolerance=tolerance, max_steps=max_steps)
    return scipy_local_search(obj, theta0, method, task, tolerance=tolerance)

