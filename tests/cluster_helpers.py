"""Helpers of the tests of batch runs: the command line in this process, and a Dask cluster of
real processes on 127.0.0.1 (one ``dask scheduler`` and ``dask worker`` processes, free ports,
no dashboard; every process killed and reaped at the end)."""

from __future__ import annotations

import contextlib
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

#: Seconds a cluster may take to start.
START_TIMEOUT = 60.0

#: Seconds a test on a cluster may take in all (then it fails and its processes are torn down).
TEST_TIMEOUT = 240.0


@contextlib.contextmanager
def time_limit(seconds: float = TEST_TIMEOUT):
    """Raise ``TimeoutError`` in the main thread after ``seconds`` (SIGALRM): a cluster that
    hangs fails the test instead of the suite, and the ``with`` blocks tear it down."""
    def expire(signum, frame):
        raise TimeoutError(f"the test took more than {seconds:g} s")

    previous = signal.signal(signal.SIGALRM, expire)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


def run_command(args, capsys):
    """``drake-grasp ARGS`` in this process: ``(exit status, stdout, stderr)``."""
    from drake_grasp.cli import main

    try:
        status = main(args)
    except SystemExit as stop:  # argument-parsing errors exit from the parser
        status = stop.code
    captured = capsys.readouterr()
    return status, captured.out, captured.err


def process_environment(pythonpath=ROOT) -> dict:
    """The environment of a cluster process: ``pythonpath`` (None: no drake_grasp) and no
    inherited Dask settings."""
    env = {key: value for key, value in os.environ.items() if not key.startswith("DASK_")}
    env.pop("PYTHONPATH", None)
    if pythonpath is not None:
        env["PYTHONPATH"] = str(pythonpath)
    env["MPLBACKEND"] = "Agg"
    return env


class LocalDaskCluster:
    """``dask scheduler`` and ``dask worker`` processes bound to 127.0.0.1 (see the module)."""

    def __init__(self, folder):
        self.folder = Path(folder)
        self.folder.mkdir(parents=True, exist_ok=True)
        self.processes = []
        self.workers = {}  # name -> Popen
        self.address = None

    def _start(self, arguments, name, env):
        log = open(self.folder / f"{name}.log", "wb")
        process = subprocess.Popen([sys.executable, "-m", *arguments], cwd=self.folder, env=env, stdout=log,
                                   stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL)
        log.close()
        self.processes.append(process)
        return process

    def start_scheduler(self) -> str:
        scheduler_file = self.folder / "scheduler.json"
        self._start(["distributed.cli.dask_scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
                     "--scheduler-file", str(scheduler_file), "--idle-timeout", "300"], "scheduler",
                    process_environment())
        deadline = time.monotonic() + START_TIMEOUT
        while time.monotonic() < deadline:
            with contextlib.suppress(OSError, ValueError, KeyError):
                self.address = json.loads(scheduler_file.read_text())["address"]
                break
            self._check_running()
            time.sleep(0.05)
        else:
            raise TimeoutError("the Dask scheduler did not start")
        assert self.address.startswith("tcp://127.0.0.1:"), self.address
        return self.address

    def start_worker(self, name: str, pythonpath=ROOT):
        """Start a worker (no nanny: killed, it stays dead) with ``pythonpath``."""
        process = self._start(["distributed.cli.dask_worker", self.address, "--nthreads", "1", "--no-nanny",
                               "--no-dashboard", "--host", "127.0.0.1", "--name", name, "--death-timeout", "60",
                               "--memory-limit", "0", "--local-directory", str(self.folder / name)], name,
                              process_environment(pythonpath))
        self.workers[name] = process
        return process

    def wait_for_workers(self, count: int) -> None:
        from distributed import Client

        with Client(self.address, timeout=START_TIMEOUT) as client:
            client.wait_for_workers(count, timeout=START_TIMEOUT)

    def _check_running(self):
        for process in self.processes:
            if process.poll() is not None:
                raise RuntimeError(f"a cluster process ended (status {process.returncode}): "
                                   + " ".join(process.args))

    def close(self):
        for process in self.processes:
            with contextlib.suppress(OSError):
                process.kill()
        for process in self.processes:
            with contextlib.suppress(Exception):
                process.wait(timeout=30)
        self.processes = []


@contextlib.contextmanager
def local_dask_cluster(folder, workers=("worker-1", "worker-2")):
    """A scheduler and ``workers`` (names) on 127.0.0.1, torn down whatever happens."""
    cluster = LocalDaskCluster(folder)
    try:
        cluster.start_scheduler()
        for name in workers:
            cluster.start_worker(name)
        if workers:
            cluster.wait_for_workers(len(workers))
        yield cluster
    finally:
        cluster.close()
