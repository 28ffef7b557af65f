"""Comparing a printed formula with its derivation, and turning the result into a finding.

:func:`compare` first tries a proof: a trigonometric-polynomial identity
(:func:`~drake_grasp.claims.symbolic.prove_identity`), else an algebraic one
(rational functions, roots, phases, exponentials:
:func:`~drake_grasp.claims.algebraic.prove_algebraic_identity`). If neither
decides (the formulas are outside both, or the printed encoding takes floats
only), or the identity is refuted, it evaluates both at random points: a
refuted identity gets the point of largest difference as its counterexample
(a witness); an identity that could only be sampled is reported as
``sampled`` (numerical evidence, with the reason no proof was possible).
"""

from __future__ import annotations

import contextlib
import warnings
from dataclasses import dataclass

import numpy as np

from drake_grasp.claims.findings import (
    COUNTEREXAMPLE,
    FAILS,
    HOLDS,
    HOLDS_WITH_CORRECTION,
    NUMERICAL,
    PROOF,
    Finding,
    weakest,
)
from drake_grasp.claims.symbolic import NotPolynomial, Symbols, prove_identity, rounded

#: Sampled comparisons: differences below this (relative to the values' size) agree.
SAMPLE_TOLERANCE = 1e-9

#: A sample replaces the worst one so far only when it is worse by more than this (relative):
#: samples that tie up to rounding (the same difference 0.5 at every point, say) keep the first,
#: so that the example a report prints does not change with the CPU's rounding.
TIE_TOLERANCE = 1e-9


def clearly_worse(value: float, worst: float) -> bool:
    """Whether ``value`` exceeds ``worst`` by more than rounding (:data:`TIE_TOLERANCE`)."""
    return value > worst + TIE_TOLERANCE * max(abs(worst), 1e-300)


#: Methods of a :class:`Comparison` that are proofs (or refutations) rather than samples.
PROOF_METHODS = ("symbolic", "algebraic")


@dataclass
class Comparison:
    """Printed formula versus derivation.

    Attributes:
        identical: they agree (proved, or at every sample when not provable).
        method: ``"symbolic"`` (proved or refuted by trigonometric-polynomial
            reduction), ``"algebraic"`` (by clearing denominators with roots,
            phases and exponentials as symbols) or ``"sampled"`` (evaluation
            at random points only).
        residual: largest coefficient of the reduced difference (proofs) or
            largest sampled difference.
        samples: number of sample points evaluated.
        worst: the sample with the largest difference: ``{"point", "printed", "derived"}``.
        unproved_because: why no proof decided it (``sampled`` only).
    """

    identical: bool
    method: str
    residual: float
    samples: int
    worst: dict | None
    unproved_because: str | None = None

    @property
    def evidence_class(self) -> str:
        """``proof`` when proved or refuted, ``counterexample`` for a sampled refutation, else ``numerical``."""
        if self.method in PROOF_METHODS:
            return PROOF
        return NUMERICAL if self.identical else COUNTEREXAMPLE

    def describe(self) -> str:
        if self.method == "symbolic":
            if self.identical:
                return "identity proved symbolically (sin/cos polynomial reduction)"
            return "identity refuted symbolically"
        if self.method == "algebraic":
            if self.identical:
                return "identity proved algebraically (denominators cleared)"
            return "identity refuted algebraically"
        state = "agree" if self.identical else "disagree"
        return f"{state} at {self.samples} random points (sampled: weaker than a proof)"


@contextlib.contextmanager
def quiet():
    """Silence numpy's floating-point flags raised by ``Expression`` arithmetic."""
    with warnings.catch_warnings(), np.errstate(all="ignore"):
        warnings.simplefilter("ignore", RuntimeWarning)
        yield


def _as_float(value) -> np.ndarray:
    from drake_grasp.base.scalar import float_values

    return np.atleast_1d(float_values(np.asarray(value)))


def prove(lhs, rhs, symbols: Symbols):
    """A proof of ``lhs == rhs`` (arrays of expressions in ``symbols``): ``(method, proof)``.

    ``method`` is ``"symbolic"`` (a :class:`~drake_grasp.claims.symbolic.IdentityProof`)
    or ``"algebraic"`` (an :class:`~drake_grasp.claims.algebraic.AlgebraicProof`); ``None``
    with the reason when neither represents the expressions.
    """
    from drake_grasp.claims.algebraic import NotAlgebraic, prove_algebraic_identity

    with quiet():
        try:
            return "symbolic", prove_identity(lhs, rhs, symbols.ring)
        except NotPolynomial:
            pass
        try:
            return "algebraic", prove_algebraic_identity(lhs, rhs, symbols.ring, symbols.positive_variables())
        except NotAlgebraic as error:
            return None, str(error)


def decides(method, proof) -> bool:
    """Whether a proof attempt settles the identity (proved, or refuted by a canonical form)."""
    if method is None:
        return False
    return proof.holds or proof.decided


def compare(printed, derived, symbols: Symbols, rng, samples: int = 48, symbolic: bool = True) -> Comparison:
    """Compare ``printed(**values)`` with ``derived(**values)`` (see the module docstring).

    Args:
        printed, derived: functions of the named arrays of ``symbols``, written
            with numpy functions so that they accept float and Expression arrays.
        symbols: the free symbols.
        rng: random generator for the samples.
        samples: number of random points.
        symbolic: try a proof first.
    """
    method, proof, because = None, None, "not attempted symbolically"
    if symbolic:
        with quiet():
            values = symbols.symbolic()
            try:
                lhs, rhs = printed(**values), derived(**values)
            except (TypeError, ValueError, RuntimeError) as error:
                because = f"an encoding takes floats only ({str(error).splitlines()[0][:80]})"
            else:
                method, proof = prove(lhs, rhs, symbols)
                if method is None:
                    because, proof = proof, None
                elif not decides(method, proof):
                    because = "an algebraic identity with roots or exponentials that did not reduce to zero"
        if proof is not None and proof.holds:
            return Comparison(True, method, proof.residual, 0, None)
    worst, largest, scale = None, -1.0, 1.0
    with quiet():
        for _ in range(samples):
            point = symbols.sample(rng)
            p, d = _as_float(printed(**point)), _as_float(derived(**point))
            difference = float(np.max(np.abs(p - d)))
            scale = max(scale, float(np.max(np.abs(p))), float(np.max(np.abs(d))))
            if clearly_worse(difference, largest):
                largest = difference
                worst = {"point": {k: rounded(v, 4) for k, v in point.items()},
                         "printed": rounded(p, 6), "derived": rounded(d, 6)}
    if proof is not None and decides(method, proof):
        return Comparison(False, method, proof.residual, samples, worst)
    identical = largest <= SAMPLE_TOLERANCE * scale
    return Comparison(identical, "sampled", largest, samples, None if identical else worst,
                      unproved_because=because if identical else None)


def merge_comparisons(comparisons) -> Comparison:
    """One comparison for several (the same statement at several surfaces, say): the first that
    disagrees, else the weakest that agrees."""
    comparisons = list(comparisons)
    for comparison in comparisons:
        if not comparison.identical:
            return comparison
    return max(comparisons, key=lambda c: (c.method not in PROOF_METHODS, c.samples))


def summarize(results) -> str:
    """One phrase for a list of ``(label, Comparison)`` that all agree."""
    proved = [label for label, c in results if c.identical and c.method == "symbolic"]
    algebraic = [label for label, c in results if c.identical and c.method == "algebraic"]
    sampled = [(label, c) for label, c in results if c.identical and c.method == "sampled"]
    parts = []
    if proved:
        parts.append("proved symbolically for " + "; ".join(proved))
    if algebraic:
        parts.append("proved algebraically (denominators cleared) for " + "; ".join(algebraic))
    if sampled:
        count = max(c.samples for _, c in sampled)
        parts.append(f"sampled agreement ({count} random points each, weaker) for "
                     + "; ".join(label for label, _ in sampled))
    return ", ".join(parts)


def evidence_of(results) -> tuple:
    """``(evidence class, why numerical)`` of a verdict that needs every comparison of ``results``."""
    evidence = weakest(c.evidence_class for _, c in results)
    reasons = sorted({f"{label}: {c.unproved_because}" for label, c in results
                      if c.evidence_class == NUMERICAL and c.unproved_because})
    return evidence, ("; ".join(reasons) if evidence == NUMERICAL else None)


def refutation_evidence(*proofs) -> dict:
    """``{"evidence_class", "why_numerical"}`` of a verdict that a failed proof decides: ``proof`` when
    every identity that does not hold was refuted exactly (an ``IdentityProof`` or
    ``AlgebraicProof`` that is ``decided``, or a :class:`Comparison` refuted by a proof),
    ``counterexample`` when a sampled comparison disagrees, else ``numerical`` (an identity was not
    decided: no proof either way; also when nothing was refuted). Arguments that hold, and ``None``,
    are skipped."""
    classes = []
    for proof in proofs:
        if proof is None:
            continue
        if isinstance(proof, Comparison):
            if not proof.identical:
                classes.append(PROOF if proof.method in PROOF_METHODS else COUNTEREXAMPLE)
        elif not proof.holds:
            classes.append(PROOF if proof.decided else NUMERICAL)
    if not classes:
        return {"evidence_class": NUMERICAL,
                "why_numerical": "no identity was refuted: a step was only sampled or found no certificate"}
    evidence = weakest(classes)
    return {"evidence_class": evidence,
            "why_numerical": "an identity was not decided exactly (no proof either way)" if evidence == NUMERICAL
            else None}


def combined_finding(what: str, results, correction: str | None = None, correction_results=None,
                     used_in=(), details: dict | None = None, corroboration=(), why_numerical: str | None = None,
                     extra: str | None = None, correction_corroboration=()) -> Finding:
    """The finding of a formula checked on several models.

    Args:
        what: the formula, for the evidence line.
        results: ``[(model label, Comparison of the printed form)]``.
        correction: the corrected statement, if one is proposed.
        correction_results: ``[(model label, Comparison of the corrected form)]``.
        used_in: where the code uses the corrected form.
        corroboration: ``[(label, Comparison)]`` that must agree too but that the
            verdict does not rest on (samples of the code beside a general proof).
        correction_corroboration: the same for the correction (needed for ``holds_with_correction`` only).
        why_numerical: why the evidence is numerical, when it is (else said by the comparisons).
        extra: a further clause for the evidence line.

    ``holds`` when the printed form agrees everywhere; otherwise
    ``holds_with_correction`` when the correction agrees everywhere, else
    ``fails``. The counterexample is the printed form's worst sample on the
    first model where it is refuted. The evidence class is the weakest of
    the comparisons the verdict needs (a refutation of the printed form is a
    proof or a witness either way).
    """
    details = dict(details or {})
    corroboration = list(corroboration)
    tail = ""
    if corroboration and all(c.identical for _, c in corroboration):
        tail = "; corroborated: " + summarize(corroboration)
    if extra:
        tail += f"; {extra}"
    failed = [(label, c) for label, c in results + [r for r in corroboration if not r[1].identical]
              if not c.identical]
    if not failed:
        evidence, why = evidence_of(results)
        return Finding(HOLDS, f"{what}: {summarize(results)}{tail}", details=details, evidence_class=evidence,
                       why_numerical=why_numerical or why if evidence == NUMERICAL else None)
    label, comparison = failed[0]
    counterexample = {"model": label, **(comparison.worst or {})}
    refuted = f"printed form refuted {comparison.method}ally for {label}" \
        if comparison.method in PROOF_METHODS else \
        f"printed form refuted by a witness (the worst of {comparison.samples} sampled points) for {label}"
    if correction is not None and correction_results and all(
            c.identical for _, c in list(correction_results) + list(correction_corroboration)):
        evidence, why = evidence_of(correction_results)
        if correction_corroboration:
            tail = "; corroborated: " + summarize(list(correction_corroboration)) + tail.replace("; corroborated:", ",")
        return Finding(HOLDS_WITH_CORRECTION, f"{what}: {refuted}; the correction is "
                       f"{summarize(correction_results)}{tail}", correction=correction, used_in=used_in,
                       counterexample=counterexample, details=details, evidence_class=evidence,
                       why_numerical=why_numerical or why if evidence == NUMERICAL else None)
    if correction is not None:
        details["rejected_correction"] = correction
    return Finding(FAILS, f"{what}: {refuted}", counterexample=counterexample, correction=correction,
                   details=details, evidence_class=comparison.evidence_class)
