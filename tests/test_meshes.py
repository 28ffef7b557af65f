"""Solids from meshes (drake_grasp.geometry.meshes): OBJ and STL files made here with trimesh load; the hull
is the polyhedron of the same vertices; coplanar triangles merge and narrow facets go as
docs/meshes.md says; the plant body's mass properties are Drake's; the command line runs an
estimate and an experiment on a mesh and refuses each bad mesh with one line."""

import json
import math
import subprocess
import sys
import warnings

import numpy as np
import pytest
import trimesh

from drake_grasp.cli import main
from drake_grasp.geometry.meshes import (
    DEFAULT_DENSITY,
    FLATNESS,
    MIN_FACET_ANGLE,
    MeshPolyhedron,
    load_mesh_object,
    mesh_from_record,
    read_mesh,
)
from drake_grasp.geometry.solids import PRISM_DENSITY, ConvexPolyhedron
from drake_grasp.base.wrench import exact_wrench


def _write(path, vertices, faces):
    """``vertices`` (k, 3) and triangles ``faces`` written with trimesh (OBJ at full precision)."""
    mesh = trimesh.Trimesh(np.asarray(vertices, float), np.asarray(faces), process=False)
    mesh.export(path, **({"digits": 17} if str(path).endswith(".obj") else {}))
    return path


def _by_normal(normals):
    """Facet normals in lexicographic order of their rounded components."""
    normals = np.asarray(normals)
    return normals[np.lexsort(np.round(normals, 3).T[::-1])]


def _hull_mesh(points):
    hull = trimesh.convex.convex_hull(np.asarray(points, float))
    return hull.vertices, hull.faces


def _egg(count=40, seed=3):
    """Points on an irregular ellipsoid, triangulated by their hull (every point a corner)."""
    directions = np.random.default_rng(seed).normal(size=(count, 3))
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    return _hull_mesh(directions * (0.05, 0.035, 0.025) + (0.01, -0.02, 0.005))


def _box(extents=(0.08, 0.06, 0.05), subdivisions=2):
    mesh = trimesh.creation.box(extents=extents)
    for _ in range(subdivisions):
        mesh = mesh.subdivide()
    return mesh.vertices, mesh.faces


@pytest.fixture(scope="module")
def egg_files(tmp_path_factory):
    folder = tmp_path_factory.mktemp("egg")
    vertices, faces = _egg()
    return {suffix: _write(folder / f"egg{suffix}", vertices, faces) for suffix in (".obj", ".stl")}


@pytest.mark.parametrize("suffix", [".obj", ".stl"])
def test_obj_and_stl_load_and_the_hull_is_the_polyhedron_of_the_same_vertices(egg_files, suffix, rng):
    solid = load_mesh_object(egg_files[suffix])
    mesh = read_mesh(egg_files[suffix])
    assert isinstance(solid, MeshPolyhedron) and isinstance(solid, ConvexPolyhedron)
    assert solid.name == "egg" and solid.display_name == "Egg" and len(mesh.vertices) == 40
    assert solid.hull_report.planes == solid.hull_report.triangles and solid.hull_report.dropped == 0
    same = ConvexPolyhedron(mesh.vertices, name="egg")
    np.testing.assert_array_equal(solid.vertices, same.vertices)
    np.testing.assert_array_equal(solid.face_normals, same.face_normals)
    np.testing.assert_array_equal(solid.face_distances, same.face_distances)
    assert solid.face_vertices == same.face_vertices
    np.testing.assert_array_equal(solid.centroid, same.centroid)
    assert solid.moment_arm == same.moment_arm and solid.symmetry == same.symmetry
    psi = solid.random_coordinates(rng, (20, 3))
    model, expected = exact_wrench(solid, psi), exact_wrench(same, psi)
    for field in ("w", "G", "H"):
        np.testing.assert_array_equal(getattr(model, field), getattr(expected, field))
    np.testing.assert_array_equal(solid.face_index(psi), same.face_index(psi))
    np.testing.assert_array_equal(solid.vertex_coordinates(), same.vertex_coordinates())
    np.testing.assert_array_equal(solid.face_outline(3), same.face_outline(3))


def test_the_obj_and_the_stl_agree_to_single_precision(egg_files):
    obj, stl = (load_mesh_object(egg_files[suffix]) for suffix in (".obj", ".stl"))
    assert obj.num_faces == stl.num_faces
    np.testing.assert_allclose(obj.face_normals, stl.face_normals, atol=1e-5)
    np.testing.assert_allclose(obj.centroid, stl.centroid, atol=1e-8)
    assert obj.moment_arm == pytest.approx(stl.moment_arm, rel=1e-5)
    assert obj.mesh.sha256 != stl.mesh.sha256


def test_coplanar_triangles_merge_into_the_faces_of_the_box(tmp_path, rng):
    vertices, faces = _box()
    assert len(vertices) == 98 and len(faces) == 192  # points inside faces and edges
    solid = load_mesh_object(_write(tmp_path / "brick.obj", vertices, faces))
    corners = np.array([v for v in vertices if np.all(np.isclose(np.abs(v), (0.04, 0.03, 0.025)))])
    box = ConvexPolyhedron(corners, name="brick")
    assert solid.num_faces == 6 and len(solid.vertices) == 8
    np.testing.assert_array_equal(solid.vertices, corners)  # the corners are the mesh's own, in its order
    np.testing.assert_array_equal(solid.face_normals, box.face_normals)
    assert solid.face_vertices == box.face_vertices and solid.symmetry == box.symmetry
    assert solid.symmetry.rotation_order == 4 and solid.symmetry.has_reflection
    # Within the flatness they still merge (corners move by the noise); ten times beyond it they do not.
    size = np.linalg.norm((0.08, 0.06, 0.05))
    for noise, merged in ((0.1 * FLATNESS, True), (10 * FLATNESS, False)):
        jittered = vertices + rng.uniform(-noise, noise, vertices.shape) * size / math.sqrt(3)
        solid = load_mesh_object(_write(tmp_path / f"jitter{noise:g}.obj", jittered, faces))
        assert (solid.num_faces == 6) == merged, solid.num_faces
        if merged:  # (the side facets' elevations are the noise's now: numbered differently)
            np.testing.assert_allclose(_by_normal(solid.face_normals), _by_normal(box.face_normals), atol=1e-4)
            np.testing.assert_allclose(solid.volume, box.volume, rtol=1e-4)


def _chamfered_box(width):
    a, b, c = 0.05, 0.03, 0.02
    points = [(x, y, z) for x in (-a, a) for y in (-b, b) for z in (-c, c) if not (x > 0 and y > 0)]
    points += [(a - width, b, z) for z in (-c, c)] + [(a, b - width, z) for z in (-c, c)]
    return np.array(points)


def test_a_narrow_chamfer_is_dropped_and_the_hull_still_holds_the_mesh(tmp_path):
    # Seen from the centroid the chamfer spans width * sqrt(2) / 0.058 rad: 2.4e-4 and 0.12.
    narrow, wide = (load_mesh_object(_write(tmp_path / f"chamfer{w:g}.stl", *_hull_mesh(_chamfered_box(w))))
                    for w in (1e-5, 5e-3))
    assert wide.num_faces == 7 and wide.hull_report.dropped == 0
    assert narrow.num_faces == 6 and narrow.hull_report.dropped == 1 and narrow.hull_report.kept == 0
    box = ConvexPolyhedron([(x, y, z) for x in (-0.05, 0.05) for y in (-0.03, 0.03) for z in (-0.02, 0.02)])
    np.testing.assert_allclose(narrow.face_normals, box.face_normals, atol=1e-6)
    np.testing.assert_allclose(narrow.face_distances, box.face_distances, atol=1e-6)
    # The mesh lies inside the hull, which grew by no more than the chamfer's width.
    offsets = narrow.face_distances + narrow.face_normals @ narrow.centroid
    assert np.all(narrow.mesh.vertices @ narrow.face_normals.T - offsets <= 1e-12)
    assert np.max(np.min(np.linalg.norm(narrow.vertices[:, None] - np.asarray(box.vertices)[None], axis=2),
                         axis=1)) < 1e-8  # single precision (STL)
    # Every facet left is wide enough to hold a contact.
    from drake_grasp.geometry.polytope import facet_widths

    for solid in (narrow, wide):
        centres = np.array([solid.vertices[list(f)].mean(axis=0) for f in solid.face_vertices])
        angles = facet_widths(solid.vertices, solid.face_vertices) / np.linalg.norm(centres - solid.centroid, axis=1)
        assert angles.min() >= MIN_FACET_ANGLE


def test_a_narrow_facet_at_a_sharp_tip_stays(tmp_path):
    """Dropping the cap of a needle (1 mm below its apex) would grow it by 1 mm, more than
    MIN_FACET_ANGLE times its size (0.1 mm): the cap stays."""
    base = [(x, y, 0.0) for x in (-0.002, 0.002) for y in (-0.002, 0.002)]
    cap = [(x, y, 0.099) for x in (-2e-5, 2e-5) for y in (-2e-5, 2e-5)]
    needle = load_mesh_object(_write(tmp_path / "needle.obj", *_hull_mesh(base + cap)))
    assert needle.num_faces == 6 and needle.hull_report.kept == 1 and needle.hull_report.dropped == 0
    assert np.isclose(needle.vertices[:, 2].max(), 0.099)


def test_the_object_names_its_file_scale_and_density(tmp_path, egg_files):
    from drake_grasp.hand.parameters import ObjectPrismParameters

    assert DEFAULT_DENSITY == PRISM_DENSITY == ObjectPrismParameters().density
    metres = load_mesh_object(egg_files[".obj"])
    millimetres = _write(tmp_path / "egg_mm.obj", metres.mesh.vertices * 1000.0, metres.mesh.faces)
    solid = load_mesh_object(millimetres, scale=0.001, density=1200.0, name="egg_from_mm")
    assert solid.volume == pytest.approx(metres.volume, rel=1e-12)
    record = solid.to_dict()
    assert record["kind"] == "mesh" and record["name"] == "egg_from_mm" and "vertices" not in record
    assert record["mesh"] == str(millimetres.resolve()) and record["scale"] == 0.001 and record["density"] == 1200.0
    assert record["faces"] == solid.num_faces and record["mesh_vertices"] == 40
    json.dumps(record, allow_nan=False)
    again = mesh_from_record(record)
    assert again is solid  # the same file, arguments and contents: loaded once
    _write(millimetres, metres.mesh.vertices * 1001.0, metres.mesh.faces)
    with pytest.raises(ValueError, match="has changed"):
        mesh_from_record(record)


def test_plant_geometry_is_drakes_spatial_inertia_of_the_hull_and_builds_a_plant(tmp_path, egg_files):
    from pydrake.geometry import Convex, Mesh, SceneGraph
    from pydrake.math import RigidTransform
    from pydrake.multibody.plant import AddMultibodyPlantSceneGraph, CoulombFriction
    from pydrake.multibody.tree import CalcSpatialInertia, SpatialInertia, UnitInertia
    from pydrake.systems.framework import DiagramBuilder

    solid = load_mesh_object(egg_files[".stl"], density=500.0)
    geometry = solid.plant_geometry()
    assert geometry.kind == "convex_mesh" and geometry.density == 500.0 and geometry.scale == 1.0
    assert geometry.mesh_file == solid.mesh.path
    np.testing.assert_array_equal(geometry.visual_vertices, solid.mesh.vertices)
    np.testing.assert_array_equal(geometry.visual_faces, solid.mesh.faces)
    triangles = [(f[0], f[k], f[k + 1]) for f in geometry.faces for k in range(1, len(f) - 1)]
    hull_file = _write(tmp_path / "hull.obj", geometry.vertices, triangles)
    visual_file = _write(tmp_path / "visual.obj", geometry.visual_vertices, geometry.visual_faces)
    expected = CalcSpatialInertia(Convex(str(hull_file)), geometry.density)
    mass = geometry.density * geometry.volume
    assert mass == pytest.approx(expected.get_mass(), rel=1e-9)
    np.testing.assert_allclose(geometry.centroid, expected.get_com(), atol=1e-12)
    about_centroid = expected.Shift(expected.get_com()).CalcRotationalInertia().CopyToFullMatrix3()
    np.testing.assert_allclose(geometry.density * geometry.unit_inertia, about_centroid, rtol=1e-9, atol=1e-15)
    # The body: the hull collides, the mesh is seen.
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder, 0.0)
    inertia = SpatialInertia(mass, geometry.centroid, UnitInertia(*np.diag(geometry.unit_inertia / geometry.volume),
                                                                  *geometry.unit_inertia[[0, 0, 1], [1, 2, 2]]
                                                                  / geometry.volume).ShiftFromCenterOfMass(
        -geometry.centroid))
    body = plant.AddRigidBody(solid.name, inertia)
    plant.RegisterCollisionGeometry(body, RigidTransform(), Convex(str(hull_file)), "collision",
                                    CoulombFriction(0.5, 0.5))
    plant.RegisterVisualGeometry(body, RigidTransform(), Mesh(str(visual_file)), "visual", [0.2, 0.5, 0.9, 1.0])
    plant.Finalize()
    assert isinstance(scene_graph, SceneGraph) and plant.num_collision_geometries() == 1
    assert plant.GetBodyByName(solid.name).default_mass() == pytest.approx(mass)
    # The generated models take it as they take every convex mesh (the hull).
    from pydrake.multibody.parsing import Parser

    from drake_grasp.hand.model_files import object_model_files
    from drake_grasp.hand.parameters import default_parameters

    for relative, text in object_model_files(solid.name, geometry, default_parameters()).items():
        (tmp_path / relative).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / relative).write_text(text)
    generated, _ = AddMultibodyPlantSceneGraph(DiagramBuilder(), 0.001)
    Parser(generated).AddModels(str(tmp_path / f"objects/{solid.name}.sdf"))
    generated.Finalize()
    assert generated.num_collision_geometries() == 1 and generated.HasBodyNamed(solid.name)


# ----------------------------------------------------------------------------
# The command line.


def test_estimate_and_a_tiny_experiment_on_a_mesh(tmp_path, egg_files, capsys):
    assert main(["estimate", "--mesh", str(egg_files[".stl"]), "--contacts", "3", "--seed", "1", "--max-steps", "300",
                 "--json"]) == 0
    record = json.loads(capsys.readouterr().out)
    assert record["object"] == "egg" and len(record["phi_final"]) == 3
    assert record["mesh"]["mesh"] == str(egg_files[".stl"].resolve()) and record["mesh"]["scale"] == 1.0
    assert all(0 <= f < load_mesh_object(egg_files[".stl"]).num_faces for f in record["faces"])
    arguments = ["experiment", "--mesh", str(egg_files[".obj"]), "--mesh-name", "egg_obj", "--contacts", "3",
                 "--trials", "2", "--variant", "published", "--skip-measures", "--max-steps", "300",
                 "--out", str(tmp_path / "run"), "--quiet", "--json"]
    assert main(arguments) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["trials"] == 2 and summary["resumed_chunks"] == 0
    results = json.loads((tmp_path / "run" / "spatial_results.json").read_text())
    assert [o["name"] for o in results["objects"]] == ["egg_obj"] and results["objects"][0]["kind"] == "mesh"
    assert results["config"]["meshes"][0]["mesh"] == str(egg_files[".obj"].resolve())
    assert {t["object"] for t in results["trials"]} == {"egg_obj"}
    assert (tmp_path / "run" / "spatial_grasp_types_published_n3.png").stat().st_size > 10_000
    assert main(arguments + ["--skip-figures"]) == 0  # the same settings: resumed
    assert json.loads(capsys.readouterr().out)["resumed_chunks"] == 1


def _bad_meshes(folder):
    """``{name: (arguments, fragment)}`` of bad meshes and options."""
    write = lambda name, text: str(folder / name) if (folder / name).write_text(text) or True else None
    tetrahedron = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv {} 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n"
    good = write("good.obj", tetrahedron.format(0))
    (folder / "junk.stl").write_bytes(bytes(range(256)) * 3)
    return {
        "missing file": (["--mesh", str(folder / "missing.obj")], "missing.obj: no such file"),
        "a folder": (["--mesh", str(folder)], "is not a file"),
        "unreadable": (["--mesh", str(folder / "junk.stl")], "cannot be read as an STL mesh"),
        "another format": (["--mesh", write("shape.ply", "ply\n")], "unsupported mesh format '.ply'"),
        "no faces": (["--mesh", write("points.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n")], "has no faces"),
        "flat": (["--mesh", write("flat.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 2 4 3\n")],
                 "the mesh is flat"),
        "one point": (["--mesh", write("point.obj", "v 1 1 1\nv 1 1 1\nv 1 1 1\nf 1 2 3\n")],
                      "vertices are all one point"),
        "not a number": (["--mesh", write("nan.obj", tetrahedron.format("nan"))], "non-finite vertex coordinates"),
        "infinite": (["--mesh", write("inf.obj", tetrahedron.format("inf"))], "non-finite vertex coordinates"),
        "zero scale": (["--mesh", good, "--scale", "0"], "--scale must be a positive number"),
        "negative scale": (["--mesh", good, "--scale", "-2"], "--scale must be a positive number"),
        "huge scale": (["--mesh", good, "--scale", "1e200"], "scaled by 1e+200"),
        "zero density": (["--mesh", good, "--density", "0"], "--density must be a positive number"),
        "negative density": (["--mesh", good, "--density", "-300"], "--density must be a positive number"),
        "scale without a mesh": (["--object", "cube", "--scale", "2"], "--scale is for --mesh"),
    }


def test_each_bad_mesh_is_one_line_naming_the_option_with_status_2(tmp_path, capsys):
    for name, (arguments, fragment) in _bad_meshes(tmp_path).items():
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            status = main(["estimate", *arguments])
        captured = capsys.readouterr()
        lines = captured.err.strip().splitlines()
        assert status == 2 and len(lines) == 1 and not caught and captured.out == "", (name, captured, caught)
        assert fragment in lines[0] and lines[0].startswith("drake-grasp estimate: error: --"), (name, lines)
    assert main(["experiment", "--mesh", str(tmp_path / "missing.obj"), "--quiet"]) == 2
    assert "--mesh" in capsys.readouterr().err


def test_a_bad_mesh_in_a_fresh_process_prints_one_line_and_no_warnings(tmp_path):
    (tmp_path / "junk.obj").write_bytes(bytes(range(256)) * 3)
    completed = subprocess.run([sys.executable, "-m", "drake_grasp.cli", "estimate", "--mesh",
                                str(tmp_path / "junk.obj")], capture_output=True, text=True)
    assert completed.returncode == 2 and completed.stderr.count("\n") == 1, completed.stderr
    assert "cannot be read as an OBJ mesh" in completed.stderr and "Traceback" not in completed.stderr


def test_meshes_of_an_experiment_are_named_once_and_not_as_catalog_solids(egg_files):
    from drake_grasp.experiments.spatial import SpatialExperimentConfig

    record = load_mesh_object(egg_files[".obj"]).source_record()
    with pytest.raises(ValueError, match="two meshes are named 'egg'"):
        SpatialExperimentConfig(objects=("egg",), meshes=(record, dict(record)))
    with pytest.raises(ValueError, match="is a catalog solid's"):
        SpatialExperimentConfig(objects=("cube",), meshes=(dict(record, name="Cube"),))
    config = SpatialExperimentConfig(objects=("cube", "egg"), meshes=(record,), trials=2)
    assert config.get_object("egg").name == "egg" and config.get_object("cube").num_faces == 6
    assert SpatialExperimentConfig.from_dict(config.to_dict()) == config
    assert "meshes" not in SpatialExperimentConfig(objects=("cube",)).to_dict()


def _cloud(data):
    """Random mesh vertices: clouds, points on spheres with clusters of near-duplicates, a
    near-plate and needles; at sizes from a millimetre to a few metres."""
    from hypothesis import strategies as st

    rng = np.random.default_rng(data.draw(st.integers(0, 2**32 - 1), label="seed"))
    count = data.draw(st.integers(5, 120), label="points")
    kind = data.draw(st.sampled_from(["cloud", "sphere", "clusters", "plate", "needle"]), label="kind")
    points = rng.normal(size=(count, 3))
    if kind in ("sphere", "clusters"):
        points /= np.linalg.norm(points, axis=1, keepdims=True)
    if kind == "clusters":  # chamfer-like: points a hair from others
        points = np.vstack([points, points[: count // 3] + rng.normal(size=(count // 3, 3)) * 1e-5])
    elif kind == "plate":
        points *= (1.0, 1.0, 1e-3)
    elif kind == "needle":
        points *= (1e-2, 1e-2, 1.0)
    return points * 10.0 ** data.draw(st.floats(-3.0, 0.5), label="log size")


def test_random_meshes_give_closed_hulls_holding_every_point_with_no_narrow_facet_left():
    from hypothesis import given, settings
    from hypothesis import strategies as st

    from drake_grasp.geometry.meshes import mesh_hull, mesh_size
    from drake_grasp.geometry.polytope import facet_widths

    @settings(max_examples=25, deadline=None, database=None)
    @given(st.data())
    def check(data):
        points = _cloud(data)
        polytope, report = mesh_hull(points)
        solid = ConvexPolyhedron(polytope)
        size = mesh_size(points)
        offsets = solid.face_distances + solid.face_normals @ solid.centroid
        assert np.all(points @ solid.face_normals.T - offsets <= 1e-9 * size)
        centres = np.array([solid.vertices[list(f)].mean(axis=0) for f in solid.face_vertices])
        angles = facet_widths(solid.vertices, solid.face_vertices) / np.linalg.norm(centres - solid.centroid, axis=1)
        assert np.count_nonzero(angles < MIN_FACET_ANGLE) <= report.kept
        assert report.planes <= report.triangles and solid.num_faces <= report.planes - report.dropped
        assert np.isfinite(solid.moment_arm) and solid.volume > 0

    check()



def test_the_regrasp_variant_runs_on_a_mesh_and_tables_its_best_residual(tmp_path, egg_files, capsys):
    from drake_grasp.model.evaluation import best_face_assignment
    from drake_grasp.experiments.tables import EXHAUSTIVE_ASSIGNMENTS, result_solids, solid_best_residual

    box = _write(tmp_path / "crate.obj", *_box(subdivisions=0))
    arguments = ["experiment", "--mesh", str(box), "--contacts", "3", "--trials", "2", "--variant", "regrasp",
                 "--regrasp", "1", "--skip-measures", "--skip-figures", "--max-steps", "300",
                 "--out", str(tmp_path / "run"), "--quiet", "--json"]
    assert main(arguments) == 0, capsys.readouterr().err
    results = json.loads((tmp_path / "run" / "spatial_results.json").read_text())
    solid = result_solids(results)["crate"]
    assert solid.num_faces == 6
    best = best_face_assignment(load_mesh_object(box), 3).residual
    assert solid_best_residual(solid, 3) == best
    row = [line for line in (tmp_path / "run" / "spatial_regrasp.md").read_text().splitlines() if line.startswith("| Crate |")]
    assert len(row) == 1 and "| 3 |" in row[0] and "–" not in row[0].split("|")[3]
    # A hull of many facets has too many face assignments to search: no best residual, at once.
    egg = load_mesh_object(egg_files[".obj"])
    assert math.comb(egg.num_faces + 2, 3) > EXHAUSTIVE_ASSIGNMENTS and solid_best_residual(egg, 3) is None
