"""What the batch experiments share: the loop of steps and its stopping rule, the checks of
the settings, the defaults taken from the estimator, seeding, chunk files and the run."""

import json
import math

import numpy as np
import pytest

from drake_grasp.model.composition import LuceParameters
from drake_grasp.model.estimation_types import EstimatorParameters
from drake_grasp.estimator.loop import iterate_until_converged
from drake_grasp.experiments.batch import (
    chunk_path,
    contact_numbers,
    initial_contact_configurations,
    object_names,
    run_chunks,
    trial_count,
)
from drake_grasp.experiments.runner import ExperimentConfig, initial_configurations
from drake_grasp.experiments.sweep import SweepConfig
from drake_grasp.experiments.spatial import SpatialExperimentConfig
from drake_grasp.geometry.catalog import get_object


def test_the_loop_stops_each_trial_at_its_first_small_step():
    # Halving the distance to 0: step k moves by d0 / 2^k, so a trial stops at the
    # first k with |d0| / 2^k < tolerance, having applied that step.
    start = np.array([1.0, 0.3, -4e-4, 2.0])
    psi = start.reshape(-1, 1, 1).copy()
    seen = []

    def halve(current, active):
        seen.append(active.copy())
        return -0.5 * current

    steps, converged = iterate_until_converged(psi, halve, tolerance=1e-3, max_steps=100)
    expected = [next(k for k in range(1, 100) if abs(d) / 2**k < 1e-3) for d in start]
    assert steps.tolist() == expected and converged.all()
    np.testing.assert_allclose(psi[:, 0, 0], start / 2.0 ** np.array(expected))
    # A trial leaves the running set right after its last step.
    assert [len(a) for a in seen] == [sum(k > j for k in expected) for j in range(max(expected))]


def test_the_loop_cap_leaves_trials_unconverged():
    psi = np.array([[[1.0]], [[1e-9]]])
    steps, converged = iterate_until_converged(psi, lambda current, active: -0.01 * current, 1e-6, 5)
    assert steps.tolist() == [5, 1] and converged.tolist() == [False, True]


def test_experiment_system_and_command_defaults_are_the_estimators():
    from drake_grasp.cli import build_parser
    from drake_grasp.commands.common import estimator_parameters
    from drake_grasp.systems.behaviour_systems import ContactConfigurationIntegrator

    estimator = EstimatorParameters()
    expected = (estimator.gain, estimator.tolerance, estimator.max_steps)
    integrator = ContactConfigurationIntegrator(2)
    settings = [(p.gain, p.tolerance, p.max_steps) for p in (ExperimentConfig().estimator,
                                                               SpatialExperimentConfig().estimator,
                                                               SweepConfig().estimator, integrator)]
    assert settings == [expected] * 4
    parser = build_parser()
    for command in (["estimate"], ["experiment"], ["sweep"]):
        parameters = estimator_parameters(parser.parse_args(command))
        assert (parameters.gain, parameters.tolerance, parameters.max_steps) == expected
        assert parameters.luce == LuceParameters()
    parameters = estimator_parameters(parser.parse_args(["experiment", "--gain", "0.3", "--luce-sigma", "50"]))
    assert parameters.gain == 0.3 and parameters.luce.sigma == 50.0
    assert parameters.luce.r == LuceParameters().r


def test_setting_checks_name_the_problem():
    assert object_names(["Square", "square", "circle"], get_object) == ("square", "circle")
    with pytest.raises(ValueError, match="no solids given"):
        object_names([], get_object, "solids")
    assert contact_numbers([3, 2.0, 3]) == (3, 2)
    for bad in ([0], [2.5], [True], []):
        with pytest.raises(ValueError, match="contacts"):
            contact_numbers(bad)
    assert trial_count(5.0) == 5 and isinstance(trial_count(5.0), int)
    with pytest.raises(ValueError, match="trials"):
        trial_count(0)
    # The sweep checks its settings as the experiments do.
    assert SweepConfig(objects=("square",), trials=4.0).trials == 4
    with pytest.raises(ValueError, match="no numbers of contacts"):
        SweepConfig(contacts=())
    with pytest.raises(ValueError, match="variant"):
        SweepConfig(estimator=EstimatorParameters(variant="bogus"))
    with pytest.raises(ValueError, match="descent gain"):
        SpatialExperimentConfig(descent_gain=0.0)


def test_planar_initial_configurations_are_the_angles_of_the_shared_ones():
    square = get_object("square")
    psi = initial_contact_configurations(square, 3, 7, seed=9)
    assert psi.shape == (7, 3, 1)
    np.testing.assert_array_equal(initial_configurations(square, 3, 7, seed=9), psi[..., 0])
    assert np.all((psi >= 0) & (psi < 2 * math.pi))


def _fake_chunk(config, name, n):
    rng = np.random.default_rng([config.seed, n, len(name)])
    return {"object": name, "contacts": n, "value": float(rng.uniform())}


def test_run_chunks_keeps_the_order_resumes_and_does_not_depend_on_jobs(tmp_path):
    config = ExperimentConfig(objects=("square", "circle"), contacts=(3, 2), trials=2, measures=False)
    labels = []
    chunks, resumed = run_chunks(config, _fake_chunk, tmp_path, progress=labels.append)
    assert [(c["object"], c["contacts"]) for c in chunks] == [("square", 3), ("square", 2), ("circle", 3),
                                                              ("circle", 2)]
    assert resumed == 0 and len(labels) == 4
    parallel, _ = run_chunks(config, _fake_chunk, None, jobs=2)
    assert parallel == chunks
    chunk_path(tmp_path, config, "circle", 3).unlink()
    calls = []

    def counting(cfg, name, n):
        calls.append((name, n))
        return _fake_chunk(cfg, name, n)

    again, resumed = run_chunks(config, counting, tmp_path)
    assert again == chunks and resumed == 3 and calls == [("circle", 3)]
    # Other settings (another key, another folder) reuse nothing.
    other = SpatialExperimentConfig(objects=("cube",), contacts=(3,), trials=2)
    assert chunk_path(tmp_path, other, "cube", 3).parts[-3] == "spatial-chunks"
    assert config.chunk_key() != ExperimentConfig(objects=("square",), trials=3).chunk_key()
    assert config.chunk_key() == ExperimentConfig(objects=("rectangle",), contacts=(4,), trials=2,
                                                  measures=False).chunk_key()


def test_configurations_hold_the_estimators_parameters_and_record_them_flat():
    from drake_grasp.experiments.batch import estimator_settings

    parameters = EstimatorParameters(gain=0.2, max_steps=300, luce=LuceParameters(sigma=50.0))
    config = ExperimentConfig(objects=("square",), variants=("published", "improved"), estimator=parameters)
    assert config.estimator is parameters
    assert [config.estimator_parameters(v) for v in config.variants] == [
        EstimatorParameters(gain=0.2, max_steps=300, luce=LuceParameters(sigma=50.0), variant=v)
        for v in ("published", "improved")]
    # The record: the keys every results file has had, in their order, the estimator's flat.
    data = config.to_dict()
    assert list(data) == ["objects", "contacts", "trials", "seed", "variants", "gain", "tolerance", "max_steps",
                          "luce", "measures", "friction"]
    assert data["gain"] == 0.2 and data["max_steps"] == 300 and data["luce"]["sigma"] == 50.0
    assert ExperimentConfig.from_dict(data) == config
    assert list(SpatialExperimentConfig().to_dict())[-1] == "descent_gain"
    # Another setting of the estimator joins the record, and the key, only when it is not at its default.
    floor = EstimatorParameters(floor=2 * EstimatorParameters().floor)
    assert "floor" not in config.to_dict() and estimator_settings(floor, ("gain",))["floor"] == floor.floor
    other = ExperimentConfig(objects=("square",), estimator=floor)
    assert other.to_dict()["floor"] == floor.floor and ExperimentConfig.from_dict(other.to_dict()) == other
    assert other.chunk_key() != ExperimentConfig(objects=("square",)).chunk_key()
    # The sweep: the variant of the grid's runs, and each point's switching surface.
    sweep = SweepConfig(objects=("square",), estimator=EstimatorParameters(variant="improved", gain=0.2))
    assert list(sweep.to_dict())[-4:] == ["variant", "gain", "tolerance", "max_steps"]
    assert SweepConfig.from_dict(sweep.to_dict()) == sweep
    point = LuceParameters(r=0.03, theta=0.1, sigma=5.0)
    assert sweep.estimator_parameters(point) == EstimatorParameters(variant="improved", gain=0.2, luce=point)


@pytest.mark.parametrize("make, message", [
    (lambda: ExperimentConfig(estimator={"gain": 0.1}), "EstimatorParameters"),
    (lambda: ExperimentConfig(estimator=EstimatorParameters(task_wrench=(0.1, 0.0, 0.0))), "task wrench"),
    (lambda: SpatialExperimentConfig(estimator=EstimatorParameters(task_wrench=(0.1,) * 6)), "task wrench"),
    (lambda: SweepConfig(estimator=EstimatorParameters(task_wrench=(0.1, 0.0, 0.0))), "task wrench"),
    (lambda: SweepConfig(estimator=EstimatorParameters(luce=LuceParameters(r=0.03))), "switching surface"),
])
def test_estimator_settings_the_experiments_cannot_honour_are_value_errors(make, message):
    with pytest.raises(ValueError, match=message):
        make()


def test_the_variant_choices_are_the_composition_registry():
    from drake_grasp.model.composition import COMPOSITIONS
    from drake_grasp.cli import build_parser

    subcommands = build_parser()._subparsers._group_actions[0].choices
    for command in ("estimate", "experiment", "sweep"):
        action = next(a for a in subcommands[command]._actions if a.dest == "variant")
        assert tuple(action.choices) == tuple(COMPOSITIONS), command


def test_an_experiments_files_are_its_tables_its_figures_then_its_results(tmp_path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from drake_grasp.experiments.batch import write_files

    def drawing():
        figure, ax = plt.subplots(figsize=(2, 2))
        ax.plot([0, 1], [1, 0])
        return figure

    paths = write_files(tmp_path, {"a.md": "| a |\n", "b.csv": "b\n"}, {"line": drawing}, "out.json",
                        {"complete": True})
    assert list(paths) == ["a.md", "b.csv", "line.png", "out.json"]
    assert (tmp_path / "a.md").read_text() == "| a |\n"
    assert (tmp_path / "line.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert json.loads((tmp_path / "out.json").read_text()) == {"complete": True}
    assert write_files(tmp_path, {}, {}, "only.json", {})["only.json"] == str(tmp_path / "only.json")
