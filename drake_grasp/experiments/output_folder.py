"""One output folder, one run: the lock of a run's output folder and the staging of its files.

* :func:`folder_lock` -- a run holds ``OUT/.drake_grasp.lock`` (an exclusive ``flock`` on
  it, the file naming the owner: pid, host, start time, command) while it writes into
  ``OUT``; a second run into the same folder is refused with one line (:class:`FolderInUse`).
  The kernel drops the lock of a process that dies, so a lock file left by a killed run is
  stale and taken over.
* :class:`StagedFiles` -- a run's files are written into a staging folder inside ``OUT``
  and moved into place together at the end, its results file last, so that the files of
  a finished run stay until the new run's are complete and the folder never holds a mix:
  the files of an earlier run that the new one does not write (its figures, when the new
  run draws none) are removed as the new results replace the old.
"""

from __future__ import annotations

import contextlib
import datetime
import json
import os
import shutil
import socket
import sys
import tempfile
from pathlib import Path

#: The lock file of a run's output folder.
LOCK_FILE = ".drake_grasp.lock"

#: The prefix of the staging folders (inside the output folder).
STAGING_PREFIX = ".incoming-"


class FolderInUse(OSError):
    """Another run writes into the output folder."""


def _owner_text(data: dict) -> str:
    parts = [f"pid {data.get('pid', '?')}"]
    if data.get("host"):
        parts.append(f"on {data['host']}")
    if data.get("started"):
        parts.append(f"since {data['started']}")
    return " ".join(parts)


def _read_owner(handle: int) -> dict:
    try:
        os.lseek(handle, 0, os.SEEK_SET)
        data = json.loads(os.read(handle, 65536).decode() or "{}")
        return data if isinstance(data, dict) else {}
    except (OSError, ValueError):
        return {}


def _pid_alive(pid) -> bool:
    try:
        os.kill(int(pid), 0)
    except ProcessLookupError:
        return False
    except (PermissionError, ValueError, TypeError, OverflowError):
        return True
    return True


class FolderLock:
    """The lock of one output folder (:func:`folder_lock`); ``previous`` is the record of a
    stale lock that was taken over (or None)."""

    def __init__(self, folder):
        self.folder = Path(folder)
        self.path = self.folder / LOCK_FILE
        self.previous = None
        self._handle = None

    def acquire(self) -> "FolderLock":
        import fcntl

        while True:
            handle = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
            try:
                fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                owner = _read_owner(handle)
                os.close(handle)
                raise FolderInUse(f"output folder {str(self.folder)!r} is in use by another run "
                                  f"({_owner_text(owner)}): wait for it to finish or choose another folder") from None
            except OSError:  # no flock on this file system: the owner's pid decides
                os.close(handle)
                return self._acquire_without_flock()
            try:  # the file may have been removed by its owner between open and flock
                same = os.path.samestat(os.fstat(handle), os.stat(self.path))
            except FileNotFoundError:
                same = False
            if same:
                break
            os.close(handle)
        owner = _read_owner(handle)
        self.previous = owner or None
        self._handle = handle
        self._write_owner()
        return self

    def _acquire_without_flock(self) -> "FolderLock":  # pragma: no cover - file systems without flock
        for _ in range(2):
            try:
                self._handle = os.open(self.path, os.O_RDWR | os.O_CREAT | os.O_EXCL, 0o644)
            except FileExistsError:
                owner = json.loads(self.path.read_text() or "{}")
                if owner.get("host") == socket.gethostname() and not _pid_alive(owner.get("pid")):
                    self.previous = owner
                    self.path.unlink(missing_ok=True)
                    continue
                raise FolderInUse(f"output folder {str(self.folder)!r} is in use by another run "
                                  f"({_owner_text(owner)}): wait for it to finish or choose another folder") from None
            self._write_owner()
            return self
        raise FolderInUse(f"cannot lock output folder {str(self.folder)!r}")

    def _write_owner(self) -> None:
        record = {"pid": os.getpid(), "host": socket.gethostname(),
                  "started": datetime.datetime.now().astimezone().isoformat(timespec="seconds"),
                  "command": " ".join(sys.argv)}
        os.ftruncate(self._handle, 0)
        os.lseek(self._handle, 0, os.SEEK_SET)
        os.write(self._handle, (json.dumps(record) + "\n").encode())

    def release(self) -> None:
        if self._handle is None:
            return
        with contextlib.suppress(FileNotFoundError):
            self.path.unlink()
        os.close(self._handle)
        self._handle = None


@contextlib.contextmanager
def folder_lock(folder):
    """Hold the lock of the output folder ``folder`` (created if needed) for a run, and clear
    the staging folders that an interrupted run left there.

    Raises:
        FolderInUse: another living run holds it (one line naming its pid, host and start).
    """
    from drake_grasp.base.io import ensure_directory

    folder = ensure_directory(folder)
    lock = FolderLock(folder).acquire()
    try:
        for leftover in folder.glob(STAGING_PREFIX + "*"):
            shutil.rmtree(leftover, ignore_errors=True)
        yield lock
    finally:
        lock.release()


class StagedFiles:
    """Files written into a staging folder inside ``out_dir`` and moved into place at once.

    Usage: ``path = staged.path(name)`` to write a file, then :meth:`commit` with the names in
    the order they must appear (the results file last); :meth:`discard` drops them.
    """

    def __init__(self, out_dir):
        self.out_dir = Path(out_dir)
        self.folder = Path(tempfile.mkdtemp(prefix=STAGING_PREFIX, dir=self.out_dir))

    def path(self, name: str) -> Path:
        return self.folder / name

    def commit(self, names, replaces=()) -> dict:
        """Move the files ``names`` (in that order, the last one the results file) into
        ``out_dir``; returns ``{name: path}``. The files of ``out_dir`` that match ``replaces``
        (names or glob patterns: the files of a run of this kind) and are not among ``names``
        are an earlier run's: they are removed before the results file that replaces that
        run's is moved in, so that the folder never holds new results beside an earlier
        run's figures or tables."""
        names = list(names)
        stale = sorted({path for pattern in replaces for path in self.out_dir.glob(pattern)
                        if path.name not in names and path.is_file()})
        paths = {}
        for index, name in enumerate(names):
            if index == len(names) - 1:
                for path in stale:
                    path.unlink(missing_ok=True)
            target = self.out_dir / name
            os.replace(self.folder / name, target)
            paths[name] = str(target)
        self.discard()
        return paths

    def discard(self) -> None:
        shutil.rmtree(self.folder, ignore_errors=True)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.discard()
        return False
