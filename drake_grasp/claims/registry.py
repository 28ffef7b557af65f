"""The claims registry: every claim of the paper that the analysis checks, in the paper's order.

A claim is registered where it is checked: the decorator :func:`claim` on a
check function records the claim's id, section, equations, statement as
printed, method and printed encoding beside the check, e.g.::

    @claim(id="eq21-minimizer", section="§3.1.2", equations=("21",),
           statement="... the solution of (A) satisfying (B) is theta_k* = -tan^-1(A_theta_k / B_theta_k)",
           method="scans (2000 points) of the core's eps_FC along theta_k at 60 random grasps",
           printed=printed_eq21)
    def check_eq21(printed) -> Finding:
        ...

with ``printed_eq21``, the printed formula encoded, defined just above it.
A module's claims are in the order of its checks in the source;
:func:`all_claims` collects the modules in the order of the paper's
sections (:data:`SECTION_MODULES`).
"""

from __future__ import annotations

import importlib
from typing import Callable

from drake_grasp.claims.findings import Claim

#: The modules that contribute claims, in the order of the paper's sections.
SECTION_MODULES = (
    "sufficiency_claims",
    "force_closure_claims",
    "force_closure_gradient_claims",
    "moment_closure_claims",
    "moment_closure_gradient_claims",
    "composition_claims",
    "continuum_claims",
    "manipulability_claims",
    "admissibility_claims",
    "force_closure_hessian_claims",
)

#: The registered claims: module name -> its claims in the order they were registered.
_CLAIMS_BY_MODULE: dict[str, list[Claim]] = {}
#: Claim id -> the check that registered it (``module.function``).
_CHECK_OF_ID: dict[str, str] = {}


def claim(*, id: str, section: str, equations: tuple, statement: str, method: str, printed) -> Callable:
    """Register the decorated check function as the claim ``id`` of its module.

    Args:
        id: short stable identifier (``eq20-phase``), unique over the registry.
        section: the paper's section or appendix (``§3.1.2``, ``App A.2``).
        equations: the paper's equation numbers as strings, or names (``"Fig 3"``).
        statement: the statement as printed.
        method: how it is checked.
        printed: the printed formula or predicate, encoded (what the check is given).

    Returns the check unchanged. Running a module again (``importlib.reload``)
    replaces its claims in place.

    Raises:
        ValueError: when another check already registered ``id``.
    """

    def register(check: Callable) -> Callable:
        where = f"{check.__module__}.{check.__qualname__}"
        entry = Claim(id, section, tuple(equations), statement, method, printed, check)
        known = _CHECK_OF_ID.get(id)
        if known is not None and known != where:
            raise ValueError(f"duplicate claim id {id!r}: checked by {known} and by {where}")
        claims = _CLAIMS_BY_MODULE.setdefault(check.__module__, [])
        if known is None:
            _CHECK_OF_ID[id] = where
            claims.append(entry)
        else:
            claims[[c.id for c in claims].index(id)] = entry
        return check

    return register


def module_claims(name: str) -> list[Claim]:
    """The claims of the module ``name`` of :data:`SECTION_MODULES` (imported here), in source order."""
    module = importlib.import_module(f"{__package__}.{name}")
    return list(_CLAIMS_BY_MODULE.get(module.__name__, ()))


def all_claims() -> list[Claim]:
    """Every registered claim, section by section (ids are unique)."""
    return [c for name in SECTION_MODULES for c in module_claims(name)]


def get_claim(claim_id: str) -> Claim:
    """The claim called ``claim_id``.

    Raises:
        ValueError: for an unknown id, listing the known ones.
    """
    claims = all_claims()
    for entry in claims:
        if entry.id == claim_id:
            return entry
    raise ValueError(f"unknown claim {claim_id!r}; known claims: {', '.join(c.id for c in claims)}")
