"""Mesh loading: good files in every supported form (small files generated in tmp_path);
missing paths. Bad file contents: tests/test_hostile_inputs.py."""
from __future__ import annotations

import gzip

import numpy as np
import pytest

from trisect import obj
from trisect.scene import SceneError, load_mesh

TRI_OBJ = """# two triangles sharing an edge
v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0
f 1 2 3
f 1 3 4
"""


def write(tmp_path, name, data):
    p = tmp_path / name
    p.write_bytes(data.encode() if isinstance(data, str) else data)
    return p


def test_obj_basic(tmp_path):
    m = load_mesh(write(tmp_path, "a.obj", TRI_OBJ))
    assert m.vertices.dtype == np.float32 and m.vertices.shape == (4, 3)
    assert m.faces.dtype == np.uint32
    np.testing.assert_array_equal(m.faces, [[0, 1, 2], [0, 2, 3]])
    assert m.groups is None


def test_obj_gz_equals_plain(tmp_path):
    a = load_mesh(write(tmp_path, "a.obj", TRI_OBJ))
    b = load_mesh(write(tmp_path, "a.obj.gz", gzip.compress(TRI_OBJ.encode())))
    np.testing.assert_array_equal(a.vertices, b.vertices)
    np.testing.assert_array_equal(a.faces, b.faces)


def test_obj_slash_forms_negative_indices_and_polygons(tmp_path):
    text = """v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0
vt 0 0
vn 0 0 1
g quad
f 1/1/1 2/1/1 3/1/1 4/1/1
g tri
f -4//1 -3//1 -1//1
usemtl ignored_when_groups_exist
v 5 5 5
f -1 1 2
"""
    m = load_mesh(write(tmp_path, "p.obj", text))
    # the quad is fan-triangulated (0,1,2), (0,2,3); negatives count back from the vertices so far
    np.testing.assert_array_equal(m.faces, [[0, 1, 2], [0, 2, 3], [0, 1, 3], [4, 0, 1]])
    assert m.polygons_triangulated == 1
    assert m.group_names == ["g quad", "g tri"]
    np.testing.assert_array_equal(m.groups, [0, 0, 1, 1])


def test_obj_materials_used_when_no_groups(tmp_path):
    text = TRI_OBJ.replace("f 1 2 3", "usemtl red\nf 1 2 3").replace("f 1 3 4", "usemtl blue\nf 1 3 4")
    m = load_mesh(write(tmp_path, "m.obj", text))
    np.testing.assert_array_equal(m.groups, [0, 1])


def ply_ascii(verts, faces):
    head = (f"ply\nformat ascii 1.0\nelement vertex {len(verts)}\nproperty float x\n"
            f"property float y\nproperty float z\nelement face {len(faces)}\n"
            "property list uchar int vertex_indices\nend_header\n")
    body = "".join(" ".join(str(c) for c in v) + "\n" for v in verts)
    body += "".join(f"{len(f)} " + " ".join(str(i) for i in f) + "\n" for f in faces)
    return head + body


def ply_binary(verts, faces):
    head = (f"ply\nformat binary_little_endian 1.0\nelement vertex {len(verts)}\nproperty float x\n"
            f"property float y\nproperty float z\nelement face {len(faces)}\n"
            "property list uchar int vertex_indices\nend_header\n").encode()
    body = np.asarray(verts, dtype="<f4").tobytes()
    for f in faces:
        body += bytes([len(f)]) + np.asarray(f, dtype="<i4").tobytes()
    return head + body


SQ_V = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0)]
SQ_F = [(0, 1, 2), (0, 2, 3)]


@pytest.mark.parametrize("binary", [False, True])
@pytest.mark.parametrize("gz", [False, True])
def test_ply(tmp_path, binary, gz):
    data = ply_binary(SQ_V, SQ_F) if binary else ply_ascii(SQ_V, SQ_F).encode()
    name = "s.ply"
    if gz:
        data, name = gzip.compress(data), "s.ply.gz"
    m = load_mesh(write(tmp_path, name, data))
    np.testing.assert_array_equal(m.vertices, np.asarray(SQ_V, dtype=np.float32))
    np.testing.assert_array_equal(m.faces, SQ_F)  # file order kept (process=False)


def test_degenerate_triangles_kept(tmp_path):
    text = TRI_OBJ + "f 1 1 2\nf 1 2 2\n"  # zero-area triangles: kept in the mesh
    m = load_mesh(write(tmp_path, "d.obj", text))
    assert len(m.faces) == 4


# ---- bad input: the table of hostile mesh files is tests/test_hostile_inputs.py MESH_CASES


def test_missing_file_and_directory(tmp_path):
    with pytest.raises(SceneError, match="file not found"):
        load_mesh(tmp_path / "nope.obj")
    d = tmp_path / "dir.obj"
    d.mkdir()
    with pytest.raises(SceneError, match="is a directory"):
        load_mesh(d)


def test_obj_whitespace_variants_and_extra_numbers(tmp_path):
    text = ("  v 0 0 0 1\r\nv\t1 0 0 0.5 0.5 0.5\r\n v 1 1 0\r\n\r\nf  1 2 3 \r\n"
            "  f 1/1 3/1 2/1\r\nvt 0 0\r\ns off\r\nl 1 2\r\n")
    m = load_mesh(write(tmp_path, "w.obj", text))
    np.testing.assert_array_equal(m.vertices, [[0, 0, 0], [1, 0, 0], [1, 1, 0]])
    np.testing.assert_array_equal(m.faces, [[0, 1, 2], [0, 2, 1]])


def test_obj_matches_trimesh_on_shared_data():
    """Our OBJ parser reads the same vertices and faces as trimesh on a file without groups."""
    import trimesh

    from trisect import manifest

    p = manifest.data_dir() / "sibenik_mcguire_75k.obj.gz"
    if not p.exists():
        pytest.skip(f"mesh data missing: {p}")
    ours = load_mesh(p)
    with gzip.open(p, "rb") as fh:
        ref = trimesh.load(fh, file_type="obj", process=False, maintain_order=True, force="mesh")
    np.testing.assert_array_equal(ours.vertices, np.asarray(ref.vertices, dtype=np.float32))
    np.testing.assert_array_equal(ours.faces, np.asarray(ref.faces))


def test_ply_polygons_keep_file_order(tmp_path):
    """Mixed triangles and quads: fan-triangulated in file order (trimesh alone would move the
    triangles first)."""
    verts = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0), (2, 2, 0)]
    m = load_mesh(write(tmp_path, "q.ply", ply_ascii(verts, [(0, 1, 2, 3), (1, 4, 2)])))
    np.testing.assert_array_equal(m.faces, [[0, 1, 2], [0, 2, 3], [1, 4, 2]])
    assert m.polygons_triangulated == 1
    m = load_mesh(write(tmp_path, "qb.ply", ply_binary(verts, [(0, 1, 2, 3), (1, 4, 2, 3)])))
    np.testing.assert_array_equal(m.faces, [[0, 1, 2], [0, 2, 3], [1, 4, 2], [1, 2, 3]])
    assert m.polygons_triangulated == 2


@pytest.mark.parametrize("chunk", [5, 7, 1 << 20])
def test_obj_bom_and_line_endings(tmp_path, monkeypatch, chunk):
    """LF, CR LF, a lone CR (old Mac OS) and mixtures end lines alike, also when a CR LF is
    split between two reads; a UTF-8 byte order mark is skipped (it used to hide the first
    vertex). Errors keep their line numbers."""
    monkeypatch.setattr(obj, "CHUNK_BYTES", chunk)
    ref = load_mesh(write(tmp_path, "ref.obj", TRI_OBJ))
    lines = TRI_OBJ.split("\n")
    variants = {"crlf": "\r\n".join(lines), "cr": "\r".join(lines), "bom": "\ufeff" + TRI_OBJ,
                "bom_cr_no_final": "\ufeff" + "\r".join(lines).rstrip("\r"),
                "mixed": "".join(ln + ("\r", "\n", "\r\n")[k % 3] for k, ln in enumerate(lines))}
    for name, text in variants.items():
        m = load_mesh(write(tmp_path, f"{name}.obj", text))
        np.testing.assert_array_equal(m.vertices, ref.vertices)
        np.testing.assert_array_equal(m.faces, ref.faces)
    bad = "\ufeffv 0 0 0\rv 1 0 0\r\n\rv 0 1 0\rf 1 2 4\r"
    with pytest.raises(SceneError, match="line 5: face 1 refers to vertex 4"):
        load_mesh(write(tmp_path, "bad.obj", bad))


def test_numbers_that_look_hostile_but_are_valid(tmp_path):
    """Leading zeros (thousands of them: numpy and int() refuse over 4300 digits), signs,
    exponents and '5.' / '.5' forms are plain decimal numbers and load as such."""
    zeros = "0" * 5000
    text = f"v +0 -0. .5e0\nv 1E0 {zeros}0 0\nv 0 5.e-1 0\nf 1 2 {zeros}3\n"
    m = load_mesh(write(tmp_path, "z.obj", text))
    np.testing.assert_array_equal(m.vertices, [[0, 0, 0.5], [1, 0, 0], [0, 0.5, 0]])
    np.testing.assert_array_equal(m.faces, [[0, 1, 2]])
    m = load_mesh(write(tmp_path, "z.ply", ply_ascii([("+0", "-0.", ".5e0"), ("1E0", "0", "0"), ("0", "5.e-1", "0")],
                                                      [("0", "+1", "0002")])))
    np.testing.assert_array_equal(m.vertices, [[0, 0, 0.5], [1, 0, 0], [0, 0.5, 0]])
    np.testing.assert_array_equal(m.faces, [[0, 1, 2]])
