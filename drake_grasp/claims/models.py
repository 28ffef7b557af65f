"""The paper's models as the claims analysis sees them: symbols, core calls, derivatives.

Every metric here is the math core's (``drake_grasp.base.wrench``,
``drake_grasp.model.sufficiency``, ``drake_grasp.model.behaviours``); nothing is
re-derived. What this module adds is the plumbing of a check: the symbols of
a model (:class:`~drake_grasp.claims.symbolic.Symbols`), and derivatives that
work on both paths — symbolic ``Jacobian`` when the arguments are
``Expression`` arrays, ``AutoDiffXd`` (gradients) or a symbolic derivative
evaluated at the point (second derivatives) when they are floats.
"""

from __future__ import annotations

import math

import numpy as np

from drake_grasp.base.scalar import wrapped_angle
from drake_grasp.model.sufficiency import sufficiency
from drake_grasp.base.wrench import WrenchModel, exact_wrench, facet_wrench, first_harmonic_wrench
from drake_grasp.claims.symbolic import Symbols, evaluate, expression_array, jacobian

#: Task-bias sampling half-width (normalized wrenches lie in [-1, 1]).
BIAS = 0.4


def is_symbolic(x) -> bool:
    array = np.asarray(x)
    if array.dtype != object or array.size == 0:
        return False
    from pydrake.symbolic import Expression

    return isinstance(array.flat[0], Expression)


def variables_of(x) -> list:
    """The variables of an array whose elements are single-variable expressions."""
    out = []
    for item in np.ravel(x):
        variables = list(item.GetVariables())
        if len(variables) != 1:
            raise ValueError("derivatives need an array of plain variables")
        out.append(variables[0])
    return out


def gradient_of(function, x):
    """``d function(x) / d x`` (shape of ``function(x)`` + shape of ``x``).

    Symbolic ``x`` (an array of variables): ``Jacobian``. Float ``x``:
    ``AutoDiffXd`` seeded with the identity.
    """
    x = np.asarray(x)
    if is_symbolic(x):
        value = np.asarray(function(x), dtype=object)
        return jacobian(value, variables_of(x)).reshape(value.shape + x.shape)
    from pydrake.autodiffutils import InitializeAutoDiff

    seeded = InitializeAutoDiff(np.asarray(x, dtype=float).reshape(-1)).reshape(x.shape)
    value = np.asarray(function(seeded), dtype=object)
    out = np.zeros(value.shape + (x.size,))
    for index, item in np.ndenumerate(value):
        derivatives = item.derivatives() if hasattr(item, "derivatives") else np.zeros(0)
        if len(derivatives):
            out[index] = derivatives
    return out.reshape(value.shape + x.shape)


def hessian_of(function, x):
    """Second derivatives of a scalar ``function(x, reference=...)``, shape ``x.shape * 2``.

    Symbolic ``x``: ``Jacobian`` twice. Float ``x``: the same symbolic
    derivatives (with the discrete choices made at ``reference = x``)
    evaluated at ``x``.
    """
    x = np.asarray(x)
    if is_symbolic(x):
        variables = variables_of(x)
        value = expression_array([function(x, reference=None)])
        first = jacobian(value, variables)[0]
        return jacobian(first, variables).reshape(x.shape + x.shape)
    from pydrake.symbolic import Variable

    from drake_grasp.claims.compare import quiet

    variables = [Variable(f"x{i}") for i in range(x.size)]
    with quiet():
        symbols = expression_array(variables).reshape(x.shape)
        value = expression_array([function(symbols, reference=np.asarray(x, dtype=float))])
        first = jacobian(value, variables)[0]
        second = jacobian(first, variables)
        env = dict(zip(variables, np.asarray(x, dtype=float).ravel()))
        return evaluate(second, env).reshape(x.shape + x.shape)


def along_coordinate(metric, x, index, value):
    """Slope and curvature of ``metric`` along one coordinate of ``x``, at that coordinate set to ``value``.

    Args:
        metric: a scalar function of an array shaped like ``x`` (any scalar type).
        x: the point, symbolic (an array of expressions) or float.
        index: the coordinate, an index into ``x`` (a tuple for arrays of several axes).
        value: the coordinate's value (an expression of the other symbols, or a float).

    Returns:
        ``(d metric / d x_index, d2 metric / d x_index^2)`` there: expressions when
        ``value`` is symbolic, else floats (the symbolic derivative evaluated).
    """
    from pydrake.symbolic import Expression, Variable

    u = Variable("u")
    point = expression_array(x)
    point[index] = Expression(u)
    slope = metric(point).Differentiate(u)
    curvature = slope.Differentiate(u)
    if isinstance(value, Expression):
        return slope.Substitute(u, value), curvature.Substitute(u, value)
    env = {u: float(value)}
    return float(slope.Evaluate(env)), float(curvature.Evaluate(env))


def derivative_at(function, at):
    """``d function(x) / dx`` at ``x = at`` (a scalar): a fresh symbol substituted, or ``AutoDiffXd``.

    Unlike :func:`gradient_of` with ``x = at``, ``function`` may also depend on the
    symbol of ``at`` through its other arguments: this is the partial derivative.
    """
    from pydrake.symbolic import Expression, Variable

    if isinstance(at, Expression):
        u = Variable("u")
        return function(Expression(u)).Differentiate(u).Substitute(u, at)
    return float(gradient_of(lambda x: function(x[0]), np.array([float(at)]))[0])


def second_derivatives_of(function, x):
    """``d2 function(x) / dx dx`` for an array-valued ``function`` (shape ``f.shape + x.shape * 2``).

    Symbolic ``x``: ``Jacobian`` twice. Float ``x``: the same symbolic derivatives evaluated at ``x``.
    """
    x = np.asarray(x)
    if is_symbolic(x):
        return _second_symbolic(function, x)
    from pydrake.symbolic import Variable

    from drake_grasp.claims.compare import quiet

    variables = [Variable(f"x{i}") for i in range(x.size)]
    with quiet():
        symbols = expression_array(variables).reshape(x.shape)
        second = _second_symbolic(function, symbols)
        env = dict(zip(variables, np.asarray(x, dtype=float).ravel()))
        return evaluate(second, env)


def _second_symbolic(function, x):
    variables = variables_of(x)
    value = np.asarray(function(x), dtype=object)
    first = jacobian(value, variables)  # value.shape + (k,)
    second = jacobian(first, variables)
    return second.reshape(value.shape + x.shape + x.shape)


# ----------------------------------------------------------------------------
# Models.


def planar_symbols(n: int) -> Symbols:
    """Planar contact angles ``theta`` (n,) and a task bias ``t`` (3,)."""
    return Symbols(angles={"theta": (n,)}, reals={"t": ((3,), -BIAS, BIAS)})


def spatial_symbols(n: int) -> Symbols:
    """Spatial contact angles ``theta``, ``phi`` (n,) and a task bias ``t`` (6,)."""
    return Symbols(angles={"theta": (n,), "phi": (n,)}, reals={"t": ((6,), -BIAS, BIAS)})


def facet_symbols(n: int) -> Symbols:
    """Facet perpendicular angles ``theta0``, ``phi0`` (n,), surface coordinates
    ``r_theta``, ``r_phi`` (n,) and a task bias ``t`` (6,) (Eq 25–31)."""
    return Symbols(angles={"theta0": (n,), "phi0": (n,)},
                   reals={"r_theta": ((n,), -1.0, 1.0), "r_phi": ((n,), -1.0, 1.0),
                          "t": ((6,), -BIAS, BIAS)})


def jet_symbols(n: int, m: int = 3, d: int = 1, quadratic: bool = False) -> Symbols:
    """Symbols of a generic wrench model at a point (:func:`jet_wrench`): coordinates ``x`` (n, d),
    coefficients ``a`` (n, m), ``b`` (n, m, d) and, with ``quadratic``, ``c`` (n, m, d); bias ``t`` (m,)."""
    reals = {"x": ((n, d), -1.0, 1.0), "a": ((n, m), -1.0, 1.0), "b": ((n, m, d), -1.0, 1.0),
             "t": ((m,), -BIAS, BIAS)}
    if quadratic:
        reals["c"] = ((n, m, d), -1.0, 1.0)
    return Symbols(reals=reals)


def jet_wrench(x, a, b, c=None) -> WrenchModel:
    """A generic wrench model: ``w_i(x_i) = a_i + sum_k b_ik x_ik (+ c_ik x_ik^2)``, with its ``G``, ``H``.

    Any differentiable model has, at a point, a value and first derivatives
    that this affine model (``c = None``) takes for some ``(a, b)``, and with
    ``c`` also the second derivatives along each coordinate. Eq 11–15 involve
    nothing else, so an identity proved for these coefficients as
    indeterminates holds for every wrench model (the exact polygon models
    included, on their faces).

    Args:
        x: (n, d) contact coordinates; a: (n, m); b, c: (n, m, d).

    Returns:
        :class:`~drake_grasp.base.wrench.WrenchModel` with ``w`` (n, m), ``G`` (n, m, d), ``H`` (n, m, d, d).
    """
    x, a, b = np.asarray(x), np.asarray(a), np.asarray(b)
    n, m, d = b.shape
    w = a + sum(b[..., k] * x[:, None, k] for k in range(d))
    G = np.array(b, copy=True)
    H = np.zeros((n, m, d, d), dtype=object if object in (x.dtype, b.dtype) else float)
    if c is not None:
        c = np.asarray(c)
        w = w + sum(c[..., k] * x[:, None, k] * x[:, None, k] for k in range(d))
        G = G + 2.0 * c * x[:, None, :]
        for k in range(d):
            H[..., k, k] = 2.0 * c[..., k]
    return WrenchModel(w, G, H)


def promote_like(x, like):
    """``x`` as an object array of the scalar type of ``like``'s elements (floats promoted)."""
    x = np.asarray(x)
    like = np.asarray(like)
    if like.dtype != object or x.dtype == object:
        return x
    sample = like.flat[0]
    out = np.empty(x.shape, dtype=object)
    for index, value in np.ndenumerate(x):
        out[index] = float(value) + 0.0 * sample
    return out


def spatial_psi(theta, phi):
    """``psi`` (n, 2) from the angle arrays (any scalar type; floats promoted to the other's type)."""
    theta, phi = np.asarray(theta), np.asarray(phi)
    theta, phi = promote_like(theta, phi), promote_like(phi, theta)
    dtype = object if object in (theta.dtype, phi.dtype) else float
    psi = np.empty(theta.shape + (2,), dtype=dtype)
    psi[..., 0], psi[..., 1] = theta, phi
    return psi


def force_closure_metric(theta, t, phi=None, reference=None):
    """Eq 10 with the first-harmonic model (Eq 16): ``epsilon_S^FC`` (Eq 17), from the core."""
    psi = np.asarray(theta)[..., None] if phi is None else spatial_psi(theta, phi)
    return sufficiency(first_harmonic_wrench(psi).w, t)


def facet_metric(theta0, r_theta, t, phi0=None, r_phi=None, moment_arm=1.0):
    """Eq 10 with the facet model (Eq 25): ``epsilon_S^MC`` (Eq 26), from the core.

    ``moment_arm = 1`` is the paper's unnormalized moment ``r x f``.
    """
    w, _ = facet_wrench(theta0, r_theta, moment_arm, phi0, r_phi)
    return sufficiency(w, t)


def exact_metric(obj, theta, t, reference=None):
    """Eq 10 with the exact wrench (Eq 6) of a catalog object, from the core."""
    return sufficiency(exact_wrench(obj, np.asarray(theta)[..., None], reference).w, t)


def interior_angles(obj, rng, count: int, margin: float = 0.05) -> np.ndarray:
    """Random contact angles at least ``margin`` rad from every vertex (smooth there)."""
    vertex_angles = obj.coordinates(obj.vertex_coordinates())
    out = []
    while len(out) < count:
        theta = rng.uniform(0.0, 2.0 * math.pi)
        if len(vertex_angles):
            gaps = wrapped_angle(theta - vertex_angles)
            if np.min(np.abs(gaps)) < margin:
                continue
        out.append(theta)
    return np.asarray(out)
