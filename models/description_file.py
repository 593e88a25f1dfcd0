"""A robot description file made ready for Drake's parser, with a note of everything changed.

Published URDF and SDFormat files bring problems that stop Drake's parser or make a plant that
is not physical (``DESIGN.md``): STL/COLLADA collision meshes that Drake will not hull,
rotational inertias that break the triangle inequality, links without mass on a moving
joint, ``friction`` attributes that ``MultibodyPlant`` ignores, ``mimic`` tags that only a
discrete SAP plant can follow. :func:`prepare_file` reads the file as XML and returns its text
with every mesh path made absolute (so the text parses from a string), and:

* collision meshes by the caller's choice ``collision``: ``"convex"`` (STL/COLLADA meshes are
  converted to OBJ copies with the same vertices, so Drake's convex hull is exactly the
  hull of the original), ``"box"`` (each mesh replaced by the box that bounds its vertices),
  ``"drop"`` (no collision geometry), or ``"keep"`` (the file as it is);
* inertias by ``inertia``: ``"repair"`` (principal moments raised to the nearest values that
  satisfy the triangle inequality; a massless link on a moving joint gets 1 g as a 5 mm
  sphere, so the mass matrix stays invertible) or ``"strict"`` (either raises);
* joint friction, mimic tags and effort limits taken out of the text into fields of the
  result, for the plant builder (``models.robot``) to apply the way Drake can.

MJCF files pass through unchanged (Drake's MJCF parser takes them as they are).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .meshes import CONVEX_READY, mesh_vertices, obj_copy

__all__ = ["COLLISION_POLICIES", "INERTIA_POLICIES", "PreparedFile", "prepare_file",
           "file_type_of", "MIN_LINK_MASS"]

COLLISION_POLICIES = ("convex", "box", "drop", "keep")
INERTIA_POLICIES = ("repair", "strict")
#: Mass [kg] given to a massless link on a moving joint (a 5 mm sphere of it).
MIN_LINK_MASS = 1e-3
_MIN_RADIUS = 5e-3


@dataclass(frozen=True)
class PreparedFile:
    """What :func:`prepare_file` made: the text to parse and what it took out of it."""

    text: str
    file_type: str  # "urdf", "sdf" or "xml" (MJCF)
    #: What was changed, one sentence each (the loader reports them).
    notes: tuple[str, ...] = ()
    #: URDF mimic tags: joint → (joint it follows, multiplier, offset).
    mimic: dict = field(default_factory=dict)
    #: Joint friction [N·m or N] of the file's <dynamics friction=...>, joint → value.
    friction: dict = field(default_factory=dict)
    #: The file's effort limits, joint → value (absent: none given).
    effort: dict = field(default_factory=dict)


def file_type_of(path: str | Path) -> str:
    suffix = Path(path).suffix.lower()
    if suffix == ".urdf":
        return "urdf"
    if suffix == ".sdf":
        return "sdf"
    if suffix in (".xml", ".mjcf"):
        return "xml"
    raise ValueError(f"{path}: a robot description must be .urdf, .sdf or MJCF .xml, "
                     f"got {suffix!r}")


def resolve_uri(uri: str, folder: Path, packages: dict[str, Path]) -> Path:
    """The file a mesh URI names: ``package://NAME/...`` from ``packages``, ``file://``,
    absolute, or relative to the description's folder."""
    for scheme in ("package://", "model://"):
        if uri.startswith(scheme):
            name, _, rest = uri[len(scheme):].partition("/")
            if name not in packages:
                raise ValueError(f"mesh {uri!r} is in package {name!r}, which is not among "
                                 f"the package paths {sorted(packages)}: pass "
                                 f"package_paths={{{name!r}: '/path/to/{name}'}}")
            return packages[name] / rest
    if uri.startswith("file://"):
        return Path(uri[len("file://"):])
    path = Path(uri)
    return path if path.is_absolute() else folder / path


def _repair_inertia(values: np.ndarray, where: str, policy: str, notes: list) -> np.ndarray:
    """A 3×3 rotational inertia that could be physical (symmetric, moments ≥ 0 satisfying
    the triangle inequality), changed as little as that needs."""
    moments, axes = np.linalg.eigh((values + values.T) / 2)
    fixed = np.maximum(moments, 0.0)
    # Sorted m1 <= m2 <= m3: the one inequality that can fail is m3 <= m1 + m2.
    gap = fixed[2] - fixed[0] - fixed[1]
    if gap > 1e-12 * max(fixed[2], 1e-30):
        fixed[0] += gap / 2
        fixed[1] += gap / 2
    if np.allclose(fixed, moments, rtol=1e-9, atol=1e-15):
        return values
    if policy == "strict":
        raise ValueError(f"{where}: the rotational inertia's principal moments "
                         f"{moments.tolist()} are not physical (negative, or one larger than "
                         "the sum of the others); pass inertia='repair' to fix them")
    notes.append(f"{where}: principal moments {np.round(moments, 12).tolist()} were not "
                 f"physical; raised to {np.round(fixed, 12).tolist()}")
    return axes @ np.diag(fixed) @ axes.T


def _set_origin_center(element, center: np.ndarray) -> None:
    """Move a URDF <collision>'s origin by ``center`` expressed in its own frame."""
    from pydrake.math import RigidTransform, RollPitchYaw
    origin = element.find("origin")
    if origin is None:
        origin = ET.SubElement(element, "origin")
    xyz = np.array((origin.get("xyz") or "0 0 0").split(), dtype=float)
    rpy = np.array((origin.get("rpy") or "0 0 0").split(), dtype=float)
    X = RigidTransform(RollPitchYaw(rpy), xyz) @ RigidTransform(center)
    origin.set("xyz", " ".join(f"{v:.9g}" for v in X.translation()))


def _urdf(root, folder: Path, packages: dict, collision: str, inertia: str,
          notes: list) -> dict:
    out = {"mimic": {}, "friction": {}, "effort": {}}
    converted = 0
    for mesh in root.iter("mesh"):
        mesh.set("filename", str(resolve_uri(mesh.get("filename", ""), folder, packages)))
        if not Path(mesh.get("filename")).is_file():
            raise FileNotFoundError(f"mesh file {mesh.get('filename')} is missing")
    for link in root.iter("link"):
        for element in list(link.findall("collision")):
            mesh = element.find("geometry/mesh")
            if collision == "drop":
                link.remove(element)
                continue
            if mesh is None or collision == "keep":
                continue
            path = Path(mesh.get("filename"))
            if collision == "convex" and path.suffix.lower() not in CONVEX_READY:
                mesh.set("filename", str(obj_copy(path)))
                converted += 1
            elif collision == "box":
                scale = np.array((mesh.get("scale") or "1 1 1").split(), dtype=float)
                vertices = mesh_vertices(path) * scale
                low, high = vertices.min(axis=0), vertices.max(axis=0)
                geometry = element.find("geometry")
                geometry.remove(mesh)
                ET.SubElement(geometry, "box", size=" ".join(f"{v:.9g}" for v in high - low))
                _set_origin_center(element, (low + high) / 2)
    if collision == "convex":
        if converted:
            notes.append(f"{converted} STL/COLLADA collision meshes converted to OBJ copies "
                         "of their vertices (Drake hulls only .obj, .vtk, .gltf)")
    elif collision == "box":
        notes.append("collision meshes replaced by their bounding boxes")
    elif collision == "drop":
        notes.append("collision geometry dropped")
    _urdf_inertias(root, inertia, notes)
    _urdf_materials(root, notes)
    for joint in root.iter("joint"):
        name = joint.get("name")
        dynamics, limit, mimic = joint.find("dynamics"), joint.find("limit"), joint.find("mimic")
        if dynamics is not None and float(dynamics.get("friction") or 0.0) != 0.0:
            out["friction"][name] = float(dynamics.get("friction"))
            del dynamics.attrib["friction"]
        if limit is not None and limit.get("effort") is not None:
            out["effort"][name] = float(limit.get("effort"))
        if mimic is not None:
            out["mimic"][name] = (mimic.get("joint"), float(mimic.get("multiplier") or 1.0),
                                  float(mimic.get("offset") or 0.0))
            joint.remove(mimic)
    if out["friction"]:
        notes.append(f"joint friction of {len(out['friction'])} joints taken out of the file "
                     "(MultibodyPlant has none): RobotDescription.file_friction")
    return out


def _urdf_materials(root, notes: list) -> None:
    """A material defined twice (Drake refuses "Material ... was previously defined"):
    a repeat of the same colour becomes a reference, a different one gets its own name."""
    seen: dict[str, str] = {}
    for material in root.iter("material"):
        name, body = material.get("name"), [ET.tostring(c) for c in material]
        if not name or not body:
            continue
        key = b"".join(body).decode()
        if name not in seen:
            seen[name] = key
        elif seen[name] == key:
            for child in list(material):
                material.remove(child)
        else:
            k = 2
            while f"{name}_{k}" in seen:
                k += 1
            material.set("name", f"{name}_{k}")
            seen[f"{name}_{k}"] = key
            notes.append(f"material {name!r} defined twice with different colours: the "
                         f"second renamed {name}_{k}")


def _urdf_inertias(root, policy: str, notes: list) -> None:
    moving_children = {j.find("child").get("link") for j in root.iter("joint")
                       if j.get("type") not in ("fixed", None) and j.find("child") is not None}
    fixed_children = {}
    for joint in root.iter("joint"):
        if joint.get("type") == "fixed":
            fixed_children.setdefault(joint.find("parent").get("link"), []).append(
                joint.find("child").get("link"))
    links = {link.get("name"): link for link in root.iter("link")}

    def mass(name: str) -> float:
        inertial = links[name].find("inertial") if name in links else None
        own = float(inertial.find("mass").get("value")) if (
            inertial is not None and inertial.find("mass") is not None) else 0.0
        return own + sum(mass(child) for child in fixed_children.get(name, []))

    for name, link in links.items():
        inertial = link.find("inertial")
        where = f"link {name!r}"
        if inertial is not None and inertial.find("inertia") is not None:
            element = inertial.find("inertia")
            keys = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
            ixx, ixy, ixz, iyy, iyz, izz = (float(element.get(k) or 0.0) for k in keys)
            values = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
            if not np.all(np.isfinite(values)):
                raise ValueError(f"{where}: non-finite inertia {values.tolist()}")
            fixed = _repair_inertia(values, where, policy, notes)
            for key, (i, j) in zip(keys, [(0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)]):
                element.set(key, f"{fixed[i, j]:.12g}")
        if name in moving_children and mass(name) <= 0.0:
            if policy == "strict":
                raise ValueError(f"{where} moves on a joint but has no mass: its mass matrix "
                                 "is singular; pass inertia='repair' or give it an <inertial>")
            if inertial is not None:
                link.remove(inertial)
            inertial = ET.SubElement(link, "inertial")
            ET.SubElement(inertial, "mass", value=f"{MIN_LINK_MASS}")
            moment = 0.4 * MIN_LINK_MASS * _MIN_RADIUS ** 2
            ET.SubElement(inertial, "inertia", ixx=f"{moment}", iyy=f"{moment}",
                          izz=f"{moment}", ixy="0", ixz="0", iyz="0")
            notes.append(f"{where} moves on a joint but had no mass: given {MIN_LINK_MASS} kg "
                         f"(a {_MIN_RADIUS * 1e3:g} mm sphere)")


def _sdf(root, folder: Path, packages: dict, collision: str, notes: list) -> dict:
    for uri in root.iter("uri"):
        if (uri.text or "").strip().endswith((".stl", ".STL", ".dae", ".DAE", ".obj", ".OBJ",
                                              ".gltf", ".vtk")):
            uri.text = str(resolve_uri(uri.text.strip(), folder, packages))
    for link in root.iter("link"):
        for element in list(link.findall("collision")):
            uri = element.find("geometry/mesh/uri")
            if collision == "drop":
                link.remove(element)
            elif uri is not None and collision == "convex" and \
                    Path(uri.text).suffix.lower() not in CONVEX_READY:
                uri.text = str(obj_copy(uri.text))
            elif uri is not None and collision == "box":
                raise ValueError("collision='box' is made for URDF files; for an SDFormat "
                                 "file choose 'convex' or 'drop'")
    if collision == "drop":
        notes.append("collision geometry dropped")
    effort = {}
    for joint in root.iter("joint"):
        value = joint.find("axis/limit/effort")
        if value is not None and value.text:
            effort[joint.get("name")] = float(value.text)
    return {"mimic": {}, "friction": {}, "effort": effort}


def prepare_file(path: str | Path, *, packages: dict[str, Path] | None = None,
                 collision: str = "convex", inertia: str = "repair") -> PreparedFile:
    """Read a URDF, SDFormat or MJCF file and make it ready for Drake (module docstring).

    Raises:
        FileNotFoundError: no file at ``path`` (or a mesh it names is missing).
        ValueError: an unknown policy, a malformed file, an unknown package, or (with
            ``inertia="strict"``) a non-physical inertia.
    """
    if collision not in COLLISION_POLICIES:
        raise ValueError(f"collision must be one of {COLLISION_POLICIES}, got {collision!r}")
    if inertia not in INERTIA_POLICIES:
        raise ValueError(f"inertia must be one of {INERTIA_POLICIES}, got {inertia!r}")
    path = Path(path)
    file_type = file_type_of(path)
    if not path.is_file():
        raise FileNotFoundError(f"no robot description file at {path}")
    text = path.read_text()
    if file_type == "xml":
        return PreparedFile(text, file_type, ("MJCF passed to Drake's parser unchanged",))
    try:
        root = ET.fromstring(text)
    except ET.ParseError as error:
        raise ValueError(f"{path} is not well-formed XML: {error}") from None
    notes: list[str] = []
    packages = {k: Path(v) for k, v in (packages or {}).items()}
    if file_type == "urdf":
        found = _urdf(root, path.parent, packages, collision, inertia, notes)
    else:
        found = _sdf(root, path.parent, packages, collision, notes)
    # Drake takes only file:// and package:// URIs in a description parsed from a string.
    for mesh in root.iter("mesh"):
        mesh.set("filename", Path(mesh.get("filename")).as_uri())
    for uri in root.iter("uri"):
        if uri.text and Path(uri.text.strip()).is_absolute():
            uri.text = Path(uri.text.strip()).as_uri()
    return PreparedFile(ET.tostring(root, encoding="unicode"), file_type, tuple(notes),
                        found["mimic"], found["friction"], found["effort"])
