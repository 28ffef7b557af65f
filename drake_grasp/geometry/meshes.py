"""Solids from meshes: an OBJ or STL file read with trimesh, its convex hull as a convex
polyhedron of the catalog's kind (:class:`MeshPolyhedron`), and what the plant needs of it
(docs/meshes.md).

The hull of a mesh of ``D`` metres (the diagonal of its bounding box, after ``scale``):

* **Coplanar triangles** of the hull are merged into one facet when every vertex of the
  merged set lies within :data:`FLATNESS` ``* D`` of the plane of its largest triangle
  (:func:`~drake_grasp.geometry.polytope.coplanar_planes`), which becomes the facet's plane; the
  polyhedron's vertices are then the corners where the facets' planes meet
  (:func:`~drake_grasp.geometry.polytope.halfspace_corners`), so each facet is exactly planar.
  A corner that is a vertex of the mesh (to ``1e-9 D``) is that vertex exactly.
* **Narrow facets.** The estimator moves each contact over its facet and stops when its
  steps fall below the stopping tolerance (1e-4 rad by default), so a facet that spans
  less than a few such steps, seen from the centroid, cannot hold a contact: it only
  makes the facet model jump. A facet narrower than :data:`MIN_FACET_ANGLE` (1e-3 rad,
  ten default tolerances) seen from the volume centroid -- its width (the least distance
  between two parallel lines enclosing it) over its centre's distance from the centroid
  -- is dropped: its plane is removed and the neighbouring planes extend over it, so the
  hull stays closed and still contains the mesh (it grows by less than the facet's
  width). Where dropping a narrow facet would grow the hull by more than
  ``MIN_FACET_ANGLE * D`` (a sharp tip), or leave it unbounded, the facet is kept.

The plant body (:meth:`MeshPolyhedron.plant_geometry`) has the hull as collision geometry
and the mesh as visual geometry, and its mass and inertia come from the hull's volume and
the density (default :data:`DEFAULT_DENSITY`, that of the printed prisms).
"""

from __future__ import annotations

import contextlib
import dataclasses
import functools
import hashlib
import os
from pathlib import Path
from typing import NamedTuple

import numpy as np

from drake_grasp.geometry.convex_object import PlantGeometry, convex_mesh_geometry, display_name_of, positive_size
from drake_grasp.base.io import file_name_from, file_name_word
from drake_grasp.geometry.polytope import coplanar_planes, facet_widths, first_of_equal_rows, halfspace_corners, volume_and_centroid
from drake_grasp.geometry.solids import PRISM_DENSITY, ConvexPolyhedron

#: Coplanar hull triangles within this distance (relative to the mesh's size) are one facet.
FLATNESS = 1e-5

#: Facets narrower than this angle (rad) seen from the centroid are dropped (where that is safe).
MIN_FACET_ANGLE = 1e-3

#: Density of solids from meshes unless given (kg/m^3): that of the printed prisms.
DEFAULT_DENSITY = PRISM_DENSITY

#: The densities (kg/m^3) of solids from meshes: from a foam's (aerogels reach a few kg/m^3) to
#: beyond the densest element's (osmium, 22,590); past them the plant's masses and inertias are
#: no body a hand grasps (and at 1e300 they overflow).
DENSITY_RANGE = (1.0, 1e5)


def check_density(density, what: str = "mesh density") -> float:
    """``density`` (kg/m^3) as a float, if it lies in :data:`DENSITY_RANGE` (``ValueError``
    naming ``what`` otherwise)."""
    low, high = DENSITY_RANGE
    value = positive_size(what, density)
    if not low <= value <= high:
        raise ValueError(f"{what} must lie in [{low:g}, {high:g}] kg/m^3, got {value:g}")
    return value


#: The largest coordinate (m) of a scaled mesh: beyond it the squares of distances overflow.
COORDINATE_LIMIT = 1e100

#: The sizes (m, the bounding box's diagonal) of solids from meshes, after scaling.
SIZE_RANGE = (1e-6, 1e4)

#: The mesh formats read (file suffixes, any case).
MESH_FORMATS = {".obj": "OBJ", ".stl": "STL"}

#: A closed mesh whose hull holds more than ``1 + NON_CONVEX_VOLUME`` times its volume is not
#: convex (:meth:`MeshPolyhedron.hull_record`): the hull, which the contacts are on, spans hollows.
NON_CONVEX_VOLUME = 1e-3


class SurfaceMesh(NamedTuple):
    """A triangle mesh read from a file.

    Attributes:
        path: the file, absolute.
        scale: the factor its coordinates were multiplied by (file units to metres).
        vertices: (k, 3) the distinct vertices the faces use, in the file's order, scaled (m).
        faces: (m, 3) triangles as indices into ``vertices``.
        sha256: the hex digest of the file's bytes.
    """

    path: str
    scale: float
    vertices: np.ndarray
    faces: np.ndarray
    sha256: str


class HullReport(NamedTuple):
    """What building a mesh's hull did: qhull's ``triangles``, the ``planes`` they merged
    into, the narrow facets ``dropped`` and the narrow facets ``kept`` (dropping them
    would have grown the hull too much)."""

    triangles: int
    planes: int
    dropped: int
    kept: int


@contextlib.contextmanager
def _quiet():
    """No warnings and no log lines from trimesh (or numpy) while reading a file."""
    import logging
    import warnings

    logger = logging.getLogger("trimesh")
    disabled, logger.disabled = logger.disabled, True
    try:
        with warnings.catch_warnings(), np.errstate(all="ignore"):
            warnings.simplefilter("ignore")
            yield
    finally:
        logger.disabled = disabled


def mesh_size(vertices) -> float:
    """The diagonal of the bounding box of ``vertices`` (k, 3): the size tolerances are relative to."""
    extent = np.ptp(np.asarray(vertices, dtype=float), axis=0)
    largest = float(extent.max())
    return largest * float(np.linalg.norm(extent / largest)) if largest > 0.0 else 0.0


def mesh_name(name) -> str:
    """``name`` when it can name a mesh (:func:`~drake_grasp.base.io.file_name_word`: it names files and
    models, never a path); ``ValueError`` otherwise."""
    try:
        return file_name_word(name)
    except ValueError as error:
        raise ValueError(f"a mesh's name: {error}") from None


def default_mesh_name(path) -> str:
    """The name of the mesh file ``path`` unless given one: its stem, each run of characters that
    cannot name a file replaced by ``_`` (:func:`~drake_grasp.base.io.file_name_from`)."""
    return file_name_from(Path(path).stem, fallback="mesh")


def _obj_index_zero(data: bytes) -> bool:
    """Whether an OBJ file's face refers to vertex 0 (OBJ counts vertices from 1, or from -1 back)."""
    for line in data.splitlines():
        words = line.split()
        if words[:1] == [b"f"] and any(word.split(b"/")[0] in (b"0", b"-0", b"+0") for word in words[1:]):
            return True
    return False


def read_mesh(path, scale: float = 1.0) -> SurfaceMesh:
    """Read an OBJ or STL file with trimesh (no repairs) into a :class:`SurfaceMesh`.

    Raises:
        ValueError: naming the file and the problem: missing or unreadable (a path too long,
            an OBJ face on vertex 0), another format, no faces, non-finite coordinates; or a
            scale that is not positive.
    """
    path = Path(path).expanduser()
    scale = positive_size("mesh scale", scale)
    try:
        is_file, exists = path.is_file(), path.exists()
    except OSError as error:  # a name or path too long, a loop of links
        raise ValueError(f"{path}: cannot be read ({error.strerror or error})") from None
    if not is_file:
        raise ValueError(f"{path}: no such file" if not exists else f"{path} is not a file")
    kind = MESH_FORMATS.get(path.suffix.lower())
    if kind is None:
        raise ValueError(f"{path}: unsupported mesh format {path.suffix or '(no suffix)'!r}; "
                         f"read: {', '.join(MESH_FORMATS.values())}")
    try:
        data = path.read_bytes()
    except OSError as error:
        raise ValueError(f"{path}: cannot be read ({error.strerror or error})") from None
    if kind == "OBJ" and _obj_index_zero(data):
        raise ValueError(f"{path}: cannot be read as an OBJ mesh (a face refers to vertex 0; OBJ counts from 1)")
    try:
        with _quiet():
            import trimesh

            mesh = trimesh.load(path, file_type=path.suffix.lower()[1:], force="mesh", process=False)
            vertices = np.array(mesh.vertices, dtype=float)
            faces = np.array(mesh.faces, dtype=np.int64)
    except Exception:  # noqa: BLE001 - any failure of the reader is an unreadable file
        raise ValueError(f"{path}: cannot be read as an {kind} mesh") from None
    if faces.ndim != 2 or faces.shape[1] != 3 or len(faces) == 0:
        raise ValueError(f"{path}: the mesh has no faces")
    if faces.min() < 0 or faces.max() >= len(vertices):
        raise ValueError(f"{path}: a face refers to a vertex that does not exist")
    used = np.unique(faces)
    vertices = vertices[used]
    faces = np.searchsorted(used, faces)
    if not np.all(np.isfinite(vertices)):
        raise ValueError(f"{path}: the mesh has non-finite vertex coordinates")
    with np.errstate(all="ignore"):
        vertices = vertices * scale
        largest = float(np.max(np.abs(vertices)))
    if not largest <= COORDINATE_LIMIT:
        raise ValueError(f"{path}: scaled by {scale:g}, its coordinates reach {largest:g} m "
                         f"(at most {COORDINATE_LIMIT:g})")
    size = mesh_size(vertices)
    low, high = SIZE_RANGE
    if size == 0.0:
        raise ValueError(f"{path}: the mesh's vertices are all one point")
    if not low <= size <= high:
        raise ValueError(f"{path}: scaled by {scale:g}, the mesh is {size:g} m across "
                         f"(a solid is {low:g} to {high:g} m across)")
    # Vertices repeated in the file (an STL repeats them per triangle) become one.
    first = first_of_equal_rows(vertices)
    distinct = np.unique(first)
    faces = np.searchsorted(distinct, first[faces])
    return SurfaceMesh(str(path.resolve()), scale, vertices[distinct], faces, hashlib.sha256(data).hexdigest())


def mesh_hull(vertices, flatness: float = FLATNESS, min_angle: float = MIN_FACET_ANGLE):
    """The convex hull of mesh ``vertices`` (k, 3) with coplanar triangles merged and narrow
    facets dropped (the module's docstring), as ``(ValidatedPolytope, HullReport)``.

    Raises:
        ValueError: for a flat or degenerate hull.
    """
    from scipy.spatial import ConvexHull, QhullError, cKDTree

    points = np.asarray(vertices, dtype=float)
    size = mesh_size(points) if len(points) else 0.0
    if len(points) < 4 or size == 0.0:
        raise ValueError("the mesh has fewer than four distinct vertices: its hull is degenerate")
    centered = points - points.mean(axis=0)
    thinnest = np.linalg.svd(centered, full_matrices=False)[2][-1]
    thickness = float(np.ptp(centered @ thinnest))
    if thickness <= flatness * size:
        raise ValueError(f"the mesh is flat: its hull is {thickness:.3g} thick across {size:.3g} "
                         f"(at most {flatness:g} of its size)")
    try:
        hull = ConvexHull(points)
    except QhullError:
        raise ValueError("the mesh's hull is degenerate: qhull cannot build it") from None
    normals, offsets, _ = coplanar_planes(points, hull, flatness * size)
    _, interior = volume_and_centroid(points, hull)
    planes = cKDTree(normals)
    keep = np.ones(len(normals), dtype=bool)
    narrow_kept = np.zeros(len(normals), dtype=bool)
    try:
        polytope = halfspace_corners(normals, offsets, interior, near=points)
    except ValueError:
        raise ValueError("the mesh's hull is degenerate: its facets bound no solid") from None
    while True:
        _, centroid = volume_and_centroid(polytope.points, polytope.hull)
        loops = polytope.facet_vertices
        angles = facet_widths(polytope.points, loops) / np.linalg.norm(_facet_centres(polytope) - centroid, axis=1)
        _, plane = planes.query(polytope.normals)
        narrow = _unique_ints(plane[angles < min_angle])
        narrow = narrow[~narrow_kept[narrow]]
        if not len(narrow):
            break
        trial = keep.copy()
        trial[narrow] = False
        try:
            candidate = halfspace_corners(normals[trial], offsets[trial], interior, near=points)
            growth = candidate.points @ normals[narrow].T - offsets[narrow]
            restore = narrow[np.any(growth > min_angle * size, axis=0)]
        except ValueError:  # the other planes bound no solid
            candidate, restore = None, narrow
        narrow_kept[restore] = True
        trial[restore] = True
        keep = trial
        polytope = candidate if not len(restore) else halfspace_corners(normals[keep], offsets[keep], interior,
                                                                         near=points)
    report = HullReport(triangles=len(hull.simplices), planes=len(normals), dropped=int(np.count_nonzero(~keep)),
                        kept=int(np.count_nonzero(narrow_kept)))
    return polytope, report


def _facet_centres(polytope) -> np.ndarray:
    """The mean of each facet's vertices."""
    lengths = np.array([len(loop) for loop in polytope.facet_vertices])
    sums = np.zeros((len(lengths), 3))
    np.add.at(sums, np.repeat(np.arange(len(lengths)), lengths), polytope.points[np.concatenate(polytope.facet_vertices)])
    return sums / lengths[:, None]


def _unique_ints(values) -> np.ndarray:
    return np.unique(np.asarray(values, dtype=int))


class MeshPolyhedron(ConvexPolyhedron):
    """The convex hull of a mesh (:func:`mesh_hull`) as a :class:`~drake_grasp.geometry.solids.ConvexPolyhedron`,
    remembering the mesh, its file and scale, and the density of its plant body.

    Args:
        mesh: the :class:`SurfaceMesh` (:func:`read_mesh`).
        density: kg/m^3 (in :data:`DENSITY_RANGE`), default :data:`DEFAULT_DENSITY`.
        name: identifier (results, command line, file names: :func:`mesh_name`); default the
            file's stem (:func:`default_mesh_name`).
        display_name: human-readable name; default from the name.
    """

    def __init__(self, mesh: SurfaceMesh, density: float = DEFAULT_DENSITY, name: str | None = None,
                 display_name: str | None = None):
        density = check_density(density)
        name = default_mesh_name(mesh.path) if name is None else mesh_name(name)
        polytope, report = mesh_hull(mesh.vertices)
        super().__init__(polytope, name=name, display_name=display_name_of(name, display_name))
        self.mesh = mesh
        self.density = density
        self.hull_report = report
        self._hull_record = None

    def hull_record(self) -> dict:
        """What building the hull did and how it differs from the mesh: the :class:`HullReport`
        (qhull's ``triangles``, the ``planes`` they merged into, narrow facets ``dropped`` and
        ``kept``), whether the mesh is ``watertight`` (closed, consistently wound: trimesh), its
        ``mesh_volume`` and the ``hull_volume`` (m^3), their ``volume_ratio`` (hull over mesh)
        and whether the mesh is ``convex`` (a ratio within :data:`NON_CONVEX_VOLUME` of 1); the
        mesh's volume, the ratio and ``convex`` are None for a mesh that is not closed."""
        if self._hull_record is None:
            with _quiet():
                import trimesh

                surface = trimesh.Trimesh(self.mesh.vertices, self.mesh.faces, process=False)
                closed = bool(surface.is_watertight and surface.is_winding_consistent)
                mesh_volume = abs(float(surface.volume)) if closed else None
            if mesh_volume is not None and not mesh_volume > 0.0:
                closed, mesh_volume = False, None
            ratio = None if mesh_volume is None else float(self.volume) / mesh_volume
            self._hull_record = self.hull_report._asdict() | {
                "watertight": closed, "mesh_volume": mesh_volume, "hull_volume": float(self.volume),
                "volume_ratio": ratio, "convex": None if ratio is None else bool(ratio <= 1.0 + NON_CONVEX_VOLUME)}
        return dict(self._hull_record)

    def hull_note(self) -> str | None:
        """One line saying that the contacts are on the hull of a mesh that is not convex, or not
        closed (so that whether it is convex is not known); None for a closed convex mesh."""
        record = self.hull_record()
        if record["convex"] is None:
            return (f"the mesh is not closed (not watertight), so whether it is convex is not known: the "
                    f"contacts are on its convex hull ({self.num_faces} facets)")
        if not record["convex"]:
            return (f"the mesh is not convex: the contacts are on its convex hull, which holds "
                    f"{record['volume_ratio']:.3g} times its volume (hull facets span its hollows)")
        return None

    def plant_geometry(self, height: float | None = None) -> PlantGeometry:
        """The hull's convex mesh (collision geometry, mass and inertia), with the mesh as visual
        geometry, its file and scale, and the density."""
        geometry = super().plant_geometry(height)
        return dataclasses.replace(geometry, visual_vertices=self.mesh.vertices, visual_faces=self.mesh.faces,
                                   mesh_file=self.mesh.path, scale=self.mesh.scale, density=self.density)

    def source_record(self) -> dict:
        """What names the object: enough to load it again (:func:`mesh_from_record`)."""
        return {"name": self.name, "display_name": self.display_name, "mesh": self.mesh.path,
                "scale": self.mesh.scale, "density": self.density, "sha256": self.mesh.sha256}

    def to_dict(self) -> dict:
        out = super().to_dict()
        del out["vertices"]  # the mesh file names the geometry
        return out | self.source_record() | {
            "kind": "mesh", "volume": float(self.volume), "mesh_vertices": len(self.mesh.vertices),
            "mesh_faces": len(self.mesh.faces), "hull_vertices": len(self.vertices),
            "hull": self.hull_record()}

    def __repr__(self):
        return f"MeshPolyhedron(name={self.name!r}, mesh={self.mesh.path!r}, faces={self.num_faces})"


@functools.lru_cache(maxsize=16)
def _load(path: str, stamp, scale: float, density: float, name, display_name) -> MeshPolyhedron:
    return MeshPolyhedron(read_mesh(path, scale), density, name, display_name)


def load_mesh_object(path, scale: float = 1.0, density: float = DEFAULT_DENSITY, name: str | None = None,
                     display_name: str | None = None) -> MeshPolyhedron:
    """The solid of the mesh file ``path`` (OBJ or STL): its convex hull (:class:`MeshPolyhedron`).

    Args:
        path: the file.
        scale: factor from the file's units to metres (> 0).
        density: kg/m^3 of the plant body (in :data:`DENSITY_RANGE`).
        name: identifier (:func:`mesh_name`); default the file's stem (:func:`default_mesh_name`).
        display_name: default from the name.

    A file already loaded with the same arguments (and not changed since) gives the same object.

    Raises:
        ValueError: naming the file and the problem (:func:`read_mesh`, :func:`mesh_hull`).
    """
    scale = positive_size("mesh scale", scale)
    density = check_density(density)
    resolved = Path(path).expanduser()
    name = default_mesh_name(resolved) if name is None else mesh_name(name)
    display_name = display_name_of(name, display_name)
    try:
        status = os.stat(resolved)
        stamp = (status.st_mtime_ns, status.st_size, str(resolved.resolve()))
    except OSError:
        stamp = None
    if stamp is None:
        return MeshPolyhedron(read_mesh(resolved, scale), density, name, display_name)
    try:
        return _load(str(resolved), stamp, scale, density, name, display_name)
    except ValueError as error:
        message = str(error)
        raise ValueError(message if message.startswith(str(resolved)) else f"{resolved}: {message}") from None


def mesh_from_record(record: dict) -> MeshPolyhedron:
    """The object of a :meth:`MeshPolyhedron.source_record` (or ``to_dict``), checking that the
    file has not changed (its ``sha256``)."""
    obj = load_mesh_object(record["mesh"], record.get("scale", 1.0), record.get("density", DEFAULT_DENSITY),
                           name=record.get("name"), display_name=record.get("display_name"))
    if record.get("sha256") not in (None, obj.mesh.sha256):
        raise ValueError(f"{record['mesh']}: the file has changed since the mesh {record.get('name')!r} was read")
    return obj
