"""What a run will cost, estimated before it starts, and the budget it must fit.

Simulated cycles: every node step and every ray-triangle test (and, with culling, two cull
requests per packet node visit) is charged as if it ran alone: its unit's latency, every cache
missed (a node fetch and a stack spill and refill per step; two index lines and six vertex
lines per test), each miss paying the DRAM latency and its bytes at the bus cap, plus one
cycle per ray for the ray generator. Real runs overlap all of this across threads, so the
estimate is far above the simulated cycle count (tests/test_sim.py checks that it is above
it on a table of configurations). The numbers of node steps and tests per ray come from the
functional renderer on a small image of the same view (at most PILOT_RAYS rays).

Memory: the simulator's per-ray state, per-triangle BVH and copies, per-unit thread stacks
and cache tags, at the sizes below, which bound what the C++ structures and the outputs
(arrays, shaded image) take; tests/test_sim.py checks a run's peak RSS against it.

Budget (docs/simulator.md "Budget"): DEFAULT_MAX_CYCLES simulated cycles and
DEFAULT_MAX_MEMORY_GB of memory; a run estimated above either is refused before it starts
with a message naming the option that raises the limit (--max-cycles, --max-memory-gb).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from trisect import _core
from trisect._config import CONFIG
from trisect.camera import Camera
from trisect.config import core_dict
from trisect.errors import UserError
from trisect.mesh import Mesh
from trisect.scene import Scene

DEFAULT_MAX_CYCLES = 1e10
DEFAULT_MAX_MEMORY_GB = 4.0
PILOT_RAYS = 64 * 48
# Memory sizes, bytes (above the C++ structures: camera ray, ray state, hit record, packet
# lists; the output arrays; the shaded image and its float intermediate).
RAY_BYTES = 512
TRIANGLE_BYTES = 128     # vertex and index copies, BVH nodes, triangle reordering
THREAD_BYTES = 1024      # a thread's registers and reserved request list
CACHE_LINE_BYTES = 32    # tag, fill time, replacement stamp and in-flight record of one line


class BudgetExceeded(UserError):
    """A run estimated above the budget; the message says which limit and how to raise it."""


@dataclass(frozen=True)
class Workload:
    """Node steps and ray-triangle tests per primary ray of one view of one mesh."""
    steps_per_ray: float
    tests_per_ray: float
    triangles: int


def workload(mesh: Mesh, camera: Camera, width: int, height: int) -> Workload:
    """Measure the per-ray work with the functional renderer on at most PILOT_RAYS rays of
    the same view (same aspect ratio)."""
    scale = min(1.0, math.sqrt(PILOT_RAYS / (width * height)))
    w, h = max(1, round(width * scale)), max(1, round(height * scale))
    st = Scene.from_mesh(mesh).render(camera, w, h).stats
    return Workload(st["node_steps"] / (w * h), st["tri_tests"] / (w * h), int(len(mesh.faces)))


@dataclass(frozen=True)
class Estimate:
    rays: int
    cycles: float
    memory_bytes: float

    def as_dict(self) -> dict:
        return {"rays": self.rays, "cycles": self.cycles, "memory_bytes": self.memory_bytes}


def _lines(nbytes: int, line: int) -> int:
    return -(-nbytes // line) * line


def estimate(work: Workload, cfg: dict, width: int, height: int) -> Estimate:
    """The estimate of a run of `cfg` (its sim.clock_mhz set) on `work` at width x height."""
    timing = _core.sim_timing(core_dict(cfg))
    s, c, bvh = cfg["sim"], cfg["cache"], CONFIG["bvh"]
    rays, p2 = width * height, s["packet_width"] ** 2
    dram, bpc = timing["dram_latency_cycles"], timing["dram_bytes_per_cycle"]
    entry = 4 + -(-p2 // 8) + 4 * p2
    step_bytes = _lines(bvh["node_bytes"], c["node"]["line_bytes"]) + 2 * entry
    test_bytes = 2 * c["index"]["line_bytes"] + 6 * c["vertex"]["line_bytes"]
    step = timing["tu_latency"] + c["node"]["hit_latency"] + 2 * dram + step_bytes / bpc
    test = (timing["latency"] + c["index"]["hit_latency"] + c["vertex"]["hit_latency"]
            + 2 * dram + test_bytes / bpc)
    steps, tests = rays * work.steps_per_ray, rays * work.tests_per_ray
    culls = 2 * steps / p2 if cfg["iu"]["cull"] and p2 > 1 else 0.0
    cycles = rays + steps * step + tests * test + culls * timing["cull_latency"]
    lines = sum(c[k]["size_bytes"] // c[k]["line_bytes"] for k in ("node", "index", "vertex"))
    per_unit = (s["threads"] * (cfg["traversal"]["stack_depth"] * (12 + 4 * p2) + THREAD_BYTES)
                + lines * CACHE_LINE_BYTES)
    memory = rays * RAY_BYTES + work.triangles * TRIANGLE_BYTES + s["units"] * per_unit
    return Estimate(rays, float(cycles), float(memory))


@dataclass(frozen=True)
class Budget:
    max_cycles: float = DEFAULT_MAX_CYCLES
    max_memory_gb: float = DEFAULT_MAX_MEMORY_GB

    def check(self, est: Estimate, what: str = "the run") -> None:
        """BudgetExceeded, naming every limit `est` is above, when there is one."""
        over = []
        if est.cycles > self.max_cycles:
            over.append(f"{est.cycles:.3g} simulated cycles (budget {self.max_cycles:.3g}, --max-cycles)")
        if est.memory_bytes > self.max_memory_gb * 1e9:
            over.append(f"{est.memory_bytes / 1e9:.3g} GB of memory (budget {self.max_memory_gb:g} GB, "
                        "--max-memory-gb)")
        if over:
            raise BudgetExceeded(f"{what} is estimated at {' and '.join(over)}; raise the budget with the "
                                 "option named, or make the run smaller (docs/simulator.md \"Budget\")")
