"""The sufficiency metric, its gradient and Hessian (paper §3.1.1, Eq 10–15).

Written once for every wrench model and scalar type. ``w`` is (..., n, m),
``G`` is (..., n, m, d), ``H`` is (..., n, m, d, d) (see :mod:`~drake_grasp.base.wrench`);
the task bias ``t`` is (m,) or (..., m).
"""

from __future__ import annotations

import numpy as np

from drake_grasp.base.scalar import dot_last


def residual(w, t):
    """Eq 10: the residual wrench ``rho = t - (1/n) sum_i w_i``, shape (..., m)."""
    w = np.asarray(w)
    n = w.shape[-2]
    return np.asarray(t) - w.sum(axis=-2) / n


def sufficiency(w, t):
    """Eq 10: ``epsilon_S = rho^T rho``, shape (...)."""
    rho = residual(w, t)
    return dot_last(rho, rho)


def sufficiency_gradient(G, rho):
    """Eq 11–12: ``d epsilon_S / d psi_i = -(2/n) G_i^T rho``, shape (..., n, d).

    Args:
        G: (..., n, m, d) contact wrench Jacobians.
        rho: (..., m) residual (Eq 10).
    """
    G = np.asarray(G)
    n = G.shape[-3]
    rho = np.asarray(rho)[..., None, :, None]
    return (-2.0 / n) * (G * rho).sum(axis=-2)


def sufficiency_hessian(G, H, rho):
    """Eq 13–15: the Hessian of ``epsilon_S``, shape (..., n, d, n, d).

    ``d2 eps / dpsi_ia dpsi_jb = (2/n^2) G_ia^T G_jb - delta_ij (2/n) H_iab^T rho``:
    the Gram matrix ``G^T G`` scaled by ``2/n^2`` minus a block-diagonal term
    (Eq 15; diagonal in the plane). Eq 14–15 are correct as printed. Their
    Appendix A.2 instances are not: for two contacts with ``t = 0`` this gives
    ``(1/2) [[-cos d, cos d], [cos d, -cos d]]``, ``d = theta_1 - theta_2`` (Eq 45
    drops the factor 1/2; the determinant is 0, so condition 47 never holds);
    for the moment-closure model in ``r`` it is ``(2/n^2) G^T G`` (printed "just
    ``G^T G``"), only positive semi-definite.
    """
    G = np.asarray(G)
    H = np.asarray(H)
    n, m, d = G.shape[-3:]
    Gf = np.moveaxis(G, -1, -2)  # (..., n, d, m)
    gram = (Gf[..., :, :, None, None, :] * Gf[..., None, None, :, :, :]).sum(axis=-1)
    curvature = (H * np.asarray(rho)[..., None, :, None, None]).sum(axis=-3)  # (..., n, d, d)
    hessian = (2.0 / n**2) * gram
    eye = np.eye(n)
    block = (2.0 / n) * curvature[..., :, :, None, :] * eye[:, None, :, None]
    return hessian - block


def sufficiency_hessian_diagonal(G, H, rho):
    """The diagonal of Eq 14: ``(2/n) (G_ia^T G_ia / n - H_iaa^T rho)``, shape (..., n, d).

    Along one coordinate of one contact, with the others fixed, this is the
    second derivative the regulators of Eq 20–21 and 27 use. ``H=None``
    stands for a model linear in its coordinates (``H = 0``, Eq 25). For the
    planar first-harmonic model it is ``2/n^2 - (2/n)(rho_x cos theta_k +
    rho_y sin theta_k)``; Appendix A.2 prints ``1/n - rho_x cos theta_k -
    rho_y sin theta_k``, which is this only for n = 2.
    """
    G = np.asarray(G)
    n = G.shape[-3]
    d = G.shape[-1]
    gram = (G * G).sum(axis=-2)  # (..., n, d)
    if H is None:
        return (2.0 / n**2) * gram
    H = np.asarray(H)
    diag_h = np.stack([H[..., a, a] for a in range(d)], axis=-1)  # (..., n, m, d)
    curvature = (diag_h * np.asarray(rho)[..., None, :, None]).sum(axis=-2)
    return (2.0 / n) * (gram / n - curvature)
