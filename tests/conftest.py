"""Shared test set-up: headless matplotlib and scalar-type helpers."""

import os

os.environ.setdefault("MPLBACKEND", "Agg")

import numpy as np  # noqa: E402
import pytest  # noqa: E402


@pytest.fixture(scope="session", autouse=True)
def figure_cache(tmp_path_factory):
    """The figures the tests draw are kept in a folder of this session, not the user's cache."""
    folder = tmp_path_factory.mktemp("figure-cache")
    previous = os.environ.get("DRAKE_GRASP_FIGURE_CACHE")
    os.environ["DRAKE_GRASP_FIGURE_CACHE"] = str(folder)
    yield folder
    if previous is None:
        os.environ.pop("DRAKE_GRASP_FIGURE_CACHE", None)
    else:
        os.environ["DRAKE_GRASP_FIGURE_CACHE"] = previous


@pytest.fixture
def rng():
    return np.random.default_rng(20261212)


# Hypothesis: the property tests run a few derandomized examples by default (the whole suite
# stays fast and reproducible); DRAKE_GRASP_HYPOTHESIS=thorough runs many more (CI runs both).
from hypothesis import HealthCheck, settings  # noqa: E402

_HYPOTHESIS_COMMON = dict(deadline=None, derandomize=True, database=None, print_blob=True,
                          suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much,
                                                 HealthCheck.function_scoped_fixture])
settings.register_profile("fast", max_examples=12, **_HYPOTHESIS_COMMON)
settings.register_profile("thorough", max_examples=200, **_HYPOTHESIS_COMMON)
settings.load_profile(os.environ.get("DRAKE_GRASP_HYPOTHESIS", "fast"))
