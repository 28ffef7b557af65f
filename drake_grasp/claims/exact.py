"""Exact rationals for the proofs and certificates of the claims analysis.

The math core computes in doubles, and ``pydrake.symbolic`` keeps the
constants of an expression as doubles (``1/3`` is ``0.333...3``). The proofs
decide identities in exact rational arithmetic (:class:`fractions.Fraction`),
with no tolerance: a constant is read as the simplest rational whose nearest
double it is (:func:`rational`), so ``0.333...3`` is ``1/3`` and ``0.5`` is
``1/2``, while ``1 + 1e-10`` (whose simplest such rational has a denominator
above :data:`DENOMINATOR_LIMIT`) is taken at its exact binary value. A
constant of the second kind is *undecoded*: an identity that holds with it
holds exactly for the value written, but one that fails may fail through the
rounding of a constant that was meant to be a simple rational, so such a
failure is not a proof (the proof reports the constants it could not decode).

Rationals are written to JSON as strings (``"-1/2"``, ``"2/9"``, ``"3"``) by
:func:`to_text` and read back by :func:`from_text`.
"""

from __future__ import annotations

from fractions import Fraction

#: Largest denominator of a decoded constant (the analysis' constants are 1/n, 2/n^2, ... for small n).
DENOMINATOR_LIMIT = 10**6


def decode(value) -> tuple[Fraction, bool]:
    """``(rational, decoded)``: the simplest rational with denominator at most
    :data:`DENOMINATOR_LIMIT` whose nearest double is ``value`` (``decoded`` true), else
    the exact binary value of ``value`` (``decoded`` false). Integers and fractions are exact."""
    if isinstance(value, Fraction):
        return value, True
    if isinstance(value, int):
        return Fraction(value), True
    value = float(value)
    if value != value or value in (float("inf"), float("-inf")):
        raise ValueError(f"a constant {value} is not a rational")
    exact = Fraction(value)
    simple = exact.limit_denominator(DENOMINATOR_LIMIT)
    if float(simple) == value:
        return simple, True
    return exact, exact.denominator <= DENOMINATOR_LIMIT


def rational(value) -> Fraction:
    """The rational that ``value`` (a double, an int or a Fraction) stands for (see :func:`decode`)."""
    return decode(value)[0]


def to_text(value) -> str:
    """A rational as a JSON string: ``"p/q"``, or ``"p"`` for an integer."""
    value = rational(value)
    return str(value.numerator) if value.denominator == 1 else f"{value.numerator}/{value.denominator}"


def from_text(text) -> Fraction:
    """The rational of a JSON string written by :func:`to_text`.

    Raises:
        ValueError: for anything but a string ``"p"`` or ``"p/q"`` of integers (a float is refused:
            the certificates keep their numbers exact).
    """
    if not isinstance(text, str):
        raise ValueError(f"a rational is written as a string 'p/q', got {text!r}")
    try:
        return Fraction(text)
    except (ValueError, ZeroDivisionError):
        raise ValueError(f"not a rational: {text!r}") from None


def square_root(value: Fraction) -> Fraction | None:
    """The rational square root of a non-negative rational, or ``None`` when it is irrational."""
    from math import isqrt

    if value < 0:
        return None
    p, q = value.numerator, value.denominator
    rp, rq = isqrt(p), isqrt(q)
    if rp * rp == p and rq * rq == q:
        return Fraction(rp, rq)
    return None
