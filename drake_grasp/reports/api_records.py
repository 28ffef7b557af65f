"""The records of ``docs/api.md`` (the blocks ``api-records-*``), rendered from the code itself: the
dataclasses' fields and defaults and the ``Attributes:`` sections of their docstrings."""

from __future__ import annotations

import dataclasses
import importlib
import inspect
import re

import numpy as np

from drake_grasp.experiments.tables import markdown_table

#: The public records whose fields docs/api.md lists, generated from their dataclass fields and the
#: ``Attributes:`` sections of their docstrings: ``(block name, module, classes)``.
API_RECORDS = (("api-records-estimator", "drake_grasp.model.estimation_types",
                ("EstimatorParameters", "EstimateResult", "Trajectory", "RegraspRecord")),
               ("api-records-luce", "drake_grasp.model.composition", ("LuceParameters",)),
               ("api-records-diagram", "drake_grasp.systems.diagrams", ("EstimatorDiagram",)),
               ("api-records-grasp", "drake_grasp.hand.grasp_parameters", ("GraspParameters",)),
               ("api-records-grasp-result", "drake_grasp.hand.grasp_result",
                ("GraspResult", "Formation", "RegraspTally", "GraspMeasures", "GraspHold", "HoldPhase", "GraspSolid",
                 "GraspTiming")))
_ROLE = re.compile(r":(?:class|func|data|attr|meth|mod):`~?(?:[\w.]*\.)?([\w]+)`")


def _inline(text: str) -> str:
    """A docstring's reStructuredText as Markdown: ``x`` and :role:`a.b.x` as `x`."""
    text = re.sub(r"``([^`]+)``", r"`\1`", " ".join(text.split()))
    return _ROLE.sub(r"`\1`", text).replace("|", "\\|")


def docstring_attributes(cls) -> dict:
    """``{field: meaning}`` of the ``Attributes:`` section of ``cls``'s docstring (an entry
    ``a, b: text`` gives both names the text)."""
    lines = inspect.getdoc(cls).splitlines()
    if "Attributes:" not in lines:
        return {}
    entries, names = {}, None
    for line in lines[lines.index("Attributes:") + 1:]:
        if line and not line.startswith(" "):
            break
        match = re.match(r"^ {4}(\w+(?:, \w+)*): ?(.*)$", line)
        if match:
            names = match.group(1).split(", ")
            for name in names:
                entries[name] = match.group(2)
        elif names and line.strip():
            for name in names:
                entries[name] += " " + line.strip()
    return {name: _inline(text) for name, text in entries.items()}


def _default(field) -> str:
    if field.default is not dataclasses.MISSING:
        value = field.default
    elif field.default_factory is not dataclasses.MISSING:
        factory = field.default_factory
        if factory.__name__ != "<lambda>":
            return f"`{factory.__name__}()`"
        value = factory()
    else:
        return "required"
    if isinstance(value, np.ndarray):
        return "empty" if value.size == 0 else f"`{value.tolist()}`"
    if isinstance(value, float):
        return f"`{value:g}`"
    return f"`{value!r}`"


def render_api_record(cls) -> str:
    """The Markdown of one record: its summary line, then a table of its fields (default and
    meaning) and of its documented properties."""
    meanings = docstring_attributes(cls)
    rows = [[f"`{field.name}`", _default(field), meanings.get(field.name, "")]
            for field in dataclasses.fields(cls) if field.repr or field.name in meanings]
    for name, member in inspect.getmembers(cls, lambda m: isinstance(m, property)):
        if not name.startswith("_") and member.__doc__:
            rows.append([f"`{name}`", "property", _inline(member.__doc__)])
    summary = _inline(inspect.getdoc(cls).split("\n\n", 1)[0])
    return f"**`{cls.__name__}`** — {summary}\n\n" + markdown_table(["field", "default", "meaning"], rows)


def rendered_api_records() -> dict:
    """``{block name: text}`` of the API page's records, rendered from the code."""
    bodies = {}
    for block, module, names in API_RECORDS:
        loaded = importlib.import_module(module)
        bodies[block] = "\n".join(render_api_record(getattr(loaded, name)) for name in names)
    return bodies
