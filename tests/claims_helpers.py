"""Shared state of the claims tests: the whole analysis, run once per test session."""

import functools


@functools.lru_cache(maxsize=1)
def full_analysis():
    """The complete claims analysis (every claim and the closed loop), computed once."""
    from drake_grasp.claims.report import run_analysis

    return run_analysis()


def entries_by_id():
    return {entry["id"]: entry for entry in full_analysis().entries}
