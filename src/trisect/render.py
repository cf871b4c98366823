"""Rendering a scene to files, the library side of `trisect render` (and of `trisect sim`):
naming a scene (manifest name or mesh path), the statistics of a frame, and the memory a
frame with its shading and PNG takes (checked before rendering)."""
from __future__ import annotations

import os
from pathlib import Path

from trisect import manifest
from trisect.camera import Camera
from trisect.limits import check_frame
from trisect.mesh import Mesh, SceneError
from trisect.mesh_io import SUPPORTED, load_mesh
from trisect.scene import FRAME_BYTES_PER_PIXEL, Frame, Scene

__all__ = ["is_mesh_path", "scene_source", "resolve", "frame_stats", "OUTPUT_BYTES_PER_PIXEL", "check_output_frame"]

# A frame written to disk: the renderer's buffers, the shaded uint8 RGB image and the copy the
# PNG encoder makes (shade.py shades in bounded batches of pixels).
OUTPUT_BYTES_PER_PIXEL = FRAME_BYTES_PER_PIXEL + 3 + 3


def check_output_frame(width: int, height: int) -> None:
    """LimitError when a rendered, shaded and encoded frame would exceed the frame budget."""
    check_frame(width, height, OUTPUT_BYTES_PER_PIXEL, "frame (render, shading and PNG)")


def is_mesh_path(s: str) -> bool:
    """Whether a scene argument names a mesh file rather than a manifest scene."""
    return os.sep in s or s.lower().endswith(SUPPORTED) or Path(s).exists()


def scene_source(scene_arg: str) -> tuple[str, Path | None]:
    """(label, mesh file) of a scene argument without loading it: what the outputs are named
    after, and the file they must not overwrite (None for the generated scene); SceneError for
    an unknown name."""
    if is_mesh_path(scene_arg):
        return Path(scene_arg).name.split(".")[0] or "mesh", Path(scene_arg)
    return scene_arg, manifest.get_scene(scene_arg, or_file=True).path


def resolve(scene_arg: str, camera_name: str | None) -> tuple[Mesh, Camera, str]:
    """(mesh, camera, label) for a manifest name or a mesh path; SceneError on bad input.
    A mesh path gets a camera framing its bounding box."""
    if is_mesh_path(scene_arg):
        if camera_name is not None:
            raise SceneError(f"--camera needs a manifest scene; {scene_arg} is a file (use --eye/--target)")
        mesh = load_mesh(scene_arg)
        lo, hi = mesh.vertices.min(axis=0), mesh.vertices.max(axis=0)
        return mesh, Camera.framing(lo, hi), scene_source(scene_arg)[0]
    entry = manifest.get_scene(scene_arg, or_file=True)
    camera = entry.camera(camera_name)
    return entry.load(), camera, scene_arg


def frame_stats(scene: Scene, frame: Frame, label: str, build_wall: float) -> dict:
    """The statistics JSON of one frame: core counters + times + sizes (docs/scenes.md)."""
    core = dict(frame.stats)
    stats = {
        "scene": label,
        "width": frame.width,
        "height": frame.height,
        "camera": frame.camera.as_dict(),
        "triangles": scene.num_triangles,
        "vertices": scene.num_vertices,
        "degenerate_triangles": scene.degenerate_triangles,
        "polygons_triangulated": scene.polygons_triangulated,
        "render_seconds": frame.seconds,
        "build_wall_seconds": build_wall,
        "hit_fraction": float(frame.hit.mean()),
    }
    stats.update(scene.bvh_stats)
    stats["rays"] = int(core.pop("rays", frame.width * frame.height))
    stats["hits"] = int(core.pop("hits", int(frame.hit.sum())))
    stats["core"] = core      # node steps, ray-triangle tests, culling tests, ... as counted in C++
    for k, v in core.items():  # also flat, for scripts
        stats.setdefault(k, v)
    return stats
