"""Generated meshes: surfaces defined by a formula, tessellated as finely as asked, so that a
measurement can vary the triangle count while the picture stays the same."""
from __future__ import annotations

import numpy as np

from trisect.camera import Camera
from trisect.mesh import Mesh


def terrain_mesh(n: int) -> Mesh:
    """A rolling height field of n x n quads (2 n^2 triangles) over [-1, 1]^2 with shared
    vertices: the same surface at every n, only the tessellation changes."""
    if n < 1:
        raise ValueError(f"terrain_mesh: n must be >= 1, got {n}")
    g = np.linspace(-1.0, 1.0, n + 1)
    x, z = np.meshgrid(g, g)
    y = 0.08 * np.sin(5.0 * x) * np.cos(4.0 * z) + 0.05 * np.sin(11.0 * x + 3.0 * z)
    v = np.stack([x, y, z], axis=-1).reshape(-1, 3).astype(np.float32)
    i = np.arange(n)
    a = (i[:, None] * (n + 1) + i[None, :]).ravel()
    b, c, d = a + 1, a + n + 1, a + n + 2
    f = np.concatenate([np.stack([a, c, b], 1), np.stack([b, c, d], 1)]).astype(np.uint32)
    return Mesh(vertices=v, faces=f, name=f"terrain{n}")


def terrain_camera() -> Camera:
    """The view of terrain_mesh used by `trisect sweep --what tessellation`: the whole surface
    from above one edge."""
    return Camera((0.0, 0.9, 1.6), (0.0, -0.1, -0.2), (0.0, 1.0, 0.0), 50.0)
