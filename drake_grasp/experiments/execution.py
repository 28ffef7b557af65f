"""Where the batch work runs: independent tasks (an experiment's (object, n) chunks, the
points of a sweep, the figures, the hand-grasp runs) in this process, in a pool of local
worker processes, or on a Dask cluster (``dask.distributed``).

One call runs a set of tasks wherever the settings say::

    results = run_tasks(run_chunk, {key: (config, *key) for key in keys}, on_result=store,
                        jobs=2, scheduler=None)

* ``scheduler=None`` (the default): ``jobs`` worker processes of this machine, forked from
  this one (``jobs=1``, or a single task: in this process), never more than the tasks they
  are started for. The workers ignore SIGINT and die with their parent
  (``PR_SET_PDEATHSIG`` on Linux, a watch thread elsewhere). ``jobs`` is at most
  :func:`job_limit` (a few per core, within the open-file limit).
* ``scheduler="tcp://host:port"``: the tasks run on that Dask cluster; ``"local"`` starts a
  ``LocalCluster`` of ``jobs`` single-threaded worker processes on this machine. A scheduler
  must send its handshake within ``connect_timeout`` (:func:`_answers`): a listener that
  never speaks, or speaks another protocol, is refused with one line. Before any
  work is submitted the workers are asked which drake_grasp they run (its version and a
  digest of its source, :func:`package_version`): a worker without it, or with another,
  is refused with one line naming the versions; every task checks again where it runs.
  A worker that dies mid-run has its tasks run again elsewhere (Dask reschedules them).

The tasks must be pure: a task's result depends on its arguments only, so it is the same
whichever process runs it, however often, in whatever order. ``on_result(key, value)`` is
called in this process as each result arrives (e.g. to write a chunk file atomically), and
the results are returned in the order of the tasks, whatever the order of completion.

Interrupted (SIGINT, ``KeyboardInterrupt``): the results that have arrived, including those
finished but not yet handed over, go to ``on_result``; the pending tasks are cancelled and
the local workers are killed at once, so the run stops within a fraction of a second.
"""

from __future__ import annotations

import contextlib
import functools
import hashlib
import os
import signal
import sys
import threading
import uuid
from pathlib import Path

#: The ``scheduler`` that starts a ``dask.distributed.LocalCluster`` on this machine.
LOCAL_CLUSTER = "local"

#: Seconds to wait for a Dask scheduler to answer.
CONNECT_TIMEOUT = 5.0

#: What to install for ``scheduler``.
CLUSTER_EXTRA = "pip install 'drake_grasp[cluster]'"

#: The most worker processes per core available (:func:`job_limit`).
JOBS_PER_CORE = 4

#: Open files a worker process may hold in this one (its pipes; a Dask worker's sockets),
#: counted against the open-file limit (:func:`job_limit`).
FILES_PER_WORKER = 32

#: The most bytes of the first message of a Dask scheduler (its handshake: a few dozen).
HANDSHAKE_LIMIT = 1 << 20


def available_cores() -> int:
    """The cores this process may run on (its CPU affinity where the platform tells it)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not on Linux
        return os.cpu_count() or 1


def open_file_limit() -> int | None:
    """The soft limit of open files of this process, or None where there is none to read."""
    try:
        import resource

        soft, _ = resource.getrlimit(resource.RLIMIT_NOFILE)
    except (ImportError, OSError, ValueError):  # pragma: no cover - not on POSIX
        return None
    return None if soft == resource.RLIM_INFINITY else int(soft)


def job_limit() -> int:
    """The most worker processes (``jobs``) a run may start on this machine: :data:`JOBS_PER_CORE`
    per core available (more only share the cores, at the cost of their memory), and no more
    than half the open-file limit holds at :data:`FILES_PER_WORKER` files each (the other half
    is the run's own). At least 1."""
    limit = JOBS_PER_CORE * available_cores()
    files = open_file_limit()
    if files is not None:
        limit = min(limit, files // (2 * FILES_PER_WORKER))
    return max(1, limit)


def job_limit_reason() -> str:
    """What bounds :func:`job_limit`, in words (for the errors that name it)."""
    files = open_file_limit()
    if files is not None and files // (2 * FILES_PER_WORKER) < JOBS_PER_CORE * available_cores():
        return f"{FILES_PER_WORKER} open files each, half of the limit of {files}"
    return f"{JOBS_PER_CORE} per core, {available_cores()} cores available"


class ClusterError(OSError):
    """The tasks cannot run where asked: no ``dask.distributed``, a scheduler that does not
    answer, workers without drake_grasp or with another version of it."""


# ----------------------------------------------------------------------------
# What runs where: the package's version.


@functools.lru_cache(maxsize=1)
def package_version() -> str:
    """drake_grasp's version and a digest of its Python source and data files, e.g.
    ``"0.1.0 (source 3f2a...)"``: two processes with the same string compute the same results."""
    from drake_grasp.version import __version__

    root = Path(__file__).resolve().parents[1]
    digest = hashlib.sha256()
    files = [*root.rglob("*.py"), *(root / "data").glob("*")]
    for path in sorted(files):
        relative = path.relative_to(root)
        if "__pycache__" in relative.parts or not path.is_file():
            continue
        digest.update(relative.as_posix().encode() + b"\0" + path.read_bytes() + b"\0")
    return f"{__version__} (source {digest.hexdigest()[:12]})"


def _version_probe():
    """A function that a worker can run even without drake_grasp: its :func:`package_version`
    (an older drake_grasp: its ``__version__``), or None. (Defined in a function, so that it
    travels by value, not by module name.)"""

    def probe():
        import importlib

        try:
            from drake_grasp.experiments.execution import package_version as version
        except ImportError:  # no drake_grasp, or one without this module: what it says it is
            try:
                found = importlib.import_module("drake_grasp")
            except ImportError:
                return None
            return str(getattr(found, "__version__", "of unknown version"))
        return version()

    return probe


def _checked_call(expected: str, function, *arguments):
    """``function(*arguments)`` on a worker that runs drake_grasp ``expected``."""
    found = package_version()
    if found != expected:
        raise ClusterError(f"a Dask worker runs drake_grasp {found}, this client {expected}: "
                           "install the same version on every worker")
    return function(*arguments)


def _identity(value):
    return value


def _answers(address: str, timeout: float) -> None:
    """Check, within ``timeout`` seconds, that a Dask scheduler listens at the TCP ``address``,
    before Dask's client is asked to connect (it waits without end for a listener that never
    speaks, and reads garbage as the length of a message to allocate): a scheduler sends its
    handshake as soon as it accepts a connection, a frame of the Dask TCP protocol that starts
    with its length and its number of parts (two 8-byte little-endian integers). Raises
    OSError at once if nothing listens (a refused connection, an unknown host),
    ``TimeoutError`` if what listens says nothing within ``timeout``, ``ValueError`` if it
    says something else; other schemes pass."""
    import socket
    import struct
    import time

    from distributed.comm.addressing import parse_address, parse_host_port

    scheme, location = parse_address(address)
    if scheme != "tcp":
        return
    host, port = parse_host_port(location, 8786)
    deadline = time.monotonic() + timeout
    with socket.create_connection((host, port), timeout=timeout) as connection:
        header = b""
        while len(header) < 16:
            connection.settimeout(max(deadline - time.monotonic(), 1e-3))
            try:
                part = connection.recv(16 - len(header))
            except socket.timeout:
                raise TimeoutError(f"no answer within {timeout:g} s") from None
            if not part:
                raise ValueError("what listens there closed the connection without a word: not a Dask scheduler")
            header += part
    length, parts = struct.unpack("<QQ", header)
    if not (16 <= length <= HANDSHAKE_LIMIT and 1 <= parts <= 64):
        raise ValueError("what answers there does not speak Dask's protocol: not a Dask scheduler")


# ----------------------------------------------------------------------------
# Local worker processes.


def _die_with_parent(parent_pid: int) -> None:
    """Make this process end when ``parent_pid`` does (SIGKILL on Linux, a watch thread elsewhere)."""
    if sys.platform.startswith("linux"):
        import ctypes

        PR_SET_PDEATHSIG = 1
        try:
            libc = ctypes.CDLL(None, use_errno=True)
            if libc.prctl(PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0) == 0:
                if os.getppid() != parent_pid:  # the parent died before the call
                    os._exit(1)
                return
        except (OSError, AttributeError):  # pragma: no cover - no prctl
            pass

    def watch():  # pragma: no cover - not on Linux
        import time

        while os.getppid() == parent_pid:
            time.sleep(0.2)
        os._exit(1)

    threading.Thread(target=watch, name="parent-watch", daemon=True).start()


def _worker_initializer(parent_pid: int) -> None:
    """Start of a local worker: leave SIGINT to the parent (which stops the run) and end
    with the parent."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _die_with_parent(parent_pid)


def _local_pool(jobs: int):
    """``jobs`` worker processes (forked where the platform allows), and their processes."""
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    try:
        context = multiprocessing.get_context("fork")
    except ValueError:  # pragma: no cover - no fork on this platform
        context = multiprocessing.get_context()
    return ProcessPoolExecutor(max_workers=jobs, mp_context=context, initializer=_worker_initializer,
                               initargs=(os.getpid(),))


# ----------------------------------------------------------------------------
# The session.


class TaskGroup:
    """Tasks submitted together (:meth:`Execution.submit`), collected by :meth:`Execution.gather`."""

    def __init__(self, function, tasks: dict):
        self.function = function
        self.tasks = dict(tasks)
        self.futures = {}  # key -> future (none: run in this process when gathered)


class Execution:
    """Where tasks run: this process, ``jobs`` local worker processes, or a Dask cluster.

    Args:
        jobs: local worker processes, or the workers of ``scheduler="local"`` (at least 1).
        scheduler: None (local processes), ``"local"`` (a ``LocalCluster``) or the address
            of a Dask scheduler (``"tcp://host:8786"``).
        connect_timeout: seconds to wait for the scheduler.
        option: the command-line option that gave ``scheduler`` (``"--scheduler"``), named in
            the errors of reaching it and of its workers.

    At most :func:`job_limit` ``jobs`` (``ValueError`` above it), and never more local workers
    than the tasks they are started for. Use as a context manager; the workers start with the first tasks that need them (the
    cluster is reached on entry) and stop on exit.
    """

    def __init__(self, jobs: int = 1, scheduler: str | None = None, connect_timeout: float = CONNECT_TIMEOUT,
                 option: str | None = None):
        if isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1:
            raise ValueError(f"the number of worker processes must be an integer of at least 1, got {jobs!r}")
        if jobs > job_limit():
            raise ValueError(f"the number of worker processes must be at most {job_limit()} on this machine "
                             f"({job_limit_reason()}), got {jobs}")
        if scheduler is not None and (not isinstance(scheduler, str) or not scheduler.strip()):
            raise ValueError(f"the scheduler must be 'local' or an address such as tcp://host:8786, got {scheduler!r}")
        self.jobs = jobs
        self.scheduler = scheduler.strip() if scheduler is not None else None
        self.connect_timeout = float(connect_timeout)
        self.option = option
        self._pool = None
        self._workers = set()
        self._client = None
        self._cluster = None
        self._version = None

    @property
    def forks_workers(self) -> bool:
        """Whether the tasks run in local worker processes forked from this one."""
        return self.scheduler is None and self.jobs > 1

    # -- life cycle

    def __enter__(self):
        if self.scheduler is not None:
            try:
                self._connect()
            except ClusterError as error:
                self.close(abort=True)
                if self.option:
                    raise ClusterError(f"{self.option}: {error}") from None
                raise
            except BaseException:
                self.close(abort=True)
                raise
        return self

    def __exit__(self, kind, error, trace):
        self.close(abort=kind is not None)
        return False

    def close(self, abort: bool = False) -> None:
        """Stop the workers: at once with ``abort`` (their running tasks are lost), else when idle."""
        pool, self._pool = self._pool, None
        if pool is not None:
            if abort:  # kill first: the pool then fails the pending futures itself
                self._kill_workers()
                pool.shutdown(wait=False)
            else:
                pool.shutdown(wait=True)
        client, cluster = self._client, self._cluster
        self._client = self._cluster = None
        if client is not None:
            with contextlib.suppress(Exception):
                client.close(timeout=2 if abort else 10)
        if cluster is not None:
            with contextlib.suppress(Exception):
                cluster.close(timeout=2 if abort else 10)

    def start_workers(self, tasks: int | None = None) -> None:
        """Start the local worker processes now (they are forked from this process as it is):
        ``jobs`` of them, or as many as the ``tasks`` to come if fewer."""
        if self.forks_workers and self._pool is None and (tasks is None or tasks > 1):
            self._start_pool(tasks).submit(_identity, None)
            self._note_workers()

    def renew_workers(self) -> None:
        """Stop the idle local workers: the next tasks start new ones, forked from this process
        as it is then (with what it has imported since, e.g. the drawing libraries)."""
        pool, self._pool = self._pool, None
        if pool is not None:
            pool.shutdown(wait=True)
            self._workers = set()

    def _kill_workers(self) -> None:
        for process in self._workers:
            with contextlib.suppress(Exception):
                process.kill()
        for process in self._workers:
            with contextlib.suppress(Exception):
                process.join(timeout=1.0)
        self._workers = set()

    # -- the cluster

    def _connect(self) -> None:
        try:
            import dask
            import distributed
        except ImportError:
            raise ClusterError(f"running on a Dask cluster needs dask.distributed: {CLUSTER_EXTRA}") from None
        timeout = self.connect_timeout
        with dask.config.set({"distributed.comm.timeouts.connect": f"{timeout:g}s"}):
            if self.scheduler == LOCAL_CLUSTER:
                import logging

                # On this machine only; no dashboard, the scheduler's HTTP routes on a free port.
                self._cluster = distributed.LocalCluster(
                    n_workers=self.jobs, threads_per_worker=1, processes=True, host="127.0.0.1",
                    dashboard_address=None, scheduler_kwargs={"dashboard": False, "dashboard_address": "127.0.0.1:0"},
                    silence_logs=logging.ERROR)
                self._client = distributed.Client(self._cluster, timeout=timeout)
            else:
                try:
                    _answers(self.scheduler, timeout)
                    self._client = distributed.Client(self.scheduler, timeout=timeout)
                except Exception as error:  # noqa: BLE001 - whatever answers there is not a Dask scheduler
                    reason = getattr(error, "strerror", None) or str(error).strip() or type(error).__name__
                    if not isinstance(error, (OSError, ValueError, TypeError)):
                        reason = f"no Dask scheduler answers there ({type(error).__name__})"
                    if isinstance(error, TimeoutError) or "timed out" in reason.lower():
                        reason = f"no answer within {timeout:g} s"
                    reason = reason.splitlines()[0]
                    raise ClusterError(f"cannot reach the Dask scheduler at {self.scheduler}: {reason}") from None
        self._version = package_version()
        self.check_workers()

    def check_workers(self) -> None:
        """Refuse a cluster whose workers run no drake_grasp, or another version of it."""
        found = self._client.run(_version_probe())
        wrong = {address: version for address, version in found.items() if version != self._version}
        if wrong:
            described = ", ".join(f"{address} has {version or 'none'}" for address, version in sorted(wrong.items()))
            raise ClusterError(f"the Dask workers must run drake_grasp {self._version}, as this client does: "
                               f"{described}")

    # -- tasks

    def share(self, value):
        """``value`` as an argument that many tasks take: on a cluster it travels to the
        workers once (as the result of a task, so it is computed again if a worker is lost)."""
        if self._client is None:
            return value
        return self._client.submit(_identity, value, key=f"shared-{uuid.uuid4().hex}")

    def submit(self, function, tasks: dict) -> TaskGroup:
        """Start ``function(*arguments)`` for every ``key: arguments`` of ``tasks`` (results:
        :meth:`gather`). In this process (one job, or a single task and no workers yet) the
        tasks run when gathered."""
        group = TaskGroup(function, tasks)
        if self._client is not None:
            for key, arguments in group.tasks.items():
                name = "-".join(str(part) for part in (key if isinstance(key, tuple) else (key,)))
                group.futures[key] = self._client.submit(
                    _checked_call, self._version, function, *arguments, pure=False,
                    key=f"{getattr(function, '__name__', 'task')}-{name}-{uuid.uuid4().hex[:12]}")
        elif self._pool is not None or (self.jobs > 1 and len(group.tasks) > 1):
            pool = self._start_pool(len(group.tasks))
            for key, arguments in group.tasks.items():
                group.futures[key] = pool.submit(function, *arguments)
            self._note_workers()
        return group

    def gather(self, group: TaskGroup, on_result=None) -> dict:
        """The results of ``group`` as ``{key: result}`` in the order of its tasks; each is
        handed to ``on_result(key, result)`` as it arrives. Interrupted: the results that
        have arrived are handed over, the other tasks stopped, and KeyboardInterrupt raised."""
        results = {}

        def deliver(key, value):
            if on_result is not None:
                on_result(key, value)
            results[key] = value  # handed over once on_result has returned

        if not group.futures:
            for key, arguments in group.tasks.items():
                deliver(key, group.function(*arguments))
            return {key: results[key] for key in group.tasks}
        keys = {future: key for key, future in group.futures.items()}
        try:
            for future in self._as_completed(list(keys)):
                deliver(keys[future], self._result(future))
        except KeyboardInterrupt:
            for future, key in keys.items():
                if key not in results and self._finished(future):
                    with contextlib.suppress(Exception):
                        deliver(key, self._result(future))
            self._cancel(keys)
            raise
        except BaseException:
            self._cancel(keys)
            raise
        return {key: results[key] for key in group.tasks}

    def run(self, function, tasks: dict, on_result=None) -> dict:
        """:meth:`submit` then :meth:`gather`."""
        return self.gather(self.submit(function, tasks), on_result)

    # -- helpers

    def _start_pool(self, tasks: int | None = None):
        """The pool of local workers, started if need be with ``jobs`` workers, or as many as
        the ``tasks`` it is started for if fewer (a worker with no task would be an idle process)."""
        if self._pool is None:
            import multiprocessing

            self._known = set(multiprocessing.active_children())
            self._pool = _local_pool(self.jobs if tasks is None else max(1, min(self.jobs, tasks)))
        return self._pool

    def _note_workers(self) -> None:
        import multiprocessing

        self._workers |= set(multiprocessing.active_children()) - self._known

    def _as_completed(self, futures):
        if self._client is not None:
            import distributed

            return distributed.as_completed(futures)
        from concurrent.futures import as_completed

        return as_completed(futures)

    def _finished(self, future) -> bool:
        if self._client is not None:
            return future.status == "finished"
        return future.done() and not future.cancelled() and future.exception(timeout=0) is None

    def _result(self, future):
        if self._client is None:
            from concurrent.futures.process import BrokenProcessPool

            try:
                return future.result()
            except BrokenProcessPool:
                raise ClusterError("a worker process ended abruptly (killed, or out of memory?): run again "
                                   "to resume from the finished tasks") from None
        try:
            value = future.result()
        except ModuleNotFoundError as error:
            if (error.name or "").split(".")[0] == "drake_grasp":
                raise ClusterError(f"a Dask worker lacks drake_grasp (this client runs {self._version}): "
                                   f"{CLUSTER_EXTRA} there") from None
            raise
        future.release()
        return value

    def _cancel(self, futures) -> None:
        if self._client is not None:
            with contextlib.suppress(Exception):
                self._client.cancel(list(futures))
            return
        self.close(abort=True)


@contextlib.contextmanager
def use_execution(execution: Execution | None = None, jobs: int = 1, scheduler: str | None = None):
    """``execution`` if given (left open), else a new :class:`Execution` of ``jobs`` and
    ``scheduler`` that is closed afterwards."""
    if execution is not None:
        yield execution
        return
    with Execution(jobs, scheduler) as session:
        yield session


def run_tasks(function, tasks: dict, on_result=None, jobs: int = 1, scheduler: str | None = None,
              execution: Execution | None = None) -> dict:
    """Run ``function(*arguments)`` for every ``key: arguments`` of ``tasks`` (see the module's
    docstring) and return ``{key: result}`` in the order of ``tasks``.

    Args:
        function: a pure function of module scope (it travels to the workers by name).
        tasks: ``{key: tuple of arguments}``.
        on_result: optional ``on_result(key, result)``, called here as each result arrives.
        jobs: local worker processes (1: this process), or the workers of a ``LocalCluster``.
        scheduler: None, ``"local"`` or a Dask scheduler's address.
        execution: an open :class:`Execution` to use instead of ``jobs`` and ``scheduler``.
    """
    with use_execution(execution, jobs, scheduler) as session:
        return session.run(function, tasks, on_result)
