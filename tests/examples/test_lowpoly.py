"""Low-poly meshes: binary STL read back exactly; clustering keeps the surface and winding."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from examples.lowpoly import cluster, read_stl
from rrs.core.errors import DatasetError


def _sphere(n: int) -> np.ndarray:
    """Triangles (F, 3, 3) of a UV sphere of radius 0.05 m, counter-clockwise from outside."""
    th, ph = np.linspace(0, np.pi, n + 1), np.linspace(0, 2 * np.pi, 2 * n + 1)
    p = 0.05 * np.stack([np.sin(th)[:, None] * np.cos(ph), np.sin(th)[:, None] * np.sin(ph),
                         np.cos(th)[:, None] + 0 * ph], axis=-1)  # fmt: skip
    tris = []
    for i in range(n):
        for j in range(2 * n):
            a, b, c, d = p[i, j], p[i + 1, j], p[i + 1, j + 1], p[i, j + 1]
            tris += [(a, b, c), (a, c, d)]
    return np.array(tris)


def test_read_stl_round_trip(tmp_path: Path) -> None:
    tri = np.random.default_rng(0).normal(size=(3, 3, 3)).astype(np.float32)
    rec = np.zeros(3, np.dtype([("normal", "<f4", 3), ("v", "<f4", (3, 3)), ("attr", "<u2")]))
    rec["v"] = tri
    (tmp_path / "m.stl").write_bytes(b"\0" * 80 + np.uint32(3).tobytes() + rec.tobytes())
    assert np.array_equal(read_stl(tmp_path / "m.stl"), tri)
    (tmp_path / "bad.stl").write_bytes(b"solid ascii\n" * 10)
    with pytest.raises(DatasetError, match="bad.stl"):
        read_stl(tmp_path / "bad.stl")


def test_clustering_keeps_the_surface_and_the_winding() -> None:
    tri = _sphere(60)  # 14,400 triangles
    verts, faces = cluster(tri, 0.005)
    assert len(faces) < len(tri) / 4
    r = np.linalg.norm(verts, axis=1)
    assert np.abs(r - 0.05).max() < 0.005  # within one cell of the sphere
    corners = verts[faces]
    normal = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    outward = np.einsum("ij,ij->i", normal, corners.mean(axis=1)) > 0
    assert outward.mean() > 0.99
    assert faces.min() == 0 and faces.max() == len(verts) - 1
