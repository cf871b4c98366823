"""Hostile inputs for mesh loading, Scene construction, cameras and `trisect render` arguments:
every case must give a clear error of a documented type (SceneError, CameraError, LimitError:
all UserError and ValueError) or exit code 2 with one line, never a traceback, and memory must
stay proportional to the mesh, not to the file.

Table-driven cases plus hypothesis properties. Hypothesis runs derandomized (a fixed seed
derived from each test, printed below), so a failure reproduces on every run.
"""
from __future__ import annotations

import gzip
import json
import math
import subprocess
import sys
import textwrap
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

import trisect.mesh
from trisect import Camera, CameraError, LimitError, Scene, SceneError, cli, load_mesh, obj
from trisect.errors import UserError
from trisect.limits import MAX_MESH_ENV

SETTINGS = settings(derandomize=True, deadline=None, database=None, max_examples=120,
                    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])


def setup_module():
    print("hypothesis: derandomize=True (seed fixed per test, the same on every run), database=None")


def write(tmp_path, name, data) -> str:
    p = tmp_path / name
    p.write_bytes(data.encode() if isinstance(data, str) else data)
    return str(p)


def expect_scene_error(path, *parts):
    with pytest.raises(SceneError) as ei:
        load_mesh(path)
    msg = str(ei.value)
    assert path in msg, msg
    for part in parts:
        assert part in msg, msg
    assert "\n" not in msg
    return msg


PLY_HEAD = ("ply\nformat ascii 1.0\nelement vertex {nv}\nproperty float x\nproperty float y\n"
            "property float z\nelement face {nf}\nproperty list uchar int vertex_indices\nend_header\n")


def ply(nv, nf, body):
    return PLY_HEAD.format(nv=nv, nf=nf) + body


def ply_bin(nv, nf, body: bytes, order="little"):
    return (PLY_HEAD.format(nv=nv, nf=nf).replace("ascii", f"binary_{order}_endian")).encode() + body


SQ = "0 0 0\n1 0 0\n1 1 0\n0 1 0\n"
BIN_V = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0]], "<f4").tobytes()
BIN_F = bytes([3]) + np.array([0, 1, 2], "<i4").tobytes()

# name -> (file contents, parts of the expected message)
MESH_CASES = {
    # --- OBJ
    "nul.obj": ("v 0 0 0\x00\n", ["NUL"]),
    "bare_v.obj": ("v\nf 1 2 3\n", ["line 1", "without numbers"]),
    "bare_f.obj": ("v 0 0 0\nf\n", ["line 2", "without numbers"]),
    "two_coords.obj": ("v 1 2\nv 0 0 0\nv 1 1 1\nf 1 2 3\n", ["line 1", "malformed vertex"]),
    "word_coord.obj": ("v 0 0 0\nv 1 x 0\nv 0 1 0\nf 1 2 3\n", ["line 2", "malformed vertex"]),
    "hex_coord.obj": ("v 0 0 0\nv 0x1 0 0\nv 0 1 0\nf 1 2 3\n", ["line 2", "malformed vertex"]),
    "nan.obj": ("v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n", ["line 2", "non-finite"]),
    "neg_inf.obj": ("v 0 0 -inf\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", ["line 1", "non-finite"]),
    "f32_overflow.obj": ("v 0 0 0\nv 3.5e38 0 0\nv 0 1 0\nf 1 2 3\n", ["line 2", "overflows float32"]),
    "index_zero.obj": ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n", ["line 4", "vertex 0"]),
    "index_high.obj": ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n", ["line 4", "refers to vertex 4", "1..3"]),
    "index_huge.obj": ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 99999999999999999999999\n", ["64 bits"]),
    "neg_before_any.obj": ("f -1 -2 -3\nv 0 0 0\n", ["line 1", "refers to vertex -1"]),
    "neg_too_far.obj": ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf -1 -2 -4\n", ["refers to vertex -4"]),
    "two_corners.obj": ("v 0 0 0\nv 1 0 0\nf 1 2\n", ["line 3", "at least 3"]),
    "word_index.obj": ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 b 3\n", ["line 4", "malformed face index 'b'"]),
    "float_index.obj": ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2.0 3\n", ["malformed face index '2.0'"]),
    "minus_minus.obj": ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 --2 3\n", ["malformed face index '--2'"]),
    "vertices_only.obj": ("v 0 0 0\nv 1 0 0\nv 0 1 0\n", ["no faces"]),
    "empty.obj": ("", ["empty file"]),
    "comments_only.obj": ("# nothing\n\n", ["no faces"]),
    "pos_inf.obj": ("v 0 0 0\nv 1 inf 0\nv 0 1 0\nf 1 2 3\n", ["line 2", "non-finite"]),
    "binary.obj": (b"\x00\x01\x02garbage", ["not a text OBJ"]),
    "blank.obj": ("\n\n \n\t\n", ["empty file"]),
    "long_line.obj": ("v " + "1" * (obj.MAX_LINE_BYTES + 10), ["longer than"]),
    # --- PLY, ASCII
    "empty.ply": ("", ["empty file"]),
    "magic.ply": ("plyx\n", ["not a PLY file"]),
    "no_end_header.ply": ("ply\nformat ascii 1.0\nelement vertex 3\n", ["without 'end_header'"]),
    "no_format.ply": ("ply\nelement vertex 0\nend_header\n", ["no 'format'"]),
    "bad_format.ply": ("ply\nformat binary_middle_endian 1.0\nend_header\n", ["unsupported format"]),
    "bad_count.ply": ("ply\nformat ascii 1.0\nelement vertex -3\nend_header\n", ["element NAME COUNT"]),
    "bad_type.ply": ("ply\nformat ascii 1.0\nelement vertex 1\nproperty float128 x\nend_header\n",
                     ["malformed property"]),
    "float_list_len.ply": ("ply\nformat ascii 1.0\nelement face 1\nproperty list float int vertex_indices\n"
                           "end_header\n", ["malformed property"]),
    "orphan_property.ply": ("ply\nformat ascii 1.0\nproperty float x\nend_header\n", ["before any element"]),
    "unknown_keyword.ply": ("ply\nformat ascii 1.0\nbogus\nend_header\n", ["unknown header keyword"]),
    "no_xyz.ply": ("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n0\n",
                   ["no scalar property 'y'"]),
    "vertex_list.ply": ("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                        "property float z\nproperty list uchar int n\nend_header\n0 0 0 0\n", ["list property"]),
    "no_face_list.ply": ("ply\nformat ascii 1.0\nelement face 1\nproperty int x\nend_header\n1\n",
                         ["no integer list property"]),
    "faces_missing.ply": (ply(4, 3, SQ + "3 0 1 2\n3 0 2 3\n"), ["truncated", "declares 3", "after 2"]),
    "vertices_missing.ply": (ply(5, 1, SQ), ["truncated", "'vertex' declares 5", "after 4"]),
    "face_read_as_vertex.ply": (ply(5, 1, SQ + "3 0 1 2\n"), ["line 14", "vertex 4", "expected 3 values, got 4"]),
    "short_vertex.ply": (ply(4, 1, "0 0 0\n1 0\n1 1 0\n0 1 0\n3 0 1 2\n"), ["line 11", "vertex 1",
                                                                           "expected 3 values, got 2"]),
    "long_vertex.ply": (ply(4, 1, "0 0 0\n1 0 0 5\n1 1 0\n0 1 0\n3 0 1 2\n"), ["line 11", "got 4"]),
    "blank_vertex_line.ply": (ply(4, 1, "0 0 0\n\n1 1 0\n0 1 0\n3 0 1 2\n"), ["line 11", "got 0"]),
    "list_too_long.ply": (ply(4, 1, SQ + "3 0 1 2 3\n"), ["line 14", "face 0", "make 4 values", "has 5"]),
    "list_too_short.ply": (ply(4, 1, SQ + "4 0 1 2\n"), ["line 14", "make 5 values", "has 4"]),
    "negative_list.ply": (ply(4, 1, SQ + "-3 0 1 2\n"), ["negative list length"]),
    "word_in_list.ply": (ply(4, 1, SQ + "3 0 one 2\n"), ["malformed vertex index"]),
    "extra_face.ply": (ply(4, 1, SQ + "3 0 1 2\n3 0 2 3\n"), ["line 15", "data after the last element"]),
    "word_vertex.ply": (ply(4, 1, "0 0 0\n1 zero 0\n1 1 0\n0 1 0\n3 0 1 2\n"), ["line 11", "malformed number"]),
    "nan_vertex.ply": (ply(4, 1, "0 0 0\nnan 0 0\n1 1 0\n0 1 0\n3 0 1 2\n"), ["vertex 1", "non-finite"]),
    "index_oob.ply": (ply(4, 1, SQ + "3 0 1 4\n"), ["refers to vertex 4", "0..3"]),
    "index_negative.ply": (ply(4, 1, SQ + "3 0 -1 2\n"), ["refers to vertex -1"]),
    "two_corners.ply": (ply(4, 1, SQ + "2 0 1\n"), ["face 0 has 2 corner(s)"]),
    "no_faces.ply": (ply(4, 0, SQ), ["no faces"]),
    # plain ASCII numbers only (Python's float() and int() take "1_0", fullwidth digits)
    "underscore_coord.obj": ("v 1_0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", ["line 1", "malformed vertex"]),
    "fullwidth_coord.obj": ("v 0 0 0\nv \uff11 0 0\nv 0 1 0\nf 1 2 3\n", ["line 2", "malformed vertex"]),
    "junk_after_coord.obj": ("v 0 0 0\nv 1 0 0e\nv 0 1 0\nf 1 2 3\n", ["line 2", "malformed vertex"]),
    "index_5000_digits.obj": ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 " + "9" * 5000 + "\n",
                              ["line 4", "does not fit 64 bits"]),
    "underscore_index.obj": ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3_0\n", ["line 4", "malformed face index"]),
    "underscore.ply": (ply(4, 1, "0 0 0\n1_0 0 0\n1 1 0\n0 1 0\n3 0 1 2\n"),
                       ["line 11", "vertex 1", "malformed number '1_0'"]),
    "fullwidth.ply": (ply(4, 1, "0 0 0\n\uff11 0 0\n1 1 0\n0 1 0\n3 0 1 2\n"), ["line 11", "malformed number"]),
    "underscore_index.ply": (ply(4, 1, SQ + "3 0 1 2_0\n"), ["line 14", "malformed vertex index '2_0'"]),
    # --- PLY, values against their declared types
    "uchar_300.ply": (PLY_HEAD.replace("float", "uchar").format(nv=3, nf=1) + "0 0 0\n300 0 0\n0 1 0\n3 0 1 2\n",
                      ["line 11", "vertex 1", "300 out of range 0..255", "x: uchar"]),
    "uchar_fraction.ply": (PLY_HEAD.replace("float", "uchar").format(nv=3, nf=1) + "0 0 0\n1.5 0 0\n0 1 0\n3 0 1 2\n",
                           ["line 11", "malformed integer '1.5'"]),
    "uchar_negative.ply": (PLY_HEAD.replace("float", "uchar").format(nv=3, nf=1) + "0 0 0\n1 0 0\n0 -1 0\n3 0 1 2\n",
                           ["line 12", "-1 out of range"]),
    "list_length_256.ply": (ply(4, 1, SQ + "256 " + "0 1 2 " * 85 + "3\n"),
                            ["line 14", "face 0", "list length 256 out of range 0..255"]),
    "list_length_fraction.ply": (ply(4, 1, SQ + "3.0 0 1 2\n"), ["line 14", "malformed list length '3.0'"]),
    "list_length_word_mixed.ply": (ply(4, 2, SQ + "3 0 1 2\nfour 0 1 2 3\n"), ["line 15", "malformed list length"]),
    "index_float.ply": (ply(4, 1, SQ + "3 0 1 2.0\n"), ["line 14", "malformed vertex index '2.0'"]),
    "index_over_64_bits.ply": (ply(4, 1, SQ + "3 0 1 99999999999999999999\n"),
                               ["line 14", "face 0", "vertex index 99999999999999999999 out of range"]),
    "index_over_int.ply": (ply(4, 2, SQ + "3 0 1 2\n4 0 1 2 2147483648\n"),
                           ["line 15", "face 1", "out of range -2147483648..2147483647"]),
    "word_in_skipped_element.ply": (
        PLY_HEAD.replace("element face", "element edge 1\nproperty int a\nproperty int b\nelement face")
        .format(nv=4, nf=1) + SQ + "zz qq\n3 0 1 2\n", ["line 17", "edge 0", "malformed integer 'zz'"]),
    "word_in_skipped_property.ply": (
        PLY_HEAD.replace("property float z\n", "property float z\nproperty float nx\n").format(nv=3, nf=1)
        + "0 0 0 1\n1 0 0 n\n0 1 0 1\n3 0 1 2\n", ["line 12", "vertex 1", "malformed number 'n' (nx: float)"]),
    "flags_out_of_range.ply": (
        PLY_HEAD.replace("vertex_indices\n", "vertex_indices\nproperty uchar flags\n").format(nv=4, nf=2)
        + SQ + "3 0 1 2 7\n3 0 2 3 256\n", ["line 16", "face 1", "256 out of range 0..255 (flags: uchar)"]),
    # --- PLY, ambiguous headers
    "duplicate_property.ply": (PLY_HEAD.replace("property float x\n", "property float x\nproperty float x\n")
                               .format(nv=3, nf=1) + "0 5 0 0\n1 5 0 0\n0 5 1 0\n3 0 1 2\n",
                               ["header line 5", "second property 'x'"]),
    "duplicate_face_element.ply": (PLY_HEAD.format(nv=4, nf=1).replace(
        "end_header", "element face 1\nproperty list uchar int vertex_indices\nend_header")
        + SQ + "3 0 1 2\n3 0 2 3\n", ["header line 9", "second element 'face'"]),
    "duplicate_vertex_element.ply": (PLY_HEAD.format(nv=3, nf=1).replace(
        "element face", "element vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face")
        + "0 0 0\n1 0 0\n0 1 0\n" * 2 + "3 0 1 2\n", ["header line 7", "second element 'vertex'"]),
    "both_face_lists.ply": (PLY_HEAD.replace("vertex_indices\n",
                                            "vertex_indices\nproperty list uchar int vertex_index\n")
                            .format(nv=4, nf=1) + SQ + "3 0 1 2 3 5 5 5\n",
                            ["both 'vertex_indices' and 'vertex_index'"]),
    # --- PLY, binary
    "bin_len_ffffffff.ply": (ply_bin(3, 1, BIN_V + np.array([0xffffffff, 0, 1, 2], "<u4").tobytes())
                             .replace(b"list uchar int", b"list uint int"), ["truncated", "face", "entry 0 of 1"]),
    "bin_len_7fffffff.ply": (ply_bin(3, 1, BIN_V + np.array([0x7fffffff, 0, 1, 2], "<i4").tobytes())
                             .replace(b"list uchar int", b"list int uchar"), ["truncated", "face", "entry 0 of 1"]),
    "bin_len_huge_records.ply": (ply_bin(3, 1, BIN_V + np.array([0xffffffff, 0, 1, 2], "<u4").tobytes() + b"\x00")
                                 .replace(b"list uchar int vertex_indices", b"list uint int vertex_indices\n"
                                          b"property uchar flags"), ["truncated", "face"]),
    "bin_faces_cut.ply": (ply_bin(3, 2, BIN_V + BIN_F + BIN_F[:7]), ["truncated", "face", "entry 1 of 2"]),
    "bin_vertices_cut.ply": (ply_bin(3, 1, BIN_V[:30]), ["truncated", "vertex", "entry 2 of 3"]),
    "bin_trailing.ply": (ply_bin(3, 1, BIN_V + BIN_F + b"\x00\x00"), ["2 bytes of data after the last"]),
    "bin_list_overrun.ply": (ply_bin(3, 1, BIN_V + bytes([200]) + bytes(12)), ["truncated", "face"]),
    "bin_count_huge.ply": (ply_bin(10**15, 1, BIN_V), ["truncated", "vertex"]),
    "bin_big_endian_oob.ply": (ply_bin(3, 1, np.zeros((3, 3), ">f4").tobytes() + bytes([3])
                                       + np.array([0, 1, 3], ">i4").tobytes(), "big"),
                               ["refers to vertex 3"]),
    # --- gzip and names
    "notgz.obj.gz": ("v 0 0 0\n", ["corrupt gzip"]),
    "cut.ply.gz": (gzip.compress(ply(4, 1, SQ + "3 0 1 2\n").encode())[:-9], ["truncated gzip"]),
    "garbage_after_magic.obj.gz": (b"\x1f\x8b\x08\x00" + bytes(range(256)) * 4, ["gzip"]),
    "mesh.stl": ("solid\n", ["unknown mesh format"]),
    "mesh.obj.zip": ("", ["unknown mesh format"]),
    "noext": ("v 0 0 0\n", ["unknown mesh format"]),
}


@pytest.mark.parametrize("name", sorted(MESH_CASES))
def test_mesh_table(tmp_path, name):
    data, parts = MESH_CASES[name]
    expect_scene_error(write(tmp_path, name, data), *parts)


def test_error_types_are_user_errors():
    for cls in (SceneError, CameraError, LimitError):
        assert issubclass(cls, UserError) and issubclass(cls, ValueError)


def test_decompression_cap(tmp_path, monkeypatch):
    """A small gzip file expanding past the cap stops with the limit and how to raise it."""
    p = write(tmp_path, "bomb.obj.gz", gzip.compress(b"\n" * (3 << 20), 9))   # 3 MB of blank lines
    monkeypatch.setenv(MAX_MESH_ENV, "2")
    expect_scene_error(p, "more than 2 MB", "after decompression", MAX_MESH_ENV)
    monkeypatch.setenv(MAX_MESH_ENV, "4")
    expect_scene_error(p, "empty file")                        # under the cap: read to the end
    monkeypatch.setenv(MAX_MESH_ENV, "zero")
    with pytest.raises(LimitError, match="whole number of megabytes"):
        load_mesh(p)
    monkeypatch.delenv(MAX_MESH_ENV)
    with pytest.raises(SceneError, match="more than 1000 bytes"):
        load_mesh(p, max_bytes=1000)


@pytest.mark.parametrize("form", ["obj", "ply", "ply_bin", "ply_records"])
def test_triangle_limit_counted_while_parsing(tmp_path, monkeypatch, form):
    """Fan triangles are counted as the file is read: the polygon that takes the count past
    MAX_TRIANGLES is named and nothing after it is read (a broken face follows that would be
    the error otherwise)."""
    monkeypatch.setattr(trisect.mesh, "MAX_TRIANGLES", 1000)
    monkeypatch.setattr(obj, "CHUNK_BYTES", 64)
    faces = [[0, 1, 2], [0, 1, 2] * 200, [0, 1, 2] * 1000]   # 1 + 598 + 2998 triangles
    if form == "obj":
        name, data = "m.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n" + "".join(
            "f " + " ".join(str(i + 1) for i in f) + "\n" for f in faces) + "f 1 2 x\n"
    elif form == "ply":
        name, data = "m.ply", ply(3, len(faces) + 1, "0 0 0\n1 0 0\n0 1 0\n" + "".join(
            f"{len(f)} " + " ".join(map(str, f)) + "\n" for f in faces) + "3 0 1 x\n")
        data = data.replace("list uchar", "list ushort")      # lengths up to 3000
    else:
        flags = b"\x07" if form == "ply_records" else b""
        body = b"".join(np.array([len(f)], "<u2").tobytes() + np.array(f, "<i4").tobytes() + flags for f in faces)
        name, data = "m.ply", ply_bin(3, len(faces) + 1, BIN_V + body + b"\xff" * 9).replace(
            b"list uchar int vertex_indices\n",
            b"list ushort int vertex_indices\n" + (b"property uchar flags\n" if flags else b""))
    msg = expect_scene_error(write(tmp_path, name, data), "more than 1000 triangles",
                             "the BVH format holds at most 1000")
    assert {"obj": "line 6", "ply": "line 15"}.get(form, "face 2") in msg, msg


def test_triangle_limit_exact(tmp_path, monkeypatch):
    monkeypatch.setattr(trisect.mesh, "MAX_TRIANGLES", 4)
    quad = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\nf 1 2 3\nf 1 3 4\n"
    assert len(load_mesh(write(tmp_path, "a.obj", quad)).faces) == 4
    expect_scene_error(write(tmp_path, "b.obj", quad + "f 2 3 4\n"), "line 8", "more than 4 triangles")
    faces = SQ + "4 0 1 2 3\n3 0 1 2\n3 0 2 3\n"
    assert len(load_mesh(write(tmp_path, "a.ply", ply(4, 3, faces))).faces) == 4
    expect_scene_error(write(tmp_path, "b.ply", ply(4, 4, faces + "3 1 2 3\n")), "line 17", "more than 4")


def test_binary_garbage_gives_no_warning(tmp_path):
    """Signalling NaNs and random bytes in a binary PLY: an error line, no numpy RuntimeWarning
    printed before it."""
    snan = np.array([0x7f800001, 0, 0, 0, 0, 0, 0, 0, 0], "<u4").tobytes()
    rng = np.random.default_rng(3)
    print("seed 3")
    bodies = [snan + BIN_F] + [rng.bytes(36 + 13) for _ in range(200)]
    head = PLY_HEAD.replace("float", "double").replace("ascii", "binary_little_endian")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for k, body in enumerate(bodies):
            p = write(tmp_path, f"g{k}.ply", ply_bin(3, 1, body) if k == 0 else
                      head.format(nv=1, nf=1).encode() + body)
            try:
                assert_valid_mesh(load_mesh(p))
            except SceneError as exc:
                assert p in str(exc)
    expect_scene_error(write(tmp_path, "snan.ply", ply_bin(3, 1, snan + BIN_F)), "vertex 0", "non-finite")


PEAK_RSS = textwrap.dedent("""
    import resource, sys
    from trisect import load_mesh, SceneError
    base = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    try:
        m = load_mesh(sys.argv[1])
        result = len(m.faces)
    except SceneError as exc:
        result = str(exc)
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    print(json.dumps({"base_mb": base / 1024, "peak_mb": peak / 1024, "result": result}))
""").replace("import resource, sys", "import json, resource, sys")


def peak_rss(path) -> dict:
    r = subprocess.run([sys.executable, "-c", PEAK_RSS, str(path)], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout)


def test_memory_blank_lines_gz(tmp_path):
    """The issue's case: a 200 KB .obj.gz of blank lines (200 MB of text) took 9.6 GB of
    memory; now the OBJ is streamed in 1 MB chunks and the peak growth stays a few MB."""
    p = write(tmp_path, "blank.obj.gz", gzip.compress(b"\n" * (200 << 20), 9))
    assert (tmp_path / "blank.obj.gz").stat().st_size < 250_000
    r = peak_rss(p)
    print(f"blank lines: peak {r['peak_mb']:.0f} MB, {r['peak_mb'] - r['base_mb']:.0f} MB above the import")
    assert "empty file" in r["result"]
    assert r["peak_mb"] - r["base_mb"] < 64


def test_memory_proportional_to_mesh(tmp_path):
    """A real OBJ of 400k triangles: the peak growth is a small multiple of the mesh's own
    arrays (12 B per vertex and per triangle), however many comment and blank lines it has."""
    n = 200_000
    rng = np.random.default_rng(7)
    print("seed 7")
    v = rng.random((n + 2, 3)).astype(np.float32)
    lines = ["# a mesh with noise between the statements", ""]
    lines += [f"v {a:.6f} {b:.6f} {c:.6f}" for a, b, c in v]
    idx = np.arange(n)
    lines += [f"f {i + 1} {i + 2} {i + 3}\n\n# c\nf {i + 1}/1 {i + 3}/1 {i + 2}/1" for i in idx]
    text = "\n".join(lines) + "\n" + "\n" * (64 << 20)        # and 64 MB of blank lines at the end
    p = write(tmp_path, "mesh.obj.gz", gzip.compress(text.encode(), 6))
    r = peak_rss(p)
    mesh_mb = (len(v) * 12 + 2 * n * 12) / 2**20
    growth = r["peak_mb"] - r["base_mb"]
    print(f"400k triangles ({mesh_mb:.1f} MB of arrays): peak growth {growth:.0f} MB")
    assert r["result"] == 2 * n
    assert growth < 40 + 10 * mesh_mb


# ---- property-based: files ---------------------------------------------------------------

def assert_valid_mesh(m):
    assert m.vertices.dtype == np.float32 and m.vertices.ndim == 2 and m.vertices.shape[1] == 3
    assert m.faces.dtype == np.uint32 and m.faces.ndim == 2 and m.faces.shape[1] == 3
    assert len(m.faces) > 0 and int(m.faces.max()) < len(m.vertices)
    assert np.isfinite(m.vertices).all()


@SETTINGS
@given(data=st.binary(max_size=600), name=st.sampled_from(["a.obj", "a.ply", "a.obj.gz", "a.ply.gz"]))
def test_random_bytes_never_crash(tmp_path, data, name):
    p = write(tmp_path, name, data)
    try:
        assert_valid_mesh(load_mesh(p))
    except SceneError as exc:
        assert p in str(exc)


def _ply_variants():
    v = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], np.float32)
    body_a = "".join(f"{a} {b} {c}\n" for a, b, c in v) + "3 0 1 2\n4 0 1 2 3\n"
    body_b = v.astype("<f4").tobytes() + bytes([3]) + np.array([0, 1, 2], "<i4").tobytes() \
        + bytes([4]) + np.array([0, 1, 2, 3], "<i4").tobytes()
    return [ply(4, 2, body_a).encode(), ply_bin(4, 2, body_b)]


@SETTINGS
@given(which=st.integers(0, 1), cut=st.one_of(st.just(0), st.integers(1, 400)),
       flips=st.one_of(st.just([]), st.lists(st.tuples(st.integers(0, 400), st.integers(0, 255)), max_size=3)))
def test_mutated_ply_exact_or_error(tmp_path, which, cut, flips):
    """A valid PLY (a triangle and a quad), cut short and/or with bytes changed: either exactly
    the original mesh (the change did not matter) or a SceneError, never a silently different
    number of faces."""
    good = _ply_variants()[which]
    data = bytearray(good[:len(good) - cut] if cut else good)
    for pos, val in flips:
        if pos < len(data):
            data[pos] = val
    p = write(tmp_path, "m.ply", bytes(data))
    try:
        m = load_mesh(p)
    except SceneError as exc:
        event("SceneError")
        assert p in str(exc)
        return
    event("loaded")
    assert_valid_mesh(m)
    if cut and not flips:
        # only whitespace may be cut from an ASCII file without an error
        assert which == 0 and not good[len(good) - cut:].strip()
    if not flips:
        assert len(m.faces) == 3


# OBJ statements, and a reference reading of them in plain Python to compare against
NUM = st.one_of(st.integers(-1000, 1000).map(str),
                st.floats(-1e6, 1e6, allow_nan=False).map(repr),
                st.sampled_from(["1e-40", "-0.0", "+2.5", "1E3", ".5", "5."]))
OTHER = st.one_of(
    st.tuples(st.sampled_from(["g", "o", "usemtl"]), st.sampled_from(["a", "b", "c d"])),
    st.tuples(st.sampled_from(["#", "vt", "vn", "s", "l", ""]), st.just("1 2")),
)
CORNER_FORM = st.sampled_from(["", "/1", "//2", "/1/2"])


@st.composite
def obj_statements(draw):
    """Mostly valid OBJ: vertices first, then faces (with 1-based and negative indices, now and
    then an invalid one), vertices, groups and ignored statements mixed."""
    nv = draw(st.integers(0, 8))
    stmts = [("v", draw(st.lists(NUM, min_size=3, max_size=4))) for _ in range(nv)]
    for _ in range(draw(st.integers(0, 30))):
        kind = draw(st.sampled_from(["v", "f", "f", "f", "other"]))
        if kind == "v":
            stmts.append(("v", draw(st.lists(NUM, min_size=3, max_size=4))))
            nv += 1
        elif kind == "f":
            index = st.one_of(st.integers(1, max(nv, 1)), st.integers(-max(nv, 1), -1)) if draw(
                st.integers(0, 9)) else st.integers(-nv - 2, nv + 2)
            stmts.append(("f", draw(st.lists(st.tuples(index, CORNER_FORM), min_size=3, max_size=6))))
        else:
            stmts.append(draw(OTHER))
    return stmts


def reference_obj(stmts):
    """(vertices, faces, group names per triangle) or None where the reader must fail."""
    verts, faces, names = [], [], []
    last = {0: None, 1: None}
    tri_keys = []
    for kind, rest in stmts:
        if kind == "v":
            verts.append([float(x) for x in rest[:3]])
        elif kind == "f":
            idx = []
            for i, _ in rest:
                if i == 0:
                    return None
                k = i - 1 if i > 0 else len(verts) + i
                if k < 0:
                    return None
                idx.append(k)
            for j in range(1, len(idx) - 1):
                faces.append([idx[0], idx[j], idx[j + 1]])
                tri_keys.append((last[0], last[1]))
        elif kind in ("g", "o", "usemtl"):
            name = f"{kind} {rest}"
            if name not in names:
                names.append(name)
            last[1 if kind == "usemtl" else 0] = names.index(name)
    if not faces or max(max(f) for f in faces) >= len(verts):
        return None
    return np.array(verts, dtype=np.float64).astype(np.float32), np.array(faces), tri_keys, names


def render_obj(stmts, crlf, indent):
    out = []
    for kind, rest in stmts:
        if kind == "v":
            body = " ".join(rest)
        elif kind == "f":
            body = " ".join(f"{i}{tail}" for i, tail in rest)
        else:
            body = rest
        out.append(f"{indent}{kind} {body}" if kind else f"{indent}")
    return ("\r\n" if crlf else "\n").join(out) + "\n"


@SETTINGS
@given(stmts=obj_statements(), crlf=st.booleans(), indent=st.sampled_from(["", " ", "\t"]),
       chunk=st.sampled_from([16, 64, 1 << 20]))
def test_obj_matches_reference_reading(tmp_path, monkeypatch, stmts, crlf, indent, chunk):
    """Generated OBJ text, read in chunks as small as 16 bytes: the streamed reader gives
    exactly the plain line-by-line reading, or a SceneError exactly where that reading fails."""
    monkeypatch.setattr(obj, "CHUNK_BYTES", chunk)
    p = write(tmp_path, "g.obj", render_obj(stmts, crlf, indent))
    ref = reference_obj(stmts)
    event("invalid OBJ" if ref is None else "valid OBJ")   # --hypothesis-show-statistics
    if ref is None:
        with pytest.raises(SceneError):
            load_mesh(p)
        return
    m = load_mesh(p)
    v, f, tri_keys, names = ref
    np.testing.assert_array_equal(m.vertices, v)
    np.testing.assert_array_equal(m.faces, f)
    if names:
        col = 0 if any(k[0] is not None for k in tri_keys) else 1
        want = [names[k[col]] if k[col] is not None else "(no group)" for k in tri_keys]
        assert [m.group_names[g] for g in m.groups] == want
    else:
        assert m.groups is None


# ---- property-based: Scene and Camera ---------------------------------------------------

FLOATS = st.floats(allow_nan=True, allow_infinity=True, width=64)
ARRAY_LIKE = st.one_of(
    st.lists(st.lists(FLOATS, min_size=0, max_size=4), max_size=5),
    st.lists(st.lists(st.integers(-2**64, 2**64), min_size=3, max_size=3), max_size=5),
    st.sampled_from([None, "abc", 3, [], [[]], {"a": 1}, np.zeros((2, 3), complex), np.zeros((2, 3, 1)),
                     np.array([[True, False, True]]), np.zeros((3, 3), "U1")]),
)


@SETTINGS
@given(verts=ARRAY_LIKE, faces=ARRAY_LIKE)
def test_scene_construction_never_crashes(verts, faces):
    try:
        s = Scene(verts, faces)
    except SceneError as exc:
        assert str(exc) and "\n" not in str(exc)
        return
    assert s.num_triangles == len(s.faces) and s.faces.max() < len(s.vertices)
    assert np.isfinite(s.vertices).all()


@pytest.mark.parametrize("scale, error", [(1e13, "overflow"), (3e38, "overflow"), (1e-8, "underflow"),
                                          (1e-40, "underflow"), (1e12, None), (1e-7, None), (0, None)])
def test_scene_coordinate_range(scale, error):
    """Coordinates where the binary32 hit test's products overflow (hits silently lost: 0 hits
    at 1e13) or underflow are refused, saying the range and to rescale; the range's ends work."""
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]]) * scale
    if error:
        with pytest.raises(SceneError, match=f"working range.*1e-07 to 1e\\+12.*{error}.*rescale the scene"):
            Scene(v, [[0, 1, 2]])
        return
    s = Scene(v, [[0, 1, 2]])
    assert s.degenerate_triangles == (1 if scale == 0 else 0)
    if scale:
        eye = (0.25 * scale, 0.25 * scale, 0.5 * scale)
        frame = s.render(Camera(eye, (0.25 * scale, 0.25 * scale, 0), (0, 1, 0), 30), 8, 8)
        assert frame.hit.all()
        h = s.intersect([eye], [[0, 0, -1]])
        assert h.hit[0] and np.isclose(h.t[0], 0.5 * scale, rtol=1e-6)


def test_eye_and_origins_range(capsys, tmp_path):
    s = Scene(np.eye(3), [[0, 1, 2]])
    # the eye is checked where a camera is made, so for every renderer (render, sim, rtl frame)
    with pytest.raises(CameraError, match="camera eye.*working range.*1e\\+13.*move the camera closer"):
        Camera((2e13, 0, 0), (0, 0, 0), (0, 0, 1))
    assert cli.main(["render", "--eye", "2e13,0,0", "--target", "0,0,0", "--width", "4", "--height", "4",
                     "-o", "never-written.png"]) == 2
    assert "working range" in capsys.readouterr().err
    for o in ([2e13, 0, 0], [np.inf, 0, 0]):
        with pytest.raises(SceneError, match="origins.*working range"):
            s.intersect([[0.2, 0.2, 1], o], [[0, 0, -1], [1, 0, 0]])
    assert not s.intersect([[np.nan, 0, 0]], [[1, 0, 0]]).hit[0]      # NaN: never hits, as before
    # the largest scene, seen from the farthest eye, and framed by the automatic camera, still hits
    big = Scene(np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]]) * 1e12, [[0, 1, 2]])
    far = big.intersect([[2.5e11, 2.5e11, 1e13]], [[0, 0, -1]])
    assert far.hit[0] and np.isclose(far.t[0], 1e13, rtol=1e-6)
    mesh = write(tmp_path, "huge.obj", "v 0 0 0\nv 9e11 0 0\nv 0 9e11 0\nf 1 2 3\n")
    assert cli.main(["render", mesh, "--width", "16", "--height", "12", "-o", str(tmp_path / "huge.png"),
                     "--stats", str(tmp_path / "huge.json")]) == 0
    assert json.loads((tmp_path / "huge.json").read_text())["hits"] > 0


def test_degenerate_count_as_the_hardware_sees_it(tmp_path):
    """Subnormal coordinates read as zero in the units: a triangle of them is degenerate
    (it used to be counted as not, the float64 area being 5e-81)."""
    v = [[0, 0, 0], [1e-40, 0, 0], [0, 1e-40, 0], [1, 0, 0], [0, 1, 0]]
    s = Scene(v, [[0, 1, 2], [0, 3, 4], [1, 3, 4]])
    assert s.degenerate_triangles == 1
    p = write(tmp_path, "big.obj", "v 0 0 0\nv 1e13 0 0\nv 0 1e13 0\nf 1 2 3\n")
    with pytest.raises(SceneError, match="big.obj: .*working range"):
        Scene.load(p)


@SETTINGS
@given(n=st.integers(1, 30), data=st.data())
def test_scene_owns_its_arrays(n, data):
    # one unit vertex keeps the scene in the coordinate range whatever tiny values are drawn
    v = np.array(data.draw(st.lists(st.lists(st.floats(-1e3, 1e3, width=32), min_size=3, max_size=3),
                                    min_size=2, max_size=29)) + [[1, 1, 1]], np.float32)
    f = np.array(data.draw(st.lists(st.lists(st.integers(0, len(v) - 1), min_size=3, max_size=3),
                                    min_size=1, max_size=n)), np.uint32)
    s = Scene(v, f)
    v_before, f_before = v.copy(), f.copy()
    v += 1
    f[:] = 0
    np.testing.assert_array_equal(s.vertices, v_before)
    np.testing.assert_array_equal(s.faces, f_before)
    assert v.flags.writeable and f.flags.writeable


VEC = st.one_of(st.tuples(FLOATS, FLOATS, FLOATS), st.lists(FLOATS, max_size=4),
                st.sampled_from([None, "1,2,3", (1, "x", 2)]))


@SETTINGS
@given(eye=VEC, target=VEC, up=VEC, vfov=st.one_of(FLOATS, st.sampled_from(["wide", None, 0, 180])))
def test_camera_never_crashes(eye, target, up, vfov):
    try:
        cam = Camera(eye, target, up, vfov)
    except CameraError as exc:
        assert str(exc) and "\n" not in str(exc)
        return
    assert all(math.isfinite(x) for x in cam.eye + cam.target + cam.up) and 0 < cam.vfov < 180
    o, d = cam.rays(3, 2)
    assert o.shape == d.shape == (6, 3)
    assert not np.isnan(d).any()


@pytest.mark.parametrize("width, height", [(0, 1), (1, 0), (-5, 5), (16385, 1), (1.5, 2), ("a", 2), (None, 2)])
def test_bad_image_sizes(width, height):
    cam = Camera((0, 0, 5), (0, 0, 0))
    with pytest.raises(LimitError):
        cam.rays(width, height)
    s = Scene(np.eye(3), [[0, 1, 2]])
    with pytest.raises(LimitError):
        s.render(cam, width, height)


# ---- `trisect render` arguments ----------------------------------------------------------

RENDER_ARGS = [
    ["--width", "abc"], ["--width", "-1"], ["--height", "0"], ["--height", "1e9"],
    ["--width", "16384", "--height", "16384"], ["--threads", "-2"], ["--threads", "x"],
    ["--eye", "nan,0,0"], ["--eye", "inf,0,0"], ["--target", "1,2"], ["--up", "0,0,0"],
    ["--up", "0,0,1", "--eye", "0,0,5", "--target", "0,0,0"], ["--vfov", "0"], ["--vfov", "nan"],
    ["--vfov", "-30"], ["--vfov", "1e400"], ["nosuch"], ["nosuch.obj"], ["--camera", "x"],
    ["a/b/c.ply.gz"], ["--camera", "main", "x.obj"], ["--bogus"],
]


@pytest.mark.parametrize("args", RENDER_ARGS, ids=lambda a: " ".join(a))
def test_render_arguments_exit_2(tmp_path, monkeypatch, capsys, args):
    monkeypatch.chdir(tmp_path)
    try:
        code = cli.main(["render", "--no-progress", *args])
    except SystemExit as exc:          # argparse rejects its own value types by exiting
        code = exc.code
    err = capsys.readouterr().err
    assert code == cli.EXIT_USAGE, err
    assert "Traceback" not in err and err.strip()
    assert not list(tmp_path.iterdir())


@SETTINGS
@given(args=st.lists(st.sampled_from(["--width", "--height", "--eye", "--vfov", "--threads", "--camera",
                                      "0", "-1", "7", "nan", "1,2,3", "0,0,0", "x", "1e9", "main"]),
                     max_size=5))
def test_random_render_arguments(tmp_path, monkeypatch, capsys, args):
    """Random argument soups after a one-triangle mesh: exit 0 (a tiny render) or 2 with a
    message, never a traceback."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "tri.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    argv = ["render", "--no-progress", "--width", "4", "--height", "4", "tri.obj", *args]
    try:
        code = cli.main(argv)
    except SystemExit as exc:
        code = exc.code
    err = capsys.readouterr().err
    assert code in (0, cli.EXIT_USAGE), (argv, err)
    assert "Traceback" not in err
    if code == cli.EXIT_USAGE:
        assert err.strip()
