"""The formats of the cells the reports share (rates, fractions, names, the angles of the
sweep's grid) and the statistics over the rows of a summary (pooled means, spans)."""

from __future__ import annotations

import math


def pct(value) -> str:
    """A rate as a whole percentage (``–`` for None)."""
    return "–" if value is None else f"{100 * value:.0f} %"


def pct1(value) -> str:
    """A rate as a percentage with one decimal (``–`` for None)."""
    return "–" if value is None else f"{100 * value:.1f} %"


def span(values) -> str:
    """``low–high`` of percentages (one number when they agree)."""
    low, high = pct(min(values)), pct(max(values))
    return low if low == high else f"{low}–{high}"


def fraction(value, digits: int = 2) -> str:
    return "–" if value is None else f"{value:.{digits}f}"


def display(object_name: str) -> str:
    """An object's name as the tables write it (spaces for underscores)."""
    return object_name.replace("_", " ")


def angle(theta: float) -> str:
    """A grid angle as a multiple of π/8 where it is one."""
    for k, label in ((-2, "−π/4"), (-1, "−π/8"), (0, "0"), (1, "π/8"), (2, "π/4")):
        if abs(theta - k * math.pi / 8) < 1e-12:
            return label
    return f"{theta:.4g}"


def power(value: float) -> str:
    """A manipulability ``M_sys`` in units of 10⁻⁴."""
    return f"{value * 1e4:.3f}·10⁻⁴"


def geometric_mean(values) -> float:
    from scipy.stats import gmean

    return float(gmean(values))


def by_key(entries: list, *keys) -> dict:
    """``{(entry[key] for key in keys): entry}``."""
    return {tuple(e[k] for k in keys): e for e in entries}


def pooled(entries: list, key: str) -> float:
    """The mean of ``key`` over every trial of ``entries`` (per-row means weighted by trials)."""
    return sum(e[key] * e["trials"] for e in entries) / sum(e["trials"] for e in entries)
