"""Sum-of-squares certificates as data, and their check with numpy alone (no solver, no pydrake).

A certificate of :func:`~drake_grasp.claims.sos.certify_nonnegative` is the identity

    p = sum_i (b_i^T Q_i b_i) g_i + sum_j lambda_j h_j + b_0^T Q_0 b_0

with ``g_i >= 0`` the arcs, ``h_j = s_j^2 + c_j^2 - 1`` the circles (zero on them), ``b`` monomial
bases and ``Q`` positive semi-definite Gram matrices: on the arcs every term is non-negative, so
``p >= 0`` there. Its JSON form (written beside the claims report) is::

    {"name": ..., "variables": ["s_d_0", "c_d_0", ...],
     "polynomial": [[e_1, ..., e_k, coefficient], ...],          # p, exponents in variables' order
     "arcs": [{"constraint": [...terms], "gram": [[...]], "basis": [[e_1, ..., e_k], ...]}, ...],
     "circles": [{"constraint": [...terms], "multiplier": [...terms]}, ...],
     "free": {"gram": [[...]], "basis": [[...], ...]},
     "residual": ..., "min_gram_eigenvalue": ...}

:func:`verify` recomputes the largest coefficient of the difference of the two sides and the
smallest eigenvalue of every Gram matrix from those numbers only.
"""

from __future__ import annotations

import numpy as np

#: A certificate is accepted when the identity holds to this in every coefficient ...
RESIDUAL_TOLERANCE = 1e-6
#: ... and every Gram matrix has eigenvalues at or above minus this.
GRAM_TOLERANCE = 1e-7


def terms_to_polynomial(terms) -> dict:
    """``{exponent tuple: coefficient}`` from ``[[e_1, ..., e_k, coefficient], ...]``."""
    out: dict = {}
    for term in terms:
        key = tuple(int(e) for e in term[:-1])
        out[key] = out.get(key, 0.0) + float(term[-1])
    return out


def _multiply(p: dict, q: dict) -> dict:
    out: dict = {}
    for ma, ca in p.items():
        for mb, cb in q.items():
            key = tuple(a + b for a, b in zip(ma, mb))
            out[key] = out.get(key, 0.0) + ca * cb
    return out


def _add(p: dict, q: dict, scale: float = 1.0) -> dict:
    out = dict(p)
    for key, value in q.items():
        out[key] = out.get(key, 0.0) + scale * value
    return out


def gram_polynomial(gram, basis) -> dict:
    """``b^T Q b`` for the Gram matrix ``Q`` and the monomial basis ``b`` (exponent lists)."""
    gram = np.asarray(gram, dtype=float)
    out: dict = {}
    for i, mi in enumerate(basis):
        for j, mj in enumerate(basis):
            if gram[i, j] != 0.0:
                key = tuple(int(a) + int(b) for a, b in zip(mi, mj))
                out[key] = out.get(key, 0.0) + float(gram[i, j])
    return out


def verify(certificate: dict) -> dict:
    """Check a certificate's identity and Gram matrices with numpy alone.

    Returns ``{"residual", "min_gram_eigenvalue", "certified"}``: the largest coefficient of
    ``p - (sum of the multiplied terms)``, the smallest eigenvalue over the (symmetrized) Gram
    matrices, and whether both are within :data:`RESIDUAL_TOLERANCE` and :data:`GRAM_TOLERANCE`.
    """
    difference = terms_to_polynomial(certificate["polynomial"])
    grams = []
    for arc in certificate["arcs"]:
        sigma = gram_polynomial(arc["gram"], arc["basis"])
        difference = _add(difference, _multiply(sigma, terms_to_polynomial(arc["constraint"])), -1.0)
        grams.append(arc["gram"])
    for circle in certificate["circles"]:
        difference = _add(difference, _multiply(terms_to_polynomial(circle["multiplier"]),
                                                terms_to_polynomial(circle["constraint"])), -1.0)
    free = certificate["free"]
    difference = _add(difference, gram_polynomial(free["gram"], free["basis"]), -1.0)
    grams.append(free["gram"])
    residual = max((abs(c) for c in difference.values()), default=0.0)
    smallest = min(float(np.linalg.eigvalsh(0.5 * (np.asarray(g) + np.asarray(g).T)).min()) for g in grams)
    return {"residual": residual, "min_gram_eigenvalue": smallest,
            "certified": bool(residual <= RESIDUAL_TOLERANCE and smallest >= -GRAM_TOLERANCE)}
