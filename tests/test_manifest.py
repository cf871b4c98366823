"""The scene manifest: well-formed, one camera per scene, and (when ../shared is present) the
mesh files exist with the expected triangle counts and each paper scene's main camera fills
the frame."""
from __future__ import annotations

from importlib import resources

import pytest

from trisect import manifest
from trisect.bench import paper
from trisect.scene import Scene, SceneError

SIX = ("office", "conference", "bunny", "sponza", "sibenik", "dragon")


def test_manifest_lists_all_scenes():
    m = manifest.load_manifest()
    assert set(SIX) | {"default"} == set(m)
    for name, e in m.items():
        assert e.cameras, name
        cam = e.camera()
        assert 10 < cam.vfov < 120
        assert e.triangles > 0


@pytest.mark.parametrize("name", SIX)
def test_mesh_files_match_manifest(name):
    e = manifest.get_scene(name)
    if not e.path.exists():
        pytest.skip(f"mesh data missing: {e.path} (put ../shared beside the checkout or set TRISECT_DATA)")
    mesh = e.load()          # checks the triangle count itself
    assert len(mesh.faces) == e.triangles
    lo, hi = mesh.vertices.min(0), mesh.vertices.max(0)
    cam = e.camera()
    if name in ("office", "conference", "sponza", "sibenik"):   # interiors: the eye is inside
        assert all(lo[i] < cam.eye[i] < hi[i] for i in range(3)), (name, cam.eye, lo, hi)


# A reduced frame keeps the check fast; its coverage is within 0.001 of 512x384's (docs/scenes.md).
COVERAGE_SIZE = (128, 96)
MIN_COVERAGE = 0.5


@pytest.mark.parametrize("name", SIX)
def test_main_camera_fills_the_frame(name):
    """The paper's scenes fill the frame; a main camera that shows the object small would make
    its fps and MB/s a measure of the camera rather than of the scene (`trisect bench paper`)."""
    e = manifest.get_scene(name)
    if not e.path.exists():
        pytest.skip(f"mesh data missing: {e.path} (put ../shared beside the checkout or set TRISECT_DATA)")
    frame = Scene.from_mesh(e.load()).render(e.camera(), *COVERAGE_SIZE)
    assert paper.coverage(frame.hit) >= MIN_COVERAGE, (name, paper.coverage(frame.hit))


@pytest.mark.parametrize("name", ["bunny", "dragon"])
def test_earlier_object_cameras_kept(name):
    """The framing cameras that were `main` before the frame-filling ones stay as `wide`."""
    assert list(manifest.get_scene(name).cameras) == ["main", "wide"]


def test_missing_data_is_a_clear_error(tmp_path, monkeypatch):
    monkeypatch.setenv("TRISECT_DATA", str(tmp_path))
    with pytest.raises(SceneError, match="not found.*TRISECT_DATA"):
        manifest.get_scene("bunny").load()


def test_wrong_triangle_count(tmp_path, monkeypatch):
    (tmp_path / "bunny_stanford_bun_zipper_69k.ply.gz").write_bytes(b"")
    import gzip
    (tmp_path / "bunny_stanford_bun_zipper_69k.ply.gz").write_bytes(gzip.compress(
        b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
        b"property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
        b"0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"))
    monkeypatch.setenv("TRISECT_DATA", str(tmp_path))
    with pytest.raises(SceneError, match="has 1 triangles, the manifest expects 69451"):
        manifest.get_scene("bunny").load()


def test_unknown_scene_and_camera():
    with pytest.raises(SceneError, match="unknown scene 'nope'"):
        manifest.get_scene("nope")
    with pytest.raises(SceneError, match="no camera 'x'"):
        manifest.get_scene("default").camera("x")


def test_bad_manifest(tmp_path):
    p = tmp_path / "m.toml"
    p.write_text("[scenes.a]\nfile = 'x.obj'\n[scenes.a.cameras.c]\neye = [0, 0]\ntarget = [1, 1, 1]\nup = [0, 1, 0]\n")
    with pytest.raises(SceneError, match="'eye' must be a list of three numbers"):
        manifest.load_manifest(p)
    p.write_text("[scenes.a\n")
    with pytest.raises(SceneError, match="invalid TOML"):
        manifest.load_manifest(p)


def test_manifest_is_package_data():
    """The manifest ships inside the package (a wheel has it), read through importlib.resources."""
    res = resources.files("trisect").joinpath("data", "scenes.toml")
    assert res.is_file()
    with resources.as_file(res) as p:
        assert manifest.load_manifest(p).keys() == manifest.load_manifest().keys()


def test_bad_entries(tmp_path):
    p = tmp_path / "m.toml"
    cam = "[scenes.a.cameras.c]\neye = [0, 0, 1]\ntarget = [0, 0, 0]\nup = [0, 1, 0]\n"
    for entry, expect in [
        ("file = 'x.obj'\ntriangles = 'many'\n", "'triangles' must be a positive whole number"),
        ("file = 'x.obj'\ngenerator = 'trisect.default_scene'\ntriangles = 1\n", "exactly one of"),
        ("generator = 'os.system'\ntriangles = 1\n", "unknown generator"),
        ("file = 3\ntriangles = 1\n", "'file' must be a file name"),
    ]:
        p.write_text("[scenes.a]\n" + entry + cam)
        with pytest.raises(SceneError, match=expect):
            manifest.load_manifest(p)
    p.write_text("[scenes.a]\nfile = 'x.obj'\ntriangles = 1\n" + cam.replace("[0, 0, 0]", "[0, 0, 1]"))
    with pytest.raises(SceneError, match="coincide"):
        manifest.load_manifest(p)
