"""Mutation tests of the claims: for every claim, wrong versions of the code it is about that its check must catch.

A :class:`Mutant` changes one thing — a sign, a factor, a dropped term, the
paper's misprint itself — either in a function of the math core (``target``,
``"module.function"`` or ``"module.Class.method"``, replaced by
``make(original)`` in every module of the package that holds it, for the
duration of one check, with fresh caches: :func:`patched`) or in the claim's printed encoding
(``target`` ``None``: the check runs on ``make(claim.printed)``). Nothing is
written: the working tree is never touched.

A mutant is *caught* when the check's outcome differs from the check of the
unchanged code: another verdict or another evidence class (a ``proof`` that
becomes ``numerical`` is caught: the wrong code is no longer proved right),
or the check raises. :func:`mutation_run` runs them and scores each claim
(caught / mutants) and all of them; :data:`MUTANTS` has at least one mutant
per registered claim (a test keeps the score at 100 %).

``python analysis/claims_mutants.py`` prints the score per claim and overall.
"""

from __future__ import annotations

import contextlib
import dataclasses
import functools
import importlib
import sys
from dataclasses import dataclass
from typing import Callable

import numpy as np

from drake_grasp.claims.registry import all_claims

PACKAGE = "drake_grasp"


@dataclass(frozen=True)
class Mutant:
    """One wrong version of the code a claim is about.

    Attributes:
        claim: the claim's id.
        name: what is changed, in one line.
        target: the core function replaced (``"module.function"``), or ``None`` for the claim's
            printed encoding.
        make: ``make(original) -> replacement``.
    """

    claim: str
    name: str
    target: str | None
    make: Callable


@dataclass
class MutantOutcome:
    """The check of a claim with one mutant in place.

    Attributes:
        mutant: the mutant.
        caught: the outcome differs from the unchanged code's (or the check raised).
        reference: ``(verdict, evidence class)`` of the unchanged code.
        outcome: ``(verdict, evidence class)`` with the mutant, or ``None`` when the check raised.
        error: the exception's first line, when it raised.
    """

    mutant: Mutant
    caught: bool
    reference: tuple
    outcome: tuple | None
    error: str | None = None

    def to_dict(self) -> dict:
        data = {"claim": self.mutant.claim, "mutant": self.mutant.name, "target": self.mutant.target or "printed",
                "caught": self.caught, "reference": list(self.reference)}
        if self.outcome is not None:
            data["outcome"] = list(self.outcome)
        if self.error is not None:
            data["error"] = self.error
        return data


def _resolve(target: str):
    """``(owner, attribute name, original)`` of ``"module.function"`` or ``"module.Class.method"``."""
    parts = target.split(".")
    for split in range(len(parts) - 1, 0, -1):
        try:
            owner = importlib.import_module(".".join(parts[:split]))
        except ImportError:
            continue
        for name in parts[split:-1]:
            owner = getattr(owner, name)
        return owner, parts[-1], getattr(owner, parts[-1])
    raise ValueError(f"no such function {target!r}")


def _cached_functions() -> dict:
    """``{id: wrapper}`` of the ``functools`` caches held by the package's modules."""
    found = {}
    for name, module in list(sys.modules.items()):
        if not name.startswith(PACKAGE) or module is None:
            continue
        for value in list(vars(module).values()):
            if callable(getattr(value, "cache_clear", None)) and callable(getattr(value, "__wrapped__", None)):
                found[id(value)] = value
    return found


@contextlib.contextmanager
def isolated_caches():
    """Fresh, empty ``functools`` caches for the package's cached functions while the context runs
    (a result of the unchanged code must not answer for a mutant, nor the mutant's for the code);
    on exit the original caches, with their entries, are back in every module."""
    wrappers = _cached_functions()
    fresh = {key: functools.lru_cache(maxsize=wrapper.cache_parameters()["maxsize"])(wrapper.__wrapped__)
             for key, wrapper in wrappers.items()}
    places = []
    for name, module in list(sys.modules.items()):
        if not name.startswith(PACKAGE) or module is None:
            continue
        for attribute, value in list(vars(module).items()):
            if id(value) in wrappers and value is wrappers[id(value)]:
                places.append((module, attribute, value))
    try:
        for module, attribute, value in places:
            setattr(module, attribute, fresh[id(value)])
        yield
    finally:
        for module, attribute, value in places:
            setattr(module, attribute, value)


@contextlib.contextmanager
def patched(target: str, replacement):
    """Replace the function ``target`` by ``replacement`` in every module of the package that holds
    it (and on its class, for a method), restoring every one on exit; the package's caches are fresh
    inside (:func:`isolated_caches`) and intact after."""
    owner, attribute, original = _resolve(target)
    places = [(owner, attribute)]
    for name, module in list(sys.modules.items()):
        if not name.startswith(PACKAGE) or module is None or module is owner:
            continue
        for key, value in list(vars(module).items()):
            if value is original:
                places.append((module, key))
    with isolated_caches():
        try:
            for place, key in places:
                setattr(place, key, replacement)
            yield original
        finally:
            for place, key in places:
                setattr(place, key, original)


def outcome_of(finding) -> tuple:
    return finding.verdict, finding.evidence_class


def run_mutant(mutant: Mutant, reference: tuple | None = None, claims: dict | None = None) -> MutantOutcome:
    """Check ``mutant.claim`` with the mutant in place.

    Args:
        mutant: the mutant.
        reference: ``(verdict, evidence class)`` of the unchanged code (checked here when ``None``).
        claims: ``{id: Claim}`` (the registry's, when ``None``).
    """
    claims = claims or {c.id: c for c in all_claims()}
    claim = claims[mutant.claim]
    if reference is None:
        reference = outcome_of(claim.run())
    reference = tuple(reference)
    try:
        if mutant.target is None:  # the code is unchanged: its caches stay valid
            finding = claim.run(printed=mutant.make(claim.printed))
        else:
            replacement = mutant.make(_resolve(mutant.target)[2])
            with patched(mutant.target, replacement):
                finding = claim.run()
    except Exception as error:  # a check that breaks on wrong code has caught it
        return MutantOutcome(mutant, True, reference, None, f"{type(error).__name__}: {str(error).splitlines()[0][:120]}"
                             if str(error) else type(error).__name__)
    outcome = outcome_of(finding)
    return MutantOutcome(mutant, outcome != reference, reference, outcome)


def mutation_run(mutants=None, references: dict | None = None, claim_ids=None) -> dict:
    """Run ``mutants`` (default :data:`MUTANTS`, those of ``claim_ids`` if given).

    Args:
        references: ``{claim id: (verdict, evidence class)}`` of the unchanged code (e.g. from the
            committed ``claims.json``); a claim missing there is checked once unchanged.

    Returns ``{"outcomes": [MutantOutcome], "per_claim": {id: (caught, total)}, "caught", "total",
    "score"}``; the score is caught / total (1.0 when every mutant is caught).
    """
    mutants = list(MUTANTS if mutants is None else mutants)
    if claim_ids is not None:
        wanted = set(claim_ids)
        mutants = [m for m in mutants if m.claim in wanted]
    claims = {c.id: c for c in all_claims()}
    references = dict(references or {})
    outcomes = []
    for mutant in mutants:
        if mutant.claim not in references:
            references[mutant.claim] = outcome_of(claims[mutant.claim].run())
        outcomes.append(run_mutant(mutant, references[mutant.claim], claims))
    per_claim: dict = {}
    for outcome in outcomes:
        caught, total = per_claim.get(outcome.mutant.claim, (0, 0))
        per_claim[outcome.mutant.claim] = (caught + int(outcome.caught), total + 1)
    caught = sum(int(o.caught) for o in outcomes)
    return {"outcomes": outcomes, "per_claim": per_claim, "caught": caught, "total": len(outcomes),
            "score": caught / len(outcomes) if outcomes else 1.0}


def references_from_json(entries) -> dict:
    """``{claim id: (verdict, evidence class)}`` from the entries of a ``claims.json``."""
    return {e["id"]: (e["verdict"], e.get("evidence_class")) for e in entries}


# ----------------------------------------------------------------------------
# Ways to break a function.


def _first_field(value, change):
    """``value`` with ``change`` applied to its first number array (a dataclass's first field, a
    tuple's first element, or the value itself)."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        first = dataclasses.fields(value)[0].name
        return dataclasses.replace(value, **{first: change(getattr(value, first))})
    if isinstance(value, tuple):
        return (change(value[0]),) + tuple(value[1:])
    if isinstance(value, list):
        return [change(value[0])] + list(value[1:])
    return change(value)


def scaled(factor: float) -> Callable:
    """``make``: the function's (first) result times ``factor`` (a factor, or a sign for -1)."""
    def make(original):
        def mutant(*args, **kwargs):
            return _first_field(original(*args, **kwargs), lambda x: np.asarray(x) * factor
                                if isinstance(x, np.ndarray) else x * factor)
        return mutant
    return make


def shifted(offset: float) -> Callable:
    """``make``: the function's (first) result plus ``offset`` (a dropped or added constant term)."""
    def make(original):
        def mutant(*args, **kwargs):
            return _first_field(original(*args, **kwargs), lambda x: x + offset)
        return mutant
    return make


def field_scaled(field: str, factor: float) -> Callable:
    """``make``: the field ``field`` of the function's dataclass result times ``factor``."""
    def make(original):
        def mutant(*args, **kwargs):
            value = original(*args, **kwargs)
            return dataclasses.replace(value, **{field: np.asarray(getattr(value, field)) * factor})
        return mutant
    return make


def component_scaled(index: int, factor: float, field: str | None = None) -> Callable:
    """``make``: the component ``index`` (last axis) of the (first) result, or of ``field``, times ``factor``."""
    def change(x):
        x = np.array(x, copy=True)
        x[..., index] = x[..., index] * factor
        return x

    def make(original):
        def mutant(*args, **kwargs):
            value = original(*args, **kwargs)
            if field is not None:
                return dataclasses.replace(value, **{field: change(getattr(value, field))})
            return _first_field(value, change)
        return mutant
    return make


def printed_scaled(factor: float) -> Callable:
    """``make`` for a printed encoding: its (first) result times ``factor``."""
    return scaled(factor)


def printed_negated_predicate(printed):
    """``make`` for a printed predicate: its negation."""
    def mutant(*args, **kwargs):
        return not printed(*args, **kwargs)
    return mutant


# ----------------------------------------------------------------------------
# Mutants of named code.


def unsigned_floor(original):
    """``signed_floor`` with the sign dropped below the floor: ``max(floor, d)`` for ``|d| < floor``
    (the paper's printed floor, which the correction of Eq 22 is about)."""
    from drake_grasp.base.scalar import try_float_values

    def mutant(delta, floor):
        array = np.asarray(delta)
        if array.dtype != object:
            return np.where(np.abs(array) < floor, floor, array)
        values = try_float_values(array)
        if values is None:
            return array
        out = array.copy()
        out[np.abs(values) < floor] = floor
        return out
    return mutant


def quadratic_without_square(original):
    """Eq 51 as printed: ``a (psi - psi*) + eps*`` (the square dropped) in ``quadratic_regulator_value``."""
    from drake_grasp.base.scalar import signed_floor

    def mutant(offset, excess, delta, minimum, floor=1e-6):
        ratio = offset / signed_floor(delta, floor)
        return minimum + excess * ratio / signed_floor(delta, floor)
    return mutant


def squared(original):
    """The function's result squared (a metric that is no longer a sinusoid along a coordinate)."""
    def mutant(*args, **kwargs):
        value = original(*args, **kwargs)
        return value * value
    return mutant


def element_scaled(index: int, factor: float) -> Callable:
    """``make``: the element ``index`` of the function's tuple result times ``factor``."""
    def make(original):
        def mutant(*args, **kwargs):
            value = list(original(*args, **kwargs))
            value[index] = np.asarray(value[index]) * factor
            return tuple(value)
        return mutant
    return make


def field_shifted(field: str, offset: float) -> Callable:
    """``make``: the field ``field`` of the function's dataclass result plus ``offset``."""
    def make(original):
        def mutant(*args, **kwargs):
            value = original(*args, **kwargs)
            return dataclasses.replace(value, **{field: np.asarray(getattr(value, field)) + offset})
        return mutant
    return make


def first_contact_moment_doubled(original):
    """``facet_wrench`` with the first contact's moment (the last component of its wrench) doubled."""
    def mutant(*args, **kwargs):
        w, G = original(*args, **kwargs)
        w = np.array(w, copy=True)
        w[..., 0, -1] = 2.0 * w[..., 0, -1]
        return w, G
    return mutant


def target_beyond(original):
    """``sinusoid_regulator`` with the minimizer on the wrong side: ``x* = x + delta`` (a sign)."""
    def mutant(*args, **kwargs):
        gradient, target, delta, excess = original(*args, **kwargs)
        return gradient, target + 2.0 * delta, delta, excess
    return mutant


def hessian_with_ridge(original):
    """``sufficiency_hessian`` plus ``I / 100``: an added term that makes it positive definite."""
    def mutant(G, H, rho):
        value = original(G, H, rho)
        shape = np.shape(value)
        size = int(np.prod(shape[-2:])) if len(shape) >= 4 else shape[-1]
        return value + 0.01 * np.eye(size).reshape(shape[len(shape) // 2:] * 2 if len(shape) >= 4 else (size, size))
    return mutant


def gradient_plus_residual_norm(original):
    """``sufficiency_gradient`` plus ``|rho|^2`` in every coordinate (an added term, zero only where
    the residual vanishes)."""
    def mutant(G, rho):
        value = original(G, rho)
        rho = np.asarray(rho)
        return value + sum(rho[..., i] * rho[..., i] for i in range(rho.shape[-1]))[..., None, None]
    return mutant


def gradients_dropped(original):
    """``value_and_gradient`` of a manipulability field with its gradient dropped (zero)."""
    def mutant(*args, **kwargs):
        value, *gradients = original(*args, **kwargs)
        return (value, *[0.0 * np.asarray(g) for g in gradients])
    return mutant


def square_root_of(original):
    """The function's result under a square root (no longer a polynomial)."""
    def mutant(*args, **kwargs):
        return np.sqrt(original(*args, **kwargs))
    return mutant


def phi_hat_reversed(original):
    """Fig 5's frame with ``phi_hat`` reversed (a sign)."""
    def mutant(theta0, phi0):
        f, theta_hat, phi_hat = original(theta0, phi0)
        return f, theta_hat, -1.0 * phi_hat
    return mutant


def printed_component_negated(index: int) -> Callable:
    """``make`` for a printed encoding with a tuple result: the element ``index`` negated."""
    def make(printed):
        def mutant(*args, **kwargs):
            value = list(printed(*args, **kwargs))
            value[index] = -1.0 * value[index]
            return tuple(value)
        return mutant
    return make


def printed_last_minor_dropped(printed):
    """Sylvester's test without its last leading minor (``D_1 .. D_(n-1)`` only)."""
    def mutant(H):
        H = np.asarray(H)
        return printed(H[:-1, :-1]) if H.shape[0] > 1 else printed(H)
    return mutant


def printed_negated(printed):
    """A printed predicate negated."""
    return printed_negated_predicate(printed)


SCALAR = "drake_grasp.base.scalar"
SUFFICIENCY = "drake_grasp.model.sufficiency"
WRENCH = "drake_grasp.base.wrench"
REGULATORS = "drake_grasp.model.regulators"
BEHAVIOURS = "drake_grasp.model.behaviours"
COMPOSITION = "drake_grasp.model.composition"
HESSIAN = f"{SUFFICIENCY}.sufficiency_hessian"

M = Mutant

#: The mutants, at least one per claim (in the registry's order).
MUTANTS: tuple = (
    M("eq11-12-gradient", "Eq 11's factor -2/n halved", f"{SUFFICIENCY}.sufficiency_gradient", scaled(0.5)),
    M("eq13-14-hessian-entries", "the Hessian doubled", HESSIAN, scaled(2.0)),
    M("eq15-split", "the Hessian's sign", HESSIAN, scaled(-1.0)),
    M("eq15-gram-psd", "the Hessian doubled", HESSIAN, scaled(2.0)),
    M("fig2-square-attractors", "the exact wrench's moment dropped", f"{WRENCH}.exact_wrench",
      component_scaled(2, 0.0, "w")),
    M("eq16-first-harmonic", "the sign of the first-harmonic f_y", f"{WRENCH}.first_harmonic_wrench",
      component_scaled(1, -1.0, "w")),
    M("eq17-fc-metric", "eps_S times 3/2", f"{SUFFICIENCY}.sufficiency", scaled(1.5)),
    M("eq17-fc-metric", "the first-harmonic wrench times 1 + 1e-10 (sin^2 + cos^2 = 1 + 1e-10)",
      f"{WRENCH}.first_harmonic_wrench", field_scaled("w", 1.0 + 1e-10)),
    M("eq18-19-jacobians", "the sign of Eq 18-19's columns", f"{WRENCH}.first_harmonic_wrench",
      field_scaled("G", -1.0)),
    M("eq20-gradient", "eps_S times 3/2", f"{SUFFICIENCY}.sufficiency", scaled(1.5)),
    M("eq20-phase", "the sign of A_theta", f"{BEHAVIOURS}.force_closure_coefficients", scaled(-1.0)),
    M("eq20-unimodal", "eps_S squared (not a sinusoid along a coordinate)", f"{SUFFICIENCY}.sufficiency", squared),
    M("eq21-minimizer", "the minimizer on the wrong side (x* = x + delta)", f"{REGULATORS}.sinusoid_regulator",
      target_beyond),
    M("eq22-regulator", "signed_floor drops the sign below the floor", f"{SCALAR}.signed_floor", unsigned_floor),
    M("eq22-regulator", "Eq 22's factor 2 halved", f"{REGULATORS}.quadratic_regulator_gradient", scaled(0.5)),
    M("eq22-floor", "signed_floor drops the sign below the floor (the printed max(eps, d))",
      f"{SCALAR}.signed_floor", unsigned_floor),
    M("eq23-phi-gradient", "eps_S times 3/2", f"{SUFFICIENCY}.sufficiency", scaled(1.5)),
    M("eq24-phi-regulator", "the minimizer on the wrong side (x* = x + delta)", f"{REGULATORS}.sinusoid_regulator",
      target_beyond),
    M("eq48-50-coefficients", "the sign of b = -2 a theta_k*", None, printed_component_negated(1)),
    M("eq51-quadratic", "the printed misprint: the square dropped", f"{REGULATORS}.quadratic_regulator_value",
      quadratic_without_square),
    M("eq25-facet-model", "the facet wrench times 5/4", f"{WRENCH}.facet_wrench", scaled(1.25)),
    M("eq25-g-rtheta", "the facet wrench times 5/4", f"{WRENCH}.facet_wrench", scaled(1.25)),
    M("eq29-g-rphi", "the sign of G_r", f"{WRENCH}.facet_wrench", element_scaled(1, -1.0)),
    M("eq26-mc-metric", "eps_S times 3/2", f"{SUFFICIENCY}.sufficiency", scaled(1.5)),
    M("mc-hessian-gram", "the Hessian doubled", HESSIAN, scaled(2.0)),
    M("mc-globally-convex", "the sign of eps_S", f"{SUFFICIENCY}.sufficiency", scaled(-1.0)),
    M("mc-positive-definite", "a ridge I/100 added to the Hessian", HESSIAN, hessian_with_ridge),
    M("mc-theta-not-convex", "the facet model's moment dropped", f"{WRENCH}.facet_model_wrench",
      component_scaled(2, 0.0, "w")),
    M("eq27-r-theta-star", "the facet minimizers times 3/2", f"{BEHAVIOURS}.facet_minimizers", scaled(1.5)),
    M("eq27-theta-star", "the MC target shifted by 0.05 rad", f"{BEHAVIOURS}.moment_closure",
      field_shifted("target", 0.05)),
    M("eq30-r-phi-star", "the facet minimizers times 3/2", f"{BEHAVIOURS}.facet_minimizers", scaled(1.5)),
    M("eq30-phi-star", "Fig 5's phi_hat reversed", "drake_grasp.claims.moment_closure_claims.fig5_frame",
      phi_hat_reversed),
    M("eq28-regulator", "the sign of the MC regulator", f"{BEHAVIOURS}.moment_closure",
      field_scaled("gradient", -1.0)),
    M("eq31-regulator", "the sign of the metric quadratic regulator",
      f"{REGULATORS}.metric_quadratic_regulator_gradient", scaled(-1.0)),
    M("eq32-35-luce", "the logistic's slope doubled", f"{SCALAR}.logistic", lambda original: lambda x: original(2.0 * x)),
    M("appD-boundary", "the activations halved", f"{COMPOSITION}.LuceComposition.activations", scaled(0.5)),
    M("eq56-57-intercepts", "the Luce coefficients times 3/2", f"{COMPOSITION}.LuceParameters.coefficients",
      scaled(1.5)),
    M("eq58-sigma", "the logistic's slope doubled", f"{SCALAR}.logistic", lambda original: lambda x: original(2.0 * x)),
    M("eq59-63-derivatives", "the logistic's slope doubled", f"{SCALAR}.logistic",
      lambda original: lambda x: original(2.0 * x)),
    M("appD-gradient-norm", "the logistic's slope doubled", f"{SCALAR}.logistic",
      lambda original: lambda x: original(2.0 * x)),
    M("eq64-sigma-boundary", "the logistic's slope doubled", f"{SCALAR}.logistic",
      lambda original: lambda x: original(2.0 * x)),
    M("appD-coefficients", "the logistic's slope doubled", f"{SCALAR}.logistic",
      lambda original: lambda x: original(2.0 * x)),
    M("published-boundary", "the Luce coefficients times 3/2", f"{COMPOSITION}.LuceParameters.coefficients",
      scaled(1.5)),
    M("sec314-continuum", "the first contact's moment doubled", f"{WRENCH}.facet_wrench",
      first_contact_moment_doubled),
    M("sec32-msys-sum", "M_sys = 3/2 sum_i m_i", None, printed_scaled(1.5)),
    M("sec32-sum-convex", "the printed rule negated", None, printed_negated),
    M("sec32-convex-fields", "the fields' gradients dropped",
      "drake_grasp.hand.manipulability.MaxManipulabilityModel.value_and_gradient", gradients_dropped),
    M("fig13-registration", "the printed registration predicate negated", None, printed_negated),
    M("thmA1-sylvester", "Sylvester's test without its last minor", None, printed_last_minor_dropped),
    M("A1-closure", "the printed closure rule negated", None, printed_negated),
    M("A1-fc-laplacian", "eps_S squared", f"{SUFFICIENCY}.sufficiency", squared),
    M("A2-planar-model", "the sign of the first-harmonic f_y", f"{WRENCH}.first_harmonic_wrench",
      component_scaled(1, -1.0, "w")),
    M("A2-diagonal", "the sign of the residual", f"{SUFFICIENCY}.residual", scaled(-1.0)),
    M("A2-off-diagonal", "the Hessian doubled", HESSIAN, scaled(2.0)),
    M("eq45-hessian", "the printed misprint: the Hessian doubled (the factor 1/2 dropped)", HESSIAN, scaled(2.0)),
    M("eq46-condition", "the Hessian's sign", HESSIAN, scaled(-1.0)),
    M("eq47-determinant", "a ridge I/100 added to the Hessian", HESSIAN, hessian_with_ridge),
    M("A2-determinant-zero", "a ridge I/100 added to the Hessian", HESSIAN, hessian_with_ridge),
    M("A2-psd-interval", "the Hessian's sign", HESSIAN, scaled(-1.0)),
    M("A2-single-positive-eigenvalue", "a ridge I/100 added to the Hessian", HESSIAN, hessian_with_ridge),
    M("fig3-convex-interval", "the sign of eps_S", f"{SUFFICIENCY}.sufficiency", scaled(-1.0)),
    M("sec312-fc-convex-region", "the Hessian's sign", HESSIAN, scaled(-1.0)),
    M("rk-analytic", "eps_S under a square root", f"{SUFFICIENCY}.sufficiency", square_root_of),
    M("rk-polar", "|rho|^2 added to the gradient", f"{SUFFICIENCY}.sufficiency_gradient", gradient_plus_residual_norm),
    M("rk-morse", "a ridge I/100 added to the Hessian", HESSIAN, hessian_with_ridge),
)
