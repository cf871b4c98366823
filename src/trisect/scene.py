"""The `Scene` API: a triangle scene with its SAH BVH (built in C++, `trisect._core`), traced
with the bit-accurate arithmetic; `Hits` and `Frame` are its results.

Mesh files are read by trisect.mesh_io (OBJ, PLY, gzip), cameras are trisect.camera.
Degenerate (zero-area) triangles are kept: the intersection test never hits them (det = 0);
they are counted in `Scene.degenerate_triangles`. Coordinates must lie in the hit test's working
range (trisect.limits.COORD_MIN, COORD_MAX; docs/scenes.md "Coordinate range").
"""
from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, NamedTuple, Sequence

import numpy as np
import numpy.typing as npt

from trisect import _core
from trisect._config import CONFIG
from trisect.camera import Camera, check_image_size
from trisect.limits import COORD_MAX, COORD_MIN, EYE_MAX, check_frame
from trisect.mesh import MAX_TRIANGLES, Mesh, SceneError
from trisect.mesh_io import load_mesh

__all__ = ["Scene", "Hits", "Frame", "FRAME_BYTES_PER_PIXEL", "COORD_MIN", "COORD_MAX",
           # defined elsewhere, importable from here as well because Scene's API uses them
           "Camera", "Mesh", "SceneError", "load_mesh"]

# The C++ renderer's output buffers: hit (1 B), t, u, v (4 B each), triangle_id (8 B).
FRAME_BYTES_PER_PIXEL = 21
MAX_THREADS = 4096  # as cpp/python/bind_scene.cpp checks
# Degenerate-triangle count: faces per pass (keeps the float64 temporaries bounded).
_DEGENERATE_BATCH = 1 << 20
_FLT_TINY = float(np.finfo(np.float32).tiny)


# ----------------------------------------------------------------------------------------
# results


class Hits(NamedTuple):
    """Per-ray results of `Scene.intersect`, shaped like embreex/trimesh.ray outputs.

    hit: bool (n,); t, u, v: float32 (n,) (t = inf, u = v = 0 for misses);
    triangle_id: int64 (n,), index into the scene's faces, -1 for a miss.
    """

    hit: np.ndarray
    t: np.ndarray
    u: np.ndarray
    v: np.ndarray
    triangle_id: np.ndarray


@dataclass
class Frame:
    """A rendered frame: per-pixel buffers of shape (height, width) plus statistics."""

    hit: np.ndarray
    t: np.ndarray
    u: np.ndarray
    v: np.ndarray
    triangle_id: np.ndarray
    camera: Camera
    width: int
    height: int
    stats: dict
    seconds: float


# ----------------------------------------------------------------------------------------
# the Scene


def _as_array(name: str, a, dtype, cols: int | None) -> np.ndarray:
    try:
        arr = np.asarray(a)
    except Exception as exc:
        raise SceneError(f"{name}: cannot convert to an array ({exc})") from None
    if (arr.dtype == object or np.iscomplexobj(arr)
            or not (np.issubdtype(arr.dtype, np.number) or arr.dtype == bool)):
        raise SceneError(f"{name}: expected a numeric array, got dtype {arr.dtype}")
    if cols is not None and (arr.ndim != 2 or arr.shape[1] != cols):
        raise SceneError(f"{name}: expected shape (n, {cols}), got {arr.shape}")
    return arr


def _largest(a: np.ndarray) -> float:
    """max |a| ignoring NaN (0 for an empty array)."""
    return float(np.fmax.reduce(np.abs(a), axis=None)) if a.size else 0.0


def _out_of_range(what: str, r: float, fix: str) -> SceneError:
    return SceneError(
        f"{what}: a coordinate of magnitude {r:.3g} is outside the working range of the binary32 hit "
        f"test (largest |coordinate| from {COORD_MIN:g} to {COORD_MAX:g}, or 0): its products would "
        f"{'overflow' if r > COORD_MAX else 'underflow'} and hits be lost; {fix}")


def _degenerate_count(vertices: np.ndarray, faces: np.ndarray) -> int:
    """Triangles of zero area as the hardware sees them: float32 vertices with subnormal
    coordinates flushed to zero (the units read them as zero), the area in float64, counted
    in batches of faces."""
    v = vertices.astype(np.float64)
    v[np.abs(v) < _FLT_TINY] = 0.0
    count = 0
    for k in range(0, len(faces), _DEGENERATE_BATCH):
        f = faces[k:k + _DEGENERATE_BATCH]
        a, b, c = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
        count += int((~(np.linalg.norm(np.cross(b - a, c - a), axis=1) > 0)).sum())
    return count


def _threads(threads) -> int:
    try:
        n = int(threads)
    except (TypeError, ValueError):
        raise SceneError(f"threads must be a whole number, got {threads!r}") from None
    if not 0 <= n <= MAX_THREADS:
        raise SceneError(f"threads must be in [0, {MAX_THREADS}] (0 = all cores), got {threads}")
    return n


class Scene:
    """A triangle scene with its BVH, traced with the bit-accurate arithmetic.

    >>> import numpy as np, trisect
    >>> s = trisect.Scene(np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]]), np.array([[0, 1, 2]]))
    >>> h = s.intersect([[0.25, 0.25, 1]], [[0, 0, -1]])
    >>> bool(h.hit[0]), float(h.t[0]), int(h.triangle_id[0])
    (True, 1.0, 0)

    vertices: (n, 3) numbers, converted to float32 (must be finite and representable);
    faces: (m, 3) integers in [0, n), converted to uint32. The arrays are always copied: later
    writes to the caller's arrays change neither the scene nor its BVH, and the caller's arrays
    stay as they were (writable). `vertices`, `faces` and `groups` of the scene are its own
    read-only copies (the BVH was built from them).
    """

    def __init__(self, vertices: npt.ArrayLike, faces: npt.ArrayLike, *,
                 max_leaf_size: int | None = None, sah_bins: int | None = None,
                 name: str = "", groups: np.ndarray | None = None,
                 group_names: Sequence[str] = ()) -> None:
        v = _as_array("vertices", vertices, np.float32, 3)
        f = _as_array("faces", faces, np.uint32, 3)
        if len(v) == 0:
            raise SceneError("vertices: empty array")
        if len(f) == 0:
            raise SceneError("faces: empty array: a scene needs at least one triangle")
        if len(f) > MAX_TRIANGLES:
            raise SceneError(f"faces: {len(f)} triangles; at most {MAX_TRIANGLES} are supported")
        integral = np.issubdtype(f.dtype, np.integer)
        if not integral and not (np.issubdtype(f.dtype, np.floating) and np.all(np.isfinite(f))
                                 and np.all(f == np.round(f))):
            raise SceneError(f"faces: expected integer indices, got dtype {f.dtype}")
        lo, hi = f.min(), f.max()      # checked before any conversion can wrap around
        if lo < 0 or hi >= len(v):
            bad = lo if lo < 0 else hi
            raise SceneError(f"faces: index {bad:.0f} out of range for {len(v)} vertices")
        if not integral:
            f = f.astype(np.int64)
        if v.dtype == bool:
            raise SceneError("vertices: expected numbers, got dtype bool")
        with np.errstate(over="ignore", invalid="ignore"):
            v32 = np.array(v, dtype=np.float32, order="C", copy=True)
        if not np.isfinite(v32).all():
            i = int(np.argmax(~np.isfinite(v32).all(axis=1)))
            raise SceneError(f"vertices: vertex {i} is not finite in float32 ({v[i].tolist()})")
        r = _largest(v32)
        if r > COORD_MAX or 0 < r < COORD_MIN:
            raise _out_of_range(name or "vertices", r, "rescale the scene")
        self.vertices: np.ndarray = v32
        self.faces: np.ndarray = np.array(f, dtype=np.uint32, order="C", copy=True)
        self.groups = None
        if groups is not None:
            g = _as_array("groups", groups, np.int32, None)
            if g.shape != (len(self.faces),):
                raise SceneError(f"groups: expected shape ({len(self.faces)},), got {g.shape}")
            if not np.issubdtype(g.dtype, np.integer) or (g.size and (g.min() < 0 or g.max() > np.iinfo(np.int32).max)):
                raise SceneError("groups: expected non-negative int32 group numbers")
            self.groups = np.array(g, dtype=np.int32, copy=True)
            self.groups.setflags(write=False)
        self.vertices.setflags(write=False)
        self.faces.setflags(write=False)
        self.name = name
        self.group_names = list(group_names)
        self.degenerate_triangles = _degenerate_count(self.vertices, self.faces)
        self.polygons_triangulated = 0
        self.last_stats: dict = {}   # counters of the latest intersect() call
        cfg = CONFIG["bvh"]
        self._core = _core.CoreScene(
            self.vertices, self.faces,
            max_leaf_size=int(max_leaf_size if max_leaf_size is not None else cfg["max_leaf_size"]),
            sah_bins=int(sah_bins if sah_bins is not None else cfg["sah_bins"]),
        )

    # -- construction helpers ---------------------------------------------------------------
    @classmethod
    def load(cls, path: str | Path, **kwargs) -> "Scene":
        """Load an OBJ/PLY file (optionally gzipped) and build its BVH; `SceneError` on bad files."""
        mesh = load_mesh(path)
        return cls.from_mesh(mesh, **kwargs)

    @classmethod
    def from_mesh(cls, mesh: Mesh, **kwargs) -> "Scene":
        scene = cls(mesh.vertices, mesh.faces, name=mesh.name, groups=mesh.groups,
                    group_names=mesh.group_names, **kwargs)
        scene.polygons_triangulated = mesh.polygons_triangulated
        return scene

    # -- properties ---------------------------------------------------------------------------
    @property
    def num_triangles(self) -> int:
        return int(self._core.num_triangles)

    @property
    def num_vertices(self) -> int:
        return int(self._core.num_vertices)

    @property
    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """(lo, hi) of all vertices, float32."""
        lo, hi = self._core.bounds
        return np.asarray(lo, dtype=np.float32), np.asarray(hi, dtype=np.float32)

    @property
    def bvh_stats(self) -> dict:
        """Nodes, depth, SAH cost, build time and the byte sizes of the memory image."""
        c = self._core
        return {
            "bvh_nodes": int(c.num_nodes),
            "bvh_depth": int(c.depth),
            "sah_cost": float(c.sah_cost),
            "build_seconds": float(c.build_seconds),
            "node_bytes": int(c.num_nodes) * CONFIG["bvh"]["node_bytes"],
            "index_bytes": int(c.num_triangles) * CONFIG["bvh"]["index_bytes"],
            "vertex_bytes": int(c.num_vertices) * CONFIG["bvh"]["vertex_bytes"],
        }

    def memory_image(self) -> dict:
        """The bytes the hardware reads: nodes, tri_indices (BVH order), vertices, and tri_id."""
        return self._core.memory_image()

    def __repr__(self) -> str:
        return (f"Scene({self.name or 'arrays'}: {self.num_vertices} vertices, "
                f"{self.num_triangles} triangles, {self._core.num_nodes} BVH nodes)")

    # -- tracing ------------------------------------------------------------------------------
    def intersect(self, origins: npt.ArrayLike, directions: npt.ArrayLike,
                  tmin: npt.ArrayLike = 0.0, tmax: npt.ArrayLike = np.inf, *,
                  threads: int = 0) -> Hits:
        """Closest hit of each ray O + tD with tmin <= t < tmax (directions need not be unit).

        origins, directions: (n, 3) (converted to float32); tmin, tmax: scalars or (n,).
        A ray with a zero or NaN direction never hits (its determinant is not finite non-zero).
        threads: worker threads (0 = all cores). Statistics of the call are in `last_stats`.
        """
        o = _as_array("origins", origins, np.float32, 3)
        d = _as_array("directions", directions, np.float32, 3)
        if o.shape != d.shape:
            raise SceneError(f"origins {o.shape} and directions {d.shape} must have the same shape")
        n = len(o)
        with np.errstate(over="ignore", invalid="ignore"):
            o32 = np.ascontiguousarray(o, dtype=np.float32)
            d32 = np.ascontiguousarray(d, dtype=np.float32)
        if _largest(o32) > EYE_MAX:
            raise SceneError(f"origins: a coordinate of magnitude {_largest(o32):.3g} is outside the working range "
                             f"of the binary32 hit test (|x| <= {EYE_MAX:g}); move the ray origins closer or "
                             "rescale the scene")
        lo = self._ray_param("tmin", tmin, n)
        hi = self._ray_param("tmax", tmax, n)
        threads = _threads(threads)
        r = self._core.intersect(o32, d32, lo, hi, threads=threads)
        self.last_stats = dict(r["stats"])
        return Hits(
            np.asarray(r["hit"], dtype=bool),
            np.asarray(r["t"], dtype=np.float32),
            np.asarray(r["u"], dtype=np.float32),
            np.asarray(r["v"], dtype=np.float32),
            np.asarray(r["triangle_id"], dtype=np.int64),
        )

    @staticmethod
    def _ray_param(name: str, value, n: int) -> np.ndarray:
        a = _as_array(name, value, np.float32, None)
        if a.ndim == 0:
            a = np.full(n, a, dtype=np.float32)
        elif a.shape != (n,):
            raise SceneError(f"{name}: expected a scalar or shape ({n},), got {a.shape}")
        a = np.ascontiguousarray(a, dtype=np.float32)
        if np.isnan(a).any():
            raise SceneError(f"{name}: contains NaN")
        return a

    def render(self, camera: Camera, width: int = CONFIG["render"]["width"],
               height: int = CONFIG["render"]["height"], *, threads: int = 0,
               reference: bool = False,
               progress: Callable[[int, int], None] | None = None) -> Frame:
        """Render primary rays of `camera` at width x height (tiles of `render.tile` pixels).

        reference=True uses the pure-integer arithmetic instead of the proven-equal host
        path (same bits, slower). progress(done_rows, total_rows) is called on this thread
        while the frame renders. Ctrl-C (KeyboardInterrupt) stops the C++ renderer within
        about 0.1 s. Refuses (LimitError) a frame whose buffers exceed trisect.limits'
        frame budget, before allocating.
        """
        if not isinstance(camera, Camera):
            raise SceneError(f"camera: expected a trisect.Camera, got {type(camera).__name__}")
        width, height = check_image_size(width, height)
        check_frame(width, height, FRAME_BYTES_PER_PIXEL)
        threads = _threads(threads)
        if progress is not None and not callable(progress):
            raise SceneError(f"progress must be a callable or None, got {type(progress).__name__}")
        start = time.perf_counter()
        r = self._core.render(list(camera.eye), list(camera.target), list(camera.up),
                              float(camera.vfov), width, height, threads=threads,
                              reference=bool(reference), progress=progress)
        seconds = time.perf_counter() - start
        shape = (height, width)
        return Frame(
            hit=np.asarray(r["hit"], dtype=bool).reshape(shape),
            t=np.asarray(r["t"], dtype=np.float32).reshape(shape),
            u=np.asarray(r["u"], dtype=np.float32).reshape(shape),
            v=np.asarray(r["v"], dtype=np.float32).reshape(shape),
            triangle_id=np.asarray(r["triangle_id"], dtype=np.int64).reshape(shape),
            camera=camera, width=width, height=height, stats=dict(r["stats"]), seconds=seconds,
        )
