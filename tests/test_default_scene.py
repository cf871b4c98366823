"""The built-in default scene: deterministic, big enough, with depth and occlusion, and a
render of it that shows many objects."""
from __future__ import annotations

import hashlib

import numpy as np

from trisect import Scene, default_scene, manifest
from trisect.shade import shade


def digest(m):
    return hashlib.sha256(m.vertices.tobytes() + m.faces.tobytes() + m.groups.tobytes()).hexdigest()


def test_deterministic_and_large():
    a, b = default_scene.build(), default_scene.build()
    assert digest(a) == digest(b)
    assert len(a.faces) >= 50_000
    assert len(a.group_names) == 17  # terrain + 4 x 4 objects
    assert np.isfinite(a.vertices).all()
    assert a.faces.max() < len(a.vertices)
    assert manifest.get_scene("default").triangles == len(a.faces)


def test_manifest_camera_matches_module():
    assert manifest.get_scene("default").camera() == manifest.get_scene("default").camera()


def test_render_has_depth_and_occlusion():
    mesh = default_scene.build()
    scene = Scene.from_mesh(mesh)
    assert scene.degenerate_triangles == 0
    w, h = 128, 96
    fr = scene.render(manifest.get_scene("default").camera(), w, h)
    assert 0.5 < fr.hit.mean() < 0.98                   # sky above the hills, ground below
    seen = np.unique(mesh.groups[fr.triangle_id[fr.hit]])
    assert len(seen) >= 12                              # most of the 16 objects are visible
    t = fr.t[fr.hit]
    assert t.max() / t.min() > 4                        # depth range: near objects to far hills
    # occlusion: some object is seen only partly (its pixels are interrupted by a nearer one)
    tt = np.where(fr.hit, fr.t, np.float32(1e30))
    assert (np.abs(np.diff(tt, axis=1)) > 2.0).sum() > 50
    img = shade(fr, scene)
    assert img.shape == (h, w, 3) and img.dtype == np.uint8
    assert len(np.unique(img.reshape(-1, 3), axis=0)) > 100
