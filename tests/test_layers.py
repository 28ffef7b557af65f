"""The layers of the package hold: every import of every module, read with ``ast``, runs down
the order of :data:`LAYERS`; the library never imports the command line; no two modules import
each other, even through others; no module imports another's private names.

:data:`LAYERS` is the one statement of the layers (docs/design.md cites it).
"""

from __future__ import annotations

import ast
import fnmatch
from dataclasses import dataclass
from pathlib import Path

import pytest

PACKAGE = "drake_grasp"
ROOT = Path(__file__).resolve().parents[1] / PACKAGE

#: The layers, lowest first: a module may import modules of its own layer and of the layers
#: below it, never above. Modules are named relative to the package (``objects``,
#: ``experiments.runner``); a pattern ``area.*`` covers the subpackage ``area`` and its modules.
LAYERS = (
    ("core", ("scalar", "io", "convex_object", "objects", "polytope", "solids", "catalog", "wrench", "sufficiency",
              "regulators", "behaviours", "composition", "evaluation", "regrasp", "estimation")),
    ("systems", ("systems",)),
    ("diagrams", ("diagrams",)),
    ("applications", ("estimator", "figures", "experiments.*", "claims.*", "hand.*")),
    ("public API", ("__init__",)),
    ("commands", ("commands.*", "cli")),
)

#: The layer the library (everything below it) never imports.
COMMAND_LAYER = "commands"


@dataclass(frozen=True)
class Import:
    """One imported name: ``module`` imports ``name`` from ``target`` at ``line``."""

    module: str
    path: str
    line: int
    target: str
    name: str


def module_name(path: Path) -> str:
    parts = (PACKAGE,) + path.relative_to(ROOT).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def module_files() -> dict:
    return {module_name(path): path for path in sorted(ROOT.rglob("*.py"))}


MODULES = module_files()


def layer_of(module: str) -> str | None:
    relative = "__init__" if module == PACKAGE else module[len(PACKAGE) + 1:]
    for layer, patterns in LAYERS:
        for pattern in patterns:
            if relative == pattern or (pattern.endswith(".*") and (
                    relative == pattern[:-2] or fnmatch.fnmatch(relative, pattern))):
                return layer
    return None


def _resolve(module: str, is_package: bool, level: int, target: str | None) -> str:
    """The absolute name of ``from <level dots><target>`` written in ``module``."""
    if level == 0:
        return target or ""
    package = module.split(".") if is_package else module.split(".")[:-1]
    base = package[:len(package) - (level - 1)]
    return ".".join(base + ([target] if target else []))


def imports_in(module: str, text: str, shown: str, is_package: bool = False) -> list:
    """Every import of a module of the package in the source ``text`` of ``module`` (module
    level and inside functions, relative and absolute)."""
    found = []
    for node in ast.walk(ast.parse(text, filename=shown)):
        if isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name == PACKAGE or alias.name.startswith(PACKAGE + "."):
                    found.append(Import(module, shown, node.lineno, _deepest_module(alias.name), alias.name))
        elif isinstance(node, ast.ImportFrom):
            source = _resolve(module, is_package, node.level, node.module)
            if source != PACKAGE and not source.startswith(PACKAGE + "."):
                continue
            for alias in node.names:
                submodule = f"{source}.{alias.name}"
                target = submodule if submodule in MODULES else _deepest_module(source)
                found.append(Import(module, shown, node.lineno, target, alias.name))
    return found


def imports_of(module: str) -> list:
    path = MODULES[module]
    return imports_in(module, path.read_text(), str(path.relative_to(ROOT.parent)), path.name == "__init__.py")


def _deepest_module(name: str) -> str:
    parts = name.split(".")
    while parts and ".".join(parts) not in MODULES:
        parts.pop()
    return ".".join(parts)


ALL_IMPORTS = [item for module in MODULES for item in imports_of(module)]
RANK = {layer: rank for rank, (layer, _) in enumerate(LAYERS)}


def _describe(item: Import, why: str) -> str:
    return f"{item.path}:{item.line}: imports {item.name} from {item.target} ({why})"


def test_every_module_has_a_layer():
    assert MODULES, "no modules found"
    missing = [module for module in MODULES if layer_of(module) is None]
    assert not missing, "modules with no layer in LAYERS: " + ", ".join(missing)


def test_no_module_imports_a_layer_above_its_own():
    upward = [_describe(item, f"{layer_of(item.module)} -> {layer_of(item.target)}") for item in ALL_IMPORTS
              if item.target and RANK[layer_of(item.target)] > RANK[layer_of(item.module)]]
    assert not upward, "imports against the layers:\n" + "\n".join(upward)


def test_the_library_never_imports_the_command_line():
    library = [_describe(item, "library -> command line") for item in ALL_IMPORTS
               if layer_of(item.module) != COMMAND_LAYER and layer_of(item.target) == COMMAND_LAYER]
    assert not library, "library modules importing commands/ or cli:\n" + "\n".join(library)


def test_no_private_name_is_imported_from_another_module():
    private = [_describe(item, "a private name") for item in ALL_IMPORTS
               if item.name.split(".")[-1].startswith("_") and not item.name.startswith("__")
               and item.target != item.module]
    assert not private, "private names imported across modules:\n" + "\n".join(private)


def _circles(edges: dict) -> list:
    """The strongly connected components of more than one module (Tarjan)."""
    index, low, stack, on_stack, components = {}, {}, [], set(), []

    def visit(node):
        index[node] = low[node] = len(index)
        stack.append(node)
        on_stack.add(node)
        for other in sorted(edges.get(node, ())):
            if other not in index:
                visit(other)
                low[node] = min(low[node], low[other])
            elif other in on_stack:
                low[node] = min(low[node], index[other])
        if low[node] == index[node]:
            component = []
            while True:
                member = stack.pop()
                on_stack.discard(member)
                component.append(member)
                if member == node:
                    break
            if len(component) > 1:
                components.append(sorted(component))

    for node in sorted(edges):
        if node not in index:
            visit(node)
    return components


def test_no_import_circle_between_modules():
    edges = {}
    for item in ALL_IMPORTS:
        if item.target and item.target != item.module:
            edges.setdefault(item.module, set()).add(item.target)
    circles = _circles(edges)
    lines = []
    for circle in circles:
        members = set(circle)
        ties = [_describe(item, "circle") for item in ALL_IMPORTS
                if item.module in members and item.target in members and item.target != item.module]
        lines.append(" <-> ".join(circle) + "\n  " + "\n  ".join(ties))
    assert not circles, "import circles:\n" + "\n".join(lines)


@pytest.mark.parametrize("module, source, expected", [
    ("drake_grasp.probe", "from .objects import ConvexPolygon", ("drake_grasp.objects", "ConvexPolygon")),
    ("drake_grasp.claims.probe", "from ..objects import ConvexPolygon", ("drake_grasp.objects", "ConvexPolygon")),
    ("drake_grasp.probe", "from . import solids", ("drake_grasp.solids", "solids")),
    ("drake_grasp.claims.probe", "from .. import wrench", ("drake_grasp.wrench", "wrench")),
    ("drake_grasp.probe", "from drake_grasp import scalar", ("drake_grasp.scalar", "scalar")),
    ("drake_grasp.probe", "import drake_grasp.scalar", ("drake_grasp.scalar", "drake_grasp.scalar")),
    ("drake_grasp.experiments.probe", "from ..commands.common import number_list",
     ("drake_grasp.commands.common", "number_list")),
    ("drake_grasp.probe", "def f():\n    from drake_grasp.solids import _merged_facets",
     ("drake_grasp.solids", "_merged_facets")),
])
def test_the_reader_resolves_relative_absolute_and_function_level_imports(module, source, expected):
    found = imports_in(module, source, "probe.py")
    assert [(item.target, item.name) for item in found] == [expected]


def test_the_checks_name_the_file_the_line_and_the_name():
    item = imports_in("drake_grasp.experiments.probe", "\n\nfrom ..commands.common import stopping_settings\n",
                      "drake_grasp/experiments/probe.py")[0]
    assert RANK[layer_of(item.target)] > RANK[layer_of(item.module)]
    assert _describe(item, "applications -> commands") == (
        "drake_grasp/experiments/probe.py:3: imports stopping_settings from drake_grasp.commands.common "
        "(applications -> commands)")
    assert _circles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
