"""The loaded-mesh type and the checks every mesh format shares.

A mesh is the hardware's minimum-storage form: one shared float32 vertex array (n, 3) and
uint32 index triples (m, 3), in file order (docs/scenes.md).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from trisect.errors import UserError

__all__ = ["SceneError", "Mesh", "MAX_TRIANGLES", "fan", "to_float32"]

# Indices are uint32 and leaf references keep 27 bits of triangle index (cpp/bvh/bvh.hpp).
MAX_TRIANGLES = (1 << 27) - 1


class SceneError(UserError, ValueError):
    """A scene file or array that cannot be used; the message names the file and the problem.

    A UserError (the CLI prints it as one line, exit 2) and a ValueError (bad input to the API).
    """


@dataclass
class Mesh:
    """A loaded triangle mesh in file order.

    vertices: float32 (n, 3); faces: uint32 (m, 3); groups: int32 (m,) index into
    group_names (OBJ `g`/`o`/`usemtl`), or None when the file has no groups.
    """

    vertices: np.ndarray
    faces: np.ndarray
    groups: np.ndarray | None = None
    group_names: list[str] = field(default_factory=list)
    name: str = ""
    polygons_triangulated: int = 0


def fan(idx: np.ndarray, counts: np.ndarray) -> np.ndarray:
    """Fan triangulation (c0, c_i, c_i+1), i = 1 .. n-2, of polygons given as flat corner
    indices and corner counts (each >= 3), in order. Exact for convex planar polygons."""
    starts = np.cumsum(counts) - counts
    ntri = counts - 2
    tri_face = np.repeat(np.arange(len(counts)), ntri)
    local = np.arange(int(ntri.sum())) - np.repeat(np.cumsum(ntri) - ntri, ntri)
    base = starts[tri_face]
    return np.stack([idx[base], idx[base + local + 1], idx[base + local + 2]], axis=1)


def to_float32(where: str, verts: np.ndarray, describe: Callable[[int], str]) -> np.ndarray:
    """float32 copy of float64 vertices (n, 3); SceneError naming the first vertex that is not
    finite or overflows float32. describe(i) names vertex i (e.g. 'line 12: vertex 3')."""
    bad = ~np.isfinite(verts).all(axis=1)
    if bad.any():
        i = int(np.argmax(bad))
        raise SceneError(f"{where}: {describe(i)} has a non-finite coordinate "
                         f"({', '.join(repr(float(c)) for c in verts[i])})")
    with np.errstate(over="ignore"):
        f32 = verts.astype(np.float32)
    bad = ~np.isfinite(f32).all(axis=1)
    if bad.any():
        raise SceneError(f"{where}: {describe(int(np.argmax(bad)))} overflows float32")
    return np.ascontiguousarray(f32)
