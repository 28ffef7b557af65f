"""The batch experiment of §3.1.4 ("Wrench Closure Performance"): every catalog
object, n = 2, 3, 4 contacts, 100 trials each from uniformly random initial
contact configurations, run to convergence (Table 1, Fig 9, Fig 10).

The estimator is :func:`drake_grasp.estimator.estimate`, the batched float
loop over the behaviour functions the Drake systems call; one call runs the
100 trials of one (object, n) *chunk*. Each trial is then judged by the
standard measures of :mod:`drake_grasp.evaluation` and the same initial
configurations are handed to the baselines of
:mod:`drake_grasp.experiments.baselines`.

Determinism: the initial configurations of a chunk depend only on the seed,
the object's name and n (``numpy.random.SeedSequence``), so a run over a
subset of the objects, in any order, gives the same trials.

Files: every finished chunk is written atomically to
``OUT/chunks/<key>/<object>-<n>.json`` (``key`` hashes every setting that
changes results); an interrupted run resumes from those chunks when run again
with the same settings. ``results.json`` is written only when every chunk is
done, and says so (``"complete": true``).
"""

from __future__ import annotations

import hashlib
import json
import math
import time
import zlib
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from ..behaviours import COMPOSITIONS, LuceParameters
from ..estimator import EstimatorParameters, estimate, random_contact_configuration
from ..objects import catalog_names, get_object
from .grasp_types import canonical_grasp_type, canonical_grasp_types, grasp_type_label

RESULTS_FORMAT = "drake_grasp.experiment/1"

#: The measures of a trial (item names in results and tables).
MEASURES = ("equilibrium", "force_closure", "best_residual", "best_type")


@dataclass(frozen=True)
class ExperimentConfig:
    """Settings of a batch experiment.

    Attributes:
        objects: catalog names (the paper's ten by default).
        contacts: numbers of contacts.
        trials: trials per (object, n).
        seed: seed of the initial configurations.
        variants: compositions to run (``"published"``, ``"improved"``, ...).
        gain, tolerance, max_steps: estimator parameters (Eq 37, stopping).
        luce: the switching surface (r, theta, sigma), App D.
        measures: judge the grasps (item 5) and run the baselines (item 6).
        friction: Coulomb coefficient of the force-closure measure.
    """

    objects: tuple = tuple(catalog_names())
    contacts: tuple = (2, 3, 4)
    trials: int = 100
    seed: int = 0
    variants: tuple = ("published", "improved")
    gain: float = 0.1
    tolerance: float = 1e-4
    max_steps: int = 2000
    luce: LuceParameters = field(default_factory=LuceParameters)
    measures: bool = True
    friction: float = 0.5

    def __post_init__(self):
        names = []
        for name in self.objects:
            obj = get_object(name)  # ValueError naming the unknown object
            if obj.name not in names:
                names.append(obj.name)
        if not names:
            raise ValueError("no objects given")
        object.__setattr__(self, "objects", tuple(names))
        contacts = []
        for n in self.contacts:
            if isinstance(n, bool) or int(n) != n or int(n) < 1:
                raise ValueError(f"the number of contacts must be an integer of at least 1, got {n}")
            if int(n) not in contacts:
                contacts.append(int(n))
        if not contacts:
            raise ValueError("no numbers of contacts given")
        object.__setattr__(self, "contacts", tuple(contacts))
        if isinstance(self.trials, bool) or int(self.trials) != self.trials or int(self.trials) < 1:
            raise ValueError(f"the number of trials must be an integer of at least 1, got {self.trials}")
        object.__setattr__(self, "trials", int(self.trials))
        variants = tuple(dict.fromkeys(self.variants))
        for variant in variants:
            if variant not in COMPOSITIONS:
                raise ValueError(f"unknown composition variant {variant!r}; choose from "
                                 f"{', '.join(COMPOSITIONS)}")
        if not variants:
            raise ValueError("no composition variants given")
        object.__setattr__(self, "variants", variants)
        if not math.isfinite(self.friction) or self.friction < 0:
            raise ValueError(f"the friction coefficient must be a non-negative number, got {self.friction}")
        for variant in variants:
            self.estimator_parameters(variant)  # validates gain, tolerance, max_steps

    def estimator_parameters(self, variant: str) -> EstimatorParameters:
        return EstimatorParameters(gain=self.gain, tolerance=self.tolerance, max_steps=self.max_steps,
                                   luce=self.luce, variant=variant)

    def to_dict(self) -> dict:
        data = asdict(self)
        data["objects"] = list(self.objects)
        data["contacts"] = list(self.contacts)
        data["variants"] = list(self.variants)
        return data

    @classmethod
    def from_dict(cls, data: dict) -> "ExperimentConfig":
        data = dict(data)
        if isinstance(data.get("luce"), dict):
            data["luce"] = LuceParameters(**data["luce"])
        for key in ("objects", "contacts", "variants"):
            if key in data:
                data[key] = tuple(data[key])
        return cls(**data)

    def chunk_key(self) -> str:
        """A hash of every setting that changes a chunk's results (not the object list)."""
        data = self.to_dict()
        data.pop("objects")
        data.pop("contacts")
        data["format"] = RESULTS_FORMAT
        text = json.dumps(data, sort_keys=True)
        return hashlib.sha256(text.encode()).hexdigest()[:16]


def initial_configurations(obj, num_contacts: int, trials: int, seed: int) -> np.ndarray:
    """The (trials, n) uniformly random initial angles of one chunk (deterministic)."""
    sequence = np.random.SeedSequence([int(seed) & 0xFFFFFFFF, zlib.crc32(obj.name.encode()),
                                       int(num_contacts)])
    rng = np.random.default_rng(sequence)
    psi = random_contact_configuration(obj, num_contacts, rng, batch=trials)
    return psi[..., 0]


# ----------------------------------------------------------------------------
# One chunk.


def _grasp_measures(obj, theta, friction):
    """Item 5 for one final configuration: a dict of the measures."""
    from ..evaluation import force_closure_quality, frictionless_equilibrium
    from ..wrench import exact_wrench

    theta = np.asarray(theta, dtype=float)
    wrenches = exact_wrench(obj, theta[None, :, None]).w[0]
    equilibrium = frictionless_equilibrium(wrenches)
    closure = force_closure_quality(obj.contact_point(theta), obj.inward_normal(theta), obj.centroid,
                                    obj.moment_arm, friction)
    return {
        "equilibrium": equilibrium.equilibrium,
        "equilibrium_net_wrench": equilibrium.net_wrench,
        "force_closure": closure.force_closure,
        "ferrari_canny": closure.quality,
    }


def _best_flags(epsilon, grasp_type, best):
    from ..evaluation import RESIDUAL_TOLERANCE

    reached = bool(epsilon <= best["residual"] + RESIDUAL_TOLERANCE)
    return {"best_residual": reached, "best_type": grasp_type_label(grasp_type) in best["types"]}


def best_for(obj, num_contacts: int) -> dict:
    """The exhaustive best residual of ``obj`` with n contacts and its grasp types (canonical)."""
    from ..evaluation import best_residual

    best = best_residual(obj, num_contacts)
    types = sorted({grasp_type_label(canonical_grasp_type(obj, faces)) for faces in best.assignments})
    return {
        "residual": best.residual,
        "types": types,
        "theta": None if best.theta is None else [float(x) for x in best.theta],
    }


def run_chunk(config: ExperimentConfig, object_name: str, num_contacts: int) -> dict:
    """Run every variant (and, with ``config.measures``, the measures and baselines) on one chunk."""
    from .baselines import BASELINE_METHODS, run_baseline

    obj = get_object(object_name)
    theta0 = initial_configurations(obj, num_contacts, config.trials, config.seed)
    started = time.perf_counter()
    best = best_for(obj, num_contacts) if config.measures else None
    trials = []
    timings = {}
    measured = {}  # final angles -> measures: variants that end alike are judged once
    for variant in config.variants:
        clock = time.perf_counter()
        result = estimate(obj, theta0, config.estimator_parameters(variant))
        timings[variant] = time.perf_counter() - clock
        types = canonical_grasp_types(obj, result.faces)
        for index in range(config.trials):
            record = result.record(index)
            record["variant"] = variant
            record["trial"] = index
            record["grasp_type"] = grasp_type_label(types[index])
            if best is not None:
                key = tuple(record["theta_final"])
                if key not in measured:
                    clock = time.perf_counter()
                    measured[key] = _grasp_measures(obj, record["theta_final"], config.friction)
                    timings["measures"] = timings.get("measures", 0.0) + time.perf_counter() - clock
                record.update(measured[key])
                record.update(_best_flags(record["epsilon"], types[index], best))
            trials.append(record)
    baselines = []
    if config.measures:
        for method in BASELINE_METHODS:
            clock = time.perf_counter()
            outcome = run_baseline(obj, theta0, method, tolerance=config.tolerance,
                                   max_steps=config.max_steps)
            timings[method] = time.perf_counter() - clock
            types = canonical_grasp_types(obj, obj.face_index(outcome.theta_final))
            for index in range(config.trials):
                record = {
                    "object": obj.name,
                    "contacts": num_contacts,
                    "method": method,
                    "trial": index,
                    "theta_initial": [float(x) for x in np.mod(theta0[index], 2 * math.pi)],
                    "theta_final": [float(x) for x in outcome.theta_final[index]],
                    "epsilon": float(outcome.epsilon[index]),
                    "evaluations": int(outcome.evaluations[index]),
                    "converged": bool(outcome.converged[index]),
                    "grasp_type": grasp_type_label(types[index]),
                }
                record.update(_best_flags(record["epsilon"], types[index], best))
                baselines.append(record)
    return {
        "object": obj.name,
        "contacts": int(num_contacts),
        "best": best,
        "trials": trials,
        "baselines": baselines,
        "seconds": time.perf_counter() - started,
        "timings": timings,
    }


# ----------------------------------------------------------------------------
# The whole run, with resume.


def chunk_path(out_dir, config: ExperimentConfig, object_name: str, num_contacts: int) -> Path:
    return Path(out_dir) / "chunks" / config.chunk_key() / f"{object_name}-{num_contacts}.json"


def _load_chunk(path: Path, config: ExperimentConfig):
    try:
        data = json.loads(path.read_text())
    except (OSError, ValueError):
        return None
    if data.get("key") != config.chunk_key() or data.get("trials_per_chunk") != config.trials:
        return None
    return data.get("chunk")


def object_record(obj) -> dict:
    """What anyone needs to rebuild the object: name and vertices (or radius) and more."""
    return obj.to_dict()


def default_jobs() -> int:
    """Worker processes used by default: the cores available, at most 2."""
    import os

    try:
        cores = len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not on Linux
        cores = os.cpu_count() or 1
    return max(1, min(2, cores))


def _pool(jobs: int):
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    try:
        context = multiprocessing.get_context("fork")
    except ValueError:  # pragma: no cover - no fork on this platform
        context = None
    return ProcessPoolExecutor(max_workers=jobs, mp_context=context)


def run_experiment(config: ExperimentConfig, out_dir=None, progress=None, jobs: int = 1) -> dict:
    """Run every (object, n) chunk, resuming finished chunks from ``out_dir``.

    Chunks are independent (each seeds its own trials), so they may run in
    ``jobs`` worker processes; the results do not depend on ``jobs``. A
    chunk's file is written (atomically) as soon as it is finished.

    Args:
        config: the settings.
        out_dir: folder for chunk files (None: keep everything in memory).
        progress: optional callable ``progress(done_chunk_label)`` after each chunk.
        jobs: worker processes (1: run in this process).

    Returns:
        The results dictionary (see :func:`assemble_results`).
    """
    from ..io import atomic_write_json, ensure_directory

    keys = [(name, n) for name in config.objects for n in config.contacts]
    chunks = {}
    resumed = 0
    if out_dir is not None:
        for key in keys:
            path = chunk_path(out_dir, config, *key)
            if path.exists():
                chunk = _load_chunk(path, config)
                if chunk is not None:
                    chunks[key] = chunk
                    resumed += 1
                    if progress is not None:
                        progress(f"{key[0]} n={key[1]} (resumed)")

    def finish(key, chunk):
        if out_dir is not None:
            path = chunk_path(out_dir, config, *key)
            ensure_directory(path.parent)
            atomic_write_json(path, {"key": config.chunk_key(), "trials_per_chunk": config.trials,
                                     "config": config.to_dict(), "chunk": chunk})
        chunks[key] = chunk
        if progress is not None:
            progress(f"{key[0]} n={key[1]}")

    pending = [key for key in keys if key not in chunks]
    if jobs > 1 and len(pending) > 1:
        from concurrent.futures import as_completed

        with _pool(min(jobs, len(pending))) as pool:
            futures = {pool.submit(run_chunk, config, *key): key for key in pending}
            for future in as_completed(futures):
                finish(futures[future], future.result())
    else:
        for key in pending:
            finish(key, run_chunk(config, *key))
    results = assemble_results(config, [chunks[key] for key in keys])
    results["resumed_chunks"] = resumed
    return results


def assemble_results(config: ExperimentConfig, chunks) -> dict:
    """The complete results: config, objects, parameters, best residuals, trials, summaries."""
    from .tables import summarize

    objects = [object_record(get_object(name)) for name in config.objects]
    trials = [record for chunk in chunks for record in chunk["trials"]]
    baselines = [record for chunk in chunks for record in chunk["baselines"]]
    best = {}
    for chunk in chunks:
        if chunk["best"] is not None:
            best.setdefault(chunk["object"], {})[str(chunk["contacts"])] = chunk["best"]
    results = {
        "format": RESULTS_FORMAT,
        "complete": True,
        "config": config.to_dict(),
        "parameters": {variant: {**config.estimator_parameters(variant).to_dict(),
                                 "composition": config.estimator_parameters(variant).composition().to_dict()}
                       for variant in config.variants},
        "seed": config.seed,
        "objects": objects,
        "best": best,
        "timings": {f"{chunk['object']}-{chunk['contacts']}": chunk["timings"] for chunk in chunks},
        "trials": trials,
        "baselines": baselines,
    }
    results["summary"] = summarize(results)
    return results
