"""The manipulability index (Eq 38-39) and the max-manipulability model of
Fig 11 (Section 3.2.2).

The index of a digit is the product of the singular values of its Jacobian,
``sqrt(det(J J^T))`` (Yoshikawa; the volume of the manipulability ellipsoid of
Eq 38-39).

The max-manipulability model enumerates the joint configurations of the
digit in its medial plane (theta0 = 0), and keeps at each cell of a
rectangular grid (0.002 m) the configuration with the largest index. Since
Eq 52 and Eq 54 have the form p = (rho sin theta0, y, rho cos theta0) and
``J = R_y(theta0) [[rho, 0], [0, A(theta1..3)]]``, the index does not depend on
theta0: the medial-plane model (y, rho) gives the index of every point of the
workspace, with (theta0, y, rho) from
:func:`~drake_grasp.hand.kinematics.medial_plane_coordinates`.

Smooth interpolation for the gradient dm/dx (Eq 41): the tabulated maximum
(empty cells = 0) is smoothed by a Gaussian of ``smoothing_cells`` cells and
used as the control grid of a uniform bicubic B-spline (C2, so the gradient
is continuous, and the field falls smoothly to zero outside the workspace).
The B-spline is evaluated for float arrays with its analytic gradient, and
for ``AutoDiffXd`` through the same basis functions (the cell is chosen on
the value).

The model is cached on disk (``$DRAKE_GRASP_CACHE`` or
``~/.cache/drake_grasp``) under a hash of every input that shapes it.
"""

from __future__ import annotations

import hashlib
import json
import os
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Optional

import numpy as np

from drake_grasp.hand.kinematics import DigitKinematics, medial_plane_coordinates
from drake_grasp.hand.parameters import ManipulabilityModelParameters

__all__ = [
    "manipulability_index",
    "MaxManipulabilityModel",
    "build_max_manipulability_model",
    "load_or_build_max_manipulability_model",
    "cache_directory",
]

#: Bump when the model's format or algorithm changes (part of the cache key).
MODEL_FORMAT_VERSION = 2


def manipulability_index(J):
    """Manipulability index, Eq 38-39: the product of the singular values of
    J, ``sqrt(det(J J^T))``.

    Args:
        J: (..., 3, k) Jacobian(s), k >= 3; float, AutoDiffXd or Expression.

    Returns:
        (...,) index (m^3/rad^3 for a fingertip Jacobian).
    """
    J = np.asarray(J)
    A = np.matmul(J, np.swapaxes(J, -1, -2))
    det = (
        A[..., 0, 0] * (A[..., 1, 1] * A[..., 2, 2] - A[..., 1, 2] * A[..., 2, 1])
        - A[..., 0, 1] * (A[..., 1, 0] * A[..., 2, 2] - A[..., 1, 2] * A[..., 2, 0])
        + A[..., 0, 2] * (A[..., 1, 0] * A[..., 2, 1] - A[..., 1, 1] * A[..., 2, 0])
    )
    det = np.asarray(det)
    if det.dtype != object:
        det = np.maximum(det, 0.0)  # round-off below zero at singularities
    result = np.sqrt(det)
    return result[()] if isinstance(result, np.ndarray) and result.ndim == 0 else result


def _bspline_basis(t):
    """Uniform cubic B-spline basis B_{-1..2}(t), t in [0, 1) (generic)."""
    t2 = t * t
    t3 = t2 * t
    return [(1 - t) * (1 - t) * (1 - t) / 6, (3 * t3 - 6 * t2 + 4) / 6, (-3 * t3 + 3 * t2 + 3 * t + 1) / 6, t3 / 6]


def _bspline_basis_derivative(t):
    t2 = t * t
    return [-(1 - t) * (1 - t) / 2, (9 * t2 - 12 * t) / 6, (-9 * t2 + 6 * t + 3) / 6, t2 / 2]


def cache_directory() -> Path:
    return Path(os.environ.get("DRAKE_GRASP_CACHE", Path.home() / ".cache" / "drake_grasp"))


@dataclass
class MaxManipulabilityModel:
    """Max-manipulability model of a digit in its medial plane (Fig 11).

    Attributes:
        kind: "finger" or "thumb".
        origin: (2,) (y, rho) of the lower corner of cell (0, 0), m.
        cell_size: m.
        index: (ny, nr) largest index per cell, NaN where no configuration
            reaches.
        configuration: (ny, nr, 3) theta1..theta3 (rad) of that maximum.
        control: (ny + 4, nr + 4) smoothed B-spline control grid (2 cells
            of zero padding on every side).
        abduction_limits: (2,) theta0 range, rad.
        abduction_margin: rad, width of the taper at each abduction limit.
        build_seconds: how long the enumeration took.
    """

    kind: str
    origin: np.ndarray
    cell_size: float
    index: np.ndarray
    configuration: np.ndarray
    control: np.ndarray
    abduction_limits: np.ndarray = None
    abduction_margin: float = 0.1
    build_seconds: float = 0.0

    # Grid ------------------------------------------------------------------
    def cell_centers(self):
        """(y (ny,), rho (nr,)) of the cell centres."""
        ny, nr = self.index.shape
        h = self.cell_size
        return self.origin[0] + (np.arange(ny) + 0.5) * h, self.origin[1] + (np.arange(nr) + 0.5) * h

    def cell_of(self, y, rho):
        """Integer cell indices (clipped to the grid) of medial-plane points."""
        h = self.cell_size
        ny, nr = self.index.shape
        i = np.clip(np.floor((np.asarray(y, float) - self.origin[0]) / h).astype(int), 0, ny - 1)
        j = np.clip(np.floor((np.asarray(rho, float) - self.origin[1]) / h).astype(int), 0, nr - 1)
        return i, j

    def stored_configuration(self, y, rho):
        """theta1..theta3 of the max-index configuration at (y, rho); for a cell
        no configuration reaches, that of the nearest cell that one does."""
        i, j = self.cell_of(y, rho)
        if not hasattr(self, "_nearest"):
            from scipy.ndimage import distance_transform_edt

            _, nearest = distance_transform_edt(np.isnan(self.index), return_indices=True)
            self._nearest = nearest
        ii, jj = self._nearest[0][i, j], self._nearest[1][i, j]
        return self.configuration[ii, jj]

    # Smooth field -----------------------------------------------------------
    def _local(self, y, rho):
        h = self.cell_size
        # Control point k sits at the centre of cell k - 2 (padding of 2).
        u = (y - self.origin[0]) / h - 0.5 + 2
        v = (rho - self.origin[1]) / h - 0.5 + 2
        return u, v

    def value_and_gradient(self, y, rho):
        """Smoothed index and its gradient in the medial plane (float).

        Args:
            y, rho: (...,) medial-plane coordinates, m.

        Returns:
            (m (...,), dm/dy (...,), dm/drho (...,)).
        """
        y = np.asarray(y, float)
        rho = np.asarray(rho, float)
        u, v = self._local(y, rho)
        n0, n1 = self.control.shape
        i = np.floor(u).astype(int)
        j = np.floor(v).astype(int)
        inside = (i >= 1) & (i <= n0 - 3) & (j >= 1) & (j <= n1 - 3)
        i = np.where(inside, i, 1)
        j = np.where(inside, j, 1)
        t, s = u - i, v - j
        Bt, Bs = _bspline_basis(t), _bspline_basis(s)
        dBt, dBs = _bspline_basis_derivative(t), _bspline_basis_derivative(s)
        value = np.zeros_like(y)
        dy = np.zeros_like(y)
        dr = np.zeros_like(y)
        for a in range(4):
            for b in range(4):
                c = self.control[i + a - 1, j + b - 1]
                value = value + Bt[a] * Bs[b] * c
                dy = dy + dBt[a] * Bs[b] * c
                dr = dr + Bt[a] * dBs[b] * c
        h = self.cell_size
        zero = np.zeros_like(value)
        return np.where(inside, value, zero), np.where(inside, dy / h, zero), np.where(inside, dr / h, zero)

    def maximum(self):
        """The largest value of the smoothed field in the medial plane: the
        best cell centre, refined on the B-spline (bounded to that cell's
        neighbours, with the analytic gradient).

        Returns:
            (y, rho, m): where (m, m) and the value there.
        """
        from scipy.optimize import minimize

        y_centres, rho_centres = self.cell_centers()
        values = self.value_and_gradient(y_centres[:, None], rho_centres[None, :])[0]
        i, j = np.unravel_index(np.argmax(values), values.shape)

        h = self.cell_size
        scale = h / values[i, j]  # the value in units of its maximum on the grid, lengths in cells

        def negative(cells):
            m, dm_dy, dm_drho = self.value_and_gradient(start[0] + h * cells[0], start[1] + h * cells[1])
            return -float(m) / values[i, j], -scale * np.array([float(dm_dy), float(dm_drho)])

        start = np.array([y_centres[i], rho_centres[j]])
        solution = minimize(negative, np.zeros(2), jac=True, method="L-BFGS-B", bounds=[(-1.0, 1.0)] * 2,
                            options={"ftol": 1e-15, "gtol": 1e-12})
        best = start + h * solution.x if -solution.fun >= 1.0 else start
        return float(best[0]), float(best[1]), float(self.value_and_gradient(best[0], best[1])[0])

    def value_generic(self, y, rho):
        """Smoothed index at one point for any scalar with a float value
        (float or ``AutoDiffXd``): the cell is chosen on the value."""
        def value_of(x):
            return float(x.value()) if hasattr(x, "value") else float(x)

        u, v = self._local(y, rho)
        i, j = int(np.floor(value_of(u))), int(np.floor(value_of(v)))
        n0, n1 = self.control.shape
        if not (1 <= i <= n0 - 3 and 1 <= j <= n1 - 3):
            return u * 0
        Bt, Bs = _bspline_basis(u - i), _bspline_basis(v - j)
        total = u * 0
        for a in range(4):
            for b in range(4):
                total = total + Bt[a] * Bs[b] * float(self.control[i + a - 1, j + b - 1])
        return total

    def spatial_value_and_gradient(self, p_F):
        """Smoothed index m_i(x_i) and dm_i/dx_i (the "gradient of the
        manipulability-based spatial isotropy metric" of Eq 41) at points in
        the digit frame.

        Args:
            p_F: (..., 3) fingertip positions in the digit frame, m.

        Returns:
            (m (...,), dm/dp (..., 3)).
        """
        p_F = np.asarray(p_F, float)
        theta0, y, rho = medial_plane_coordinates(p_F)
        m, dm_dy, dm_drho = self.value_and_gradient(y, rho)
        window, dwindow = self.abduction_window(theta0)
        safe = np.where(np.abs(rho) > 1e-12, rho, 1.0)
        # d rho/dp = (x, 0, z)/rho; d theta0/dp = (z, 0, -x)/rho^2.
        dm_dx = window * dm_drho * p_F[..., 0] / safe + m * dwindow * p_F[..., 2] / safe**2
        dm_dz = window * dm_drho * p_F[..., 2] / safe - m * dwindow * p_F[..., 0] / safe**2
        gradient = np.stack([dm_dx, window * dm_dy, dm_dz], axis=-1)
        return m * window, gradient

    def abduction_window(self, theta0):
        """Smooth taper (C1 smoothstep) of the model at the abduction limits,
        and its derivative: 1 inside, 0 beyond a limit."""
        theta0 = np.asarray(theta0, float)
        if self.abduction_limits is None:
            return np.ones_like(theta0), np.zeros_like(theta0)
        low, high = self.abduction_limits
        margin = self.abduction_margin

        def step(u):
            u = np.clip(u, 0.0, 1.0)
            return u * u * (3 - 2 * u), 6 * u * (1 - u)

        a, da = step((theta0 - low) / margin)
        b, db = step((high - theta0) / margin)
        return a * b, (da * b - a * db) / margin

    # Storage ------------------------------------------------------------------
    def save(self, path: Path) -> None:
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        temporary = path.with_suffix(".tmp.npz")
        np.savez(temporary, kind=self.kind, origin=self.origin, cell_size=self.cell_size, index=self.index,
                 configuration=self.configuration, control=self.control,
                 abduction_limits=self.abduction_limits, abduction_margin=self.abduction_margin,
                 build_seconds=self.build_seconds)
        os.replace(temporary, path)

    @classmethod
    def load(cls, path: Path) -> "MaxManipulabilityModel":
        with np.load(path, allow_pickle=False) as data:
            return cls(str(data["kind"]), data["origin"], float(data["cell_size"]), data["index"],
                       data["configuration"], data["control"], data["abduction_limits"],
                       float(data["abduction_margin"]), float(data["build_seconds"]))


def _enumeration_grid(digit: DigitKinematics, step: float):
    axes = []
    for j in (1, 2, 3):
        low, high = digit.lower_limits[j], digit.upper_limits[j]
        count = int(np.floor((high - low) / step + 1e-9)) + 1
        axes.append(low + step * np.arange(count))
        if axes[-1][-1] < high - 1e-12:
            axes[-1] = np.append(axes[-1], high)
    return axes


def build_max_manipulability_model(digit: DigitKinematics,
                                   parameters: Optional[ManipulabilityModelParameters] = None
                                   ) -> MaxManipulabilityModel:
    """Enumerate the digit's configurations in the medial plane and keep, at
    each cell, the configuration with the largest index (Section 3.2.2)."""
    from scipy.ndimage import gaussian_filter

    parameters = parameters or ManipulabilityModelParameters()
    start = time.perf_counter()
    h = parameters.cell_size
    reach = float(sum(digit.link_lengths))
    count = int(np.ceil(2 * reach / h)) + 2
    origin = np.array([-(count // 2) * h, -(count // 2) * h])
    axis1, axis2, axis3 = _enumeration_grid(digit, parameters.angle_step)
    t2, t3 = np.meshgrid(axis2, axis3, indexing="ij")
    t2, t3 = t2.ravel(), t3.ravel()
    best = np.full(count * count, -np.inf)
    best_configuration = np.zeros((count * count, 3))
    chunk = max(1, 200_000 // t2.size)
    for first in range(0, len(axis1), chunk):
        t1 = axis1[first:first + chunk]
        theta = np.zeros((len(t1), t2.size, 4))
        theta[..., 1] = t1[:, None]
        theta[..., 2] = t2[None, :]
        theta[..., 3] = t3[None, :]
        theta = theta.reshape(-1, 4)
        p = digit.forward_kinematics(theta)  # theta0 = 0: x = 0, z = rho
        m = manipulability_index(digit.jacobian(theta))
        i = np.floor((p[:, 1] - origin[0]) / h).astype(int)
        j = np.floor((p[:, 2] - origin[1]) / h).astype(int)
        cell = i * count + j
        order = np.lexsort((-m, cell))  # by cell, largest index first
        cell_sorted = cell[order]
        first_of_cell = np.ones(len(order), bool)
        first_of_cell[1:] = cell_sorted[1:] != cell_sorted[:-1]
        winners = order[first_of_cell]
        winner_cells = cell[winners]
        better = m[winners] > best[winner_cells]
        best[winner_cells[better]] = m[winners[better]]
        best_configuration[winner_cells[better]] = theta[winners[better], 1:]
    index = best.reshape(count, count)
    index[~np.isfinite(index)] = np.nan
    filled = np.nan_to_num(index, nan=0.0)
    smoothed = gaussian_filter(filled, parameters.smoothing_cells, mode="constant") if parameters.smoothing_cells > 0 else filled
    control = np.pad(smoothed, 2)
    return MaxManipulabilityModel(digit.kind, origin, h, index, best_configuration.reshape(count, count, 3), control,
                                  np.array([digit.lower_limits[0], digit.upper_limits[0]], float),
                                  parameters.abduction_margin, time.perf_counter() - start)


def model_key(digit: DigitKinematics, parameters: ManipulabilityModelParameters) -> str:
    """Hash of every input of the model (the cache key)."""
    description = {
        "version": MODEL_FORMAT_VERSION,
        "digit": {"kind": digit.kind, "link_lengths": list(digit.link_lengths), "phi": digit.phi,
                  "lower": list(digit.lower_limits), "upper": list(digit.upper_limits)},
        "parameters": asdict(parameters),
    }
    text = json.dumps(description, sort_keys=True, default=float)
    return hashlib.sha256(text.encode()).hexdigest()[:20]


def load_or_build_max_manipulability_model(digit: DigitKinematics,
                                           parameters: Optional[ManipulabilityModelParameters] = None,
                                           directory: Optional[Path] = None) -> MaxManipulabilityModel:
    """The model from the disk cache, built (and stored) if it is not there."""
    parameters = parameters or ManipulabilityModelParameters()
    directory = Path(directory) if directory else cache_directory()
    path = directory / f"max_manipulability_{digit.kind}_{model_key(digit, parameters)}.npz"
    if path.is_file():
        try:
            return MaxManipulabilityModel.load(path)
        except (OSError, ValueError, KeyError):  # a damaged cache file is rebuilt
            pass
    model = build_max_manipulability_model(digit, parameters)
    try:
        model.save(path)
    except OSError:  # read-only cache: still usable in memory
        pass
    return model
