"""The batch experiment runner: seeded chunks, records, resume, interrupted runs,
agreement with the Drake Diagram, the published Table 1 data and the tables."""

import json
import math
import os
from pathlib import Path

import numpy as np
import pytest

from drake_grasp.model.estimation_types import EstimatorParameters
from drake_grasp.estimator.loop import estimate
from drake_grasp.experiments import runner as runner_module
from drake_grasp.experiments.published import ANALYSIS_TABLE, PACKAGED_TABLE, load_published_table1
from drake_grasp.experiments.runner import ExperimentConfig, initial_configurations, run_chunk, run_experiment
from drake_grasp.experiments.batch import chunk_path
from drake_grasp.experiments.tables import (
    measures_markdown,
    table1_csv,
    table1_markdown,
    table1_rows,
)
from drake_grasp.geometry.catalog import catalog_names, get_object
from drake_grasp.model.sufficiency import sufficiency
from drake_grasp.base.wrench import exact_wrench

REQUIRED = ("object", "contacts", "theta_initial", "theta_final", "steps", "converged", "epsilon",
            "epsilon_fc", "epsilon_mc", "faces", "grasp_type", "variant", "trial")

SMALL = dict(objects=("square", "circle"), contacts=(2, 3), trials=4, seed=3)


def test_initial_configurations_are_seeded_per_object_and_n():
    square = get_object("square")
    a = initial_configurations(square, 3, 10, seed=5)
    np.testing.assert_array_equal(a, initial_configurations(square, 3, 10, seed=5))
    assert a.shape == (10, 3) and np.all((a >= 0) & (a < 2 * math.pi))
    assert not np.allclose(a, initial_configurations(square, 3, 10, seed=6))
    assert not np.allclose(a[:, :2], initial_configurations(square, 2, 10, seed=5))
    assert not np.allclose(a, initial_configurations(get_object("rectangle"), 3, 10, seed=5))


def test_a_chunk_runs_the_estimator_itself(rng):
    config = ExperimentConfig(variants=("published",), measures=False, **SMALL)
    chunk = run_chunk(config, "square", 2)
    theta0 = initial_configurations(get_object("square"), 2, config.trials, config.seed)
    direct = estimate(get_object("square"), theta0, EstimatorParameters())
    assert len(chunk["trials"]) == config.trials
    for index, record in enumerate(chunk["trials"]):
        assert set(REQUIRED) <= set(record)
        assert record["steps"] == int(direct.steps[index])
        np.testing.assert_allclose(record["theta_final"], direct.theta_final[index])
        np.testing.assert_allclose(record["theta_initial"], np.mod(theta0[index], 2 * math.pi))
        # The recorded epsilon is the exact metric of the recorded final angles.
        theta = np.asarray(record["theta_final"])
        exact = sufficiency(exact_wrench(get_object("square"), theta[None, :, None]).w, np.zeros(3))[0]
        assert record["epsilon"] == pytest.approx(exact, abs=1e-12)


def test_records_agree_with_the_drake_diagram():
    from drake_grasp.systems.diagrams import simulate_estimator

    config = ExperimentConfig(variants=("published",), measures=False, objects=("irregular_pentagon",),
                              contacts=(3,), trials=2, seed=11)
    chunk = run_chunk(config, "irregular_pentagon", 3)
    obj = get_object("irregular_pentagon")
    for record in chunk["trials"]:
        diagram = simulate_estimator(obj, np.asarray(record["theta_initial"]), EstimatorParameters())
        assert int(diagram.steps) == record["steps"]
        np.testing.assert_allclose(np.mod(diagram.psi_final[:, 0], 2 * math.pi), record["theta_final"], atol=1e-9)


def test_measures_and_baselines_are_recorded_per_trial():
    config = ExperimentConfig(objects=("square",), contacts=(2,), trials=6, seed=1)
    chunk = run_chunk(config, "square", 2)
    assert chunk["best"]["residual"] < 1e-20 and chunk["best"]["types"] == ["0-2"]
    for record in chunk["trials"]:
        assert {"equilibrium", "force_closure", "ferrari_canny", "best_residual", "best_type"} <= set(record)
        # On the square with two contacts the measures agree: opposite faces through
        # the centre, or nothing.
        assert record["best_residual"] == record["equilibrium"] == (record["grasp_type"] == "0-2")
    methods = {b["method"] for b in chunk["baselines"]}
    assert methods == {"gradient_descent", "nelder_mead", "bfgs"}
    for baseline in chunk["baselines"]:
        assert baseline["evaluations"] > 0
        theta = np.asarray(baseline["theta_final"])
        exact = sufficiency(exact_wrench(get_object("square"), theta[None, :, None]).w, np.zeros(3))[0]
        assert baseline["epsilon"] == pytest.approx(exact, abs=1e-12)


def test_results_record_objects_and_parameters_for_rechecking():
    config = ExperimentConfig(variants=("published", "improved"), measures=False, **SMALL)
    results = run_experiment(config)
    assert results["complete"] is True
    square = next(o for o in results["objects"] if o["name"] == "square")
    np.testing.assert_allclose(square["vertices"], get_object("square").vertices)
    assert results["parameters"]["published"]["gain"] == 0.1
    assert results["parameters"]["improved"]["composition"]["variant"] == "improved"
    assert results["parameters"]["published"]["luce"] == {"r": 0.01, "theta": 0.0, "sigma": 500.0}
    assert len(results["trials"]) == 2 * 2 * 2 * config.trials
    # Anyone can re-run a trial from the file and get the same result.
    record = results["trials"][5]
    params = EstimatorParameters.from_dict({k: v for k, v in results["parameters"][record["variant"]].items()
                                            if k != "composition"})
    again = estimate(get_object(record["object"]), np.asarray(record["theta_initial"]), params)
    assert int(again.steps) == record["steps"]
    # Improved and published coincide on the square, differ on the circle.
    by = {(r["variant"], r["object"], r["contacts"], r["trial"]): r for r in results["trials"]}
    for trial in range(config.trials):
        assert by[("published", "square", 2, trial)]["steps"] == by[("improved", "square", 2, trial)]["steps"]
        assert by[("improved", "circle", 2, trial)]["epsilon"] < 1e-5 < by[("published", "circle", 2, trial)]["epsilon"]


def test_runs_are_deterministic_and_do_not_depend_on_the_object_order_or_workers():
    config = ExperimentConfig(variants=("published",), measures=False, **SMALL)
    first = run_experiment(config)
    swapped = run_experiment(ExperimentConfig(variants=("published",), measures=False,
                                              **{**SMALL, "objects": ("circle", "square")}))
    parallel = run_experiment(config, jobs=2)
    key = lambda r: (r["object"], r["contacts"], r["trial"])
    for other in (swapped, parallel):
        a = sorted(first["trials"], key=key)
        b = sorted(other["trials"], key=key)
        assert [(r["steps"], r["theta_final"]) for r in a] == [(r["steps"], r["theta_final"]) for r in b]


def test_resume_reuses_finished_chunks(tmp_path, monkeypatch):
    config = ExperimentConfig(variants=("published",), measures=False, **SMALL)
    reference = run_experiment(config, tmp_path)
    calls = []
    original = runner_module.run_chunk

    def counting(cfg, name, n):
        calls.append((name, n))
        return original(cfg, name, n)

    monkeypatch.setattr(runner_module, "run_chunk", counting)
    chunk_path(tmp_path, config, "circle", 3).unlink()
    chunk_path(tmp_path, config, "square", 2).write_text('{"key": "trunc')  # a torn file
    resumed = run_experiment(config, tmp_path)
    assert sorted(calls) == [("circle", 3), ("square", 2)]
    assert resumed["resumed_chunks"] == 2
    assert resumed["trials"] == reference["trials"]
    # Other settings never reuse these chunks.
    calls.clear()
    run_experiment(ExperimentConfig(variants=("published",), measures=False, **{**SMALL, "seed": 4}), tmp_path)
    assert len(calls) == 4


def test_an_interrupted_run_leaves_finished_chunks_and_no_results(tmp_path, monkeypatch):
    from drake_grasp.cli import main

    original = runner_module.run_chunk
    done = []

    def interrupted(cfg, name, n):
        if len(done) == 2:
            raise KeyboardInterrupt
        done.append((name, n))
        return original(cfg, name, n)

    monkeypatch.setattr(runner_module, "run_chunk", interrupted)
    args = ["experiment", "--objects", "square", "circle", "--contacts", "2", "3", "--trials", "4", "--seed", "3",
            "--variant", "published", "--skip-measures", "--skip-figures", "--quiet", "--jobs", "1",
            "--out", str(tmp_path)]
    assert main(args) == 130
    assert not (tmp_path / "results.json").exists()
    assert len(list((tmp_path / "chunks").rglob("*.json"))) == 2
    monkeypatch.setattr(runner_module, "run_chunk", original)
    assert main(args) == 0
    results = json.loads((tmp_path / "results.json").read_text())
    assert results["complete"] and results["resumed_chunks"] == 2


def test_the_published_table_is_the_papers_30_rows():
    rows = load_published_table1()
    assert len(rows) == 30
    assert {row.object for row in rows} == set(catalog_names())
    assert all({r.contacts for r in rows if r.object == name} == {2, 3, 4} for name in catalog_names())
    first = rows[0]
    assert (first.paper_name, first.contacts, first.mean_steps, first.std_steps) == ("Circle", 2, 39.45, 10.779118)
    if ANALYSIS_TABLE.exists():
        assert ANALYSIS_TABLE.read_text() == PACKAGED_TABLE.read_text()


def test_the_published_table_matches_the_paper_text():
    # The paper's text is not distributed with the package: give its Markdown file in
    # DRAKE_GRASP_PAPER (or put it at paper/on-line-grasp-estimator.md) to run this check.
    candidates = [Path(__file__).resolve().parents[1] / "paper" / "on-line-grasp-estimator.md"]
    if os.environ.get("DRAKE_GRASP_PAPER"):
        candidates.insert(0, Path(os.environ["DRAKE_GRASP_PAPER"]))
    text = next((p.read_text() for p in candidates if p.is_file()), None)
    if text is None:
        pytest.skip("the paper's text is not here (set DRAKE_GRASP_PAPER to its Markdown file)")
    block = text[text.index("Object\tNumber of contacts"):text.index("Table 1:")]
    printed = []
    for line in block.splitlines()[1:]:
        cells = [c for c in line.split("\t") if c.strip()]
        if len(cells) >= 3:
            printed.append(tuple(float(c) for c in cells[-3:]))
    transcribed = [(float(r.contacts), r.mean_steps, r.std_steps) for r in load_published_table1()]
    assert printed == transcribed


def test_table1_side_by_side_has_every_row_in_the_papers_order():
    config = ExperimentConfig(variants=("published",), measures=False, objects=tuple(catalog_names()),
                              contacts=(2, 3, 4), trials=1, seed=0)
    results = run_experiment(config)
    rows = table1_rows(results)
    assert [(r["object"], r["contacts"]) for r in rows] == [(r.object, r.contacts) for r in load_published_table1()]
    for row in rows:
        entry = [t for t in results["trials"] if t["object"] == row["object"] and t["contacts"] == row["contacts"]]
        assert row["published_mean"] == pytest.approx(np.mean([t["steps"] for t in entry]))
        assert row["published_ratio"] == pytest.approx(row["published_mean"] / row["paper_mean"])
    markdown = table1_markdown(results)
    assert markdown.count("\n") == 32
    assert len(table1_csv(results).splitlines()) == 31


def test_measures_table_reports_every_rate():
    config = ExperimentConfig(objects=("square",), contacts=(2,), trials=3, seed=2, variants=("published",))
    text = measures_markdown(run_experiment(config))
    assert "GD: best" in text and "NM: best" in text and "BFGS: best" in text and "equil." in text


@pytest.mark.parametrize("kwargs,message", [
    ({"objects": ("dodecagon",)}, "unknown object"), ({"contacts": (0,)}, "at least 1"),
    ({"trials": 0}, "at least 1"), ({"variants": ("bogus",)}, "variant"),
    ({"estimator": lambda: EstimatorParameters(gain=-1.0)}, "gain"), ({"friction": -0.1}, "friction"),
    ({"objects": ("square", "cube")}, "objects: cube not planar.*run_spatial_experiment"),
])
def test_bad_settings_are_value_errors(kwargs, message):
    with pytest.raises(ValueError, match=message):
        ExperimentConfig(**{key: value() if callable(value) else value for key, value in kwargs.items()})
