"""The Python API: trisect.Scene construction/validation and Scene.intersect against exact
cases and a float64 Moller-Trumbore reference."""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

import trisect
from trisect import Camera, Hits, LimitError, Scene, default_scene, manifest
from trisect.errors import UserError
from trisect.limits import MAX_FRAME_ENV

TRI_V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], dtype=np.float32)
TRI_F = np.array([[0, 1, 2]], dtype=np.uint32)


def mt64(o, d, v0, v1, v2):
    """float64 Moller-Trumbore: (t, u, v, det) for each ray against one triangle."""
    e1, e2 = v1 - v0, v2 - v0
    p = np.cross(d, e2)
    det = p @ e1
    tv = o - v0
    q = np.cross(tv, e1)
    with np.errstate(divide="ignore", invalid="ignore"):
        inv = 1.0 / det
        return (q @ e2) * inv, np.einsum("ij,ij->i", p, tv) * inv, np.einsum("ij,ij->i", q, d) * inv, det


def test_exact_hit():
    s = Scene(TRI_V, TRI_F)
    h = s.intersect([[0.25, 0.25, 2.0]], [[0, 0, -1]])
    assert isinstance(h, Hits) and isinstance(h, tuple)
    hit, t, u, v, tid = h                                 # unpacks like a tuple
    assert hit.tolist() == [True] and tid.tolist() == [0]
    assert t[0] == np.float32(2.0) and u[0] == np.float32(0.25) and v[0] == np.float32(0.25)
    assert hit.dtype == bool and t.dtype == np.float32 and tid.dtype == np.int64


def test_misses_and_interval():
    s = Scene(TRI_V, TRI_F)
    o = np.array([[0.25, 0.25, 2], [2, 2, 2], [0.25, 0.25, 2], [0.25, 0.25, 2], [0.25, 0.25, -1]], np.float32)
    d = np.array([[0, 0, -1], [0, 0, -1], [0, 0, 1], [1, 0, 0], [0, 0, -1]], np.float32)
    h = s.intersect(o, d)
    assert h.hit.tolist() == [True, False, False, False, False]
    assert h.triangle_id.tolist() == [0, -1, -1, -1, -1]
    assert np.isinf(h.t[1:]).all() and (h.u[1:] == 0).all()
    # [tmin, tmax): t = 2 is excluded by tmax = 2, included by tmin = 2
    assert not s.intersect(o[:1], d[:1], tmax=2.0).hit[0]
    assert s.intersect(o[:1], d[:1], tmin=2.0).hit[0]
    assert not s.intersect(o[:1], d[:1], tmin=2.5).hit[0]
    # per-ray arrays
    h = s.intersect(np.repeat(o[:1], 3, 0), np.repeat(d[:1], 3, 0), tmin=[0, 3, 0], tmax=[5, 5, 1])
    assert h.hit.tolist() == [True, False, False]


def test_closest_of_two_and_degenerate_never_hit():
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 0, 1], [0, 1, 1]], np.float32)
    f = np.array([[0, 1, 2], [3, 4, 5], [0, 0, 1], [3, 3, 3]])
    s = Scene(v, f)
    assert s.degenerate_triangles == 2
    h = s.intersect([[0.2, 0.2, 5.0], [0.2, 0.2, -5.0]], [[0, 0, -1], [0, 0, 1]])
    assert h.triangle_id.tolist() == [1, 0]
    assert h.t.tolist() == [4.0, 5.0]
    # rays along the degenerate triangles' lines still only hit real triangles
    h = s.intersect([[0.5, 0, 3], [0, 0, 3]], [[0, 0, -1], [0, 0, -1]])
    assert set(h.triangle_id.tolist()) <= {0, 1}


def test_dtype_conversion():
    s = Scene(TRI_V.astype(np.float64).tolist(), TRI_F.astype(np.int64))
    assert s.vertices.dtype == np.float32 and s.faces.dtype == np.uint32
    assert not s.vertices.flags.writeable
    h = s.intersect(np.array([[0.25, 0.25, 2]], np.float64), [[0, 0, -1]])
    assert h.hit[0]
    assert Scene(TRI_V, TRI_F.astype(np.float64)).num_triangles == 1  # integral floats accepted


@pytest.mark.parametrize("verts, faces, match", [
    (np.zeros((3, 2)), TRI_F, r"vertices: expected shape \(n, 3\)"),
    (np.zeros(9), TRI_F, r"vertices: expected shape"),
    (TRI_V, np.array([[0, 1]]), r"faces: expected shape \(n, 3\)"),
    (TRI_V, np.zeros((0, 3), np.uint32), "faces: empty"),
    (np.zeros((0, 3)), TRI_F, "vertices: empty"),
    (TRI_V, np.array([[0, 1, 3]]), "index 3 out of range"),
    (TRI_V, np.array([[0, 1, -1]]), "index -1 out of range"),
    (TRI_V, np.array([[0, 1, 1.5]]), "integer indices"),
    (np.array([[0, 0, 0], [1, np.nan, 0], [0, 1, 0]]), TRI_F, "vertex 1 is not finite"),
    (np.array([[0, 0, 0], [1e39, 0, 0], [0, 1, 0]]), TRI_F, "not finite in float32"),
    (np.array([["a", "b", "c"]] * 3), TRI_F, "numeric"),
    (TRI_V.astype(complex), TRI_F, "numeric"),
    (TRI_V, np.array([[0, 1, 1e30]]), "out of range"),
    (TRI_V, np.array([[0, 1, 2]], np.uint64) + np.uint64(2**40), "out of range"),
])
def test_scene_bad_input(verts, faces, match):
    with pytest.raises(ValueError, match=match):
        Scene(verts, faces)


def test_intersect_bad_input():
    s = Scene(TRI_V, TRI_F)
    with pytest.raises(ValueError, match="origins"):
        s.intersect(np.zeros((2, 2)), np.zeros((2, 3)))
    with pytest.raises(ValueError, match="same shape"):
        s.intersect(np.zeros((2, 3)), np.zeros((3, 3)))
    with pytest.raises(ValueError, match="tmax"):
        s.intersect(np.zeros((2, 3)), np.ones((2, 3)), tmax=[1, 2, 3])
    with pytest.raises(ValueError, match="tmin: contains NaN"):
        s.intersect(np.zeros((1, 3)), np.ones((1, 3)), tmin=np.nan)
    with pytest.raises(ValueError, match="threads"):
        s.intersect(np.zeros((1, 3)), np.ones((1, 3)), threads=-1)


def test_random_rays_against_float64_reference():
    """Random triangles soup and random rays: results agree with float64 MT except on rays
    within a relative 1e-5 of an edge, where the rounding may legitimately decide."""
    seed = 20260
    print(f"seed {seed}")
    rng = np.random.default_rng(seed)
    ntri, nray = 200, 4000
    centres = rng.uniform(-5, 5, (ntri, 1, 3))
    v = (centres + rng.normal(0, 0.8, (ntri, 3, 3))).reshape(-1, 3).astype(np.float32)
    f = np.arange(3 * ntri).reshape(-1, 3)
    s = Scene(v, f)
    o = rng.uniform(-8, 8, (nray, 3)).astype(np.float32)
    d = rng.normal(0, 1, (nray, 3)).astype(np.float32)
    h = s.intersect(o, d)
    o64, d64, v64 = o.astype(np.float64), d.astype(np.float64), v.astype(np.float64).reshape(-1, 3, 3)
    best_t = np.full(nray, np.inf)
    best_id = np.full(nray, -1)
    margin = np.full(nray, np.inf)  # how close the ray came to deciding differently
    for k in range(ntri):
        t, u, w, det = mt64(o64, d64, *v64[k])
        inside = (det != 0) & (u >= 0) & (w >= 0) & (u + w <= 1) & (t >= 0)
        near = np.minimum.reduce([np.abs(u), np.abs(w), np.abs(1 - u - w)])
        margin = np.where(np.isfinite(t) & (t > 0), np.minimum(margin, near), margin)
        better = inside & (t < best_t)
        best_t[better] = t[better]
        best_id[better] = k
    clear = margin > 1e-5
    assert clear.mean() > 0.99
    assert (h.hit == (best_id >= 0))[clear].all()
    assert (h.triangle_id == best_id)[clear].all()
    both = clear & h.hit
    assert both.sum() > 100, "the test needs hits to mean something"
    rel = np.abs(h.t[both] - best_t[both]) / best_t[both]
    assert rel.max() < 1e-4, rel.max()


def test_deterministic_and_thread_independent():
    rng = np.random.default_rng(7)
    print("seed 7")
    v = rng.uniform(-1, 1, (300, 3)).astype(np.float32)
    f = rng.integers(0, 300, (500, 3))
    o = rng.uniform(-2, 2, (2000, 3)).astype(np.float32)
    d = rng.normal(0, 1, (2000, 3)).astype(np.float32)
    a = Scene(v, f).intersect(o, d, threads=1)
    b = Scene(v, f).intersect(o, d, threads=2)
    for x, y in zip(a, b):
        np.testing.assert_array_equal(x, y)


def test_bounds_and_stats():
    s = Scene(TRI_V, TRI_F)
    lo, hi = s.bounds
    np.testing.assert_array_equal(lo, [0, 0, 0])
    np.testing.assert_array_equal(hi, [1, 1, 0])
    st = s.bvh_stats
    assert st["bvh_nodes"] >= 1 and st["index_bytes"] == 12 and st["vertex_bytes"] == 36
    img = s.memory_image()
    assert len(img["nodes"]) == st["node_bytes"]
    assert len(img["tri_indices"]) == 12 and len(img["vertices"]) == 36
    assert "Scene(" in repr(s)


def test_render_equals_intersect_of_camera_rays():
    """Scene.render traces exactly the rays Camera.rays describes (so the Embree cross-check
    can be given the same rays)."""

    scene = Scene.from_mesh(default_scene.build())
    cam = manifest.get_scene("default").camera()
    w, h = 64, 48
    fr = scene.render(cam, w, h)
    o, d = cam.rays(w, h)
    hits = scene.intersect(o, d)
    np.testing.assert_array_equal(fr.triangle_id.ravel(), hits.triangle_id)
    np.testing.assert_array_equal(fr.t.ravel().view(np.uint32), hits.t.view(np.uint32))
    np.testing.assert_array_equal(fr.u.ravel().view(np.uint32), hits.u.view(np.uint32))
    assert fr.hit.shape == (h, w) and 0.3 < fr.hit.mean() < 0.95


def test_render_bad_input():
    s = Scene(TRI_V, TRI_F)
    with pytest.raises(ValueError, match="camera"):
        s.render("not a camera")
    with pytest.raises(ValueError, match="out of range"):
        s.render(Camera((0, 0, 5), (0, 0, 0)), 0, 10)
    with pytest.raises(ValueError, match="parallel"):
        Camera((0, 0, 5), (0, 0, 0), up=(0, 0, 1))
    with pytest.raises(ValueError, match="coincide"):
        Camera((1, 1, 1), (1, 1, 1))
    with pytest.raises(ValueError, match="vfov"):
        Camera((0, 0, 5), (0, 0, 0), vfov=180)


def test_package_exports():
    assert trisect.Scene is Scene and issubclass(trisect.SceneError, ValueError)
    assert issubclass(trisect.SceneError, UserError) and issubclass(trisect.CameraError, UserError)


def test_library_does_not_import_the_cli():
    """The library layer (scene, mesh I/O, camera, shading, manifest, render, outputs) loads
    without the command line, the simulator front end, the hardware flows or the benchmarks."""
    code = ("import sys, trisect, trisect.render, trisect.shade, trisect.manifest, trisect.outputs, "
            "trisect.limits, trisect.default_scene; "
            "print(sorted(m for m in sys.modules if m.split('.')[:2] in "
            "[['trisect', 'cli'], ['trisect', 'sim'], ['trisect', 'hw'], ['trisect', 'bench']]))")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == "[]", r.stdout


def test_scene_copies_the_callers_arrays():
    """The scene owns copies: later writes to the caller's arrays change neither the scene's
    arrays nor its BVH, and the caller's arrays stay writable."""
    v, f = TRI_V.copy(), TRI_F.copy()
    groups = np.zeros(1, np.int32)
    s = Scene(v, f, groups=groups)
    assert v.flags.writeable and f.flags.writeable and groups.flags.writeable
    assert not np.shares_memory(s.vertices, v) and not np.shares_memory(s.faces, f)
    assert not np.shares_memory(s.groups, groups)
    v[:] = 100.0
    f[:] = 0
    groups[:] = 7
    np.testing.assert_array_equal(s.vertices, TRI_V)
    np.testing.assert_array_equal(s.faces, TRI_F)
    assert s.groups.tolist() == [0]
    assert s.intersect([[0.25, 0.25, 1]], [[0, 0, -1]]).hit[0]
    with pytest.raises(ValueError):
        s.vertices[0, 0] = 1.0                     # the scene's copy is read-only


def test_frame_budget(monkeypatch):
    """A frame over the documented memory budget is refused before anything is allocated."""
    s = Scene(TRI_V, TRI_F)
    cam = Camera((0.2, 0.2, 3), (0.2, 0.2, 0))
    monkeypatch.setenv(MAX_FRAME_ENV, "1")        # 1 MB: 512 x 384 needs 4 MB of buffers
    with pytest.raises(LimitError, match=f"budget.*{MAX_FRAME_ENV}"):
        s.render(cam, 512, 384)
    with pytest.raises(LimitError, match="budget"):
        cam.rays(512, 384)
    assert s.render(cam, 64, 48).hit.any()
    monkeypatch.setenv(MAX_FRAME_ENV, "lots")
    with pytest.raises(LimitError, match="whole number of megabytes"):
        s.render(cam, 8, 8)


def test_ctrl_c_stops_the_renderer():
    """SIGINT while the C++ renderer runs: KeyboardInterrupt within a second (the calling
    thread polls for signals every 50 ms while the workers trace)."""
    scene = Scene.from_mesh(default_scene.build())
    cam = manifest.get_scene("default").camera()
    sent = []

    def interrupt():
        sent.append(time.perf_counter())
        os.kill(os.getpid(), signal.SIGINT)

    timer = threading.Timer(0.5, interrupt)
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            scene.render(cam, 4096, 4096, reference=True)   # about a minute uninterrupted
        latency = time.perf_counter() - sent[0]
    finally:
        timer.cancel()
    print(f"KeyboardInterrupt {latency:.3f} s after SIGINT")
    assert latency < 1.0


def test_reference_arithmetic_gives_the_same_bits():
    """--reference (pure-integer arithmetic) and the host fast path agree bit for bit."""
    scene = Scene.from_mesh(default_scene.build())
    a = scene.render(manifest.get_scene("default").camera(), 40, 30, reference=False)
    b = scene.render(manifest.get_scene("default").camera(), 40, 30, reference=True)
    for name in ("hit", "triangle_id"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    for name in ("t", "u", "v"):
        np.testing.assert_array_equal(getattr(a, name).view(np.uint32), getattr(b, name).view(np.uint32))
    assert a.stats == b.stats


def test_progress_callback():
    scene = Scene.from_mesh(default_scene.build())
    calls = []
    scene.render(manifest.get_scene("default").camera(), 32, 64, progress=lambda done, total: calls.append((done, total)))
    assert calls and calls[-1] == (64, 64)
    assert [c[0] for c in calls] == sorted(c[0] for c in calls)
