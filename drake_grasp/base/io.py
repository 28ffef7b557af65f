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
        raise _folder_problem(path, f"cannot create it ({error.strerror or error})", None) from None
    check_writable(path)
    return path


def _folder_problem(path, problem: str, option: str | None) -> OSError:
    """The error of the output folder ``path``: ``--out 'DIR': PROBLEM`` with the ``option`` that
    named it, ``output folder 'DIR': PROBLEM`` without."""
    return OSError(f"{option or 'output folder'} {str(path)!r}: {problem}")


def check_writable(folder, option: str | None = None) -> Path:
    """``folder`` if a file can be created in it: tried by creating (and removing) a temporary
    file there, since the permission bits do not tell (root may write where they forbid it,
    and nobody in ``/sys``, on a read-only mount or past a quota).

    Raises:
        OSError: naming the folder (and ``option``, the option that named it) when it is not
            writable.
    """
    folder = Path(folder)
    try:
        handle, probe = tempfile.mkstemp(prefix=".drake_grasp-probe-", dir=folder)
    except OSError as error:
        raise _folder_problem(folder, f"not writable ({error.strerror or error})", option) from None
    os.close(handle)
    os.unlink(probe)
    return folder


def name_limit(folder) -> int:
    """The most bytes of a file name in ``folder`` (``NAME_MAX``, 255 where it is not known)."""
    try:
        return os.pathconf(folder, "PC_NAME_MAX")
    except (OSError, ValueError, AttributeError):
        return 255


def writable_location(path, option: str | None = None) -> Path:
    """``path`` if it is a writable folder or one that can be created: checked without creating
    anything (its nearest existing ancestor must be a folder in which a file can be created,
    :func:`check_writable`), before a run.

    Raises:
        OSError: naming the folder (and ``option``), or the file that stands in its way.
    """
    path = Path(path)
    existing = path
    try:  # a name too long (ENAMETOOLONG) makes exists() raise
        while not existing.exists() and existing != existing.parent:
            existing = existing.parent
        is_file = existing.exists() and not existing.is_dir()
    except OSError as error:
        raise _folder_problem(path, f"cannot create output folder ({error.strerror or error})", option) from None
    if is_file:
        raise _folder_problem(path, f"cannot create output folder: {str(existing)!r} is a file", option)
    if existing != path:  # the folders to create: each name within the file system's limit
        longest = name_limit(existing)
        for part in path.relative_to(existing).parts:
            if len(os.fsencode(part)) > longest:
                raise _folder_problem(path, f"cannot create output folder (a name longer than {longest} bytes)",
                                      option)
    if existing == path:
        return check_writable(path, option)
    try:
        check_writable(existing)
    except OSError:
        raise _folder_problem(path, f"cannot create output folder: {str(existing)!r} is not writable",
                              option) from None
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


def reserve_file(folder, stem: str, suffix: str, *companions: str, related=()) -> Path:
    """A new file ``folder/stem+suffix``, or ``stem-2``, ``stem-3``, ... the first name for which
    neither that file nor its ``companions`` (the same stem with those suffixes, e.g. the
    figure beside a result) nor its ``related`` files exist: ``(stem, suffix)`` pairs of files
    of other stems that take the same number (``fig15_cube_2-2.png`` beside
    ``simulate_cube_2-2.json``; :func:`numbered`). The file is created empty, exclusively, so
    that a concurrent run takes the next name; the caller writes it (atomically) or removes it."""
    folder = Path(folder)
    for number in range(1, 1_000_000):
        tag = "" if number == 1 else f"-{number}"
        if any((folder / f"{stem}{tag}{other}").exists() for other in companions) or \
                any((folder / f"{other}{tag}{other_suffix}").exists() for other, other_suffix in related):
            continue
        path = folder / f"{stem}{tag}{suffix}"
        try:
            with open(path, "x"):
                pass
        except FileExistsError:
            continue
        return path
    raise OSError(f"no free file name {stem}-N{suffix} in {str(folder)!r}")


def numbered(reserved: Path, stem: str, suffix: str, other: str, other_suffix: str) -> Path:
    """The ``related`` file ``other+other_suffix`` of the file ``reserved`` (``stem``, ``suffix``)
    that :func:`reserve_file` gave, with its number: ``fig15_cube_2-2.png`` for
    ``simulate_cube_2-2.json``."""
    tag = reserved.name[len(stem):len(reserved.name) - len(suffix)]
    return reserved.with_name(f"{other}{tag}{other_suffix}")


def atomic_save_figure(figure, path, **kwargs) -> Path:
    """Save a matplotlib figure atomically (format from the suffix)."""
    import io

    path = Path(path)
    buffer = io.BytesIO()
    figure.savefig(buffer, format=path.suffix.lstrip(".") or "png", **kwargs)
    return atomic_write_bytes(path, buffer.getvalue())
