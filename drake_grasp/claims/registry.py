"""The claims registry: every claim of the paper that the analysis checks, in the paper's order."""

from __future__ import annotations

from .findings import Claim

#: The modules that contribute claims, in the order of the paper's sections.
SECTION_MODULES = (
    "sufficiency_claims",
    "force_closure_claims",
    "moment_closure_claims",
    "composition_claims",
    "continuum_claims",
    "manipulability_claims",
    "admissibility_claims",
)


def all_claims() -> list[Claim]:
    """Every registered claim (ids are unique)."""
    import importlib

    claims = []
    for name in SECTION_MODULES:
        claims.extend(importlib.import_module(f"{__package__}.{name}").claims())
    ids = [c.id for c in claims]
    duplicates = sorted({i for i in ids if ids.count(i) > 1})
    if duplicates:
        raise RuntimeError(f"duplicate claim ids: {', '.join(duplicates)}")
    return claims


def get_claim(claim_id: str) -> Claim:
    """The claim called ``claim_id``.

    Raises:
        ValueError: for an unknown id, listing the known ones.
    """
    for claim in all_claims():
        if claim.id == claim_id:
            return claim
    raise ValueError(f"unknown claim {claim_id!r}; known claims: {', '.join(c.id for c in all_claims())}")
