"""PLY parser (ASCII, binary little- and big-endian) that checks the file against its header
exactly: every element has exactly the declared number of entries, every entry exactly its
properties (a list exactly its declared length), and nothing follows the last element.

Only `vertex` (x, y, z) and `face` (the list `vertex_indices` or `vertex_index`) are kept;
other elements and properties are checked and skipped. Element names and the property names of
an element are unique. ASCII values are plain decimal numbers of their declared type (an
integer type's value, a list length, in its range). Polygons are fan-triangulated in file
order. Memory: ASCII is read in chunks of lines (bounded in count and bytes); binary data (about the size of the mesh
itself) is read whole and viewed with numpy.
"""
from __future__ import annotations

import re
import struct
from bisect import bisect_right
from dataclasses import dataclass
from itertools import chain, islice
from pathlib import Path
from typing import BinaryIO, Iterator

import numpy as np

from trisect.mesh import (INTEGER, NUMBER, Mesh, SceneError, add_triangles, count_triangles, fan, int_token,
                          integers, show, to_float32)

__all__ = ["parse_ply", "MAX_HEADER_BYTES", "MAX_LINE_BYTES"]

MAX_HEADER_BYTES = 1 << 16
MAX_LINE_BYTES = 1 << 16
_LINES_PER_CHUNK = 1 << 15
_CHUNK_BYTES = 1 << 20      # and at most this much text (lines may be long: 64 KB of list)
_TYPES = {"char": "i1", "int8": "i1", "uchar": "u1", "uint8": "u1", "short": "i2", "int16": "i2",
          "ushort": "u2", "uint16": "u2", "int": "i4", "int32": "i4", "uint": "u4", "uint32": "u4",
          "float": "f4", "float32": "f4", "double": "f8", "float64": "f8"}
_NAMES = {"i1": "char", "u1": "uchar", "i2": "short", "u2": "ushort", "i4": "int", "u4": "uint",
          "f4": "float", "f8": "double"}
_MAX = {c: int(np.iinfo(c).max) for c in _NAMES if c[0] in "iu"}
_FORMATS = {"ascii": None, "binary_little_endian": "<", "binary_big_endian": ">"}
_FACE_LISTS = ("vertex_indices", "vertex_index")
# One token, and tokens joined by single spaces (a whole column checked in one match).
_INT, _INTS = re.compile(INTEGER), re.compile(rb"(?:%s )*%s" % (INTEGER, INTEGER))
_FLOAT, _FLOATS = re.compile(NUMBER), re.compile(rb"(?:%s )*%s" % (NUMBER, NUMBER))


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
            if any(e.name == words[1] for e in elements):     # which one would be the mesh?
                raise SceneError(f"{where}: second element '{words[1]}' (element names must be unique)")
            elements.append(_Element(words[1], int(words[2]), []))
        elif key == "property":
            if not elements:
                raise SceneError(f"{where}: property before any element")
            if len(words) in (3, 5) and elements[-1].prop(words[-1]) is not None:
                raise SceneError(f"{where}: element '{elements[-1].name}' has a second property "
                                 f"'{words[-1]}' (property names must be unique)")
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
            if all(e.prop(n) is not None for n in _FACE_LISTS):
                raise SceneError(f"{path}: element face has both 'vertex_indices' and 'vertex_index' "
                                 "(which one are the corners?)")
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


def _ascii_element(path: Path, e: _Element, lines: Iterator[tuple[int, bytes]], triangles: int):
    """(result, triangles): vertices float64 (n, 3), or face (corner indices, counts), or None
    for other elements; `triangles` counts the fan triangles of the faces read so far."""
    nprops = len(e.props)
    scalar_only = all(p.count_dtype is None for p in e.props)
    face_list = next((i for i, p in enumerate(e.props) if e.name == "face" and p.name in _FACE_LISTS), None)
    xyz = [i for a in "xyz" for i, p in enumerate(e.props) if p.name == a] if e.name == "vertex" else []
    out, corner_chunks, count_chunks = [], [], []
    done = 0
    while done < e.count:
        chunk, size = [], 0
        for item in islice(lines, min(_LINES_PER_CHUNK, e.count - done)):
            chunk.append(item)
            size += len(item[1])
            if size >= _CHUNK_BYTES:
                break
        if not chunk:
            raise SceneError(f"{path}: truncated PLY file: element '{e.name}' declares {e.count} entries, "
                             f"the file ends after {done}")
        rows = [ln.split() for _, ln in chunk]
        if scalar_only:
            for k, r in enumerate(rows):
                if len(r) != nprops:
                    raise SceneError(f"{path}: line {chunk[k][0]}: {e.name} {done + k}: expected {nprops} "
                                     f"values, got {len(r)}")
            cols = [_column(path, e, chunk, done, q, [r[i] for r in rows], q.dtype)
                    for i, q in enumerate(e.props)]
            if xyz:
                out.append(np.stack([cols[i].astype(np.float64) for i in xyz], axis=1))
        else:
            corners, counts, triangles = _ascii_lists(path, e, chunk, rows, face_list, done, triangles)
            if face_list is not None:
                corner_chunks.append(corners)
                count_chunks.append(counts)
        done += len(chunk)
    if xyz:
        return (np.concatenate(out) if out else np.zeros((0, 3))), triangles
    if face_list is not None:
        if not count_chunks:
            return (np.zeros(0, np.int64), np.zeros(0, np.int64)), triangles
        return (np.concatenate(corner_chunks), np.concatenate(count_chunks)), triangles
    return None, triangles


def _column(path, e, chunk, done, q, tokens, code, noun="number", entry=None) -> np.ndarray:
    """tokens (values of property q in the entries of chunk) read as PLY type `code`: float64
    for the floating types, int64 for the integers. SceneError naming the line of the first
    token that is not a plain decimal number or is out of the type's range; entry(j) is the
    chunk entry of token j (default j)."""
    def fail(j, problem):
        k = j if entry is None else entry(j)
        return SceneError(f"{path}: line {chunk[k][0]}: {e.name} {done + k}: {problem} "
                          f"({q.name}: {_NAMES[code]})")

    floating = code[0] == "f"
    if noun == "number" and not floating:
        noun = "integer"
    if not tokens:
        return np.zeros(0, np.float64 if floating else np.int64)
    one, joined = (_FLOAT, _FLOATS) if floating else (_INT, _INTS)
    if not joined.fullmatch(b" ".join(tokens)):
        j = next(j for j, t in enumerate(tokens) if not one.fullmatch(t))
        raise fail(j, f"malformed {noun} '{show(tokens[j], 40)}'")
    if floating:
        return np.array(tokens, dtype=bytes).astype(np.float64)
    info = np.iinfo(code)
    vals, j = integers(tokens, int(info.min), int(info.max))
    if j is not None:
        raise fail(j, f"{noun} {show(tokens[j], 40)} out of range {info.min}..{info.max}")
    return vals


def _length(where: str, p: _Prop, tok: bytes) -> int:
    """A list length: an integer in the range of the list's count type."""
    c = int(tok) if tok.isdigit() and len(tok) <= 20 else None      # the usual case: no sign
    if c is None:
        if not _INT.fullmatch(tok):
            raise SceneError(f"{where}: malformed list length '{show(tok, 40)}'")
        if tok.startswith(b"-") and tok.strip(b"-0"):
            raise SceneError(f"{where}: negative list length {show(tok, 40)}")
        c = int_token(tok)
    hi = _MAX[p.count_dtype]
    if c is None or c > hi:
        raise SceneError(f"{where}: list length {show(tok, 40)} out of range 0..{hi} "
                         f"({p.name}: {_NAMES[p.count_dtype]})")
    return c


def _ascii_lists(path, e, chunk, rows, face_list, done, triangles):
    """Entries with list properties, every value checked against its type; (face corners,
    counts, triangles) of the face list (None, no counts when the element has none), the fan
    triangles counted (as in _ascii_element) before the values are checked."""
    def count(counts):
        if face_list is None:
            return triangles
        return count_triangles(triangles, counts, lambda k: f"{path}: line {chunk[k][0]}")

    noun = ["vertex index" if i == face_list else "number" for i in range(len(e.props))]
    q = e.props[0]
    if len(e.props) == 1:
        # the usual face element: when every length is plain decimal and matches its line, the
        # items are checked at once
        lens = [len(r) - 1 for r in rows]
        if (0 <= min(lens) and max(lens) <= _MAX[q.count_dtype]
                and all(r[0] == b"%d" % n for r, n in zip(rows, lens))):
            triangles = count(lens)
            ends = np.cumsum(lens)
            items = _column(path, e, chunk, done, q, list(chain.from_iterable(r[1:] for r in rows)),
                            q.dtype, noun[0], lambda j: int(np.searchsorted(ends, j, side="right")))
            return items, np.array(lens, dtype=np.int64), triangles
    tokens: list[list[bytes]] = [[] for _ in e.props]   # the values of each property, in order
    ends: list[list[int]] = [[] for _ in e.props]       # len(tokens[i]) after each entry
    counts: list[int] = []
    for k, r in enumerate(rows):
        where = f"{path}: line {chunk[k][0]}: {e.name} {done + k}"
        pos = 0
        for i, p in enumerate(e.props):
            if p.count_dtype is None:
                tokens[i].extend(r[pos:pos + 1])
                pos += 1
            else:
                if pos >= len(r):
                    raise SceneError(f"{where}: list '{p.name}' is missing ({len(r)} values on the line)")
                c = _length(where, p, r[pos])
                tokens[i].extend(r[pos + 1:pos + 1 + c])
                if i == face_list:
                    counts.append(c)
                pos += 1 + c
            ends[i].append(len(tokens[i]))
        if pos != len(r):
            raise SceneError(f"{where}: the declared properties and list lengths make {pos} values, "
                             f"the line has {len(r)}")
    triangles = count(counts)
    vals = [_column(path, e, chunk, done, p, tokens[i], p.dtype, noun[i],
                    lambda j, i=i: bisect_right(ends[i], j))
            for i, p in enumerate(e.props)]
    return (vals[face_list] if face_list is not None else None), np.array(counts, dtype=np.int64), triangles


# ---- binary ------------------------------------------------------------------------------

def _truncated(path, e, i, need, left):
    return SceneError(f"{path}: truncated PLY file: element '{e.name}' entry {i} of {e.count} needs {need} more bytes, "
                      f"{left} remain")


def _binary_element(path: Path, e: _Element, order: str, body: memoryview, p: int, triangles: int):
    """(result as in _ascii_element, new offset, triangles as in _ascii_element)."""
    if all(q.count_dtype is None for q in e.props):
        dt = np.dtype([(f"p{i}", order + q.dtype) for i, q in enumerate(e.props)])
        need = e.count * dt.itemsize
        if len(body) - p < need:
            i = (len(body) - p) // dt.itemsize
            raise _truncated(path, e, i, need - i * dt.itemsize, len(body) - p - i * dt.itemsize)
        if e.name != "vertex":
            return None, p + need, triangles
        arr = np.frombuffer(body, dt, e.count, p)
        cols = [f"p{i}" for a in "xyz" for i, q in enumerate(e.props) if q.name == a]
        with np.errstate(invalid="ignore"):     # a signalling NaN; to_float32 names the vertex
            xyz = np.stack([arr[c].astype(np.float64) for c in cols], axis=1)
        return xyz, p + need, triangles
    if len(e.props) == 1:
        return _binary_single_list(path, e, order, body, p, triangles)
    return _binary_records(path, e, order, body, p, triangles)


def _binary_single_list(path, e, order, body, p, triangles):
    """An element whose only property is a list: runs of equal lengths viewed as arrays."""
    q = e.props[0]
    ct, it = np.dtype(order + q.count_dtype), np.dtype(order + q.dtype)
    face = e.name == "face" and q.name in _FACE_LISTS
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
        size = ct.itemsize + c * it.itemsize
        if size > len(body) - p:               # checked before numpy sees the length (a C int)
            raise _truncated(path, e, i, size, len(body) - p)
        if face:                               # a polygon past the limit is refused unread
            add_triangles(triangles, 1, c, lambda j: f"{path}: face {i}")
        elif size >= 1 << 31:                  # too long for a numpy record: skipped alone
            p, i, window = p + size, i + 1, 16
            continue
        rec = records.get(c)
        if rec is None:
            rec = records[c] = np.dtype([("n", ct), ("i", it, (c,))]) if c else np.dtype([("n", ct)])
        nrec = min(e.count - i, window, (len(body) - p) // rec.itemsize)   # >= 1: size fits
        recs = np.frombuffer(body, rec, nrec, p)
        same = recs["n"] == c
        k = nrec if same.all() else int(np.argmin(same))
        if face:
            triangles = add_triangles(triangles, k, c, lambda j: f"{path}: face {i + j}")
        if c:
            corners.append(recs["i"][:k].astype(np.int64).ravel())
        counts.append(np.full(k, c, dtype=np.int64))
        p += k * rec.itemsize
        i += k
        window = min(window * 2, 1 << 20) if k == nrec else 16
    if not face:
        return None, p, triangles
    if not counts:
        return (np.zeros(0, np.int64), np.zeros(0, np.int64)), p, triangles
    return (np.concatenate(corners) if corners else np.zeros(0, np.int64), np.concatenate(counts)), p, triangles


def _binary_records(path, e, order, body, p, triangles):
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
                triangles = add_triangles(triangles, 1, c, lambda j: f"{path}: face {i}")
                corners.append(np.frombuffer(body, it, c, p).astype(np.int64))
                counts.append(c)
            p += c * it.itemsize
    if e.name != "face":
        return None, p, triangles
    flat = np.concatenate(corners) if corners else np.zeros(0, np.int64)
    return (flat, np.array(counts, dtype=np.int64)), p, triangles


# ---- the mesh ----------------------------------------------------------------------------

def parse_ply(path: Path, stream: BinaryIO) -> Mesh:
    """Parse a PLY byte stream (already decompressed) into a Mesh; SceneError naming the file
    and the line (ASCII) or element entry on any problem."""
    order, elements, nlines = _header(path, stream)
    verts = faces = None
    triangles = 0
    if order is None:
        lines = _lines(path, stream, nlines)
        for e in elements:
            r, triangles = _ascii_element(path, e, lines, triangles)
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
            r, p, triangles = _binary_element(path, e, order, body, p, triangles)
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
