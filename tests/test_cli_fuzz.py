"""A fuzz of the command line (hypothesis): random option values -- numbers huge and tiny,
negative, non-finite or not numbers, malformed lists, empty and unknown names, unusable paths
-- given to every subcommand in this process. Every invocation ends with status 0 (stderr
silent, --json output strict JSON) or status 2 with one line on stderr; never a traceback,
never a warning.

Valid runs are kept cheap (few trials and steps, no figures); ``simulate``, ``reflex``,
``figures`` and ``convexity`` always get one value they must refuse, since a valid run of
them takes minutes."""

import json
import math
import warnings
from pathlib import Path

import numpy as np
import pytest
from hypothesis import event, given, settings
from hypothesis import strategies as st

from drake_grasp.cli import main
from property_strategies import sufficiency_bound

#: Words that are not what any option wants, or only just.
ODD_WORDS = ["", " ", "-", "--", ",", ",,", "nan", "-nan", "inf", "-inf", "1e400", "-1e400", "1e-400", "0x1f",
             "abc", "1,,2", "1,", ",1", "1 2", "pi", "-pi/8", "3pi/4", "pi/0", "2*pi", "\u03c0/2", "1e308", "-0",
             "0", "1", "-1", "2.5", "1_000", "\u0663", "1;2", "'1'"]

numbers = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.floats(-10.0, 10.0).map(lambda x: f"{x:.3g}"),
    st.integers(-5, 10).map(str),
    st.sampled_from(ODD_WORDS),
)
small_counts = st.one_of(st.integers(-2, 3).map(str), st.sampled_from(["x", "", "2.5", "1e3", "-0", "1,2"]))


def lists(items, max_size=4):
    """A list option's value: items joined by commas, spaces or a malformed separator."""
    return st.tuples(st.lists(items, min_size=0, max_size=max_size),
                     st.sampled_from([",", " ", ", ", ",,", ";"])).map(lambda pair: pair[1].join(pair[0]))


names = st.sampled_from(["square", "circle", "trapezoid", "cube", "octahedron", "Square", "nosuch", "", "solids",
                         "square,circle", "square,,circle", "cube,square", ",", "prism_square"])
vertices = st.one_of(
    st.sampled_from(["0,0 0.08,0 0.1,0.05 0.02,0.07", "-0.05,-0.05 0.05,-0.05 0.05,0.05 -0.05,0.05",
                     "0,0 1,0 2,0", "0,0 1e300,0 1e300,1e300 0,1e300", "0,0 1e200,0 0,1e-200", "0,0 1,0",
                     "0,0,0 0.1,0,0 0,0.1,0 0,0,0.1", "0,0,0 1,0,0 0,1,0 1,1,0", "0,0 1,0 0,1,5", "x,y 1,2 3,4",
                     "0,0;1,0;0,1", "0,0 1,0 1,1 0.5,0.2", "0,0 nan,0 0,1", ""]),
    lists(st.tuples(numbers, numbers).map(",".join), max_size=5),
)
variants = st.sampled_from(["published", "improved", "gradient_weighted", "bogus", "", "published,improved",
                            "published,,improved", "Published"])

#: Per subcommand: the options the fuzz may give and the strategy of their values.
ESTIMATE = {
    "--object": names, "--vertices": vertices, "--contacts": small_counts, "--theta0": lists(numbers),
    "--phi0": lists(numbers), "--seed": st.one_of(st.integers(-3, 2**70).map(str), st.sampled_from(ODD_WORDS)),
    "--gain": numbers, "--tolerance": numbers, "--max-steps": small_counts, "--luce-r": numbers,
    "--luce-theta": numbers, "--luce-sigma": numbers, "--bias": lists(numbers, 7), "--variant": variants,
    "--out": st.just(""),
}
RUNS = {
    "--objects": names, "--contacts": lists(small_counts, 2), "--trials": small_counts, "--seed": small_counts,
    "--gain": numbers, "--tolerance": numbers, "--max-steps": small_counts, "--jobs": small_counts,
    "--out": st.just(""),
}
EXPERIMENT = {**RUNS, "--variant": variants, "--luce-r": numbers, "--luce-theta": numbers, "--luce-sigma": numbers,
              "--friction": numbers}
SWEEP = {**RUNS, "--variant": variants, "--r": lists(numbers, 2), "--theta": lists(numbers, 2),
         "--sigma": lists(numbers, 2)}


@st.composite
def invocation(draw, options, flags=()):
    """Words for a subcommand: some of ``options`` with drawn values (``--opt value`` or
    ``--opt=value``), some of the ``flags``."""
    words = []
    for option in draw(st.lists(st.sampled_from(sorted(options)), max_size=5, unique=True)):
        value = draw(options[option])
        words += [f"{option}={value}"] if draw(st.booleans()) else [option, value]
    words += draw(st.lists(st.sampled_from(flags), max_size=len(flags), unique=True)) if flags else []
    return words


def outcome(arguments, capsys):
    """Run the command line on ``arguments``; assert the contract; return the status and the
    standard output."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            status = main(arguments)
        except SystemExit as exit_info:
            status = exit_info.code
    out, err = capsys.readouterr()
    assert not caught, (arguments, [str(w.message) for w in caught])
    assert "Traceback" not in err
    assert status in (0, 2), (arguments, status, err)
    event(f"status {status}")
    if status == 2:
        assert len(err.splitlines()) == 1 and err.endswith("\n"), (arguments, err)
    else:
        assert err == "", (arguments, err)
        if "--json" in arguments:
            json.loads(out, parse_constant=lambda constant: pytest.fail(f"{constant} in the JSON of {arguments}"))
    return status, out


def fewer(share: int) -> settings:
    """The current profile's settings with ``1/share`` of its examples (runs that cost more)."""
    return settings(max_examples=max(3, settings().max_examples // share))


@given(words=invocation(ESTIMATE, flags=("--json",)))
def test_estimate_fuzz(words, capsys):
    outcome(["estimate", "--max-steps", "40", *words], capsys)


finite = st.one_of(st.floats(allow_nan=False, allow_infinity=False), st.floats(-10.0, 10.0)).map(repr)
#: Options of ``estimate`` with numbers that parse (finite, of any size and sign): the runs they reach.
ESTIMATE_NUMBERS = {
    "--theta0": lists(finite, 3).filter(lambda text: text and ",," not in text and ";" not in text),
    "--gain": finite, "--tolerance": finite, "--luce-r": finite, "--luce-theta": finite, "--luce-sigma": finite,
    "--bias": st.lists(st.floats(-1.0, 1.0), min_size=3, max_size=3).map(lambda v: ",".join(map(repr, v))),
    "--object": st.sampled_from(["square", "circle", "irregular_pentagon"]),
}


def option_value(words, option, default=None):
    """The value ``words`` give ``option`` (``--opt value`` or ``--opt=value``; the last one)."""
    value = default
    for index, word in enumerate(words):
        if word == option:
            value = words[index + 1]
        elif word.startswith(option + "="):
            value = word[len(option) + 1:]
    return value


@given(words=invocation(ESTIMATE_NUMBERS))
def test_estimate_fuzz_with_numbers_that_parse(words, capsys):
    status, out = outcome(["estimate", "--max-steps", "60", *words, "--json"], capsys)
    if status == 0:
        record = json.loads(out)
        assert all(0.0 <= theta < 2 * math.pi for theta in record["theta_initial"] + record["theta_final"])
        bias = np.array([float(x) for x in option_value(words, "--bias", "0,0,0").split(",")])
        assert 0.0 <= record["epsilon"] <= sufficiency_bound(bias, 3) * (1 + 1e-12)


@fewer(3)
@given(words=invocation(EXPERIMENT, flags=("--json",)))
def test_experiment_fuzz(words, tmp_path, capsys):
    base = ["experiment", "--objects", "square", "--contacts", "2", "--trials", "1", "--variant", "published",
            "--max-steps", "30", "--skip-measures", "--skip-figures", "--quiet", "--out", str(tmp_path / "run")]
    outcome([*base, *words], capsys)


@fewer(3)
@given(words=invocation(SWEEP, flags=("--json",)))
def test_sweep_fuzz(words, tmp_path, capsys):
    base = ["sweep", "--objects", "square", "--contacts", "2", "--trials", "1", "--r", "0", "--theta", "0",
            "--sigma", "500", "--max-steps", "30", "--skip-figures", "--quiet", "--out", str(tmp_path / "run")]
    outcome([*base, *words], capsys)


@given(flags=st.lists(st.sampled_from(["--json", "--solids"]), unique=True), out=st.sampled_from([None, "", "objects"]))
def test_objects_fuzz(flags, out, tmp_path, capsys):
    outcome(["objects", *flags, *([] if out is None else ["--out", out and str(tmp_path / out)])], capsys)


@pytest.fixture
def bad_files(tmp_path):
    """Files that ``figures`` must refuse as results or as a sweep."""
    files = {"list": "[1, 2]", "text": '"results"', "torn": '{"complete": tr', "empty": "",
             "incomplete": '{"complete": false}', "number": "3.5", "nan": '{"complete": NaN}',
             "other": '{"format": "drake_grasp.spatial_experiment/1", "complete": true}',
             "experiment": '{"format": "drake_grasp.experiment/1", "complete": true, "config": {}, "trials": []}',
             "keys": '{"complete": true, "config": {}}'}
    for name, text in files.items():
        (tmp_path / f"{name}.json").write_text(text)
    (tmp_path / "folder.json").mkdir()
    return tmp_path


@given(data=st.data())
def test_figures_fuzz(data, bad_files, capsys):
    refused = ["list", "text", "torn", "empty", "incomplete", "number", "nan", "other", "keys", "folder", "missing"]
    results = data.draw(st.sampled_from(refused))
    words = ["figures", "--quiet", "--out", str(bad_files / "figures"), "--results", str(bad_files / f"{results}.json")]
    if data.draw(st.booleans()):
        sweep = data.draw(st.sampled_from(refused + ["experiment"]))
        words += ["--sweep", str(bad_files / f"{sweep}.json")]
    words += data.draw(invocation({"--seed": small_counts}, flags=("--json",)))
    assert outcome(words, capsys)[0] == 2


@given(data=st.data())
def test_simulate_and_reflex_fuzz(data, tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    refused = {
        "simulate": [["--fingers", "5"], ["--fingers", "x"], ["--object", "nosuch"], ["--object", ""],
                     ["--mesh", str(blocker)], ["--seed", "-1"], ["--html", str(blocker / "x.html")], ["--out", ""],
                     ["--html", str(tmp_path)], ["--squeeze", "sideways"], ["--out", str(blocker / "sub")]],
        "reflex": [["--angle", "nan"], ["--angle", "90"], ["--angle", "-inf"], ["--duration", "-1"],
                   ["--duration", "0"], ["--duration", "x"], ["--html", str(blocker / "x.html")], ["--out", ""],
                   ["--ascent", "sideways"]],
    }
    command = data.draw(st.sampled_from(sorted(refused)))
    words = ["simulate", "--object", "square", "--fingers", "2", "--no-hold", "--quiet"] if command == "simulate" \
        else ["reflex"]
    words += data.draw(invocation({"--seed": small_counts} if command == "simulate" else {"--angle": numbers},
                                  flags=("--json",)))
    words += data.draw(st.sampled_from(refused[command]))  # last: an option given twice takes the last value
    assert outcome(words, capsys)[0] == 2


@given(claims=lists(st.sampled_from(["no-such-claim", "", " ", "eq11,", "x"]), 3))
def test_convexity_fuzz(claims, capsys):
    assert outcome(["convexity", "--quiet", "--claims", claims or ","], capsys)[0] == 2


# -- The run surfaces: --jobs, --scheduler, --html ------------------------------------------------

#: ``--jobs`` values: ordinary, none, far beyond the machine, past the integers of C, not numbers.
JOBS = st.one_of(st.integers(-2, 3).map(str),
                 st.sampled_from(["10000", "99999999999999999999", "1e3", "x", "", "2.5", "-0", "1,2"]))
#: ``--scheduler`` values that reach no scheduler, at once (127.0.0.1 only: no other address is
#: ever a target): empty, refused, malformed, unknown schemes.
SCHEDULERS = st.sampled_from(["", " ", "tcp://127.0.0.1:1", "127.0.0.1:1", "tcp://127.0.0.1:notaport",
                              "tcp://127.0.0.1:99999", "nosuch://127.0.0.1:1", "tcp://[::1"])
RUN_SURFACES = {"--jobs": JOBS, "--scheduler": SCHEDULERS}


@fewer(3)
@given(command=st.sampled_from(["experiment", "sweep"]), words=invocation(RUN_SURFACES, flags=("--json",)))
def test_jobs_and_scheduler_fuzz(command, words, tmp_path, capsys):
    import tempfile

    out = Path(tempfile.mkdtemp(dir=tmp_path)) / "run"  # one folder per example (tmp_path is shared)
    base = {"experiment": ["--variant", "published", "--skip-measures"], "sweep": ["--r", "0", "--theta", "0",
                                                                                    "--sigma", "500"]}[command]
    status, _ = outcome([command, "--objects", "square", "--contacts", "2", "--trials", "1", "--max-steps", "30",
                         "--skip-figures", "--quiet", "--out", str(out), *base, *words], capsys)
    if option_value(words, "--scheduler") is not None:
        assert status == 2 and not out.exists()  # no scheduler answers, nothing is written
    jobs = option_value(words, "--jobs")
    if jobs in ("10000", "99999999999999999999"):
        assert status == 2


@given(data=st.data())
def test_html_fuzz(data, tmp_path, capsys):
    import tempfile

    tmp_path = Path(tempfile.mkdtemp(dir=tmp_path))  # one folder per example (tmp_path is shared)
    blocker = tmp_path / "file"
    blocker.write_text("x")
    html = data.draw(st.sampled_from(["", str(tmp_path), str(blocker / "x.html"), str(blocker), "/sys/kernel/x.html",
                                      "/proc/x.html", str(tmp_path / "new" / "x.html")]))
    command = data.draw(st.sampled_from(["simulate", "reflex"]))
    words = ["simulate", "--object", "square", "--fingers", "2", "--no-hold", "--quiet"] if command == "simulate" \
        else ["reflex"]
    words += [f"--html={html}"] if data.draw(st.booleans()) else ["--html", html]
    if html in (str(blocker), str(tmp_path / "new" / "x.html")):  # a path the run could write: refuse another option
        words += ["--fingers", "5"] if command == "simulate" else ["--duration", "0"]
    assert outcome(words, capsys)[0] == 2
    assert sorted(path.name for path in tmp_path.iterdir()) == ["file"] and blocker.read_text() == "x"


# -- Meshes: --mesh, --mesh-name, --density (and --scale) -----------------------------------


@pytest.fixture(scope="module")
def mesh_fuzz_files(tmp_path_factory):
    """Mesh files for the fuzz: usable ones (a crate, a torus), one too small for the hand, one
    named like a catalog solid, unreadable ones, a folder, a missing file, a path too long."""
    import trimesh

    folder = tmp_path_factory.mktemp("fuzz-meshes")
    trimesh.creation.box((0.08, 0.06, 0.05)).export(folder / "crate.stl")
    trimesh.creation.torus(0.05, 0.02).export(folder / "ring.obj")
    trimesh.creation.box((0.001, 0.001, 0.001)).export(folder / "mm1.stl")
    trimesh.creation.box((0.08, 0.06, 0.05)).export(folder / "cube.obj")
    (folder / "junk.stl").write_bytes(bytes(range(256)) * 3)
    (folder / "zero.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 0 1 2\nf 1 2 3\nf 0 1 3\nf 0 2 3\n")
    (folder / "flat.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 2 4 3\n")
    (folder / "folder.obj").mkdir()
    return {"usable": [str(folder / "crate.stl"), str(folder / "ring.obj")],
            "refused": [str(folder / name) for name in ("mm1.stl", "cube.obj", "junk.stl", "zero.obj", "flat.obj",
                                                        "folder.obj", "missing.stl", "x" * 300 + ".obj")]}


mesh_names = st.sampled_from(["crate_a", "Part-2.v1", "a/b", "a<b", 'a"b', "../../etc/x", "x" * 300, "cube", "Box",
                              "", " ", "-x", ".hidden", "a b", "\u00fc", "sphere", "ok+1"])
densities = st.one_of(numbers, st.sampled_from(["1e300", "1e-300", "300", "1100", "0", "-300"]))
scales = st.sampled_from(["1", "0.5", "2", "0", "-1", "nan", "1e300", "1e-300", "x"])


def mesh_words(data, files, usable_only=False):
    """``--mesh FILE`` and some of ``--mesh-name``, ``--density``, ``--scale`` drawn for the fuzz."""
    pool = files["usable"] if usable_only else files["usable"] + files["refused"]
    words = ["--mesh", data.draw(st.sampled_from(pool), label="mesh")]
    options = {"--mesh-name": mesh_names, "--density": densities, "--scale": scales}
    for option in data.draw(st.lists(st.sampled_from(sorted(options)), max_size=3, unique=True), label="options"):
        value = data.draw(options[option], label=option)
        words += [f"{option}={value}"] if data.draw(st.booleans()) else [option, value]
    return words


@fewer(2)
@given(data=st.data())
def test_estimate_and_experiment_mesh_fuzz(data, mesh_fuzz_files, tmp_path, capsys):
    if data.draw(st.booleans(), label="experiment"):
        words = ["experiment", "--contacts", "3", "--trials", "1", "--variant", "published", "--max-steps", "20",
                 "--skip-measures", "--skip-figures", "--quiet", "--out", str(tmp_path / "run")]
    else:
        words = ["estimate", "--contacts", "3", "--max-steps", "20"]
    words += mesh_words(data, mesh_fuzz_files)
    words += data.draw(st.lists(st.just("--json"), max_size=1), label="json")
    status, out = outcome(words, capsys)
    if status == 0 and "--json" in words and words[0] == "estimate":
        record = json.loads(out)
        assert set(record["mesh"]["hull"]) >= {"watertight", "convex", "volume_ratio", "planes"}


@given(data=st.data())
def test_simulate_mesh_fuzz(data, mesh_fuzz_files, tmp_path, capsys):
    words = ["simulate", "--fingers", "3", "--no-hold", "--quiet", *mesh_words(data, mesh_fuzz_files)]
    # Last (an option given twice takes the last value): one value simulate must refuse.
    words += data.draw(st.sampled_from([["--mesh", mesh_fuzz_files["refused"][0]], ["--mesh-name", "a/b"],
                                        ["--density", "nan"], ["--density", "-1"], ["--scale", "0"],
                                        ["--mesh", mesh_fuzz_files["refused"][2]]]), label="refused")
    assert outcome(words, capsys)[0] == 2
