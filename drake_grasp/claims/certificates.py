"""Certificates of non-negativity as exact data, and their exact check (rationals only: no solver, no pydrake).

A certificate is the polynomial identity

    p = sum_i (b_i^T Q_i b_i) g_i + sum_j lambda_j h_j + b_0^T Q_0 b_0

with ``g_i >= 0`` on the region (the constraints: arcs of an angle, or other polynomials),
``h_j = s_j^2 + c_j^2 - 1`` the circles (zero on them), ``b`` monomial bases and ``Q`` positive
semi-definite Gram matrices: on the region every term is non-negative, so ``p >= 0`` there. Every
number is a rational, written as a string (``"-1/2"``, ``"2/9"``). Its JSON form (written beside the
claims report) is::

    {"name": ..., "method": "exact identity" | "rounded SOS (Peyrl-Parrilo)",
     "variables": ["s_d_0", "c_d_0", ...],
     "polynomial": [[e_1, ..., e_k, "p/q"], ...],               # p, exponents in variables' order
     "constraints": [{"constraint": [...terms], "gram": [["p/q", ...], ...], "basis": [[e_1, ..., e_k], ...]}, ...],
     "circles": [{"constraint": [...terms], "multiplier": [...terms]}, ...],
     "free": {"gram": [[...]], "basis": [[...], ...]}}

:func:`verify` checks it exactly: the two sides of the identity are equal polynomials over the
rationals (the difference is the zero polynomial, no tolerance), every Gram matrix is symmetric and
positive semi-definite by an exact LDL^T factorization (:func:`is_positive_semidefinite`), and every
number is a rational string (a float is refused). Any change of a number, of the polynomial or of a
Gram matrix that breaks the identity or the semi-definiteness is rejected.
"""

from __future__ import annotations

from fractions import Fraction

from drake_grasp.claims.exact import from_text, to_text


def terms_to_polynomial(terms) -> dict:
    """``{exponent tuple: Fraction}`` from ``[[e_1, ..., e_k, "p/q"], ...]`` (zero terms dropped)."""
    out: dict = {}
    for term in terms:
        key = tuple(int(e) for e in term[:-1])
        out[key] = out.get(key, Fraction(0)) + from_text(term[-1])
    return {k: v for k, v in out.items() if v != 0}


def polynomial_to_terms(polynomial: dict) -> list:
    """``[[e_1, ..., e_k, "p/q"], ...]`` (sorted) from ``{exponent tuple: rational}``."""
    return sorted([list(k) + [to_text(v)] for k, v in polynomial.items() if v != 0])


def gram_to_text(gram) -> list:
    """A Gram matrix of rationals as rows of strings."""
    return [[to_text(x) for x in row] for row in gram]


def _multiply(p: dict, q: dict) -> dict:
    out: dict = {}
    for ma, ca in p.items():
        for mb, cb in q.items():
            key = tuple(a + b for a, b in zip(ma, mb))
            out[key] = out.get(key, Fraction(0)) + ca * cb
    return out


def _add(p: dict, q: dict, scale=1) -> dict:
    out = dict(p)
    for key, value in q.items():
        out[key] = out.get(key, Fraction(0)) + scale * value
    return {k: v for k, v in out.items() if v != 0}


def read_gram(gram) -> list:
    """The rational matrix of a Gram matrix written as strings (square)."""
    rows = [[from_text(x) for x in row] for row in gram]
    if any(len(row) != len(rows) for row in rows):
        raise ValueError("a Gram matrix is square")
    return rows


def gram_polynomial(gram, basis) -> dict:
    """``b^T Q b`` for the rational Gram matrix ``Q`` and the monomial basis ``b`` (exponent lists)."""
    if len(gram) != len(basis):
        raise ValueError("a Gram matrix and its basis differ in size")
    out: dict = {}
    for i, mi in enumerate(basis):
        for j, mj in enumerate(basis):
            if gram[i][j] != 0:
                key = tuple(int(a) + int(b) for a, b in zip(mi, mj))
                out[key] = out.get(key, Fraction(0)) + gram[i][j]
    return {k: v for k, v in out.items() if v != 0}


def ldl_pivots(matrix) -> list | None:
    """The pivots of an exact LDL^T factorization of a symmetric rational matrix (diagonal pivoting),
    or ``None`` when the matrix is not positive semi-definite.

    At each step the largest remaining diagonal entry is the pivot: a negative one means the matrix is
    not PSD; when all remaining diagonal entries are zero, the rest must be zero (a PSD matrix with a
    zero diagonal entry has a zero row).
    """
    a = [list(row) for row in matrix]
    remaining = list(range(len(a)))
    pivots = []
    while remaining:
        k = max(remaining, key=lambda i: a[i][i])
        pivot = a[k][k]
        if pivot < 0:
            return None
        if pivot == 0:
            if any(a[i][j] != 0 for i in remaining for j in remaining):
                return None
            return pivots + [Fraction(0)] * len(remaining)
        remaining.remove(k)
        pivots.append(pivot)
        for i in remaining:
            factor = a[i][k] / pivot
            if factor:
                for j in remaining:
                    a[i][j] -= factor * a[k][j]
    return pivots


def is_positive_semidefinite(matrix) -> bool:
    """Exactly: ``matrix`` (rationals) is symmetric and positive semi-definite (:func:`ldl_pivots`)."""
    n = len(matrix)
    if any(matrix[i][j] != matrix[j][i] for i in range(n) for j in range(i)):
        return False
    return ldl_pivots(matrix) is not None


def verify(certificate: dict) -> dict:
    """Check a certificate exactly.

    Returns ``{"certified", "identity", "psd", "reason"}``: whether the identity holds exactly (the
    difference of its sides is the zero polynomial), whether every Gram matrix is symmetric and PSD
    (exact LDL^T), and, when not certified, the first reason. A number that is not a rational
    string, or a malformed certificate, makes it not certified (with the reason).
    """
    try:
        difference = terms_to_polynomial(certificate["polynomial"])
        grams = []
        for term in certificate["constraints"]:
            gram = read_gram(term["gram"])
            sigma = gram_polynomial(gram, term["basis"])
            difference = _add(difference, _multiply(sigma, terms_to_polynomial(term["constraint"])), -1)
            grams.append(gram)
        for circle in certificate.get("circles", ()):
            difference = _add(difference, _multiply(terms_to_polynomial(circle["multiplier"]),
                                                    terms_to_polynomial(circle["constraint"])), -1)
        free = certificate.get("free") or {"gram": [], "basis": []}
        gram = read_gram(free["gram"])
        difference = _add(difference, gram_polynomial(gram, free["basis"]), -1)
        grams.append(gram)
    except (KeyError, TypeError, ValueError) as error:
        return {"certified": False, "identity": False, "psd": False, "reason": f"malformed: {error}"}
    identity = not difference
    psd = all(is_positive_semidefinite(g) for g in grams)
    reason = None
    if not identity:
        reason = f"the identity fails in {len(difference)} coefficients"
    elif not psd:
        reason = "a Gram matrix is not symmetric positive semi-definite"
    return {"certified": identity and psd, "identity": identity, "psd": psd, "reason": reason}


def summary(certificate: dict) -> dict:
    """The certificate's name and how it was checked (for the claims JSON; the numbers are in the file).
    A summary is returned as it is."""
    if "polynomial" not in certificate:
        return {k: certificate[k] for k in ("name", "method", "identity", "gram")}
    check = verify(certificate)
    return {"name": certificate["name"], "method": certificate["method"],
            "identity": "exact" if check["identity"] else "fails",
            "gram": "PSD (exact LDL^T)" if check["psd"] else "not PSD"}
