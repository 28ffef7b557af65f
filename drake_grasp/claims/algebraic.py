"""Algebraic identities: rational functions of (sin, cos) pairs, square roots, phases and exponentials.

:mod:`.symbolic` proves identities between trigonometric polynomials. Many
statements of the paper are not polynomials: the quadratic regulator of
Appendix B divides by ``(theta_k - theta_k*)^2``, the phases of Eq 20–24 are
``atan2(A, B)`` with an amplitude ``(A^2 + B^2)^(1/2)``, and Luce's rule
(Eq 32–35, App D) is a logistic of affine functions. :class:`AlgebraicField`
turns a ``pydrake.symbolic.Expression`` of that kind into a fraction of two
polynomials over a ring with extra indeterminates and relations:

* each angle ``theta`` (the ``Symbols``' angles) is the pair ``(s, c)`` with
  ``s^2 = 1 - c^2`` (as in :class:`~drake_grasp.claims.symbolic.TrigonometricRing`);
* each square root ``(P)^(1/2)`` is a new indeterminate ``q >= 0`` with
  ``q^2 = P`` (roots of proportional radicands are one root, scaled);
* each phase ``psi = atan2(y, x)`` enters only through ``(sin psi, cos psi) =
  (y, x) / (x^2 + y^2)^(1/2)`` (``atan(z)`` is ``atan2(z, 1)``; a quotient
  ``atan(N/D)`` with ``D > 0`` known is ``atan2(N, D)``); half a phase has
  ``cos(psi/2) = ((1 + cos psi)/2)^(1/2) >= 0`` (``psi`` is in ``(-pi, pi]``);
  sines and cosines of sums and integer multiples are expanded;
* each exponential ``exp(a m)`` of a non-constant monomial ``m`` of the
  exponent (reduced first, so ``exp(c^2 + s^2) = e``) is a power ``X_m^k`` of
  one positive indeterminate ``X_m = exp(b m)`` per monomial (``k = a/b`` an
  integer); the constant term is a number; ``tanh``, ``sinh`` and ``cosh``
  are written with them: the substitution ``A_0 = 1/(1 + e^u)`` with ``e^u``
  a symbol.

The relations have pairwise coprime leading monomials (``s^2``, ``q^2``, each
radicand in older indeterminates only), so reducing every power of ``s`` and
``q`` below 2 gives a canonical form (a Gröbner normal form). An identity
``N1/D1 = N2/D2`` is *proved* when ``N1 D2 - N2 D1`` reduces to zero: it then
holds wherever neither denominator vanishes, on every branch of the roots and
for every value of the exponentials. A non-zero remainder *refutes* it only
when no root and no exponential took part (then the canonical form decides);
otherwise the identity is undecided here and the caller looks for a witness.

Everything is exact: polynomials are sparse dicts ``{monomial: Fraction}``, a
monomial a sorted tuple of ``(index, power)`` (indices number the
indeterminates in order of creation), the constants of an expression are read
as the rationals they stand for (:func:`~drake_grasp.claims.exact.decode`),
an irrational constant (a root of a number, ``e^a``) is a positive symbol with
its relation, and the sine and cosine of a number a fresh pair ``(S, C)`` with
``S^2 = 1 - C^2``. No coefficient is dropped as round-off.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from fractions import Fraction as Rational

from drake_grasp.claims.exact import decode, square_root


class NotAlgebraic(ValueError):
    """The expression has a function the field does not represent (or a sign it cannot know)."""


def _symbolic():
    from pydrake import symbolic

    return symbolic


# ----------------------------------------------------------------------------
# Sparse polynomials with float coefficients.

ONE = ()


def _constant(value) -> dict:
    value = decode(value)[0]
    return {ONE: value} if value != 0 else {}


def _monomial_product(a: tuple, b: tuple) -> tuple:
    if not a:
        return b
    if not b:
        return a
    powers = dict(a)
    for index, power in b:
        powers[index] = powers.get(index, 0) + power
    return tuple(sorted(powers.items()))


def _add(p: dict, q: dict, scale=1) -> dict:
    out = dict(p)
    for monomial, coefficient in q.items():
        value = out.get(monomial, 0) + scale * coefficient
        if value == 0:
            out.pop(monomial, None)
        else:
            out[monomial] = value
    return out


def _scale(p: dict, factor) -> dict:
    if factor == 0:
        return {}
    return {m: factor * c for m, c in p.items()}


def _multiply(p: dict, q: dict) -> dict:
    if len(p) == 1 and ONE in p:
        return _scale(q, p[ONE])
    if len(q) == 1 and ONE in q:
        return _scale(p, q[ONE])
    out: dict = {}
    for ma, ca in p.items():
        for mb, cb in q.items():
            monomial = _monomial_product(ma, mb)
            out[monomial] = out.get(monomial, 0) + ca * cb
    return {m: c for m, c in out.items() if c != 0}


def _is_constant(p: dict) -> bool:
    return not p or (len(p) == 1 and ONE in p)


def _constant_value(p: dict):
    return p.get(ONE, Rational(0))


def largest(p: dict) -> float:
    """The largest |coefficient| of ``p`` (0 for the zero polynomial)."""
    return max((abs(c) for c in p.values()), default=0.0)


@dataclass
class Fraction:
    """``numerator / denominator``, two sparse polynomials."""

    numerator: dict
    denominator: dict


@dataclass
class AlgebraicProof:
    """The outcome of :meth:`AlgebraicField.prove`.

    Attributes:
        holds: every cleared difference ``N1 D2 - N2 D1`` reduces to exactly zero
            (rational arithmetic, no tolerance).
        decided: when it does not hold, whether that refutes the identity (no
            root, no exponential, no sine or cosine of a number took part, and
            every constant was decoded as a rational: :mod:`.exact`).
        residual: the largest coefficient left (as a float, for reports).
        scale: the largest coefficient of the cleared sides.
        roots, exponentials: how many square roots and exponentials took part.
        terms: how many monomials are left in the differences.
        undecoded: constants taken at their binary value (not read as a simple rational).
    """

    holds: bool
    decided: bool
    residual: float
    scale: float
    roots: int
    exponentials: int
    terms: int = 0
    undecoded: int = 0


class AlgebraicField:
    """Fractions of polynomials in the angles' ``(s, c)``, the other variables, roots and exponentials.

    Args:
        ring: the :class:`~drake_grasp.claims.symbolic.TrigonometricRing` of the angles.
        positive: variables known to be positive (they may divide an ``atan`` or sit under a root).
    """

    def __init__(self, ring, positive=()):
        self._index: dict = {}  # Variable id -> index
        self._names: list = []
        self._relations: dict = {}  # index -> replacement of (indeterminate)^2
        self._positive: set = set()
        self._angle_pairs: dict = {}  # angle Variable id -> (s index, c index)
        for angle, sine, cosine in zip(ring.angles, ring.sines, ring.cosines):
            s, c = self._variable_index(sine), self._variable_index(cosine)
            self._relations[s] = {ONE: 1, ((c, 2),): -1}
            self._angle_pairs[angle.get_id()] = (s, c)
        for variable in positive:
            self._positive.add(self._variable_index(variable))
        self._roots: list = []  # (normalized radicand, index)
        self._exponentials: dict = {}  # monomial -> (index, base coefficient)
        self._power_cache: dict = {}
        self._constant_symbols: dict = {}
        self.used_roots = 0
        self.used_exponentials = 0
        self.used_constant_angles = 0
        self.undecoded = 0

    # -- indeterminates ---------------------------------------------------------

    def index_of(self, variable) -> int:
        """The index of ``variable`` among the field's indeterminates (numbered on first sight:
        the angles' ``(s, c)`` pairs first, in the ring's order)."""
        return self._variable_index(variable)

    def exactly_polynomial(self) -> bool:
        """No root, exponential or sine of a number took part and every constant was decoded."""
        return (self.used_roots == 0 and self.used_exponentials == 0 and self.used_constant_angles == 0
                and self.undecoded == 0)

    def _variable_index(self, variable) -> int:
        key = variable.get_id()
        if key not in self._index:
            self._index[key] = len(self._names)
            self._names.append(variable.get_name())
        return self._index[key]

    def _new_indeterminate(self, name: str, positive: bool = True) -> int:
        index = len(self._names)
        self._names.append(name)
        if positive:
            self._positive.add(index)
        return index

    def _monomial(self, index: int, power: int = 1) -> dict:
        return {((index, power),): 1}

    # -- normal form ----------------------------------------------------------------

    def _relation_power(self, index: int, exponent: int) -> dict:
        key = (index, exponent)
        if key not in self._power_cache:
            base = self._relations[index]
            out = {ONE: 1}
            for _ in range(exponent):
                out = _multiply(out, base)
            self._power_cache[key] = self.reduce(out)
        return self._power_cache[key]

    def reduce(self, p: dict) -> dict:
        """The canonical form of ``p``: every ``s`` and root below the power 2."""
        out: dict = {}
        stack = list(p.items())
        while stack:
            monomial, coefficient = stack.pop()
            hit = None
            for index, power in reversed(monomial):  # the newest indeterminate first
                if power >= 2 and index in self._relations:
                    hit = (index, power)
                    break
            if hit is None:
                value = out.get(monomial, 0) + coefficient
                if value == 0:
                    out.pop(monomial, None)
                else:
                    out[monomial] = value
                continue
            index, power = hit
            rest = tuple((i, k) for i, k in monomial if i != index)
            if power % 2:
                rest = _monomial_product(rest, ((index, 1),))
            for m, c in self._relation_power(index, power // 2).items():
                stack.append((_monomial_product(rest, m), coefficient * c))
        return out

    def _product(self, p: dict, q: dict) -> dict:
        return self.reduce(_multiply(p, q))

    # -- fractions ----------------------------------------------------------------------

    @staticmethod
    def _fraction(p: dict) -> Fraction:
        return Fraction(p, {ONE: 1})

    def _normalized(self, numerator: dict, denominator: dict) -> Fraction:
        denominator = self.reduce(denominator)
        if not denominator:
            raise NotAlgebraic("a denominator vanishes identically")
        numerator = self.reduce(numerator)
        if _is_constant(denominator):
            return Fraction(_scale(numerator, Rational(1) / _constant_value(denominator)), {ONE: 1})
        return Fraction(numerator, denominator)

    def _sum(self, a: Fraction, b: Fraction, sign=1) -> Fraction:
        if a.denominator == b.denominator:
            return Fraction(_add(a.numerator, b.numerator, sign), a.denominator)
        numerator = _add(self._product(a.numerator, b.denominator), self._product(b.numerator, a.denominator), sign)
        return self._normalized(numerator, self._product(a.denominator, b.denominator))

    def _times(self, a: Fraction, b: Fraction) -> Fraction:
        numerator = self._product(a.numerator, b.numerator)
        if b.denominator == {ONE: 1}:
            return Fraction(numerator, a.denominator)
        if a.denominator == {ONE: 1}:
            return Fraction(numerator, b.denominator)
        return self._normalized(numerator, self._product(a.denominator, b.denominator))

    def _inverse(self, a: Fraction) -> Fraction:
        if not a.numerator:
            raise NotAlgebraic("division by an expression that is identically zero")
        return self._normalized(a.denominator, a.numerator)

    def _power(self, a: Fraction, exponent: int) -> Fraction:
        if exponent < 0:
            return self._power(self._inverse(a), -exponent)
        out = self._fraction({ONE: 1})
        for _ in range(exponent):
            out = self._times(out, a)
        return out

    def _known_positive(self, p: dict) -> bool:
        """``p`` is a positive constant, or has positive coefficients on monomials of positive indeterminates."""
        if not p:
            return False
        for monomial, coefficient in p.items():
            if coefficient <= 0 or any(index not in self._positive for index, _ in monomial):
                return False
        return True

    # -- conversion ------------------------------------------------------------------------

    def convert(self, expression) -> Fraction:
        """The fraction of a ``pydrake.symbolic.Expression`` (or float).

        Raises:
            NotAlgebraic: for functions other than those of the module docstring, or an
                angle outside ``sin``/``cos``.
        """
        symbolic = _symbolic()
        if isinstance(expression, symbolic.Variable):
            expression = symbolic.Expression(expression)
        if not isinstance(expression, symbolic.Expression):
            return self._fraction(self._leaf(expression))
        kinds = symbolic.ExpressionKind
        kind = expression.get_kind()
        if kind == kinds.Constant:
            return self._fraction(self._leaf(expression.Evaluate()))
        if kind == kinds.Var:
            variable = next(iter(expression.GetVariables()))
            if variable.get_id() in self._angle_pairs:
                raise NotAlgebraic(f"the angle {variable.get_name()} appears outside sin and cos")
            return self._fraction(self._monomial(self._variable_index(variable)))
        _, arguments = expression.Unapply()
        if kind == kinds.Add:
            out = self._fraction({})
            for argument in arguments:
                out = self._sum(out, self.convert(argument))
            return out
        if kind == kinds.Mul:
            out = self._fraction({ONE: 1})
            for argument in arguments:
                out = self._times(out, self.convert(argument))
            return out
        if kind == kinds.Div:
            return self._times(self.convert(arguments[0]), self._inverse(self.convert(arguments[1])))
        if kind == kinds.Pow:
            base, exponent = arguments
            value = self._constant_of(exponent)
            if value is None:
                raise NotAlgebraic("a power with a symbolic exponent")
            if value == 0.5:
                return self._square_root(self.convert(base))
            if float(value) != int(value):
                raise NotAlgebraic(f"the power {value}")
            return self._power(self.convert(base), int(value))
        if kind == kinds.Sqrt:
            return self._square_root(self.convert(arguments[0]))
        if kind in (kinds.Sin, kinds.Cos, kinds.Tan):
            sine, cosine = self.phase(arguments[0])
            if kind == kinds.Sin:
                return sine
            if kind == kinds.Cos:
                return cosine
            return self._times(sine, self._inverse(cosine))
        if kind == kinds.Exp:
            return self._exponential(arguments[0])
        if kind in (kinds.Tanh, kinds.Sinh, kinds.Cosh):
            argument = arguments[0]
            if kind == kinds.Tanh:  # (e^(2y) - 1) / (e^(2y) + 1)
                e2 = self._exponential(2.0 * argument)
                one = self._fraction({ONE: 1})
                return self._times(self._sum(e2, one, -1), self._inverse(self._sum(e2, one)))
            up, down = self._exponential(argument), self._exponential(-1.0 * argument)
            half = self._fraction({ONE: Rational(1, 2)})
            return self._times(half, self._sum(up, down, -1 if kind == kinds.Sinh else 1))
        raise NotAlgebraic(f"the function {kind.name}")

    def _leaf(self, value) -> dict:
        """A constant of the expression, read as the rational it stands for (:func:`~.exact.decode`)."""
        exact, decoded = decode(value)
        if not decoded:
            self.undecoded += 1
        return {ONE: exact} if exact != 0 else {}

    def _constant_symbol(self, key, name: str, relation=None) -> dict:
        """A positive indeterminate standing for an irrational constant (a root, an exponential),
        one per ``key``; ``relation`` replaces its square."""
        if key not in self._constant_symbols:
            index = self._new_indeterminate(f"{name}{len(self._constant_symbols)}")
            if relation is not None:
                self._relations[index] = relation
            self._constant_symbols[key] = index
        return self._monomial(self._constant_symbols[key])

    def _root_of_constant(self, value) -> dict:
        """``value^(1/2)`` (``value >= 0`` rational): a rational, or a symbol ``r`` with ``r^2 = value``."""
        root = square_root(value)
        if root is not None:
            return _constant(root)
        self.used_roots += 1
        return self._constant_symbol(("sqrt", value), "r", {ONE: value})

    @staticmethod
    def _constant_of(expression):
        symbolic = _symbolic()
        if not isinstance(expression, symbolic.Expression):
            return float(expression)
        if expression.get_kind() == symbolic.ExpressionKind.Constant:
            return float(expression.Evaluate())
        return None

    def _square_root(self, a: Fraction) -> Fraction:
        """``(N/D)^(1/2) = (N D)^(1/2) / D`` for ``D > 0`` known; a new root unless the radicand is a constant."""
        denominator = a.denominator
        if not self._known_positive(denominator):
            if _is_constant(denominator) and _constant_value(denominator) < 0:
                a = Fraction(_scale(a.numerator, -1), _scale(denominator, -1))
                denominator = a.denominator
            else:
                raise NotAlgebraic("a root of a quotient whose denominator has no known sign")
        radicand = self._product(a.numerator, denominator)
        if _is_constant(radicand):
            value = _constant_value(radicand)
            if value < 0:
                raise NotAlgebraic("the root of a negative constant")
            return self._normalized(self._root_of_constant(value), denominator)
        scale = largest(radicand)
        normalized = {m: Rational(c) / scale for m, c in radicand.items()}
        index = None
        for known, root_index in self._roots:
            if known == normalized:
                index = root_index
                break
        if index is None:
            index = self._new_indeterminate(f"q{len(self._roots)}")
            self._relations[index] = normalized
            self._roots.append((normalized, index))
        self.used_roots += 1
        return self._normalized(self._product(self._monomial(index), self._root_of_constant(scale)), denominator)

    def _exponential(self, exponent) -> Fraction:
        """``exp(exponent)`` as a product of powers of one positive indeterminate per monomial."""
        value = self.convert(exponent)
        if not value.numerator:
            return self._fraction({ONE: 1})
        if not _is_constant(value.denominator):
            raise NotAlgebraic("an exponent that is not a polynomial")
        for monomial in value.numerator:
            if any(index in self._relations and index not in self._sines()
                   or self._is_exponential(index) for index, _ in monomial):
                raise NotAlgebraic("an exponent with a root or an exponential")
        terms = value.numerator
        out = self._fraction({ONE: 1})
        for monomial, coefficient in sorted(terms.items()):
            self.used_exponentials += 1
            if monomial == ONE:  # e^a, a number: a positive symbol (Drake folds exp of constants into numbers too)
                symbol = self._constant_symbol(("exp", coefficient), "E")
                out = self._times(out, self._fraction(symbol))
                continue
            if monomial not in self._exponentials:
                index = self._new_indeterminate(f"X{len(self._exponentials)}")
                self._exponentials[monomial] = (index, Rational(abs(coefficient), 2))
            index, base = self._exponentials[monomial]
            ratio = coefficient / base
            if ratio.denominator != 1:
                raise NotAlgebraic("exponentials of one monomial with incommensurable coefficients")
            out = self._times(out, self._power(self._fraction(self._monomial(index)), int(ratio)))
        return out

    def _sines(self) -> set:
        return {s for s, _ in self._angle_pairs.values()}

    def _is_exponential(self, index: int) -> bool:
        return any(index == i for i, _ in self._exponentials.values())

    # -- phases ---------------------------------------------------------------------------------

    def phase(self, argument):
        """``(sin, cos)`` of ``argument`` (a sum of integer and half multiples of angles and phases)."""
        symbolic = _symbolic()
        kinds = symbolic.ExpressionKind
        if not isinstance(argument, symbolic.Expression):
            return self._constant_phase(float(argument))
        kind = argument.get_kind()
        if kind == kinds.Constant:
            return self._constant_phase(float(argument.Evaluate()))
        if kind == kinds.Add:
            _, terms = argument.Unapply()
            sine, cosine = self._fraction({}), self._fraction({ONE: 1})
            for term in terms:
                s2, c2 = self.phase(term)
                sine, cosine = (self._sum(self._times(sine, c2), self._times(cosine, s2)),
                                self._sum(self._times(cosine, c2), self._times(sine, s2), -1))
            return sine, cosine
        if kind == kinds.Mul:
            _, factors = argument.Unapply()
            constants = [self._constant_of(f) for f in factors]
            others = [f for f, v in zip(factors, constants) if v is None]
            if len(others) != 1:
                raise NotAlgebraic("sin or cos of a product")
            multiple = math.prod(decode(v)[0] for v in constants if v is not None)
            return self._multiple(others[0], multiple)
        return self._atom(argument)

    def _constant_phase(self, value: float):
        """``(sin, cos)`` of a number: exact at 0, else a fresh pair ``(S, C)`` with ``S^2 = 1 - C^2``
        (an identity proved with them holds for every angle, this one included)."""
        if value == 0.0:
            return self._fraction({}), self._fraction({ONE: 1})
        self.used_constant_angles += 1
        key = ("angle", value)
        if key not in self._constant_symbols:
            sine = self._new_indeterminate(f"S{len(self._constant_symbols)}", positive=False)
            cosine = self._new_indeterminate(f"C{len(self._constant_symbols)}", positive=False)
            self._relations[sine] = {ONE: 1, ((cosine, 2),): -1}
            self._constant_symbols[key] = (sine, cosine)
        sine, cosine = self._constant_symbols[key]
        return self._fraction(self._monomial(sine)), self._fraction(self._monomial(cosine))

    def _multiple(self, atom, multiple):
        doubled = 2 * decode(multiple)[0]
        if doubled.denominator != 1:
            raise NotAlgebraic(f"sin or cos of {multiple} times an angle")
        doubled = int(doubled)
        if doubled % 2:
            sine, cosine = self._half(atom)
            count = doubled
        else:
            sine, cosine = self._atom(atom)
            count = doubled // 2
        if count < 0:
            sine, count = self._times(self._fraction({ONE: -1}), sine), -count
        out_s, out_c = self._fraction({}), self._fraction({ONE: 1})
        for _ in range(count):
            out_s, out_c = (self._sum(self._times(out_s, cosine), self._times(out_c, sine)),
                            self._sum(self._times(out_c, cosine), self._times(out_s, sine), -1))
        return out_s, out_c

    def _atom(self, atom):
        symbolic = _symbolic()
        kinds = symbolic.ExpressionKind
        kind = atom.get_kind()
        if kind == kinds.Var:
            variable = next(iter(atom.GetVariables()))
            pair = self._angle_pairs.get(variable.get_id())
            if pair is None:
                raise NotAlgebraic(f"sin or cos of the variable {variable.get_name()}, which is not an angle")
            s, c = pair
            return self._fraction(self._monomial(s)), self._fraction(self._monomial(c))
        _, arguments = atom.Unapply()
        if kind == kinds.Atan2:
            return self._direction(self.convert(arguments[0]), self.convert(arguments[1]))
        if kind == kinds.Atan:
            z = self.convert(arguments[0])
            return self._direction(Fraction(z.numerator, {ONE: 1}), Fraction(z.denominator, {ONE: 1}),
                                   need_positive_x=True)
        if kind in (kinds.Add, kinds.Mul, kinds.Constant):
            return self.phase(atom)
        raise NotAlgebraic(f"sin or cos of {kind.name}")

    def _direction(self, y: Fraction, x: Fraction, need_positive_x: bool = False):
        """``(sin, cos)`` of ``atan2(y, x)``: ``(y, x) / (x^2 + y^2)^(1/2)``."""
        if not (self._known_positive(y.denominator) and self._known_positive(x.denominator)):
            raise NotAlgebraic("a phase of quotients whose denominators have no known sign")
        if need_positive_x and not self._known_positive(x.numerator):
            if _is_constant(x.numerator) and _constant_value(x.numerator) < 0:
                x, y = Fraction(_scale(x.numerator, -1), x.denominator), Fraction(_scale(y.numerator, -1),
                                                                                     y.denominator)
            else:
                raise NotAlgebraic("atan of a quotient whose denominator has no known sign")
        ny = self._product(y.numerator, x.denominator)  # atan2(y, x) = atan2(y Dx Dy, x Dx Dy)
        nx = self._product(x.numerator, y.denominator)
        radius = self._square_root(self._fraction(_add(self._product(nx, nx), self._product(ny, ny))))
        inverse = self._inverse(radius)
        return self._times(self._fraction(ny), inverse), self._times(self._fraction(nx), inverse)

    def _half(self, atom):
        """``(sin, cos)`` of half a phase ``psi`` in ``(-pi, pi]``: ``cos(psi/2) >= 0``."""
        symbolic = _symbolic()
        if atom.get_kind() not in (symbolic.ExpressionKind.Atan2, symbolic.ExpressionKind.Atan):
            raise NotAlgebraic("half of an angle other than a phase")
        sine, cosine = self._atom(atom)
        one = self._fraction({ONE: 1})
        half_cosine = self._square_root(self._times(self._fraction({ONE: Rational(1, 2)}), self._sum(one, cosine)))
        half_sine = self._times(sine, self._inverse(self._times(self._fraction({ONE: 2}), half_cosine)))
        return half_sine, half_cosine

    # -- identities -------------------------------------------------------------------------------

    def prove(self, lhs, rhs) -> AlgebraicProof:
        """Prove or refute ``lhs == rhs`` element by element, exactly (see the module docstring)."""
        lhs = np.asarray(lhs, dtype=object).ravel()
        rhs = np.asarray(rhs, dtype=object).ravel()
        if lhs.shape != rhs.shape:
            raise ValueError(f"identity of arrays of different sizes {lhs.shape} and {rhs.shape}")
        residual, scale, terms = Rational(0), Rational(1), 0
        for a, b in zip(lhs, rhs):
            fa, fb = self.convert(a), self.convert(b)
            left = self._product(fa.numerator, fb.denominator)
            right = self._product(fb.numerator, fa.denominator)
            difference = _add(left, right, -1)
            scale = max(scale, largest(left), largest(right))
            residual = max(residual, largest(difference))
            terms += len(difference)
        holds = residual == 0
        decided = self.exactly_polynomial()
        return AlgebraicProof(holds, decided, float(residual), float(scale), self.used_roots,
                              self.used_exponentials, terms, self.undecoded)


def prove_algebraic_identity(lhs, rhs, ring, positive=()) -> AlgebraicProof:
    """Prove or refute ``lhs == rhs`` in a fresh :class:`AlgebraicField` of ``ring``'s angles.

    Raises:
        NotAlgebraic: when either side is outside the field.
    """
    return AlgebraicField(ring, positive).prove(lhs, rhs)
