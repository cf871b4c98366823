"""trisect: open ray-triangle intersection hardware and its bit-accurate model.

Python API (shaped like embreex / trimesh.ray)::

    import trisect
    scene = trisect.Scene(vertices, faces)          # numpy (n,3) / (m,3); builds the SAH BVH
    hits = scene.intersect(origins, directions)     # Hits(hit, t, u, v, triangle_id)
    scene = trisect.Scene.load("bunny.ply.gz")      # OBJ / PLY, optionally gzipped
    frame = scene.render(trisect.Camera(eye, target, up, vfov))

All arithmetic is the hardware's (docs/fp-semantics.md): results are bit-identical to the RTL.
Bad input raises SceneError, CameraError or LimitError (all ValueError and
trisect.errors.UserError) with a message naming the file, line or argument (docs/scenes.md).
"""
from __future__ import annotations

__version__ = "0.1.0"

from trisect.camera import Camera, CameraError
from trisect.limits import LimitError
from trisect.mesh import Mesh, SceneError
from trisect.mesh_io import load_mesh
from trisect.scene import Frame, Hits, Scene

__all__ = ["Camera", "CameraError", "Frame", "Hits", "LimitError", "Mesh", "Scene", "SceneError", "load_mesh",
           "__version__"]
