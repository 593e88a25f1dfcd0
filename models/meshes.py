"""Mesh files as a robot loader needs them: the vertices of STL, OBJ and COLLADA meshes, and
an OBJ copy of a mesh Drake will not take as a collision shape.

Drake's parser makes the convex hull of every collision mesh and takes only .obj, .vtk and
.gltf for it ("MakeConvexHull only applies to .obj, .vtk, and .gltf meshes"), while most
published robot descriptions give STL or COLLADA (.dae) collision meshes. A convex hull
depends on the vertices only, so an OBJ that lists a mesh's vertices (and its faces, so a
viewer shows it) is an exact substitute. Converted files go to a cache folder (by default
``$XDG_CACHE_HOME/mpdrake/meshes`` or ``~/.cache/mpdrake/meshes``; ``MPDRAKE_MESH_CACHE``
overrides it), named by a hash of the source file's bytes, written atomically, so two
processes converting the same mesh agree and a converted file never goes stale.
"""

from __future__ import annotations

import hashlib
import os
import struct
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from mpdrake.common.atomic_file import replace_atomically

__all__ = ["mesh_vertices", "obj_copy", "mesh_cache_dir", "CONVEX_READY"]

_CONVERTER = "mpdrake-obj-2"
#: Mesh file types Drake's parser takes as collision geometry as they are.
CONVEX_READY = (".obj", ".vtk", ".gltf")


def mesh_cache_dir() -> Path:
    """Where converted meshes are kept (created on first use)."""
    override = os.environ.get("MPDRAKE_MESH_CACHE")
    if override:
        return Path(override)
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "mpdrake" / "meshes"


def _read_stl(data: bytes) -> tuple[np.ndarray, np.ndarray]:
    """(vertices (3F, 3), faces (F, 3)) of a binary or ASCII STL file's bytes."""
    # A binary STL is an 80-byte header, a uint32 count and 50 bytes a triangle; an ASCII
    # file starts with "solid" but so do some binary ones, so the size decides.
    if len(data) >= 84:
        (count,) = struct.unpack_from("<I", data, 80)
        if len(data) == 84 + 50 * count:
            records = np.frombuffer(data, dtype=np.dtype([("n", "<f4", 3), ("v", "<f4", (3, 3)),
                                                          ("attr", "<u2")]),
                                    count=count, offset=84)
            vertices = records["v"].reshape(-1, 3).astype(float)
            return vertices, np.arange(len(vertices)).reshape(-1, 3)
    text = data.decode("ascii", errors="replace")
    rows = [line.split()[1:4] for line in text.splitlines() if line.strip().startswith("vertex")]
    if not rows:
        raise ValueError("no triangles found: neither a binary nor an ASCII STL file")
    vertices = np.array(rows, dtype=float)
    return vertices, np.arange(len(vertices)).reshape(-1, 3)


def _read_obj(data: bytes) -> tuple[np.ndarray, np.ndarray]:
    vertices, faces = [], []
    for line in data.decode("utf-8", errors="replace").splitlines():
        parts = line.split()
        if parts[:1] == ["v"]:
            vertices.append([float(x) for x in parts[1:4]])
        elif parts[:1] == ["f"]:
            idx = [int(p.split("/")[0]) for p in parts[1:]]
            idx = [i - 1 if i > 0 else len(vertices) + i for i in idx]
            faces.extend([idx[0], idx[k], idx[k + 1]] for k in range(1, len(idx) - 1))
    return np.array(vertices, dtype=float).reshape(-1, 3), np.array(faces, dtype=int).reshape(-1, 3)


def _strip(tag: str) -> str:
    return tag.rsplit("}", 1)[-1]


def _dae_node_transform(node) -> np.ndarray:
    """The 4×4 transform of a COLLADA <node> from its <matrix>, <translate>, <rotate> and
    <scale> children, in document order (COLLADA 1.4 §5: they compose left to right)."""
    X = np.eye(4)
    for child in node:
        tag, values = _strip(child.tag), [float(v) for v in (child.text or "").split()]
        T = np.eye(4)
        if tag == "matrix" and len(values) == 16:
            T = np.array(values).reshape(4, 4)
        elif tag == "translate" and len(values) == 3:
            T[:3, 3] = values
        elif tag == "scale" and len(values) == 3:
            T = np.diag([*values, 1.0])
        elif tag == "rotate" and len(values) == 4:
            axis, angle = np.array(values[:3]), np.radians(values[3])
            axis = axis / np.linalg.norm(axis)
            K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
            T[:3, :3] = np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K
        else:
            continue
        X = X @ T
    return X


def _read_dae(data: bytes) -> tuple[np.ndarray, np.ndarray]:
    """Vertices of a COLLADA file's geometries as its visual scene places them (node
    transforms composed, the <unit meter=...> scale applied); no faces (the hull needs none)."""
    root = ET.fromstring(data)
    scale = 1.0
    for element in root.iter():
        if _strip(element.tag) == "unit" and element.get("meter"):
            scale = float(element.get("meter"))
            break
    positions = {}
    for geometry in root.iter():
        if _strip(geometry.tag) != "geometry":
            continue
        sources = {s.get("id"): s for s in geometry.iter() if _strip(s.tag) == "source"}
        for vertices in geometry.iter():
            if _strip(vertices.tag) != "vertices":
                continue
            for inp in vertices:
                if _strip(inp.tag) == "input" and inp.get("semantic") == "POSITION":
                    source = sources.get(inp.get("source", "").lstrip("#"))
                    array = next((a for a in source.iter() if _strip(a.tag) == "float_array"),
                                 None) if source is not None else None
                    if array is not None:
                        values = np.array((array.text or "").split(), dtype=float)
                        positions.setdefault(geometry.get("id"), []).append(values.reshape(-1, 3))
    if not positions:
        raise ValueError("no vertex positions found in the COLLADA file")
    placed = []

    def visit(node, X_parent):
        X = X_parent @ _dae_node_transform(node)
        for child in node:
            tag = _strip(child.tag)
            if tag == "instance_geometry":
                for block in positions.get(child.get("url", "").lstrip("#"), []):
                    placed.append(block @ X[:3, :3].T + X[:3, 3])
            elif tag == "node":
                visit(child, X)

    scenes = [e for e in root.iter() if _strip(e.tag) == "visual_scene"]
    for scene in scenes:
        for node in scene:
            if _strip(node.tag) == "node":
                visit(node, np.eye(4))
    if not placed:  # geometries never instanced in a scene: take them as they are
        placed = [block for blocks in positions.values() for block in blocks]
    vertices = np.vstack(placed) * scale
    return vertices, np.zeros((0, 3), dtype=int)


_READERS = {".stl": _read_stl, ".obj": _read_obj, ".dae": _read_dae}


def _read(path: str | os.PathLike) -> tuple[np.ndarray, np.ndarray]:
    path = Path(path)
    reader = _READERS.get(path.suffix.lower())
    if reader is None:
        raise ValueError(f"cannot read mesh {path}: only {sorted(_READERS)} are read")
    try:
        vertices, faces = reader(path.read_bytes())
    except (OSError, ValueError, ET.ParseError, struct.error) as error:
        raise ValueError(f"cannot read mesh {path}: {error}") from error
    if len(vertices) == 0 or not np.all(np.isfinite(vertices)):
        raise ValueError(f"mesh {path} has no vertices, or non-finite ones")
    return vertices, faces


def mesh_vertices(path: str | os.PathLike) -> np.ndarray:
    """The vertices (N, 3) of an STL (binary or ASCII), OBJ or COLLADA mesh, in the mesh's
    own frame and units (metres for COLLADA, by its <unit>).

    Raises:
        ValueError: the file type is not one of these, or the file holds no vertices.
    """
    return _read(path)[0]


def obj_copy(path: str | os.PathLike, cache: str | os.PathLike | None = None) -> Path:
    """An OBJ file with the vertices (and triangles) of the mesh at ``path``, in the cache
    folder, named by the SHA-256 of the source's bytes; made once, atomically."""
    path = Path(path)
    # The converter's version is part of the name: a changed converter never reads an old copy.
    digest = hashlib.sha256(_CONVERTER.encode() + path.read_bytes()).hexdigest()[:24]
    folder = Path(cache) if cache is not None else mesh_cache_dir()
    target = folder / f"{path.stem}-{digest}.obj"
    if target.exists():
        return target
    vertices, faces = _read(path)
    if len(faces) == 0:  # COLLADA: the hull's own triangles, so the OBJ is a closed mesh
        from scipy.spatial import ConvexHull
        faces = ConvexHull(vertices).simplices
    lines = [f"# vertices of {path.name} (converted by mpdrake for Drake's convex hull)"]
    lines += [f"v {x:.9g} {y:.9g} {z:.9g}" for x, y, z in vertices]
    lines += [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in faces]
    folder.mkdir(parents=True, exist_ok=True)
    replace_atomically(target, ("\n".join(lines) + "\n").encode(), None,
                       f"cannot write the converted mesh {target}")
    return target
