"""The Luce parameter sweep (§3.1.4): "experimenting within a range of values
for each parameter over a set of 10 objects ... Overall worst-case and
average scores were computed".

For every grid point ``(r, theta, sigma)`` of the switching surface (App D)
the estimator runs the same seeded trials on every (object, n). The *score*
of an object is the fraction of its trials (over all n) that end within
:data:`~drake_grasp.model.evaluation.RESIDUAL_TOLERANCE` of the best residual
that object and n admit (the exhaustive search of
:func:`~drake_grasp.model.evaluation.best_residual`): the paper does not say what
its score was, and reaching the best achievable grasp is what its Fig 9
reports. The best point maximizes the average score, then the worst-case
score, then takes the fewest mean steps; the best by worst-case score is
reported beside it. (Over most of the grid the worst case is the irregular
pentagon at 0.17-0.19, which moves by a trial or two and cannot tell the
points apart.)

Every finished grid point is written atomically to
``OUT/sweep_points/<key>/<r>_<theta>_<sigma>.json`` so an interrupted sweep
resumes; ``sweep.json`` is written when all points are done.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import ClassVar

import numpy as np

from drake_grasp.model.composition import LuceParameters
from drake_grasp.model.estimation_types import EstimatorParameters
from drake_grasp.estimator.loop import estimate
from drake_grasp.geometry.catalog import catalog_names, get_object
from drake_grasp.experiments.batch import (
    check_estimator,
    contact_numbers,
    object_names,
    settings_from_record,
    settings_key,
    settings_record,
    trial_count,
)
from drake_grasp.experiments.runner import initial_configurations

SWEEP_FORMAT = "drake_grasp.sweep/1"

DEFAULT_R = (0.0, 0.001, 0.003, 0.01, 0.03, 0.1)
DEFAULT_THETA = (-math.pi / 4, -math.pi / 8, 0.0, math.pi / 8, math.pi / 4)
DEFAULT_SIGMA = (5.0, 50.0, 500.0, 5000.0)


@dataclass(frozen=True)
class SweepConfig:
    """Settings of a Luce parameter sweep (grid values and the trials run at each).

    Attributes:
        r_values, theta_values, sigma_values: the grid of switching surfaces (App D).
        objects, contacts, trials, seed: the trials run at every grid point.
        estimator: the estimator's parameters at every grid point (its composition
            ``variant``, ``gain``, the stopping rule, ...) but the switching surface,
            which each point sets: ``luce`` stays at its default. No task wrench.
    """

    #: The estimator's settings that the record always holds
    #: (:func:`~drake_grasp.experiments.batch.estimator_settings`).
    ESTIMATOR_SETTINGS: ClassVar[tuple] = ("variant", "gain", "tolerance", "max_steps")
    #: The tables a sweep writes beside ``sweep.json`` (:func:`~drake_grasp.experiments.batch.write_files`).
    TABLE_FILES: ClassVar[tuple] = ("sweep.csv",)

    r_values: tuple = DEFAULT_R
    theta_values: tuple = DEFAULT_THETA
    sigma_values: tuple = DEFAULT_SIGMA
    objects: tuple = tuple(catalog_names())
    contacts: tuple = (2, 3, 4)
    trials: int = 20
    seed: int = 0
    estimator: EstimatorParameters = field(default_factory=EstimatorParameters)

    def __post_init__(self):
        object.__setattr__(self, "objects", object_names(self.objects, get_object))
        object.__setattr__(self, "contacts", contact_numbers(self.contacts))
        object.__setattr__(self, "trials", trial_count(self.trials))
        check_estimator(self.estimator, "the sweep's scores")
        if self.estimator.luce != LuceParameters():
            raise ValueError("the sweep's grid sets the switching surface: leave the estimator's luce "
                             "at its default")
        for name in ("r_values", "theta_values", "sigma_values"):
            values = tuple(float(v) for v in getattr(self, name))
            if not values:
                raise ValueError(f"the sweep needs at least one value of {name[:-7]}")
            object.__setattr__(self, name, tuple(dict.fromkeys(values)))
        self.points()  # LuceParameters validates every value

    def points(self) -> list:
        return [LuceParameters(r=r, theta=t, sigma=s)
                for s in self.sigma_values for t in self.theta_values for r in self.r_values]

    def estimator_parameters(self, luce: LuceParameters) -> EstimatorParameters:
        """The estimator's parameters at the grid point ``luce``."""
        return replace(self.estimator, luce=luce)

    def to_dict(self) -> dict:
        return settings_record(self, self.ESTIMATOR_SETTINGS, replaced=("luce",))

    @classmethod
    def from_dict(cls, data: dict):
        return settings_from_record(cls, data)

    def key(self) -> str:
        """A hash of every setting that changes a grid point's scores (not the grid values)."""
        data = self.to_dict()
        for name in ("r_values", "theta_values", "sigma_values"):
            data.pop(name)
        return settings_key(data, SWEEP_FORMAT)


def _point_name(parameters: LuceParameters) -> str:
    return f"{parameters.r!r}_{parameters.theta!r}_{parameters.sigma!r}".replace("/", "_")


def evaluate_point(config: SweepConfig, parameters: LuceParameters, cases: dict) -> dict:
    """Scores of one grid point: per object, average and worst case, mean steps."""
    from drake_grasp.model.evaluation import reaches_best_residual

    estimator = config.estimator_parameters(parameters)
    per_object = {}
    steps = []
    converged = []
    for name in config.objects:
        obj = get_object(name)
        hits = []
        for n in config.contacts:
            theta0, best = cases[(name, n)]
            result = estimate(obj, theta0, estimator)
            hits.append(reaches_best_residual(result.epsilon, best))
            steps.append(np.asarray(result.steps, dtype=float))
            converged.append(np.asarray(result.converged))
        per_object[name] = float(np.mean(np.concatenate(hits)))
    scores = np.array(list(per_object.values()))
    return {
        "r": parameters.r,
        "theta": parameters.theta,
        "sigma": parameters.sigma,
        "scores": per_object,
        "average_score": float(scores.mean()),
        "worst_score": float(scores.min()),
        "worst_object": min(per_object, key=per_object.get),
        "steps_mean": float(np.mean(np.concatenate(steps))),
        "converged": float(np.mean(np.concatenate(converged))),
    }


def sweep_cases(config: SweepConfig) -> dict:
    """``{(object, n): (theta0, best residual)}``: the trials every grid point runs."""
    from drake_grasp.model.evaluation import best_residual

    cases = {}
    for name in config.objects:
        obj = get_object(name)
        for n in config.contacts:
            # (trials, n, 1): one contact is a configuration too, not n = trials contacts
            cases[(name, n)] = (initial_configurations(obj, n, config.trials, config.seed)[..., None],
                                best_residual(obj, n).residual)
    return cases


def rank_key(point: dict):
    """Sort key of the ranking: average score, then worst case, then fewer steps."""
    return (-point["average_score"], -point["worst_score"], point["steps_mean"])


def worst_case_key(point: dict):
    """Sort key by worst-case score, then average, then fewer steps."""
    return (-point["worst_score"], -point["average_score"], point["steps_mean"])


def run_sweep(config: SweepConfig, out_dir=None, progress=None, jobs: int = 1, scheduler: str | None = None,
              execution=None) -> dict:
    """Evaluate every grid point (resuming finished points from ``out_dir``).

    Points are independent; they run in ``jobs`` worker processes or on a Dask cluster
    (``scheduler``, or an open ``execution``: see
    :class:`~drake_grasp.experiments.execution.Execution`); the results do not depend on
    where or in which order they run. A point's file is written as soon as it arrives.
    """
    from drake_grasp.base.io import atomic_write_json, ensure_directory
    from drake_grasp.experiments.execution import use_execution

    folder = Path(out_dir) / "sweep_points" / config.key() if out_dir is not None else None
    grid = config.points()
    found = {}
    for index, parameters in enumerate(grid):
        path = folder / f"{_point_name(parameters)}.json" if folder is not None else None
        if path is not None and path.exists():
            try:
                data = json.loads(path.read_text())
                if data.get("key") == config.key():
                    found[index] = data["point"]
                    if progress is not None:
                        progress(found[index])
            except (OSError, ValueError, KeyError):
                pass
    resumed = len(found)

    def finish(index, point):
        if folder is not None:
            ensure_directory(folder)
            atomic_write_json(folder / f"{_point_name(grid[index])}.json", {"key": config.key(), "point": point})
        found[index] = point
        if progress is not None:
            progress(point)

    pending = [index for index in range(len(grid)) if index not in found]
    if pending:
        with use_execution(execution, jobs, scheduler) as session:
            cases = session.share(sweep_cases(config))
            session.run(evaluate_point, {index: (config, grid[index], cases) for index in pending}, on_result=finish)
    points = [found[index] for index in range(len(grid))]
    ranked = sorted(points, key=rank_key)
    published = LuceParameters()
    published_point = next((p for p in points if (p["r"], p["theta"], p["sigma"])
                            == (published.r, published.theta, published.sigma)), None)
    best = ranked[0]
    return {
        "format": SWEEP_FORMAT,
        "complete": True,
        "config": config.to_dict(),
        "points": points,
        "best": {k: best[k] for k in ("r", "theta", "sigma", "average_score", "worst_score", "worst_object",
                                      "steps_mean")},
        "best_by_worst_case": {k: min(points, key=worst_case_key)[k]
                               for k in ("r", "theta", "sigma", "average_score", "worst_score", "worst_object",
                                         "steps_mean")},
        "published": published_point,
        "published_rank": (ranked.index(published_point) + 1) if published_point is not None else None,
        "top": ranked[:10],
        "resumed_points": resumed,
    }


def sweep_csv(sweep: dict) -> str:
    import csv
    import io

    objects = sweep["config"]["objects"]
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(["r", "theta", "sigma", "average_score", "worst_score", "worst_object", "steps_mean",
                     "converged"] + objects)
    for p in sorted(sweep["points"], key=rank_key):
        writer.writerow([f"{p['r']:g}", f"{p['theta']:.6g}", f"{p['sigma']:g}", f"{p['average_score']:.4f}",
                         f"{p['worst_score']:.4f}", p["worst_object"], f"{p['steps_mean']:.1f}",
                         f"{p['converged']:.3f}"] + [f"{p['scores'][o]:.3f}" for o in objects])
    return buffer.getvalue()
