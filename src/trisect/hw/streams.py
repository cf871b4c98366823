"""Ray/triangle pairs from rendered scenes, the realistic part of the IU co-simulation.

For `scene`'s primary rays (a random subset), the pairs a traversal would test: the hit
triangle (found with embreex) and the triangles sharing a vertex with it, with tmax = +inf or
the closest hit's t; a missing ray is paired with random triangles. The file holds
STREAM_WORDS little-endian uint32 per pair, the request layout verif/iu/iu_cosim.cpp reads.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from trisect import outputs
from trisect._config import CONFIG
from trisect.manifest import get_scene

STREAM_WORDS = 18  # ray o, d, tmin, tmax; v0, v1, v2; triangle id
NEAR_TRIANGLES = 7  # neighbours of the hit triangle tested after it


def capture_stream(scene: str, rays: int, out: Path, seed: int = 1) -> int:
    """Writes the pairs of `rays` random primary rays of `scene` to `out` (in an existing
    directory); returns the count.
    SceneError (a UserError) when the scene or its mesh is missing."""
    # embreex is slow to import and only this function needs it
    from embreex.mesh_construction import TriangleMesh
    from embreex.rtcore_scene import EmbreeScene

    ms = get_scene(scene)
    mesh = ms.load()
    v = np.ascontiguousarray(mesh.vertices, np.float32)
    f = np.ascontiguousarray(mesh.faces, np.int64)
    w, h = CONFIG["render"]["width"], CONFIG["render"]["height"]
    o, d = ms.camera().rays(w, h)
    rng = np.random.default_rng(seed)
    pick = rng.choice(len(o), size=min(rays, len(o)), replace=False)
    o, d = o[pick], d[pick]
    es = EmbreeScene()
    TriangleMesh(es, v, f.astype(np.int32))
    r = es.run(o, d, output=1)
    prim, tfar = np.asarray(r["primID"]), np.asarray(r["tfar"], np.float32)
    # faces incident to each vertex (CSR)
    order = np.argsort(f.ravel(), kind="stable")
    face_of = order // 3
    starts = np.concatenate([[0], np.cumsum(np.bincount(f.ravel(), minlength=len(v)))])
    recs = []
    for i in range(len(o)):
        if prim[i] < 0:
            tris = rng.integers(0, len(f), 2)
            tmaxs = [np.float32(np.inf)] * 2
        else:
            near = np.unique(np.concatenate([face_of[starts[x]:starts[x + 1]] for x in f[prim[i]]]))
            near = near[near != prim[i]][:NEAR_TRIANGLES]
            tris = np.concatenate([[prim[i]], near])
            tmaxs = [np.float32(np.inf) if (k + i) % 2 else tfar[i] for k in range(len(tris))]
        for tri, tmax in zip(tris, tmaxs):
            rec = np.empty(STREAM_WORDS, np.float32)
            rec[0:3], rec[3:6], rec[6], rec[7] = o[i], d[i], 0.0, tmax
            rec[8:17] = v[f[tri]].ravel()
            recs.append((rec.view(np.uint32), int(tri)))
    arr = np.empty((len(recs), STREAM_WORDS), np.uint32)
    for k, (rec, tri) in enumerate(recs):
        arr[k] = rec
        arr[k, STREAM_WORDS - 1] = tri
    outputs.write_bytes(out, arr.astype("<u4").tobytes())
    return len(arr)
