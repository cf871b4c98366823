"""Resource budgets the library checks before it reads or allocates (docs/scenes.md "Limits").

* Mesh files: at most `max_mesh_bytes()` bytes are read from one file after decompression
  (default DEFAULT_MAX_MESH_MB, override $TRISECT_MAX_MESH_MB), so a small gzip file cannot
  expand without bound.
* Frames: a render whose buffers would exceed `max_frame_bytes()` (default
  DEFAULT_MAX_FRAME_MB, override $TRISECT_MAX_FRAME_MB) is refused before anything is allocated.
"""
from __future__ import annotations

import os

from trisect.errors import UserError

__all__ = ["LimitError", "DEFAULT_MAX_MESH_MB", "MAX_MESH_ENV", "DEFAULT_MAX_FRAME_MB", "MAX_FRAME_ENV",
           "max_mesh_bytes", "max_frame_bytes", "check_frame", "COORD_MIN", "COORD_MAX", "EYE_MAX"]

# The largest shipped mesh (conference) is 12.4 MB of OBJ text; 1 GiB holds about 25 million
# triangles of OBJ.
DEFAULT_MAX_MESH_MB = 1024
MAX_MESH_ENV = "TRISECT_MAX_MESH_MB"
# 4 GiB: a 8192 x 8192 frame with its shading and PNG fits, 16384 x 16384 does not.
DEFAULT_MAX_FRAME_MB = 4096
MAX_FRAME_ENV = "TRISECT_MAX_FRAME_MB"

# The working range of the binary32 hit test, as the largest |coordinate| R of the vertices
# (and of the camera eye or ray origins). Its largest product, (T x E1) . E2, is at most
# (2 sqrt(3) R)^3 (an edge or eye-to-vertex vector is at most the diagonal of [-R, R]^3):
# 4.2e37 at R = 1e12, under FLT_MAX = 3.4e38, which it passes near R = 2e12 (t' = inf: the hit
# is lost). Below R = 1e-7 that product for a triangle at the scene's float32 resolution
# (edges ~ R * 2^-24) falls under FLT_MIN = 1.2e-38 and is flushed to zero (a wrong t), and
# subnormal coordinates read as zero. R = 0 (every triangle degenerate) is accepted.
COORD_MAX = 1e12
COORD_MIN = 1e-7
# The camera eye and ray origins: T = origin - vertex is then at most EYE_MAX + sqrt(3) R, and
# (1e13 + 1.8e12) * (2 sqrt(3) 1e12)^2 = 1.4e38 < FLT_MAX at the largest R. The automatic
# camera (4.5 bounding-sphere radii out) of a scene at R = 1e12 sits at about 8e12.
EYE_MAX = 1e13


class LimitError(UserError, ValueError):
    """An input that would exceed a documented resource budget; the message says how to raise it."""


def _megabytes(env: str, default: int) -> int:
    text = os.environ.get(env)
    if text is None or not text.strip():
        return default << 20
    try:
        mb = int(text)
    except ValueError:
        raise LimitError(f"{env}={text!r}: expected a whole number of megabytes") from None
    if mb < 1:
        raise LimitError(f"{env}={text!r}: must be at least 1 (megabytes)")
    return mb << 20


def max_mesh_bytes() -> int:
    """Cap on the (decompressed) bytes read from one mesh file."""
    return _megabytes(MAX_MESH_ENV, DEFAULT_MAX_MESH_MB)


def max_frame_bytes() -> int:
    """Cap on the memory of one rendered frame (buffers, shading and image)."""
    return _megabytes(MAX_FRAME_ENV, DEFAULT_MAX_FRAME_MB)


def check_frame(width: int, height: int, bytes_per_pixel: int, what: str = "frame") -> None:
    """LimitError when width x height pixels of bytes_per_pixel exceed max_frame_bytes()."""
    need = int(width) * int(height) * int(bytes_per_pixel)
    budget = max_frame_bytes()
    if need > budget:
        raise LimitError(
            f"{width}x{height} {what} needs about {need / 2**20:,.0f} MB ({bytes_per_pixel} B per pixel), "
            f"more than the {budget >> 20} MB budget; render a smaller image or raise the budget with "
            f"{MAX_FRAME_ENV}=<megabytes>")
