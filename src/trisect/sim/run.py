"""One simulated frame: the call into the C++ simulator and its per-ray results as a Frame."""
from __future__ import annotations

import json
import time
from collections.abc import Callable

import numpy as np

from trisect import _core
from trisect._config import CONFIG
from trisect.camera import Camera
from trisect.config import core_dict
from trisect.mesh import Mesh
from trisect.scene import Frame

Progress = Callable[[int, int], None]


def _no_progress(done: int, total: int) -> None:
    """Called by the core between cycles: running Python code here is what lets Ctrl-C (a
    pending KeyboardInterrupt) stop the C++ loop, so a callback is passed even without a bar."""


def simulate(mesh: Mesh, camera: Camera, cfg: dict, width: int, height: int,
             progress: Progress | None = None) -> dict:
    """Run the simulator on `mesh` seen by `camera` under configuration `cfg` (whose
    sim.clock_mhz is the clock the DRAM timing is converted at). Returns the core's dict
    (hit, t, u, v, triangle_id, cycles, cache_bits, bvh_nodes, ...) with `stats` parsed from
    its JSON and `wall_seconds` added."""
    v = np.ascontiguousarray(mesh.vertices, dtype=np.float32)
    f = np.ascontiguousarray(mesh.faces, dtype=np.uint32)
    bvh = CONFIG["bvh"]
    t0 = time.perf_counter()
    r = dict(_core.simulate(v, f, [float(x) for x in camera.eye], [float(x) for x in camera.target],
                            [float(x) for x in camera.up], float(camera.vfov), int(width), int(height),
                            core_dict(cfg), int(bvh["max_leaf_size"]), int(bvh["sah_bins"]),
                            progress or _no_progress))
    r["wall_seconds"] = time.perf_counter() - t0
    r["stats"] = json.loads(r.pop("stats_json"))
    return r


def frame_of(r: dict, camera: Camera, width: int, height: int) -> Frame:
    """The simulated per-ray results as the functional renderer's Frame (for shading)."""
    shape = (height, width)
    return Frame(hit=np.asarray(r["hit"], dtype=bool).reshape(shape), t=np.asarray(r["t"]).reshape(shape),
                 u=np.asarray(r["u"]).reshape(shape), v=np.asarray(r["v"]).reshape(shape),
                 triangle_id=np.asarray(r["triangle_id"]).reshape(shape), camera=camera, width=width,
                 height=height, stats={}, seconds=r["wall_seconds"])
