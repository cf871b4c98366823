"""The loaded-mesh type and the checks every mesh format shares.

A mesh is the hardware's minimum-storage form: one shared float32 vertex array (n, 3) and
uint32 index triples (m, 3), in file order (docs/scenes.md).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from trisect.errors import UserError

__all__ = ["SceneError", "Mesh", "MAX_TRIANGLES", "NUMBER", "INTEGER", "fan", "count_triangles", "add_triangles",
           "int_token", "integers", "show", "to_float32"]

# Indices are uint32 and leaf references keep 27 bits of triangle index (cpp/bvh/bvh.hpp).
MAX_TRIANGLES = (1 << 27) - 1

# Numbers in mesh files: plain ASCII decimal. Python's float() and int() (and numpy's string
# conversion) also take "1_0", non-ASCII digits and surrounding blanks; these patterns are what
# the parsers accept. nan and inf are read so that they are refused as non-finite coordinates.
NUMBER = rb"[+-]?(?:(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?|(?i:inf|infinity|nan))"
INTEGER = rb"[+-]?[0-9]+"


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


def _too_many(where: str) -> SceneError:
    return SceneError(f"{where}: more than {MAX_TRIANGLES} triangles (polygons fan-triangulated); "
                      f"the BVH format holds at most {MAX_TRIANGLES}")


def count_triangles(total: int, counts: np.ndarray, describe: Callable[[int], str]) -> int:
    """total plus the fan triangles (n - 2 each) of polygons with `counts` corners; SceneError
    naming polygon k (describe(k), e.g. 'file: line 7') that takes the total past MAX_TRIANGLES.
    The parsers count as they read, so a small file of huge polygons is refused before its
    triangles are built."""
    run = total + np.cumsum(np.maximum(np.asarray(counts, dtype=np.int64) - 2, 0))
    if not len(run):
        return total
    if run[-1] > MAX_TRIANGLES:
        raise _too_many(describe(int(np.argmax(run > MAX_TRIANGLES))))
    return int(run[-1])


def add_triangles(total: int, polygons: int, corners: int, describe: Callable[[int], str]) -> int:
    """count_triangles for `polygons` polygons of `corners` corners each, without numpy."""
    per = max(corners - 2, 0)
    total += polygons * per
    if total > MAX_TRIANGLES:
        raise _too_many(describe(polygons - (total - MAX_TRIANGLES + per - 1) // per))
    return total


def show(text: bytes, limit: int = 60) -> str:
    """Bytes from a file for an error message: decoded, cut to `limit` characters (the message
    stays one short line whatever the file holds)."""
    t = text.decode("utf-8", "replace")
    return t if len(t) <= limit else t[:limit] + "..."


def int_token(tok: bytes) -> int | None:
    """The value of an INTEGER token; None beyond 64 bits (int() refuses over 4300 digits)."""
    digits = tok.lstrip(b"+-").lstrip(b"0")
    if len(digits) > 20:            # beyond 64 bits
        return None
    v = int(digits or b"0")
    return -v if tok.startswith(b"-") else v


def integers(tokens, lo: int, hi: int) -> tuple[np.ndarray, int | None]:
    """int64 values of INTEGER tokens (bytes) and the index of the first one outside lo..hi
    (None when all are inside). numpy, like int(), refuses more than 4300 digits (leading zeros
    included) and values beyond 64 bits: such tokens are converted one by one."""
    try:
        vals = np.array(tokens, dtype=bytes).astype(np.int64)
    except (OverflowError, ValueError):
        exact = [int_token(t) for t in tokens]
        ok = [v is not None and lo <= v <= hi for v in exact]
        bad = None if all(ok) else ok.index(False)
        return np.array([v if good else 0 for v, good in zip(exact, ok)], dtype=np.int64), bad
    out = (vals < lo) | (vals > hi)
    return vals, (int(np.argmax(out)) if out.any() else None)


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
