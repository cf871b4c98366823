"""Derived numbers of one simulated frame (docs/simulator.md "Statistics and metrics")."""
from __future__ import annotations


def metrics(r: dict, cfg: dict, clock_mhz: float, width: int, height: int) -> dict:
    """fps, rates, utilizations, hit rates, bandwidth and the traversal : intersection :
    culling ratio of the frame `r` (trisect.sim.run.simulate) at `clock_mhz`."""
    s = r["stats"]
    if abs(s["config.clock_mhz"] - clock_mhz) > 1e-9 * clock_mhz:
        raise ValueError(f"metrics at {clock_mhz} MHz of a frame simulated at {s['config.clock_mhz']} MHz "
                         "(the DRAM timing depends on the clock)")
    cycles = max(int(s["cycles"]), 1)
    units = int(s["units"])
    fps = clock_mhz * 1e6 / cycles
    rays = width * height

    def rate(hits: str, accesses: str) -> float:
        return s[hits] / s[accesses] if s[accesses] else 0.0

    tests, steps, culls = s["iu.tests"], s["tu.steps"], s["iu.culls"]
    return {
        "cycles": cycles,
        "clock_mhz": clock_mhz,
        "fps": fps,
        "mrays_per_s": rays * fps / 1e6,
        "tests_per_s": tests * fps,
        "node_steps_per_s": steps * fps,
        "culls_per_s": culls * fps,
        "utilization": {
            "traversal": steps / (cycles * units * cfg["sim"]["traversal_units"]),
            "intersection": s["iu.busy_cycles"] / (cycles * units),
            "ray_generator": s["raygen.busy_cycles"] / (cycles * units),
            "threads": s["sched.thread_busy_cycles"] / (cycles * units * cfg["sim"]["threads"]),
            # bytes moved / (cycles x cap): the share of the bus capacity used
            "dram_bus": s["dram.bytes"] / (cycles * s["config.dram_bytes_per_cycle"]),
        },
        "hit_rate": {c: rate(f"{c}_cache.hits", f"{c}_cache.accesses") for c in ("node", "index", "vertex")},
        "external_bytes": s["dram.bytes"],
        "external_mb_per_s": s["dram.bytes"] * fps / 1e6,
        "ratio_traversal_intersection_culling": [steps / tests if tests else 0.0, 1.0,
                                                 culls / tests if tests else 0.0],
        "per_ray": {"node_steps": steps / rays, "tests": tests / rays, "culls": culls / rays},
        "units": units,
    }


def normalized_fps_per_mm2(fps: float, width: int, height: int, area_mm2: float) -> float:
    """The paper's Table 3: fps x pixels / (1024 x 768) / area (mm^2 at 130 nm)."""
    return fps * (width * height) / (1024 * 768) / area_mm2
