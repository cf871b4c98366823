"""The camera's two halves (docs/scenes.md "Camera and rays"): the host's binary32 frame
vectors and the per-pixel binary32 arithmetic of the ray generator, identical bit for bit in
Python (trisect.Camera, numpy float32) and C++ (render::Camera, fp::mul / fp::add)."""
from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from trisect import Camera, CameraError, manifest
from trisect._core import camera_rays

coord = st.floats(-1e4, 1e4, allow_nan=False, allow_infinity=False)


def _check(cam: Camera, w: int, h: int) -> None:
    ref = camera_rays(cam.eye, cam.target, cam.up, cam.vfov, w, h)
    frame = cam.frame(w, h)
    for name in ("origin", "dir00", "dx", "dy"):
        np.testing.assert_array_equal(frame[name].view(np.uint32), ref[name], err_msg=name)
    o, d = cam.rays(w, h)
    np.testing.assert_array_equal(d.view(np.uint32), ref["directions"])
    np.testing.assert_array_equal(o.view(np.uint32), np.broadcast_to(ref["origin"], o.shape))


@settings(max_examples=150, deadline=None, derandomize=True)
@given(eye=st.tuples(coord, coord, coord), target=st.tuples(coord, coord, coord),
       up=st.tuples(coord, coord, coord), vfov=st.floats(0.01, 179.9),
       w=st.integers(1, 97), h=st.integers(1, 61))
def test_python_rays_equal_cpp_rays(eye, target, up, vfov, w, h):
    try:
        cam = Camera(eye, target, up, vfov)
    except CameraError:
        return
    _check(cam, w, h)


@pytest.mark.parametrize("name", ["default", "conference", "bunny"])
def test_manifest_cameras_full_frame(name):
    """Every pixel of the manifest cameras at the default 512x384."""
    _check(manifest.get_scene(name).camera(), 512, 384)


def test_frame_vectors_describe_pixel_centres():
    """dir00 is the direction through pixel (0, 0)'s centre and the steps span the image: the
    centre pixel's direction is the view direction (scaled by 1)."""
    cam = Camera((0.0, 0.0, 0.0), (0.0, 0.0, -1.0), (0.0, 1.0, 0.0), 90.0)
    f = cam.frame(4, 2)
    np.testing.assert_allclose(f["dir00"], [-1.5, 0.5, -1.0], rtol=1e-6)
    np.testing.assert_allclose(f["dx"], [1.0, 0.0, 0.0], rtol=1e-6)
    np.testing.assert_allclose(f["dy"], [0.0, -1.0, 0.0], rtol=1e-6, atol=1e-7)
    _, d = cam.rays(3, 3)
    np.testing.assert_allclose(d[4], [0.0, 0.0, -1.0], atol=1e-6)
    assert math.isclose(float(np.linalg.norm(d[0])), math.sqrt(1 + (2 / 3) ** 2 * 2), rel_tol=1e-6)


def test_bad_size_refused():
    with pytest.raises(ValueError, match="width and height"):
        camera_rays((0, 0, 1), (0, 0, 0), (0, 1, 0), 45.0, 0, 5)
