"""Formal analysis of the paper's derivative and convexity claims.

Every claim of *On-Line Grasp Estimator* about its error surfaces — the
closed-form gradients and Hessians (Eq 11–15, 20, 23, App A.2), convexity on
regions (Fig 3, App A.2, §3.1.2–3.1.3), unimodality, the minimizers (Eq 21,
27, 30), the quadratic regulator (App B), the switching surface (App D), the
manipulability composition (§3.2) and the admissibility properties (App A)
— is a :class:`~drake_grasp.claims.findings.Claim` of the registry
(:func:`~drake_grasp.claims.registry.all_claims`): its statement *as
printed*, encoded as a function, and a check against the math core with
Drake's scalars (exact proofs of ``pydrake.symbolic`` identities in rational
arithmetic, ``AutoDiffXd`` derivatives, exact certificates of non-negativity,
dense sampling where a proof is out of reach). Each check returns a
:class:`~drake_grasp.claims.findings.Finding` with one of the verdicts
``holds``, ``holds_with_correction``, ``holds_on_region``, ``fails``,
``unverified``, and the class of the evidence it rests on: ``proof``,
``certificate``, ``counterexample`` or ``numerical``.

Modules: :mod:`.exact` (the rationals the constants stand for),
:mod:`.symbolic` (trigonometric polynomial identities),
:mod:`.algebraic` (rational identities with roots, phases and exponentials),
:mod:`.sos` (certificates on arcs: explicit identities, rounded SOS programs),
:mod:`.certificates` (their rational numbers, checked exactly),
:mod:`.mutants` (the mutation test of every claim), :mod:`.compare` (printed versus
derived), :mod:`.models` (symbols and derivatives of the core's models),
:mod:`.registry` (the ``@claim`` decorator that registers a check with its
claim, and the registry in the paper's order), :mod:`.closed_loop` (the
Jacobian of one control step of the estimator Diagram at converged grasps)
and :mod:`.report` (the run, the Markdown report and the JSON). The claims
themselves, one module per part of the paper, in the report's order:

* :mod:`.sufficiency_claims` — §3.1.1, the metric's gradient and Hessian (Eq 11–15, Fig 2);
* :mod:`.force_closure_claims` — §3.1.2, the force-closure model, metric and Jacobians (Eq 16–19);
* :mod:`.force_closure_gradient_claims` — §3.1.2 and App B, its gradient, minimizers and
  regulator (Eq 20–24, 48–51);
* :mod:`.moment_closure_claims` — §3.1.3, the facet model, its metric and convexity (Eq 25, 26, 29);
* :mod:`.moment_closure_gradient_claims` — §3.1.3, its minimizers and regulator (Eq 27, 28, 30, 31);
* :mod:`.composition_claims` — §3.1.4 and App D, Luce's rule and the switching surface (Eq 32–35, 56–64);
* :mod:`.continuum_claims` — §3.1.4, the continuum of geometric solutions;
* :mod:`.manipulability_claims` — §3.2, the system manipulability (Eq 41, Fig 11);
* :mod:`.admissibility_claims` — App A.1, the classes of admissible controllers;
* :mod:`.force_closure_hessian_claims` — App A.2, Fig 3 and App A's navigation-function
  properties: the planar force-closure Hessian (Eq 44–47).

The command ``drake-grasp convexity`` runs it all.
"""

