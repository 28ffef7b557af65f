"""The paper's Table 1 ("Numbers of steps until convergence, averaged over 100
trials"), transcribed exactly in ``analysis/published_table1.csv``.

The same file ships inside the package (``drake_grasp/data/``) so that an
installed ``drake-grasp experiment`` can print the table side by side; a test
keeps the two copies identical. Columns: ``paper_name`` (the name printed in
Table 1), ``object`` (the catalog name), ``contacts``, ``mean_steps``,
``std_steps``. Rows are in the paper's order.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass
from pathlib import Path

#: The transcription in the repository's analysis folder.
ANALYSIS_TABLE = Path(__file__).resolve().parents[2] / "analysis" / "published_table1.csv"
#: The copy installed with the package.
PACKAGED_TABLE = Path(__file__).resolve().parents[1] / "data" / "published_table1.csv"


@dataclass(frozen=True)
class PublishedRow:
    """One row of the paper's Table 1."""

    paper_name: str
    object: str
    contacts: int
    mean_steps: float
    std_steps: float


def published_table_path() -> Path:
    """The transcription to read: the analysis folder's, else the packaged copy."""
    if ANALYSIS_TABLE.exists():
        return ANALYSIS_TABLE
    return PACKAGED_TABLE


def load_published_table1(path=None) -> list[PublishedRow]:
    """The 30 rows of Table 1, in the paper's order.

    Raises:
        ValueError: when the file is missing or a row is malformed.
    """
    path = Path(path) if path is not None else published_table_path()
    try:
        text = path.read_text()
    except OSError as error:
        raise ValueError(f"cannot read the published Table 1 at {str(path)!r}: {error.strerror}") from None
    rows = []
    for number, row in enumerate(csv.DictReader(text.splitlines()), start=2):
        try:
            rows.append(PublishedRow(row["paper_name"], row["object"], int(row["contacts"]),
                                     float(row["mean_steps"]), float(row["std_steps"])))
        except (KeyError, TypeError, ValueError):
            raise ValueError(f"{path}: line {number} is not a Table 1 row") from None
    return rows


def published_lookup(path=None) -> dict:
    """``{(object, contacts): PublishedRow}``."""
    return {(row.object, row.contacts): row for row in load_published_table1(path)}
