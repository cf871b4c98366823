"""Software shading of rendered frames, for viewing only (the hardware does no shading).

Colour = object colour x (ambient + (1 - ambient) x facing ratio), facing ratio = |N.D| / (|N||D|)
with N the geometric normal of the hit triangle and D the direction from the eye to the hit
point P = V0 + u (V1 - V0) + v (V2 - V0) (so it needs no knowledge of how the renderer
generated its rays). Objects: OBJ groups when the file has them, else connected parts of the
mesh (a single part gets one colour), else contiguous triangle-id ranges (see `object_ids`). Misses get the background colour.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from trisect.outputs import atomic_group, atomic_path
from trisect.scene import Frame, Scene

__all__ = ["object_ids", "connected_parts", "facing_ratio", "shade", "save_png", "save_npy",
           "save_npy_buffer", "NPY_BUFFERS"]

BACKGROUND = (38, 42, 54)
AMBIENT = 0.18
RANGE_TRIANGLES = 2048  # triangle-id range per colour when the mesh has no usable parts
SHADE_BATCH = 1 << 18   # pixels shaded per pass
NPY_BUFFERS = ("hit", "t", "u", "v", "triangle_id")


def connected_parts(faces: np.ndarray, num_vertices: int) -> np.ndarray:
    """Label of the connected part (sharing vertices) of each triangle, 0..k-1 in order of
    first appearance. Union by minimum label with pointer jumping; no scipy needed."""
    f = np.asarray(faces, dtype=np.int64)
    parent = np.arange(num_vertices, dtype=np.int64)
    while True:
        r = parent[f]                      # (m, 3) current labels of each corner
        m = r.min(axis=1)
        before = parent.copy()
        for k in range(3):                 # hook every corner's root onto the smallest one
            np.minimum.at(parent, r[:, k], m)
        while True:                        # compress paths
            nxt = parent[parent]
            if np.array_equal(nxt, parent):
                break
            parent = nxt
        if np.array_equal(parent, before):
            break
    labels = parent[f[:, 0]]
    _, first, inv = np.unique(labels, return_index=True, return_inverse=True)
    order = np.argsort(np.argsort(first))  # renumber by first appearance
    return order[inv].astype(np.int64)


def object_ids(scene: Scene) -> tuple[np.ndarray, str]:
    """Colour key per triangle and how it was chosen ('groups', 'parts', 'single' or 'ranges')."""
    cached = getattr(scene, "_object_ids", None)
    if cached is not None:
        return cached
    m = len(scene.faces)
    if scene.groups is not None and len(np.unique(scene.groups)) > 1:
        result = (scene.groups.astype(np.int64), "groups")
    else:
        parts = connected_parts(scene.faces, len(scene.vertices))
        k = int(parts.max()) + 1
        if k == 1:                         # one model (bunny, dragon): one object, one colour
            result = (parts, "single")
        elif k <= max(2, m // 8):
            result = (parts, "parts")
        else:                              # a part per few triangles: an unwelded soup
            result = (np.arange(m, dtype=np.int64) // RANGE_TRIANGLES, "ranges")
    scene._object_ids = result
    return result


def palette(keys: np.ndarray) -> np.ndarray:
    """Deterministic, well-spread colour per integer key (golden-ratio hue steps), float RGB."""
    h = (np.asarray(keys, dtype=np.float64) * 0.6180339887498949 + 0.11) % 1.0
    s = 0.45 + 0.25 * ((np.asarray(keys) * 7) % 3) / 2
    val = np.full_like(h, 0.95)
    i = np.floor(h * 6).astype(int) % 6
    fr = h * 6 - np.floor(h * 6)
    p, q, t = val * (1 - s), val * (1 - fr * s), val * (1 - (1 - fr) * s)
    table = np.stack([
        np.stack([val, t, p], -1), np.stack([q, val, p], -1), np.stack([p, val, t], -1),
        np.stack([p, q, val], -1), np.stack([t, p, val], -1), np.stack([val, p, q], -1),
    ])
    return table[i, np.arange(len(h))]


def facing_ratio(scene: Scene, eye, triangle_id: np.ndarray, u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """|N.D| / (|N||D|) for hits (triangle_id >= 0), in float64; 0 where undefined."""
    tid = np.asarray(triangle_id).ravel()
    out = np.zeros(tid.shape, dtype=np.float64)
    sel = tid >= 0
    if not sel.any():
        return out.reshape(np.shape(triangle_id))
    f = scene.faces[tid[sel]]
    vt = scene.vertices
    v0, v1, v2 = (vt[f[:, k]].astype(np.float64) for k in range(3))
    e1, e2 = v1 - v0, v2 - v0
    n = np.cross(e1, e2)
    p = v0 + np.asarray(u).ravel()[sel, None] * e1 + np.asarray(v).ravel()[sel, None] * e2
    d = p - np.asarray(eye, dtype=np.float64)
    den = np.linalg.norm(n, axis=1) * np.linalg.norm(d, axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        r = np.abs(np.einsum("ij,ij->i", n, d)) / den
    out[sel] = np.where(den > 0, np.clip(r, 0.0, 1.0), 0.0)
    return out.reshape(np.shape(triangle_id))


def shade(frame: Frame, scene: Scene) -> np.ndarray:
    """uint8 RGB image (height, width, 3) of a frame, shaded in batches of SHADE_BATCH pixels
    (the float64 temporaries stay bounded whatever the image size)."""
    keys, _ = object_ids(scene)
    tid = np.asarray(frame.triangle_id).reshape(-1)
    u = np.asarray(frame.u).reshape(-1)
    v = np.asarray(frame.v).reshape(-1)
    out = np.empty((tid.size, 3), dtype=np.uint8)
    background = np.asarray(BACKGROUND, dtype=np.float64) / 255.0
    for k in range(0, tid.size, SHADE_BATCH):
        t = tid[k:k + SHADE_BATCH]
        hit = t >= 0
        img = np.empty((len(t), 3), dtype=np.float64)
        img[:] = background
        if hit.any():
            fr = facing_ratio(scene, frame.camera.eye, t, u[k:k + SHADE_BATCH], v[k:k + SHADE_BATCH])
            img[hit] = palette(keys[t[hit]]) * (AMBIENT + (1 - AMBIENT) * fr[hit])[:, None]
        out[k:k + SHADE_BATCH] = np.clip(np.round(img * 255.0), 0, 255).astype(np.uint8)
    return out.reshape(np.shape(frame.triangle_id) + (3,))


def save_png(image: np.ndarray, path: str | Path, *, atomic: bool = True) -> None:
    """Write an RGB image as PNG; atomic=True through trisect.outputs (a temporary file renamed
    into place); atomic=False writes `path` directly (it is already a temporary path)."""
    from PIL import Image

    if not atomic:
        Image.fromarray(image, "RGB").save(str(path), format="PNG", optimize=False)
        return
    with atomic_path(path) as tmp:
        Image.fromarray(image, "RGB").save(str(tmp), format="PNG", optimize=False)


def save_npy_buffer(frame: Frame, name: str, path: str | Path) -> None:
    """Write one buffer of the frame (one of NPY_BUFFERS, shape (height, width)) to `path` as is."""
    if name not in NPY_BUFFERS:
        raise ValueError(f"unknown frame buffer {name!r} (buffers: {', '.join(NPY_BUFFERS)})")
    with open(path, "wb") as fh:
        np.save(fh, getattr(frame, name))


def save_npy(frame: Frame, directory: str | Path) -> list[Path]:
    """Write hit, t, u, v, triangle_id as .npy files (shape (height, width)) into directory,
    all renamed into place together once every file is complete."""
    d = Path(directory)
    d.mkdir(parents=True, exist_ok=True)
    paths = [d / f"{name}.npy" for name in NPY_BUFFERS]
    with atomic_group() as group:
        for name, p in zip(NPY_BUFFERS, paths):
            save_npy_buffer(frame, name, group.path(p))
    return paths
