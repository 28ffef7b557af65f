"""The documentation holds: every Python example of docs/*.md runs, the tutorial notebook executes,
every command of the README and of docs/*.md runs as written after the Quick start (it parses with
the real parser; the scripts exist), local links and anchors resolve, and the pages say what the
code is (the object interface, the commands, the docstrings' citations)."""

from __future__ import annotations

import importlib.util
import os
import re
import shlex
import sys
import types
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
README = ROOT / "README.md"
PAGES = [README] + sorted(DOCS.glob("*.md"))
FENCE = re.compile(r"^```(?P<language>[\w-]*)\n(?P<body>.*?)^```", re.S | re.M)
SHELL = {"sh", "bash", "shell", "console"}
#: What a page may run besides the project's own commands: the Quick start's set-up, the tests and
#: the Dask scheduler and workers of the cluster extra (docs/cluster.md).
SETUP = (("python3.11", "-m", "venv", ".venv"), (".venv/bin/pip", "install"), ("source", ".venv/bin/activate"),
         (".venv/bin/python", "-m", "pytest"), (".venv/bin/dask", "scheduler"), (".venv/bin/dask", "worker"))


def fenced(path: Path, languages) -> list:
    return [m.group("body") for m in FENCE.finditer(path.read_text()) if m.group("language") in languages]


def prose(path: Path) -> str:
    """The page without its fenced blocks."""
    return FENCE.sub("", path.read_text())


def shell_commands(block: str) -> list:
    """The commands of a shell block: continuations joined, comments and prompts dropped, split at
    ``&&``, ``||``, ``;`` and ``|``."""
    commands = []
    for line in block.replace("\\\n", " ").splitlines():
        line = line.strip()
        if line.startswith("$ "):
            line = line[2:]
        lexer = shlex.shlex(line, posix=True, punctuation_chars=";&|")
        lexer.whitespace_split = True
        lexer.commenters = "#"
        current = []
        for token in lexer:
            if token in (";", "&&", "||", "|", "&"):
                commands.append(current)
                current = []
            else:
                current.append(token)
        commands.append(current)
    return [command for command in commands if command]


def _script_parser(path: Path):
    spec = importlib.util.spec_from_file_location(f"docs_script_{path.stem}", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.build_parser()


def check_command(tokens) -> str | None:
    """Why ``tokens`` would not run after the Quick start (None if it would)."""
    from drake_grasp.cli import build_parser

    if any(tuple(tokens[:len(setup)]) == setup for setup in SETUP):
        return None
    program, arguments = tokens[0], tokens[1:]
    parser = None
    if program == ".venv/bin/drake-grasp":
        parser = build_parser()
    elif program == ".venv/bin/python" and arguments and arguments[0].startswith("analysis/"):
        script = ROOT / arguments[0]
        if not script.is_file():
            return f"no script {arguments[0]}"
        parser, arguments = _script_parser(script), arguments[1:]
    elif program == ".venv/bin/python" and arguments[:1] == ["-m"] and len(arguments) > 1 \
            and arguments[1].startswith("drake_grasp"):
        if importlib.util.find_spec(arguments[1]) is None:
            return f"no module {arguments[1]}"
        return None
    if parser is None:
        return "not a command of this project written to run after the Quick start (.venv/bin/...)"
    try:
        parser.parse_args(arguments)
    except SystemExit:
        return "its options do not parse"
    return None


def documented_commands() -> list:
    """``(page, command tokens)`` of every shell line and every inline command of the pages."""
    found = []
    for page in PAGES:
        for block in fenced(page, SHELL):
            found += [(page, tokens) for tokens in shell_commands(block)]
        text = re.sub(r"(`{2,}).+?\1", "", prose(page))  # spans fenced by several backticks
        spans = re.findall(r"`([^`]+)`", text)  # a span may run over a line break
        indented = re.findall(r"^ {4,}(\S.*)$", text, re.M)  # indented code blocks
        for span in spans + indented:
            words = span.split()
            # A command: not the name of a program (`drake-grasp`, `.venv/bin/python`), a folder or
            # a message the program prints (`drake-grasp estimate: error:`).
            if len(words) > 1 and not words[1].endswith(":") and (
                    words[0] in ("drake-grasp", "python", "python3") or words[0].startswith(".venv/bin/")):
                found += [(page, tokens) for tokens in shell_commands(span)]
    return found


COMMANDS = documented_commands()


def test_the_pages_document_commands():
    assert len(COMMANDS) > 30
    assert {page.name for page, _ in COMMANDS} >= {"README.md", "estimator.md", "experiments.md", "hand.md",
                                                  "spatial.md", "claims.md", "design.md"}


@pytest.mark.parametrize("page, tokens", COMMANDS, ids=lambda value: " ".join(value)[:70]
                         if isinstance(value, list) else value.name)
def test_every_documented_command_runs_after_the_quick_start(page, tokens, capsys):
    problem = check_command(tokens)
    capsys.readouterr()
    assert problem is None, f"{page.relative_to(ROOT)}: `{' '.join(tokens)}`: {problem}"


def test_the_command_check_refuses_what_would_not_run():
    assert check_command(["drake-grasp", "objects"]) is not None  # not on PATH in a clean shell
    assert check_command(["python", "analysis/bench_step.py"]) is not None
    assert check_command([".venv/bin/drake-grasp", "estimate", "--no-such-option"]) is not None
    assert check_command([".venv/bin/python", "analysis/no_such_script.py"]) is not None
    assert check_command([".venv/bin/python", "analysis/bench_hand.py", "--skip-loop", "--bogus"]) is not None
    assert check_command([".venv/bin/drake-grasp", "experiment", "--objects", "solids", "--contacts", "3", "4"]) is None
    assert shell_commands("a --x 1 && b # c\n$ d \\\n  --e") == [["a", "--x", "1"], ["b"], ["d", "--e"]]


def test_the_readme_is_a_front_page_with_a_table_of_every_command():
    from drake_grasp.cli import SUBCOMMAND_MODULES

    text = README.read_text()
    assert len(text.splitlines()) <= 250
    commands = text.split("## Commands", 1)[1].split("\n## ", 1)[0]
    table = [line for line in commands.splitlines() if line.startswith("| `")]
    for module in SUBCOMMAND_MODULES:
        name = module.rsplit(".", 1)[-1]
        assert any(f"`.venv/bin/drake-grasp {name}" in line for line in table), name
    for script in sorted((ROOT / "analysis").glob("*.py")):
        assert any(f"`.venv/bin/python analysis/{script.name}" in line for line in table), script.name
    for page in sorted(DOCS.glob("*.md")) + [DOCS / "tutorial.ipynb"]:
        assert f"(docs/{page.name})" in text, page.name


def test_no_page_is_left_with_a_placeholder():
    for page in PAGES:
        assert "⟪" not in page.read_text(), page.name


# ----------------------------------------------------------------------------
# Examples.


def python_examples() -> list:
    return [(page, blocks) for page in PAGES if (blocks := fenced(page, {"python"}))]


def python_blocks() -> list:
    """``(page, index, block)`` of every Python block of the pages."""
    return [(page, index, block) for page, blocks in python_examples() for index, block in enumerate(blocks)]


@pytest.mark.parametrize("page, index, block", python_blocks(),
                         ids=[f"{page.name}-{index + 1}" for page, index, _ in python_blocks()])
def test_each_python_example_runs_alone_in_a_fresh_interpreter(page, index, block, tmp_path):
    """A block copied alone runs: its imports and names are its own (a fresh interpreter each)."""
    import subprocess

    path = os.environ.get("PYTHONPATH")
    environment = {**os.environ, "MPLBACKEND": "Agg",
                   "PYTHONPATH": str(ROOT) + (os.pathsep + path if path else "")}
    run = subprocess.run([sys.executable, "-c", block], cwd=tmp_path, env=environment, capture_output=True,
                         text=True)
    where = f"{page.relative_to(ROOT)} (python block {index + 1})"
    assert run.returncode == 0, f"{where} alone: {run.stderr.strip().splitlines()[-1:]}"
    assert run.stdout.strip() or "assert " in block, f"{where} prints or asserts what it shows"


@pytest.mark.parametrize("page, blocks", python_examples(), ids=lambda value: getattr(value, "name", ""))
def test_the_python_examples_of_a_page_run_in_order(page, blocks, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    module = types.ModuleType(f"docs_{page.stem}")  # the page's examples run as one module
    monkeypatch.setitem(sys.modules, module.__name__, module)
    for index, block in enumerate(blocks):
        code = compile(block, f"{page.relative_to(ROOT)} (python block {index + 1})", "exec")
        exec(code, module.__dict__)  # noqa: S102 - the documentation's own examples
    assert capsys.readouterr().out.strip(), "the examples print what they show"


def test_the_api_page_covers_what_the_library_is_for():
    text = (DOCS / "api.md").read_text()
    for name in ("build_estimator_diagram", "simulate_estimator", "add_wrench_closure", "DiagramBuilder",
                 "MultibodyPlant", "estimate(", "frictionless_equilibrium", "force_closure_quality", "get_claim"):
        assert name in text, name


def test_the_api_page_lists_every_field_of_the_public_records_as_the_code_defines_them():
    import dataclasses
    import importlib

    from drake_grasp.reports.api_records import API_RECORDS, docstring_attributes, rendered_api_records

    text = (DOCS / "api.md").read_text()
    bodies = rendered_api_records()
    classes = {name for _, _, names in API_RECORDS for name in names}
    assert {"EstimateResult", "EstimatorDiagram", "GraspResult", "GraspParameters", "EstimatorParameters"} <= classes
    for block, module, names in API_RECORDS:
        assert f"<!-- BEGIN generated {block} -->\n\n{bodies[block]}\n<!-- END generated {block} -->" in text, (
            f"{block} is stale; re-render with: .venv/bin/python analysis/docs_results.py")
        for name in names:
            cls = getattr(importlib.import_module(module), name)
            meanings = docstring_attributes(cls)
            fields = [field.name for field in dataclasses.fields(cls) if field.repr or field.name in meanings]
            assert fields and set(fields) <= set(meanings), (name, sorted(set(fields) - set(meanings)))
            assert set(meanings) <= {field.name for field in dataclasses.fields(cls)}, name  # no stale entries
            for field in fields:
                assert f"| `{field}` |" in bodies[block], (name, field)


def test_the_attributes_of_a_docstring_are_read_with_their_continuations():
    from drake_grasp.reports.api_records import docstring_attributes

    class Record:
        """A record.

        Attributes:
            a, b: the first ``two``
                (continued, :class:`~x.y.Z`).
            c: a | b.

        Not an attribute: text.
        """

    assert docstring_attributes(Record) == {"a": "the first `two` (continued, `Z`).",
                                                         "b": "the first `two` (continued, `Z`).",
                                                         "c": "a \\| b."}


def _calls(text: str) -> list:
    """``(name, [argument, ...])`` of every inline span of the prose written as a call of a public
    name (one level of parentheses inside)."""
    import drake_grasp

    calls = []
    for name, arguments in re.findall(r"`([A-Za-z_]\w*)\(((?:[^`()]|\([^`()]*\))*)\)`", FENCE.sub("", text)):
        if name in drake_grasp.__all__:
            calls.append((name, [a.strip() for a in re.split(r",(?![^()]*\))", arguments) if a.strip()]))
    return calls


def _parameters(value) -> list:
    """The parameter names of a function, a class, or a Drake template system's ``_construct``."""
    import inspect

    target = getattr(value, "_construct", value)
    return [p for p in inspect.signature(target).parameters if p not in ("self", "converter")]


def call_problems(name: str, arguments: list) -> list:
    """How the written call ``name(arguments)`` disagrees with the signature of ``name``: a keyword
    it does not take, a positional placeholder that is not the parameter's name at its place."""
    import drake_grasp

    value = getattr(drake_grasp, name)
    parameters = _parameters(value[None] if name.endswith("_") else value)
    problems = []
    for position, argument in enumerate(arguments):
        if argument in ("...", "…"):
            break
        if "=" in argument:
            keyword = argument.split("=", 1)[0].strip()
            if keyword not in parameters:
                problems.append(f"{name}: no parameter {keyword}")
        elif re.fullmatch(r"[a-z_]\w*", argument) and parameters[position:position + 1] != [argument]:
            problems.append(f"{name}: argument {position + 1} is {parameters[position:position + 1]}, not {argument}")
    return problems


def test_the_calls_the_api_page_writes_match_the_signatures():
    calls = _calls((DOCS / "api.md").read_text())
    assert {"run_grasp", "LuceParameters", "ContactConfigurationIntegrator"} <= {name for name, _ in calls}
    assert [problem for name, arguments in calls for problem in call_problems(name, arguments)] == []
    assert _calls("`run_grasp(object_name, fingers, grasp=GraspParameters(hold_time=1, standoff=2))`") == [
        ("run_grasp", ["object_name", "fingers", "grasp=GraspParameters(hold_time=1, standoff=2)"])]
    assert call_problems("run_grasp", ["object_name", "fingers"]) == [
        "run_grasp: argument 2 is ['num_contacts'], not fingers"]
    assert call_problems("estimate", ["obj", "theta0", "trials=3"]) == ["estimate: no parameter trials"]


def test_every_name_the_examples_import_from_the_package_is_public():
    import drake_grasp

    imported = set()
    for page, blocks in python_examples():
        for block in blocks:
            for names in re.findall(r"^from drake_grasp import \(?([^)]*?)\)?$", block, re.M | re.S):
                imported |= {name.strip() for name in names.replace("\n", ",").split(",") if name.strip()}
    assert imported and imported <= set(drake_grasp.__all__), sorted(imported - set(drake_grasp.__all__))


def test_the_tutorial_notebook_executes_and_is_committed_without_outputs(tmp_path, monkeypatch):
    import nbformat
    from nbclient import NotebookClient

    notebook = nbformat.read(DOCS / "tutorial.ipynb", as_version=4)
    nbformat.validate(notebook)
    code = [cell for cell in notebook.cells if cell.cell_type == "code"]
    assert len(code) >= 6
    assert all(cell.outputs == [] and cell.execution_count is None for cell in code), "strip the outputs"
    text = " ".join(cell.source for cell in code)
    for name in ("get_object", "force_closure", "moment_closure", "make_composition", "build_estimator_diagram",
                 "simulate_estimator", "plt."):
        assert name in text, name
    path = os.environ.get("PYTHONPATH")
    monkeypatch.setenv("PYTHONPATH", str(ROOT) + (os.pathsep + path if path else ""))
    monkeypatch.setenv("MPLBACKEND", "Agg")
    NotebookClient(notebook, timeout=120, kernel_name="python3",
                   resources={"metadata": {"path": str(tmp_path)}}).execute()
    errors = [output for cell in code for output in cell.outputs if output.output_type == "error"]
    assert not errors
    images = [output for cell in code for output in cell.outputs if "image/png" in output.get("data", {})]
    assert len(images) >= 3


# ----------------------------------------------------------------------------
# Links, anchors and what the pages say of the code.


def slug(heading: str) -> str:
    """The anchor of a Markdown heading (GitHub's rule: lower case, punctuation dropped, spaces as '-')."""
    return re.sub(r"[^\w\- ]", "", heading.strip().lower()).replace(" ", "-")


def anchors(path: Path) -> set:
    return {slug(m.group(1)) for m in re.finditer(r"^#+ (.+)$", prose(path), re.M)}


def test_local_links_and_anchors_resolve():
    broken = []
    for page in PAGES + sorted((DOCS / "results").glob("*.md")):
        for target in re.findall(r"\]\(([^)\s]+)\)", prose(page)):
            if re.match(r"[a-z]+:", target):
                continue
            file, _, anchor = target.partition("#")
            resolved = (page.parent / file).resolve() if file else page
            if not resolved.exists():
                broken.append(f"{page.name}: {target} (no file)")
            elif anchor and resolved.suffix == ".md" and anchor not in anchors(resolved):
                broken.append(f"{page.name}: {target} (no heading)")
    assert not broken, broken


def test_the_slugs_follow_the_rule():
    assert slug("Fig 12–13, the inclined plane") == "fig-1213-the-inclined-plane"
    assert slug("Measures, baselines and the two compositions") == "measures-baselines-and-the-two-compositions"


def test_what_the_package_cites_of_the_docs_exists():
    cited = []
    for path in sorted((ROOT / "drake_grasp").rglob("*.py")) + sorted((ROOT / "tests").glob("*.py")):
        text = path.read_text()
        cited += [(path, page, None) for page in re.findall(r"docs/(\w+\.md)", text)]
        cited += [(path, page, section) for page, section in re.findall(r'docs/(\w+\.md), "([^"]+)"', text)]
    assert any(page == "design.md" for _, page, _ in cited)
    for path, page, section in cited:
        assert (DOCS / page).is_file(), f"{path.name} cites docs/{page}"
        if section is not None:
            assert slug(section) in anchors(DOCS / page), f"{path.name} cites docs/{page}, \"{section}\""


def test_the_design_lists_every_member_of_the_object_interface():
    from drake_grasp.geometry.convex_object import ConvexObject

    text = (DOCS / "design.md").read_text()
    section = text.split("## The object interface", 1)[1].split("\n## ", 1)[0]
    listed = set(re.findall(r"`(\w+)(?:\(|`)", section))
    assert set(ConvexObject.__abstractmethods__) <= listed, sorted(set(ConvexObject.__abstractmethods__) - listed)
    members = set(dir(ConvexObject)) | set(ConvexObject.__annotations__)
    unknown = sorted(name for name in listed if name.islower() and "_" in name and name not in members)
    assert not unknown, unknown


def test_the_layers_the_design_names_are_the_tests():
    sys.path.insert(0, str(ROOT / "tests"))
    try:
        from test_layers import LAYERS
    finally:
        sys.path.remove(str(ROOT / "tests"))
    text = (DOCS / "design.md").read_text()
    section = text.split("## Layers", 1)[1].split("\n## ", 1)[0]
    rows = {line.split("|")[1].strip(): line for line in section.splitlines() if line.startswith("| ")}
    for layer, modules in LAYERS:
        assert layer in rows, layer
        for module in modules:
            assert f"`{module}`" in rows[layer], (layer, module)


def _without_out(tokens) -> list:
    out, skip = [], False
    for token in tokens:
        if skip:
            skip = False
        elif token == "--out":
            skip = True
        else:
            out.append(token)
    return out


def test_the_benchmarked_commands_are_the_documented_ones(capsys):
    bench = importlib.util.spec_from_file_location("bench_commands", ROOT / "analysis" / "bench_commands.py")
    module = importlib.util.module_from_spec(bench)
    bench.loader.exec_module(module)
    documented = [_without_out(tokens) for _, tokens in COMMANDS]
    for name, arguments in module.COMMANDS.items():
        tokens = _without_out(module.shown(arguments).split())
        assert tokens in documented, f"{name}: {' '.join(tokens)} is not written in the README or docs/"
    medians = module.main(["objects", "--repeat", "1"])
    assert set(medians) == {"objects"} and medians["objects"] > 0
    assert "median" in capsys.readouterr().out


def test_the_interfaces_the_design_states_are_the_command_lines(capsys):
    """docs/design.md, "Interfaces the checks rely on": every subcommand takes --json and --out, and
    `estimate --json` prints at least the keys listed."""
    import json

    from drake_grasp.cli import build_parser, main

    text = (DOCS / "design.md").read_text()
    section = text.split("## Interfaces the checks rely on", 1)[1].split("\n## ", 1)[0]
    parser = build_parser()
    subcommands = next(a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction").choices
    for name, subparser in subcommands.items():
        options = {option for action in subparser._actions for option in action.option_strings}
        assert {"--json", "--out"} <= options, name
    listed = section.split("`--json` prints one object with at least", 1)[1].split(";", 1)[0]
    keys = re.findall(r"`(\w+)`", listed)
    assert len(keys) == 11
    assert main(["estimate", "--object", "square", "--contacts", "2", "--seed", "1", "--json"]) in (0, None)
    printed = json.loads(capsys.readouterr().out)
    assert set(keys) <= set(printed), sorted(set(keys) - set(printed))


#: The paper, cited in full (authors, title, venue, year) where the project introduces it.
PAPER_CITATION = ("Roderic A. Grupen and Jefferson A. Coelho Jr., *On-Line Grasp Estimator: A Partitioned "
                  "State Space Approach*, Technical Report 92-75, Department of Computer and Information "
                  "Science, University of Massachusetts Amherst, 1992")


@pytest.mark.parametrize("page", ["README.md", "docs/design.md"])
def test_the_paper_is_cited_in_full(page):
    text = " ".join((ROOT / page).read_text().split())
    assert PAPER_CITATION in text


def _design_tree() -> dict:
    """The package tree docs/design.md draws: folder -> the module names it lists."""
    section = (DOCS / "design.md").read_text().split("## Layers", 1)[1].split("\n## ", 1)[0]
    block = section.split("```text\n", 1)[1].split("```", 1)[0]
    tree, folder = {}, None
    for line in block.splitlines()[1:]:
        head = line[:15].strip()
        if head.endswith("/"):
            folder = head[:-1]
            tree[folder] = []
        elif head.endswith(".py") or "__init__.py" in line:
            folder = ""
            tree[folder] = [word[:-3] for word in line.split() if word.endswith(".py")]
            continue
        words = line[15:].replace(",", " ").replace("(", " ").replace(")", " ").split()
        tree[folder].extend(words)
    return tree


def test_the_design_draws_every_module_of_the_package_in_its_folder():
    """docs/design.md's tree names every module where it lives (a folder's modules of claims by
    their pattern ``*_claims``)."""
    package = ROOT / "drake_grasp"
    tree = _design_tree()
    assert set(tree[""]) == {path.stem for path in package.glob("*.py")}
    folders = {path.parent.name for path in package.glob("*/__init__.py")}
    assert set(tree) - {""} == folders
    for folder in folders:
        listed = set(tree[folder])
        for path in (package / folder).glob("*.py"):
            if path.stem == "__init__":
                continue
            assert path.stem in listed or (path.stem.endswith("_claims") and "*_claims" in listed), (
                f"docs/design.md's tree does not list {folder}/{path.name}")


def test_the_examples_import_each_name_from_its_defining_module():
    """The docs' Python blocks import names as the package does: from the public API or from the
    module that defines them (tests/test_layers.py's second homes)."""
    sys.path.insert(0, str(ROOT / "tests"))
    try:
        from test_layers import second_homes
    finally:
        sys.path.remove(str(ROOT / "tests"))
    found = [line for page, index, block in python_blocks()
             for line in second_homes(block, f"{page.relative_to(ROOT)} (python block {index + 1})")]
    assert not found, "\n".join(found)
