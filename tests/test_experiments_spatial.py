"""Experiments on solids: the force bound, the exact-metric descent, the 6-D measures
(Principle 3.1), determinism, resume and the tables."""

import json
import math

import numpy as np
import pytest

from drake_grasp.commands.common import split_object_names
from drake_grasp.model.estimation_types import EstimatorParameters
from drake_grasp.experiments.baselines import exact_metric_descent
from drake_grasp.experiments.batch import initial_contact_configurations
from drake_grasp.experiments.spatial import (
    SpatialExperimentConfig,
    force_residual_bound,
    grasp_measures,
    run_chunk,
    run_spatial_experiment,
    write_spatial_outputs,
)
from drake_grasp.experiments.tables import spatial_table_markdown
from drake_grasp.geometry.catalog import get_solid
from drake_grasp.model.sufficiency import sufficiency
from drake_grasp.base.wrench import exact_wrench
from scalar_helpers import assert_one_line_error


def test_force_bound_of_the_platonic_solids():
    cube, tetrahedron, octahedron = (get_solid(n) for n in ("cube", "regular_tetrahedron", "octahedron"))
    # Three unit axis normals never cancel: the best leaves one unit normal, |sum/3|^2 = 1/9
    # (faces 1 = +x, 2 = +y, 3 = -x: two opposite and one alone, or +x twice and -x once).
    bound, sets = force_residual_bound(cube, 3)
    assert bound == pytest.approx(1 / 9)
    assert (1, 2, 3) in sets and (1, 1, 3) in sets and (1, 2, 5) not in sets  # +x +y +z: 1/3
    assert force_residual_bound(cube, 4)[0] == pytest.approx(0, abs=1e-15)
    # The regular tetrahedron's four normals sum to zero; any three sum to minus the fourth.
    bound, sets = force_residual_bound(tetrahedron, 4)
    assert bound == pytest.approx(0, abs=1e-15) and (0, 1, 2, 3) in sets
    assert force_residual_bound(tetrahedron, 3)[0] == pytest.approx(1 / 9)
    assert force_residual_bound(octahedron, 3)[0] == pytest.approx(1 / 9)
    assert force_residual_bound(get_solid("sphere"), 3) == (0.0, [])


def test_force_bound_is_below_every_reachable_residual(rng):
    solid = get_solid("prism_irregular_triangle")
    for n in (3, 4):
        bound, _ = force_residual_bound(solid, n)
        psi = np.stack([rng.uniform(0, 2 * np.pi, (4000, n)), np.arcsin(rng.uniform(-1, 1, (4000, n)))], -1)
        assert sufficiency(exact_wrench(solid, psi).w, np.zeros(6)).min() >= bound - 1e-12


def test_exact_metric_descent_goes_down_and_stops_where_the_gradient_vanishes():
    solid = get_solid("octahedron")
    psi0 = initial_contact_configurations(solid, 4, 12, seed=3)
    outcome = exact_metric_descent(solid, psi0, max_steps=3000)
    start = sufficiency(exact_wrench(solid, psi0).w, np.zeros(6))
    assert np.all(outcome.epsilon <= start + 1e-15)
    assert np.all(outcome.converged)
    assert np.any(outcome.epsilon < start - 0.05)
    with pytest.raises(ValueError, match=r"\(trials, n, 2\)"):
        exact_metric_descent(solid, psi0[..., 0])


def test_initial_configurations_are_deterministic_and_uniform_on_the_sphere():
    solid = get_solid("cube")
    a = initial_contact_configurations(solid, 3, 2000, seed=1)
    np.testing.assert_array_equal(a, initial_contact_configurations(solid, 3, 2000, seed=1))
    assert not np.array_equal(a, initial_contact_configurations(solid, 3, 2000, seed=2))
    # Uniform directions: z = sin(phi) is uniform on [-1, 1] (mean 0, variance 1/3).
    z = np.sin(a[..., 1])
    assert abs(z.mean()) < 0.03 and abs(z.var() - 1 / 3) < 0.02


def test_measures_of_principle_3_1_on_known_grasps():
    cube = get_solid("cube")
    # Four contacts at the centres of +x, -x, +y, -y: a null space, frictionless equilibrium,
    # force closure with friction, never without (rank 3 < 6).
    psi = np.array([[0.0, 0.0], [np.pi, 0.0], [np.pi / 2, 0.0], [-np.pi / 2, 0.0]])
    measures = grasp_measures(cube, psi, friction=0.5)
    assert measures["equilibrium"] and measures["rank"] == 2  # f_x, f_y only
    assert measures["force_closure"] and measures["ferrari_canny"] > 0
    assert not measures["frictionless_force_closure"]
    # Three contacts on +x, -x, +y: no equilibrium (the +y force is alone) but force closure with friction.
    psi = np.array([[0.0, 0.0], [np.pi, 0.0], [np.pi / 2, 0.0]])
    measures = grasp_measures(cube, psi, friction=0.5)
    assert not measures["equilibrium"] and measures["force_closure"]
    # Two opposite contacts: equilibrium, but point contacts with friction cannot resist a
    # torque about the line through them -- not force closure (Principle 3.1 asks for soft fingers).
    measures = grasp_measures(cube, np.array([[0.0, 0.0], [np.pi, 0.0]]), friction=0.5)
    assert measures["equilibrium"] and not measures["force_closure"]
    # Without friction, enough well-placed contacts do hold the cube: four off-centre contacts
    # per face resist every force and both senses of every torque. The measure can say yes.
    points = []
    for axis in range(3):
        for sign in (1.0, -1.0):
            for offset in ((0.02, 0.0), (-0.02, 0.0), (0.0, 0.02), (0.0, -0.02)):
                p = np.zeros(3)
                p[axis] = sign * 0.04
                p[[a for a in range(3) if a != axis]] = offset
                points.append(p)
    points = np.array(points)
    psi = np.stack([np.arctan2(points[:, 1], points[:, 0]),
                    np.arctan2(points[:, 2], np.hypot(points[:, 0], points[:, 1]))], -1)
    np.testing.assert_allclose(cube.contact_point(psi), points, atol=1e-15)
    measures = grasp_measures(cube, psi, friction=0.0)
    assert measures["frictionless_force_closure"] and measures["rank"] == 6


@pytest.fixture(scope="module")
def small_results(tmp_path_factory):
    out = tmp_path_factory.mktemp("spatial")
    config = SpatialExperimentConfig(objects=("cube", "sphere"), contacts=(3, 4), trials=4,
                                     estimator=EstimatorParameters(max_steps=400))
    return config, out, run_spatial_experiment(config, out)


def test_chunk_records_and_their_measures(small_results):
    config, out, results = small_results
    assert results["complete"] and len(results["trials"]) == 2 * 2 * 4 and len(results["descent"]) == 16
    for record in results["trials"] + results["descent"]:
        assert len(record["theta_final"]) == len(record["phi_final"]) == record["contacts"]
        assert all(abs(p) <= math.pi / 2 for p in record["phi_final"])
        assert not record["frictionless_force_closure"]  # n <= 4 < 7 (Principle 3.1, frictionless)
        if record["sufficient"]:
            assert record["equilibrium"]
        bound = results["force_bounds"][f"{record['object']}-{record['contacts']}"]["residual"]
        assert record["epsilon"] >= bound - 1e-12
    assert max(r["steps"] for r in results["trials"] + results["descent"]) <= 400  # the estimator's cap
    rows = {(r["object"], r["contacts"]): r for r in results["summary"]}
    assert rows[("cube", 3)]["force_bound"] == pytest.approx(1 / 9)
    assert sum(t["fraction"] for t in rows[("cube", 4)]["grasp_types"]) == pytest.approx(1.0)


def test_run_is_deterministic_and_resumes(small_results):
    config, out, results = small_results
    again = run_spatial_experiment(config, out)
    assert again["resumed_chunks"] == 4
    assert again["trials"] == results["trials"]
    fresh = run_chunk(config, "cube", 3)
    stored = [r for r in results["trials"] if r["object"] == "cube" and r["contacts"] == 3]
    assert fresh["trials"] == stored
    # A damaged chunk file is recomputed, not trusted.
    path = next((out / "spatial-chunks").rglob("cube-3.json"))
    path.write_text("{ not json")
    third = run_spatial_experiment(config, out)
    assert third["resumed_chunks"] == 3 and third["trials"] == results["trials"]
    assert json.loads(path.read_text())["chunk"]["object"] == "cube"


def test_outputs_and_table(small_results, tmp_path):
    config, out, results = small_results
    paths = write_spatial_outputs(results, tmp_path)
    table = (tmp_path / "spatial_table.md").read_text()
    assert table == spatial_table_markdown(results)
    assert table.count("\n") == 2 + len(results["summary"])
    assert "| Cube | 3 | published |" in table
    assert json.loads((tmp_path / "spatial_results.json").read_text())["complete"]
    assert set(paths) == {"spatial_table.md", "spatial_table.csv", "spatial_grasp_types.md", "spatial_results.json"}


def test_config_validation_and_object_split():
    with pytest.raises(ValueError, match="unknown object"):
        SpatialExperimentConfig(objects=("dodecahedron",))
    with pytest.raises(ValueError, match="at least 1"):
        SpatialExperimentConfig(contacts=(0,))
    with pytest.raises(ValueError, match="trials"):
        SpatialExperimentConfig(trials=0)
    with pytest.raises(ValueError, match="friction"):
        SpatialExperimentConfig(friction=-1.0)
    assert split_object_names(["cube,square", "octahedron"]) == (["square"], ["cube", "octahedron"])
    assert split_object_names(None) == ([], [])
    assert tuple(split_object_names(["solids"])[1]) == SpatialExperimentConfig().objects


def test_experiment_command_runs_solids_and_resumes(tmp_path, capsys):
    from drake_grasp.cli import main

    arguments = ["experiment", "--objects", "cube,sphere", "--contacts", "3", "--trials", "2", "--max-steps", "200",
                 "--variant", "published", "--out", str(tmp_path), "--json", "--quiet"]
    assert main(arguments) == 0
    first = json.loads(capsys.readouterr().out)
    assert first["complete"] and first["trials"] == 4 and first["resumed_chunks"] == 0
    assert (tmp_path / "spatial_table.md").read_text().count("| published |") == 2
    figure = tmp_path / "spatial_grasp_types_published_n3.png"
    assert figure.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and figure.stat().st_size > 10_000
    assert first["files"][figure.name] == str(figure)
    assert main(arguments) == 0
    second = json.loads(capsys.readouterr().out)
    assert second["resumed_chunks"] == 2
    assert [row["epsilon_median"] for row in second["summary"]] == [row["epsilon_median"] for row in first["summary"]]


@pytest.mark.parametrize("arguments, fragment", [
    (["--objects", "cube", "square"], "separate experiments"),
    (["--objects", "cube,dodecahedron"], "unknown object"),
    (["--objects", "cube", "--trials", "0"], "trials"),
    (["--objects", "cube", "--jobs", "0"], "jobs"),
    (["--objects", "cube", "--variant", "bogus"], "variant"),
])
def test_experiment_command_on_solids_rejects_bad_input_in_one_line(arguments, fragment, tmp_path):
    assert_one_line_error(["experiment", *arguments, "--out", str(tmp_path), "--quiet"], fragment)
