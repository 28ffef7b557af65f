"""Scalar-generic helpers shared by the math core.

Every function of the math core accepts three kinds of array:

* ``float`` numpy arrays, batched over leading axes (trials);
* numpy object arrays of ``pydrake.autodiffutils.AutoDiffXd``;
* numpy object arrays of ``pydrake.symbolic.Expression``.

``np.cos``, ``np.sin``, ``np.tan``, ``np.arctan2``, ``np.sqrt`` and the
arithmetic operators dispatch to the scalar's own methods on object arrays, so
the equations are written once. The few places where a *discrete* choice is
made (which face a contact is on, the floor of a denominator) use the float
value of the scalar: within a face every formula is smooth, and that smooth
formula is what ``AutoDiffXd`` and ``Expression`` differentiate.

This module never imports pydrake at module level.
"""

from __future__ import annotations

import math

import numpy as np

TWO_PI = 2.0 * math.pi


def _scalar_value(item):
    if isinstance(item, (float, int, np.floating, np.integer)):
        return float(item)
    value = getattr(item, "value", None)
    if callable(value):  # AutoDiffXd
        return float(value())
    evaluate = getattr(item, "Evaluate", None)
    if callable(evaluate):  # symbolic.Expression
        if len(item.GetVariables()) != 0:
            raise ValueError(
                "a symbolic expression with free variables has no float value; "
                "pass the discrete choices (faces) explicitly"
            )
        return float(evaluate())
    return float(item)


def float_values(x) -> np.ndarray:
    """The float value of every element of ``x`` (same shape).

    Raises:
        ValueError: for a symbolic expression with free variables.
    """
    array = np.asarray(x)
    if array.dtype != object:
        return array.astype(float, copy=False)
    flat = [_scalar_value(item) for item in array.ravel()]
    return np.asarray(flat, dtype=float).reshape(array.shape)


def try_float_values(x):
    """Like :func:`float_values`, but ``None`` where no value exists."""
    try:
        return float_values(x)
    except ValueError:
        return None


def signed_floor(delta, floor: float):
    """``sign(delta) * max(floor, |delta|)``, the floored denominator of Eq 22.

    The paper recommends ``max(eps, theta_k - theta_k*)`` "in the denominator
    of Equation 22"; taken literally that maps every negative difference to
    ``+eps`` and reverses the direction of descent for half of the contacts.
    The correct floor keeps the sign. The choice (floored or not) is made on
    the float value; a floored denominator is a constant, so its derivative
    is zero. Symbolic expressions with free variables are left unfloored.
    """
    array = np.asarray(delta)
    if array.dtype != object:
        return np.copysign(np.maximum(np.abs(array), floor), array)
    values = try_float_values(array)
    if values is None:
        return array
    out = array.copy()
    small = np.abs(values) < floor
    out[small] = np.copysign(floor, values[small])
    return out


def hypot(a, b):
    """``sqrt(a^2 + b^2)`` for any scalar type.

    Written out rather than ``np.hypot`` (three times slower on float
    batches, and missing for object arrays); the arguments here are
    normalized wrench quantities, far from overflow.
    """
    return np.sqrt(a * a + b * b)


def sum_contacts(x: np.ndarray):
    """Sum over the last axis (the contacts) of an array, keeping it (length 1); any scalar type.

    For float batches a product with a vector of ones is much faster than a
    reduction over a short last axis.
    """
    if x.ndim >= 2 and x.shape[0] > 8 and x.dtype != object:
        return (x @ np.ones(x.shape[-1]))[..., None]
    return x.sum(axis=-1, keepdims=True)


def logistic(x):
    """``e^x / (1 + e^x)`` evaluated as ``(1 + tanh(x/2)) / 2`` (no overflow)."""
    return 0.5 * (1.0 + np.tanh(0.5 * x))


def zeros_like(x):
    """Zeros with the shape of ``x``, of a type that mixes with ``x``."""
    array = np.asarray(x)
    if array.dtype == object:
        return np.zeros(array.shape, dtype=float).astype(object)
    return np.zeros(array.shape, dtype=float)


def stack_last(components, like=None):
    """Stack equally-shaped arrays along a new last axis (any scalar type)."""
    arrays = [np.asarray(c) for c in components]
    dtype = object if any(a.dtype == object for a in arrays) else float
    shape = np.broadcast_shapes(*(a.shape for a in arrays))
    out = np.empty(shape + (len(arrays),), dtype=dtype)
    for index, array in enumerate(arrays):
        out[..., index] = array
    return out


def dot_last(a, b):
    """Inner product over the last axis, broadcasting the others (any scalar type)."""
    a = np.asarray(a)
    b = np.asarray(b)
    if a.dtype != object and b.dtype != object:
        a, b = np.broadcast_arrays(a, b)
        return np.einsum("...i,...i->...", a, b)
    return (a * b).sum(axis=-1)


def norm_floor(delta, floor: float):
    """Floor the Euclidean norm of vectors (last axis) at ``floor``, keeping their direction.

    The vector form of :func:`signed_floor` (which it equals for one
    component): a vector shorter than ``floor`` is replaced by the constant
    float vector of length ``floor`` along it (along the first axis for a
    zero vector), so its derivative is zero. The choice is made on float
    values; symbolic expressions with free variables are left unfloored.
    """
    array = np.asarray(delta)
    values = array.astype(float) if array.dtype != object else try_float_values(array)
    if values is None:
        return array
    norms = np.sqrt((values * values).sum(axis=-1, keepdims=True))
    small = norms < floor
    if not np.any(small):
        return array
    unit = np.zeros_like(values)
    unit[..., :1] = 1.0
    unit = np.where(norms > 0.0, values / np.where(norms > 0.0, norms, 1.0), unit)
    floored = floor * unit
    if array.dtype != object:
        return np.where(small, floored, array)
    out = array.copy()
    mask = np.broadcast_to(small, array.shape)
    out[mask] = floored[mask]
    return out


def wrapped_angle(angle):
    """``angle`` wrapped to (-pi, pi], rad (float arrays: the argument of ``exp(i angle)``)."""
    return np.angle(np.exp(1j * angle))
