"""Reproducible on every machine (docs/design.md, "Reproducibility"): the tested dependency ranges,
the lock the Quick start installs through, and the numerical environment each committed summary
records."""

from __future__ import annotations

import json
import re
import tomllib
from pathlib import Path

import pytest
from analysis_scripts import analysis_script
from packaging.requirements import Requirement

from drake_grasp.reports.sources import SOURCES

ROOT = Path(__file__).resolve().parents[1]


lock = analysis_script("lock_dependencies")
docs_results = analysis_script("docs_results")


def requirements() -> list:
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    listed = project["dependencies"] + [r for extra in project["optional-dependencies"].values() for r in extra]
    return [Requirement(r) for r in listed if not r.startswith("drake_grasp")]


def test_every_dependency_has_a_tested_range_with_an_upper_bound():
    for requirement in requirements():
        operators = {spec.operator for spec in requirement.specifier}
        assert ">=" in operators and "<" in operators, f"{requirement}: give the tested range, lower and upper"


def test_the_lock_pins_every_dependency_inside_its_range():
    pins = lock.read_lock()
    assert len(pins) >= 40  # the whole resolved set of .[test], not only the direct dependencies
    for requirement in requirements():
        name = lock.canonical(requirement.name)
        assert name in pins, f"{name} is not in constraints.txt"
        assert requirement.specifier.contains(pins[name], prereleases=True), (name, pins[name], str(requirement))
    assert not {"drake-grasp", "pip", "setuptools"} & set(pins)


def test_the_lock_check_names_each_package_off_the_lock():
    from importlib import metadata

    numpy = metadata.version("numpy")
    assert lock.mismatches({"numpy": numpy}) == []
    assert lock.mismatches({"numpy": "0.0.1", "no-such-package-here": "1.0"}) == [
        ("no-such-package-here", "1.0", None), ("numpy", "0.0.1", numpy)]


def test_both_quick_start_commands_and_ci_install_through_the_lock():
    text = (ROOT / "README.md").read_text()
    block = text.split("## Quick start", 1)[1].split("```", 2)[1]
    commands = [line for line in block.splitlines()[1:] if line.strip()]
    assert len(commands) == 2
    for command in commands:
        assert re.search(r"\.venv/bin/pip install -c constraints\.txt ", command), command
    assert commands[1] in (ROOT / ".ci" / "run").read_text()


def test_the_numerical_environment_names_versions_and_the_blas_kernel():
    from drake_grasp.base.environment import NUMERICAL_PACKAGES, differences, numerical_environment

    here = numerical_environment()
    for package in NUMERICAL_PACKAGES:
        assert re.fullmatch(r"\d+(\.\d+)+.*", here[package]), (package, here[package])
    assert here["blas_kernel"] not in ("", None)
    other = {**here, "scipy": "1.0.0", "blas_kernel": "Prescott", "python": "3.99.0"}
    assert differences(other, here) == {"scipy": ("1.0.0", here["scipy"]), "blas_kernel": ("Prescott",
                                                                                          here["blas_kernel"])}
    assert differences(here, here) == {}


def test_every_committed_summary_records_its_environment():
    recorded = docs_results.load_environments()
    assert set(recorded) == set(SOURCES)
    for source, environment in recorded.items():
        assert {"drake", "numpy", "scipy", "trimesh", "blas_kernel"} <= set(environment), source


def test_the_check_names_the_results_made_in_another_environment(monkeypatch, capsys):
    from drake_grasp.base.environment import numerical_environment

    here = numerical_environment()
    elsewhere = {source: dict(here) for source in SOURCES}
    elsewhere["reflex"] = {**here, "blas_kernel": "Prescott", "numpy": "2.3.0"}
    del elsewhere["sweep"]
    monkeypatch.setattr(docs_results, "load_environments", lambda: elsewhere)
    lines = docs_results.environment_report()
    by_source = {line.split(":", 1)[0]: line for line in lines}
    assert set(by_source) == {"reflex", "sweep"}
    assert by_source["reflex"].startswith("reflex: made with numpy 2.3.0 here ") and "blas_kernel Prescott" in by_source["reflex"]
    assert by_source["sweep"].startswith("sweep: no recorded environment")
    monkeypatch.setattr(docs_results, "stale_files", lambda: [])
    assert docs_results.main(["--check"]) == 0
    out = capsys.readouterr().out
    assert "environment: reflex: made with" in out and "generated files and pages current" in out


@pytest.mark.parametrize("source", ["experiment", "spatial_grasps"])
def test_the_spread_was_measured_where_the_summaries_were_made(source):
    """The spread's baseline is the environment the summaries were made in (same versions and
    kernel), so that a recomputation here compares against the spread of other machines."""
    from drake_grasp.base.environment import differences

    spread = json.loads((ROOT / "docs" / "results" / "data" / "spread.json").read_text())
    assert differences(spread["made_in"], docs_results.load_environments()[source]) == {}
