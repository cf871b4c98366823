"""trisect: open ray-triangle intersection hardware and its bit-accurate model.

Python API (shaped like embreex / trimesh.ray)::

    import trisect
    scene = trisect.Scene(vertices, faces)          # numpy (n,3) / (m,3); builds the SAH BVH
    hits = scene.intersect(origins, directions)     # Hits(hit, t, u, v, triangle_id)
    scene = trisect.Scene.load("bunny.ply.gz")      # OBJ / PLY, optionally gzipped
    frame = scene.render(trisect.Camera(eye, target, up, vfov))

All arithmetic is the hardware's (docs/fp-semantics.md): results are bit-identical to the RTL.
"""
from __future__ import annotations

__version__ = "0.1.0"

from trisect.scene import Camera, Frame, Hits, Mesh, Scene, SceneError, load_mesh

__all__ = ["Camera", "Frame", "Hits", "Mesh", "Scene", "SceneError", "load_mesh", "__version__"]
