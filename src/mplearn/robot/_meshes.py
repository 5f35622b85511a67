"""The visual meshes of a URDF, read for drawing: STL files, coarsened by vertex clustering.

Each link's ``<visual>`` elements with a ``<mesh>`` of an STL file (binary or ASCII)
are read with NumPy; ``package://NAME/...`` resolves against the folders above the
URDF (as ROS's ``package://`` does for ``icub-models``: ``share/iCub/...``). Other
mesh formats and primitive shapes are left out: the links are drawn anyway.
"""

from __future__ import annotations

import re
import xml.etree.ElementTree as ElementTree
from pathlib import Path

import numpy as np

__all__ = ["read_stl", "visual_meshes"]


def read_stl(path) -> np.ndarray:
    """Triangles of an STL file, shape (n_triangles, 3, 3), in the file's units."""
    data = Path(path).read_bytes()
    if len(data) >= 84:
        count = int(np.frombuffer(data[80:84], dtype="<u4")[0])
        if len(data) == 84 + 50 * count:
            record = np.dtype([("normal", "<f4", 3), ("vertices", "<f4", (3, 3)), ("attribute", "<u2")])
            return np.frombuffer(data[84:], dtype=record)["vertices"].astype(float)
    numbers = re.findall(rb"vertex\s+(\S+)\s+(\S+)\s+(\S+)", data)
    return np.array(numbers, dtype=float).reshape(-1, 3, 3)


def _rotation(rpy) -> np.ndarray:
    """URDF roll-pitch-yaw: ``R = Rz(yaw) Ry(pitch) Rx(roll)``."""
    (cr, cp, cy), (sr, sp, sy) = np.cos(rpy), np.sin(rpy)
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def _resolve(filename: str, urdf: Path) -> Path | None:
    if filename.startswith("package://"):
        relative = filename[len("package://"):]
        candidates = [parent / relative for parent in urdf.resolve().parents]
    else:
        path = Path(filename.removeprefix("file://"))
        candidates = [path if path.is_absolute() else urdf.parent / path]
    return next((c for c in candidates if c.is_file()), None)


def _cluster(triangles: np.ndarray, cell: float) -> tuple[np.ndarray, np.ndarray]:
    """Vertex clustering (Rossignac & Borrel 1993): one vertex per grid cell of ``cell`` m."""
    points = triangles.reshape(-1, 3)
    keys = np.floor(points / cell).astype(np.int64)
    keys -= keys.min(axis=0)
    span = keys.max(axis=0) + 1
    flat = (keys[:, 0] * span[1] + keys[:, 1]) * span[2] + keys[:, 2]
    _, inverse = np.unique(flat, return_inverse=True)
    inverse = inverse.reshape(-1)
    counts = np.bincount(inverse)
    vertices = np.stack([np.bincount(inverse, points[:, k]) for k in range(3)], axis=1) / counts[:, None]
    faces = inverse.reshape(-1, 3)
    keep = (faces[:, 0] != faces[:, 1]) & (faces[:, 1] != faces[:, 2]) & (faces[:, 0] != faces[:, 2])
    return vertices, faces[keep]


def visual_meshes(urdf, cell: float) -> list[tuple[str, np.ndarray, np.ndarray]]:
    """The coarsened STL meshes of every link, in the link's frame.

    Returns
    -------
    list of (link, vertices (n, 3), faces (m, 3))
        Metres; one entry per mesh that was found and read.
    """
    urdf = Path(urdf)
    meshes = []
    for link in ElementTree.parse(urdf).getroot().iter("link"):
        for visual in link.iter("visual"):
            mesh = visual.find("geometry/mesh")
            if mesh is None or not mesh.get("filename", "").lower().endswith(".stl"):
                continue
            path = _resolve(mesh.get("filename", ""), urdf)
            if path is None:
                continue
            origin = visual.find("origin")
            xyz = np.array((origin.get("xyz", "0 0 0") if origin is not None else "0 0 0").split(), dtype=float)
            rpy = np.array((origin.get("rpy", "0 0 0") if origin is not None else "0 0 0").split(), dtype=float)
            scale = np.array(mesh.get("scale", "1 1 1").split(), dtype=float)
            triangles = read_stl(path) * scale @ _rotation(rpy).T + xyz
            if len(triangles):
                meshes.append((link.get("name", ""), *_cluster(triangles, cell)))
    return meshes
