"""The mesh surfaces under hostile input: the force bound of a fine hull in seconds (or null with
its reason), mesh names that never become paths and are checked alike by every command before
anything runs, the hull of a non-convex mesh said so, a mesh too small for the hand named with
--mesh and --scale, and the errors of --vertices and unreadable files naming their option."""

import itertools
import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import trimesh

from drake_grasp.geometry.catalog import get_solid, solid_names
from drake_grasp.cli import main
from drake_grasp.experiments.spatial import FORCE_BOUND_HALVES, force_bound_unknown, force_residual_bound
from drake_grasp.geometry.meshes import load_mesh_object

ROOT = Path(__file__).resolve().parents[1]


def cli(arguments, cwd, timeout=180, **environment):
    """``python -m drake_grasp.cli ARGUMENTS`` in a fresh process (this tree's package) from ``cwd``."""
    env = {**os.environ, "PYTHONPATH": str(ROOT), **environment}
    return subprocess.run([sys.executable, "-m", "drake_grasp.cli", *map(str, arguments)], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=timeout)


def assert_refused(process, *fragments):
    """A refusal: status 2, one line on stderr holding every fragment, no traceback, nothing on stdout."""
    assert process.returncode == 2, (process.returncode, process.stdout[-2000:], process.stderr[-2000:])
    lines = process.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in process.stderr, process.stderr
    for fragment in fragments:
        assert fragment in lines[0], lines[0]
    return lines[0]


def refused_here(arguments, capsys, *fragments):
    """The same, run in this process (:func:`drake_grasp.cli.main`)."""
    try:
        status = main([str(a) for a in arguments])
    except SystemExit as exit_info:
        status = exit_info.code
    out, err = capsys.readouterr()
    assert status == 2, (status, out, err)
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err, err
    for fragment in fragments:
        assert fragment in err, err
    return err.strip()


def files_under(folder):
    return sorted(str(p.relative_to(folder)) for p in Path(folder).rglob("*"))


@pytest.fixture(scope="module")
def meshes(tmp_path_factory):
    """Mesh files: a box (crate), a torus (non-convex, a 514-facet hull), an icosphere (320 facets),
    a 1 mm cube, a box with one face missing (open), a box called cube, one with a space."""
    folder = tmp_path_factory.mktemp("meshes")
    box = trimesh.creation.box((0.08, 0.06, 0.05))
    files = {"crate": folder / "crate.stl", "torus": folder / "torus.obj", "ball": folder / "ball.stl",
             "tiny": folder / "mm1.stl", "open": folder / "open.obj", "cube": folder / "cube.obj",
             "spaced": folder / "my part.obj"}
    box.export(files["crate"])
    trimesh.creation.torus(0.05, 0.02).export(files["torus"])
    trimesh.creation.icosphere(2, 0.04).export(files["ball"])
    trimesh.creation.box((0.001, 0.001, 0.001)).export(files["tiny"])
    trimesh.Trimesh(box.vertices, box.faces[:-2], process=False).export(files["open"])
    box.export(files["cube"])
    box.export(files["spaced"])
    return files


# -- Row 1: the force bound --------------------------------------------------------------


def scan_of_every_multiset(obj, n, tolerance=1e-9):
    """The force bound as a scan of every facet multiset in lexicographic order (the reference)."""
    normals = obj.facet_normals()
    best, reached = math.inf, []
    for multiset in itertools.combinations_with_replacement(range(obj.num_faces), n):
        value = float(np.sum(normals[list(multiset)].mean(axis=0) ** 2))
        if value < best - tolerance:
            best, reached = value, [multiset]
        elif value <= best + tolerance:
            reached.append(multiset)
    return best, reached


@pytest.mark.parametrize("n", [1, 2, 3, 4, 5])
def test_the_force_bound_of_every_catalog_polyhedron_is_the_scan_of_every_multiset(n):
    polyhedra = [get_solid(name) for name in solid_names() if get_solid(name).facet_normals() is not None]
    assert len(polyhedra) >= 10
    for solid in polyhedra:
        bound, reached = force_residual_bound(solid, n)
        assert (bound, reached) == scan_of_every_multiset(solid, n), (solid.name, n)


def test_the_force_bound_of_random_hulls_is_the_scan_of_every_multiset(tmp_path):
    rng = np.random.default_rng(19)
    for index in range(6):
        points = rng.normal(size=(int(rng.integers(8, 18)), 3)) * rng.uniform(0.02, 0.1, 3)
        trimesh.convex.convex_hull(points).export(tmp_path / f"gem{index}.obj")
        gem = load_mesh_object(tmp_path / f"gem{index}.obj")
        for n in (2, 3, 4):
            assert force_residual_bound(gem, n) == scan_of_every_multiset(gem, n), (index, n)


def test_the_values_of_many_multisets_at_once_are_those_of_each_alone(meshes):
    from drake_grasp.experiments.grasp_types import canonical_grasp_type, canonical_grasp_types
    from drake_grasp.experiments.spatial import multiset_values

    rng = np.random.default_rng(5)
    for solid in (load_mesh_object(meshes["torus"]), load_mesh_object(meshes["ball"]), get_solid("octahedron")):
        normals = solid.facet_normals()
        for n in range(1, 7):
            rows = rng.integers(0, solid.num_faces, (500, n))
            alone = [float(np.sum(normals[list(row)].mean(axis=0) ** 2)) for row in rows]
            assert multiset_values(normals, rows).tolist() == alone  # bit for bit
        rows = rng.integers(0, solid.num_faces, (300, 4))
        assert canonical_grasp_types(solid, rows) == [canonical_grasp_type(solid, row) for row in rows]


def test_the_committed_force_bounds_are_those_of_the_scan_of_every_multiset():
    # The committed summaries record the numerical environment they were made in; the facet normals
    # of a few prisms differ there in the last bit, so the committed bound is compared to a few units of the last place,
    # and this machine's to the reference scan exactly.
    data = json.loads((ROOT / "docs/results/data/spatial.json").read_text())
    for row in data["summary"]:
        solid = get_solid(row["object"])
        bound, _ = force_residual_bound(solid, row["contacts"])
        if solid.facet_normals() is not None:
            assert bound == scan_of_every_multiset(solid, row["contacts"])[0], row["object"]
        assert bound == pytest.approx(row["force_bound"], rel=1e-14, abs=1e-300), row["object"]


def test_the_force_bound_of_a_fine_hull_is_searched_within_its_limit_or_not_at_all(meshes):
    ball = load_mesh_object(meshes["ball"])
    assert ball.num_faces == 320 and force_bound_unknown(ball, 4) is None
    bound, reached = force_residual_bound(ball, 4)
    # Every facet of the icosphere has its opposite: any two opposite pairs sum to zero.
    normals = ball.facet_normals()
    opposite = [(i, j) for i, j in itertools.combinations(range(320), 2) if normals[i] @ normals[j] < -1 + 1e-12]
    assert len(opposite) == 160 and bound == pytest.approx(0.0, abs=1e-20)
    pairs_of_pairs = {tuple(sorted(a + b)) for a, b in itertools.combinations_with_replacement(opposite, 2)}
    assert pairs_of_pairs <= set(reached) and len(reached) == len(set(reached))
    assert reached == sorted(reached)
    assert all(float(np.sum(normals[list(m)].mean(axis=0) ** 2)) <= 1e-9 for m in reached)
    # Five contacts: C(322, 3) triples of facets is over the limit.
    assert math.comb(322, 3) > FORCE_BOUND_HALVES
    assert force_residual_bound(ball, 5) == (None, [])
    assert "320 facets" in force_bound_unknown(ball, 5) and "not computed" in force_bound_unknown(ball, 5)


def test_an_experiment_on_a_torus_gives_its_bound_or_says_why_not(meshes, tmp_path):
    out = tmp_path / "run"
    process = cli(["experiment", "--mesh", meshes["torus"], "--contacts", "3", "5", "--trials", "2",
                   "--variant", "published", "--max-steps", "50", "--skip-measures", "--skip-figures", "--quiet",
                   "--json", "--out", out], cwd=tmp_path, timeout=240)
    assert process.returncode == 0 and process.stderr == "", process.stderr[-3000:]
    results = json.loads((out / "spatial_results.json").read_text())
    torus = load_mesh_object(meshes["torus"])
    assert torus.num_faces > 500
    three, five = results["force_bounds"]["torus-3"], results["force_bounds"]["torus-5"]
    assert three["residual"] == force_residual_bound(torus, 3)[0] and three["types"] and "reason" not in three
    assert five["residual"] is None and five["types"] == [] and "not computed" in five["reason"]
    trials = {n: [t for t in results["trials"] if t["contacts"] == n] for n in (3, 5)}
    assert all("at_force_bound" in t for t in trials[3]) and not any("at_force_bound" in t for t in trials[5])
    rows = {row["contacts"]: row for row in results["summary"]}
    assert rows[3]["force_bound"] == three["residual"] and rows[5]["force_bound"] is None
    assert rows[5]["at_force_bound"] is None
    table = [line for line in (out / "spatial_table.md").read_text().splitlines() if line.startswith("| Torus | 5")]
    assert len(table) == 1 and table[0].split("|")[8].strip() == "–"


# -- Rows 5 and 6: mesh names ------------------------------------------------------------


@pytest.mark.parametrize("name", ["a/b", "a<b", 'a"b'])
def test_simulate_refuses_a_mesh_name_that_is_not_a_name_before_writing_anything(name, meshes, tmp_path):
    cache = tmp_path / "cache"
    process = cli(["simulate", "--mesh", meshes["crate"], "--mesh-name", name, "--fingers", "3", "--no-hold",
                   "--quiet", "--out", tmp_path / "out"], cwd=tmp_path, DRAKE_GRASP_CACHE=str(cache))
    assert_refused(process, "--mesh-name", repr(name))
    assert files_under(tmp_path) == []  # no model files in the cache, no --out


def test_the_model_files_of_an_object_never_take_a_path_for_a_name():
    from drake_grasp.hand.model_files import object_model_files
    from drake_grasp.hand.parameters import default_parameters

    cube = get_solid("cube")
    assert "objects/cube.sdf" in object_model_files("cube", cube.plant_geometry(), default_parameters())
    for name in ("a/b", "../x", 'a"b', "a<b", ""):
        with pytest.raises(ValueError, match="cannot name its model files"):
            object_model_files(name, cube.plant_geometry(), default_parameters())


@pytest.mark.parametrize("name", ["../../etc/x", "x" * 300])
def test_estimate_refuses_a_bad_mesh_name_before_it_runs_and_writes_nothing(name, meshes, tmp_path):
    work = tmp_path / "work"
    work.mkdir()
    process = cli(["estimate", "--mesh", meshes["crate"], "--mesh-name", name, "--out", work / "out"], cwd=work)
    assert_refused(process, "--mesh-name", "300 characters long" if len(name) == 300 else repr(name))
    assert files_under(tmp_path) == ["work"]


def test_every_command_checks_mesh_names_alike(meshes, tmp_path, capsys):
    commands = {
        "estimate": ["estimate", "--max-steps", "5"],
        "experiment": ["experiment", "--trials", "1", "--skip-figures", "--quiet", "--out", tmp_path / "run"],
        "simulate": ["simulate", "--fingers", "3", "--no-hold", "--quiet", "--out", tmp_path / "sim"],
    }
    for words in commands.values():
        given = refused_here([*words, "--mesh", meshes["crate"], "--mesh-name", "cube"], capsys, "--mesh-name 'cube'")
        stem = refused_here([*words, "--mesh", meshes["cube"]], capsys, f"--mesh {meshes['cube']}", "'cube'",
                            "(--mesh-name)")
        slash = refused_here([*words, "--mesh", meshes["crate"], "--mesh-name", "a/b"], capsys, "--mesh-name")
        assert given.split("error: ")[1] == "--mesh-name 'cube' is a catalog solid's: give the mesh another name " \
                                            "(--mesh-name)"
        assert "catalog solid" in stem and "'a/b' is not a name" in slash
    assert files_under(tmp_path) == []
    refused_here(["experiment", "--mesh", meshes["crate"], meshes["ball"], "--mesh-name", "gem", "Gem", "--quiet",
                  "--out", tmp_path / "run"], capsys, "--mesh-name 'Gem'", "also the name of --mesh")


def test_a_file_stem_that_cannot_name_files_is_made_one(meshes, capsys):
    assert main(["estimate", "--mesh", str(meshes["spaced"]), "--max-steps", "5", "--json"]) == 0
    record = json.loads(capsys.readouterr().out)
    assert record["object"] == "my_part" and record["mesh"]["name"] == "my_part"


# -- Row 12: the hull of a non-convex mesh ------------------------------------------------


def test_estimate_on_a_torus_says_that_the_hull_is_grasped(meshes, tmp_path):
    process = cli(["estimate", "--mesh", meshes["torus"], "--contacts", "3", "--max-steps", "20"], cwd=tmp_path)
    assert process.returncode == 0 and process.stderr == "", process.stderr
    notes = [line for line in process.stdout.splitlines() if "note:" in line]
    surface = trimesh.load(meshes["torus"], process=False)
    ratio = surface.convex_hull.volume / surface.volume
    assert len(notes) == 1 and "not convex" in notes[0] and "convex hull" in notes[0]
    assert f"{ratio:.3g} times its volume" in notes[0]


def test_the_json_mesh_block_gives_the_hull_report(meshes, capsys):
    reports = {}
    for key in ("torus", "ball", "open"):
        assert main(["estimate", "--mesh", str(meshes[key]), "--max-steps", "5", "--json"]) == 0
        reports[key] = json.loads(capsys.readouterr().out)["mesh"]["hull"]
    surface = trimesh.load(meshes["torus"], process=False)
    torus = reports["torus"]
    assert torus["watertight"] is True and torus["convex"] is False
    assert torus["mesh_volume"] == pytest.approx(surface.volume, rel=1e-9)
    assert torus["hull_volume"] == pytest.approx(surface.convex_hull.volume, rel=1e-6)
    assert torus["volume_ratio"] == pytest.approx(torus["hull_volume"] / torus["mesh_volume"], rel=1e-12)
    assert torus["planes"] == load_mesh_object(meshes["torus"]).num_faces < torus["triangles"]
    assert reports["ball"]["convex"] is True and reports["ball"]["volume_ratio"] == pytest.approx(1.0, abs=1e-9)
    assert reports["open"]["watertight"] is False
    assert reports["open"]["mesh_volume"] is None and reports["open"]["convex"] is None
    assert load_mesh_object(meshes["ball"]).hull_note() is None
    assert "not closed" in load_mesh_object(meshes["open"]).hull_note()


# -- Row 13: a mesh too small for the hand -------------------------------------------------


def test_simulate_refuses_a_millimetre_cube_naming_mesh_and_scale(meshes, tmp_path):
    process = cli(["simulate", "--mesh", meshes["tiny"], "--fingers", "3", "--no-hold", "--quiet",
                   "--out", tmp_path / "out"], cwd=tmp_path)
    line = assert_refused(process, f"--mesh {meshes['tiny']}", "1.73 mm across", "too small for the fingertips",
                          "check --scale")
    assert "rounding width" not in line
    assert files_under(tmp_path) == []


# -- Smaller: errors that name their option --------------------------------------------------


@pytest.mark.parametrize("vertices, fragments", [
    ("0,0,0 0.1,0,0 0,0.1", ["--vertices", "vertex '0,0.1' is not an x,y,z triple"]),
    ("0,0 0.1,0 0.1,0.1,0", ["--vertices", "vertex '0.1,0.1,0' is not an x,y pair"]),
    ("0,0 1,0 2,0", ["--vertices", "collinear"]),
    ("0,0 1,0 1,1 0.5,0.2", ["--vertices", "not convex"]),
])
def test_vertices_errors_name_the_option_and_the_vertex(vertices, fragments, capsys):
    refused_here(["estimate", "--vertices", vertices], capsys, *fragments)


def test_an_unreadable_mesh_is_named_as_unreadable(tmp_path, capsys):
    zero = tmp_path / "zero.obj"
    zero.write_text("v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nv 0 0 0.1\nf 0 1 2\nf 1 2 3\nf 0 1 3\nf 0 2 3\n")
    refused_here(["estimate", "--mesh", zero], capsys, "--mesh", "cannot be read as an OBJ mesh", "vertex 0")
    long = tmp_path / ("x" * 300 + ".obj")
    refused_here(["estimate", "--mesh", long], capsys, "--mesh", "cannot be read")
    deep = tmp_path.joinpath(*["y" * 200] * 30, "m.stl")
    refused_here(["experiment", "--mesh", deep, "--quiet", "--out", tmp_path / "run"], capsys, "--mesh",
                 "cannot be read")
    assert files_under(tmp_path) == ["zero.obj"]


def test_the_force_bound_benchmark_prints_its_figures(tmp_path):
    done = subprocess.run([sys.executable, str(ROOT / "analysis" / "bench_force_bound.py"), "--repeats", "1",
                           "--meshes", "torus", "--contacts", "3", "5"], capture_output=True, text=True, timeout=180,
                          cwd=tmp_path)
    assert done.returncode == 0, done.stderr[-2000:]
    rows = [line for line in done.stdout.splitlines() if line.startswith("| torus |")]
    assert len(rows) == 2 and "| 514 | 3 |" in rows[0] and "not computed" in rows[1]
    assert "22,765,060" in rows[0]  # C(516, 3): what a scan of every multiset would visit
