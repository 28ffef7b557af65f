"""What the batch experiments share: their settings and how they are checked, the
seeded initial configurations, the chunk files and the resumable run over chunks.

A batch experiment (:mod:`drake_grasp.experiments.runner` on the planar catalog,
:mod:`drake_grasp.experiments.spatial` on the solids) runs the estimator from
seeded random initial configurations on every (object, n) *chunk*; the Luce sweep
(:mod:`drake_grasp.experiments.sweep`) runs the same trials at every grid point.

* Settings: a configuration holds the estimator's parameters whole
  (:class:`~drake_grasp.estimator.loop.EstimatorParameters`: ``gain`` = ``K_WC`` of Eq 37,
  ``tolerance``, ``max_steps``, the switching surface, ...); their defaults are the
  estimator's. Its record (:func:`settings_record`) writes them out flat.
* Determinism: a chunk's initial configurations depend only on the seed, the
  object's name and n (``numpy.random.SeedSequence``), so a run over a subset of the
  objects, in any order, gives the same trials.
* Files: a finished chunk is written atomically to
  ``OUT/<chunk folder>/<key>/<object>-<n>.json`` (``key`` hashes every setting that
  changes results); a run with the same settings resumes from those files. The
  results file is written last (:func:`write_files`).
"""

from __future__ import annotations

import hashlib
import json
import math
import time
import zlib
from dataclasses import dataclass, field, fields, replace
from pathlib import Path
from typing import ClassVar

import numpy as np

from drake_grasp.model.composition import COMPOSITIONS
from drake_grasp.model.estimation_types import EstimatorParameters, random_contact_configuration

# ----------------------------------------------------------------------------
# Checks of the settings (ValueError naming the problem).


def object_names(names, lookup, kind: str = "objects") -> tuple:
    """The canonical names of ``names`` (``lookup(name)`` raises for an unknown one), once each."""
    out = []
    for name in names:
        obj = lookup(name)  # ValueError naming the unknown object
        if obj.name not in out:
            out.append(obj.name)
    if not out:
        raise ValueError(f"no {kind} given")
    return tuple(out)


def contact_numbers(values) -> tuple:
    """The numbers of contacts as integers of at least 1, once each, in their order."""
    for n in values:
        if isinstance(n, bool) or int(n) != n or int(n) < 1:
            raise ValueError(f"the number of contacts must be an integer of at least 1, got {n}")
    out = tuple(dict.fromkeys(int(n) for n in values))
    if not out:
        raise ValueError("no numbers of contacts given")
    return out


def trial_count(value) -> int:
    """The number of trials per chunk, an integer of at least 1."""
    if isinstance(value, bool) or int(value) != value or int(value) < 1:
        raise ValueError(f"the number of trials must be an integer of at least 1, got {value}")
    return int(value)


def check_variant(variant: str) -> str:
    """``variant`` if it names a composition (:data:`~drake_grasp.model.behaviours.COMPOSITIONS`)."""
    if variant not in COMPOSITIONS:
        raise ValueError(f"unknown composition variant {variant!r}; choose from {', '.join(COMPOSITIONS)}")
    return variant


def composition_variants(variants) -> tuple:
    """The composition variants, once each, in their order."""
    out = tuple(check_variant(variant) for variant in dict.fromkeys(variants))
    if not out:
        raise ValueError("no composition variants given")
    return out


def settings_key(data: dict, results_format: str) -> str:
    """A 16-hex-digit hash of the settings ``data`` and the results format."""
    data = dict(data, format=results_format)
    return hashlib.sha256(json.dumps(data, sort_keys=True).encode()).hexdigest()[:16]


def check_estimator(parameters, experiment: str = "the batch experiments") -> EstimatorParameters:
    """``parameters`` if they are :class:`~drake_grasp.estimator.loop.EstimatorParameters` without a
    task wrench: the experiments judge their grasps at ``t = 0`` (best residual, force
    bound, equilibrium, force closure)."""
    if not isinstance(parameters, EstimatorParameters):
        raise ValueError(f"the estimator's parameters must be EstimatorParameters, got {parameters!r}")
    if parameters.task_wrench:
        raise ValueError(f"{experiment} judge grasps without a task wrench (t = 0): "
                         f"got task_wrench {list(parameters.task_wrench)}")
    return parameters


def estimator_settings(parameters: EstimatorParameters, names, replaced=()) -> dict:
    """The settings ``names`` of ``parameters`` (in that order; ``luce`` as a dict), then
    every other of its settings that is not at its default, except those ``replaced`` by
    the experiment (the variant of each run, the switching surface of each grid point).

    An experiment's record -- its results' ``config`` and the hash of its chunk folders --
    therefore names every setting that changes its results, and the record of a run at
    the defaults does not change when the estimator gains a setting.
    """
    data, defaults = parameters.to_dict(), EstimatorParameters().to_dict()
    out = {name: data[name] for name in names}
    out.update({name: value for name, value in data.items()
                if name not in out and name not in replaced and value != defaults.get(name)})
    return out


def settings_record(config, estimator_names, replaced=()) -> dict:
    """A configuration's fields as JSON-ready values, in their order (tuples as lists), with
    its ``estimator`` written out in place (:func:`estimator_settings`)."""
    data = {}
    for item in fields(config):
        value = getattr(config, item.name)
        if item.name == "estimator":
            data.update(estimator_settings(value, estimator_names, replaced))
        else:
            data[item.name] = list(value) if isinstance(value, tuple) else value
    return data


def settings_from_record(cls, data: dict):
    """The inverse of :func:`settings_record`: ``cls(**data)`` with the estimator's settings
    gathered into its ``estimator`` and lists as tuples."""
    data = dict(data)
    names = {item.name for item in fields(EstimatorParameters)}
    estimator = EstimatorParameters.from_dict({key: data.pop(key) for key in list(data) if key in names})
    data = {key: tuple(value) if isinstance(value, list) else value for key, value in data.items()}
    return cls(**data, estimator=estimator)


# ----------------------------------------------------------------------------
# The settings of a batch experiment.


@dataclass(frozen=True)
class BatchExperimentConfig:
    """Settings of a batch experiment (the planar and the spatial one extend it).

    Attributes:
        objects: object names.
        contacts: numbers of contacts.
        trials: trials per (object, n).
        seed: seed of the initial configurations.
        variants: compositions to run (``"published"``, ``"improved"``, ...).
        estimator: the estimator's parameters (``gain`` = ``K_WC`` of Eq 37, the stopping
            rule, the switching surface of App D, ...); each run replaces its ``variant``
            by one of ``variants``. No task wrench (:func:`check_estimator`). Its
            ``regrasp`` (the relocation budget) applies to the variants supervised by
            default (``"regrasp"``), which must be among ``variants``; the others run
            without the supervisor.
        measures: judge the grasps (and run the baselines).
        friction: Coulomb coefficient of the force-closure measure.
    """

    #: Version of the results (part of the chunk key).
    RESULTS_FORMAT: ClassVar[str] = "drake_grasp.batch/1"
    #: Folder of the chunk files under ``OUT``.
    CHUNK_FOLDER: ClassVar[str] = "chunks"
    #: The results file under ``OUT``.
    RESULTS_FILE: ClassVar[str] = "results.json"
    #: The tables a run may write beside its results file (with its figures, the files of a
    #: run: those of an earlier run that a run does not write go with its results, :func:`write_files`).
    TABLE_FILES: ClassVar[tuple] = ()
    #: What the objects are called in messages.
    OBJECT_KIND: ClassVar[str] = "objects"
    #: The estimator's settings that the record always holds (:func:`estimator_settings`).
    ESTIMATOR_SETTINGS: ClassVar[tuple] = ("gain", "tolerance", "max_steps", "luce")

    objects: tuple = ()
    contacts: tuple = (2, 3, 4)
    trials: int = 100
    seed: int = 0
    variants: tuple = ("published", "improved")
    estimator: EstimatorParameters = field(default_factory=EstimatorParameters)
    measures: bool = True
    friction: float = 0.5

    @staticmethod
    def get_object(name):
        """The object called ``name`` (ValueError for an unknown one)."""
        raise NotImplementedError

    def __post_init__(self):
        object.__setattr__(self, "objects", object_names(self.objects, self.get_object, self.OBJECT_KIND))
        object.__setattr__(self, "contacts", contact_numbers(self.contacts))
        object.__setattr__(self, "trials", trial_count(self.trials))
        object.__setattr__(self, "variants", composition_variants(self.variants))
        check_estimator(self.estimator)
        if self.estimator.regrasp is not None and not any(
                replace(self.estimator, variant=v, regrasp=None).relocation_budget for v in self.variants):
            raise ValueError("a relocation budget (--regrasp) needs a supervised variant (regrasp) among the "
                             f"variants, got {', '.join(self.variants)}")
        friction = self.friction
        if not isinstance(friction, (int, float)) or not math.isfinite(friction) or friction < 0:
            raise ValueError(f"the friction coefficient must be a non-negative number, got {friction!r}")
        self.check()

    def check(self) -> None:
        """Further checks of an experiment's own settings (ValueError)."""

    def estimator_parameters(self, variant: str) -> EstimatorParameters:
        """The estimator's parameters of the runs of ``variant`` (the relocation budget only for a
        variant supervised by default)."""
        parameters = replace(self.estimator, variant=variant)
        if parameters.regrasp is not None and not replace(parameters, regrasp=None).relocation_budget:
            parameters = replace(parameters, regrasp=None)
        return parameters

    def parameters_record(self) -> dict:
        """``{variant: estimator parameters and composition}`` for the results (and the relocation
        budget of a supervised variant)."""
        out = {}
        for variant in self.variants:
            parameters = self.estimator_parameters(variant)
            out[variant] = {**parameters.to_dict(), "composition": parameters.composition().to_dict()}
            if parameters.relocation_budget:
                out[variant]["relocation_budget"] = parameters.relocation_budget
        return out

    def to_dict(self) -> dict:
        return settings_record(self, self.ESTIMATOR_SETTINGS, replaced=("variant",))

    @classmethod
    def from_dict(cls, data: dict):
        return settings_from_record(cls, data)

    def chunk_key(self) -> str:
        """A hash of every setting that changes a chunk's results (not the lists of objects and n)."""
        data = self.to_dict()
        data.pop("objects")
        data.pop("contacts")
        return settings_key(data, self.RESULTS_FORMAT)


# ----------------------------------------------------------------------------
# Initial configurations.


def initial_contact_configurations(obj, num_contacts: int, trials: int, seed: int) -> np.ndarray:
    """The (trials, n, d) uniformly random initial contact coordinates of one chunk (deterministic).

    :func:`~drake_grasp.estimator.loop.random_contact_configuration` seeded by
    ``(seed, crc32(name), n)``.
    """
    sequence = np.random.SeedSequence([int(seed) & 0xFFFFFFFF, zlib.crc32(obj.name.encode()),
                                       int(num_contacts)])
    return random_contact_configuration(obj, num_contacts, np.random.default_rng(sequence), batch=trials)


def chunk_record(obj, num_contacts: int, started: float, timings: dict, **parts) -> dict:
    """A finished chunk: the object's name, n, the experiment's ``parts`` (trials, ...) in
    their order, the seconds since ``started`` (``time.perf_counter``) and the timings."""
    return {"object": obj.name, "contacts": int(num_contacts), **parts,
            "seconds": time.perf_counter() - started, "timings": timings}


def estimate_variants(config: BatchExperimentConfig, obj, psi0, timings: dict):
    """The estimator from ``psi0`` with each of ``config.variants``: yields ``(variant, result,
    canonical grasp types of the final faces)`` and records each run's seconds in ``timings[variant]``."""
    from drake_grasp.estimator.loop import estimate
    from drake_grasp.experiments.grasp_types import canonical_grasp_types

    for variant in config.variants:
        clock = time.perf_counter()
        result = estimate(obj, psi0, config.estimator_parameters(variant))
        timings[variant] = time.perf_counter() - clock
        yield variant, result, canonical_grasp_types(obj, result.faces)


# ----------------------------------------------------------------------------
# Chunk files and the resumable run.


def chunk_path(out_dir, config: BatchExperimentConfig, object_name: str, num_contacts: int) -> Path:
    return Path(out_dir) / config.CHUNK_FOLDER / config.chunk_key() / f"{object_name}-{num_contacts}.json"


def load_chunk(path: Path, config: BatchExperimentConfig):
    """The chunk stored at ``path`` for these settings, or None (missing, torn or other settings)."""
    try:
        data = json.loads(path.read_text())
    except (OSError, ValueError):
        return None
    if data.get("key") != config.chunk_key() or data.get("trials_per_chunk") != config.trials:
        return None
    return data.get("chunk")


def store_chunk(path: Path, config: BatchExperimentConfig, chunk: dict) -> None:
    """Write a finished chunk atomically, with the settings that made it."""
    from drake_grasp.base.io import atomic_write_json, ensure_directory

    ensure_directory(path.parent)
    atomic_write_json(path, {"key": config.chunk_key(), "trials_per_chunk": config.trials,
                             "config": config.to_dict(), "chunk": chunk})


def default_jobs() -> int:
    """Worker processes used by default: the cores available, at most 2."""
    import os

    try:
        cores = len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not on Linux
        cores = os.cpu_count() or 1
    return max(1, min(2, cores))


def run_chunks(config: BatchExperimentConfig, run_chunk, out_dir=None, progress=None, jobs: int = 1,
               scheduler: str | None = None, execution=None):
    """Run ``run_chunk(config, object_name, n)`` for every (object, n), resuming finished chunks.

    Chunks are independent (each seeds its own trials), so they may run in ``jobs``
    worker processes or on a Dask cluster (:mod:`~drake_grasp.experiments.execution`); the
    results do not depend on where or in which order they run. A chunk's file is written
    (atomically, here) as soon as its result arrives.

    Args:
        config: the settings.
        run_chunk: the experiment's chunk function (of module scope).
        out_dir: folder for chunk files (None: keep everything in memory).
        progress: optional callable ``progress(label)`` after each chunk.
        jobs: worker processes (1: run in this process).
        scheduler: None, ``"local"`` or a Dask scheduler's address
            (:class:`~drake_grasp.experiments.execution.Execution`).
        execution: an open :class:`~drake_grasp.experiments.execution.Execution` to run
            the chunks (instead of ``jobs`` and ``scheduler``).

    Returns:
        ``(chunks, resumed)``: the chunks in the order of ``config.objects`` then
        ``config.contacts``, and how many were read back from files.
    """
    from drake_grasp.experiments.execution import run_tasks

    keys = [(name, n) for name in config.objects for n in config.contacts]
    chunks = {}
    if out_dir is not None:
        for key in keys:
            path = chunk_path(out_dir, config, *key)
            if path.exists():
                chunk = load_chunk(path, config)
                if chunk is not None:
                    chunks[key] = chunk
                    if progress is not None:
                        progress(f"{key[0]} n={key[1]} (resumed)")
    resumed = len(chunks)

    def finish(key, chunk):
        if out_dir is not None:
            store_chunk(chunk_path(out_dir, config, *key), config, chunk)
        chunks[key] = chunk
        if progress is not None:
            progress(f"{key[0]} n={key[1]}")

    pending = {key: (config, *key) for key in keys if key not in chunks}
    if pending:
        run_tasks(run_chunk, pending, on_result=finish, jobs=jobs, scheduler=scheduler, execution=execution)
    return [chunks[key] for key in keys], resumed


def write_files(out_dir, tables: dict, figures: dict, results_file: str, results: dict, quiet: bool = True,
                dpi: int = 110, float_errors=None, execution=None, reusable=(), run_files=()) -> dict:
    """Write an experiment's files into ``out_dir``: the ``tables`` (``{file name: text}``),
    the ``figures`` (``{name: maker}``, drawn into ``<name>.png``, see
    :func:`~drake_grasp.experiments.figure_drawing.write_figures`; with ``execution``, by its
    workers; those named in ``reusable`` depend on the code alone and may come from earlier
    runs) and last ``results`` as ``results_file``.

    Every file is first written into a staging folder and then moved into ``out_dir``, in
    that order (:class:`~drake_grasp.experiments.output_folder.StagedFiles`): the files of a
    previous run stay until this run's are complete, and a complete results file never
    precedes its tables. The files of ``out_dir`` that ``run_files`` names (names and glob
    patterns: every file a run of this kind may write beside its results) and that this run
    does not write are an earlier run's (its figures, when this run draws none; its regrasp
    table, when this run has no regrasp variant) and are removed as this run's results replace
    that run's (:meth:`~drake_grasp.experiments.output_folder.StagedFiles.commit`).

    Returns:
        ``{file name: path}`` in the order written.
    """
    from drake_grasp.base.io import atomic_write_json, atomic_write_text
    from drake_grasp.experiments.output_folder import StagedFiles

    with StagedFiles(out_dir) as staged:
        drawing = None
        if figures:  # drawn by the workers while the tables and the results are written
            from drake_grasp.experiments.figure_drawing import FigureDrawing

            drawing = FigureDrawing(figures, dpi, float_errors, execution, reusable).start()
        for name, text in tables.items():
            atomic_write_text(staged.path(name), text)
        atomic_write_json(staged.path(results_file), results)
        if drawing is not None:
            from drake_grasp.experiments.progress import progress_bar

            with progress_bar(len(figures), "figures", quiet) as bar:
                drawing.finish(staged.folder, progress=lambda name: bar.update())
        return staged.commit([*tables, *(f"{name}.png" for name in figures), results_file], replaces=run_files)
