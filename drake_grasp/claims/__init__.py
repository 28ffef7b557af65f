"""Formal analysis of the paper's derivative and convexity claims.

Every claim of *On-Line Grasp Estimator* about its error surfaces — the
closed-form gradients and Hessians (Eq 11–15, 20, 23, App A.2), convexity on
regions (Fig 3, App A.2, §3.1.2–3.1.3), unimodality, the minimizers (Eq 21,
27, 30), the quadratic regulator (App B), the switching surface (App D), the
manipulability composition (§3.2) and the admissibility properties (App A)
— is a :class:`~drake_grasp.claims.findings.Claim` of the registry
(:func:`~drake_grasp.claims.registry.all_claims`): its statement *as
printed*, encoded as a function, and a check against the math core with
Drake's scalars (``pydrake.symbolic`` proofs, ``AutoDiffXd`` derivatives,
sum-of-squares certificates solved with Clarabel, dense sampling where a
proof is out of reach). Each check returns a
:class:`~drake_grasp.claims.findings.Finding` with one of the verdicts
``holds``, ``holds_with_correction``, ``holds_on_region``, ``fails``,
``unverified``.

Modules: :mod:`.symbolic` (trigonometric polynomial identities),
:mod:`.sos` (SOS certificates on arcs), :mod:`.compare` (printed versus
derived), :mod:`.models` (symbols and derivatives of the core's models), one
module of claims per part of the paper (``*_claims``), :mod:`.closed_loop`
(the Jacobian of one control step of the estimator Diagram at converged
grasps) and :mod:`.report` (the run, the Markdown report and the JSON).

The command ``drake-grasp convexity`` runs it all.
"""

from .findings import (  # noqa: F401
    FAILS,
    HOLDS,
    HOLDS_ON_REGION,
    HOLDS_WITH_CORRECTION,
    UNVERIFIED,
    VERDICTS,
    Claim,
    Finding,
)
