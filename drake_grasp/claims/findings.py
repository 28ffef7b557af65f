"""Claims, verdicts and findings: the data model of the claims registry.

A :class:`Claim` is one statement of the paper: an id, the section and
equation numbers, the statement *as printed*, the printed formula or
predicate encoded as a function (``printed``), the method of the check and
the check itself; the registry's decorator
:func:`~drake_grasp.claims.registry.claim` makes one from a check function
and the metadata written above it. ``claim.run()`` applies the check to
the printed encoding and returns a :class:`Finding` with one of five
verdicts:

* ``holds`` — the printed statement is right;
* ``holds_with_correction`` — right after a correction, given in
  ``correction``, with ``used_in`` naming where the code uses the corrected
  form (``module.function``);
* ``holds_on_region`` — right on the region given in ``region``, certified
  there (a sum-of-squares certificate or dense sampling, said in the evidence);
* ``fails`` — wrong, with a concrete ``counterexample``;
* ``unverified`` — not checked, with the ``reason``.

``claim.run(printed=other)`` runs the same check on another encoding: a
deliberately wrong statement must come out ``fails`` or
``holds_with_correction`` (the tests do this for every kind of check).

Every finding also carries its *evidence class*, the strongest class of
evidence that the whole verdict rests on (scans that only corroborate a proof
do not lower it):

* ``proof`` — identities of ``pydrake.symbolic`` expressions proved (or
  refuted) by polynomial reduction in exact rational arithmetic, with no
  tolerance (:mod:`.symbolic`, :mod:`.algebraic`, :mod:`.exact`); a
  ``holds_with_correction`` is a proof when its correction is proved and the
  printed form is refuted (by a proof or an exact witness);
* ``certificate`` — an exact certificate of non-negativity (:mod:`.sos`),
  written out (rational Gram matrices and monomial bases) so that
  :func:`~drake_grasp.claims.certificates.verify` checks it again exactly;
* ``counterexample`` — a single exact witness, which proves a failure (or a
  statement that something fails, such as "not convex");
* ``numerical`` — scans, samples or ``AutoDiffXd`` values at points; the
  finding then says in ``why_numerical`` why it is not a proof.
"""

from __future__ import annotations

import zlib
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

HOLDS = "holds"
HOLDS_WITH_CORRECTION = "holds_with_correction"
HOLDS_ON_REGION = "holds_on_region"
FAILS = "fails"
UNVERIFIED = "unverified"

#: The verdicts, in the order reports list them.
VERDICTS = (HOLDS, HOLDS_WITH_CORRECTION, HOLDS_ON_REGION, FAILS, UNVERIFIED)

PROOF = "proof"
CERTIFICATE = "certificate"
COUNTEREXAMPLE = "counterexample"
NUMERICAL = "numerical"

#: The evidence classes, strongest first (see the module docstring).
EVIDENCE_CLASSES = (PROOF, CERTIFICATE, COUNTEREXAMPLE, NUMERICAL)


def weakest(classes) -> str:
    """The weakest of evidence classes (a verdict that needs all of them rests on this one)."""
    classes = list(classes)
    if not classes:
        raise ValueError("no evidence")
    return max(classes, key=EVIDENCE_CLASSES.index)

#: The behaviours' module, which most ``used_in`` entries name (``f"{BEHAVIOURS}.force_closure"``).
BEHAVIOURS = "drake_grasp.model.behaviours"
#: The regulators' module (Appendix B) and the composition's (Luce's rule), for their ``used_in``.
REGULATORS = "drake_grasp.model.regulators"
COMPOSITION = "drake_grasp.model.composition"


@dataclass
class Finding:
    """The outcome of a check (see the module docstring for the fields each verdict needs).

    Attributes:
        verdict: one of :data:`VERDICTS`.
        evidence: one line saying what was shown and how.
        correction: the corrected statement (``holds_with_correction``; may
            also accompany ``fails``).
        used_in: where the code uses the corrected form, ``module.function``.
        region: the certified region (``holds_on_region``).
        counterexample: a concrete point where the printed statement is
            wrong (``fails``; also given for the printed form of a
            ``holds_with_correction``).
        reason: why the claim is ``unverified``.
        details: further JSON-ready numbers (rounded; reports are deterministic).
        evidence_class: one of :data:`EVIDENCE_CLASSES` (every verdict but ``unverified``).
        why_numerical: why numerical evidence is all there is (``evidence_class`` numerical).
        certificates: the certificates the verdict rests on, JSON-ready
            (:meth:`~drake_grasp.claims.sos.SosCertificate.to_dict`; needed for ``certificate``).
    """

    verdict: str
    evidence: str
    correction: str | None = None
    used_in: tuple = ()
    region: str | None = None
    counterexample: dict | None = None
    reason: str | None = None
    details: dict = field(default_factory=dict)
    evidence_class: str | None = None
    why_numerical: str | None = None
    certificates: tuple = ()

    def __post_init__(self):
        if self.verdict not in VERDICTS:
            raise ValueError(f"unknown verdict {self.verdict!r}; choose from {', '.join(VERDICTS)}")
        if "\n" in self.evidence:
            raise ValueError("evidence is one line")
        if self.verdict == HOLDS_WITH_CORRECTION and not (self.correction and self.used_in):
            raise ValueError("holds_with_correction needs the correction and where the code uses it")
        if self.verdict == HOLDS_ON_REGION and not self.region:
            raise ValueError("holds_on_region needs the certified region")
        if self.verdict == FAILS and not self.counterexample:
            raise ValueError("fails needs a counterexample")
        if self.verdict == UNVERIFIED and not self.reason:
            raise ValueError("unverified needs the reason")
        if self.evidence_class is None and self.verdict != UNVERIFIED:
            raise ValueError("a verdict needs its evidence class")
        if self.evidence_class is not None and self.evidence_class not in EVIDENCE_CLASSES:
            raise ValueError(f"unknown evidence class {self.evidence_class!r}; choose from "
                             f"{', '.join(EVIDENCE_CLASSES)}")
        if self.evidence_class == NUMERICAL and not self.why_numerical:
            raise ValueError("numerical evidence needs the reason it is not a proof")
        if self.evidence_class == CERTIFICATE and not self.certificates:
            raise ValueError("certificate evidence needs its certificates")
        self.used_in = tuple(self.used_in)
        self.certificates = tuple(self.certificates)

    def to_dict(self) -> dict:
        data = {"verdict": self.verdict, "evidence": self.evidence}
        if self.evidence_class is not None:
            data["evidence_class"] = self.evidence_class
        for name in ("why_numerical", "correction", "region", "counterexample", "reason"):
            value = getattr(self, name)
            if value is not None:
                data[name] = value
        if self.used_in:
            data["used_in"] = list(self.used_in)
        if self.details:
            data["details"] = self.details
        if self.certificates:
            data["certificates"] = [dict(c) for c in self.certificates]
        return data

    @classmethod
    def from_dict(cls, data: dict) -> "Finding":
        return cls(verdict=data["verdict"], evidence=data["evidence"], correction=data.get("correction"),
                   used_in=tuple(data.get("used_in", ())), region=data.get("region"),
                   counterexample=data.get("counterexample"), reason=data.get("reason"),
                   details=data.get("details", {}), evidence_class=data.get("evidence_class"),
                   why_numerical=data.get("why_numerical"), certificates=tuple(data.get("certificates", ())))


@dataclass(frozen=True)
class Claim:
    """One claim of the paper.

    Attributes:
        id: short stable identifier (``eq20-phase``).
        section: the paper's section or appendix (``§3.1.2``, ``App A.2``).
        equations: the paper's equation numbers as strings, or names
            (``"Fig 3"``, ``"Theorem A.1"``).
        statement: the statement as printed (plain text with the paper's symbols).
        method: how it is checked (exact proof, certificate, AutoDiffXd, sampling).
        printed: the printed formula or predicate, encoded.
        check: ``check(printed) -> Finding``.
    """

    id: str
    section: str
    equations: tuple
    statement: str
    method: str
    printed: Callable
    check: Callable

    def run(self, printed: Callable | None = None) -> Finding:
        """Check the printed statement (or ``printed``, another encoding of it)."""
        return self.check(self.printed if printed is None else printed)

    def header(self) -> dict:
        return {"id": self.id, "section": self.section, "equations": list(self.equations),
                "statement": self.statement, "method": self.method}


def seeded_rng(name: str) -> np.random.Generator:
    """A generator seeded from ``name`` (the same numbers on every run)."""
    return np.random.default_rng(zlib.crc32(name.encode("utf-8")))
