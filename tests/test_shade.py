"""Software shading: facing ratio from the geometric normal, a colour per object, background
for misses, connected-part labelling."""
from __future__ import annotations

import numpy as np

from trisect import Camera, Scene
from trisect.shade import BACKGROUND, connected_parts, facing_ratio, object_ids, palette, shade


def test_connected_parts():
    faces = np.array([[0, 1, 2], [5, 6, 7], [2, 3, 4], [8, 9, 10], [4, 9, 11]])
    # triangles 0, 2 share vertices; 3, 4 share 9; 4 shares 4 with 2 -> {0,2,3,4}, {1}
    np.testing.assert_array_equal(connected_parts(faces, 12), [0, 1, 0, 0, 0])
    chain = np.stack([np.arange(1000), np.arange(1, 1001), np.arange(1, 1001)], 1)
    assert connected_parts(chain, 1001).max() == 0     # a long chain is one part


def test_facing_ratio_and_shading():
    # a square facing +z, two separate parts; the camera looks straight down -z at it
    v = np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0],
                  [5, 5, 0], [6, 5, 0], [5, 6, 0]], np.float32)
    f = np.array([[0, 1, 2], [0, 2, 3], [4, 5, 6]])
    s = Scene(v, f)
    keys, how = object_ids(s)
    assert how == "parts" and keys.tolist() == [0, 0, 1]
    cam = Camera((0, 0, 3), (0, 0, 0), (0, 1, 0), 90)
    fr = s.render(cam, 33, 33)
    centre = facing_ratio(s, cam.eye, fr.triangle_id[16:17, 16:17], fr.u[16:17, 16:17], fr.v[16:17, 16:17])
    assert abs(centre[0, 0] - 1.0) < 1e-6                       # looking straight at it
    corner = facing_ratio(s, cam.eye, np.array([0]), np.array([0.0]), np.array([0.0]))
    assert abs(corner[0] - 3 / np.sqrt(11)) < 1e-9              # V0 = (-1,-1,0) seen from (0,0,3)
    img = shade(fr, s)
    assert tuple(img[0, 0]) == BACKGROUND                        # a miss
    assert tuple(img[16, 16]) != BACKGROUND
    # brighter where the surface faces the eye more directly
    assert img[16, 16].sum() > img[9, 9].sum()


def test_palette_distinct_and_deterministic():
    c = palette(np.arange(32))
    assert c.shape == (32, 3) and (c >= 0).all() and (c <= 1).all()
    assert len(np.unique(np.round(c, 3), axis=0)) == 32
    np.testing.assert_array_equal(c, palette(np.arange(32)))


def test_groups_preferred():
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]], np.float32)
    s = Scene(v, [[0, 1, 2], [1, 3, 2]], groups=[0, 1], group_names=["a", "b"])
    keys, how = object_ids(s)
    assert how == "groups" and keys.tolist() == [0, 1]
