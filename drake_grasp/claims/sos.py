"""Sum-of-squares certificates of non-negativity on arcs of angles (Drake ``MathematicalProgram``).

A trigonometric polynomial ``p(theta)`` is non-negative on the arc
``a <= theta <= b`` (``b - a <= 2 pi``) when, in the variables
``(s, c) = (sin theta, cos theta)``,

    p(s, c) = sigma_0 + sigma_1 g + lambda (s^2 + c^2 - 1),
    g = cos(m) c + sin(m) s - cos(h),  m = (a + b)/2,  h = (b - a)/2,

with ``sigma_0``, ``sigma_1`` sums of squares and ``lambda`` any polynomial:
on the circle the last term vanishes and ``g >= 0`` is exactly the arc. A
matrix ``H(theta)`` is positive semi-definite on the arc when
``y^T H(theta) y`` is non-negative there for every ``y`` (the ``y`` are extra
indeterminates, the multipliers are quadratic in them). Several angles, each
on its own arc, take one ``sigma`` and one ``lambda`` per angle.

The program is solved with Clarabel (an open solver shipped with Drake; CSDP
and SCS are the fall-backs). A certificate is accepted when the solver
succeeds, every Gram matrix has eigenvalues above ``-GRAM_TOLERANCE`` and
the identity above holds to ``RESIDUAL_TOLERANCE`` in every coefficient — a
numerical certificate at solver precision, not an exact rational one. Its
Gram matrices, monomial bases and multipliers are kept
(:meth:`SosCertificate.to_dict`) so that :func:`~drake_grasp.claims.certificates.verify`
can check it again with numpy alone.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .certificates import GRAM_TOLERANCE, RESIDUAL_TOLERANCE, verify
from .symbolic import TrigonometricRing, largest_coefficient

#: Significant digits of the numbers of a certificate's data (reports are deterministic).
CERTIFICATE_DIGITS = 12


@dataclass
class SosCertificate:
    """Outcome of :func:`certify_nonnegative`.

    Attributes:
        certified: a certificate was found and verified.
        solver: name of the solver used.
        status: the solver's result.
        residual: largest coefficient of ``p - sum sigma_i g_i - sum lambda_j h_j - sigma_0``.
        min_gram_eigenvalue: smallest eigenvalue over the Gram matrices.
        data: the certificate as numbers (see :mod:`~drake_grasp.claims.certificates`), when found.
    """

    certified: bool
    solver: str
    status: str
    residual: float
    min_gram_eigenvalue: float
    data: dict | None = None

    def to_dict(self, name: str) -> dict:
        """The certificate's data under ``name``, with its residual and smallest Gram eigenvalue as
        recomputed from the (rounded) numbers by :func:`~drake_grasp.claims.certificates.verify`."""
        if self.data is None:
            raise ValueError(f"no certificate data for {name!r} ({self.status})")
        data = {"name": name, "solver": self.solver, **self.data}
        check = verify(data)
        data["residual"] = float(f"{check['residual']:.1e}")
        data["min_gram_eigenvalue"] = float(f"{check['min_gram_eigenvalue']:.1e}")
        return data

    def describe(self) -> str:
        if not self.certified:
            return f"no SOS certificate ({self.solver}: {self.status})"
        return (f"SOS certificate ({self.solver}; identity residual <= {order_of_magnitude(self.residual):.0e}, "
                f"Gram eigenvalues >= -{order_of_magnitude(max(-self.min_gram_eigenvalue, 0.0)):.0e})")


def order_of_magnitude(value: float) -> float:
    """The power of ten at or above ``value`` (at least 1e-12): rounded figures for reports."""
    value = max(abs(float(value)), 1e-12)
    return 10.0 ** math.ceil(math.log10(value) - 1e-12)


def arc_constraint(ring: TrigonometricRing, index: int, low: float, high: float):
    """``g >= 0`` on the circle exactly for angles in ``[low, high]`` (see the module docstring)."""
    if not high - low <= 2.0 * math.pi + 1e-12:
        raise ValueError(f"an arc is at most 2 pi long, got [{low}, {high}]")
    middle, half = 0.5 * (low + high), 0.5 * (high - low)
    return math.cos(middle) * ring.cosines[index] + math.sin(middle) * ring.sines[index] - math.cos(half)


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
        multiplied.append((sigma, g))
    lambdas = []
    for constraint in ring.circle_constraints():
        lam = _free_polynomial(program, multiplier_monomials)
        h = Polynomial(constraint, indeterminates)
        remainder = remainder - lam * h
        lambdas.append((lam, h))
    gram0, basis0 = program.AddSosConstraint(remainder)
    grams.append(gram0)
    outcome = _solve(program)
    if outcome is None:
        return SosCertificate(False, "none", "no SDP solver available", float("inf"), float("-inf"))
    name, result = outcome
    if not result.is_success():
        return SosCertificate(False, name, str(result.get_solution_result()).split(".")[-1],
                              float("inf"), float("-inf"))
    check = polynomial
    for sigma, g in multiplied:
        check = check - result.GetSolution(sigma) * g
    for lam, h in lambdas:
        check = check - result.GetSolution(lam) * h
    q0 = np.asarray(result.GetSolution(gram0), dtype=float)
    monomials = [Polynomial(m.ToExpression(), indeterminates) for m in basis0]
    for i, mi in enumerate(monomials):
        for j, mj in enumerate(monomials):
            if q0[i, j] != 0.0:
                check = check - float(q0[i, j]) * mi * mj
    residual = largest_coefficient(check)
    smallest = min(float(np.linalg.eigvalsh(np.asarray(result.GetSolution(g), dtype=float)).min())
                   for g in grams)
    certified = residual <= RESIDUAL_TOLERANCE and smallest >= -GRAM_TOLERANCE
    status = "verified" if certified else "solution failed verification"
    data = None
    if certified:
        variables = trig_variables + extra
        order = {v.get_id(): i for i, v in enumerate(variables)}
        data = {"variables": [v.get_name() for v in variables],
                "polynomial": _terms(polynomial, order),
                "arcs": [{"constraint": _terms(g, order), "gram": _rounded(result.GetSolution(gram)),
                          "basis": [_exponents(m, order) for m in basis]}
                         for (_, g), gram in zip(multiplied, grams)],
                "circles": [{"constraint": _terms(h, order), "multiplier": _terms(result.GetSolution(lam), order)}
                            for lam, h in lambdas],
                "free": {"gram": _rounded(q0), "basis": [_exponents(m, order) for m in basis0]}}
    return SosCertificate(certified, name, status, residual, smallest, data)


def _significant(value: float) -> float:
    return float(f"{float(value):.{CERTIFICATE_DIGITS}g}")


def _rounded(matrix) -> list:
    return [[_significant(x) for x in row] for row in np.asarray(matrix, dtype=float)]


def _exponents(monomial, order: dict) -> list:
    """A ``symbolic.Monomial`` (or a monomial polynomial / expression) as exponents in ``order``."""
    from pydrake.symbolic import Monomial, Polynomial

    if not isinstance(monomial, Monomial):
        monomial = next(iter(Polynomial(monomial).monomial_to_coefficient_map()))
    exponents = [0] * len(order)
    for variable, power in monomial.get_powers().items():
        exponents[order[variable.get_id()]] = int(power)
    return exponents


def _terms(polynomial, order: dict) -> list:
    """A ``symbolic.Polynomial`` with numeric coefficients as ``[[e_1, ..., e_k, coefficient], ...]``."""
    out = []
    for monomial, coefficient in polynomial.monomial_to_coefficient_map().items():
        value = float(coefficient.Evaluate())
        if value != 0.0:
            out.append(_exponents(monomial, order) + [_significant(value)])
    return sorted(out)
