"""The hand/arm, table and object models: generated from the parameters,
committed, loaded through the package, 20 joints for the hand plus arm."""

import numpy as np
import pytest

from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant

from drake_grasp.geometry.catalog import get_solid
from drake_grasp.geometry.convex_object import extruded_polygon_geometry
from drake_grasp.hand import model_files as models
from drake_grasp.geometry.polygons import ConvexPolygon
from drake_grasp.hand.parameters import (
    ArmParameters, FingerParameters, HandParameters, default_parameters)
from drake_grasp.hand.plant import make_hand_arm_plant


def test_committed_model_files_equal_the_generator():
    directory = models.models_directory()
    for relative, text in models.generated_model_files().items():
        path = directory / relative
        assert path.is_file(), f"{relative} is missing: run python -m drake_grasp.hand.model_files"
        assert path.read_text() == text, f"{relative} differs from the parameters: regenerate it"


def test_hand_and_arm_have_twenty_joints():
    hand_arm = make_hand_arm_plant()
    plant = hand_arm.plant
    assert plant.num_positions() == 20
    assert plant.num_actuators() == 20
    assert len(set(hand_arm.hand_arm_position_indices)) == 20


@pytest.mark.parametrize("relative", sorted(
    path for path in models.generated_model_files() if path.endswith(".sdf") or path.endswith(".yaml")))
def test_every_model_file_loads(relative):
    plant = MultibodyPlant(0.001)
    parser = models.configure_parser(Parser(plant))
    parser.AddModels(url=f"package://{models.PACKAGE_NAME}/{relative}")
    plant.Finalize()
    assert plant.num_bodies() > 1


def test_digit_base_frames_match_the_generator():
    hand_arm = make_hand_arm_plant()
    context = hand_arm.plant.CreateDefaultContext()
    for digit in ("finger_1", "finger_2", "finger_3", "thumb"):
        X_HF = hand_arm.plant.CalcRelativeTransform(context, hand_arm.palm_frame(), hand_arm.base_frame(digit))
        p_HF, R_HF = models.digit_base_pose(default_parameters(), digit)
        np.testing.assert_allclose(X_HF.translation(), p_HF, atol=1e-9)
        np.testing.assert_allclose(X_HF.rotation().matrix(), R_HF, atol=1e-8)


def test_prism_inertia_of_a_square_matches_the_box_formula():
    square = ConvexPolygon(np.array([[-0.03, -0.03], [0.03, -0.03], [0.03, 0.03], [-0.03, 0.03]]) + [0.01, 0.02],
                           name="square_test")
    parameters = default_parameters()
    mass, com, inertia = models.mass_properties(square.plant_geometry(parameters.prism.height),
                                                parameters.prism.density)
    h, a = parameters.prism.height, 0.06
    assert mass == pytest.approx(parameters.prism.density * a * a * h)
    np.testing.assert_allclose(com, [0.01, 0.02, 0.0], atol=1e-12)
    np.testing.assert_allclose(np.diag(inertia), [mass * (a**2 + h**2) / 12] * 2 + [mass * a**2 / 6], rtol=1e-9)
    assert abs(inertia[0, 1]) < 1e-15


def test_prism_obj_is_a_closed_extrusion():
    geometry = extruded_polygon_geometry(np.array([[0, 0], [1, 0], [0, 1.0]]), 0.5)
    text = models.mesh_obj(geometry.vertices, geometry.faces)
    vertices = [line for line in text.splitlines() if line.startswith("v ")]
    faces = [line for line in text.splitlines() if line.startswith("f ")]
    assert len(vertices) == 6 and len(faces) == 5
    # Every edge is shared by exactly two faces, once in each direction: closed and consistently wound.
    loops = [[int(v) for v in line.split()[1:]] for line in faces]
    edges = [(loop[k], loop[(k + 1) % len(loop)]) for loop in loops for k in range(len(loop))]
    assert len(set(edges)) == len(edges) and all((b, a) in edges for a, b in edges)


def _load_object_files(files, directory, name):
    """A plant (with its SceneGraph) holding the object model ``name`` written from ``files``."""
    from pydrake.multibody.plant import AddMultibodyPlantSceneGraph
    from pydrake.systems.framework import DiagramBuilder

    for relative, text in files.items():
        (directory / relative).parent.mkdir(parents=True, exist_ok=True)
        (directory / relative).write_text(text)
    plant, scene_graph = AddMultibodyPlantSceneGraph(DiagramBuilder(), 0.001)
    Parser(plant).AddModels(str(directory / f"objects/{name}.sdf"))
    plant.Finalize()
    return plant, scene_graph


@pytest.mark.parametrize("name, shape", [("cube", "Convex"), ("octahedron", "Convex"), ("sphere", "Sphere"),
                                         ("prism_circle", "Cylinder"), ("prism_irregular_pentagon", "Convex"),
                                         ("offset_sphere", "Sphere"), ("offset_cylinder", "Cylinder")])
def test_a_solids_generated_model_parses_with_its_plant_geometrys_mass_properties(name, shape, tmp_path):
    from drake_grasp.geometry.solids import Cylinder, Sphere

    made = {"offset_sphere": lambda: Sphere(0.03, "offset_sphere", center=(0.01, -0.02, 0.005)),
            "offset_cylinder": lambda: Cylinder(0.03, 0.05, "offset_cylinder", center=(-0.01, 0.0, 0.02))}
    solid = made[name]() if name in made else get_solid(name)
    geometry = solid.plant_geometry()
    parameters = default_parameters()
    files = models.object_model_files(solid.name, geometry, parameters)
    assert sorted(files) == sorted([f"objects/{solid.name}.sdf"] + [f"objects/{solid.name}.obj"] * (shape == "Convex"))
    plant, scene_graph = _load_object_files(files, tmp_path, solid.name)
    body = plant.GetBodyByName(solid.name)
    density = parameters.prism.density
    # Written at 9 significant digits.
    assert body.default_mass() == pytest.approx(density * geometry.volume, rel=1e-8)
    np.testing.assert_allclose(body.default_com(), geometry.centroid, rtol=0, atol=1e-11)
    about_com = body.default_spatial_inertia().Shift(body.default_com()).CalcRotationalInertia().CopyToFullMatrix3()
    np.testing.assert_allclose(about_com, density * geometry.unit_inertia, rtol=1e-8,
                               atol=1e-8 * np.abs(density * geometry.unit_inertia).max())
    inspector = scene_graph.model_inspector()
    for geometry_id in plant.GetCollisionGeometriesForBody(body) + plant.GetVisualGeometriesForBody(body):
        assert type(inspector.GetShape(geometry_id)).__name__ == shape
        # The shape sits where the geometry is: its centre (sphere, cylinder) or its mesh in the body frame.
        pose = inspector.GetPoseInFrame(geometry_id)
        expected = geometry.centroid if shape != "Convex" else np.zeros(3)
        np.testing.assert_allclose(pose.translation(), expected, atol=1e-12)
    if shape == "Convex":  # the mesh file holds the geometry's vertices
        text = files[f"objects/{solid.name}.obj"]
        vertices = [[float(v) for v in line.split()[1:]] for line in text.splitlines() if line.startswith("v ")]
        np.testing.assert_allclose(vertices, geometry.vertices, rtol=1e-8, atol=1e-12)


def test_a_plant_geometry_of_unknown_kind_is_refused():
    import dataclasses

    geometry = dataclasses.replace(get_solid("sphere").plant_geometry(), kind="torus")
    with pytest.raises(ValueError, match="no SDFormat shape for plant geometry of kind 'torus'"):
        models.object_sdf("torus", geometry, default_parameters())


@pytest.mark.parametrize("make", [
    lambda: FingerParameters(link_lengths=(0.01, -0.04, 0.03, 0.02)),
    lambda: FingerParameters(lower_limits=(0, 1, 0, 0), upper_limits=(1, 0.5, 1, 1)),
    lambda: FingerParameters(phi=2.0),
    lambda: HandParameters(finger_base_height=-0.01),
    lambda: ArmParameters(forearm_length=float("nan")),
])
def test_invalid_parameters_are_rejected(make):
    with pytest.raises(ValueError):
        make()


def test_other_parameters_load_their_own_generated_models(tmp_path, monkeypatch):
    import dataclasses

    monkeypatch.setenv("DRAKE_GRASP_CACHE", str(tmp_path))
    longer = dataclasses.replace(default_parameters(), arm=ArmParameters(forearm_length=0.35))
    assert models.generated_models_directory(longer) != models.models_directory()
    standard, stretched = make_hand_arm_plant(), make_hand_arm_plant(longer)
    reach = []
    for hand_arm in (standard, stretched):
        context = hand_arm.plant.CreateDefaultContext()  # arm straight out along x
        reach.append(hand_arm.plant.CalcRelativeTransform(
            context, hand_arm.plant.world_frame(), hand_arm.palm_frame()).translation()[0])
    assert reach[1] - reach[0] == pytest.approx(0.35 - 0.27, abs=1e-9)
    # A parser already holding the default models refuses other parameters.
    parser = models.configure_parser(Parser(MultibodyPlant(0.0)))
    with pytest.raises(ValueError):
        models.configure_parser(parser, longer)


def test_models_directory_holds_the_package():
    assert (models.models_directory() / "package.xml").is_file()


def test_models_are_found_in_an_installed_layout(tmp_path, monkeypatch):
    """Installed, ``models/`` lives inside the package (``drake_grasp/models``)."""
    from drake_grasp.hand import model_files as models_module
    from drake_grasp.hand.model_files import models_directory

    site = tmp_path / "site-packages"
    (site / "drake_grasp" / "models").mkdir(parents=True)
    (site / "drake_grasp" / "hand").mkdir()
    (site / "drake_grasp" / "models" / "package.xml").write_text("<package/>")
    monkeypatch.setattr(models_module, "__file__", str(site / "drake_grasp" / "hand" / "models.py"))
    assert models_directory() == (site / "drake_grasp" / "models").resolve()
    # A source tree keeps models/ beside the package and takes precedence.
    (site / "models").mkdir()
    (site / "models" / "package.xml").write_text("<package/>")
    assert models_directory() == (site / "models").resolve()
