"""Comparing a printed formula with its derivation, and turning the result into a finding.

:func:`compare` first tries a symbolic proof (:func:`~drake_grasp.claims.symbolic.prove_identity`);
if the formulas are not trigonometric polynomials, or the identity is
refuted, it evaluates both at random points: a refuted identity gets the
point of largest difference as its counterexample; an identity that could
only be sampled is reported as ``sampled`` (weaker evidence).
"""

from __future__ import annotations

import contextlib
import warnings
from dataclasses import dataclass

import numpy as np

from .findings import FAILS, HOLDS, HOLDS_WITH_CORRECTION, Finding
from .symbolic import NotPolynomial, Symbols, prove_identity, rounded

#: Sampled comparisons: differences below this (relative to the values' size) agree.
SAMPLE_TOLERANCE = 1e-9


@dataclass
class Comparison:
    """Printed formula versus derivation.

    Attributes:
        identical: they agree (proved, or at every sample when not provable).
        method: ``"symbolic"`` (proved or refuted by polynomial reduction) or
            ``"sampled"`` (evaluation at random points only).
        residual: largest coefficient of the reduced difference (symbolic) or
            largest sampled difference.
        samples: number of sample points evaluated.
        worst: the sample with the largest difference: ``{"point", "printed", "derived"}``.
    """

    identical: bool
    method: str
    residual: float
    samples: int
    worst: dict | None

    def describe(self) -> str:
        if self.method == "symbolic":
            if self.identical:
                return "identity proved symbolically (sin/cos polynomial reduction)"
            return "identity refuted symbolically"
        state = "agree" if self.identical else "disagree"
        return f"{state} at {self.samples} random points (sampled: weaker than a proof)"


@contextlib.contextmanager
def quiet():
    """Silence numpy's floating-point flags raised by ``Expression`` arithmetic."""
    with warnings.catch_warnings(), np.errstate(all="ignore"):
        warnings.simplefilter("ignore", RuntimeWarning)
        yield


def _as_float(value) -> np.ndarray:
    from ..scalar import float_values

    return np.atleast_1d(float_values(np.asarray(value)))


def compare(printed, derived, symbols: Symbols, rng, samples: int = 48, symbolic: bool = True) -> Comparison:
    """Compare ``printed(**values)`` with ``derived(**values)`` (see the module docstring).

    Args:
        printed, derived: functions of the named arrays of ``symbols``, written
            with numpy functions so that they accept float and Expression arrays.
        symbols: the free symbols.
        rng: random generator for the samples.
        samples: number of random points.
        symbolic: try the symbolic proof first.
    """
    proof = None
    if symbolic:
        with quiet():
            values = symbols.symbolic()
            try:
                proof = prove_identity(printed(**values), derived(**values), symbols.ring)
            except NotPolynomial:
                proof = None
        if proof is not None and proof.holds:
            return Comparison(True, "symbolic", proof.residual, 0, None)
    worst, largest, scale = None, -1.0, 1.0
    with quiet():
        for _ in range(samples):
            point = symbols.sample(rng)
            p, d = _as_float(printed(**point)), _as_float(derived(**point))
            difference = float(np.max(np.abs(p - d)))
            scale = max(scale, float(np.max(np.abs(p))), float(np.max(np.abs(d))))
            if difference > largest:
                largest = difference
                worst = {"point": {k: rounded(v, 4) for k, v in point.items()},
                         "printed": rounded(p, 6), "derived": rounded(d, 6)}
    if proof is not None:
        return Comparison(False, "symbolic", proof.residual, samples, worst)
    identical = largest <= SAMPLE_TOLERANCE * scale
    return Comparison(identical, "sampled", largest, samples, None if identical else worst)


def summarize(results) -> str:
    """One phrase for a list of ``(label, Comparison)`` that all agree."""
    proved = [label for label, c in results if c.identical and c.method == "symbolic"]
    sampled = [(label, c) for label, c in results if c.identical and c.method == "sampled"]
    parts = []
    if proved:
        parts.append("proved symbolically for " + "; ".join(proved))
    if sampled:
        count = max(c.samples for _, c in sampled)
        parts.append(f"sampled agreement ({count} random points each, weaker) for "
                     + "; ".join(label for label, _ in sampled))
    return ", ".join(parts)


def combined_finding(what: str, results, correction: str | None = None, correction_results=None,
                     used_in=(), details: dict | None = None) -> Finding:
    """The finding of a formula checked on several models.

    Args:
        what: the formula, for the evidence line.
        results: ``[(model label, Comparison of the printed form)]``.
        correction: the corrected statement, if one is proposed.
        correction_results: ``[(model label, Comparison of the corrected form)]``.
        used_in: where the code uses the corrected form.

    ``holds`` when the printed form agrees everywhere; otherwise
    ``holds_with_correction`` when the correction agrees everywhere, else
    ``fails``. The counterexample is the printed form's worst sample on the
    first model where it is refuted.
    """
    details = dict(details or {})
    failed = [(label, c) for label, c in results if not c.identical]
    if not failed:
        return Finding(HOLDS, f"{what}: {summarize(results)}", details=details)
    label, comparison = failed[0]
    counterexample = {"model": label, **(comparison.worst or {})}
    refuted = f"printed form refuted {comparison.method}ally for {label}" \
        if comparison.method == "symbolic" else f"printed form disagrees at sampled points for {label}"
    if correction is not None and correction_results and all(c.identical for _, c in correction_results):
        return Finding(HOLDS_WITH_CORRECTION, f"{what}: {refuted}; the correction is "
                       f"{summarize(correction_results)}", correction=correction, used_in=used_in,
                       counterexample=counterexample, details=details)
    if correction is not None:
        details["rejected_correction"] = correction
    return Finding(FAILS, f"{what}: {refuted}", counterexample=counterexample, correction=correction,
                   details=details)
