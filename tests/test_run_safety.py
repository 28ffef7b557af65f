"""One output folder, one run: killed and interrupted runs, two runs into one folder, a
finished run's files kept until a new run's are complete (real processes)."""

import json
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest
from cluster_helpers import process_environment, run_command

from drake_grasp.experiments.batch import load_chunk
from drake_grasp.experiments.execution import Execution
from drake_grasp.experiments.output_folder import LOCK_FILE, STAGING_PREFIX
from drake_grasp.experiments.runner import ExperimentConfig, run_chunk

#: A run of a few seconds on two workers (chunks of about 0.2 s).
LONG = ["experiment", "--objects", "square", "circle", "trapezoid", "irregular_pentagon", "--contacts", "2", "3", "4",
        "--trials", "20", "--skip-figures", "--jobs", "2", "--quiet"]


def _start(out, *arguments):
    return subprocess.Popen([sys.executable, "-m", "drake_grasp.cli", *arguments, "--out", str(out)], cwd=out,
                            env=process_environment(),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _wait_for(condition, process, timeout=60.0):
    deadline = time.monotonic() + timeout
    while not condition():
        assert process.poll() is None, process.communicate()
        assert time.monotonic() < deadline, "timed out"
        time.sleep(0.01)


def _chunk_files(out):
    return sorted((Path(out) / "chunks").glob("*/*.json"))


def _children(pid):
    """The living descendants of ``pid`` (zombies count as ended)."""
    parents = {}
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except (OSError, IndexError):
            continue
        if fields[0] != "Z":
            parents.setdefault(int(fields[1]), []).append(int(stat.parent.name))
    found, todo = [], [pid]
    while todo:
        for child in parents.get(todo.pop(), []):
            found.append(child)
            todo.append(child)
    return found


def _alive(pid):
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"
    except (OSError, IndexError):
        return False


@pytest.fixture
def stopper():
    """Processes to kill and reap whatever happens."""
    started = []
    yield started
    for process in started:
        if process.poll() is None:
            process.kill()
        process.communicate(timeout=30)


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_a_killed_run_leaves_no_worker_behind(tmp_path, stopper):
    run = _start(tmp_path, *LONG)
    stopper.append(run)
    _wait_for(lambda: _chunk_files(tmp_path), run)
    workers = _children(run.pid)
    assert len(workers) >= 2
    run.send_signal(signal.SIGKILL)
    run.wait(timeout=30)
    deadline = time.monotonic() + 2.0
    while any(_alive(pid) for pid in workers) and time.monotonic() < deadline:
        time.sleep(0.02)
    assert not [pid for pid in workers if _alive(pid)]


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_an_interrupted_run_keeps_its_finished_chunks_and_stops_within_a_second(tmp_path, stopper, capsys):
    run = _start(tmp_path, *LONG)
    stopper.append(run)
    _wait_for(lambda: _chunk_files(tmp_path), run)
    workers = _children(run.pid)
    started = time.monotonic()
    run.send_signal(signal.SIGINT)
    _, err = run.communicate(timeout=30)
    elapsed = time.monotonic() - started
    assert run.returncode == 130 and err == "drake-grasp experiment: interrupted\n"
    assert elapsed < 1.5, f"stopped after {elapsed:.2f} s"
    assert not [pid for pid in workers if _alive(pid)]
    assert not (tmp_path / "results.json").exists() and not list(tmp_path.glob(STAGING_PREFIX + "*"))
    assert not (tmp_path / LOCK_FILE).exists()
    # Every chunk kept is whole and is what the chunk function gives.
    config = ExperimentConfig(objects=("square", "circle", "trapezoid", "irregular_pentagon"), trials=20)
    kept = _chunk_files(tmp_path)
    assert 1 <= len(kept) < 12
    name, n = kept[0].stem.rsplit("-", 1)
    chunk = load_chunk(kept[0], config)
    fresh = run_chunk(config, name, int(n))
    assert {k: v for k, v in chunk.items() if k not in ("seconds", "timings")} == \
        {k: v for k, v in fresh.items() if k not in ("seconds", "timings")}
    # Run again (on that chunk), it resumes from it.
    status, out, err = run_command([*LONG, "--objects", name, "--contacts", n, "--out", str(tmp_path), "--json"],
                                   capsys)
    assert status == 0, err
    assert json.loads(out)["resumed_chunks"] == 1


def _sleep_then(seconds, value):
    time.sleep(seconds)
    return value


def test_an_interrupt_hands_over_the_results_the_workers_finished():
    arrived, raised = [], []

    def on_result(key, value):
        arrived.append(key)
        if not raised:  # Ctrl-C while the first result is being written; "second" finishes meanwhile
            raised.append(key)
            time.sleep(0.6)
            raise KeyboardInterrupt

    started = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        with Execution(jobs=3) as execution:
            execution.run(_sleep_then, {"first": (0.0, 1), "second": (0.2, 2), "slow": (60.0, 3)}, on_result)
    assert time.monotonic() - started < 3.0
    # The result being written when interrupted is written again, the one finished meanwhile too.
    assert raised[0] in ("first", "second") and sorted(arrived[1:]) == ["first", "second"]


def test_a_second_run_into_a_folder_in_use_is_refused(tmp_path, stopper, capsys):
    run = _start(tmp_path, *LONG)
    stopper.append(run)
    _wait_for(lambda: (tmp_path / LOCK_FILE).exists() and (tmp_path / LOCK_FILE).read_text(), run)
    status, _, err = run_command(["experiment", "--objects", "square", "--contacts", "2", "--trials", "2", "--seed",
                                  "7", "--skip-figures", "--quiet", "--out", str(tmp_path)], capsys)
    assert status == 2 and err.count("\n") == 1
    assert "in use by another run" in err and f"pid {run.pid} on {socket.gethostname()}" in err
    assert run.poll() is None  # the first run goes on
    run.send_signal(signal.SIGINT)
    run.communicate(timeout=30)


def test_a_finished_runs_results_stay_until_a_new_run_completes(tmp_path, stopper, capsys):
    small = ["experiment", "--objects", "square", "--contacts", "2", "--trials", "2", "--skip-measures",
             "--skip-figures", "--quiet", "--out", str(tmp_path)]
    status, _, err = run_command(small, capsys)
    assert status == 0, err
    finished = {name: (tmp_path / name).read_bytes() for name in ("results.json", "table1.md", "grasp_types.md")}
    run = _start(tmp_path, *LONG, "--seed", "1")
    stopper.append(run)
    _wait_for(lambda: _chunk_files(tmp_path)[1:], run)  # the new run has started (one chunk of each run)
    assert {name: (tmp_path / name).read_bytes() for name in finished} == finished
    run.send_signal(signal.SIGINT)
    run.communicate(timeout=30)
    assert {name: (tmp_path / name).read_bytes() for name in finished} == finished
    status, _, err = run_command([*small, "--seed", "1"], capsys)
    assert status == 0, err
    assert json.loads((tmp_path / "results.json").read_text())["config"]["seed"] == 1


def test_a_stale_lock_is_taken_over(tmp_path, capsys):
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    (tmp_path / LOCK_FILE).write_text(json.dumps({"pid": dead.pid, "host": socket.gethostname()}))
    status, _, err = run_command(["experiment", "--objects", "square", "--contacts", "2", "--trials", "2",
                                  "--skip-measures", "--skip-figures", "--quiet", "--out", str(tmp_path)], capsys)
    assert status == 0, err
    assert (tmp_path / "results.json").exists() and not (tmp_path / LOCK_FILE).exists()


def _end_abruptly(_):
    os._exit(9)


def test_a_local_worker_that_dies_ends_the_run_with_one_line():
    from drake_grasp.experiments.execution import ClusterError

    with pytest.raises(ClusterError, match="ended abruptly"):
        with Execution(jobs=2) as execution:
            execution.run(_end_abruptly, {"a": (1,), "b": (2,)})
