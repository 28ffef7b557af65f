"""Result files: atomic writes (temporary file in the same folder, then rename), strict JSON
(no NaN or infinity) and file names that a run never takes from another."""

from __future__ import annotations

import json
import math
import os
import re
import tempfile
from pathlib import Path

#: The longest object name that names files (``estimate_<name>_<n>.json``, ``<name>.sdf``, ...).
FILE_NAME_LENGTH = 64

#: An object name that names files: ASCII letters, digits, ``_``, ``-``, ``.`` and ``+``, the first
#: a letter, digit or ``_`` -- never a path, nothing a shell, XML or a URI would read otherwise.
_FILE_NAME = re.compile(r"[A-Za-z0-9_][A-Za-z0-9_.+-]*")
_NOT_IN_FILE_NAME = re.compile(r"[^A-Za-z0-9_.+-]+")


def file_name_word(name) -> str:
    """``name`` when it can name files (:data:`_FILE_NAME`, at most :data:`FILE_NAME_LENGTH`
    characters); ``ValueError`` saying what is wrong otherwise."""
    if not isinstance(name, str) or not name:
        raise ValueError(f"{name!r} is not a name")
    if len(name) > FILE_NAME_LENGTH:
        raise ValueError(f"{name[:20]!r}... is {len(name)} characters long (at most {FILE_NAME_LENGTH})")
    if not _FILE_NAME.fullmatch(name):
        raise ValueError(f"{name!r} is not a name of letters, digits, '_', '-', '.' and '+' "
                         "(starting with a letter, digit or '_')")
    return name


def file_name_from(text: str, fallback: str = "object") -> str:
    """A name that can name files made from ``text`` (a file's stem): each run of other characters
    becomes ``_``, a leading ``.``, ``-`` or ``+`` too, cut to :data:`FILE_NAME_LENGTH`
    (``fallback`` when nothing is left)."""
    name = _NOT_IN_FILE_NAME.sub("_", str(text))
    name = re.sub(r"^[.+-]+", "_", name)[:FILE_NAME_LENGTH]
    return file_name_word(name) if name else fallback


def ensure_directory(path) -> Path:
    """Create ``path`` (and parents) if needed and check that it is writable.

    Raises:
        OSError: naming the folder when it cannot be created or written.
    """
    path = Path(path)
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise OSError(f"cannot create output folder {str(path)!r}: {error.strerror or error}") from None
    if not os.access(path, os.W_OK):
        raise OSError(f"output folder {str(path)!r} is not writable")
    return path


def _default_file_mode() -> int:
    """The mode a new file gets from ``open`` (0666 less the umask)."""
    umask = os.umask(0)
    os.umask(umask)
    return 0o666 & ~umask


def atomic_write_bytes(path, data: bytes) -> Path:
    """Write ``data`` to ``path`` so that readers see the old file or the whole new one.

    The file gets the permissions of a file created with ``open`` (the
    temporary file's private 0600 is not kept).
    """
    path = Path(path)
    handle, temporary = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(handle, "wb") as stream:
            stream.write(data)
            stream.flush()
            os.fsync(stream.fileno())
        os.chmod(temporary, _default_file_mode())
        os.replace(temporary, path)
    except BaseException:
        try:
            os.unlink(temporary)
        except FileNotFoundError:
            pass
        raise
    return path


def atomic_write_text(path, text: str) -> Path:
    return atomic_write_bytes(path, text.encode("utf-8"))


def first_non_finite(data, where: str = "") -> str | None:
    """Where (``key.list[2]``) the first NaN or infinite float of ``data`` (dicts, lists, tuples,
    numbers) is, or None when every number is finite."""
    if isinstance(data, float):
        return None if math.isfinite(data) else (where or "the value")
    if isinstance(data, dict):
        items = ((f"{where}.{key}" if where else str(key), value) for key, value in data.items())
    elif isinstance(data, (list, tuple)):
        items = (f"{where}[{index}]" for index in range(len(data)))
        items = zip(items, data)
    else:
        return None
    for place, value in items:
        found = first_non_finite(value, place)
        if found is not None:
            return found
    return None


def json_text(data, **kwargs) -> str:
    """``data`` as strict JSON (``allow_nan=False``); ``ValueError`` naming the first value that
    is not a finite number."""
    where = first_non_finite(data)
    if where is not None:
        raise ValueError(f"{where} is not a finite number (JSON has no NaN or infinity)")
    return json.dumps(data, allow_nan=False, **kwargs)


def atomic_write_json(path, data) -> Path:
    """Write ``data`` as strict JSON (:func:`json_text`) to ``path`` atomically; ``ValueError``
    naming the file and the value when ``data`` holds NaN or infinity (nothing is written)."""
    try:
        text = json_text(data, indent=2, sort_keys=False)
    except ValueError as error:
        raise ValueError(f"{Path(path).name}: {error}") from None
    return atomic_write_text(path, text + "\n")


def reserve_file(folder, stem: str, suffix: str, *companions: str) -> Path:
    """A new file ``folder/stem+suffix``, or ``stem-2``, ``stem-3``, ... the first name for which
    neither that file nor its ``companions`` (the same stem with those suffixes, e.g. the
    figure beside a result) exist. The file is created empty, exclusively, so that a
    concurrent run takes the next name; the caller writes it (atomically) or removes it."""
    folder = Path(folder)
    for number in range(1, 1_000_000):
        name = stem if number == 1 else f"{stem}-{number}"
        if any((folder / f"{name}{other}").exists() for other in companions):
            continue
        path = folder / f"{name}{suffix}"
        try:
            with open(path, "x"):
                pass
        except FileExistsError:
            continue
        return path
    raise OSError(f"no free file name {stem}-N{suffix} in {str(folder)!r}")


def atomic_save_figure(figure, path, **kwargs) -> Path:
    """Save a matplotlib figure atomically (format from the suffix)."""
    import io

    path = Path(path)
    buffer = io.BytesIO()
    figure.savefig(buffer, format=path.suffix.lstrip(".") or "png", **kwargs)
    return atomic_write_bytes(path, buffer.getvalue())
