"""Low-polygon copies of STL meshes (vertex clustering), so CPU rendering stays fast.

The SO-101's STL meshes have 265,000 triangles (the Panda's collision meshes 2,300);
software OpenGL renders them a hundred times slower. Vertex clustering snaps every vertex
to a cubic grid of ``cell`` metres, merges the vertices of one cell at their mean and drops
triangles that collapse, keeping the surface within about one cell of the original and the
triangles' winding (outward normals).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from rrs.core.errors import DatasetError


def read_stl(path: Path) -> NDArray[np.float32]:
    """Triangles (F, 3, 3) of a binary STL file, in its units.

    Raises:
        DatasetError: The file is not a binary STL (ASCII STL is not read).
    """
    data = Path(path).read_bytes()
    if len(data) < 84:
        raise DatasetError(f"{path}: too short for a binary STL")
    n = int(np.frombuffer(data, np.uint32, 1, 80)[0])
    if len(data) != 84 + 50 * n:
        raise DatasetError(f"{path}: not a binary STL ({len(data)} bytes for {n} triangles)")
    rec = np.dtype([("normal", "<f4", 3), ("v", "<f4", (3, 3)), ("attr", "<u2")])
    return np.frombuffer(data, rec, n, 84)["v"].copy()


def cluster(
    tri: NDArray[np.floating], cell: float
) -> tuple[NDArray[np.float64], NDArray[np.int32]]:
    """Vertex-cluster triangles (F, 3, 3) on a grid of ``cell``.

    Returns:
        ``(vertices (V, 3), faces (F', 3))``; faces keep their winding, duplicates and
        degenerate faces removed.
    """
    v = np.asarray(tri, dtype=np.float64).reshape(-1, 3)
    keys, inv = np.unique(np.floor(v / cell).astype(np.int64), axis=0, return_inverse=True)
    inv = inv.reshape(-1)
    sums = np.zeros((len(keys), 3))
    np.add.at(sums, inv, v)
    verts = sums / np.bincount(inv)[:, None]
    faces = inv.reshape(-1, 3)
    ok = (faces[:, 0] != faces[:, 1]) & (faces[:, 1] != faces[:, 2]) & (faces[:, 0] != faces[:, 2])
    faces = faces[ok]
    _, first = np.unique(np.sort(faces, axis=1), axis=0, return_index=True)
    faces = faces[np.sort(first)]
    used, remap = np.unique(faces.reshape(-1), return_inverse=True)
    return verts[used], remap.reshape(-1, 3).astype(np.int32)
