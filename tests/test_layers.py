"""The layers of the package hold: every import of every module, read with ``ast``, runs down
the order of :data:`LAYERS`; the library never imports the command line; no two modules import
each other, even through others; no module imports another's private names. And one object
interface: outside the modules of the objects, no module tells object types apart
(:func:`object_type_tests`).

:data:`LAYERS` is the one statement of the layers (docs/design.md cites it).
"""

from __future__ import annotations

import ast
import fnmatch
import functools
from dataclasses import dataclass
from pathlib import Path

import pytest

PACKAGE = "drake_grasp"
ROOT = Path(__file__).resolve().parents[1] / PACKAGE

#: The layers, lowest first: a module may import modules of its own layer and of the layers
#: below it, never above. Modules are named relative to the package (``geometry.polygons``,
#: ``experiments.runner``); a pattern ``area.*`` covers the subpackage ``area`` and its modules.
LAYERS = (
    ("base", ("version", "base.*")),
    ("geometry", ("geometry.*",)),
    ("model", ("model.*",)),
    ("systems", ("systems.*",)),
    ("applications", ("estimator.*", "experiments.*", "claims.*", "hand.*", "reports.*")),
    ("public API", ("__init__",)),
    ("commands", ("commands.*", "cli")),
)

#: The layer the library (everything below it) never imports.
COMMAND_LAYER = "commands"
#: The reports of the documentation: of the applications they may import the others (experiments,
#: hand, claims), which never import them.
REPORTS = "reports.*"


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


def _is_report(module: str) -> bool:
    return fnmatch.fnmatch(module[len(PACKAGE) + 1:], REPORTS) or module == f"{PACKAGE}.{REPORTS[:-2]}"


def test_the_reports_are_imported_only_above_the_other_applications():
    below = [_describe(item, "reports imported below them") for item in ALL_IMPORTS
             if item.target and _is_report(item.target) and not _is_report(item.module)
             and RANK[layer_of(item.module)] <= RANK[layer_of(item.target)]]
    assert not below, "modules the reports stand on importing them:\n" + "\n".join(below)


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
    ("drake_grasp.geometry.probe", "from .polygons import ConvexPolygon", ("drake_grasp.geometry.polygons", "ConvexPolygon")),
    ("drake_grasp.claims.probe", "from ..geometry.polygons import ConvexPolygon",
     ("drake_grasp.geometry.polygons", "ConvexPolygon")),
    ("drake_grasp.geometry.probe", "from . import solids", ("drake_grasp.geometry.solids", "solids")),
    ("drake_grasp.claims.probe", "from ..base import wrench", ("drake_grasp.base.wrench", "wrench")),
    ("drake_grasp.probe", "from drake_grasp.base import scalar", ("drake_grasp.base.scalar", "scalar")),
    ("drake_grasp.probe", "import drake_grasp.base.scalar", ("drake_grasp.base.scalar", "drake_grasp.base.scalar")),
    ("drake_grasp.experiments.probe", "from ..commands.common import number_list",
     ("drake_grasp.commands.common", "number_list")),
    ("drake_grasp.probe", "def f():\n    from drake_grasp.geometry.solids import _merged_facets",
     ("drake_grasp.geometry.solids", "_merged_facets")),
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


# ----------------------------------------------------------------------------
# One object interface: outside the modules of the objects themselves, nothing tells object
# types apart (docs/design.md, "The object interface").

#: The modules that define the objects: the only ones that may test an object's type.
OBJECT_MODULES = ("geometry.polygons", "geometry.solids", "geometry.meshes", "geometry.convex_object", "geometry.polytope")


def _object_classes_and_attributes():
    """The names of the object classes (every ``ConvexObject`` subclass of the object modules) and
    of the attributes and methods objects have (what a ``hasattr`` would probe)."""
    import importlib

    from drake_grasp.geometry.catalog import catalog, solids_catalog
    from drake_grasp.geometry.convex_object import ConvexObject

    classes = {value for name in OBJECT_MODULES
               for value in vars(importlib.import_module(f"{PACKAGE}.{name}")).values()
               if isinstance(value, type) and issubclass(value, ConvexObject)}
    attributes = {name for cls in classes for name in dir(cls)} | {
        name for obj in catalog() + solids_catalog() for name in vars(obj)}
    return frozenset(cls.__name__ for cls in classes), frozenset(attributes - set(dir(object)))


OBJECT_CLASSES, OBJECT_ATTRIBUTES = _object_classes_and_attributes()


def _names_in(node) -> set:
    """The class names a class argument (``C``, ``module.C`` or a tuple of them) names."""
    if isinstance(node, ast.Tuple):
        return set().union(*(_names_in(item) for item in node.elts))
    if isinstance(node, ast.Name):
        return {node.id}
    if isinstance(node, ast.Attribute):
        return {node.attr}
    return set()


def _branch_tests(tree) -> list:
    """The expressions that choose a branch: conditions of if, while, conditional expressions,
    comprehension filters and match guards."""
    tests = []
    for node in ast.walk(tree):
        if isinstance(node, (ast.If, ast.While, ast.IfExp)):
            tests.append(node.test)
        elif isinstance(node, ast.comprehension):
            tests.extend(node.ifs)
        elif isinstance(node, ast.match_case) and node.guard is not None:
            tests.append(node.guard)
    return tests


def _is_coordinate_dim(node) -> bool:
    """Whether ``node`` is ``coordinate_dim``: an attribute (``obj.coordinate_dim``) or a name."""
    return (isinstance(node, ast.Attribute) and node.attr == "coordinate_dim") or (
        isinstance(node, ast.Name) and node.id == "coordinate_dim")


def _is_literal(node) -> bool:
    """Whether ``node`` is a constant value (``1``, ``-1``; not ``None``, an argument's default)
    or a tuple, list or set of them."""
    if isinstance(node, ast.UnaryOp):
        return _is_literal(node.operand)
    if isinstance(node, (ast.Tuple, ast.List, ast.Set)):
        return bool(node.elts) and all(_is_literal(item) for item in node.elts)
    return isinstance(node, ast.Constant) and node.value is not None


def object_type_tests(text: str, shown: str) -> list:
    """Every place in the source ``text`` that tells object types apart instead of using the
    interface, as ``"<file>:<line>: <what>"``: ``hasattr``/``getattr`` probing an object attribute,
    ``isinstance``/``issubclass``/``type(...)`` against an object class, ``is_planar`` in a
    branch, any ``exact_model``, and ``coordinate_dim`` compared with a number (or a table keyed
    by its values): planar and spatial code is chosen through the interface (``coordinate_names``,
    ``plane_normal``, ``wrench_dim`` and the methods that differ), while ``coordinate_dim`` as a
    number (shapes, ``reshape(n, d)``, a shape check against it) is left alone."""
    tree = ast.parse(text, filename=shown)
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Name):
            function, args = node.func.id, node.args
            if function in ("hasattr", "getattr") and len(args) >= 2 and isinstance(args[1], ast.Constant) \
                    and args[1].value in OBJECT_ATTRIBUTES:
                found.append((node.lineno, f"{function}(..., {args[1].value!r}) probes an object's attribute"))
            elif function in ("isinstance", "issubclass") and len(args) == 2 and _names_in(args[1]) & OBJECT_CLASSES:
                classes = ", ".join(sorted(_names_in(args[1]) & OBJECT_CLASSES))
                found.append((node.lineno, f"{function}(..., {classes}) tests an object's type"))
        elif isinstance(node, ast.Compare) and isinstance(node.left, ast.Call) \
                and isinstance(node.left.func, ast.Name) and node.left.func.id == "type" \
                and set().union(*(_names_in(item) for item in node.comparators)) & OBJECT_CLASSES:
            found.append((node.lineno, "type(...) compared with an object class"))
        elif (isinstance(node, ast.Attribute) and node.attr == "exact_model") or (
                isinstance(node, ast.Name) and node.id == "exact_model") or (
                isinstance(node, ast.Constant) and node.value == "exact_model"):
            found.append((node.lineno, "exact_model (use facet_model_is_exact and the object's methods)"))
        if isinstance(node, ast.Compare):
            operands = [node.left] + list(node.comparators)
            if any(_is_coordinate_dim(item) for item in operands) and any(
                    _is_literal(item) for item in operands if not _is_coordinate_dim(item)):
                found.append((node.lineno, "coordinate_dim compared with a number (use the object interface)"))
        elif isinstance(node, ast.Subscript) and isinstance(node.value, ast.Dict) and _is_coordinate_dim(node.slice):
            found.append((node.lineno, "a table keyed by coordinate_dim (use the object interface)"))
    for test in _branch_tests(tree):
        for node in ast.walk(test):
            if isinstance(node, ast.Attribute) and node.attr == "is_planar":
                found.append((node.lineno, "a branch on is_planar (a property for reports only)"))
    return [f"{shown}:{line}: {what}" for line, what in sorted(set(found))]


def test_no_module_outside_the_objects_tells_object_types_apart():
    outside = [path for module, path in MODULES.items() if layer_of(module) is not None
               and module[len(PACKAGE) + 1:] not in OBJECT_MODULES]
    assert len(outside) > 50
    found = [line for path in outside
             for line in object_type_tests(path.read_text(), str(path.relative_to(ROOT.parent)))]
    assert not found, "object types told apart outside the objects (use the ConvexObject interface):\n" + \
        "\n".join(found)


def test_the_object_classes_and_attributes_are_read_from_the_objects():
    assert {"ConvexObject", "ConvexPolygon", "Circle", "RoundObject", "ConvexPolyhedron", "Prism", "Sphere",
            "Cylinder"} <= OBJECT_CLASSES
    assert {"vertices", "radius", "vertex_angles", "face_normals", "nearest_surface_point"} <= OBJECT_ATTRIBUTES
    assert not {"value", "Evaluate", "derivatives", "isatty"} & OBJECT_ATTRIBUTES


@pytest.mark.parametrize("source, what", [
    ('if hasattr(planar_object, "vertices"):\n    pass', 'hasattr(..., \'vertices\') probes'),
    ('angles = getattr(obj, "vertex_angles", None)', 'getattr(..., \'vertex_angles\') probes'),
    ("if not isinstance(obj, ConvexPolyhedron):\n    pass", "isinstance(..., ConvexPolyhedron)"),
    ("ok = isinstance(obj, (int, solids.Sphere))", "isinstance(..., Sphere)"),
    ("same = type(obj) is Circle", "type(...) compared"),
    ("if obj.is_planar:\n    pass", "a branch on is_planar"),
    ("d = 1 if obj.is_planar else 2", "a branch on is_planar"),
    ("faces = [f for f in faces if not f.obj.is_planar]", "a branch on is_planar"),
    ('if obj.exact_model == "facet":\n    pass', "exact_model"),
    ('model = getattr(obj, "exact_model", "first_harmonic")', "exact_model"),
    ("if obj.coordinate_dim != 1:\n    raise ValueError('planar only')", "coordinate_dim compared with a number"),
    ("d = 2 if self.coordinate_dim == 2 else 1", "coordinate_dim compared with a number"),
    ("if coordinate_dim == 1:\n    pass", "coordinate_dim compared with a number"),
    ("solids = [o for o in objects if o.coordinate_dim > 1]", "coordinate_dim compared with a number"),
    ("ok = 1 <= obj.coordinate_dim <= 2", "coordinate_dim compared with a number"),
    ("spatial = obj.coordinate_dim in (2, 3)", "coordinate_dim compared with a number"),
    ("flat = obj.coordinate_dim is not 2", "coordinate_dim compared with a number"),
    ("figure = {1: planar, 2: spatial}[obj.coordinate_dim]", "a table keyed by coordinate_dim"),
])
def test_the_object_type_check_finds_each_kind_and_names_the_line(source, what):
    found = object_type_tests("\n\n" + source + "\n", "drake_grasp/probe.py")
    assert found and all(line.startswith("drake_grasp/probe.py:3: ") for line in found)
    assert any(what in line for line in found)


@pytest.mark.parametrize("source", [
    'value = item.derivatives() if hasattr(item, "derivatives") else 0.0',
    'evaluate = getattr(item, "Evaluate", None)',
    "ok = isinstance(value, (int, float, np.integer))",
    'record = {"planar": obj.is_planar}',
    "value = getattr(config, name)",
    "psi = psi.reshape(n, obj.coordinate_dim)",
    "dim = obj.coordinate_dim + 1",
    "if psi.shape[-1] != obj.coordinate_dim:\n    raise ValueError('psi must be (..., n, d)')",
    "if d != obj.coordinate_dim:\n    raise ValueError('wrong shape')",
    "if obj.plane_normal is None:\n    pass",
    "d = obj.coordinate_dim if coordinate_dim is None else coordinate_dim",
])
def test_the_object_type_check_leaves_the_interface_and_other_types_alone(source):
    assert object_type_tests(source, "drake_grasp/probe.py") == []


def test_the_top_of_the_package_holds_only_the_entry_points():
    """Every module lives in the folder of its layer; the top keeps the public API, the command
    line and the version."""
    top = sorted(path.name for path in ROOT.glob("*.py"))
    assert top == ["__init__.py", "cli.py", "version.py"], top
    layered = {module for module in MODULES if layer_of(module) is not None}
    assert layered == set(MODULES), sorted(set(MODULES) - layered)


@functools.cache
def _defined_names(module: str) -> frozenset:
    """The names ``module`` defines at its top level (functions, classes, assignments, also
    under a top-level ``if`` or ``try``; not the names inside its functions and classes)."""
    names = set()
    pending = list(ast.parse(MODULES[module].read_text()).body)
    while pending:
        node = pending.pop()
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            names.add(node.name)
        elif isinstance(node, (ast.Assign, ast.AnnAssign, ast.AugAssign)):
            for target in (node.targets if isinstance(node, ast.Assign) else [node.target]):
                names.update(item.id for item in ast.walk(target) if isinstance(item, ast.Name))
        elif isinstance(node, (ast.If, ast.Try, ast.With, ast.For)):
            pending.extend(child for child in ast.iter_child_nodes(node) if isinstance(child, ast.stmt))
            pending.extend(statement for handler in getattr(node, "handlers", ()) for statement in handler.body)
    return frozenset(names)


def second_homes(text: str, shown: str) -> list:
    """Every ``from <module of the package> import name`` in ``text`` whose module does not define
    ``name`` (a name imported through a module that only passes it on). The public API
    (``drake_grasp``) is the one module that exports names it does not define."""
    found = []
    for node in ast.walk(ast.parse(text, filename=shown)):
        if isinstance(node, ast.ImportFrom) and node.level == 0 and node.module in MODULES \
                and node.module != PACKAGE:
            defined = _defined_names(node.module)
            for alias in node.names:
                if alias.name not in defined and f"{node.module}.{alias.name}" not in MODULES:
                    found.append(f"{shown}:{node.lineno}: {alias.name} is not defined in {node.module}")
    return found


def test_every_import_names_the_module_that_defines_the_name():
    """No second homes: the package, its tests and its scripts import each name from the module
    that defines it (or from the public API)."""
    files = sorted(ROOT.rglob("*.py")) + sorted((ROOT.parent / "tests").glob("*.py")) + sorted(
        (ROOT.parent / "analysis").glob("*.py"))
    found = [line for path in files
             for line in second_homes(path.read_text(), str(path.relative_to(ROOT.parent)))]
    assert not found, "\n".join(found)


def test_a_name_passed_on_by_a_module_is_a_second_home():
    source = "from drake_grasp.model.behaviours import LuceParameters, force_closure\n"
    assert second_homes(source, "probe.py") == [
        "probe.py:1: LuceParameters is not defined in drake_grasp.model.behaviours"]
    assert second_homes("from drake_grasp import LuceParameters\n", "probe.py") == []


def test_every_folder_of_the_package_is_installed():
    """pyproject.toml lists the packages setuptools installs: every folder of the package is one
    of them (a folder left out would be missing from an installed copy, not from the tree)."""
    import tomllib

    listed = set(tomllib.loads((ROOT.parent / "pyproject.toml").read_text())["tool"]["setuptools"]["packages"])
    folders = {PACKAGE} | {f"{PACKAGE}.{path.parent.name}" for path in ROOT.glob("*/__init__.py")}
    assert folders <= listed, sorted(folders - listed)
