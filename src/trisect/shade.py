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

from trisect.scene import Frame, Scene

__all__ = ["object_ids", "connected_parts", "facing_ratio", "shade", "save_png", "save_npy"]

BACKGROUND = (38, 42, 54)
AMBIENT = 0.18
RANGE_TRIANGLES = 2048  # triangle-id range per colour when the mesh has no usable parts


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
    vt = scene.vertices.astype(np.float64)
    v0, v1, v2 = vt[f[:, 0]], vt[f[:, 1]], vt[f[:, 2]]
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
    """uint8 RGB image (height, width, 3) of a frame."""
    keys, _ = object_ids(scene)
    tid = frame.triangle_id
    hit = tid >= 0
    img = np.empty(tid.shape + (3,), dtype=np.float64)
    img[:] = np.asarray(BACKGROUND, dtype=np.float64) / 255.0
    if hit.any():
        fr = facing_ratio(scene, frame.camera.eye, tid, frame.u, frame.v)
        base = palette(keys[tid[hit]])
        img[hit] = base * (AMBIENT + (1 - AMBIENT) * fr[hit])[:, None]
    return np.clip(np.round(img * 255.0), 0, 255).astype(np.uint8)


def save_png(image: np.ndarray, path: str | Path) -> None:
    from PIL import Image

    Image.fromarray(image, "RGB").save(str(path), format="PNG", optimize=False)


def save_npy(frame: Frame, directory: str | Path) -> list[Path]:
    """Write hit, t, u, v, triangle_id as .npy files (shape (height, width)) into directory."""
    d = Path(directory)
    d.mkdir(parents=True, exist_ok=True)
    out = []
    for name in ("hit", "t", "u", "v", "triangle_id"):
        p = d / f"{name}.npy"
        np.save(p, getattr(frame, name))
        out.append(p)
    return out
