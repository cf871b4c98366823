"""The agreement statistics and disagreement classifier of the Embree cross-check, on
constructed results (no Embree needed): they must detect and classify what they claim to."""
from __future__ import annotations

import numpy as np

from trisect.bench.embree import compare
from trisect.scene import Hits

# two unit triangles in z = 0 sharing the edge x + y = 1 ... plus a coplanar duplicate of t0
V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]], np.float32)
F = np.array([[0, 1, 2], [1, 3, 2], [0, 1, 2]], np.uint32)


def rays(points):
    p = np.asarray(points, np.float32)
    o = p + np.float32([0, 0, 2])
    d = np.tile(np.float32([0, 0, -1]), (len(p), 1))
    return o, d


def hits(ids, t):
    ids = np.asarray(ids, np.int64)
    return Hits(ids >= 0, np.asarray(t, np.float32), np.zeros(len(ids), np.float32),
                np.zeros(len(ids), np.float32), ids)


def emb(ids, t):
    return {"primID": np.asarray(ids, np.int32), "tfar": np.asarray(t, np.float32)}


def test_identical_results_pass():
    o, d = rays([[0.2, 0.2, 0]] * 10)
    a = compare(V, F, o, d, hits([0] * 10, [2] * 10), emb([0] * 10, [2] * 10))
    assert a.passed and a.hit_agreement == 1 and a.same_id == 1 and a.t_within == 1
    assert sum(a.causes.values()) == 0


def test_edge_grazing_coplanar_other():
    pts = [[0.5, 0.5, 0],      # on the shared edge, ids differ -> edge
           [0.2, 0.3, 0],      # interior, duplicate triangle 2 at same t -> coplanar
           [0.2, 0.2, 0],      # interior, embree misses -> other
           [0.3, 0.3, 0]]      # interior, t differs a lot -> other
    o, d = rays(pts)
    ours = hits([0, 0, 0, 0], [2, 2, 2, 2])
    ref = emb([1, 2, -1, 0], [2, 2, 1e30, 3])
    a = compare(V, F, o, d, ours, ref)
    assert not a.passed
    assert a.hit_agreement == 0.75
    assert a.causes == {"edge": 1, "grazing": 0, "coplanar": 1, "other": 2}
    # both rays 0 and 1 hit a point inside two coplanar triangles at the same t: either id is
    # right, so only the raw id agreement counts them as different
    assert a.same_id == 1.0 and abs(a.same_id_raw - 1 / 3) < 1e-12
    assert a.t_within == 2 / 3
    # a grazing ray: direction almost in the triangle's plane
    o = np.float32([[0.2, 0.2, 0.001]])
    d = np.float32([[1, 0, -0.001]])
    a = compare(V, F, o, d, hits([0], [1]), emb([-1], [1e30]))
    assert a.causes["grazing"] == 1
