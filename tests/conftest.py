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
