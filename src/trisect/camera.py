"""The pinhole camera: validation, framing a bounding box, and the exact primary rays.

Python (`Camera.rays`) and C++ (cpp/render/camera.hpp) compute the rays with the same
operations in the same order, so both give the same bits (docs/scenes.md "Camera and rays").
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from trisect.errors import UserError
from trisect.limits import EYE_MAX, LimitError, check_frame

__all__ = ["Camera", "CameraError", "MAX_IMAGE_SIDE", "check_image_size", "directions"]

MAX_IMAGE_SIDE = 16384
# Camera.rays: float32 temporaries of the directions (a few arrays of 12 B per pixel) and the
# two (n, 3) results, with room to spare.
RAY_BYTES_PER_PIXEL = 200
_FLOAT32_MAX = float(np.finfo(np.float32).max)   # the rays are float32: so must the eye be


def check_image_size(width, height) -> tuple[int, int]:
    """(width, height) as ints in 1..MAX_IMAGE_SIDE; LimitError otherwise."""
    try:
        w, h = int(width), int(height)
    except (TypeError, ValueError, OverflowError):
        raise LimitError(f"image size must be whole numbers, got {width!r}x{height!r}") from None
    if w != width or h != height or not (1 <= w <= MAX_IMAGE_SIDE and 1 <= h <= MAX_IMAGE_SIDE):
        raise LimitError(f"image size {width}x{height} out of range (1..{MAX_IMAGE_SIDE} per side)")
    return w, h


def _flush(a: np.ndarray) -> np.ndarray:
    """float32 subnormals flushed to the zero of their sign (the units read and write them as zero)."""
    a = np.asarray(a, dtype=np.float32)
    return np.where(np.abs(a) < np.finfo(np.float32).tiny, np.copysign(np.float32(0), a), a).astype(np.float32)


def directions(frame: dict, x, y) -> np.ndarray:
    """The ray generator's per-pixel arithmetic on a frame of `Camera.frame` (binary32, every
    result's subnormal flushed): d = (dir00 + x * dx) + y * dy for pixel coordinates x, y
    (integers or arrays of them, broadcast; the direction is the last axis)."""
    fx = np.asarray(x, dtype=np.float32)[..., None]
    fy = np.asarray(y, dtype=np.float32)[..., None]
    with np.errstate(over="ignore", invalid="ignore"):
        return _flush(_flush(frame["dir00"] + _flush(fx * frame["dx"])) + _flush(fy * frame["dy"]))


class CameraError(UserError, ValueError):
    """A camera that cannot be used (non-finite, coinciding eye and target, bad field of view)."""


@dataclass(frozen=True)
class Camera:
    """Pinhole camera: eye position, look-at target, up vector, vertical field of view (degrees)."""

    eye: tuple[float, float, float]
    target: tuple[float, float, float]
    up: tuple[float, float, float] = (0.0, 1.0, 0.0)
    vfov: float = 60.0

    def __post_init__(self) -> None:
        for name in ("eye", "target", "up"):
            v = getattr(self, name)
            try:
                t = tuple(float(x) for x in v)
            except (TypeError, ValueError):
                raise CameraError(f"camera {name} must be three numbers, got {v!r}") from None
            if len(t) != 3 or not all(math.isfinite(x) for x in t):
                raise CameraError(f"camera {name} must be three finite numbers, got {v!r}")
            if name == "eye" and not all(abs(x) <= EYE_MAX for x in t):
                # the rays' origin: beyond this the hit test's binary32 products overflow
                raise CameraError(f"camera eye {t} is outside the working range of the binary32 hit test "
                                  f"(|x| <= {EYE_MAX:g}); move the camera closer or rescale the scene")
            if not all(abs(x) <= _FLOAT32_MAX for x in t):
                raise CameraError(f"camera {name} must be within the float32 range (|x| <= 3.4e38), got {t}")
            object.__setattr__(self, name, t)
        try:
            vf = float(self.vfov)
        except (TypeError, ValueError):
            raise CameraError(f"camera vfov must be a number of degrees, got {self.vfov!r}") from None
        if not (0.0 < vf < 180.0):
            raise CameraError(f"camera vfov must be in (0, 180) degrees, got {self.vfov!r}")
        object.__setattr__(self, "vfov", vf)
        f = np.subtract(self.target, self.eye)
        if not np.linalg.norm(f) > 0:
            raise CameraError("camera eye and target coincide")
        parallel = CameraError("camera up vector is parallel to the viewing direction (or zero)")
        if not np.linalg.norm(np.cross(f, self.up)) > 1e-9 * np.linalg.norm(f) * np.linalg.norm(self.up):
            raise parallel
        try:                       # the basis the rays use must exist (no underflow to zero)
            basis = self.basis()
        except ZeroDivisionError:
            raise parallel from None
        if not all(np.isfinite(b).all() for b in basis):
            raise parallel

    @classmethod
    def framing(cls, lo: Sequence[float], hi: Sequence[float], vfov: float = 45.0,
                aspect: float = 4 / 3) -> "Camera":
        """A camera looking at the box [lo, hi] from the +z / +y side so the whole box fits."""
        lo = np.asarray(lo, dtype=np.float64)
        hi = np.asarray(hi, dtype=np.float64)
        centre = (lo + hi) / 2
        radius = max(float(np.linalg.norm(hi - lo)) / 2, 1e-6)
        half = math.radians(vfov) / 2
        # distance at which the bounding sphere fits the narrower (vertical) field of view
        dist = radius / math.sin(min(half, math.atan(math.tan(half) * aspect)))
        direction = np.array([0.35, 0.45, 1.0])
        direction /= np.linalg.norm(direction)
        eye = centre + direction * dist
        return cls(tuple(eye), tuple(centre), (0.0, 1.0, 0.0), vfov)

    def basis(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Orthonormal (right, up, forward) in float64, computed exactly as cpp/render/camera.hpp
        does (same operations in the same order, so the rays below are bit-identical)."""
        def length(a):
            return math.sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2])

        def cross(a, b):
            return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]

        f = [self.target[i] - self.eye[i] for i in range(3)]
        s = 1.0 / length(f)
        f = [c * s for c in f]
        r = cross(f, self.up)
        s = 1.0 / length(r)
        r = [c * s for c in r]
        return np.array(r), np.array(cross(r, f)), np.array(f)

    def frame(self, width: int, height: int) -> dict[str, np.ndarray]:
        """The four binary32 vectors the ray generator is programmed with, computed in float64
        exactly as cpp/render/camera.hpp does and rounded once (subnormals flushed): origin,
        dir00 (through the centre of pixel (0, 0)) and the per-pixel steps dx, dy."""
        width, height = check_image_size(width, height)
        right, up, fwd = self.basis()
        h = math.tan(self.vfov * (math.pi / 360.0))
        a = float(width) / float(height)
        sx0 = (1.0 / width - 1.0) * h * a
        sy0 = (1.0 - 1.0 / height) * h
        step_x = 2.0 * h * a / width
        step_y = -2.0 * h / height
        vec = {"origin": list(self.eye),
               "dir00": [fwd[i] + sx0 * right[i] + sy0 * up[i] for i in range(3)],
               "dx": [step_x * right[i] for i in range(3)],
               "dy": [step_y * up[i] for i in range(3)]}
        return {k: _flush(np.array(v, dtype=np.float64).astype(np.float32)) for k, v in vec.items()}

    def rays(self, width: int, height: int) -> tuple[np.ndarray, np.ndarray]:
        """Primary rays through pixel centres, row-major from the top-left pixel: float32
        origins and directions (width*height, 3), bit-identical to the rays that `Scene.render`
        traces (so embreex and other tracers can be given the same rays). Per pixel, in
        binary32 with every result's subnormal flushed (the units' arithmetic):
        d = (dir00 + x * dx) + y * dy; not normalized (t is in units of |d|)."""
        width, height = check_image_size(width, height)
        check_frame(width, height, RAY_BYTES_PER_PIXEL, "set of camera rays")
        f = self.frame(width, height)
        d = directions(f, np.arange(width)[None, :], np.arange(height)[:, None])
        d = np.ascontiguousarray(d.reshape(-1, 3), dtype=np.float32)
        return np.broadcast_to(f["origin"], d.shape).copy(), d

    def as_dict(self) -> dict:
        return {"eye": list(self.eye), "target": list(self.target), "up": list(self.up), "vfov": self.vfov}
