"""The run surfaces under hostile but realistic use: a scheduler that never speaks or speaks
garbage, ``--jobs`` far beyond the machine, a density no body has, an output folder that cannot
be written (even by root), runs into a folder that holds earlier runs' files, and Meshcat,
which listens on localhost only and serves until Ctrl-C. Every refusal is one line on stderr
naming the option, exit status 2, before any work, and nothing is written; the processes,
servers and signals are real where the behaviour is about them."""

import contextlib
import json
import os
import signal
import socket
import subprocess
import sys
import threading
import time
import warnings
from pathlib import Path

import pytest
from cluster_helpers import ROOT, process_environment, run_command, time_limit

#: Seconds a test here may take (then it fails and its processes are torn down).
TEST_SECONDS = 120.0

#: A cheap planar experiment and sweep.
EXPERIMENT = ["experiment", "--objects", "square", "--contacts", "2", "--trials", "1", "--variant", "published",
              "--skip-measures", "--skip-figures", "--quiet"]
SWEEP = ["sweep", "--objects", "square", "--contacts", "2", "--trials", "1", "--r", "0", "--theta", "0", "--sigma",
         "500", "--skip-figures", "--quiet"]


@pytest.fixture(autouse=True)
def bounded_in_time():
    with time_limit(TEST_SECONDS):
        yield


def refused(arguments, capsys, *fragments):
    """Assert that ``drake-grasp ARGUMENTS`` (in this process) is refused in one line, without a
    traceback or a warning, holding every fragment; return the line."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        status, out, err = run_command([str(a) for a in arguments], capsys)
    assert status == 2, (status, out, err)
    assert len(err.splitlines()) == 1 and err.endswith("\n") and "Traceback" not in err, err
    assert not caught, [str(w.message) for w in caught]
    for fragment in fragments:
        assert fragment in err, err
    return err


def _start(arguments, cwd, **kwargs):
    """``drake-grasp ARGUMENTS`` as a process of its own (this tree's package)."""
    return subprocess.Popen([sys.executable, "-m", "drake_grasp.cli", *map(str, arguments)], cwd=cwd,
                            env=process_environment(), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            **kwargs)


@pytest.fixture
def processes():
    """Processes started by a test, killed and reaped whatever happens."""
    started = []
    yield started
    for process in started:
        if process.poll() is None:
            process.kill()
        with contextlib.suppress(Exception):
            process.communicate(timeout=30)


def _finished(process, timeout):
    out, err = process.communicate(timeout=timeout)
    return process.returncode, out, err


# -- A scheduler that never speaks, or speaks garbage -------------------------------------------


@contextlib.contextmanager
def listener(answer=None):
    """A TCP listener of this test on 127.0.0.1 (a free port) that accepts every connection and
    says nothing (``answer`` None) or ``answer``; yields its ``tcp://`` address."""
    server = socket.socket()
    server.bind(("127.0.0.1", 0))
    server.listen()
    server.settimeout(0.1)
    connections, stop = [], threading.Event()

    def serve():
        while not stop.is_set():
            try:
                connection, _ = server.accept()
            except OSError:
                continue
            connections.append(connection)
            if answer is not None:
                with contextlib.suppress(OSError):
                    connection.sendall(answer)

    thread = threading.Thread(target=serve, daemon=True)
    thread.start()
    try:
        yield f"tcp://127.0.0.1:{server.getsockname()[1]}", connections
    finally:
        stop.set()
        thread.join(timeout=5)
        for connection in connections:
            connection.close()
        server.close()


def test_an_experiment_against_a_scheduler_that_never_speaks_ends_in_seconds(tmp_path, processes):
    from drake_grasp.experiments.execution import CONNECT_TIMEOUT

    with listener() as (address, connections):
        started = time.monotonic()
        run = _start([*EXPERIMENT, "--scheduler", address, "--out", tmp_path / "out"], tmp_path)
        processes.append(run)
        status, out, err = _finished(run, timeout=60)
        elapsed = time.monotonic() - started
        assert connections, "the run never connected to the listener"
    assert status == 2 and err.count("\n") == 1 and "Traceback" not in err, err
    assert "--scheduler" in err and address in err and f"no answer within {CONNECT_TIMEOUT:g} s" in err
    assert elapsed < CONNECT_TIMEOUT + 10, f"{elapsed:.1f} s"  # the import of dask, then the timeout
    assert not (tmp_path / "out").exists()  # refused before the output folder is made


def test_a_sweep_against_a_scheduler_that_never_speaks_is_one_line(tmp_path, capsys):
    with listener() as (address, _):
        refused([*SWEEP, "--scheduler", address, "--out", tmp_path / "out"], capsys, "--scheduler", "no answer")
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("garbage", [b"\xff" * 64, b"HTTP/1.1 400 Bad Request\r\n\r\n", b"\x00" * 32])
def test_a_scheduler_that_answers_garbage_is_named_not_out_of_memory(garbage, tmp_path, capsys):
    with listener(garbage) as (address, _):
        err = refused([*SWEEP, "--scheduler", address, "--out", tmp_path / "out"], capsys,
                      "--scheduler", address, "not a Dask scheduler")
    assert "memory" not in err.lower()


# -- --jobs beyond the machine -------------------------------------------------------------------


def test_ten_thousand_jobs_are_refused_before_a_process_starts(tmp_path, processes):
    from drake_grasp.experiments.execution import job_limit

    run = _start([*EXPERIMENT, "--jobs", "10000", "--out", tmp_path / "out"], tmp_path)
    processes.append(run)
    status, out, err = _finished(run, timeout=60)
    assert status == 2 and err.count("\n") == 1 and "Traceback" not in err, err
    assert f"--jobs must be at most {job_limit()} on this machine" in err and "got 10000" in err
    assert not (tmp_path / "out").exists()


def test_ten_thousand_jobs_of_a_local_dask_cluster_are_refused(tmp_path, capsys):
    refused([*SWEEP, "--scheduler", "local", "--jobs", "10000", "--out", tmp_path / "out"], capsys, "--jobs",
            "at most")
    assert not (tmp_path / "out").exists()


def test_the_job_limit_follows_the_cores_and_the_open_files(monkeypatch):
    from drake_grasp.experiments import execution

    monkeypatch.setattr(execution, "available_cores", lambda: 3)
    monkeypatch.setattr(execution, "open_file_limit", lambda: None)
    assert execution.job_limit() == 3 * execution.JOBS_PER_CORE
    monkeypatch.setattr(execution, "open_file_limit", lambda: 8 * execution.FILES_PER_WORKER)
    assert execution.job_limit() == 4 and "open files" in execution.job_limit_reason()
    monkeypatch.setattr(execution, "open_file_limit", lambda: 1)
    assert execution.job_limit() == 1
    with pytest.raises(ValueError, match="at most 1 on this machine"):
        execution.Execution(jobs=2)


def _pid(_):
    time.sleep(0.2)
    return os.getpid()


def test_local_workers_are_no_more_than_the_tasks():
    import multiprocessing

    from drake_grasp.experiments.execution import Execution, job_limit

    if job_limit() < 3:
        pytest.skip("needs room for more workers than tasks")
    before = set(multiprocessing.active_children())
    with Execution(jobs=job_limit()) as execution:
        pids = execution.run(_pid, {"a": (1,), "b": (2,)})
        workers = set(multiprocessing.active_children()) - before
    assert len(workers) == 2 and set(pids.values()) <= {worker.pid for worker in workers}


# -- --density -------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def box(tmp_path_factory):
    import trimesh

    path = tmp_path_factory.mktemp("mesh") / "box.obj"
    trimesh.creation.box(extents=(0.05, 0.05, 0.05)).export(path)
    return path


@pytest.mark.parametrize("density", ["1e300", "0.01", "1e6"])
def test_a_density_no_body_has_is_refused_naming_density(density, box, capsys, monkeypatch):
    import drake_grasp.geometry.meshes

    monkeypatch.setattr(drake_grasp.geometry.meshes, "load_mesh_object", lambda *a, **k: pytest.fail("the mesh was read"))
    refused(["simulate", "--mesh", box, "--density", density, "--fingers", "3"], capsys, "--density", "must lie in",
            "kg/m^3")


def test_the_density_range_holds_for_the_api_and_the_help(box, capsys):
    from drake_grasp.geometry.meshes import DENSITY_RANGE, load_mesh_object

    low, high = DENSITY_RANGE
    assert load_mesh_object(box, density=high).density == high
    with pytest.raises(ValueError, match="mesh density must lie in"):
        load_mesh_object(box, density=1e300)
    status, out, _ = run_command(["simulate", "--help"], capsys)
    assert status == 0 and f"[{low:g}, {high:g}]" in " ".join(out.split())


# -- simulate's files ---------------------------------------------------------------------------


def test_simulate_into_one_folder_never_replaces_an_earlier_runs_files(tmp_path, capsys, monkeypatch):
    import matplotlib.pyplot as plt

    import drake_grasp.hand.hand_figures

    # Fig 15 itself takes seconds to draw; its file is what counts here.
    monkeypatch.setattr(drake_grasp.hand.hand_figures, "figure_grasp", lambda result: plt.figure(figsize=(1, 1)))
    base = ["simulate", "--object", "square", "--fingers", "2", "--no-hold", "--quiet", "--out", str(tmp_path)]
    status, _, err = run_command(base, capsys)
    assert status == 0, err
    first = {path.name: path.read_bytes() for path in tmp_path.iterdir()}
    assert sorted(first) == ["fig15_square_2.png", "simulate_square_2.json"]
    status, out, err = run_command([*base, "--seed", "3", "--json"], capsys)
    assert status == 0, err
    assert sorted(path.name for path in tmp_path.iterdir()) == [
        "fig15_square_2-2.png", "fig15_square_2.png", "simulate_square_2-2.json", "simulate_square_2.json"]
    assert {name: (tmp_path / name).read_bytes() for name in first} == first
    second = json.loads((tmp_path / "simulate_square_2-2.json").read_text())
    assert second["seed"] == 3 and json.loads(first["simulate_square_2.json"])["seed"] is None
    assert second["figures"] == [str(tmp_path / "fig15_square_2-2.png")] and json.loads(out) == second


def test_a_reserved_name_takes_the_number_its_related_files_are_free_at(tmp_path):
    from drake_grasp.base.io import numbered, reserve_file

    (tmp_path / "fig_a.png").write_bytes(b"")
    (tmp_path / "result_a-2.json").write_bytes(b"")
    path = reserve_file(tmp_path, "result_a", ".json", related=[("fig_a", ".png")])
    assert path.name == "result_a-3.json" and path.exists()
    assert numbered(path, "result_a", ".json", "fig_a", ".png").name == "fig_a-3.png"


# -- Output folders and files that cannot be written --------------------------------------------


def _unwritable_folder() -> Path:
    """An existing folder that nobody may create a file in, root included (``/sys/kernel``)."""
    folder = Path("/sys/kernel")
    try:
        from drake_grasp.base.io import check_writable

        check_writable(folder)
    except OSError:
        return folder
    pytest.skip("no folder here that root cannot write")


@pytest.fixture
def no_work(monkeypatch):
    """Make every computation of the commands fail the test: a refusal must come first."""
    import drake_grasp.systems.diagrams
    import drake_grasp.experiments.runner
    import drake_grasp.hand.grasp
    import drake_grasp.hand.scenarios

    def worked(*args, **kwargs):
        pytest.fail("the run started before its output was checked")

    for module, name in ((drake_grasp.systems.diagrams, "simulate_estimator"), (drake_grasp.hand.grasp, "run_grasp"),
                         (drake_grasp.hand.scenarios, "run_inclined_plane"),
                         (drake_grasp.experiments.runner, "run_experiment")):
        monkeypatch.setattr(module, name, worked)


def test_an_unwritable_out_folder_is_refused_by_a_real_process_before_the_run(tmp_path, processes):
    folder = _unwritable_folder()
    run = _start([*EXPERIMENT, "--out", folder], tmp_path)
    processes.append(run)
    status, out, err = _finished(run, timeout=60)
    assert status == 2 and err == f"drake-grasp experiment: error: --out '{folder}': not writable " \
                                  "(Permission denied)\n", err


#: Every command that takes --out, cheap.
OUT_COMMANDS = [
    ["experiment", "--objects", "square", "--contacts", "2", "--trials", "1", "--quiet"],
    ["sweep", "--objects", "square", "--contacts", "2", "--trials", "1", "--r", "0", "--theta", "0", "--sigma", "500",
     "--quiet"],
    ["figures", "--quiet"],
    ["estimate", "--object", "square"],
    ["simulate", "--object", "square", "--fingers", "2", "--quiet"],
    ["reflex"],
    ["objects"],
    ["convexity", "--claims", "eq11-12-gradient", "--quiet"],
]


@pytest.mark.parametrize("command", OUT_COMMANDS)
def test_every_command_checks_its_out_folder_before_the_run(command, tmp_path, capsys, no_work):
    folder = _unwritable_folder()
    refused([*command, "--out", folder], capsys, f"--out '{folder}': not writable")
    blocker = tmp_path / "file"
    blocker.write_text("x")
    refused([*command, "--out", blocker / "sub"], capsys, "--out", "cannot create output folder", "is a file")
    refused([*command, "--out", folder / "new"], capsys, "--out", "cannot create output folder", "not writable")
    assert blocker.read_text() == "x" and sorted(path.name for path in tmp_path.iterdir()) == ["file"]


@pytest.mark.parametrize("command", [["simulate", "--object", "square", "--fingers", "2", "--quiet"], ["reflex"]])
def test_an_unwritable_html_path_is_refused_before_the_run(command, tmp_path, capsys, no_work):
    folder = _unwritable_folder()
    refused([*command, "--html", folder / "x.html"], capsys, f"--html '{folder}': not writable")
    refused([*command, "--html", tmp_path / "new" / "x.html", "--out", folder], capsys, "--out")
    assert not (tmp_path / "new").exists()


def test_a_writable_location_is_checked_without_creating_anything(tmp_path):
    from drake_grasp.base.io import writable_location

    assert writable_location(tmp_path / "a" / "b", "--out") == tmp_path / "a" / "b"
    assert not (tmp_path / "a").exists() and list(tmp_path.iterdir()) == []


# -- An earlier run's derived files ---------------------------------------------------------------


def test_an_earlier_runs_figures_and_tables_go_with_its_results(tmp_path, capsys):
    out = tmp_path / "out"
    first = ["experiment", "--objects", "square", "--contacts", "2", "--trials", "1", "--variant", "published",
             "regrasp", "--regrasp", "1", "--skip-figures", "--quiet", "--out", str(out)]
    status, _, err = run_command(first, capsys)
    assert status == 0, err
    assert (out / "regrasp.md").exists() and (out / "measures.md").exists()
    (out / "fig09_grasp_types_regrasp.png").write_bytes(b"an earlier run's figure")
    (out / "notes.txt").write_text("the user's")
    (out / "fig15_square_2.png").write_bytes(b"a simulate run's figure")
    status, _, err = run_command(EXPERIMENT + ["--out", str(out)], capsys)
    assert status == 0, err
    names = sorted(path.name for path in out.iterdir() if path.is_file())
    assert names == ["fig15_square_2.png", "grasp_types.csv", "grasp_types.md", "notes.txt", "results.json",
                     "table1.csv", "table1.md"]
    assert json.loads((out / "results.json").read_text())["config"]["variants"] == ["published"]


def test_staged_files_replace_an_earlier_runs_files_of_their_kind_only(tmp_path):
    from drake_grasp.experiments.output_folder import StagedFiles

    for name in ("old.png", "kept.txt", "results.json"):
        (tmp_path / name).write_text("earlier")
    staged = StagedFiles(tmp_path)
    for name in ("table.md", "results.json"):
        staged.path(name).write_text("new")
    paths = staged.commit(["table.md", "results.json"], replaces=("*.png", "table.md"))
    assert list(paths) == ["table.md", "results.json"]
    assert sorted(path.name for path in tmp_path.iterdir()) == ["kept.txt", "results.json", "table.md"]
    assert (tmp_path / "results.json").read_text() == "new"


def test_a_run_replaces_the_files_of_its_kind_and_no_other_commands():
    from fnmatch import fnmatch

    from drake_grasp.experiments import figure_makers as figures
    from drake_grasp.experiments.runner import ExperimentConfig
    from drake_grasp.experiments.spatial import SpatialExperimentConfig

    results = {"config": {"variants": ["published", "regrasp"], "objects": ["irregular_pentagon"], "contacts": [3, 4]}}
    planar = (*ExperimentConfig.TABLE_FILES, *figures.figure_files(*figures.model_figures(), figures.GRASP_TYPES_FIGURE,
                                                                   figures.STEP_HISTOGRAMS_FIGURE))
    spatial = (*SpatialExperimentConfig.TABLE_FILES, *figures.figure_files(figures.SPATIAL_GRASP_TYPES_FIGURE))
    matches = lambda name, patterns: any(fnmatch(name, pattern) for pattern in patterns)
    drawn = [*figures.model_figures(), *figures.result_figures(results)]
    assert len(drawn) == 11 and all(matches(f"{name}.png", planar) for name in drawn)
    assert all(matches(f"{name}.png", spatial) and not matches(f"{name}.png", planar)
               for name in figures.spatial_result_figures(results))
    # What simulate and reflex write into a folder they may share with an experiment is theirs.
    others = ["fig15_square_2.png", "simulate_square_2.json", "fig11_max_manipulability.png",
              "fig12_fingertip_trajectories.png", "fig13_postures.png", "luce_sweep.png", "estimate_square_2.png"]
    assert not [name for name in others if matches(name, planar) or matches(name, spatial)]

# -- Meshcat ------------------------------------------------------------------------------------------


def _listening(pid):
    """The TCP addresses ``(ip, port)`` process ``pid`` listens on."""
    import psutil

    return {(connection.laddr.ip, connection.laddr.port)
            for connection in psutil.Process(pid).net_connections(kind="tcp")
            if connection.status == psutil.CONN_LISTEN}


def _read_line(stream, process, what, timeout=60.0):
    """The next line of ``stream`` that holds ``what`` (the lines before it are skipped)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        line = stream.readline()
        if what in line:
            return line
        assert line or process.poll() is None, process.communicate()
    raise AssertionError(f"no line with {what!r}")


@pytest.mark.parametrize("command", [["reflex", "--duration", "0.05"],
                                     ["simulate", "--object", "square", "--fingers", "2", "--no-hold", "--quiet"]])
def test_meshcat_listens_on_localhost_only_and_serves_until_ctrl_c(command, tmp_path, processes):
    run = _start([*command, "--meshcat"], tmp_path)
    processes.append(run)
    url = _read_line(run.stdout, run, "Meshcat:").split("Meshcat:", 1)[1].strip()
    assert url.startswith("http://localhost:"), url
    port = int(url.rsplit(":", 1)[1])
    _read_line(run.stdout, run, "serving until Ctrl-C")  # the run is done, Meshcat still serves
    listening = _listening(run.pid)
    assert ("127.0.0.1", port) in listening
    assert not [address for address in listening if address[0] not in ("127.0.0.1", "::1")], listening
    assert run.poll() is None
    run.send_signal(signal.SIGINT)
    status, out, err = _finished(run, timeout=30)
    assert status == 0 and err == "", err
    assert "Meshcat:" not in out  # the URL was printed once, before


def test_meshcat_wait_ends_the_serving_by_itself(tmp_path, processes):
    run = _start(["reflex", "--duration", "0.05", "--meshcat", "--meshcat-wait", "0.5", "--json"], tmp_path)
    processes.append(run)
    status, out, err = _finished(run, timeout=60)
    assert status == 0 and json.loads(out)["scenario"] == "inclined_plane"
    assert err.count("Meshcat: http://localhost:") == 1 and "serving until 0.5 s" in err and "INFO" not in err


def test_the_recording_meshcat_listens_on_localhost_only():
    from drake_grasp.hand.plant import recording_meshcat

    recorder = recording_meshcat()
    assert [ip for ip, port in _listening(os.getpid()) if port == recorder.port()] == ["127.0.0.1"]


@pytest.mark.parametrize("arguments, fragments", [
    (["--meshcat-wait", "5"], ["--meshcat-wait is for --meshcat"]),
    (["--meshcat-host", "127.0.0.1"], ["--meshcat-host is for --meshcat"]),
    (["--meshcat", "--meshcat-host", "example.org"], ["--meshcat-host", "not an IP address"]),
    (["--meshcat", "--meshcat-wait", "-1"], ["--meshcat-wait", "at least 0"]),
    (["--meshcat", "--meshcat-host", "192.0.2.1"], ["--meshcat-host '192.0.2.1'", "cannot listen there"]),
])
def test_bad_meshcat_options_are_refused_before_the_run(arguments, fragments, capsys, no_work):
    refused(["reflex", *arguments], capsys, *fragments)
    refused(["simulate", "--object", "square", "--fingers", "2", *arguments], capsys, *fragments)



# -- Names too long for the file system, and outputs that are not regular files -------------------

@pytest.mark.parametrize("command", OUT_COMMANDS)
def test_an_out_folder_whose_name_is_too_long_is_refused_naming_out(command, tmp_path, capsys, no_work):
    long_name = "d" * 300
    refused([*command, "--out", tmp_path / long_name], capsys, "--out", "cannot create output folder",
            "File name too long")
    refused([*command, "--out", tmp_path / "new" / long_name], capsys, "--out", "cannot create output folder",
            "a name longer than")
    assert list(tmp_path.iterdir()) == []


def test_a_real_experiment_into_a_folder_name_too_long_creates_nothing(tmp_path, processes):
    run = _start([*EXPERIMENT, "--out", Path("new") / ("d" * 300)], tmp_path)
    processes.append(run)
    status, out, err = _finished(run, timeout=60)
    assert status == 2 and len(err.splitlines()) == 1, err
    assert err.startswith("drake-grasp experiment: error: --out 'new/ddd") and "a name longer than" in err, err
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("command", [["simulate", "--object", "square", "--fingers", "2", "--quiet"], ["reflex"]])
def test_an_html_path_that_is_too_long_or_not_a_regular_file_is_refused_before_the_run(command, tmp_path, capsys,
                                                                                     no_work):
    refused([*command, "--html", tmp_path / ("h" * 300 + ".html")], capsys, "--html", "File name too long")
    # A name the file system takes, but not the temporary file written beside it first.
    refused([*command, "--html", tmp_path / ("h" * 245 + ".html")], capsys, "--html", "a file name longer than")
    pipe = tmp_path / "pipe.html"  # as /dev/null would be: the atomic write would replace it by a file
    os.mkfifo(pipe)
    refused([*command, "--html", pipe], capsys, f"--html '{pipe}' is not a regular file")
    assert not pipe.is_file() and sorted(path.name for path in tmp_path.iterdir()) == ["pipe.html"]


def test_a_real_reflex_refuses_an_html_pipe_without_replacing_it(tmp_path, processes):
    pipe = tmp_path / "pipe.html"
    os.mkfifo(pipe)
    run = _start(["reflex", "--duration", "0.05", "--html", pipe], tmp_path)
    processes.append(run)
    status, out, err = _finished(run, timeout=60)
    assert status == 2 and err == f"drake-grasp reflex: error: --html '{pipe}' is not a regular file\n", err
    assert not pipe.is_file()


def test_the_issues_density_command_names_density_though_the_file_is_box_obj(box, tmp_path, processes):
    """``simulate --mesh box.obj --density 1e300 --fingers 3`` as a real process: the number is
    named, not the file's stem (a catalog solid's, refused too once the density is right)."""
    run = _start(["simulate", "--mesh", box, "--density", "1e300", "--fingers", "3", "--out", "out"], tmp_path)
    processes.append(run)
    status, out, err = _finished(run, timeout=60)
    assert status == 2 and err == "drake-grasp simulate: error: --density must lie in [1, 100000] kg/m^3, " \
                                  "got 1e+300\n", err
    run = _start(["simulate", "--mesh", box, "--density", "1000", "--fingers", "3", "--out", "out"], tmp_path)
    processes.append(run)
    status, out, err = _finished(run, timeout=60)
    assert status == 2 and len(err.splitlines()) == 1 and "--mesh-name" in err, err
    assert list(tmp_path.iterdir()) == []
