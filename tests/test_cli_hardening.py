"""The command line under bad and extreme input: every refusal is one line on stderr naming the
option, with status 2, no traceback and no warning; numbers are taken as written (negative ones
included), lists in one syntax, angles reduced to one turn, and no NaN or infinity reaches a
result."""

import json
import math
import time
import warnings

import numpy as np
import pytest

from drake_grasp.cli import main


def run(arguments, capsys):
    """``drake-grasp ARGUMENTS`` in this process: ``(status, stdout, stderr, warnings raised)``."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            status = main([str(a) for a in arguments])
        except SystemExit as exit_info:  # argparse refuses with SystemExit(2)
            status = exit_info.code
    out, err = capsys.readouterr()
    return status, out, err, [str(w.message) for w in caught]


def refused(arguments, capsys, *fragments):
    """Assert that ``arguments`` are refused in one line holding every fragment; return it."""
    status, out, err, caught = run(arguments, capsys)
    assert status == 2, (status, out, err)
    assert len(err.strip().splitlines()) == 1 and err.endswith("\n"), err
    assert "Traceback" not in err and not caught, (err, caught)
    for fragment in fragments:
        assert fragment in err, err
    return err


def succeeded(arguments, capsys):
    """Assert that ``arguments`` succeed silently on stderr; return the stdout."""
    status, out, err, caught = run(arguments, capsys)
    assert status == 0 and err == "" and not caught, (status, err, caught)
    return out


def strict_json(text):
    """``text`` parsed as strict JSON (NaN and Infinity are refused)."""
    def refuse(constant):
        raise AssertionError(f"{constant} is not JSON")

    return json.loads(text, parse_constant=refuse)


# -- Tracebacks ---------------------------------------------------------------------------


@pytest.mark.parametrize("measures", [[], ["--skip-measures"]])
def test_an_experiment_with_one_contact_on_a_polygon_runs(measures, tmp_path, capsys):
    out = succeeded(["experiment", "--objects", "square", "--contacts", "1", "--trials", "3", "--quiet",
                     "--skip-figures", "--json", "--out", tmp_path, *measures], capsys)
    assert strict_json(out)["trials"] == 6  # published and improved
    trials = strict_json((tmp_path / "results.json").read_text())["trials"]
    assert {len(trial["theta_initial"]) for trial in trials} == {1}
    assert sorted({trial["trial"] for trial in trials}) == [0, 1, 2]


def test_figures_refuses_a_results_file_that_is_not_an_object(tmp_path, capsys):
    (tmp_path / "list.json").write_text("[1, 2]")
    refused(["figures", "--results", tmp_path / "list.json", "--out", tmp_path / "D", "--quiet"], capsys,
            "--results", "list.json", "JSON list", "an experiment's results.json")
    assert not (tmp_path / "D").exists()


def test_figures_refuses_a_results_file_as_the_sweep_before_drawing(tmp_path, capsys):
    results = tmp_path / "results.json"
    results.write_text(json.dumps({"format": "drake_grasp.experiment/1", "complete": True,
                                   "config": {}, "trials": []}))
    refused(["figures", "--results", results, "--sweep", results, "--out", tmp_path / "D", "--quiet"], capsys,
            "--sweep", "results.json", "not a sweep's sweep.json")
    assert not (tmp_path / "D").exists()


# -- More than one line on stderr -------------------------------------------------------


@pytest.mark.parametrize("vertices", ["0,0 1e300,0 1e300,1e300 0,1e300", "0,0 1e200,0 0,1e-200"])
def test_vertices_out_of_the_float_range_are_refused_without_warnings(vertices, capsys):
    refused(["estimate", "--vertices", vertices, "--contacts", "2"], capsys, "vertices must lie within")


def test_a_polygon_too_small_to_compute_with_is_refused(capsys):
    refused(["estimate", "--vertices", "0,0 1e-60,0 0,1e-60", "--contacts", "2"], capsys, "too small")


def test_simulate_checks_its_html_path_before_starting_anything(tmp_path, capsys, caplog, monkeypatch):
    import pydrake.geometry

    def no_meshcat(*args, **kwargs):
        raise AssertionError("Meshcat started")

    monkeypatch.setattr(pydrake.geometry, "Meshcat", no_meshcat)
    blocker = tmp_path / "file"
    blocker.write_text("x")
    refused(["simulate", "--object", "square", "--fingers", "2", "--no-hold", "--quiet",
             "--html", blocker / "x.html"], capsys, "--html", "cannot create output folder")
    refused(["simulate", "--object", "square", "--fingers", "2", "--no-hold", "--quiet",
             "--html", tmp_path], capsys, "--html", "is a folder")
    refused(["reflex", "--html", blocker / "x.html"], capsys, "--html")


def test_an_html_recording_alone_starts_no_announced_meshcat(caplog):
    import argparse
    import logging

    from drake_grasp.commands.common import meshcat_for

    assert meshcat_for(argparse.Namespace(meshcat=False, html=None)) is None
    with caplog.at_level(logging.INFO, logger="drake"):
        recorder = meshcat_for(argparse.Namespace(meshcat=False, html="x.html"))
    assert recorder is not None and "localhost" in recorder.web_url()
    assert not [record for record in caplog.records if "Meshcat" in record.getMessage()]


# -- Exit 0 with a wrong result ---------------------------------------------------------


@pytest.mark.parametrize("huge", ["1e300", "1e17"])
def test_a_huge_initial_angle_runs_from_the_angle_it_reports(huge, capsys):
    record = strict_json(succeeded(["estimate", "--object", "square", "--theta0", f"{huge},1", "--json"], capsys))
    assert record["theta_initial"][0] == pytest.approx(math.fmod(float(huge), 2 * math.pi) % (2 * math.pi),
                                                       abs=1e-12)
    assert record["converged"] and record["epsilon"] <= 2.0
    again = strict_json(succeeded(["estimate", "--object", "square", "--theta0",
                                   ",".join(map(repr, record["theta_initial"])), "--json"], capsys))
    assert again == record


def test_a_huge_initial_elevation_is_named_on_the_canonical_branch(capsys):
    record = strict_json(succeeded(["estimate", "--object", "cube", "--theta0", "0.1,2,4", "--phi0", "1e300,0,0",
                                    "--json"], capsys))
    assert record["converged"]
    assert all(0 <= t < 2 * math.pi for t in record["theta_initial"])
    assert all(abs(p) <= math.pi / 2 for p in record["phi_initial"])
    direction = lambda t, p: np.array([math.cos(t) * math.cos(p), math.sin(t) * math.cos(p), math.sin(p)])
    np.testing.assert_allclose(direction(record["theta_initial"][0], record["phi_initial"][0]),
                               direction(0.1, 1e300), atol=1e-12)


def test_angles_on_the_branch_are_kept_bit_for_bit():
    from drake_grasp.model.estimation_types import one_turn_configuration

    rng = np.random.default_rng(5)
    planar = rng.uniform(0, 2 * math.pi, (50, 3, 1))
    spatial = np.stack([rng.uniform(0, 2 * math.pi, (50, 3)), np.arcsin(rng.uniform(-1, 1, (50, 3)))], -1)
    for psi in (planar, spatial):
        assert np.array_equal(one_turn_configuration(psi), psi)
    reduced = one_turn_configuration(np.array([[-0.5], [7.0], [-1e-20], [1e300]]))[:, 0]
    assert np.all((reduced >= 0) & (reduced < 2 * math.pi))
    np.testing.assert_allclose(reduced[:2], [2 * math.pi - 0.5, 7.0 - 2 * math.pi], atol=1e-15)


@pytest.mark.parametrize("arguments, fragments", [
    (["--luce-sigma", "1e308"], ["--luce-sigma", "too large"]),
    (["--luce-sigma", "1e200", "--luce-r", "1e200"], ["--luce-r", "too large"]),
    (["--gain", "1e300"], ["--gain", "at most"]),
    (["--gain", "1e400"], ["--gain", "finite"]),
    (["--luce-theta", "inf"], ["--luce-theta", "finite"]),
])
def test_settings_that_would_leave_the_floats_are_refused(arguments, fragments, capsys):
    refused(["estimate", "--object", "square", "--contacts", "2", "--json", *arguments], capsys, *fragments)


def test_json_files_and_output_are_strict(tmp_path):
    from drake_grasp.base.io import atomic_write_json, json_text

    with pytest.raises(ValueError, match=r"r\.json: trials\[1\]\.epsilon is not a finite number"):
        atomic_write_json(tmp_path / "r.json", {"trials": [{"epsilon": 0.5}, {"epsilon": math.nan}]})
    assert not list(tmp_path.iterdir())
    with pytest.raises(ValueError, match="not a finite number"):
        json_text([1.0, math.inf])
    assert json_text({"a": [1.0, None]}) == '{"a": [1.0, null]}'


# -- Slow ---------------------------------------------------------------------------------


def test_a_thousand_vertex_polygon_estimate_starts_within_a_second():
    from drake_grasp.systems.diagrams import simulate_estimator
    from drake_grasp.model.estimation_types import EstimatorParameters
    from drake_grasp.geometry.polygons import ConvexPolygon, parse_vertices

    angles = 2 * math.pi * np.arange(1000) / 1000  # the regular 1000-gon: 2000 symmetries
    text = " ".join(f"{x!r},{y!r}" for x, y in zip((0.05 * np.cos(angles)).tolist(),
                                                    (0.05 * np.sin(angles)).tolist()))
    simulate_estimator(ConvexPolygon(parse_vertices("0,0 1,0 0,1")), [0.1, 2.0], EstimatorParameters(max_steps=1))
    start = time.process_time()
    polygon = ConvexPolygon(parse_vertices(text), name="custom")
    result = simulate_estimator(polygon, [0.3, 2.5, 4.4], EstimatorParameters(max_steps=1))
    assert time.process_time() - start < 1.0
    assert polygon.symmetry.rotation_order == 1000 and int(result.steps) == 1


# -- Unhelpful or silent --------------------------------------------------------------------


@pytest.mark.parametrize("written, joined", [
    (["--theta0", "-0.5,1"], ["--theta0=-0.5,1"]),
    (["--theta0", "-0.5", "1"], ["--theta0=-0.5,1"]),
    (["--theta0", "-pi/8,1"], [f"--theta0={-math.pi / 8!r},1"]),
    (["--theta0", "0.1,3", "--bias", "-0.1,0,0"], ["--theta0=0.1,3", "--bias=-0.1,0,0"]),
    (["--theta0", "0.1,3", "--luce-theta", "-0.3"], ["--theta0=0.1,3", "--luce-theta=-0.3"]),
    (["--vertices", "-0.05,-0.05 0.05,-0.05 0.05,0.05 -0.05,0.05", "--theta0", "0.1,3"],
     ["--vertices=-0.05,-0.05 0.05,-0.05 0.05,0.05 -0.05,0.05", "--theta0=0.1,3"]),
    (["--vertices", "-0.05,-0.05", "0.05,-0.05", "0.05,0.05", "-0.05,0.05", "--theta0", "0.1,3"],
     ["--vertices=-0.05,-0.05 0.05,-0.05 0.05,0.05 -0.05,0.05", "--theta0=0.1,3"]),
    (["--object", "cube", "--theta0", "0.1,3", "--phi0", "-0.2,0.4"],
     ["--object", "cube", "--theta0=0.1,3", "--phi0=-0.2,0.4"]),
])
def test_negative_numbers_work_as_written(written, joined, capsys):
    first = strict_json(succeeded(["estimate", *written, "--json"], capsys))
    assert first == strict_json(succeeded(["estimate", *joined, "--json"], capsys))


def test_a_negative_sweep_angle_works_as_written(capsys, tmp_path):
    from drake_grasp.cli import build_parser

    args = build_parser().parse_args(["sweep", "--theta", "-pi/8", "0", "-0.5", "--r", "0", "--sigma", "500"])
    assert args.theta == [-math.pi / 8, 0.0, -0.5]
    args = build_parser().parse_args(["sweep", "--theta", "-pi/8,-9"])
    assert args.theta == [-math.pi / 8, math.remainder(-9.0, 2 * math.pi)]


def test_a_sweep_with_one_contact_runs(tmp_path, capsys):
    out = succeeded(["sweep", "--objects", "square", "--contacts", "1", "--trials", "2", "--r", "0", "--theta", "0",
                     "--sigma", "500", "--skip-figures", "--quiet", "--json", "--out", tmp_path], capsys)
    assert strict_json(out)["points"] == 1


def test_a_sweep_on_a_solid_names_what_it_supports(tmp_path, capsys):
    refused(["sweep", "--objects", "square,cube", "--out", tmp_path, "--quiet"], capsys,
            "--objects", "planar objects", "square", "cube is a solid")


@pytest.mark.parametrize("command", [
    ["estimate"], ["experiment", "--objects", "square"], ["sweep", "--objects", "square"], ["figures"],
    ["simulate", "--object", "square", "--fingers", "2"],
])
def test_a_negative_seed_names_the_seed(command, capsys):
    refused([*command, "--seed", "-1"], capsys, "--seed", "non-negative")


@pytest.mark.parametrize("arguments, fragments", [
    (["estimate", "--theta0", "0.1,,2"], ["--theta0", "empty item"]),
    (["estimate", "--theta0", "0.1,2,"], ["--theta0", "empty item"]),
    (["estimate", "--object", ""], ["--object", "empty"]),
    (["estimate", "--vertices", " "], ["--vertices", "empty"]),
    (["estimate", "--out", ""], ["--out", "empty"]),
    (["experiment", "--out", ""], ["--out", "empty"]),
    (["figures", "--out", ""], ["--out", "empty"]),
    (["simulate", "--object", "square", "--fingers", "2", "--out", ""], ["--out", "empty"]),
    (["experiment", "--objects", "square,,circle"], ["--objects", "empty item"]),
    (["experiment", "--variant", "published,bogus"], ["--variant", "bogus"]),
    (["convexity", "--claims", ""], ["--claims", "empty"]),
    (["reflex", "--angle=--", "--duration", "-1"], ["--angle", "not '--'"]),
    (["estimate", "--contacts=--"], ["--contacts", "not '--'"]),
    (["experiment", "--objects=--"], ["--objects", "not '--'"]),
    (["sweep", "--sigma=--"], ["--sigma", "not '--'"]),
])
def test_malformed_values_are_refused(arguments, fragments, capsys):
    refused(arguments, capsys, *fragments)


def test_experiment_refuses_zero_jobs_before_creating_anything(tmp_path, capsys):
    refused(["experiment", "--jobs", "0", "--objects", "square", "--out", tmp_path / "new", "--quiet"], capsys,
            "--jobs")
    assert not (tmp_path / "new").exists()


@pytest.mark.parametrize("command", ["experiment", "sweep"])
def test_lists_take_commas_and_spaces_alike(command):
    from drake_grasp.cli import build_parser

    parser = build_parser()
    spaced = parser.parse_args([command, "--objects", "square", "circle", "--contacts", "2", "3"])
    commas = parser.parse_args([command, "--objects", "square,circle", "--contacts", "2,3"])
    mixed = parser.parse_args([command, "--objects", "square, circle", "--contacts", "2", "3"])
    assert spaced.objects == commas.objects == mixed.objects == ["square", "circle"]
    assert spaced.contacts == commas.contacts == mixed.contacts == [2, 3]


def test_an_experiment_on_comma_separated_objects_runs_them(tmp_path, capsys):
    out = succeeded(["experiment", "--objects", "square,circle", "--contacts", "2", "--trials", "1", "--quiet",
                     "--skip-measures", "--skip-figures", "--variant", "published", "--json", "--out", tmp_path],
                    capsys)
    assert sorted(row["object"] for row in strict_json(out)["table1"]) == ["circle", "square"]


def test_estimates_into_one_folder_never_replace_each_other(tmp_path, capsys):
    succeeded(["estimate", "--object", "square", "--seed", "1", "--out", tmp_path], capsys)
    out = succeeded(["estimate", "--object", "square", "--seed", "2", "--out", tmp_path, "--json"], capsys)
    assert sorted(path.name for path in tmp_path.iterdir()) == [
        "estimate_square_2-2.json", "estimate_square_2-2.png", "estimate_square_2.json", "estimate_square_2.png"]
    first, second = (strict_json((tmp_path / name).read_text())
                     for name in ("estimate_square_2.json", "estimate_square_2-2.json"))
    assert first["theta_initial"] != second["theta_initial"]
    assert second == strict_json(out) and second["figure"] == str(tmp_path / "estimate_square_2-2.png")


def test_a_reserved_name_skips_taken_files_and_their_companions(tmp_path):
    from drake_grasp.base.io import reserve_file

    (tmp_path / "run.png").write_bytes(b"")
    first = reserve_file(tmp_path, "run", ".json", ".png")
    second = reserve_file(tmp_path, "run", ".json", ".png")
    assert (first.name, second.name) == ("run-2.json", "run-3.json") and first.exists() and second.exists()


def test_a_run_whose_angles_outgrow_the_tolerance_is_refused():
    from types import SimpleNamespace

    from drake_grasp.commands.estimate import check_precision
    from drake_grasp.model.estimation_types import EstimatorParameters

    check_precision(SimpleNamespace(psi_final=np.array([[1e8]])), EstimatorParameters(tolerance=1e-300))
    with pytest.raises(ValueError, match="--gain 1e"):
        check_precision(SimpleNamespace(psi_final=np.array([[1e13]])), EstimatorParameters(gain=1e6))


def test_a_run_larger_than_the_memory_is_one_line(capsys, monkeypatch):
    import drake_grasp.model.estimation_types

    def no_memory(*args, **kwargs):
        raise MemoryError

    monkeypatch.setattr(drake_grasp.model.estimation_types, "random_contact_configuration", no_memory)
    refused(["estimate", "--contacts", "1000000000"], capsys, "out of memory", "--contacts")


def test_the_polygon_benchmark_prints_its_figure(capsys):
    import importlib.util
    from pathlib import Path

    path = Path(__file__).resolve().parents[1] / "analysis" / "bench_polygon.py"
    spec = importlib.util.spec_from_file_location("bench_polygon", path)
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    assert bench.main(["--sizes", "40", "1000", "--repeat", "1"]) == 0
    out = capsys.readouterr().out
    rows = [line.split() for line in out.splitlines()[1:] if line.split()[0] in ("regular", "irregular")]
    assert [(row[0], row[1], row[-1]) for row in rows] == [
        ("regular", "40", "40"), ("irregular", "40", "1"), ("regular", "1000", "1000"), ("irregular", "1000", "1")]
    assert "1000-vertex polygon: first step after" in out
