"""Scalar-type helpers for the tests (AutoDiffXd seeding, symbolic variables)."""

import numpy as np


def autodiff_array(values):
    """An object array of AutoDiffXd seeded with the identity (one derivative per element)."""
    from pydrake.autodiffutils import InitializeAutoDiff

    values = np.asarray(values, dtype=float)
    return InitializeAutoDiff(values.reshape(-1)).reshape(values.shape)


def derivatives(array, size):
    """The (shape..., size) derivative array of an AutoDiffXd object array."""
    array = np.asarray(array, dtype=object)
    out = np.zeros(array.shape + (size,))
    for index, item in np.ndenumerate(array):
        d = item.derivatives() if hasattr(item, "derivatives") else np.zeros(size)
        if len(d):
            out[index] = d
    return out


def values(array):
    from drake_grasp.scalar import float_values

    return float_values(array)


def symbolic_array(name, shape):
    from pydrake.symbolic import Expression, Variable

    count = int(np.prod(shape))
    variables = [Variable(f"{name}{i}") for i in range(count)]
    return np.array([Expression(v) for v in variables], dtype=object).reshape(shape), variables


def interior_angles(obj, rng, count, margin=0.05):
    """Random angles that are at least ``margin`` rad away from every vertex."""
    from drake_grasp.objects import ConvexPolygon

    out = []
    while len(out) < count:
        theta = rng.uniform(0, 2 * np.pi)
        if isinstance(obj, ConvexPolygon):
            gaps = np.angle(np.exp(1j * (theta - obj.vertex_angles)))
            if np.min(np.abs(gaps)) < margin:
                continue
        out.append(theta)
    return np.array(out)
