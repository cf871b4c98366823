"""PLY parser (ASCII, binary little- and big-endian) that checks the file against its header
exactly: every element has exactly the declared number of entries, every entry exactly its
properties (a list exactly its declared length), and nothing follows the last element.

Only `vertex` (x, y, z) and `face` (the list `vertex_indices` or `vertex_index`) are kept;
other elements and properties are checked and skipped. Polygons are fan-triangulated in file
order. Memory: ASCII is read in chunks of lines; binary data (about the size of the mesh
itself) is read whole and viewed with numpy.
"""
from __future__ import annotations

import struct
from dataclasses import dataclass
from itertools import islice
from pathlib import Path
from typing import BinaryIO, Iterator

import numpy as np

from trisect.mesh import Mesh, SceneError, fan, to_float32

__all__ = ["parse_ply", "MAX_HEADER_BYTES", "MAX_LINE_BYTES"]

MAX_HEADER_BYTES = 1 << 16
MAX_LINE_BYTES = 1 << 16
_LINES_PER_CHUNK = 1 << 15
_TYPES = {"char": "i1", "int8": "i1", "uchar": "u1", "uint8": "u1", "short": "i2", "int16": "i2",
          "ushort": "u2", "uint16": "u2", "int": "i4", "int32": "i4", "uint": "u4", "uint32": "u4",
          "float": "f4", "float32": "f4", "double": "f8", "float64": "f8"}
_FORMATS = {"ascii": None, "binary_little_endian": "<", "binary_big_endian": ">"}
_FACE_LISTS = ("vertex_indices", "vertex_index")


@dataclass
class _Prop:
    name: str
    dtype: str                 # numpy type code of the value (of each list item)
    count_dtype: str | None    # numpy type code of a list's length, None for a scalar


@dataclass
class _Element:
    name: str
    count: int
    props: list[_Prop]

    def prop(self, name: str) -> _Prop | None:
        return next((p for p in self.props if p.name == name), None)


def _header(path: Path, stream: BinaryIO) -> tuple[str | None, list[_Element], int]:
    """(byte order or None for ASCII, elements, number of header lines)."""
    first = stream.readline(8)
    if not first.strip():
        raise SceneError(f"{path}: empty file: nothing to render")
    if first.rstrip(b"\r\n") != b"ply":
        raise SceneError(f"{path}: not a PLY file (missing 'ply' magic line)")
    size, nline = len(first), 1
    order: str | None = None
    have_format = False
    elements: list[_Element] = []
    while True:
        raw = stream.readline(MAX_HEADER_BYTES + 1)
        size += len(raw)
        nline += 1
        if size > MAX_HEADER_BYTES:
            raise SceneError(f"{path}: PLY header longer than {MAX_HEADER_BYTES} bytes (no end_header)")
        if not raw:
            raise SceneError(f"{path}: PLY header ends without 'end_header' (truncated file)")
        try:
            words = raw.decode("ascii").split()
        except UnicodeDecodeError:
            raise SceneError(f"{path}: header line {nline}: not ASCII text") from None
        where = f"{path}: header line {nline}"
        if not words or words[0] in ("comment", "obj_info"):
            continue
        key = words[0]
        if key == "end_header":
            break
        if key == "format":
            if len(words) != 3 or words[1] not in _FORMATS or words[2] != "1.0":
                raise SceneError(f"{where}: unsupported format '{' '.join(words[1:])}' "
                                 f"(expected one of {', '.join(_FORMATS)} and version 1.0)")
            order, have_format = _FORMATS[words[1]], True
        elif key == "element":
            if len(words) != 3 or not words[2].isdigit():
                raise SceneError(f"{where}: expected 'element NAME COUNT', got '{' '.join(words)}'")
            elements.append(_Element(words[1], int(words[2]), []))
        elif key == "property":
            if not elements:
                raise SceneError(f"{where}: property before any element")
            if len(words) == 3 and words[1] in _TYPES:
                elements[-1].props.append(_Prop(words[2], _TYPES[words[1]], None))
            elif (len(words) == 5 and words[1] == "list" and words[2] in _TYPES and words[3] in _TYPES
                  and _TYPES[words[2]][0] in "iu"):
                elements[-1].props.append(_Prop(words[4], _TYPES[words[3]], _TYPES[words[2]]))
            else:
                raise SceneError(f"{where}: malformed property '{' '.join(words)}' (types: "
                                 f"{', '.join(sorted(_TYPES))}; list lengths are integers)")
        else:
            raise SceneError(f"{where}: unknown header keyword '{key}'")
    if not have_format:
        raise SceneError(f"{path}: PLY header has no 'format' line")
    for e in elements:
        if e.name == "vertex":
            if any(p.count_dtype is not None for p in e.props):
                raise SceneError(f"{path}: element vertex has a list property: not supported")
            for axis in "xyz":
                p = e.prop(axis)
                if p is None or p.count_dtype is not None:
                    raise SceneError(f"{path}: element vertex has no scalar property '{axis}'")
        if e.name == "face":
            p = next((q for q in e.props if q.name in _FACE_LISTS), None)
            if p is None or p.count_dtype is None or p.dtype[0] not in "iu":
                raise SceneError(f"{path}: element face has no integer list property "
                                 f"'vertex_indices' (or 'vertex_index')")
    return order, elements, nline


# ---- ASCII -------------------------------------------------------------------------------

def _lines(path: Path, stream: BinaryIO, first_line: int) -> Iterator[tuple[int, bytes]]:
    n = first_line
    while True:
        raw = stream.readline(MAX_LINE_BYTES + 1)
        if not raw:
            return
        n += 1
        if len(raw) > MAX_LINE_BYTES:
            raise SceneError(f"{path}: line {n} is longer than {MAX_LINE_BYTES} bytes")
        yield n, raw


def _ascii_element(path: Path, e: _Element, lines: Iterator[tuple[int, bytes]]):
    """Vertices float64 (n, 3), or face (corner indices, counts), or None for other elements."""
    nprops = len(e.props)
    scalar_only = all(p.count_dtype is None for p in e.props)
    face_list = next((i for i, p in enumerate(e.props) if e.name == "face" and p.name in _FACE_LISTS), None)
    xyz = [i for a in "xyz" for i, p in enumerate(e.props) if p.name == a] if e.name == "vertex" else []
    out, corner_chunks, count_chunks = [], [], []
    done = 0
    while done < e.count:
        chunk = list(islice(lines, min(_LINES_PER_CHUNK, e.count - done)))
        if not chunk:
            raise SceneError(f"{path}: truncated PLY file: element '{e.name}' declares {e.count} entries, "
                             f"the file ends after {done}")
        rows = [ln.split() for _, ln in chunk]
        if scalar_only:
            for k, r in enumerate(rows):
                if len(r) != nprops:
                    raise SceneError(f"{path}: line {chunk[k][0]}: {e.name} {done + k}: expected {nprops} "
                                     f"values, got {len(r)}")
            if xyz:
                out.append(_numbers(path, e, chunk, rows, xyz, done))
        else:
            corners, counts = _ascii_lists(path, e, chunk, rows, face_list, done)
            if face_list is not None:
                corner_chunks.append(corners)
                count_chunks.append(counts)
        done += len(chunk)
    if xyz:
        return np.concatenate(out) if out else np.zeros((0, 3))
    if face_list is not None:
        if not count_chunks:
            return np.zeros(0, np.int64), np.zeros(0, np.int64)
        return np.concatenate(corner_chunks), np.concatenate(count_chunks)
    return None


def _numbers(path, e, chunk, rows, cols, done) -> np.ndarray:
    try:
        return np.array(rows, dtype=bytes)[:, cols].astype(np.float64)
    except ValueError:
        for k, r in enumerate(rows):
            for c in cols:
                try:
                    float(r[c])
                except ValueError:
                    raise SceneError(f"{path}: line {chunk[k][0]}: {e.name} {done + k}: malformed number "
                                     f"'{r[c].decode('utf-8', 'replace')}'") from None
        raise


def _ascii_lists(path, e, chunk, rows, face_list, done):
    """Walk entries with list properties; (face corners, counts) of the face list, if any."""
    if len(e.props) == 1 and len({len(r) for r in rows}) == 1 and rows[0]:
        # the usual face element, one polygon size: one array
        try:
            arr = np.array(rows, dtype=bytes).astype(np.int64)
        except (ValueError, OverflowError):
            arr = None
        if arr is not None:
            bad = arr[:, 0] != arr.shape[1] - 1
            if not bad.any():
                return arr[:, 1:].ravel(), np.full(len(arr), arr.shape[1] - 1, dtype=np.int64)
    corners: list[int] = []
    counts: list[int] = []
    for k, r in enumerate(rows):
        n = chunk[k][0]
        where = f"{path}: line {n}: {e.name} {done + k}"
        pos = 0
        for i, p in enumerate(e.props):
            if p.count_dtype is None:
                pos += 1
                continue
            if pos >= len(r):
                raise SceneError(f"{where}: list '{p.name}' is missing ({len(r)} values on the line)")
            try:
                c = int(r[pos])
            except ValueError:
                raise SceneError(f"{where}: malformed list length '{r[pos].decode('utf-8', 'replace')}'") from None
            if c < 0:
                raise SceneError(f"{where}: negative list length {c}")
            if i == face_list:
                try:
                    vals = [int(x) for x in r[pos + 1:pos + 1 + c]]
                except ValueError:
                    raise SceneError(f"{where}: malformed vertex index") from None
                if len(vals) == c:
                    corners.extend(vals)
                    counts.append(c)
            pos += 1 + c
        if pos != len(r):
            raise SceneError(f"{where}: the declared properties and list lengths make {pos} values, "
                             f"the line has {len(r)}")
    return np.array(corners, dtype=np.int64), np.array(counts, dtype=np.int64)


# ---- binary ------------------------------------------------------------------------------

def _truncated(path, e, i, need, left):
    return SceneError(f"{path}: truncated PLY file: element '{e.name}' entry {i} of {e.count} needs {need} more bytes, "
                      f"{left} remain")


def _binary_element(path: Path, e: _Element, order: str, body: memoryview, p: int):
    """(result as in _ascii_element, new offset)."""
    if all(q.count_dtype is None for q in e.props):
        dt = np.dtype([(f"p{i}", order + q.dtype) for i, q in enumerate(e.props)])
        need = e.count * dt.itemsize
        if len(body) - p < need:
            i = (len(body) - p) // dt.itemsize
            raise _truncated(path, e, i, need - i * dt.itemsize, len(body) - p - i * dt.itemsize)
        if e.name != "vertex":
            return None, p + need
        arr = np.frombuffer(body, dt, e.count, p)
        cols = [f"p{i}" for a in "xyz" for i, q in enumerate(e.props) if q.name == a]
        return np.stack([arr[c].astype(np.float64) for c in cols], axis=1), p + need
    if len(e.props) == 1:
        return _binary_single_list(path, e, order, body, p)
    return _binary_records(path, e, order, body, p)


def _binary_single_list(path, e, order, body, p):
    """An element whose only property is a list: runs of equal lengths viewed as arrays."""
    q = e.props[0]
    ct, it = np.dtype(order + q.count_dtype), np.dtype(order + q.dtype)
    corners, counts = [], []
    records: dict[int, np.dtype] = {}
    count_at = struct.Struct(order + ct.char).unpack_from
    # The window grows while the list length stays the same, and restarts small after a change
    # (files with mixed polygon sizes switch often).
    i, window = 0, 16
    while i < e.count:
        if len(body) - p < ct.itemsize:
            raise _truncated(path, e, i, ct.itemsize, len(body) - p)
        c = count_at(body, p)[0]
        if c < 0:
            raise SceneError(f"{path}: {e.name} {i}: negative list length {c}")
        rec = records.get(c)
        if rec is None:
            rec = records[c] = np.dtype([("n", ct), ("i", it, (c,))]) if c else np.dtype([("n", ct)])
        nrec = min(e.count - i, window, (len(body) - p) // rec.itemsize)
        if nrec == 0:
            raise _truncated(path, e, i, rec.itemsize, len(body) - p)
        recs = np.frombuffer(body, rec, nrec, p)
        same = recs["n"] == c
        k = nrec if same.all() else int(np.argmin(same))
        if c:
            corners.append(recs["i"][:k].astype(np.int64).ravel())
        counts.append(np.full(k, c, dtype=np.int64))
        p += k * rec.itemsize
        i += k
        window = min(window * 2, 1 << 20) if k == nrec else 16
    if q.name not in _FACE_LISTS or e.name != "face":
        return None, p
    if not counts:
        return (np.zeros(0, np.int64), np.zeros(0, np.int64)), p
    return (np.concatenate(corners) if corners else np.zeros(0, np.int64), np.concatenate(counts)), p


def _binary_records(path, e, order, body, p):
    """Any element with lists and other properties: entry by entry."""
    corners, counts = [], []
    for i in range(e.count):
        for q in e.props:
            t = np.dtype(order + (q.count_dtype or q.dtype))
            if len(body) - p < t.itemsize:
                raise _truncated(path, e, i, t.itemsize, len(body) - p)
            if q.count_dtype is None:
                p += t.itemsize
                continue
            c = int(np.frombuffer(body, t, 1, p)[0])
            p += t.itemsize
            if c < 0:
                raise SceneError(f"{path}: {e.name} {i}: negative list length {c}")
            it = np.dtype(order + q.dtype)
            if len(body) - p < c * it.itemsize:
                raise _truncated(path, e, i, c * it.itemsize, len(body) - p)
            if e.name == "face" and q.name in _FACE_LISTS:
                corners.append(np.frombuffer(body, it, c, p).astype(np.int64))
                counts.append(c)
            p += c * it.itemsize
    if e.name != "face":
        return None, p
    flat = np.concatenate(corners) if corners else np.zeros(0, np.int64)
    return (flat, np.array(counts, dtype=np.int64)), p


# ---- the mesh ----------------------------------------------------------------------------

def parse_ply(path: Path, stream: BinaryIO) -> Mesh:
    """Parse a PLY byte stream (already decompressed) into a Mesh; SceneError naming the file
    and the line (ASCII) or element entry on any problem."""
    order, elements, nlines = _header(path, stream)
    verts = faces = None
    if order is None:
        lines = _lines(path, stream, nlines)
        for e in elements:
            r = _ascii_element(path, e, lines)
            if e.name == "vertex":
                verts = r
            elif e.name == "face":
                faces = r
        for n, ln in lines:
            if ln.strip():
                raise SceneError(f"{path}: line {n}: data after the last element "
                                 "(the header declares fewer entries)")
    else:
        body = memoryview(stream.read())
        p = 0
        for e in elements:
            r, p = _binary_element(path, e, order, body, p)
            if e.name == "vertex":
                verts = r
            elif e.name == "face":
                faces = r
        if p != len(body):
            raise SceneError(f"{path}: {len(body) - p} bytes of data after the last element "
                             "(the header declares fewer entries)")
    if faces is None or len(faces[1]) == 0:
        raise SceneError(f"{path}: no faces: nothing to render")
    if verts is None:
        verts = np.zeros((0, 3))
    flat, counts = faces
    if (counts < 3).any():
        k = int(np.argmax(counts < 3))
        raise SceneError(f"{path}: face {k} has {counts[k]} corner(s); a face needs at least 3")
    nv = len(verts)
    oob = (flat < 0) | (flat >= nv)
    if oob.any():
        j = int(np.argmax(oob))
        k = int(np.searchsorted(np.cumsum(counts), j, side="right"))
        raise SceneError(f"{path}: face {k} refers to vertex {int(flat[j])}, but the file has {nv} "
                         f"vertices (valid 0..{nv - 1})")
    v32 = to_float32(str(path), verts, lambda i: f"vertex {i}")
    return Mesh(vertices=v32, faces=np.ascontiguousarray(fan(flat, counts).astype(np.uint32)),
                name=path.name, polygons_triangulated=int((counts > 3).sum()))
