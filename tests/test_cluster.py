"""The batch commands on a Dask cluster of real processes (a scheduler and workers on
127.0.0.1, see ``cluster_helpers``): every trial as in the local run, a worker killed
mid-run, an unreachable scheduler, workers without drake_grasp or with another version."""

import json
import signal
import socket
import subprocess
import sys
import time

import pytest

pytest.importorskip("distributed")

from cluster_helpers import ROOT, local_dask_cluster, process_environment, run_command, time_limit  # noqa: E402


TIMING = ("seconds", "timings")

PLANAR = ["experiment", "--objects", "square", "irregular_pentagon", "circle", "--contacts", "2", "3",
          "--trials", "5", "--skip-figures"]
SPATIAL = ["experiment", "--objects", "cube", "octahedron", "--contacts", "3", "--trials", "3", "--variant",
           "published", "--skip-figures"]
SWEEP = ["sweep", "--trials", "3", "--r", "0", "0.01", "--theta", "0", "--sigma", "500", "5000", "--objects", "square",
         "trapezoid", "--skip-figures"]


@pytest.fixture(autouse=True)
def bounded_in_time():
    """Every test here ends within ``cluster_helpers.TEST_TIMEOUT`` seconds."""
    with time_limit():
        yield


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    with local_dask_cluster(tmp_path_factory.mktemp("dask")) as running:
        yield running


def _without_timings(data):
    if isinstance(data, dict):
        return {key: _without_timings(value) for key, value in data.items() if key not in TIMING}
    if isinstance(data, list):
        return [_without_timings(value) for value in data]
    return data


def _results(folder, name):
    return _without_timings(json.loads((folder / name).read_text()))


def _local_and_cluster(args, results_file, scheduler, tmp_path, capsys):
    local, remote = tmp_path / "local", tmp_path / "cluster"
    status, _, err = run_command([*args, "--jobs", "1", "--quiet", "--out", str(local)], capsys)
    assert status == 0, err
    status, out, err = run_command([*args, "--scheduler", scheduler, "--quiet", "--json", "--out", str(remote)], capsys)
    assert status == 0, err
    assert err == "" and json.loads(out)["complete"]
    return _results(local, results_file), _results(remote, results_file)


def test_a_planar_experiment_on_the_cluster_gives_every_trial_of_the_local_run(cluster, tmp_path, capsys):
    local, remote = _local_and_cluster(PLANAR, "results.json", cluster.address, tmp_path, capsys)
    assert len(remote["trials"]) == 3 * 2 * 5 * 2 and remote["trials"] == local["trials"]
    assert remote["baselines"] == local["baselines"] and remote == local
    assert (tmp_path / "cluster" / "table1.md").read_text() == (tmp_path / "local" / "table1.md").read_text()


def test_a_spatial_experiment_on_the_cluster_gives_every_trial_of_the_local_run(cluster, tmp_path, capsys):
    local, remote = _local_and_cluster(SPATIAL, "spatial_results.json", cluster.address, tmp_path, capsys)
    assert len(remote["trials"]) == 2 * 3 and remote["trials"] == local["trials"]
    assert remote["descent"] == local["descent"] and remote == local


def test_a_sweep_on_the_cluster_scores_every_point_as_the_local_run(cluster, tmp_path, capsys):
    local, remote = _local_and_cluster(SWEEP, "sweep.json", cluster.address, tmp_path, capsys)
    assert len(remote["points"]) == 4 and remote["points"] == local["points"] and remote == local


def test_the_normalized_and_regrasp_variants_and_a_mesh_on_the_cluster_as_locally(cluster, tmp_path, capsys):
    import trimesh

    planar = ["experiment", "--objects", "trapezoid", "irregular_pentagon", "--contacts", "2", "--trials", "3",
              "--variant", "normalized", "regrasp", "--regrasp", "1", "--skip-figures"]
    local, remote = _local_and_cluster(planar, "results.json", cluster.address, tmp_path / "planar", capsys)
    assert {t["variant"] for t in remote["trials"]} == {"normalized", "regrasp"} and remote == local
    assert (tmp_path / "planar" / "cluster" / "regrasp.md").read_text() == \
        (tmp_path / "planar" / "local" / "regrasp.md").read_text()
    mesh = tmp_path / "gem.obj"
    trimesh.creation.icosphere(subdivisions=0, radius=0.05).export(mesh)
    solids = ["experiment", "--mesh", str(mesh), "--contacts", "3", "--trials", "2", "--variant", "published",
              "normalized", "--max-steps", "300", "--skip-measures", "--skip-figures"]
    local, remote = _local_and_cluster(solids, "spatial_results.json", cluster.address, tmp_path / "solids", capsys)
    assert {t["object"] for t in remote["trials"]} == {"gem"} and len(remote["trials"]) == 2 * 2
    assert remote["config"]["meshes"] == local["config"]["meshes"] and remote == local


def _worker_address(client, name):
    for address, info in client.scheduler_info()["workers"].items():
        if info.get("name") == name:
            return address
    return None


def test_a_worker_killed_mid_run_loses_nothing(cluster, tmp_path, capsys):
    from distributed import Client

    args = ["experiment", "--objects", "square", "rectangle", "trapezoid", "regular_pentagon", "irregular_pentagon",
            "circle", "--contacts", "2", "3", "--trials", "10", "--variant", "published", "--skip-figures", "--quiet"]
    status, _, err = run_command([*args, "--jobs", "1", "--out", str(tmp_path / "local")], capsys)
    assert status == 0, err
    victim = cluster.start_worker("victim")
    cluster.wait_for_workers(3)
    with Client(cluster.address, timeout=30) as client:
        address = _worker_address(client, "victim")
        run = subprocess.Popen([sys.executable, "-m", "drake_grasp.cli", *args, "--scheduler", cluster.address,
                                "--out", str(tmp_path / "cluster")], cwd=tmp_path, env=process_environment(),
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        try:
            deadline = time.monotonic() + 60
            while not client.processing().get(address) and time.monotonic() < deadline and run.poll() is None:
                time.sleep(0.01)
            busy = bool(client.processing().get(address))
            victim.send_signal(signal.SIGKILL)
            out, err = run.communicate(timeout=120)
        finally:
            run.kill()
            run.wait(timeout=30)
        victim.wait(timeout=30)
    assert busy, "the victim never got a task"
    assert run.returncode == 0, err
    local, remote = _results(tmp_path / "local", "results.json"), _results(tmp_path / "cluster", "results.json")
    assert len(remote["trials"]) == 6 * 2 * 10 and remote == local


def _free_port():
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


def test_an_unreachable_scheduler_gets_one_line_and_exit_2_within_seconds(tmp_path, capsys):
    started = time.monotonic()
    status, _, err = run_command([*SWEEP, "--quiet", "--out", str(tmp_path), "--scheduler",
                                  f"tcp://127.0.0.1:{_free_port()}"], capsys)
    assert status == 2 and time.monotonic() - started < 10
    assert err.count("\n") == 1 and "cannot reach the Dask scheduler" in err and "Traceback" not in err
    assert not (tmp_path / "sweep.json").exists()


def test_workers_without_the_package_or_with_another_version_are_refused(tmp_path, capsys):
    from drake_grasp.experiments.execution import package_version

    other = tmp_path / "other" / "drake_grasp"
    other.mkdir(parents=True)
    (other / "__init__.py").write_text('__version__ = "0.0.1"\n')
    # A worker without the package: a path whose drake_grasp cannot be imported shadows the one
    # installed in the environment (as CI installs it), if any.
    absent = tmp_path / "absent" / "drake_grasp"
    absent.mkdir(parents=True)
    (absent / "__init__.py").write_text('raise ImportError("no drake_grasp on this worker")\n')
    with local_dask_cluster(tmp_path / "dask", workers=()) as bad:
        bad.start_worker("without", pythonpath=tmp_path / "absent")
        bad.start_worker("other", pythonpath=tmp_path / "other")
        bad.wait_for_workers(2)
        status, _, err = run_command([*SWEEP, "--quiet", "--out", str(tmp_path / "out"), "--scheduler", bad.address],
                                     capsys)
    assert status == 2 and err.count("\n") == 1 and "Traceback" not in err
    assert package_version() in err and "has none" in err and "has 0.0.1" in err
    assert not (tmp_path / "out" / "sweep.json").exists()


def test_the_scheduler_option_without_dask_names_the_extra(tmp_path, capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "dask", None)
    monkeypatch.setitem(sys.modules, "distributed", None)
    status, _, err = run_command([*SWEEP, "--quiet", "--out", str(tmp_path), "--scheduler", "local"], capsys)
    assert status == 2 and err.count("\n") == 1 and "drake_grasp[cluster]" in err


def test_a_local_dask_cluster_gives_the_local_results(tmp_path, capsys):
    local, remote = _local_and_cluster(SWEEP, "sweep.json", "local", tmp_path, capsys)
    assert remote == local


def test_bench_cluster_prints_the_speed_up():
    done = subprocess.run([sys.executable, str(ROOT / "analysis" / "bench_cluster.py"), "--trials", "2", "--r", "0",
                           "0.01", "--theta", "0", "--sigma", "500", "--objects", "square"], capture_output=True,
                          text=True, env=process_environment(), timeout=300)
    assert done.returncode == 0, done.stderr
    assert "speed-up" in done.stdout and "every point scored alike: True" in done.stdout
