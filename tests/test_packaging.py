"""Packaging: every subpackage is installed, the README's commands and CI agree."""

import re
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_every_subpackage_is_listed_in_pyproject():
    config = tomllib.loads((ROOT / "pyproject.toml").read_text())
    listed = set(config["tool"]["setuptools"]["packages"])
    found = {".".join(p.parent.relative_to(ROOT).parts) for p in (ROOT / "drake_grasp").rglob("__init__.py")}
    assert found <= listed, f"missing from pyproject packages: {sorted(found - listed)}"
    assert config["project"]["scripts"]["drake-grasp"] == "drake_grasp.cli:main"


def _quick_start_commands():
    text = (ROOT / "README.md").read_text()
    section = re.search(r"(?ims)^#+\s*quick\s*start.*?$(.*?)(?=^#+\s|\Z)", text).group(1)
    blocks = re.findall(r"```[a-z]*\n(.*?)```", section, re.S)
    return [line.strip() for block in blocks for line in block.splitlines()
            if line.strip() and not line.strip().startswith("#")]


def test_readme_quick_start_has_two_commands_and_ci_runs_the_second():
    commands = _quick_start_commands()
    assert len(commands) == 2
    assert "drake-grasp" in commands[0] and "pytest" in commands[1]
    assert commands[1] in (ROOT / ".ci" / "run").read_text()


def _requirement_name(requirement: str) -> tuple[str, set]:
    """``(normalized name, extras)`` of a requirement such as ``"dask[distributed]>=2024.1"``."""
    match = re.match(r"\s*([A-Za-z0-9._-]+)\s*(?:\[([^\]]*)\])?", requirement)
    name = re.sub(r"[-_.]+", "-", match.group(1)).lower()
    return name, {extra.strip() for extra in (match.group(2) or "").split(",") if extra.strip()}


def test_the_test_extra_pulls_the_cluster_extra_and_dask_distributed():
    config = tomllib.loads((ROOT / "pyproject.toml").read_text())
    extras = config["project"]["optional-dependencies"]
    own = _requirement_name(config["project"]["name"])[0]
    test = [_requirement_name(requirement) for requirement in extras["test"]]
    assert (own, {"cluster"}) in test or set(extras["cluster"]) <= set(extras["test"]), extras["test"]
    assert ("dask", {"distributed"}) in [_requirement_name(requirement) for requirement in extras["cluster"]]
    assert {"pytest", "hypothesis"} <= {name for name, _ in test}
    assert '".[test]"' in _quick_start_commands()[1]


def test_every_subcommand_module_is_importable_and_registers():
    from drake_grasp.cli import SUBCOMMAND_MODULES, build_parser

    parser = build_parser()
    choices = parser._subparsers._group_actions[0].choices
    assert len(choices) == len(SUBCOMMAND_MODULES)
