"""The command line on solids: estimate (theta and phi), 3-D vertices, one-line errors."""

import json
import math
import pytest

from drake_grasp.cli import main
from scalar_helpers import assert_one_line_error


def test_estimate_json_on_the_cube(capsys):
    assert main(["estimate", "--object", "cube", "--contacts", "4", "--json"]) == 0
    record = json.loads(capsys.readouterr().out)
    for key in ("object", "contacts", "theta_initial", "theta_final", "phi_initial", "phi_final", "steps",
                "converged", "epsilon", "epsilon_fc", "epsilon_mc", "activation_fc", "faces"):
        assert key in record
    assert record["object"] == "cube" and record["contacts"] == 4
    assert len(record["phi_final"]) == len(record["theta_final"]) == len(record["faces"]) == 4
    assert all(abs(p) <= math.pi / 2 for p in record["phi_initial"] + record["phi_final"])
    assert all(0 <= f < 6 for f in record["faces"])


def test_estimate_on_a_solid_names_the_stopping_variable_psi_theta_phi(capsys):
    assert main(["estimate", "--object", "prism_square", "--theta0", "0.1,3.0", "--max-steps", "50"]) == 0
    out = capsys.readouterr().out
    assert "max |delta psi| over (theta, phi) < 0.0001 rad" in out and "delta theta" not in out
    assert main(["estimate", "--object", "square", "--theta0", "0.1,3.0", "--max-steps", "50"]) == 0
    assert "max |delta theta| < 0.0001 rad" in capsys.readouterr().out


def test_estimate_with_given_azimuths_and_elevations(capsys):
    assert main(["estimate", "--object", "octahedron", "--theta0", "0.2,3.0,4.4", "--phi0", "0.5,-0.3,0.8",
                 "--json"]) == 0
    record = json.loads(capsys.readouterr().out)
    assert record["theta_initial"] == pytest.approx([0.2, 3.0, 4.4])
    assert record["phi_initial"] == pytest.approx([0.5, -0.3, 0.8])
    # Without --phi0 the contacts start on the equator.
    assert main(["estimate", "--object", "prism_square", "--theta0", "0.1,3.0", "--json"]) == 0
    record = json.loads(capsys.readouterr().out)
    assert record["phi_initial"] == [0.0, 0.0] and sorted(record["faces"]) == [0, 2]
    assert record["phi_final"] == pytest.approx([0.0, 0.0], abs=1e-12) and record["epsilon"] < 1e-6


def test_estimate_on_a_custom_polyhedron_writes_a_figure(tmp_path, capsys):
    vertices = "0,0,0 0.06,0,0 0,0.05,0 0,0,0.04 0.05,0.05,0.05"
    assert main(["estimate", "--vertices", vertices, "--contacts", "3", "--seed", "2", "--max-steps", "300",
                 "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "Custom polyhedron" in out and "final phi (deg)" in out
    figure = tmp_path / "estimate_custom_3.png"
    assert figure.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and figure.stat().st_size > 10_000
    record = json.loads((tmp_path / "estimate_custom_3.json").read_text())
    assert len(record["vertices"]) == 5 and len(record["vertices"][0]) == 3


@pytest.mark.parametrize("arguments, fragment", [
    (["--object", "square", "--theta0", "0.1,3", "--phi0", "0,0"], "--phi0 is for solids"),
    (["--object", "cube", "--phi0", "0,0"], "--phi0 needs --theta0"),
    (["--object", "cube", "--theta0", "0.1,3", "--phi0", "0"], "--phi0 gives 1"),
    (["--object", "cube", "--theta0", "0.1,3", "--phi0", "0,nan"], "finite"),
    (["--object", "cube", "--bias", "0.1,0,0"], "needs 6 elements"),
    (["--vertices", "0,0,0 1,0,0 0,1,0 1,1,0"], "coplanar"),
    (["--vertices", "0,0,0 1,0,0 0,1,0 0,0,1 0.1,0.1,0.1"], "not a vertex of the convex hull"),
    (["--object", "dodecahedron"], "unknown object"),
])
def test_bad_solid_input_is_one_line_on_stderr_with_status_2(arguments, fragment):
    assert_one_line_error(["estimate", *arguments], fragment)


def test_objects_lists_the_solids(capsys):
    assert main(["objects", "--solids", "--json"]) == 0
    solids = json.loads(capsys.readouterr().out)
    names = [s["name"] for s in solids]
    assert names[:5] == ["cube", "box", "regular_tetrahedron", "octahedron", "sphere"]
    assert len(names) == 15 and "prism_irregular_hexagon" in names
    assert {s["name"]: s["rotation_order"] for s in solids}["cube"] == 24
