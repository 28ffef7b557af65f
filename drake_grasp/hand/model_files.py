"""The model files of ``models/``: generated from the parameters, loaded
through a package.

Every number in the model files comes from
:mod:`drake_grasp.hand.parameters`; :func:`generated_model_files` writes the
text of every file and a test checks that the committed files equal it.
Regenerate them with ``python -m drake_grasp.hand.model_files``.

Files (``package://drake_grasp/...``):

- ``hand/utah_mit_hand.sdf`` -- palm, three fingers, opposed thumb (16 joints).
- ``arm/arm.sdf`` -- the four-joint arm (waist, shoulder, elbow, wrist).
- ``table/table.sdf`` -- a table top.
- ``objects/<name>.sdf`` (+ ``.obj``) -- the catalog objects as prisms.
- ``scenes/hand_arm.dmd.yaml`` -- model directives: arm on the world, hand on
  the arm's wrist (20 joints).
- ``scenes/table.dmd.yaml`` -- the table welded to the world.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import Dict, Optional

import numpy as np

from drake_grasp.hand.parameters import FINGER_NAMES, HandArmParameters, default_parameters

__all__ = [
    "PACKAGE_NAME",
    "models_directory",
    "package_xml_path",
    "generated_model_files",
    "write_model_files",
    "configure_parser",
    "mass_properties",
    "mesh_obj",
    "object_model_files",
    "object_plant_geometry",
    "add_object_model",
    "object_sdf",
    "object_model_url",
    "HAND_ARM_DIRECTIVES_URL",
    "TABLE_DIRECTIVES_URL",
]

#: Name of the package declared by ``models/package.xml``.
PACKAGE_NAME = "drake_grasp"
HAND_ARM_DIRECTIVES_URL = f"package://{PACKAGE_NAME}/scenes/hand_arm.dmd.yaml"
TABLE_DIRECTIVES_URL = f"package://{PACKAGE_NAME}/scenes/table.dmd.yaml"

#: Rotation from the palm frame H to a finger base frame F before the mount
#: angle (columns: x_F, y_F, z_F in H): y_F = x_H, z_F = -z_H (curls to the
#: thumb).
R_HF = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])
#: Rotation from H to the thumb base frame T: z_T = x_H, y_T = z_H.
R_HT = np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])


# --------------------------------------------------------------------------
# Locating the package


def models_directory() -> Path:
    """The directory holding ``package.xml``: the source tree's ``models/`` or,
    when installed, the package ``drake_grasp.models`` (``models/`` is
    installed there, see ``pyproject.toml``)."""
    package = Path(__file__).resolve().parents[1]  # drake_grasp/hand/model_files.py -> drake_grasp
    for candidate in (package.parent / "models", package / "models"):
        if (candidate / "package.xml").is_file():
            return candidate
    try:  # any other layout importlib knows about
        from importlib.resources import files

        candidate = Path(str(files("drake_grasp.models")))
        if (candidate / "package.xml").is_file():
            return candidate
    except (ModuleNotFoundError, TypeError):  # pragma: no cover - depends on install
        pass
    return package.parent / "models"


def generated_models_directory(parameters: Optional[HandArmParameters] = None) -> Path:
    """The package directory for ``parameters``: ``models/`` for the defaults
    (the committed files), otherwise the files :func:`generated_model_files`
    writes for them, in the cache (``$DRAKE_GRASP_CACHE`` or
    ``~/.cache/drake_grasp``) under a hash of the parameters."""
    import hashlib
    import json
    from dataclasses import asdict

    if parameters is None or parameters == default_parameters():
        return models_directory()
    from drake_grasp.hand.manipulability import cache_directory

    key = hashlib.sha256(json.dumps(asdict(parameters), sort_keys=True, default=float).encode()).hexdigest()[:20]
    directory = cache_directory() / "models" / key
    if not (directory / "package.xml").is_file():
        files = generated_model_files(parameters)
        for relative, text in files.items():
            if relative != "package.xml":
                _write_atomically(directory / relative, text)
        _write_atomically(directory / "package.xml", files["package.xml"])  # last: marks the set complete
    return directory


def _write_atomically(path: Path, text: str) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    temporary = path.with_name(path.name + ".tmp")
    temporary.write_text(text)
    temporary.replace(path)


def package_xml_path(parameters: Optional[HandArmParameters] = None) -> Path:
    path = generated_models_directory(parameters) / "package.xml"
    if not path.is_file():  # pragma: no cover - broken install
        raise OSError(f"the model package is missing: {path}")
    return path


def configure_parser(parser, parameters: Optional[HandArmParameters] = None):
    """Register the ``drake_grasp`` package with a ``pydrake`` ``Parser``.

    Args:
        parser: ``pydrake.multibody.parsing.Parser``.
        parameters: the models' parameters; None or the defaults load the
            committed ``models/``, others the files generated for them
            (:func:`generated_models_directory`).

    Returns:
        the same parser, so ``configure_parser(Parser(plant))`` reads well.

    Raises:
        ValueError: the parser already maps the package to other models.
    """
    package_map = parser.package_map()
    path = package_xml_path(parameters)
    if not package_map.Contains(PACKAGE_NAME):
        package_map.AddPackageXml(str(path))
    elif Path(package_map.GetPath(PACKAGE_NAME)).resolve() != path.parent.resolve():
        raise ValueError("this parser already loads the drake_grasp models of other parameters")
    return parser


def object_model_url(name: str) -> str:
    return f"package://{PACKAGE_NAME}/objects/{name}.sdf"


# --------------------------------------------------------------------------
# Small SDFormat writers


def _fmt(value: float) -> str:
    text = f"{float(value):.9g}"
    return "0" if text in ("-0", "0") else text


def _vec(values) -> str:
    return " ".join(_fmt(v) for v in values)


def _rpy(rotation: np.ndarray) -> np.ndarray:
    """Roll-pitch-yaw (SDFormat's extrinsic x-y-z) of a rotation matrix."""
    rotation = np.asarray(rotation, dtype=float)
    pitch = -math.asin(max(-1.0, min(1.0, rotation[2, 0])))
    roll = math.atan2(rotation[2, 1], rotation[2, 2])
    yaw = math.atan2(rotation[1, 0], rotation[0, 0])
    return np.array([roll, pitch, yaw])


def _pose(xyz, rpy=(0.0, 0.0, 0.0), relative_to: Optional[str] = None) -> str:
    attribute = f' relative_to="{relative_to}"' if relative_to else ""
    return f"<pose{attribute}>{_vec(xyz)} {_vec(rpy)}</pose>"


def _cylinder_inertia(mass: float, radius: float, length: float):
    """(I_perpendicular, I_axial) of a solid cylinder about its centre."""
    return mass * (3 * radius**2 + length**2) / 12.0, mass * radius**2 / 2.0


def _inertial(mass, xyz, rpy, ixx, iyy, izz, ixy=0.0, ixz=0.0, iyz=0.0) -> str:
    return (
        f"<inertial>{_pose(xyz, rpy)}<mass>{_fmt(mass)}</mass>"
        f"<inertia><ixx>{_fmt(ixx)}</ixx><ixy>{_fmt(ixy)}</ixy><ixz>{_fmt(ixz)}</ixz>"
        f"<iyy>{_fmt(iyy)}</iyy><iyz>{_fmt(iyz)}</iyz><izz>{_fmt(izz)}</izz></inertia></inertial>"
    )


def _material(rgba) -> str:
    return f"<material><diffuse>{_vec(rgba)}</diffuse></material>"


def _capsule_link_body(name: str, mass: float, radius: float, start, end, rgba) -> str:
    """Inertial and visual of a capsule from ``start`` to ``end`` (link frame)."""
    start, end = np.asarray(start, float), np.asarray(end, float)
    axis = end - start
    length = float(np.linalg.norm(axis))
    direction = axis / length
    # A rotation taking +z to ``direction`` (about x, since every digit link
    # lies in the y-z plane of its frame).
    rpy = (math.atan2(-direction[1], direction[2]), 0.0, 0.0)
    center = (start + end) / 2
    perpendicular, axial = _cylinder_inertia(mass, radius, length)
    return (
        _inertial(mass, center, rpy, perpendicular, perpendicular, axial)
        + f'<visual name="{name}_visual">{_pose(center, rpy)}'
        f"<geometry><capsule><radius>{_fmt(radius)}</radius><length>{_fmt(length)}</length></capsule></geometry>"
        f"{_material(rgba)}</visual>"
    )


def _revolute_joint(name, parent, child, axis, lower, upper, effort, damping) -> str:
    return (
        f'<joint name="{name}" type="revolute"><parent>{parent}</parent><child>{child}</child>'
        f"<axis><xyz>{_vec(axis)}</xyz><limit><lower>{_fmt(lower)}</lower><upper>{_fmt(upper)}</upper>"
        f"<effort>{_fmt(effort)}</effort></limit><dynamics><damping>{_fmt(damping)}</damping></dynamics></axis></joint>"
    )


def _proximity(contact, hydroelastic: str = "", resolution: Optional[float] = None) -> str:
    """Proximity properties: Coulomb friction ``contact.friction`` and,
    optionally, ``hydroelastic`` = "rigid" (with the point-contact stiffness
    used between two rigid shapes), "compliant" (the fingertip pads) or
    "table" (a compliant table top, so that a prism standing on it has a
    pressure patch, not the single point of a rigid-rigid contact, on which
    it rocks and sinks), with the moduli and resolutions of
    ``contact`` (:class:`~drake_grasp.hand.parameters.ContactParameters`); ``resolution``
    replaces the rigid shapes' resolution hint."""
    mu = contact.friction
    extra = ""
    if hydroelastic == "rigid":
        extra = ("<drake:rigid_hydroelastic/>"
                 f"<drake:mesh_resolution_hint>{_fmt(resolution or contact.rigid_resolution)}"
                 "</drake:mesh_resolution_hint>"
                 f"<drake:point_contact_stiffness>{_fmt(contact.rigid_point_stiffness)}</drake:point_contact_stiffness>")
    elif hydroelastic == "compliant":
        extra = (
            "<drake:compliant_hydroelastic/>"
            f"<drake:hydroelastic_modulus>{_fmt(contact.pad_modulus)}</drake:hydroelastic_modulus>"
            f"<drake:mesh_resolution_hint>{_fmt(contact.pad_resolution)}</drake:mesh_resolution_hint>"
            f"<drake:hunt_crossley_dissipation>{_fmt(contact.pad_dissipation)}</drake:hunt_crossley_dissipation>"
        )
    elif hydroelastic == "table":
        extra = (
            "<drake:compliant_hydroelastic/>"
            f"<drake:hydroelastic_modulus>{_fmt(contact.table_modulus)}</drake:hydroelastic_modulus>"
            f"<drake:hunt_crossley_dissipation>{_fmt(contact.pad_dissipation)}</drake:hunt_crossley_dissipation>"
        )
    return (
        "<drake:proximity_properties>"
        f"<drake:mu_dynamic>{_fmt(mu)}</drake:mu_dynamic><drake:mu_static>{_fmt(mu)}</drake:mu_static>"
        f"{extra}</drake:proximity_properties>"
    )


def _sdf(model_name: str, body: str) -> str:
    return (
        '<?xml version="1.0"?>\n'
        "<!-- Generated by drake_grasp.hand.model_files from drake_grasp/hand/parameters.py; do not edit. -->\n"
        '<sdf version="1.9" xmlns:drake="http://drake.mit.edu">\n'
        f'<model name="{model_name}">\n'
        + body.replace("><link", ">\n<link").replace("><joint", ">\n<joint").replace("><frame", ">\n<frame")
        + "\n</model>\n</sdf>\n"
    )


# --------------------------------------------------------------------------
# The hand


#: Effort limits (N m) and joint damping (N m s) of the digits and the arm.
DIGIT_EFFORT_LIMIT = 5.0
DIGIT_DAMPING = 0.002
ARM_EFFORT_LIMIT = 400.0
ARM_DAMPING = 0.5

_FINGER_RGBA = (0.80, 0.80, 0.85, 1.0)
_THUMB_RGBA = (0.85, 0.75, 0.70, 1.0)
_TIP_RGBA = (0.90, 0.30, 0.20, 1.0)


def _turn_about_y_towards_z(angle: float) -> np.ndarray:
    """Rotation about y_H taking x_H towards +z_H by ``angle``."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, 0.0, -s], [0.0, 1.0, 0.0], [s, 0.0, c]])


def digit_base_pose(parameters: HandArmParameters, digit: str):
    """(p_HF (3,), R_HF (3, 3)) of a digit's base frame in the palm frame."""
    hand = parameters.hand
    front = hand.palm_size[0]
    if digit == "thumb":
        return (np.array([front, 0.0, hand.thumb_base_height]),
                _turn_about_y_towards_z(hand.thumb_mount_angle) @ R_HT)
    index = FINGER_NAMES.index(digit)
    return (np.array([front, hand.finger_lateral_offsets[index], hand.finger_base_height]),
            _turn_about_y_towards_z(hand.finger_mount_angle) @ R_HF)


def _digit_sdf(parameters: HandArmParameters, digit: str) -> str:
    hand = parameters.hand
    is_thumb = digit == "thumb"
    spec = hand.thumb if is_thumb else hand.finger
    l0, l1, l2, l3 = spec.link_lengths
    radius = spec.link_radius
    rgba = _THUMB_RGBA if is_thumb else _FINGER_RGBA
    p_HF, R = digit_base_pose(parameters, digit)
    base = f"{digit}_base"
    parts = [f'<frame name="{base}" attached_to="palm">{_pose(p_HF, _rpy(R), "palm")}</frame>']
    if is_thumb:
        along = np.array([0.0, 0.0, 1.0])  # links run along z_T (Eq 54)
        knuckle_end = l0 * along
        proximal_rpy = (0.0, 0.0, 0.0)
        flexion_axis = (-1.0, 0.0, 0.0)  # flexion turns z_T towards +y_T
    else:
        along = np.array([0.0, 1.0, 0.0])  # links run along y_F (Eq 52)
        phi = spec.phi
        knuckle_end = l0 * np.array([0.0, math.cos(phi), math.sin(phi)])
        proximal_rpy = (phi, 0.0, 0.0)
        flexion_axis = (1.0, 0.0, 0.0)  # flexion turns y_F towards +z_F
    names = ["knuckle", "proximal", "middle", "distal"]
    lengths = [l0, l1, l2, l3]
    masses = spec.link_masses
    joint_names = ["abduction", "flexion_1", "flexion_2", "flexion_3"]
    for index, link in enumerate(names):
        link_name = f"{digit}_{link}"
        if index == 0:
            pose = _pose((0, 0, 0), (0, 0, 0), base)
            start, end = np.zeros(3), knuckle_end
            parent = "palm"
            axis = (0.0, 1.0, 0.0)  # abduction about y_F
        else:
            parent = f"{digit}_{names[index - 1]}"
            if index == 1:
                pose = _pose(knuckle_end, proximal_rpy, parent)
            else:
                pose = _pose(lengths[index - 1] * along, (0, 0, 0), parent)
            start, end = np.zeros(3), lengths[index] * along
            axis = flexion_axis
        body = _capsule_link_body(link_name, masses[index], radius, start, end, rgba)
        if index == 3:
            tip = end
            body += (
                f'<visual name="{digit}_tip_visual">{_pose(tip)}<geometry><sphere><radius>{_fmt(radius)}'
                f"</radius></sphere></geometry>{_material(_TIP_RGBA)}</visual>"
                f'<collision name="{digit}_tip_collision">{_pose(tip)}<geometry><sphere><radius>{_fmt(radius)}'
                f"</radius></sphere></geometry>{_proximity(parameters.contact, 'compliant')}</collision>"
            )
        parts.append(f'<link name="{link_name}">{pose}{body}</link>')
        parts.append(
            _revolute_joint(f"{digit}_{joint_names[index]}", parent, link_name, axis,
                            spec.lower_limits[index], spec.upper_limits[index],
                            DIGIT_EFFORT_LIMIT, DIGIT_DAMPING)
        )
    parts.append(f'<frame name="{digit}_tip" attached_to="{digit}_distal">{_pose(l3 * along, (0, 0, 0), f"{digit}_distal")}</frame>')
    return "".join(parts)


def hand_sdf(parameters: HandArmParameters) -> str:
    hand = parameters.hand
    sx, sy, sz = hand.palm_size
    center = (sx / 2, 0.0, 0.0)
    mass = hand.palm_mass
    palm = (
        '<link name="palm">'
        + _inertial(mass, center, (0, 0, 0), mass * (sy**2 + sz**2) / 12, mass * (sx**2 + sz**2) / 12,
                    mass * (sx**2 + sy**2) / 12)
        + f'<visual name="palm_visual">{_pose(center)}<geometry><box><size>{_vec(hand.palm_size)}</size></box>'
        f"</geometry>{_material((0.45, 0.45, 0.50, 1.0))}</visual>"
        + f'<collision name="palm_collision">{_pose(center)}<geometry><box><size>{_vec(hand.palm_size)}</size>'
        f"</box></geometry>{_proximity(parameters.contact)}</collision>"
        "</link>"
    )
    digits = "".join(_digit_sdf(parameters, digit) for digit in FINGER_NAMES)
    return _sdf("utah_mit_hand", palm + digits)


# --------------------------------------------------------------------------
# The arm


def arm_sdf(parameters: HandArmParameters) -> str:
    arm = parameters.arm
    radius = arm.link_radius
    m_column, m_upper, m_fore, m_wrist = arm.link_masses
    grey = (0.95, 0.60, 0.10, 1.0)
    x_axis_rpy = (0.0, math.pi / 2, 0.0)  # capsule (z) along +x
    parts = []
    parts.append(
        '<link name="arm_base">'
        + _inertial(10.0, (0, 0, 0.025), (0, 0, 0), 0.05, 0.05, 0.05)
        + f'<visual name="arm_base_visual">{_pose((0, 0, 0.025))}<geometry><cylinder><radius>{_fmt(2 * radius)}'
        f"</radius><length>0.05</length></cylinder></geometry>{_material((0.3, 0.3, 0.3, 1))}</visual></link>"
    )
    h = arm.shoulder_height
    perpendicular, axial = _cylinder_inertia(m_column, radius, h)
    parts.append(
        f'<link name="arm_column">{_pose((0, 0, 0), (0, 0, 0), "arm_base")}'
        + _inertial(m_column, (0, 0, h / 2), (0, 0, 0), perpendicular, perpendicular, axial)
        + f'<visual name="arm_column_visual">{_pose((0, 0, h / 2))}<geometry><cylinder><radius>{_fmt(radius)}'
        f"</radius><length>{_fmt(h)}</length></cylinder></geometry>{_material(grey)}</visual></link>"
    )
    parts.append(_revolute_joint("arm_waist", "arm_base", "arm_column", (0, 0, 1), arm.lower_limits[0],
                                 arm.upper_limits[0], ARM_EFFORT_LIMIT, ARM_DAMPING))
    chain = [
        ("arm_upper_arm", "arm_column", (0, 0, h), arm.upper_arm_length, m_upper, "arm_shoulder"),
        ("arm_forearm", "arm_upper_arm", (arm.upper_arm_length, 0, 0), arm.forearm_length, m_fore, "arm_elbow"),
        ("arm_wrist", "arm_forearm", (arm.forearm_length, 0, 0), arm.wrist_length, m_wrist, "arm_wrist_pitch"),
    ]
    for index, (name, parent, offset, length, mass, joint) in enumerate(chain):
        perpendicular, axial = _cylinder_inertia(mass, radius * 0.8, length)
        parts.append(
            f'<link name="{name}">{_pose(offset, (0, 0, 0), parent)}'
            + _inertial(mass, (length / 2, 0, 0), x_axis_rpy, perpendicular, perpendicular, axial)
            + f'<visual name="{name}_visual">{_pose((length / 2, 0, 0), x_axis_rpy)}<geometry><capsule><radius>'
            f"{_fmt(radius * 0.8)}</radius><length>{_fmt(length)}</length></capsule></geometry>"
            f"{_material(grey)}</visual></link>"
        )
        parts.append(_revolute_joint(joint, parent, name, (0, 1, 0), arm.lower_limits[index + 1],
                                     arm.upper_limits[index + 1], ARM_EFFORT_LIMIT, ARM_DAMPING))
    parts.append(f'<frame name="palm_mount" attached_to="arm_wrist">{_pose((arm.wrist_length, 0, 0), (0, 0, 0), "arm_wrist")}</frame>')
    return _sdf("arm", "".join(parts))


# --------------------------------------------------------------------------
# Table and objects


def table_sdf(parameters: HandArmParameters) -> str:
    table = parameters.table
    size = table.size
    center = (0.0, 0.0, -size[2] / 2)
    body = (
        '<link name="table_top">'
        + _inertial(20.0, center, (0, 0, 0), 1.0, 1.0, 1.0)
        + f'<visual name="table_visual">{_pose(center)}<geometry><box><size>{_vec(size)}</size></box></geometry>'
        f"{_material((0.55, 0.40, 0.25, 1.0))}</visual>"
        + f'<collision name="table_collision">{_pose(center)}<geometry><box><size>{_vec(size)}</size></box>'
        f"</geometry>{_proximity(parameters.contact, 'table')}</collision></link>"
    )
    return _sdf("table", body)


def mass_properties(geometry, density: float):
    """Mass (kg), centre of mass (3,) and rotational inertia about it (3, 3) of
    a body of ``geometry`` (:class:`~drake_grasp.geometry.convex_object.PlantGeometry`)
    at ``density`` (kg/m^3)."""
    return density * geometry.volume, np.asarray(geometry.centroid, float), density * geometry.unit_inertia


def mesh_obj(vertices, faces) -> str:
    """Wavefront OBJ of a mesh: ``vertices`` (k, 3), ``faces`` tuples of
    vertex indices (0-based) counter-clockwise seen from outside."""
    lines = ["# Generated by drake_grasp.hand.model_files; do not edit."]
    lines += [f"v {_vec(vertex)}" for vertex in np.asarray(vertices, float)]
    lines += ["f " + " ".join(str(int(i) + 1) for i in face) for face in faces]
    return "\n".join(lines) + "\n"


def _placed(geometry, shape: str) -> str:
    """A shape centred on the geometry's centroid: a ``<pose>`` unless that is the origin."""
    center = np.asarray(geometry.centroid, float)
    return (_pose(center) if np.any(center != 0) else "") + f"<geometry>{shape}</geometry>"


def _mesh_shape(name: str, geometry) -> str:
    return f"<geometry><mesh><uri>{name}.obj</uri><drake:declare_convex/></mesh></geometry>"


def _cylinder_shape(name: str, geometry) -> str:
    return _placed(geometry, f"<cylinder><radius>{_fmt(geometry.radius)}</radius>"
                             f"<length>{_fmt(geometry.height)}</length></cylinder>")


def _sphere_shape(name: str, geometry) -> str:
    return _placed(geometry, f"<sphere><radius>{_fmt(geometry.radius)}</radius></sphere>")


#: A sphere's resolution hint is at least this fraction of its radius: its whole surface is
#: curved, and at the cylinder's 5 mm the fingertip pads' contact patches on the catalog sphere
#: (radius 40 mm) cost four times a cube's and the loop runs below real time; at a quarter of
#: the radius (10 mm, the mesh within 0.3 mm of the sphere) it runs at 1.2-1.5 times real time.
SPHERE_RESOLUTION = 0.25


def _rigid_resolution(geometry, contact) -> Optional[float]:
    """The resolution hint of a rigid body's mesh: :data:`SPHERE_RESOLUTION` of a sphere's radius
    if that is coarser than ``contact.rigid_resolution``; None (the default hint) otherwise."""
    if geometry.kind == "sphere":
        return max(contact.rigid_resolution, SPHERE_RESOLUTION * geometry.radius)
    return None


#: The SDFormat shape of each :class:`~drake_grasp.geometry.convex_object.PlantGeometry` kind
#: (the pose and ``<geometry>`` of a visual or a collision) and whether it has a mesh file.
_SHAPES = {
    "extruded_polygon": (_mesh_shape, True),
    "convex_mesh": (_mesh_shape, True),
    "cylinder": (_cylinder_shape, False),
    "sphere": (_sphere_shape, False),
}


def _shape(geometry):
    try:
        return _SHAPES[geometry.kind]
    except KeyError:
        raise ValueError(f"no SDFormat shape for plant geometry of kind {geometry.kind!r}; "
                         f"known kinds: {', '.join(_SHAPES)}") from None


def object_sdf(name: str, geometry, parameters: HandArmParameters) -> str:
    """The SDFormat model ``name`` of one rigid body of ``geometry``
    (:class:`~drake_grasp.geometry.convex_object.PlantGeometry`, any kind; the body
    frame is the object frame): its mass properties at the geometry's own
    density (a solid from a mesh) or ``parameters.prism.density``, a visual
    and a rigid hydroelastic collision (a convex mesh ``<name>.obj`` beside
    the file, :func:`object_model_files`, with ``drake:declare_convex``; a
    cylinder; a sphere). A geometry with a visual mesh of its own (a solid
    from a mesh file: the mesh, whose hull is the collision geometry) shows
    it, ``<name>_visual.obj``."""
    density = parameters.prism.density if geometry.density is None else geometry.density
    mass, com, inertia = mass_properties(geometry, density)
    inertial = _inertial(mass, com, (0, 0, 0), inertia[0, 0], inertia[1, 1], inertia[2, 2],
                         inertia[0, 1], inertia[0, 2], inertia[1, 2])
    shape = _shape(geometry)[0](name, geometry)
    visual = shape if geometry.visual_vertices is None else (
        f"<geometry><mesh><uri>{name}_visual.obj</uri></mesh></geometry>")
    body = (
        f'<link name="{name}">{inertial}'
        f'<visual name="{name}_visual">{visual}{_material((0.2, 0.5, 0.9, 1.0))}</visual>'
        f'<collision name="{name}_collision">{shape}'
        f'{_proximity(parameters.contact, "rigid", _rigid_resolution(geometry, parameters.contact))}</collision></link>'
    )
    return _sdf(name, body)


def object_model_files(name: str, geometry, parameters: HandArmParameters) -> Dict[str, str]:
    """The model files of an object body, keyed by path relative to
    ``models/``: ``objects/<name>.sdf`` (:func:`object_sdf`) and, for a
    mesh, the ``objects/<name>.obj`` (:func:`mesh_obj`) it refers to (and
    ``objects/<name>_visual.obj``, a visual mesh of its own). ``name`` names files and the
    model, never a path (:func:`~drake_grasp.base.io.file_name_word`, ``ValueError``)."""
    from drake_grasp.base.io import file_name_word

    try:
        file_name_word(name)
    except ValueError as error:
        raise ValueError(f"the object's name cannot name its model files: {error}") from None
    files = {f"objects/{name}.sdf": object_sdf(name, geometry, parameters)}
    if _shape(geometry)[1]:
        files[f"objects/{name}.obj"] = mesh_obj(geometry.vertices, geometry.faces)
    if geometry.visual_vertices is not None:
        files[f"objects/{name}_visual.obj"] = mesh_obj(geometry.visual_vertices, geometry.visual_faces)
    return files


def object_plant_geometry(obj, parameters: HandArmParameters):
    """The :class:`~drake_grasp.geometry.convex_object.PlantGeometry` of ``obj``'s body: a planar object
    extruded by ``parameters.prism.height`` (its mid-plane is the object's plane), a solid as it is."""
    return obj.body_geometry(parameters.prism.height)


def add_object_model(parser, obj, parameters: Optional[HandArmParameters] = None):
    """Add the model of ``obj``'s body (:func:`object_model_files`) to ``parser`` (whose package
    map :func:`configure_parser` has set up for the same ``parameters``) and return its model
    instances.

    An object whose files the package holds as they are (the planar catalog's, committed in
    ``models/objects`` or generated for ``parameters``) is loaded from the package
    (:func:`object_model_url`); any other (a solid, an object from a mesh) from files written
    once into the cache (``$DRAKE_GRASP_CACHE`` or ``~/.cache/drake_grasp``) under a hash of
    their text.
    """
    parameters = parameters or default_parameters()
    files = object_model_files(obj.name, object_plant_geometry(obj, parameters), parameters)
    package = generated_models_directory(parameters)
    if all((package / relative).is_file() and (package / relative).read_text() == text
           for relative, text in files.items()):
        return parser.AddModels(url=object_model_url(obj.name))
    import hashlib

    from drake_grasp.hand.manipulability import cache_directory

    digest = hashlib.sha256("\0".join(f"{k}\0{v}" for k, v in sorted(files.items())).encode()).hexdigest()[:20]
    directory = cache_directory() / "objects" / digest
    sdf = directory / f"objects/{obj.name}.sdf"
    if not sdf.is_file():
        for relative, text in sorted(files.items(), key=lambda item: item[0].endswith(".sdf")):
            _write_atomically(directory / relative, text)  # the SDF last: it marks the set complete
    return parser.AddModels(file_name=str(sdf))


# --------------------------------------------------------------------------
# Scenes and the package


def hand_arm_directives(parameters: HandArmParameters) -> str:
    x, y, z = parameters.arm.base_position
    return (
        "# Generated by drake_grasp.hand.model_files; do not edit.\n"
        "# The hand/arm: 4 arm joints + 16 hand joints = 20 degrees of freedom.\n"
        "directives:\n"
        "- add_model:\n"
        "    name: arm\n"
        f"    file: package://{PACKAGE_NAME}/arm/arm.sdf\n"
        "- add_weld:\n"
        "    parent: world\n"
        "    child: arm::arm_base\n"
        "    X_PC:\n"
        f"      translation: [{_fmt(x)}, {_fmt(y)}, {_fmt(z)}]\n"
        "- add_model:\n"
        "    name: hand\n"
        f"    file: package://{PACKAGE_NAME}/hand/utah_mit_hand.sdf\n"
        "- add_weld:\n"
        "    parent: arm::palm_mount\n"
        "    child: hand::palm\n"
    )


def table_directives(parameters: HandArmParameters) -> str:
    x, y, z = parameters.table.top_center
    return (
        "# Generated by drake_grasp.hand.model_files; do not edit.\n"
        "directives:\n"
        "- add_model:\n"
        "    name: table\n"
        f"    file: package://{PACKAGE_NAME}/table/table.sdf\n"
        "- add_weld:\n"
        "    parent: world\n"
        "    child: table::table_top\n"
        "    X_PC:\n"
        f"      translation: [{_fmt(x)}, {_fmt(y)}, {_fmt(z)}]\n"
    )


PACKAGE_XML = f"""<?xml version="1.0"?>
<package format="2">
  <name>{PACKAGE_NAME}</name>
  <version>0.1.0</version>
  <description>Models of drake_grasp: the Utah/MIT hand, a four-joint arm, a table and the catalog objects as prisms.</description>
  <maintainer email="drake_grasp@localhost">drake_grasp</maintainer>
  <license>BSD-3-Clause</license>
</package>
"""


def generated_model_files(parameters: Optional[HandArmParameters] = None, objects=None) -> Dict[str, str]:
    """Text of every generated model file, keyed by path relative to ``models/``.

    Args:
        parameters: defaults to :func:`default_parameters`.
        objects: planar objects, extruded by ``parameters.prism.height``
            (:meth:`~drake_grasp.geometry.convex_object.ConvexObject.plant_geometry`);
            defaults to the planar catalog when it can be imported.
    """
    parameters = parameters or default_parameters()
    files = {
        "package.xml": PACKAGE_XML,
        "hand/utah_mit_hand.sdf": hand_sdf(parameters),
        "arm/arm.sdf": arm_sdf(parameters),
        "table/table.sdf": table_sdf(parameters),
        "scenes/hand_arm.dmd.yaml": hand_arm_directives(parameters),
        "scenes/table.dmd.yaml": table_directives(parameters),
    }
    if objects is None:
        objects = catalog_objects()
    for planar_object in objects:
        geometry = planar_object.plant_geometry(parameters.prism.height)
        files.update(object_model_files(planar_object.name, geometry, parameters))
    return files


def catalog_objects():
    """The planar objects of the catalog (:mod:`drake_grasp.geometry.catalog`)."""
    from drake_grasp.geometry.catalog import catalog_names, get_object

    return [get_object(name) for name in catalog_names()]


def write_model_files(directory: Optional[Path] = None, parameters: Optional[HandArmParameters] = None) -> list:
    """Write :func:`generated_model_files` under ``directory`` (``models/``)."""
    directory = Path(directory) if directory else models_directory()
    written = []
    for relative, text in generated_model_files(parameters).items():
        path = directory / relative
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
        written.append(path)
    return written


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description="Regenerate the model files of models/ from the parameters.")
    parser.add_argument("--directory", type=Path, default=None, help="output directory (default: models/)")
    args = parser.parse_args(argv)
    for path in write_model_files(args.directory):
        print(path)
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
