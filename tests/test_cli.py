"""The drake-grasp command line: estimate, objects, and one-line errors."""

import json
import pytest

from drake_grasp.cli import main
from scalar_helpers import assert_one_line_error


def test_estimate_json_on_the_square(capsys):
    assert main(["estimate", "--object", "square", "--contacts", "2", "--theta0", "0.1,3.0", "--json"]) == 0
    record = json.loads(capsys.readouterr().out)
    for key in ("object", "contacts", "theta_initial", "theta_final", "steps", "converged", "epsilon",
                "epsilon_fc", "epsilon_mc", "activation_fc", "faces"):
        assert key in record
    assert record["converged"] and record["epsilon"] < 1e-6
    assert sorted(record["faces"]) == [0, 2]
    assert record["theta_initial"] == [0.1, 3.0]


def test_estimate_writes_a_figure_and_a_result_file(tmp_path, capsys):
    assert main(["estimate", "--object", "irregular_pentagon", "--contacts", "3", "--seed", "1",
                 "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "Irregular Pentagon" in out and "steps" in out
    figure = tmp_path / "estimate_irregular_pentagon_3.png"
    assert figure.stat().st_size > 10_000
    assert figure.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    record = json.loads((tmp_path / "estimate_irregular_pentagon_3.json").read_text())
    assert record["contacts"] == 3 and record["object"] == "irregular_pentagon"


def test_seeded_estimates_are_deterministic(capsys):
    main(["estimate", "--object", "trapezoid", "--contacts", "3", "--seed", "5", "--json"])
    first = capsys.readouterr().out
    main(["estimate", "--object", "trapezoid", "--contacts", "3", "--seed", "5", "--json"])
    assert capsys.readouterr().out == first


def test_custom_vertices_any_orientation(capsys):
    assert main(["estimate", "--vertices", "0,0 0,0.06 0.08,0.06 0.08,0", "--theta0", "0.2,3.0", "--json"]) == 0
    record = json.loads(capsys.readouterr().out)
    assert record["object"] == "custom" and len(record["vertices"]) == 4


def test_objects_lists_the_catalog(capsys):
    assert main(["objects", "--json"]) == 0
    objects = json.loads(capsys.readouterr().out)
    assert len(objects) == 10 and objects[0]["name"] == "circle"


@pytest.mark.parametrize("arguments, fragment", [
    (["--object", "foo"], "unknown object"),
    (["--vertices", "0,0 1,0 2,0"], "collinear"),
    (["--vertices", "0,0 1,0 1,1 0.5,0.2 0,1"], "not convex"),
    (["--theta0", "0.1,nan"], "finite"),
    (["--contacts", "3", "--theta0", "1,2"], "--contacts is 3"),
    (["--contacts", "0"], "at least 1"),
    (["--gain", "-1"], "gain must be a positive"),
    (["--gain", "0"], "gain must be a positive"),
    (["--tolerance", "0"], "tolerance"),
    (["--luce-sigma", "-5"], "sigma"),
    (["--bias", "0.5,0"], "needs 3 elements"),
    (["--object", "square", "--vertices", "0,0 1,0 0,1"], "not allowed with"),
    (["--out", "/proc/forbidden/x"], "output folder"),
])
def test_bad_input_is_one_line_on_stderr_with_status_2(arguments, fragment):
    assert_one_line_error(["estimate", *arguments], fragment)


def test_result_files_are_written_atomically_with_ordinary_permissions(tmp_path):
    import os
    import stat

    from drake_grasp.base.io import atomic_write_json

    target = tmp_path / "r.json"
    atomic_write_json(target, {"a": 1})
    atomic_write_json(target, {"a": 2})
    assert json.loads(target.read_text()) == {"a": 2}
    assert [p.name for p in tmp_path.iterdir()] == ["r.json"]  # no temporary file left
    umask = os.umask(0)
    os.umask(umask)
    assert stat.S_IMODE(target.stat().st_mode) == 0o666 & ~umask
