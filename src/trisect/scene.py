"""Triangle scenes: loading (OBJ / PLY, optionally gzipped), validation and the `Scene` API.

A scene is the hardware's minimum-storage form: one shared float32 vertex array (n, 3) and
uint32 index triples (m, 3), in file order. `Scene` builds the SAH BVH in C++
(`trisect._core`) and traces rays with the bit-accurate arithmetic.

Loading decisions (also in docs/scenes.md):
* OBJ is parsed here, not by trimesh: trimesh splits an OBJ into one geometry per material,
  each carrying the whole vertex array (office: 16,546 vertices become 463,288), which loses
  both the shared vertex array and the group of each face. Our parser keeps file order,
  supports `v`, `f` (with `v/vt/vn` forms and negative indices), `g`/`o`/`usemtl` as the
  group of the following faces, and ignores other statements (`vt`, `vn`, `l`, `s`, ...).
* PLY goes through trimesh with `process=False` (no welding, no reordering).
* Polygons with more than three corners are fan-triangulated (v0, vi, vi+1), which is exact
  for the convex, planar polygons these files contain; the count is reported.
* Degenerate (zero-area) triangles are kept: the intersection test never hits them
  (det = 0). They are counted in `Scene.degenerate_triangles`.
"""
from __future__ import annotations

import gzip
import io
import math
import re
import zlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, NamedTuple, Sequence

import numpy as np
import numpy.typing as npt

from trisect._config import CONFIG

__all__ = ["SceneError", "Mesh", "Hits", "Frame", "Camera", "Scene", "load_mesh"]

SUPPORTED = (".obj", ".ply", ".obj.gz", ".ply.gz")
# Indices are uint32 and leaf references keep 27 bits of triangle index (cpp/bvh/bvh.hpp).
MAX_TRIANGLES = (1 << 27) - 1


class SceneError(ValueError):
    """A scene file or array that cannot be used; the message names the file and the problem."""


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


# ----------------------------------------------------------------------------------------
# file loading


def _read_bytes(path: Path) -> bytes:
    if not path.exists():
        raise SceneError(f"{path}: file not found")
    if path.is_dir():
        raise SceneError(f"{path}: is a directory, not a mesh file")
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise SceneError(f"{path}: cannot read: {exc.strerror or exc}") from None
    if path.name.lower().endswith(".gz"):
        try:
            raw = gzip.decompress(raw)
        except EOFError:
            raise SceneError(f"{path}: truncated gzip file (ended before the end-of-stream marker)") from None
        except (gzip.BadGzipFile, zlib.error, OSError) as exc:
            raise SceneError(f"{path}: corrupt gzip file ({exc})") from None
    return raw


def _kind(path: Path) -> str:
    name = path.name.lower()
    for ext in SUPPORTED:
        if name.endswith(ext):
            return ext.split(".")[1]
    raise SceneError(
        f"{path}: unknown mesh format (supported: {', '.join(SUPPORTED)})"
    )


_V_RE = re.compile(rb"^v +(\S+) +(\S+) +(\S+)", re.M)
# A plain triangle line; the captured heads are the vertex indices of "a", "a/b", "a//c", "a/b/c".
_F3_RE = re.compile(rb"^f +(-?\d+)(?:/\S*)? +(-?\d+)(?:/\S*)? +(-?\d+)(?:/\S*)? *$", re.M)


def _parse_obj(path: Path, raw: bytes) -> Mesh:
    if b"\x00" in raw:
        raise SceneError(f"{path}: not a text OBJ file (contains NUL bytes)")
    raw = raw.replace(b"\t", b" ").replace(b"\r", b" ").replace(b"\f", b" ").replace(b"\v", b" ")
    if raw.startswith(b" ") or b"\n " in raw:           # leading blanks are legal, and rare
        raw = b"\n".join(ln.lstrip() for ln in raw.split(b"\n"))
    if not raw.endswith(b"\n"):
        raw += b"\n"
    # Line classification on the raw bytes with numpy, the numbers with compiled regular
    # expressions: no Python loop per line (conference has 525k lines).
    buf = np.frombuffer(raw, dtype=np.uint8)
    ends = np.flatnonzero(buf == 10)                     # every line ends at a newline
    starts = np.concatenate([[0], ends[:-1] + 1])
    pad = np.concatenate([buf, [10, 10]])
    c0, c1 = pad[starts], pad[starts + 1]
    is_v = (c0 == ord("v")) & (c1 == 32)
    is_f = (c0 == ord("f")) & (c1 == 32)
    bare = ((c0 == ord("v")) | (c0 == ord("f"))) & (c1 == 10)
    if bare.any():
        k = int(np.argmax(bare))
        raise SceneError(f"{path}: line {k + 1}: '{chr(c0[k])}' without numbers")
    v_lines = np.flatnonzero(is_v) + 1                   # 1-based line numbers
    face_lines = np.flatnonzero(is_f) + 1
    nv, nf = len(v_lines), len(face_lines)
    if nf == 0:
        what = "empty file" if not raw.strip() else "no faces ('f' lines)"
        raise SceneError(f"{path}: {what}: nothing to render")

    def line(k: int) -> bytes:                          # k: 1-based line number
        return raw[starts[k - 1]:ends[k - 1]]

    # Groups: few lines, plain Python. Two keys per face: the latest g/o name and the latest
    # material; colours follow g/o when the file has any, else the materials.
    group_ids: dict[str, int] = {}
    group_names: list[str] = []
    marks: tuple[list[int], list[int]] = ([], [])
    mark_ids: tuple[list[int], list[int]] = ([], [])
    for k in np.flatnonzero(((c0 == ord("g")) | (c0 == ord("o")) | (c0 == ord("u"))) & (c1 != 10)):
        tag, _, rest = line(int(k) + 1).decode("utf-8", "replace").partition(" ")
        if tag not in ("g", "o", "usemtl"):
            continue
        gname = f"{tag} {rest.strip()}"
        if gname not in group_ids:
            group_ids[gname] = len(group_names)
            group_names.append(gname)
        kind = 1 if tag == "usemtl" else 0
        marks[kind].append(int(k))
        mark_ids[kind].append(group_ids[gname])

    # Vertices: x y z [w] [r g b]; only the first three numbers matter.
    vt = _V_RE.findall(raw)
    if len(vt) != nv:
        for k in v_lines:
            if len(line(k).split()) < 4:
                raise SceneError(f"{path}: line {k}: malformed vertex '{line(k).decode('utf-8', 'replace')}' "
                                 "(expected three numbers)")
    try:
        verts = np.array(vt, dtype=bytes).reshape(nv, 3).astype(np.float64)
    except ValueError:
        for i, xyz in enumerate(vt):
            try:
                [float(c) for c in xyz]
            except ValueError:
                raise SceneError(f"{path}: line {v_lines[i]}: malformed vertex "
                                 f"'{line(v_lines[i]).decode('utf-8', 'replace')}' (expected three numbers)") from None
        raise
    bad = ~np.isfinite(verts).all(axis=1)
    if bad.any():
        i = int(np.argmax(bad))
        raise SceneError(
            f"{path}: line {v_lines[i]}: vertex {i + 1} has a non-finite coordinate "
            f"({', '.join(repr(float(c)) for c in verts[i])})"
        )
    with np.errstate(over="ignore"):
        f32 = verts.astype(np.float32)
    if not np.isfinite(f32).all():
        i = int(np.argmax(~np.isfinite(f32).all(axis=1)))
        raise SceneError(f"{path}: line {v_lines[i]}: vertex {i + 1} overflows float32")

    # Faces: fast path when every face line is a plain triangle, else line by line (polygons,
    # errors). Only the vertex index of each corner matters.
    ft = _F3_RE.findall(raw)
    if len(ft) == nf:
        heads = np.array(ft, dtype=bytes).ravel()
        counts = np.full(nf, 3, dtype=np.int64)
    else:
        toks = [line(k).split()[1:] for k in face_lines]
        counts = np.array([len(t) for t in toks], dtype=np.int64)
        if (counts < 3).any():
            k = int(np.argmax(counts < 3))
            raise SceneError(
                f"{path}: line {face_lines[k]}: face with {counts[k]} corner(s); a face needs at least 3"
            )
        for k, t in enumerate(toks):
            for tok in t:
                h = tok.split(b"/", 1)[0]
                if not (h.lstrip(b"-").isdigit() and h.count(b"-") <= 1):
                    raise SceneError(f"{path}: line {face_lines[k]}: malformed face index "
                                     f"'{tok.decode('utf-8', 'replace')}'")
        heads = np.array([tok.split(b"/", 1)[0] for t in toks for tok in t], dtype=bytes)
    try:
        idx = heads.astype(np.int64)
    except (ValueError, OverflowError):
        raise SceneError(f"{path}: a face index does not fit 64 bits") from None
    line_of = np.repeat(np.arange(nf), counts)
    # OBJ indices are 1-based; negative ones count back from the last vertex defined before
    # the face's line.
    neg = idx < 0
    pos_idx = idx - 1
    if neg.any():
        v_before = np.searchsorted(v_lines, face_lines[line_of[neg]])
        pos_idx[neg] = v_before + idx[neg]
    oob = (pos_idx < 0) | (pos_idx >= nv)
    if oob.any():
        j = int(np.argmax(oob))
        k = int(line_of[j])
        raise SceneError(
            f"{path}: line {face_lines[k]}: face {k + 1} refers to vertex "
            f"{heads[j].decode()}, but the file has {nv} vertices (valid 1..{nv})"
        )
    idx = pos_idx
    faces = _fan(idx, counts)
    tri_face = np.repeat(np.arange(nf), counts - 2)   # polygon of each triangle
    groups = None
    if group_names:
        fpos = face_lines - 1
        fg = np.full((nf, 2), -1, dtype=np.int64)
        for kind in (0, 1):
            if marks[kind]:
                j = np.searchsorted(np.asarray(marks[kind]), fpos) - 1
                ids = np.asarray(mark_ids[kind], dtype=np.int64)
                fg[:, kind] = np.where(j >= 0, ids[np.maximum(j, 0)], -1)
        col = 0 if (fg[:, 0] >= 0).any() else 1
        used, g = np.unique(fg[tri_face, col], return_inverse=True)
        # renumber to the groups actually used (ids follow first appearance in the file)
        group_names = [group_names[i] if i >= 0 else "(no group)" for i in used]
        groups = g.astype(np.int32)
    return Mesh(
        vertices=np.ascontiguousarray(f32),
        faces=np.ascontiguousarray(faces.astype(np.uint32)),
        groups=groups,
        group_names=group_names,
        name=path.name,
        polygons_triangulated=int((counts > 3).sum()),
    )


def _parse_ply(path: Path, raw: bytes) -> Mesh:
    import trimesh  # imported lazily: it is slow to import and only PLY needs it

    if not raw.strip():
        raise SceneError(f"{path}: empty file: nothing to render")
    if not raw.startswith(b"ply"):
        raise SceneError(f"{path}: not a PLY file (missing 'ply' magic line)")
    try:
        m = trimesh.load(io.BytesIO(raw), file_type="ply", process=False, maintain_order=True)
    except Exception as exc:  # trimesh raises many types for bad files; all mean "malformed"
        msg = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise SceneError(f"{path}: malformed or truncated PLY file ({msg})") from None
    faces = getattr(m, "faces", None)
    if faces is None or len(faces) == 0:
        raise SceneError(f"{path}: no faces: nothing to render")
    verts = np.asarray(m.vertices, dtype=np.float64)
    # trimesh moves the triangles of a file with mixed polygon sizes ahead of its polygons;
    # the raw face lists it keeps let us triangulate in file order instead.
    lists = _ply_face_lists(m)
    polygons = 0
    if lists is not None:
        flat, counts = lists
        if (counts < 3).any():
            k = int(np.argmax(counts < 3))
            raise SceneError(f"{path}: face {k} has {counts[k]} corner(s); a face needs at least 3")
        faces = _fan(flat, counts)
        polygons = int((counts > 3).sum())
    else:
        faces = np.asarray(faces, dtype=np.int64)
    if faces.ndim != 2 or faces.shape[1] != 3:
        raise SceneError(f"{path}: faces are not triangles (shape {faces.shape})")
    bad = ~np.isfinite(verts).all(axis=1)
    if bad.any():
        i = int(np.argmax(bad))
        raise SceneError(f"{path}: vertex {i} has a non-finite coordinate")
    oob = (faces < 0) | (faces >= len(verts))
    if oob.any():
        k = int(np.argmax(oob.any(axis=1)))
        raise SceneError(
            f"{path}: face {k} refers to vertex {int(faces[k][oob[k]][0])}, but the file has "
            f"{len(verts)} vertices (valid 0..{len(verts) - 1})"
        )
    with np.errstate(over="ignore"):
        f32 = verts.astype(np.float32)
    if not np.isfinite(f32).all():
        raise SceneError(f"{path}: a vertex coordinate overflows float32")
    return Mesh(
        vertices=np.ascontiguousarray(f32),
        faces=np.ascontiguousarray(faces.astype(np.uint32)),
        name=path.name,
        polygons_triangulated=polygons,
    )


def _ply_face_lists(m) -> tuple[np.ndarray, np.ndarray] | None:
    """The PLY face index lists in file order as (flat corner indices, corners per face), from
    trimesh's raw element data (None when they are stored in a form we do not recognise:
    then trimesh's faces are used)."""
    try:
        data = m.metadata["_ply_raw"]["face"]["data"]
    except (KeyError, TypeError):
        return None
    names = data.keys() if isinstance(data, dict) else (data.dtype.names or ())
    key = next((k for k in ("vertex_indices", "vertex_index") if k in names), None)
    if key is None:
        return None
    vi = data[key]
    if isinstance(vi, np.ndarray) and vi.dtype.names:      # binary: (count, indices) records
        vi = vi[vi.dtype.names[-1]]
    if isinstance(vi, np.ndarray) and vi.dtype == object:
        lists = [np.asarray(f, dtype=np.int64).ravel() for f in vi]
        counts = np.array([len(f) for f in lists], dtype=np.int64)
        return (np.concatenate(lists) if lists else np.zeros(0, np.int64)), counts
    vi = np.asarray(vi)
    if vi.ndim == 2:
        return vi.astype(np.int64).ravel(), np.full(len(vi), vi.shape[1], dtype=np.int64)
    return None


def _fan(idx: np.ndarray, counts: np.ndarray) -> np.ndarray:
    """Fan triangulation (c0, c_i, c_i+1), i = 1 .. n-2, of polygons given as flat corner
    indices and corner counts, in order."""
    starts = np.cumsum(counts) - counts
    ntri = counts - 2
    tri_face = np.repeat(np.arange(len(counts)), ntri)
    local = np.arange(int(ntri.sum())) - np.repeat(np.cumsum(ntri) - ntri, ntri)
    base = starts[tri_face]
    return np.stack([idx[base], idx[base + local + 1], idx[base + local + 2]], axis=1)


def load_mesh(path: str | Path) -> Mesh:
    """Read an OBJ or PLY file (optionally .gz) into a `Mesh`; raise `SceneError` on any problem."""
    path = Path(path)
    kind = _kind(path)
    raw = _read_bytes(path)
    mesh = _parse_obj(path, raw) if kind == "obj" else _parse_ply(path, raw)
    if len(mesh.faces) > MAX_TRIANGLES:
        raise SceneError(f"{path}: {len(mesh.faces)} triangles; the BVH format holds at most {MAX_TRIANGLES}")
    return mesh


# ----------------------------------------------------------------------------------------
# camera


@dataclass(frozen=True)
class Camera:
    """Pinhole camera: eye position, look-at target, up vector, vertical field of view (degrees)."""

    eye: tuple[float, float, float]
    target: tuple[float, float, float]
    up: tuple[float, float, float] = (0.0, 1.0, 0.0)
    vfov: float = 60.0

    def __post_init__(self) -> None:
        for name in ("eye", "target", "up"):
            v = getattr(self, name)
            try:
                t = tuple(float(x) for x in v)
            except (TypeError, ValueError):
                raise ValueError(f"camera {name} must be three numbers, got {v!r}") from None
            if len(t) != 3 or not all(math.isfinite(x) for x in t):
                raise ValueError(f"camera {name} must be three finite numbers, got {v!r}")
            object.__setattr__(self, name, t)
        vf = float(self.vfov)
        if not (0.0 < vf < 180.0):
            raise ValueError(f"camera vfov must be in (0, 180) degrees, got {self.vfov!r}")
        object.__setattr__(self, "vfov", vf)
        f = np.subtract(self.target, self.eye)
        if not np.linalg.norm(f) > 0:
            raise ValueError("camera eye and target coincide")
        if not np.linalg.norm(np.cross(f, self.up)) > 1e-9 * np.linalg.norm(f) * np.linalg.norm(self.up):
            raise ValueError("camera up vector is parallel to the viewing direction (or zero)")

    @classmethod
    def framing(cls, lo: Sequence[float], hi: Sequence[float], vfov: float = 45.0,
                aspect: float = 4 / 3) -> "Camera":
        """A camera looking at the box [lo, hi] from the +z / +y side so the whole box fits."""
        lo = np.asarray(lo, dtype=np.float64)
        hi = np.asarray(hi, dtype=np.float64)
        centre = (lo + hi) / 2
        radius = max(float(np.linalg.norm(hi - lo)) / 2, 1e-6)
        half = math.radians(vfov) / 2
        # distance at which the bounding sphere fits the narrower (vertical) field of view
        dist = radius / math.sin(min(half, math.atan(math.tan(half) * aspect)))
        direction = np.array([0.35, 0.45, 1.0])
        direction /= np.linalg.norm(direction)
        eye = centre + direction * dist
        return cls(tuple(eye), tuple(centre), (0.0, 1.0, 0.0), vfov)

    def basis(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Orthonormal (right, up, forward) in float64, computed exactly as cpp/render/camera.hpp
        does (same operations in the same order, so the rays below are bit-identical)."""
        def length(a):
            return math.sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2])

        def cross(a, b):
            return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]

        f = [self.target[i] - self.eye[i] for i in range(3)]
        s = 1.0 / length(f)
        f = [c * s for c in f]
        r = cross(f, self.up)
        s = 1.0 / length(r)
        r = [c * s for c in r]
        return np.array(r), np.array(cross(r, f)), np.array(f)

    def rays(self, width: int, height: int) -> tuple[np.ndarray, np.ndarray]:
        """Primary rays through pixel centres, row-major from the top-left pixel: float32
        origins and unit directions (width*height, 3), bit-identical to the rays that
        `Scene.render` traces (so embreex and other tracers can be given the same rays)."""
        right, up, fwd = self.basis()
        th = math.tan(self.vfov * (math.pi / 360.0))
        aspect = float(width) / float(height)
        x = np.arange(width, dtype=np.float64)
        y = np.arange(height, dtype=np.float64)
        sx = ((2.0 * (x + 0.5) / width - 1.0) * th) * aspect
        sy = (1.0 - 2.0 * (y + 0.5) / height) * th
        sx, sy = np.broadcast_arrays(sx[None, :], sy[:, None])
        d = [(fwd[i] + sx * right[i]) + sy * up[i] for i in range(3)]
        inv = 1.0 / np.sqrt((d[0] * d[0] + d[1] * d[1]) + d[2] * d[2])
        d32 = np.stack([(c * inv).astype(np.float32) for c in d], -1).reshape(-1, 3)
        # flush float32 subnormals to zero of their sign (the hardware reads them as zero)
        tiny = np.abs(d32) < np.finfo(np.float32).tiny
        d32[tiny] = np.copysign(np.float32(0), d32[tiny])
        o = np.asarray(self.eye, dtype=np.float64).astype(np.float32)
        o[np.abs(o) < np.finfo(np.float32).tiny] *= np.float32(0)
        return np.broadcast_to(o, d32.shape).copy(), d32

    def as_dict(self) -> dict:
        return {"eye": list(self.eye), "target": list(self.target), "up": list(self.up), "vfov": self.vfov}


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


def _core():
    try:
        from trisect import _core  # the compiled extension (nanobind)
    except ImportError as exc:  # a broken install, not bad input
        raise RuntimeError(
            "trisect._core (the C++ extension) is not built; run `pip install -e .` first"
        ) from exc
    return _core


def _as_array(name: str, a, dtype, cols: int | None) -> np.ndarray:
    try:
        arr = np.asarray(a)
    except Exception as exc:
        raise ValueError(f"{name}: cannot convert to an array ({exc})") from None
    if arr.dtype == object or not (np.issubdtype(arr.dtype, np.number) or arr.dtype == bool):
        raise ValueError(f"{name}: expected a numeric array, got dtype {arr.dtype}")
    if cols is not None and (arr.ndim != 2 or arr.shape[1] != cols):
        raise ValueError(f"{name}: expected shape (n, {cols}), got {arr.shape}")
    return arr


def _degenerate_mask(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    v = vertices.astype(np.float64)
    a, b, c = v[faces[:, 0]], v[faces[:, 1]], v[faces[:, 2]]
    return ~(np.linalg.norm(np.cross(b - a, c - a), axis=1) > 0)


class Scene:
    """A triangle scene with its BVH, traced with the bit-accurate arithmetic.

    >>> import numpy as np, trisect
    >>> s = trisect.Scene(np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]]), np.array([[0, 1, 2]]))
    >>> h = s.intersect([[0.25, 0.25, 1]], [[0, 0, -1]])
    >>> bool(h.hit[0]), float(h.t[0]), int(h.triangle_id[0])
    (True, 1.0, 0)

    vertices: (n, 3) numbers, converted to float32 (must be finite and representable);
    faces: (m, 3) integers in [0, n), converted to uint32. Arrays are copied.
    """

    def __init__(self, vertices: npt.ArrayLike, faces: npt.ArrayLike, *,
                 max_leaf_size: int | None = None, sah_bins: int | None = None,
                 name: str = "", groups: np.ndarray | None = None,
                 group_names: Sequence[str] = ()) -> None:
        v = _as_array("vertices", vertices, np.float32, 3)
        f = _as_array("faces", faces, np.uint32, 3)
        if len(v) == 0:
            raise ValueError("vertices: empty array")
        if len(f) == 0:
            raise ValueError("faces: empty array: a scene needs at least one triangle")
        if len(f) > MAX_TRIANGLES:
            raise ValueError(f"faces: {len(f)} triangles; at most {MAX_TRIANGLES} are supported")
        if not np.issubdtype(f.dtype, np.integer):
            if np.issubdtype(f.dtype, np.floating) and np.all(np.isfinite(f)) and np.all(f == np.round(f)):
                f = f.astype(np.int64)
            else:
                raise ValueError(f"faces: expected integer indices, got dtype {f.dtype}")
        if f.size and (f.min() < 0 or f.max() >= len(v)):
            bad = int(f.min()) if f.min() < 0 else int(f.max())
            raise ValueError(f"faces: index {bad} out of range for {len(v)} vertices")
        if v.dtype == bool:
            raise ValueError("vertices: expected numbers, got dtype bool")
        with np.errstate(over="ignore", invalid="ignore"):
            v32 = np.ascontiguousarray(v, dtype=np.float32)
        if not np.isfinite(v32).all():
            i = int(np.argmax(~np.isfinite(v32).all(axis=1)))
            raise ValueError(f"vertices: vertex {i} is not finite in float32 ({v[i].tolist()})")
        self.vertices: np.ndarray = v32
        self.faces: np.ndarray = np.ascontiguousarray(f, dtype=np.uint32)
        self.vertices.setflags(write=False)
        self.faces.setflags(write=False)
        self.name = name
        self.groups = None if groups is None else np.asarray(groups, dtype=np.int32)
        if self.groups is not None and self.groups.shape != (len(self.faces),):
            raise ValueError(f"groups: expected shape ({len(self.faces)},), got {self.groups.shape}")
        self.group_names = list(group_names)
        self.degenerate_triangles = int(_degenerate_mask(self.vertices, self.faces).sum())
        self.polygons_triangulated = 0
        self.last_stats: dict = {}   # counters of the latest intersect() call
        cfg = CONFIG["bvh"]
        self._core = _core().CoreScene(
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
            raise ValueError(f"origins {o.shape} and directions {d.shape} must have the same shape")
        n = len(o)
        with np.errstate(over="ignore", invalid="ignore"):
            o32 = np.ascontiguousarray(o, dtype=np.float32)
            d32 = np.ascontiguousarray(d, dtype=np.float32)
        lo = self._ray_param("tmin", tmin, n)
        hi = self._ray_param("tmax", tmax, n)
        if int(threads) < 0:
            raise ValueError(f"threads must be >= 0, got {threads}")
        r = self._core.intersect(o32, d32, lo, hi, threads=int(threads))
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
            raise ValueError(f"{name}: expected a scalar or shape ({n},), got {a.shape}")
        a = np.ascontiguousarray(a, dtype=np.float32)
        if np.isnan(a).any():
            raise ValueError(f"{name}: contains NaN")
        return a

    def render(self, camera: Camera, width: int = CONFIG["render"]["width"],
               height: int = CONFIG["render"]["height"], *, threads: int = 0,
               reference: bool = False,
               progress: Callable[[int, int], None] | None = None) -> Frame:
        """Render primary rays of `camera` at width x height (tiles of `render.tile` pixels).

        reference=True uses the pure-integer arithmetic instead of the proven-equal host
        path (same bits, slower). progress(done_rows, total_rows) is called as rows finish.
        """
        import time

        if not isinstance(camera, Camera):
            raise ValueError(f"camera: expected a trisect.Camera, got {type(camera).__name__}")
        width, height = int(width), int(height)
        if not (1 <= width <= 16384 and 1 <= height <= 16384):
            raise ValueError(f"image size {width}x{height} out of range (1..16384 per side)")
        start = time.perf_counter()
        r = self._core.render(list(camera.eye), list(camera.target), list(camera.up),
                              float(camera.vfov), width, height, threads=int(threads),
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
