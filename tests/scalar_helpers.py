"""Helpers shared by the tests: scalar types (AutoDiffXd seeding, symbolic variables),
central differences, random contact configurations, one step of a Diagram and the
one-line errors of the command line."""

import subprocess
import sys

import numpy as np
import pytest

#: Drake's Expression arithmetic raises the floating-point "invalid" flag that numpy reports
#: after object-array operations; the values are unaffected.
SYMBOLIC_FLAG_NOISE = pytest.mark.filterwarnings("ignore:invalid value encountered:RuntimeWarning")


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
    from drake_grasp.base.scalar import float_values

    return float_values(array)


def symbolic_array(name, shape):
    from pydrake.symbolic import Expression, Variable

    count = int(np.prod(shape))
    variables = [Variable(f"{name}{i}") for i in range(count)]
    return np.array([Expression(v) for v in variables], dtype=object).reshape(shape), variables


def interior_angles(obj, rng, count, margin=0.05):
    """Random angles that are at least ``margin`` rad away from every vertex."""
    from drake_grasp.claims.models import interior_angles as package_interior_angles

    return package_interior_angles(obj, rng, count, margin)


def central_differences(function, x, h=1e-7):
    """The (function(x).size, x.size) Jacobian of ``function`` at the float array ``x`` by
    central differences with step ``h``."""
    x = np.asarray(x, dtype=float)
    columns = []
    for j in range(x.size):
        step = np.zeros(x.size)
        step[j] = h
        step = step.reshape(x.shape)
        columns.append((np.ravel(function(x + step)) - np.ravel(function(x - step))) / (2 * h))
    return np.stack(columns, axis=-1)


def random_spatial_psi(rng, shape, elevation=1.0, past_poles=False):
    """Random contact coordinates (shape..., 2) on a solid: theta uniform in [0, 2 pi), sin(phi)
    uniform in [-elevation, elevation]; with ``past_poles`` half of them are written past the
    pole (theta + pi, pi - phi), the same directions."""
    theta = rng.uniform(0, 2 * np.pi, shape)
    phi = np.arcsin(rng.uniform(-elevation, elevation, shape))
    if past_poles:
        flip = rng.uniform(size=shape) < 0.5
        theta, phi = np.where(flip, theta + np.pi, theta), np.where(flip, np.pi - phi, phi)
    return np.stack([theta, phi], axis=-1)


def planar_twin(prism):
    """The prism's base polygon with the prism's moment normalization L."""
    from drake_grasp.geometry.polygons import ConvexPolygon

    twin = ConvexPolygon(prism.base.vertices, name=prism.base.name)
    twin.moment_arm = prism.moment_arm
    return twin


def one_control_step(diagram, psi):
    """psi after one periodic update of an estimator Diagram (any scalar type) from ``psi``."""
    context = diagram.CreateDefaultContext()
    integrator = diagram.GetSubsystemByName("contact_configuration")
    integrator.GetMyContextFromRoot(context).SetDiscreteState(0, psi)
    return diagram.EvalUniquePeriodicDiscreteUpdate(context).get_vector(0).CopyToVector()


def assert_one_line_error(arguments, fragment):
    """``drake-grasp ARGUMENTS`` in a fresh process exits with status 2 and one line on
    stderr that contains ``fragment``, no traceback."""
    completed = subprocess.run([sys.executable, "-m", "drake_grasp.cli", *arguments], capture_output=True, text=True)
    assert completed.returncode == 2
    lines = completed.stderr.strip().splitlines()
    assert len(lines) == 1, completed.stderr
    assert fragment in lines[0]
    assert "Traceback" not in completed.stderr
