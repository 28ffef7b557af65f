"""The report of a command that runs the hand in a simulation (``simulate``, ``reflex``): the
Meshcat recording it writes, then the report printed as one JSON object (``--json``) or as a
summary followed by the files written."""

from __future__ import annotations

from typing import Iterable

from drake_grasp.commands.common import print_json


def write_recording(report: dict, path, html: str) -> None:
    """Write Meshcat's recording ``html`` (``StaticHtml()``) to ``path`` (``--html``), creating its
    folder, and name it in ``report["html"]``."""
    from drake_grasp.base.io import atomic_write_text, ensure_directory

    ensure_directory(path.parent)
    atomic_write_text(path, html)
    report["html"] = str(path)


def print_report(report: dict, as_json: bool, summary: Iterable[str], written: Iterable = ()) -> None:
    """Print ``report``: with ``as_json`` as one JSON object (indented), else the ``summary``
    lines, a ``wrote`` line for each of ``report["figures"]``, then one for each path of
    ``written`` (the other files the command wrote).

    Args:
        summary: the summary's lines, read only without ``as_json`` (a generator, so that a
            report with no numbers where the summary formats some is printed as JSON).
    """
    if as_json:
        print_json(report, indent=2)
        return
    for line in summary:
        print(line)
    for path in list(report.get("figures", [])) + list(written):
        print(f"  wrote {path}")
