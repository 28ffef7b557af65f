"""The catalog: the paper's ten planar objects (Fig 8) and the solids, looked up by name.

Planar objects (:mod:`drake_grasp.geometry.polygons`), in the paper's order:
``circle``, ``regular_triangle``, ``irregular_triangle``, ``square``,
``rectangle``, ``trapezoid``, ``regular_pentagon``, ``irregular_pentagon``,
``regular_hexagon``, ``irregular_hexagon``. Dimensions in metres; the paper
gives none: regular shapes are sized to a human grasp, irregular shapes are
fixed, clearly irregular choices (no rotational or reflective symmetry).

Solids (:mod:`drake_grasp.geometry.solids`): ``cube``, ``box``, ``regular_tetrahedron``,
``octahedron``, ``sphere`` and the ten planar objects extruded along z into
prisms, ``prism_<planar name>`` (``prism_circle`` is a cylinder), of height
:data:`~drake_grasp.geometry.solids.PRISM_HEIGHT`.

Solids from mesh files (:mod:`drake_grasp.geometry.meshes`) are not in the catalog; a results record
names them (:func:`object_from_record`).

Names are matched ignoring case, ``-``, ``_`` and spaces
(:func:`canonical_name`), and a few other spellings are accepted
(:data:`ALIASES`, :data:`SOLID_ALIASES`).
"""

from __future__ import annotations

import math

import numpy as np

from drake_grasp.geometry.convex_object import ConvexObject
from drake_grasp.geometry.polygons import Circle, ConvexPolygon
from drake_grasp.base.scalar import TWO_PI
from drake_grasp.geometry.solids import PRISM_HEIGHT, ConvexPolyhedron, Sphere, extruded

# ----------------------------------------------------------------------------
# The planar catalog (Fig 8).


def _regular(sides: int, circumradius: float, first_angle: float):
    k = np.arange(sides)
    angles = first_angle + TWO_PI * k / sides
    return np.stack([circumradius * np.cos(angles), circumradius * np.sin(angles)], axis=1)


def _rectangle(width, height):
    a, b = width / 2, height / 2
    return [(a, -b), (a, b), (-a, b), (-a, -b)]


def _polygon(vertices):
    """A catalog entry's factory of the convex polygon of the vertices ``vertices()`` makes."""
    return lambda name, display_name: ConvexPolygon(vertices(), name=name, display_name=display_name)


#: name -> (display name, factory(name, display name) of the object).
_CATALOG = {
    "circle": ("Circle", lambda name, display_name: Circle(radius=0.04, name=name, display_name=display_name)),
    "regular_triangle": ("Triangle", _polygon(lambda: _regular(3, 0.05, -math.pi / 6))),
    "irregular_triangle": ("Irregular Triangle", _polygon(lambda: [(-0.045, -0.03), (0.05, -0.03), (-0.012, 0.05)])),
    "square": ("Square", _polygon(lambda: _rectangle(0.08, 0.08))),
    "rectangle": ("Rectangle", _polygon(lambda: _rectangle(0.10, 0.06))),
    "trapezoid": ("Trapezoid", _polygon(lambda: [(0.05, -0.03), (0.025, 0.03), (-0.025, 0.03), (-0.05, -0.03)])),
    "regular_pentagon": ("Pentagon", _polygon(lambda: _regular(5, 0.045, 0.0))),
    "irregular_pentagon": ("Irregular Pentagon", _polygon(lambda: [
        (0.05, -0.005), (0.02, 0.045), (-0.035, 0.04), (-0.05, -0.02), (0.005, -0.05)])),
    "regular_hexagon": ("Hexagon", _polygon(lambda: _regular(6, 0.045, 0.0))),
    "irregular_hexagon": ("Irregular Hexagon", _polygon(lambda: [
        (0.055, 0.0), (0.03, 0.04), (-0.02, 0.045), (-0.05, 0.01), (-0.035, -0.035), (0.02, -0.048)])),
}

#: Other accepted spellings of the planar catalog names.
ALIASES = {"triangle": "regular_triangle", "pentagon": "regular_pentagon", "hexagon": "regular_hexagon"}


def canonical_name(name: str) -> str:
    """``name`` lower-cased with ``-`` and spaces as ``_``, and a planar alias (:data:`ALIASES`) resolved."""
    key = str(name).strip().lower().replace("-", "_").replace(" ", "_")
    return ALIASES.get(key, key)


def catalog_names() -> list[str]:
    """The names of the paper's ten objects (Fig 8), in the paper's order."""
    return list(_CATALOG)


def _planar_object(key: str):
    display, factory = _CATALOG[key]
    return factory(key, display)


def get_object(name: str) -> ConvexObject:
    """The catalog object called ``name`` (case, '-', '_' and ' ' ignored).

    Names that are not in the planar catalog are looked up among the solids
    (:func:`get_solid`), so every command accepts both.

    Raises:
        ValueError: for an unknown name, listing the known ones.
    """
    key = canonical_name(name)
    if key in _CATALOG:
        return _planar_object(key)
    try:
        return get_solid(key)
    except ValueError:
        raise ValueError(f"unknown object {name!r}; known objects: {', '.join(catalog_names())}; "
                         f"solids: {', '.join(solid_names())}") from None


def catalog() -> list[ConvexObject]:
    """All ten planar catalog objects."""
    return [get_object(name) for name in catalog_names()]


# ----------------------------------------------------------------------------
# The solids. Dimensions in metres (the paper gives none): sized like the
# planar catalog (a human grasp).


def _box(a, b, c):
    return [(x, y, z) for x in (-a / 2, a / 2) for y in (-b / 2, b / 2) for z in (-c / 2, c / 2)]


def _tetrahedron(circumradius):
    corners = np.array([(1, 1, 1), (1, -1, -1), (-1, 1, -1), (-1, -1, 1)], dtype=float)
    return corners * circumradius / math.sqrt(3.0)


def _octahedron(circumradius):
    r = circumradius
    return [(r, 0, 0), (-r, 0, 0), (0, r, 0), (0, -r, 0), (0, 0, r), (0, 0, -r)]


_SOLIDS = {
    "cube": lambda: ConvexPolyhedron(_box(0.08, 0.08, 0.08), "cube", "Cube"),
    "box": lambda: ConvexPolyhedron(_box(0.10, 0.06, 0.04), "box", "Box"),
    "regular_tetrahedron": lambda: ConvexPolyhedron(_tetrahedron(0.06), "regular_tetrahedron", "Tetrahedron"),
    "octahedron": lambda: ConvexPolyhedron(_octahedron(0.05), "octahedron", "Octahedron"),
    "sphere": lambda: Sphere(0.04, "sphere", "Sphere"),
}

#: Other accepted spellings of the solid names.
SOLID_ALIASES = {"tetrahedron": "regular_tetrahedron", "cylinder": "prism_circle"}


def solid_names() -> list[str]:
    """Names of the catalog solids: the five solids, then the ten prisms (Fig 8's order)."""
    return list(_SOLIDS) + [f"prism_{name}" for name in catalog_names()]


def get_solid(name: str) -> ConvexObject:
    """The catalog solid called ``name`` (case, '-', '_' and ' ' ignored).

    Raises:
        ValueError: for an unknown name, listing the known ones.
    """
    key = canonical_name(name)
    key = SOLID_ALIASES.get(key, key)
    if key in _SOLIDS:
        return _SOLIDS[key]()
    if key.startswith("prism_"):
        base_key = canonical_name(key[len("prism_"):])  # the planar catalog's aliases too
        if base_key in _CATALOG:
            return extruded(_planar_object(base_key), PRISM_HEIGHT)
    raise ValueError(f"unknown object {name!r}; known solids: {', '.join(solid_names())}")


def object_from_record(record: dict) -> ConvexObject:
    """The object a ``to_dict`` record describes: a solid from a mesh file (kind ``"mesh"``,
    :func:`~drake_grasp.geometry.meshes.mesh_from_record`) or the catalog object of its name."""
    if record.get("kind") == "mesh":
        from drake_grasp.geometry.meshes import mesh_from_record

        return mesh_from_record(record)
    return get_object(record["name"])


def solids_catalog() -> list[ConvexObject]:
    """All catalog solids."""
    return [get_solid(name) for name in solid_names()]
