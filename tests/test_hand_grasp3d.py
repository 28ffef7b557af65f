"""The grasp in the loop in space: solids on the table, contacts (theta, phi), the hold under
wrenches along and about every axis, the soft-finger measures and the Meshcat recording."""

import base64
import json
import math
import os
import re
import shutil
import subprocess

import numpy as np
import pytest

from drake_grasp.geometry.catalog import get_solid, solid_names
from drake_grasp.cli import main
from drake_grasp.model.estimation_types import EstimatorParameters
from drake_grasp.estimator.loop import estimate
from drake_grasp.hand.contact_geometry import (
    EDGE_CLEARANCE, TARGET_GUARD, VERTEX_ROUNDING, faces_its_facet, fingertip_centres, initial_contacts,
    resting_rotation, support_distance)
from drake_grasp.hand.grasp import run_grasp
from drake_grasp.hand.grasp_diagram import build_grasp_diagram, initial_object_pose
from drake_grasp.hand.grasp_measures import facet_set_residual, soft_finger_quality
from drake_grasp.hand.grasp_parameters import PERTURBATIONS, SPATIAL_PERTURBATIONS, GraspParameters
from drake_grasp.hand.parameters import default_parameters
from drake_grasp.model.sufficiency import sufficiency
from drake_grasp.reports.hand_grasps import SUMMARY_KEYS, spatial_grasps_table, summary_rows
from drake_grasp.base.wrench import exact_wrench


def _solids():
    return [get_solid(name) for name in solid_names()]


def test_object_models_come_from_the_package_or_the_cache(tmp_path, monkeypatch):
    from pydrake.multibody.parsing import Parser
    from pydrake.multibody.plant import MultibodyPlant

    from drake_grasp.hand import model_files as models

    monkeypatch.setenv("DRAKE_GRASP_CACHE", str(tmp_path))
    plant = MultibodyPlant(0.001)
    parser = models.configure_parser(Parser(plant))
    # A planar catalog object: the committed prism of the package.
    (square,) = models.add_object_model(parser, get_solid("prism_square").base)
    assert not any(tmp_path.rglob("*.sdf"))
    # A solid: its files written once into the cache, then reused.
    (octahedron,) = models.add_object_model(parser, get_solid("octahedron"))
    written = sorted(tmp_path.rglob("octahedron.*"))
    assert [path.suffix for path in written] == [".obj", ".sdf"]
    stamp = written[1].stat().st_mtime_ns
    plant.Finalize()
    body = plant.GetBodyByName("octahedron", octahedron)
    geometry = get_solid("octahedron").plant_geometry()
    assert body.default_mass() == pytest.approx(default_parameters().prism.density * geometry.volume, rel=1e-8)
    assert plant.GetBodyByName("square", square).default_mass() > 0
    other_plant = MultibodyPlant(0.001)
    models.add_object_model(models.configure_parser(Parser(other_plant)), get_solid("octahedron"))
    assert written[1].stat().st_mtime_ns == stamp


def test_solids_rest_on_the_facet_nearest_their_centroid():
    parameters, grasp = default_parameters(), GraspParameters()
    table_top = parameters.table.top_center[2]
    for solid in _solids():
        geometry = solid.plant_geometry()
        R_WO = resting_rotation(solid, geometry)
        np.testing.assert_allclose(R_WO @ R_WO.T, np.eye(3), atol=1e-12)
        assert np.linalg.det(R_WO) == pytest.approx(1.0)
        down = R_WO.T @ np.array([0.0, 0.0, -1.0])
        below = support_distance(geometry, down)
        # No direction reaches less far from the centroid than the one it rests on.
        lattice = np.random.default_rng(3).normal(size=(500, 3))
        assert below <= min(support_distance(geometry, u / np.linalg.norm(u)) for u in lattice) + 1e-12
        normals = solid.facet_normals()
        if normals is not None:  # a polyhedron rests on a facet, the one nearest the centroid
            facet = int(np.argmax(normals @ down))
            assert normals[facet] @ down == pytest.approx(1.0)
            assert below == pytest.approx(float(np.min(solid.face_perpendiculars(np.arange(solid.num_faces))[2])))
        X_WO = initial_object_pose(solid, parameters, grasp)
        lowest = X_WO.multiply(solid.centroid) - below * np.array([0.0, 0.0, 1.0])
        assert lowest[2] == pytest.approx(table_top + 1e-4, abs=1e-12)
        np.testing.assert_allclose(X_WO.multiply(solid.centroid)[:2], grasp.object_position, atol=1e-12)
    # Those that rest as the catalog holds them keep its orientation (the prisms as the planar
    # loop's extruded objects); the tetrahedron and the octahedron are turned onto a facet that
    # squarely faces the thumb (-x_W).
    for name in ("cube", "box", "sphere", "prism_circle", "prism_irregular_pentagon"):
        np.testing.assert_array_equal(resting_rotation(get_solid(name), get_solid(name).plant_geometry()), np.eye(3))
    for name in ("regular_tetrahedron", "octahedron"):
        solid = get_solid(name)
        normals_W = solid.facet_normals() @ resting_rotation(solid, solid.plant_geometry()).T
        assert np.max(normals_W @ [-1.0, 0.0, 0.0]) == pytest.approx(math.sqrt(8.0) / 3.0)  # 19.5 deg up


@pytest.mark.parametrize("fingers", [2, 3, 4])
def test_initial_contacts_on_solids_face_their_facets_round_the_equator(fingers):
    for solid in _solids():
        R_WO = resting_rotation(solid, solid.plant_geometry())
        psi = initial_contacts(solid, fingers, R_WO)
        assert psi.shape == (fingers, 2)
        # Clear of the edges and vertices: the fingertip target lies on the facet's normal.
        assert np.all(faces_its_facet(solid, psi, EDGE_CLEARANCE))
        # Round the equator: the thumb's contact towards the arm (-x_W), the fingers' opposite.
        u_W = (solid.contact_point(psi) - solid.centroid) @ R_WO.T
        assert u_W[0, 0] < 0 and np.all(u_W[1:, 0] > 0)
    # On a prism, where the nominal contacts are clear, they are the planar ones at phi = 0.
    prism = get_solid("prism_irregular_pentagon")
    np.testing.assert_allclose(initial_contacts(prism, 3), [[math.pi, 0.0], [0.6, 0.0], [-0.6, 0.0]])


@pytest.mark.parametrize("name", ["cube", "regular_tetrahedron", "octahedron", "prism_regular_triangle",
                                  "prism_circle"])
def test_fingertip_targets_go_round_the_edges_of_solids(name):
    # Contacts moving in steps of 0.05 rad on great circles across edges and vertices: the
    # fingertip (8 mm, 4 mm off the surface) moving in straight lines between its targets
    # never reaches into the solid, and away from the corners it sits on the facet's normal.
    solid = get_solid(name)
    radius = 0.008
    path = []
    for tilt in (0.0, 0.4, 1.1):
        s = np.arange(0.0, 2 * math.pi + 0.05, 0.05)
        u = np.stack([np.cos(s), np.sin(s) * math.cos(tilt), np.sin(s) * math.sin(tilt)], axis=-1)
        psi = solid.direction_coordinates(u)
        centres = fingertip_centres(solid, psi, radius, 0.004)
        path.append(np.concatenate([np.linspace(a, b, 20) for a, b in zip(centres[:-1], centres[1:])]))
        flat = faces_its_facet(solid, psi, VERTEX_ROUNDING)
        np.testing.assert_allclose(centres[flat], solid.contact_point(psi[flat])
                                   - 0.012 * solid.inward_normal(psi[flat]), atol=1e-12)
    path = np.concatenate(path)
    closest, _ = solid.nearest_surface_point(path)
    assert np.min(np.linalg.norm(path - closest, axis=1)) > radius + 0.5 * TARGET_GUARD


def test_targets_are_kept_clear_and_squeezed_in_space():
    from drake_grasp.hand.contact_geometry import kept_clear, squeeze_displacements

    tetrahedron = get_solid("regular_tetrahedron")
    psi = tetrahedron.random_coordinates(np.random.default_rng(5), (200,))
    points, normals = tetrahedron.contact_point(psi), tetrahedron.inward_normal(psi)
    centres = points - 0.006 * normals  # 6 mm off the surface
    moved = kept_clear(tetrahedron, centres, np.full(len(psi), 0.009))
    nearest, _ = tetrahedron.nearest_surface_point(moved)
    np.testing.assert_allclose(np.linalg.norm(moved - nearest, axis=1), 0.009, rtol=1e-9)
    far = kept_clear(tetrahedron, centres, np.full(len(psi), 0.005))
    np.testing.assert_array_equal(far, centres)  # already clear: unchanged
    # The internal squeeze of three contacts in space: an internal force, towards their centroid.
    three = psi[:3]
    internal = squeeze_displacements(tetrahedron.contact_point(three), tetrahedron.inward_normal(three), 0.008,
                                     "internal")
    np.testing.assert_allclose(internal.sum(axis=0), 0.0, atol=1e-15)
    assert np.mean(np.linalg.norm(internal, axis=1)) == pytest.approx(0.008)


def test_facet_set_residual_is_the_least_epsilon_on_those_facets():
    cube = get_solid("cube")
    # Opposite facets balance; no three facet normals of the cube cancel (the bound 1/9).
    assert facet_set_residual(cube, [3, 1]) == pytest.approx(0.0, abs=1e-9)
    assert facet_set_residual(cube, [3, 2, 4]) == pytest.approx(1.0 / 9.0, rel=1e-6)
    tetrahedron = get_solid("regular_tetrahedron")
    assert facet_set_residual(tetrahedron, [1, 2]) == pytest.approx(1.0 / 3.0, rel=1e-6)
    assert math.isnan(facet_set_residual(get_solid("sphere"), [0, 0]))
    # Never above what the estimator reaches on the same facets, and at most the force bound
    # |mean n|^2 below it (moments only add).
    rng = np.random.default_rng(7)
    for name in ("octahedron", "prism_irregular_hexagon"):
        solid = get_solid(name)
        result = estimate(solid, solid.random_coordinates(rng, (3, 3)))
        for psi, epsilon in zip(result.psi_final, np.ravel(result.epsilon)):
            faces = solid.face_index(psi)
            best = facet_set_residual(solid, faces)
            force_bound = float(np.sum(np.mean(-solid.facet_normals()[faces], axis=0) ** 2))
            assert force_bound - 1e-7 <= best <= float(epsilon) + 1e-7


def test_soft_fingers_resist_the_torque_about_the_grasp_line():
    cube = get_solid("cube")
    psi = np.array([[math.pi, 0.0], [0.0, 0.0]])
    points, normals = cube.contact_point(psi), cube.inward_normal(psi)
    # Two point contacts with friction: no torque about the line through them.
    assert soft_finger_quality(points, normals, cube.centroid, cube.moment_arm, 0.8, [0.0, 0.0]) == 0.0
    qualities = [soft_finger_quality(points, normals, cube.centroid, cube.moment_arm, 0.8, [g, g])
                 for g in (0.001, 0.002, 0.004)]
    assert 0.0 < qualities[0] < qualities[1] < qualities[2]
    # The torsion only adds to three contacts' point-contact quality.
    from drake_grasp.model.evaluation import force_closure_quality

    psi = np.array([[math.pi, 0.0], [1.2, 0.1], [-1.2, 0.1]])
    points, normals = cube.contact_point(psi), cube.inward_normal(psi)
    point = force_closure_quality(points, normals, cube.centroid, cube.moment_arm, 0.8).quality
    assert point > 0.0
    assert soft_finger_quality(points, normals, cube.centroid, cube.moment_arm, 0.8, [0.002] * 3) >= point


def test_two_fingers_hold_by_the_pads_torsional_friction():
    # Two fingers on opposite faces of the cube: as soft fingers (the hydroelastic pads) the
    # grasp holds under gravity and the torques about the grasp line; as point contacts (no
    # torsional friction) it turns about that line under gravity alone.
    from pydrake.multibody.plant import MultibodyPlantConfig

    short = dict(max_estimation_time=0.4, perturbation_duration=0.02)  # the 2 s gravity hold
    soft = run_grasp("cube", 2, grasp=GraspParameters(**short))
    point = run_grasp("cube", 2, grasp=GraspParameters(**short, plant_config=MultibodyPlantConfig(
        time_step=0.002, contact_model="point", discrete_contact_approximation="sap")))
    assert list(soft.solid.faces) == list(point.solid.faces) == [3, 1]  # opposite faces, the grasp line along x
    # Point contacts with friction.
    assert soft.measures.force_closure_quality == point.measures.force_closure_quality == 0.0
    assert soft.hold.held and soft.hold.lost == "" and soft.solid.soft_finger_quality > 0.0
    assert np.all(soft.hold.torsion_coefficients > 0.001) and soft.hold.perturbations.torsion_use < 1.5
    assert not point.hold.held and point.hold.lost == "gravity" and point.hold.gravity.rotation > math.radians(3.0)
    assert point.hold.gravity.displacement < 0.005  # it turns, it does not slide
    assert np.all(point.hold.torsion_coefficients == 0.0) and point.solid.soft_finger_quality == 0.0


def test_the_spatial_diagram_has_two_coordinates_per_contact_and_every_arm_joint_in_the_reflex():
    from pydrake.systems.analysis import Simulator

    from drake_grasp.hand.grasp_diagram import set_initial_state

    handles = build_grasp_diagram("octahedron", 3)
    assert handles.integrator.GetOutputPort("psi").size() == 6
    assert handles.measurement.GetOutputPort("psi_measured").size() == 6
    assert handles.wrench_closure.force_closure.GetInputPort("task_wrench").size() == 6
    assert all(handles.reflex.core.parameters.active_arm_joints)  # the waist too
    assert handles.perturbations.perturbations == SPATIAL_PERTURBATIONS
    torques = np.array([t for _, t in SPATIAL_PERTURBATIONS])
    forces = np.array([f for f, _ in SPATIAL_PERTURBATIONS])
    for axis in range(3):  # along and about every axis, both ways
        assert {np.sign(f) for f in forces[:, axis] if f} == {1.0, -1.0}
        assert {np.sign(t) for t in torques[:, axis] if t} == {1.0, -1.0}
    assert build_grasp_diagram("square", 2).perturbations.perturbations == PERTURBATIONS
    simulator = Simulator(handles.diagram)
    root = simulator.get_mutable_context()
    set_initial_state(handles, root)
    measured = handles.measurement.GetOutputPort("psi_measured").Eval(handles.measurement.GetMyContextFromRoot(root))
    # The fingertips start on their targets: the measured directions are the initial ones.
    octahedron = handles.object
    start = octahedron.contact_point(handles.psi0.reshape(3, 2))
    np.testing.assert_allclose(octahedron.contact_point(measured.reshape(3, 2)), start, atol=2e-3)


@pytest.fixture(scope="module")
def cube_three_fingers():
    """The 3-D loop on the cube, recorded for Meshcat: a short hold test (1 s under gravity,
    then the twelve perturbations for 0.1 s each)."""
    from drake_grasp.hand.plant import recording_meshcat

    grasp = GraspParameters(hold_time=1.0, perturbation_duration=0.1)
    return run_grasp("cube", 3, grasp=grasp, meshcat=recording_meshcat(), record_html=True), grasp


def test_the_cube_is_grasped_with_three_fingers_and_held(cube_three_fingers):
    result, grasp = cube_three_fingers
    cube = get_solid("cube")
    assert result.formation.converged and result.formation.steps > 5
    assert result.coordinate_dim == 2 and result.formation.psi_measured.shape == (6,)
    measured = result.formation.psi_measured.reshape(3, 2)
    # Exact eps_S of the measured contacts is what the result says, and it is the least any
    # contacts on their facets reach (no three facet normals of a cube cancel: 1/9).
    expected = float(np.asarray(sufficiency(exact_wrench(cube, measured[None]).w, np.zeros(6))).ravel()[0])
    assert result.measures.epsilon_measured == pytest.approx(expected)
    assert list(result.solid.faces) == list(cube.face_index(measured))
    assert result.solid.facet_residual == pytest.approx(1.0 / 9.0, rel=1e-6)
    assert result.measures.epsilon_measured == pytest.approx(result.solid.facet_residual, abs=1e-4)
    assert len(set(result.solid.faces)) == 3
    # Held under gravity and under forces along and torques about every axis.
    assert result.perturbations == SPATIAL_PERTURBATIONS
    assert result.hold.held and math.isfinite(result.hold.perturbation_start_time)
    assert result.hold.max_displacement <= grasp.displacement_limit
    assert result.hold.max_rotation <= grasp.rotation_limit
    assert np.all(result.hold.normal_forces > 0.1)
    assert result.hold.perturbations.friction_use < 1.0 and result.hold.perturbations.torsion_use < 1.0
    assert result.measures.force_closure_quality > 0.0
    assert result.solid.soft_finger_quality >= result.measures.force_closure_quality
    assert np.all(result.hold.torsion_coefficients > 0.0)
    assert result.timing.cpu_real_time_factor > 0.0
    report = result.to_dict()
    for key in ("faces", "facet_residual", "torsion_coefficients_mm", "soft_finger_quality", "torsion_use_hold",
                "torsion_use_perturbations"):
        assert key in report
    assert np.shape(report["theta_measured_final"]) == (3, 2)
    assert len(report["perturbations"]) == 12


ROOT = __import__("pathlib").Path(__file__).resolve().parents[1]


def _report_script():
    from analysis_scripts import analysis_script

    return analysis_script("hand_grasp_report")


def test_the_docs_table_is_the_committed_summary_rendered():
    rows = json.loads((ROOT / "docs" / "results" / "data" / "spatial_grasps.json").read_text())
    page = (ROOT / "docs" / "spatial-grasps.md").read_text()
    block = page.split("<!-- BEGIN generated spatial_grasps -->\n")[1].split("<!-- END generated spatial_grasps -->")[0]
    assert block == "\n" + spatial_grasps_table(rows) + "\n"  # blank lines about a generated block (docs_results)
    # Every solid, 2-4 fingers, both squeezes; the summary keeps the table's columns only.
    assert {(r["object"], r["fingers"], r["squeeze_direction"]) for r in rows} == {
        (name, n, squeeze) for name in solid_names() for n in (2, 3, 4) for squeeze in ("normal", "internal")}
    assert all(set(r) == set(SUMMARY_KEYS) for r in rows)


def test_the_report_tables_the_runs_on_solids(cube_three_fingers):
    report = _report_script()
    result, _ = cube_three_fingers
    row = result.to_dict()
    internal = dict(row, squeeze_direction="internal", held=False, lost="torque +x")
    table = spatial_grasps_table(summary_rows([row, internal])).splitlines()
    assert len(table) == 3 and table[2].startswith("| Cube | 3 | ")
    cells = [cell.strip() for cell in table[2].split("|")[1:-1]]
    assert cells[2] == str(result.formation.steps) and cells[4] == f"{result.solid.facet_residual:.2g}"
    assert cells[7].startswith("yes, ") and cells[8].startswith("**no**, lost under torque +x; ")
    assert report._spatial_line(row).startswith("cube ")


def test_the_spatial_grasp_figure(cube_three_fingers, tmp_path):
    from drake_grasp.hand.hand_figures import figure_grasp, save

    result, _ = cube_three_fingers
    figure = figure_grasp(result)
    assert len(figure.axes) == 4
    assert [axes.name for axes in figure.axes[:2]] == ["3d", "3d"]
    # (C) the activations A_FC, A_MC and (D) the errors over grasp formation.
    times = result.logs["activations"][0]
    for axes in figure.axes[2:]:
        lines = [line for line in axes.get_lines() if len(line.get_xdata()) > 2]
        assert len(lines) == 2
        assert len(lines[0].get_xdata()) == np.count_nonzero(times <= result.formation.formation_time + 1e-9)
    assert save(figure, tmp_path / "fig.png").stat().st_size > 20000
    legends = [[text.get_text() for text in axes.get_legend().get_texts()] for axes in figure.axes]
    assert legends[0] == ["arm", "thumb", "fingers", "start (dotted)", "formed (solid)", "object"]
    assert legends[1] == ["contacts (estimator)", "inward normals (contact forces)", "thumb tip", "finger tips",
                          "object"]
    assert legends[2][:2] == [r"$A_{FC}$ (force closure)", r"$A_{MC}$ (moment closure)"]
    assert legends[3][:2] == [r"$\epsilon_{FC}$ (Eq 17)", r"$\epsilon_{MC}$ (Eq 26)"]
    assert [axes.get_xlabel() for axes in figure.axes] == ["x (mm)", "x (mm)", "t (s)", "t (s)"]
    title = figure._suptitle.get_text()
    assert r"exact $\epsilon_S$" in title and "finger 1" in title and "finger_" not in title


def _recorded_messages(html: str) -> list:
    return [base64.b64decode(blob) for blob in
            re.findall(r"data:application/octet-binary;base64,([A-Za-z0-9+/=]+)", html)]


def test_the_recording_holds_the_scene_the_contact_forces_and_the_camera(cube_three_fingers):
    result, _ = cube_three_fingers
    messages = _recorded_messages(result.html)
    animation = [m for m in messages if b"set_animation" in m]
    assert len(animation) == 1
    paths = set(re.findall(rb"/drake/[A-Za-z0-9_/.:-]+", animation[0]))
    assert any(b"/drake/contact_forces/" in path and b"thumb" in path for path in paths)  # ContactVisualizer
    assert any(b"/cube" in path for path in paths) and any(b"finger_1" in path for path in paths)
    assert any(b"set_target" in m for m in messages)  # the camera's target


CHROMIUM_FLAGS = ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
                  "--disable-component-update", "--disable-sync", "--no-first-run",
                  "--enable-unsafe-swiftshader")  # WebGL in software, without the deprecated fallback


def _chromium():
    """The Chromium on PATH or in /usr/bin, or None."""
    for name in ("chromium", "chromium-browser"):
        for path in (shutil.which(name), f"/usr/bin/{name}"):
            if path and os.access(path, os.X_OK):
                return path
    return None


def test_the_recording_opens_framed_on_the_hand_and_the_object_in_chromium(cube_three_fingers, tmp_path):
    browser = _chromium()
    if browser is None:
        pytest.skip("no Chromium here to open the recording in (Debian's chromium package; .ci/run installs it)")
    import matplotlib.image as mpimg

    result, _ = cube_three_fingers
    page = tmp_path / "grasp.html"
    page.write_text(result.html)
    shot = tmp_path / "grasp.png"
    command = [browser, *CHROMIUM_FLAGS, f"--user-data-dir={tmp_path / 'profile'}", "--window-size=800,600",
               "--virtual-time-budget=5000", f"--screenshot={shot}", page.as_uri()]
    completed = subprocess.run(command, capture_output=True, text=True, timeout=120)
    assert completed.returncode == 0 and shot.is_file(), completed.stderr[-2000:]
    image = mpimg.imread(str(shot))[..., :3]
    assert image.shape[:2] == (600, 800)
    height, width = image.shape[:2]
    centre = image[height // 4:3 * height // 4, width // 4:3 * width // 4]
    background = np.median(image[5:35, 5:35].reshape(-1, 3), axis=0)
    red, green, blue = centre[..., 0], centre[..., 1], centre[..., 2]
    # The centre is the scene, not the background; in it the object (diffuse 0.2, 0.5, 0.9)
    # and the palm (grey 0.45, 0.45, 0.5) fill a good part (each about 10 %; the default
    # camera, far away, shows neither: under 1 %).
    assert np.mean(np.abs(centre - background).max(axis=-1) > 0.12) > 0.5
    assert np.mean(blue - red > 0.25) > 0.03
    grey = (np.abs(red - green) < 0.04) & (np.abs(green - blue) < 0.08) & (centre.max(axis=-1) < 0.5) \
        & (centre.max(axis=-1) > 0.15)
    assert np.mean(grey) > 0.03


def test_simulate_command_on_a_solid(capsys, tmp_path):
    assert main(["simulate", "--object", "cube", "--fingers", "2", "--no-hold", "--json", "--out", str(tmp_path),
                 "--quiet"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["object"] == "cube" and report["fingers"] == 2 and report["converged"]
    assert np.shape(report["theta_final"]) == (2, 2) and report["faces"] == [3, 1]
    assert report["facet_residual"] == pytest.approx(0.0, abs=1e-9)
    cube = get_solid("cube")
    theta = np.array(report["theta_final"])[None]
    assert report["epsilon"] == pytest.approx(float(np.asarray(sufficiency(exact_wrench(cube, theta).w,
                                                                            np.zeros(6))).ravel()[0]))
    assert (tmp_path / "fig15_cube_2.png").is_file()


def test_simulate_grasps_a_solid_from_a_mesh(capsys, tmp_path, monkeypatch):
    import trimesh

    monkeypatch.setenv("DRAKE_GRASP_CACHE", str(tmp_path / "cache"))
    path = tmp_path / "block.obj"
    trimesh.creation.box(extents=(0.07, 0.05, 0.06)).subdivide().export(path)  # 48 triangles, 6 facets
    assert main(["simulate", "--mesh", str(path), "--fingers", "2", "--no-hold", "--json", "--quiet"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["object"] == "block" and report["converged"] and report["mesh"]["mesh"] == str(path)
    assert report["facet_residual"] == pytest.approx(0.0, abs=1e-9)  # two opposite faces
    # The body: the hull as collision geometry (its OBJ), the mesh itself as visual geometry.
    written = sorted(p.name for p in (tmp_path / "cache").rglob("block*"))
    assert written == ["block.obj", "block.sdf", "block_visual.obj"]
    sdf = next((tmp_path / "cache").rglob("block.sdf")).read_text()
    assert "<uri>block_visual.obj</uri>" in sdf and "<uri>block.obj</uri><drake:declare_convex/>" in sdf
    assert main(["simulate", "--mesh", str(tmp_path / "none.obj"), "--fingers", "2"]) == 2
    assert "--mesh" in capsys.readouterr().err


def test_simulate_names_the_solids_for_an_unknown_object(capsys):
    assert main(["simulate", "--object", "dodecahedron", "--fingers", "3"]) == 2
    error = capsys.readouterr().err
    assert "unknown object" in error and "cube" in error and "\n" == error[-1] and error.count("\n") == 1
