"""Certificates of non-negativity on arcs of angles: exact identities, and rounded sum-of-squares programs.

A trigonometric polynomial ``p(theta)`` is non-negative on the arc
``a <= theta <= b`` (``b - a <= pi``) when, in the variables
``(s, c) = (sin theta, cos theta)``,

    p(s, c) = sigma_0 + sigma_1 g + lambda (s^2 + c^2 - 1),
    g = u c + v s - w  (rationals with g >= 0 on the arc),

with ``sigma_0``, ``sigma_1`` sums of squares and ``lambda`` any polynomial:
on the circle the last term vanishes and ``g >= 0`` holds on the arc. A
matrix ``H(theta)`` is positive semi-definite on the arc when
``y^T H(theta) y`` is non-negative there for every ``y`` (the ``y`` are extra
indeterminates, the multipliers are quadratic in them). Several angles, each
on its own arc, take one ``sigma`` and one ``lambda`` per angle.

Every certificate is exact (:mod:`~drake_grasp.claims.certificates`): its numbers are rationals and
:func:`~drake_grasp.claims.certificates.verify` checks the identity and the semi-definiteness of the
Gram matrices in exact arithmetic. Two ways make one:

* :func:`identity_certificate`: the identity written out (a polynomial that touches zero on the
  region, such as ``-cos d = 1 * g`` or ``1/2 g (y_0 - y_1)^2``, has no strictly feasible Gram
  matrices to round, and its explicit squares are the proof);
* :func:`certify_nonnegative`: a sum-of-squares program solved with Clarabel (an open solver
  shipped with Drake; SCS is the fall-back), its multipliers rounded to rationals and the free
  Gram matrix projected onto the affine space where the identity holds exactly (Peyrl and
  Parrilo's rounding and projection); it is a certificate only when the projected Gram matrices
  are PSD in exact arithmetic (a strictly feasible solution rounds to one).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from drake_grasp.claims.certificates import gram_polynomial, gram_to_text, polynomial_to_terms, verify
from drake_grasp.claims.certificates import summary as certificate_summary
from drake_grasp.claims.exact import rational
from drake_grasp.claims.symbolic import TrigonometricRing

#: Denominator of the rounding of a solver's numbers (Peyrl-Parrilo).
ROUNDING_DENOMINATOR = 2**30

EXACT_IDENTITY = "exact identity"
ROUNDED_SOS = "rounded SOS (Peyrl-Parrilo)"


@dataclass
class SosCertificate:
    """Outcome of :func:`certify_nonnegative` or :func:`identity_certificate`.

    Attributes:
        certified: an exact certificate was found (:func:`~drake_grasp.claims.certificates.verify`).
        solver: name of the solver used (``"none"`` for an identity written out).
        status: the solver's result, or why no exact certificate came of it.
        data: the certificate (rationals as strings, see :mod:`~drake_grasp.claims.certificates`), when found.
    """

    certified: bool
    solver: str
    status: str
    data: dict | None = None

    def to_dict(self, name: str) -> dict:
        """The certificate's data under ``name``."""
        if self.data is None:
            raise ValueError(f"no certificate data for {name!r} ({self.status})")
        return {"name": name, **self.data}

    def summary(self, name: str) -> dict:
        """Its name and how it checks (:func:`~drake_grasp.claims.certificates.summary`)."""
        return certificate_summary(self.to_dict(name))

    def describe(self) -> str:
        if not self.certified:
            return f"no exact certificate ({self.solver}: {self.status})"
        if self.data["method"] == EXACT_IDENTITY:
            return "exact certificate (the identity with explicit squares, rational, checked exactly)"
        return (f"exact SOS certificate ({self.solver}, rounded to rationals and projected; identity and "
                "Gram matrices checked exactly)")


def order_of_magnitude(value: float) -> float:
    """The power of ten at or above ``value`` (at least 1e-12): rounded figures for reports."""
    value = max(abs(float(value)), 1e-12)
    return 10.0 ** math.ceil(math.log10(value) - 1e-12)


def _exact_cosine(angle_over_pi: Fraction):
    """``(cos, sin)`` of ``pi * angle_over_pi`` when both are rational (multiples of pi/2), else ``None``."""
    quarter = angle_over_pi * 2
    if quarter.denominator != 1:
        return None
    return [(Fraction(1), Fraction(0)), (Fraction(0), Fraction(1)), (Fraction(-1), Fraction(0)),
            (Fraction(0), Fraction(-1))][int(quarter) % 4]


#: Half-widths (as fractions of pi) whose cosine is rational.
_RATIONAL_HALF_COSINES = {Fraction(0): Fraction(1), Fraction(1, 3): Fraction(1, 2), Fraction(1, 2): Fraction(0),
                          Fraction(2, 3): Fraction(-1, 2), Fraction(1): Fraction(-1)}

#: Margin (below the arc's smallest value) of a rational arc constraint that cannot be exact.
ARC_MARGIN = 1e-9


def arc_coefficients(low: float, high: float) -> tuple:
    """Rationals ``(u, v, w)`` with ``g = u cos theta + v sin theta - w >= 0`` on the arc ``[low, high]``.

    When the arc's ends are rational multiples of pi with the middle a multiple of pi/2 and a
    half-width of 0, pi/3, pi/2, 2 pi/3 or pi, ``g >= 0`` is exactly the arc
    (``[pi/2, 3 pi/2]`` gives ``g = -cos theta``). Otherwise ``(u, v)`` is the middle's direction
    rounded to rationals and ``w`` lies :data:`ARC_MARGIN` below the smallest value of
    ``u cos + v sin`` on the arc: ``g >= 0`` on a slightly larger arc.
    """
    if not 0.0 < high - low <= math.pi + 1e-12:
        raise ValueError(f"an arc is longer than 0 and at most pi, got [{low}, {high}]")
    ends = [rational(low / math.pi), rational(high / math.pi)]
    if all(e.denominator <= 12 for e in ends):
        middle, half = (ends[0] + ends[1]) / 2, (ends[1] - ends[0]) / 2
        direction = _exact_cosine(middle)
        if direction is not None and half in _RATIONAL_HALF_COSINES:
            return direction[0], direction[1], _RATIONAL_HALF_COSINES[half]
    middle, half = 0.5 * (low + high), 0.5 * (high - low)
    u = Fraction(math.cos(middle)).limit_denominator(10**6)
    v = Fraction(math.sin(middle)).limit_denominator(10**6)
    smallest = min(float(u) * math.cos(x) + float(v) * math.sin(x) for x in (low, high))
    w = Fraction(math.floor((smallest - ARC_MARGIN) * 10**9), 10**9)
    return u, v, w


def arc_constraint(ring: TrigonometricRing, index: int, low: float, high: float):
    """``g >= 0`` on the arc ``[low, high]`` of the angle ``index``, an expression with rational
    coefficients (:func:`arc_coefficients`)."""
    u, v, w = arc_coefficients(low, high)
    return float(u) * ring.cosines[index] + float(v) * ring.sines[index] - float(w)


def exact_polynomial(expression, ring: TrigonometricRing, extra=()) -> dict:
    """``{exponents: Fraction}`` of a polynomial in the ring's ``(s, c)`` pairs (in the ring's order,
    sine first) and the variables ``extra``, read exactly (:class:`~drake_grasp.claims.algebraic.AlgebraicField`).

    Raises:
        ValueError: when it is not a polynomial with rational coefficients (a root, an undecoded constant).
    """
    from drake_grasp.claims.algebraic import AlgebraicField

    field = AlgebraicField(ring)
    order = [field.index_of(v) for pair in zip(ring.sines, ring.cosines) for v in pair]
    order += [field.index_of(v) for v in extra]
    position = {index: k for k, index in enumerate(order)}
    fraction = field.convert(expression)
    if fraction.denominator != {(): 1} or not field.exactly_polynomial():
        raise ValueError("not a polynomial with rational coefficients")
    out = {}
    for monomial, coefficient in field.reduce(fraction.numerator).items():
        exponents = [0] * len(order)
        for index, power in monomial:
            if index not in position:
                raise ValueError("a variable that is neither an angle nor an indeterminate")
            exponents[position[index]] = power
        out[tuple(exponents)] = Fraction(coefficient)
    return out


def variable_names(ring: TrigonometricRing, extra=()) -> list:
    return [v.get_name() for pair in zip(ring.sines, ring.cosines) for v in pair] + [v.get_name() for v in extra]


def identity_certificate(expression, ring: TrigonometricRing, terms, quadratic_in=()) -> SosCertificate:
    """The exact certificate of ``expression >= 0`` written out: ``p = sum_i (b_i^T Q_i b_i) g_i``.

    Args:
        expression: the polynomial ``p`` (a trigonometric polynomial of the ring's angles and a
            form in ``quadratic_in``), read exactly.
        terms: ``[(g_i, Q_i, b_i)]``: the constraint ``g_i`` (an expression, ``>= 0`` on the
            region), a rational Gram matrix and its basis (monomials as expressions of the
            variables).
        quadratic_in: extra indeterminates.

    The certificate is the identity only if :func:`~drake_grasp.claims.certificates.verify`
    accepts it (``certified`` says so): the squares must add up to ``p`` exactly.
    """
    extra = list(quadratic_in)
    data = {"method": EXACT_IDENTITY, "variables": variable_names(ring, extra)}
    try:
        data["polynomial"] = polynomial_to_terms(exact_polynomial(expression, ring, extra))
        data["constraints"] = [
            {"constraint": polynomial_to_terms(exact_polynomial(g, ring, extra)),
             "gram": gram_to_text([[rational(x) for x in row] for row in gram]),
             "basis": [_single_exponents(exact_polynomial(b, ring, extra)) for b in basis]}
            for g, gram, basis in terms]
    except ValueError as error:
        return SosCertificate(False, "none", str(error))
    data["circles"] = []
    data["free"] = {"gram": [], "basis": []}
    check = verify({"name": "", **data})
    if not check["certified"]:
        return SosCertificate(False, "none", check["reason"])
    return SosCertificate(True, "none", "verified", data)


def _single_exponents(polynomial: dict) -> list:
    if len(polynomial) != 1 or next(iter(polynomial.values())) != 1:
        raise ValueError("a basis element is a monomial")
    return list(next(iter(polynomial)))


def _solve(program):
    """Solve with Clarabel; SCS only when Clarabel has a numerical failure (not an infeasibility).

    Returns ``(solver name, result)`` or ``None`` when no SDP solver is available.
    """
    import logging

    from pydrake.solvers import ClarabelSolver, ScsSolver, SolutionResult

    logger = logging.getLogger("drake")
    level = logger.level
    logger.setLevel(logging.ERROR)
    try:
        outcome = None
        for solver in (ClarabelSolver(), ScsSolver()):
            if not (solver.available() and solver.enabled()):
                continue
            result = solver.Solve(program)
            outcome = (solver.solver_id().name(), result)
            if result.is_success() or result.get_solution_result() in (
                    SolutionResult.kInfeasibleConstraints, SolutionResult.kInfeasibleOrUnbounded,
                    SolutionResult.kDualInfeasible):
                break
        return outcome
    finally:
        logger.setLevel(level)


def _free_polynomial(program, monomials):
    """A polynomial with one new decision variable per monomial."""
    from pydrake.symbolic import Expression, Polynomial

    coefficients = program.NewContinuousVariables(len(monomials), "lambda")
    return Polynomial({m: Expression(c) for m, c in zip(monomials, coefficients)})


def certify_nonnegative(expression, ring: TrigonometricRing, arcs: dict, quadratic_in=(),
                        trigonometric_degree: int = 1) -> SosCertificate:
    """Certify ``expression >= 0`` for the ring's angles on ``arcs`` (and all ``quadratic_in``).

    Args:
        expression: a trigonometric polynomial of the ring's angles (and,
            if given, a quadratic form in the variables ``quadratic_in``).
        ring: the angles' (s, c) variables.
        arcs: ``{angle index: (low, high)}``; angles not listed range over the
            whole circle.
        quadratic_in: extra indeterminates ``y`` (matrix semi-definiteness
            through ``y^T H y``); the multipliers are then quadratic forms in ``y``.
        trigonometric_degree: degree in (s, c) of the monomials of the
            multipliers' Gram bases (the circle multipliers get twice it).
    """
    from pydrake.solvers import MathematicalProgram
    from pydrake.symbolic import MonomialBasis, Polynomial, Variables

    try:
        exact = exact_polynomial(expression, ring, quadratic_in)
    except ValueError as error:
        return SosCertificate(False, "none", str(error))
    polynomial = ring.reduce(expression)
    trig_variables = [v for pair in zip(ring.sines, ring.cosines) for v in pair]
    extra = list(quadratic_in)
    free = {v.get_id() for v in polynomial.indeterminates()}
    allowed = {v.get_id() for v in trig_variables + extra}
    if free - allowed:
        raise ValueError("the expression has free variables that are neither angles nor indeterminates")
    indeterminates = Variables(trig_variables + extra)
    polynomial = Polynomial(polynomial.ToExpression(), indeterminates)
    program = MathematicalProgram()
    program.AddIndeterminates(np.array(trig_variables + extra, dtype=object))
    trig_basis = list(MonomialBasis(Variables(trig_variables), trigonometric_degree))
    circle_degree = max(2 * trigonometric_degree, polynomial.TotalDegree() - (2 if extra else 0))
    trig_multiplier = list(MonomialBasis(Variables(trig_variables), circle_degree))
    if extra:
        linear = [m for m in MonomialBasis(Variables(extra), 1) if m.total_degree() == 1]
        quadratic = [m for m in MonomialBasis(Variables(extra), 2) if m.total_degree() == 2]
        basis = np.array([m * y for m in trig_basis for y in linear], dtype=object)
        multiplier_monomials = [m * y for m in trig_multiplier for y in quadratic]
    else:
        basis = np.array(trig_basis, dtype=object)
        multiplier_monomials = trig_multiplier
    remainder = polynomial
    grams, multiplied = [], []
    for index, (low, high) in arcs.items():
        sigma, gram = program.NewSosPolynomial(basis)
        g = Polynomial(arc_constraint(ring, index, low, high), indeterminates)
        remainder = remainder - sigma * g
        grams.append(gram)
        multiplied.append((index, g))
    lambdas = []
    for constraint in ring.circle_constraints():
        lam = _free_polynomial(program, multiplier_monomials)
        h = Polynomial(constraint, indeterminates)
        remainder = remainder - lam * h
        lambdas.append((lam, h))
    gram0, basis0 = program.AddSosConstraint(remainder)
    outcome = _solve(program)
    if outcome is None:
        return SosCertificate(False, "none", "no SDP solver available")
    name, result = outcome
    if not result.is_success():
        return SosCertificate(False, name, str(result.get_solution_result()).split(".")[-1])
    variables = trig_variables + extra
    order = {v.get_id(): i for i, v in enumerate(variables)}
    # Peyrl-Parrilo: round the multipliers, compute the remainder exactly, project the free Gram matrix.
    constraints, remainder_exact = [], dict(exact)
    for (index, (low, high)), gram in zip(arcs.items(), grams):
        u, v, w = arc_coefficients(low, high)
        size = len(variables)
        g = {}
        for key, value in ((_unit(size, 2 * index + 1), u), (_unit(size, 2 * index), v), ((0,) * size, -w)):
            if value != 0:
                g[key] = value
        q = _round_symmetric(result.GetSolution(gram))
        b = [_exponents(m, order) for m in basis]
        constraints.append({"constraint": polynomial_to_terms(g), "gram": gram_to_text(q), "basis": b})
        remainder_exact = _subtract_product(remainder_exact, gram_polynomial(q, b), g)
    circles = []
    for lam, h in lambdas:
        multiplier = {tuple(_exponents(m, order)): _round(float(c.Evaluate()))
                      for m, c in result.GetSolution(lam).monomial_to_coefficient_map().items()}
        multiplier = {k: v for k, v in multiplier.items() if v != 0}
        h_exact = {tuple(_exponents(m, order)): rational(float(c.Evaluate()))
                   for m, c in h.monomial_to_coefficient_map().items()}
        circles.append({"constraint": polynomial_to_terms(h_exact), "multiplier": polynomial_to_terms(multiplier)})
        remainder_exact = _subtract_product(remainder_exact, multiplier, h_exact)
    b0 = [_exponents(m, order) for m in basis0]
    q0 = _project(_round_symmetric(result.GetSolution(gram0)), b0, remainder_exact)
    if q0 is None:
        return SosCertificate(False, name, "the rounded remainder has a monomial outside the free Gram basis")
    data = {"method": ROUNDED_SOS, "variables": [v.get_name() for v in variables],
            "polynomial": polynomial_to_terms(exact), "constraints": constraints, "circles": circles,
            "free": {"gram": gram_to_text(q0), "basis": b0}}
    check = verify({"name": "", **data})
    if not check["certified"]:
        return SosCertificate(False, name, f"no exact certificate after rounding: {check['reason']}")
    return SosCertificate(True, name, "verified", data)


def _unit(size: int, index: int) -> tuple:
    return tuple(1 if i == index else 0 for i in range(size))


def _round(value: float) -> Fraction:
    return Fraction(round(float(value) * ROUNDING_DENOMINATOR), ROUNDING_DENOMINATOR)


def _round_symmetric(matrix) -> list:
    """A solver's Gram matrix rounded to rationals, symmetric (the upper triangle mirrored)."""
    matrix = np.asarray(matrix, dtype=float)
    n = matrix.shape[0]
    out = [[Fraction(0)] * n for _ in range(n)]
    for i in range(n):
        for j in range(i, n):
            out[i][j] = out[j][i] = _round(0.5 * (matrix[i, j] + matrix[j, i]))
    return out


def _subtract_product(p: dict, a: dict, b: dict) -> dict:
    out = dict(p)
    for ka, va in a.items():
        for kb, vb in b.items():
            key = tuple(x + y for x, y in zip(ka, kb))
            out[key] = out.get(key, Fraction(0)) - va * vb
    return {k: v for k, v in out.items() if v != 0}


def _project(gram: list, basis: list, target: dict):
    """The orthogonal projection of ``gram`` onto ``{Q : b^T Q b = target}`` (exact; ``None`` when
    ``target`` has a monomial that no pair of the basis makes). The constraints are one per
    monomial, on disjoint sets of entries: each set is shifted by the same amount."""
    classes: dict = {}
    for i, mi in enumerate(basis):
        for j, mj in enumerate(basis):
            classes.setdefault(tuple(a + b for a, b in zip(mi, mj)), []).append((i, j))
    if set(target) - set(classes):
        return None
    out = [list(row) for row in gram]
    for monomial, entries in classes.items():
        shift = (target.get(monomial, Fraction(0)) - sum(out[i][j] for i, j in entries)) / len(entries)
        for i, j in entries:
            out[i][j] += shift
    return out


def _exponents(monomial, order: dict) -> list:
    """A ``symbolic.Monomial`` (or a monomial polynomial / expression) as exponents in ``order``."""
    from pydrake.symbolic import Monomial, Polynomial

    if not isinstance(monomial, Monomial):
        monomial = next(iter(Polynomial(monomial).monomial_to_coefficient_map()))
    exponents = [0] * len(order)
    for variable, power in monomial.get_powers().items():
        exponents[order[variable.get_id()]] = int(power)
    return exponents
