"""Wavefront OBJ parser: streamed in bounded chunks, vectorized within each chunk.

Reads `v` (first three numbers, plain ASCII decimal), `f` (`a`, `a/b`, `a//c`, `a/b/c`; 1-based, negative =
counted back from the vertices read so far), `g`/`o`/`usemtl` (the group of the following
faces) and ignores every other statement (`vt`, `vn`, `l`, `s`, ...). Not trimesh: trimesh
splits an OBJ into one geometry per material, each carrying the whole vertex array, which loses
the shared vertex array and the group of each face. Lines end with LF, CR LF or a lone CR
(old Mac OS); a UTF-8 byte order mark at the start is skipped.

Memory: the stream is cut into chunks of whole lines of about CHUNK_BYTES; each chunk is
classified with numpy and its numbers parsed with compiled regular expressions (no Python loop
per line), and only the vertices, face corners and line numbers of faces are kept. So the peak
is a few times CHUNK_BYTES plus a small multiple of the mesh itself, whatever the file holds
(a file of blank lines costs one chunk).
"""
from __future__ import annotations

import re
from pathlib import Path
from typing import BinaryIO

import numpy as np

from trisect.mesh import NUMBER, Mesh, SceneError, count_triangles, fan, integers, show, to_float32

__all__ = ["parse_obj", "CHUNK_BYTES", "MAX_LINE_BYTES"]

CHUNK_BYTES = 1 << 20
MAX_LINE_BYTES = 1 << 20   # one line longer than this is not an OBJ statement

# x y z: three numbers, each followed by a blank or the end of the line
_V_RE = re.compile(rb"^v +(%s) +(%s) +(%s)(?![^ \n])" % (NUMBER, NUMBER, NUMBER), re.M)
_NUMBER_RE = re.compile(NUMBER)
# A plain triangle line; the captured heads are the vertex indices of "a", "a/b", "a//c", "a/b/c".
_F3_RE = re.compile(rb"^f +(-?\d+)(?:/\S*)? +(-?\d+)(?:/\S*)? +(-?\d+)(?:/\S*)? *$", re.M)
_BLANKS = bytes.maketrans(b"\t\f\v", b"   ")   # CR is a line end (parse_obj)
_BOM = b"\xef\xbb\xbf"


class _Builder:
    """What the parser keeps across chunks (all positions are 0-based file line numbers)."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self.vertices: list[np.ndarray] = []      # float32 (k, 3) per chunk
        self.v_lines: list[np.ndarray] = []
        self.corners: list[np.ndarray] = []       # 0-based vertex index per corner (int64)
        self.counts: list[np.ndarray] = []        # corners per face
        self.face_lines: list[np.ndarray] = []
        self.nv = 0
        self.triangles = 0                        # fan triangles of the faces so far
        self.group_ids: dict[str, int] = {}
        self.group_names: list[str] = []
        self.marks: tuple[list[int], list[int]] = ([], [])     # (g/o lines, usemtl lines)
        self.mark_ids: tuple[list[int], list[int]] = ([], [])
        self.any_content = False

    def chunk(self, raw: bytes, line0: int) -> None:
        """Parse whole lines `raw` (ending with a newline) that start at file line line0."""
        path = self.path
        if b"\x00" in raw:
            raise SceneError(f"{path}: not a text OBJ file (contains NUL bytes)")
        raw = raw.translate(_BLANKS)
        if raw.startswith(b" ") or b"\n " in raw:           # leading blanks are legal, and rare
            raw = b"\n".join(ln.lstrip() for ln in raw.split(b"\n"))
        if not self.any_content and raw.strip():
            self.any_content = True
        buf = np.frombuffer(raw, dtype=np.uint8)
        ends = np.flatnonzero(buf == 10).astype(np.int32)    # every line ends at a newline
        starts = np.empty_like(ends)
        starts[0] = 0
        starts[1:] = ends[:-1] + 1
        pad = np.concatenate([buf, np.array([10, 10], dtype=np.uint8)])
        c0, c1 = pad[starts], pad[starts + 1]
        del pad, buf
        is_v = (c0 == ord("v")) & (c1 == 32)
        is_f = (c0 == ord("f")) & (c1 == 32)
        bare = ((c0 == ord("v")) | (c0 == ord("f"))) & (c1 == 10)
        if bare.any():
            k = int(np.argmax(bare))
            raise SceneError(f"{path}: line {line0 + k + 1}: '{chr(c0[k])}' without numbers")

        def line(k: int) -> bytes:                           # k: chunk-local 0-based line
            return raw[starts[k]:ends[k]]

        def text(k: int) -> str:
            return line(k).decode("utf-8", "replace")

        # Groups: few lines, plain Python.
        for k in np.flatnonzero(((c0 == ord("g")) | (c0 == ord("o")) | (c0 == ord("u"))) & (c1 != 10)):
            tag, _, rest = text(int(k)).partition(" ")
            if tag not in ("g", "o", "usemtl"):
                continue
            gname = f"{tag} {rest.strip()}"
            if gname not in self.group_ids:
                self.group_ids[gname] = len(self.group_names)
                self.group_names.append(gname)
            kind = 1 if tag == "usemtl" else 0
            self.marks[kind].append(line0 + int(k))
            self.mark_ids[kind].append(self.group_ids[gname])

        v_local = np.flatnonzero(is_v)
        f_local = np.flatnonzero(is_f)
        del c0, c1, is_v, is_f, bare
        nv_chunk = len(v_local)
        if nv_chunk:
            # x y z [w] [r g b]: only the first three numbers matter
            vt = _V_RE.findall(raw)
            if len(vt) != nv_chunk:          # some v line does not start with three numbers
                for k in v_local:
                    xyz = line(k).split()[1:4]
                    if len(xyz) < 3 or not all(_NUMBER_RE.fullmatch(c) for c in xyz):
                        raise SceneError(f"{path}: line {line0 + k + 1}: malformed vertex '{show(line(k))}' "
                                         "(expected three numbers)")
            verts = np.array(vt, dtype=bytes).reshape(nv_chunk, 3).astype(np.float64)
            del vt
            nv0 = self.nv
            self.vertices.append(to_float32(
                str(path), verts, lambda i: f"line {line0 + v_local[i] + 1}: vertex {nv0 + i + 1}"))
            self.v_lines.append(v_local.astype(np.int64) + line0)
            self.nv += nv_chunk
        if len(f_local):
            self._faces(raw, line0, f_local, v_local, nv_chunk, line)

    def _faces(self, raw, line0, f_local, v_local, nv_chunk, line) -> None:
        path = self.path
        nf = len(f_local)
        # Fast path when every face line is a plain triangle, else line by line (polygons,
        # errors). Only the vertex index of each corner matters.
        ft = _F3_RE.findall(raw)
        fast = len(ft) == nf
        if fast:
            counts = np.full(nf, 3, dtype=np.int64)
        else:
            toks = [line(k).split()[1:] for k in f_local]
            counts = np.array([len(t) for t in toks], dtype=np.int64)
            if (counts < 3).any():
                k = int(np.argmax(counts < 3))
                raise SceneError(f"{path}: line {line0 + f_local[k] + 1}: face with {counts[k]} corner(s); "
                                 "a face needs at least 3")
        self.triangles = count_triangles(self.triangles, counts,
                                         lambda k: f"{path}: line {line0 + f_local[k] + 1}")
        if fast:
            heads = np.array(ft, dtype=bytes).ravel()
        else:
            for k, t in enumerate(toks):
                for tok in t:
                    h = tok.split(b"/", 1)[0]
                    if not (h.lstrip(b"-").isdigit() and h.count(b"-") <= 1):
                        raise SceneError(f"{path}: line {line0 + f_local[k] + 1}: malformed face index "
                                         f"'{show(tok)}'")
            heads = np.array([tok.split(b"/", 1)[0] for t in toks for tok in t], dtype=bytes)
            del toks
        del ft
        face_of = np.repeat(np.arange(nf), counts)
        idx, j = integers(heads, -(1 << 63), (1 << 63) - 1)   # heads: ASCII digits, maybe a minus
        if j is not None:
            raise SceneError(f"{path}: line {line0 + f_local[face_of[j]] + 1}: face index "
                             f"{show(heads[j])} does not fit 64 bits")
        # 1-based; negative indices count back from the last vertex defined before the face
        neg = idx < 0
        pos = idx - 1
        if neg.any():
            v_before = self.nv - nv_chunk + np.searchsorted(v_local, f_local[face_of[neg]])
            pos[neg] = v_before + idx[neg]
            bad = neg.copy()
            bad[neg] = pos[neg] < 0
            if bad.any():
                j = int(np.argmax(bad))
                k = int(face_of[j])
                raise SceneError(
                    f"{path}: line {line0 + f_local[k] + 1}: face refers to vertex {show(heads[j])}, "
                    f"but only {int(v_before[np.flatnonzero(neg).searchsorted(j)])} vertices precede it")
        zero = idx == 0
        if zero.any():
            k = int(face_of[int(np.argmax(zero))])
            raise SceneError(f"{path}: line {line0 + f_local[k] + 1}: face refers to vertex 0 "
                             "(OBJ indices start at 1)")
        self.corners.append(pos)
        self.counts.append(counts)
        self.face_lines.append(f_local.astype(np.int64) + line0)

    def mesh(self) -> Mesh:
        path = self.path
        if not self.counts:
            what = "no faces ('f' lines)" if self.any_content else "empty file"
            raise SceneError(f"{path}: {what}: nothing to render")
        nv = self.nv
        idx = np.concatenate(self.corners)
        counts = np.concatenate(self.counts)
        face_lines = np.concatenate(self.face_lines)
        self.corners = self.counts = self.face_lines = []
        oob = idx >= nv
        if oob.any():
            j = int(np.argmax(oob))
            k = int(np.searchsorted(np.cumsum(counts), j, side="right"))
            raise SceneError(
                f"{path}: line {face_lines[k] + 1}: face {k + 1} refers to vertex "
                f"{int(idx[j]) + 1}, but the file has {nv} vertices (valid 1..{nv})")
        faces = fan(idx, counts).astype(np.uint32)
        del idx
        nf = len(counts)
        groups, names = None, self.group_names
        if names:
            tri_face = np.repeat(np.arange(nf), counts - 2)   # polygon of each triangle
            # Two keys per face: the latest g/o name and the latest material; colours follow
            # g/o when the file has any, else the materials.
            fg = np.full((nf, 2), -1, dtype=np.int64)
            for kind in (0, 1):
                if self.marks[kind]:
                    j = np.searchsorted(np.asarray(self.marks[kind]), face_lines) - 1
                    ids = np.asarray(self.mark_ids[kind], dtype=np.int64)
                    fg[:, kind] = np.where(j >= 0, ids[np.maximum(j, 0)], -1)
            col = 0 if (fg[:, 0] >= 0).any() else 1
            used, g = np.unique(fg[tri_face, col], return_inverse=True)
            # renumbered to the groups actually used (ids follow first appearance in the file)
            names = [names[i] if i >= 0 else "(no group)" for i in used]
            groups = g.astype(np.int32).ravel()
        verts = np.concatenate(self.vertices) if self.vertices else np.zeros((0, 3), np.float32)
        return Mesh(vertices=np.ascontiguousarray(verts), faces=np.ascontiguousarray(faces),
                    groups=groups, group_names=names, name=path.name,
                    polygons_triangulated=int((counts > 3).sum()))


def parse_obj(path: Path, stream: BinaryIO) -> Mesh:
    """Parse an OBJ byte stream (already decompressed) into a Mesh; SceneError naming the file
    and line on any problem."""
    b = _Builder(path)
    tail = b""
    line0 = 0
    block = stream.read(CHUNK_BYTES)
    if block.startswith(_BOM):
        block = block[len(_BOM):]
    while True:
        if not block:
            if tail.endswith(b"\r"):
                tail = tail[:-1]
            if tail:
                b.chunk(tail + b"\n", line0)
            break
        data = tail + block if tail else block
        # CR LF and a lone CR end a line as LF does; a CR that ends the data may be the first
        # half of a CR LF, so it waits for the next block
        cr = data.endswith(b"\r")
        if cr:
            data = data[:-1]
        if b"\r" in data:
            data = data.replace(b"\r\n", b"\n").replace(b"\r", b"\n")
        cut = data.rfind(b"\n")
        if cut < 0:
            if len(data) > MAX_LINE_BYTES:
                raise SceneError(f"{path}: line {line0 + 1} is longer than {MAX_LINE_BYTES >> 20} MB: "
                                 "not an OBJ file")
            tail = data + b"\r" if cr else data
            block = stream.read(CHUNK_BYTES)
            continue
        whole, tail = data[:cut + 1], data[cut + 1:] + (b"\r" if cr else b"")
        if whole.strip():               # a chunk of blank lines only advances the line count
            b.chunk(whole, line0)
        line0 += whole.count(b"\n")
        block = stream.read(CHUNK_BYTES)
    return b.mesh()
