"""Symbolic tools of the claims analysis: trigonometric polynomials and identities.

The paper's metrics are trigonometric polynomials of the contact angles (Eq 16
and Eq 25 are built of ``cos``/``sin``). ``pydrake.symbolic.Expand`` does not
know ``c^2 + s^2 = 1``, so an identity such as ``Eq 20 == d eps / d theta_k``
is proved here in three steps:

1. ``Substitute(e, {theta: SinCos(s, c)})`` replaces every ``sin``/``cos`` of
   an angle (sums of angles expanded) by fresh indeterminates ``(s, c)``;
2. ``Expand`` to a polynomial;
3. reduction modulo the ideal ``s^2 + c^2 - 1`` of every angle: each ``s^k``
   becomes ``s^(k mod 2) (1 - c^2)^(k div 2)``. The result ``a(c) + s b(c)``
   (per angle) is a canonical form: it vanishes on the circle iff it is the
   zero polynomial. An identity holds iff the reduced difference is zero.

:func:`prove_identity` decides an identity in exact rational arithmetic (the
constants of the expressions read as rationals: :mod:`.exact`), with no
tolerance; :meth:`TrigonometricRing.reduce` (Drake's ``Expand``, float
coefficients) serves the sum-of-squares programs of :mod:`.sos`.

Expressions that are not trigonometric polynomials (``atan2``, ``sqrt``,
``tanh``) raise :class:`NotPolynomial`; the caller then compares by
evaluation at random points, which is weaker evidence and labelled so.

:class:`Symbols` describes the free symbols of a check (angles and real
parameters, with their shapes and sampling ranges): it makes numpy object
arrays of ``Expression`` for the symbolic path and float arrays for the
sampled path, so one printed formula (written with ``np.cos``, ...) serves
both.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

class NotPolynomial(ValueError):
    """The expression is not a trigonometric polynomial of the declared angles."""


def _symbolic():
    from pydrake import symbolic

    return symbolic


def expression_array(values):
    """An object array of ``Expression`` (floats and variables promoted)."""
    symbolic = _symbolic()
    array = np.asarray(values, dtype=object)
    out = np.empty(array.shape, dtype=object)
    for index, item in np.ndenumerate(array):
        out[index] = item if isinstance(item, symbolic.Expression) else symbolic.Expression(item)
    return out


#: Largest expression tree :func:`require_trigonometric_polynomial` walks.
NODE_BUDGET = 200_000


def require_trigonometric_polynomial(expression) -> None:
    """Raise :class:`NotPolynomial` unless ``expression`` is built of constants, variables,
    ``+``, ``*``, division by constants, non-negative integer powers, ``sin`` and ``cos``."""
    symbolic = _symbolic()
    kinds = symbolic.ExpressionKind
    allowed_leaves = (kinds.Constant, kinds.Var)
    stack = [expression]
    visited = 0
    while stack:
        item = stack.pop()
        if not isinstance(item, symbolic.Expression):
            continue  # a float argument
        visited += 1
        if visited > NODE_BUDGET:
            raise NotPolynomial("expression too large to inspect")
        kind = item.get_kind()
        if kind in allowed_leaves:
            continue
        _, arguments = item.Unapply()
        if kind in (kinds.Add, kinds.Mul, kinds.Sin, kinds.Cos):
            stack.extend(arguments)
        elif kind == kinds.Pow:
            base, exponent = arguments
            value = exponent if not isinstance(exponent, symbolic.Expression) else (
                exponent.Evaluate() if exponent.get_kind() == kinds.Constant else None)
            if value is None or value < 0 or float(value) != int(value):
                raise NotPolynomial("a power with a non-integer or symbolic exponent")
            stack.append(base)
        elif kind == kinds.Div:
            numerator, denominator = arguments
            if isinstance(denominator, symbolic.Expression) and denominator.get_kind() != kinds.Constant:
                raise NotPolynomial("a division by a non-constant")
            stack.append(numerator)
        else:
            raise NotPolynomial(f"the function {kind.name} is not a polynomial of sin and cos")


class TrigonometricRing:
    """Polynomials in ``(sin theta_i, cos theta_i)`` modulo ``sin^2 + cos^2 = 1``.

    Args:
        angles: the angle variables (``pydrake.symbolic.Variable``).
    """

    def __init__(self, angles):
        symbolic = _symbolic()
        self.angles = list(angles)
        self.sines = [symbolic.Variable(f"s_{a.get_name()}") for a in self.angles]
        self.cosines = [symbolic.Variable(f"c_{a.get_name()}") for a in self.angles]
        self._substitution = {a: symbolic.SinCos(s, c)
                              for a, s, c in zip(self.angles, self.sines, self.cosines)}
        self._sine_index = {s.get_id(): i for i, s in enumerate(self.sines)}

    def substitute(self, expression):
        """``expression`` with ``sin``/``cos`` of the angles replaced by ``(s, c)``.

        Raises:
            NotPolynomial: for functions other than polynomials of sin/cos.
        """
        symbolic = _symbolic()
        expression = expression if isinstance(expression, symbolic.Expression) \
            else symbolic.Expression(float(expression))
        # Drake's sin/cos substitution aborts on some non-polynomial functions
        # of the angles (atan of a sine): refuse those before calling it.
        require_trigonometric_polynomial(expression)
        try:
            substituted = symbolic.Substitute(expression, self._substitution) if self.angles \
                else expression
            expanded = substituted.Expand()
        except RuntimeError as error:
            raise NotPolynomial(str(error).splitlines()[0]) from None
        remaining = {v.get_id() for v in expanded.GetVariables()}
        if remaining & {a.get_id() for a in self.angles}:
            raise NotPolynomial("an angle remains outside sin/cos after substitution")
        if not expanded.is_polynomial():
            raise NotPolynomial(f"not a polynomial after substitution: {str(expanded)[:80]}")
        return expanded

    def reduce(self, expression):
        """The canonical polynomial (``symbolic.Polynomial``) of a trigonometric polynomial."""
        symbolic = _symbolic()
        polynomial = symbolic.Polynomial(self.substitute(expression))
        total = symbolic.Expression(0.0)
        for monomial, coefficient in polynomial.monomial_to_coefficient_map().items():
            term = coefficient if isinstance(coefficient, symbolic.Expression) \
                else symbolic.Expression(float(coefficient))
            for variable, power in monomial.get_powers().items():
                index = self._sine_index.get(variable.get_id())
                if index is None:
                    term = term * variable**power
                else:
                    cosine = self.cosines[index]
                    term = term * variable**(power % 2) * (1.0 - cosine * cosine)**(power // 2)
            total = total + term
        return symbolic.Polynomial(total.Expand())

    def circle_constraints(self):
        """``s_i^2 + c_i^2 - 1`` of every angle (expressions that vanish on the circle)."""
        return [s * s + c * c - 1.0 for s, c in zip(self.sines, self.cosines)]


@dataclass
class IdentityProof:
    """The outcome of :func:`prove_identity`.

    Attributes:
        holds: the reduced difference is exactly zero (rational arithmetic, no tolerance).
        residual: the largest coefficient of the reduced difference (a float, for reports).
        scale: the largest coefficient of the two sides.
        terms: number of monomials left in the reduced difference.
        decided: when it does not hold, whether that refutes the identity: every constant was
            read as a rational (:mod:`.exact`) and no sine or cosine of a number took part.
    """

    holds: bool
    residual: float
    scale: float
    terms: int
    decided: bool = True


def prove_identity(lhs, rhs, ring: TrigonometricRing) -> IdentityProof:
    """Prove or refute ``lhs == rhs`` for trigonometric polynomials of ``ring``'s angles, exactly.

    Every other variable is an indeterminate (the identity must hold for all
    its values). Arrays are compared element by element. Both sides are read
    into polynomials with rational coefficients (the constants decoded by
    :func:`~drake_grasp.claims.exact.decode`) and reduced modulo
    ``s^2 + c^2 - 1`` in exact arithmetic (:class:`~drake_grasp.claims.algebraic.AlgebraicField`):
    the identity holds iff the remainder is the zero polynomial.

    Raises:
        NotPolynomial: when either side is not a trigonometric polynomial.
    """
    from drake_grasp.claims.algebraic import AlgebraicField, NotAlgebraic

    lhs = np.asarray(lhs, dtype=object).ravel()
    rhs = np.asarray(rhs, dtype=object).ravel()
    if lhs.shape != rhs.shape:
        raise ValueError(f"identity of arrays of different sizes {lhs.shape} and {rhs.shape}")
    symbolic = _symbolic()
    for item in list(lhs) + list(rhs):
        if isinstance(item, symbolic.Expression):
            require_trigonometric_polynomial(item)
    try:
        proof = AlgebraicField(ring).prove(lhs, rhs)
    except NotAlgebraic as error:
        raise NotPolynomial(str(error)) from None
    return IdentityProof(holds=proof.holds, residual=proof.residual, scale=proof.scale, terms=proof.terms,
                         decided=proof.decided)


# ----------------------------------------------------------------------------
# Symbols of a check: symbolic arrays and float samples from one description.


@dataclass
class Symbols:
    """The free symbols of a check.

    Attributes:
        angles: ``{name: shape}`` of angle arrays (sampled uniformly in
            ``angle_range``; these become ``(s, c)`` pairs in proofs).
        reals: ``{name: (shape, low, high)}`` of real parameters (sampled
            uniformly in ``[low, high]``; indeterminates in proofs).
        angle_range: sampling range of the angles.
        positive: names of reals known to be positive (their sampling ranges
            must be positive too); the algebraic proofs may divide by them.
    """

    angles: dict = field(default_factory=dict)
    reals: dict = field(default_factory=dict)
    angle_range: tuple = (0.0, 2.0 * math.pi)
    positive: tuple = ()

    def __post_init__(self):
        symbolic = _symbolic()
        for name in self.positive:
            if name not in self.reals or self.reals[name][1] <= 0.0:
                raise ValueError(f"positive symbol {name!r} needs a positive sampling range")
        self.variables = {}
        for name, shape in self.angles.items():
            self.variables[name] = self._make(symbolic, name, tuple(shape))
        for name, (shape, _, _) in self.reals.items():
            self.variables[name] = self._make(symbolic, name, tuple(shape))
        self.ring = TrigonometricRing([v for name in self.angles for v in self.variables[name].ravel()])

    @staticmethod
    def _make(symbolic, name, shape):
        count = int(np.prod(shape)) if shape else 1
        flat = [symbolic.Variable(f"{name}_{i}" if shape else name) for i in range(count)]
        return np.array(flat, dtype=object).reshape(shape)

    def symbolic(self) -> dict:
        """``{name: object array of Expression}``."""
        symbolic = _symbolic()
        out = {}
        for name, variables in self.variables.items():
            array = np.empty(variables.shape, dtype=object)
            for index, v in np.ndenumerate(variables):
                array[index] = symbolic.Expression(v)
            out[name] = array.item() if array.shape == () else array
        return out

    def sample(self, rng) -> dict:
        """``{name: float array}`` drawn from the ranges."""
        out = {}
        low, high = self.angle_range
        for name, shape in self.angles.items():
            out[name] = rng.uniform(low, high, size=tuple(shape))
        for name, (shape, lo, hi) in self.reals.items():
            out[name] = rng.uniform(lo, hi, size=tuple(shape))
        return out

    def environment(self, values: dict) -> dict:
        """``{Variable: float}`` for :meth:`pydrake.symbolic.Expression.Evaluate`."""
        env = {}
        for name, variables in self.variables.items():
            for v, x in zip(np.ravel(variables), np.ravel(values[name])):
                env[v] = float(x)
        return env

    def all_variables(self) -> list:
        return [v for variables in self.variables.values() for v in np.ravel(variables)]

    def positive_variables(self) -> list:
        """The variables of the reals declared positive."""
        return [v for name in self.positive for v in np.ravel(self.variables[name])]


def evaluate(expressions, env) -> np.ndarray:
    """Float values of an object array of expressions (shape kept)."""
    array = np.asarray(expressions, dtype=object)
    out = np.empty(array.shape, dtype=float)
    for index, item in np.ndenumerate(array):
        out[index] = float(item.Evaluate(env)) if hasattr(item, "Evaluate") else float(item)
    return out


def jacobian(expressions, variables) -> np.ndarray:
    """``d expressions / d variables`` (object array of shape expressions.shape + (len(variables),))."""
    symbolic = _symbolic()
    array = np.asarray(expressions, dtype=object)
    flat = expression_array(array.ravel())
    variables = list(np.ravel(variables))
    return symbolic.Jacobian(flat, variables).reshape(array.shape + (len(variables),))


def hessian(expression, variables) -> np.ndarray:
    """Second derivatives of a scalar expression, (k, k)."""
    gradient = jacobian([expression], variables)[0]
    return jacobian(gradient, variables)


def rounded(values, digits: int = 4):
    """A JSON-ready list (or float) with ``digits`` decimals (deterministic reports)."""
    array = np.asarray(values, dtype=float)
    if array.ndim == 0:
        value = round(float(array), digits)
        return 0.0 if value == 0 else value
    return [rounded(v, digits) for v in array]
