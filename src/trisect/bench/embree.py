"""`trisect bench embree`: cross-check and race the functional renderer against Embree 4
(through embreex) on the manifest scenes, with the same primary rays.

Agreement (issue 2): hit/miss agreement >= 99.95 % of rays, same triangle id on >= 99.9 % of
common hits, |dt|/t <= 1e-4 on >= 99.9 % of common hits. Every disagreement is classified:
  edge      the hit point lies within EDGE_EPS (barycentric) of an edge of the triangle that
            either tracer hit: float32 rounding legitimately decides which side wins;
  grazing   |cos| between the ray and the triangle's normal < GRAZING_COS;
  coplanar  both hit, at the same t (within the t tolerance), different triangles lying in
            (nearly, COPLANAR_COS) one plane and both containing the hit point: duplicated or overlapping geometry (office:
            the desktop_right and desktop_rightend pieces overlap). Either id is right, so the
            hit counts as the same triangle in same_id (also when it is on an edge shared by
            two coplanar triangles); the raw id agreement is reported beside it (same_id_raw);
  other     anything else (should be 0).
Performance: BVH build time vs Embree's scene commit time; render wall time of a 512x384
frame vs embreex for the same rays. embreex's `run` is single-threaded (measured: CPU time =
wall time), so it is run on one Python thread per core over contiguous slices of the rays
(it releases the GIL); its single-thread time is reported too, as is the per-core ratio.
All times are medians of --repeat runs (>= 3). Targets on conference: BVH build <= BUILD_LIMIT_S
seconds, render / embreex <= RENDER_LIMIT (both can be changed on the command line).
"""
from __future__ import annotations

import os
import statistics
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from trisect import manifest
from trisect.scene import Scene

EDGE_EPS = 1e-4
GRAZING_COS = 1e-2
T_TOL = 1e-4
COPLANAR_COS = 0.999   # normals within 2.6 degrees: nearly coplanar (sponza has 0.7-degree folds)
CRITERIA = {"hit_agreement": 0.9995, "same_id": 0.999, "t_within_1e-4": 0.999}
BENCH_SCENES = ("office", "conference", "bunny", "sponza", "sibenik", "dragon")
BUILD_LIMIT_S = 2.0
RENDER_LIMIT = 10.0
MIN_REPEAT = 3


def cores() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        return os.cpu_count() or 1


class Embree:
    """One embreex scene of a mesh; `build_seconds` is the commit (BVH build) time."""

    def __init__(self, vertices: np.ndarray, faces: np.ndarray) -> None:
        from embreex.mesh_construction import (
            TriangleMesh,  # optional and slow: only when used
        )
        from embreex.rtcore_scene import EmbreeScene

        v = np.ascontiguousarray(vertices, dtype=np.float32)
        f = np.ascontiguousarray(faces, dtype=np.int32)
        t0 = time.perf_counter()
        self.scene = EmbreeScene()
        TriangleMesh(self.scene, v, f)
        # embreex commits lazily on the first query: a one-ray query forces the build
        self.scene.run(np.zeros((1, 3), np.float32), np.ones((1, 3), np.float32))
        self.build_seconds = time.perf_counter() - t0

    def trace(self, o: np.ndarray, d: np.ndarray, threads: int = 1) -> dict:
        """Closest hits; threads > 1 splits the rays into contiguous slices, one per thread."""
        n = len(o)
        out = {"primID": np.empty(n, np.int32), "tfar": np.empty(n, np.float32),
               "u": np.empty(n, np.float32), "v": np.empty(n, np.float32)}

        def work(a: int, b: int) -> None:
            r = self.scene.run(o[a:b], d[a:b], output=1)
            for k in out:
                out[k][a:b] = r[k]

        if threads <= 1:
            work(0, n)
        else:
            cuts = np.linspace(0, n, threads + 1).astype(int)
            # daemon: Ctrl-C in the main thread must not wait for the slices to finish
            ts = [threading.Thread(target=work, args=(cuts[i], cuts[i + 1]), daemon=True) for i in range(threads)]
            for t in ts:
                t.start()
            for t in ts:
                t.join()
        return out


@dataclass
class Agreement:
    rays: int
    hits_trisect: int
    hits_embree: int
    hit_agreement: float
    common_hits: int
    same_id_raw: float     # identical triangle id
    same_id: float         # identical id, or a coplanar duplicate hit at the same t
    t_within: float
    causes: dict
    passed: bool

    def as_dict(self) -> dict:
        return dict(self.__dict__)


def _bary_and_cos(vertices, faces, tid, o, d):
    """Barycentric edge distance of the point where each ray crosses triangle tid's plane,
    and |cos(ray, normal)|, in float64."""
    f = faces[tid]
    v = vertices.astype(np.float64)
    v0, v1, v2 = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
    e1, e2 = v1 - v0, v2 - v0
    o = o.astype(np.float64)
    d = d.astype(np.float64)
    p = np.cross(d, e2)
    det = np.einsum("ij,ij->i", p, e1)
    tv = o - v0
    q = np.cross(tv, e1)
    with np.errstate(divide="ignore", invalid="ignore"):
        u = np.einsum("ij,ij->i", p, tv) / det
        w = np.einsum("ij,ij->i", q, d) / det
        n = np.cross(e1, e2)
        cos = np.abs(np.einsum("ij,ij->i", n, d)) / (np.linalg.norm(n, axis=1) * np.linalg.norm(d, axis=1))
    edge = np.minimum.reduce([np.abs(u), np.abs(w), np.abs(1 - u - w)])
    inside = (u >= -EDGE_EPS) & (w >= -EDGE_EPS) & (u + w <= 1 + EDGE_EPS)
    return np.nan_to_num(edge, nan=0.0), np.nan_to_num(cos, nan=0.0), n, inside


def compare(vertices: np.ndarray, faces: np.ndarray, o: np.ndarray, d: np.ndarray,
            ours, emb: dict) -> Agreement:
    """Agreement statistics between trisect hits `ours` (a Hits) and an embreex result."""
    eid = emb["primID"].astype(np.int64)
    ehit = eid >= 0
    thit = np.asarray(ours.hit, dtype=bool)
    tid = np.asarray(ours.triangle_id, dtype=np.int64)
    n = len(o)
    both = thit & ehit
    same = both & (tid == eid)
    tt = ours.t.astype(np.float64)
    te = emb["tfar"].astype(np.float64)
    with np.errstate(divide="ignore", invalid="ignore"):
        rel = np.abs(tt - te) / np.abs(te)
    t_ok = both & (rel <= T_TOL)
    causes = {"edge": 0, "grazing": 0, "coplanar": 0, "other": 0}
    dup = np.zeros(n, bool)   # different ids on coplanar duplicated triangles

    def classify(mask, tri_a, tri_b=None, t_same=None):
        idx = np.nonzero(mask)[0]
        if len(idx) == 0:
            return
        ea, ca, na, ia = _bary_and_cos(vertices, faces, tri_a[idx], o[idx], d[idx])
        edge = ea < EDGE_EPS
        graz = ca < GRAZING_COS
        cop = np.zeros(len(idx), bool)
        if tri_b is not None:
            eb, cb, nb, ib = _bary_and_cos(vertices, faces, tri_b[idx], o[idx], d[idx])
            # duplicated geometry: parallel normals, the same t, the point inside both
            # triangles: either id is a correct answer (ties are broken by traversal order)
            cosn = np.abs(np.einsum("ij,ij->i", na, nb)) / (np.linalg.norm(na, axis=1) * np.linalg.norm(nb, axis=1))
            cop = (np.nan_to_num(cosn) > COPLANAR_COS) & t_same[idx] & ia & ib
            dup[idx] = cop
            edge |= eb < EDGE_EPS
            graz |= cb < GRAZING_COS
        kind = np.where(edge, "edge", np.where(cop, "coplanar", np.where(graz, "grazing", "other")))
        for k in causes:
            causes[k] += int((kind == k).sum())

    only_t = thit & ~ehit
    only_e = ehit & ~thit
    # a hit/miss disagreement: look at the triangle the hitting side found
    classify(only_t, tid)
    classify(only_e, eid)
    diff_id = both & (tid != eid)
    classify(diff_id, tid, eid, rel <= T_TOL)
    bad_t = same & ~(rel <= T_TOL)
    classify(bad_t, tid)
    common = int(both.sum())
    a = Agreement(
        rays=n,
        hits_trisect=int(thit.sum()),
        hits_embree=int(ehit.sum()),
        hit_agreement=float((thit == ehit).mean()),
        common_hits=common,
        same_id_raw=float(same.sum() / common) if common else 1.0,
        same_id=float((same | dup).sum() / common) if common else 1.0,
        t_within=float(t_ok.sum() / common) if common else 1.0,
        causes=causes,
        passed=False,
    )
    a.passed = (a.hit_agreement >= CRITERIA["hit_agreement"] and a.same_id >= CRITERIA["same_id"]
                and a.t_within >= CRITERIA["t_within_1e-4"])
    return a


def _median_time(fn, repeat: int) -> tuple[float, object]:
    times, result = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        result = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), result


def bench_scene(name: str, width: int, height: int, repeat: int, threads: int, log: Callable[[str], None]) -> dict:
    entry = manifest.get_scene(name)
    t0 = time.perf_counter()
    mesh = entry.load()
    load_s = time.perf_counter() - t0
    cam = entry.camera()
    o, d = cam.rays(width, height)

    builds, scene = [], None
    for _ in range(repeat):
        scene = Scene.from_mesh(mesh)
        builds.append(scene.bvh_stats["build_seconds"])
    ebuilds, emb = [], None
    for _ in range(repeat):
        emb = Embree(mesh.vertices, mesh.faces)
        ebuilds.append(emb.build_seconds)

    render_s, frame = _median_time(lambda: scene.render(cam, width, height, threads=threads), repeat)
    ours = scene.intersect(o, d, threads=threads)
    if not (np.array_equal(frame.triangle_id.ravel(), ours.triangle_id)
            and np.array_equal(frame.t.ravel().view(np.uint32), ours.t.view(np.uint32))):
        raise RuntimeError(f"{name}: render() and intersect() of the camera rays differ")
    nthreads = threads or cores()
    emb_mt_s, eres = _median_time(lambda: emb.trace(o, d, nthreads), repeat)
    emb_st_s, _ = _median_time(lambda: emb.trace(o, d, 1), repeat)
    agree = compare(mesh.vertices, mesh.faces, o, d, ours, eres)
    bt, be = statistics.median(builds), statistics.median(ebuilds)
    res = {
        "scene": name,
        "triangles": int(len(mesh.faces)),
        "load_seconds": load_s,
        "bvh_build_seconds": bt,
        "embree_build_seconds": be,
        "build_ratio": bt / be,
        "render_seconds": render_s,
        "embree_seconds": emb_mt_s,
        "embree_single_thread_seconds": emb_st_s,
        "render_ratio": render_s / emb_mt_s,
        "render_ratio_per_core": render_s * nthreads / emb_st_s,  # core-seconds vs core-seconds
        "threads": nthreads,
        "frame_stats": frame.stats,
        "agreement": agree.as_dict(),
    }
    log(f"{name:10s} {len(mesh.faces):7d} tris | build {bt:6.3f} s (Embree {be:6.3f} s, x{bt / be:5.1f}) | "
        f"render {render_s:6.3f} s vs embreex {emb_mt_s:6.3f} s on {nthreads} threads: x{render_s / emb_mt_s:5.2f} "
        f"(single-thread embreex {emb_st_s:6.3f} s, per core x{render_s * nthreads / emb_st_s:5.2f}) | hit/miss {100 * agree.hit_agreement:.3f} % "
        f"same id {100 * agree.same_id:.3f} % (raw {100 * agree.same_id_raw:.3f} %) t {100 * agree.t_within:.3f} % | causes {agree.causes} "
        f"{'PASS' if agree.passed else 'FAIL'}")
    return res


def run(scenes: list[str], width: int, height: int, repeat: int, threads: int, build_limit: float,
        render_limit: float, log: Callable[[str], None]) -> dict:
    """Every scene of `scenes` against Embree; the report has "passed" (agreement on every
    scene and both conference targets) and the targets."""
    if repeat < MIN_REPEAT:
        raise ValueError(f"--repeat must be >= {MIN_REPEAT} (medians of at least three runs)")
    results = [bench_scene(name, width, height, repeat, threads, log) for name in scenes]
    ok = all(r["agreement"]["passed"] for r in results)
    targets = {}
    for r in results:
        if r["scene"] == "conference":
            targets = {"conference_build_seconds": r["bvh_build_seconds"],
                       "conference_build_ok": r["bvh_build_seconds"] <= build_limit,
                       "conference_render_ratio": r["render_ratio"],
                       "conference_render_ok": r["render_ratio"] <= render_limit}
            log(f"targets: conference build {r['bvh_build_seconds']:.3f} s (<= {build_limit} s: "
                f"{'ok' if targets['conference_build_ok'] else 'MISSED'}), render/embreex "
                f"x{r['render_ratio']:.2f} (<= {render_limit}: "
                f"{'ok' if targets['conference_render_ok'] else 'MISSED'})")
            ok = ok and targets["conference_build_ok"] and targets["conference_render_ok"]
    return {"results": results, "targets": targets, "criteria": CRITERIA, "cores": cores(), "passed": ok}
