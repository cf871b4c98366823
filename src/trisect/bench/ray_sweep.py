"""`trisect bench ray`: how much faster a design-space sweep runs as Ray tasks.

A sweep of POINTS simulator points on one scene (default conference at 512x384; the points
are the default configuration at sim.threads = 8, 16, .., 64, so every point simulates a
whole conference-size frame) runs serially in this process and as Ray tasks on a local Ray
of --workers workers, --repeat times each, alternately. Both runs go through the same code
(trisect.sim.sweep.run_sweeps), only the backend differs, and neither shows per-point
progress bars (a line per finished point instead, unless --no-progress), so the two are
timed alike.

Reported: Ray's start-up, not counted in the Ray time (ray.init plus one warm-up task on
every worker: a tiny frame of the built-in scene, so that imports and first calls are done);
the serial and Ray wall times (medians); the speed-up serial / Ray; the ideal speed-up
min(workers, points); their ratio ideal / measured (target <= TARGET_RATIO); and the bound
that the points' own lengths put on any schedule (the longest point, and the serial time /
workers). The Ray tables must equal the serial ones byte for byte (as JSON), on every
repeat: a difference fails the bench.
"""
from __future__ import annotations

import json
import os
import statistics
import time
from collections.abc import Callable

from trisect.camera import Camera
from trisect.config import load_config
from trisect.mesh import Mesh
from trisect.parallel import SERIAL, Backend, run_tasks
from trisect.render import resolve
from trisect.sim.budget import Budget
from trisect.sim.evaluate import evaluate
from trisect.sim.sweep import Point, run_sweeps

POINTS = 8
THREADS = tuple(8 * (i + 1) for i in range(POINTS))  # 8 .. 64: conference-size frames of similar length
TARGET_RATIO = 1.2
WARM_S = 0.5  # each warm-up task holds its worker this long, so that every worker gets one


def points(config_name: str | None, sets: list, mesh: Mesh, camera: Camera) -> list[Point]:
    return [Point("threads", str(t), mesh, camera, load_config(config_name, list(sets) + [("sim", "threads", t)]))
            for t in THREADS]


def warm_up(_: int) -> str:
    """A worker's first task: one tiny simulated frame of the built-in scene (the imports and
    first calls every point's task needs), held WARM_S so that every worker gets one."""
    mesh, camera, _label = resolve("default", None)
    evaluate(mesh, camera, load_config(None, []), 8, 6, estimate=True)
    time.sleep(WARM_S)
    return str(os.getpid())


def start_ray(workers: int) -> tuple[float, int]:
    """A local Ray of `workers` CPUs, warmed up: (seconds it took, distinct worker processes)."""
    try:
        import ray
    except ImportError:
        raise ValueError("trisect bench ray needs Ray: pip install 'trisect[cluster]' (or pip install ray)") from None
    t0 = time.perf_counter()
    try:
        ray.init(num_cpus=workers, include_dashboard=False, log_to_driver=True, configure_logging=False)
    except (ConnectionError, RuntimeError, ValueError) as exc:
        raise RuntimeError(f"cannot start a local Ray: {str(exc).splitlines()[0]}") from None
    out = run_tasks(warm_up, list(range(workers)), [f"warm-up {i}" for i in range(workers)], Backend(ray=True),
                    progress=False)
    bad = [o.error for o in out if not o.ok]
    if bad:
        raise RuntimeError(f"a Ray worker failed to start: {bad[0]}")
    return time.perf_counter() - t0, len({o.value for o in out})


def stop_ray() -> None:
    import ray

    ray.shutdown()


def _timed(pts: list[Point], width: int, height: int, clock_mhz: float | None, budget: Budget, be: Backend,
           log: Callable[[str], None]) -> tuple[float, str, dict[str, float]]:
    """(wall seconds, the tables as JSON, each point's simulation seconds) of one sweep run."""
    sim_s: dict[str, float] = {}
    t0 = time.perf_counter()
    tables, failed = run_sweeps(pts, width, height, clock_mhz=clock_mhz, budget=budget, log=log, backend=be,
                                sim_seconds=sim_s)
    wall = time.perf_counter() - t0
    if failed:
        raise RuntimeError(f"sweep point failed ({be.name}): {failed[0]}")
    return wall, json.dumps(tables, sort_keys=True), sim_s


def run(mesh: Mesh, camera: Camera, scene: str, config_name: str | None, sets: list, width: int, height: int, *,
        workers: int, repeat: int, clock_mhz: float | None, budget: Budget, log: Callable[[str], None],
        point_lines: bool = True) -> dict:
    """The bench's report (see the module's doc); `point_lines` logs every finished point."""
    if workers < 1:
        raise ValueError(f"--workers must be at least 1, got {workers}")
    if repeat < 1:
        raise ValueError(f"--repeat must be at least 1, got {repeat}")
    pts = points(config_name, sets, mesh, camera)
    log(f"trisect bench ray: {len(pts)} points ({scene} {width}x{height}, sim.threads "
        f"{', '.join(p.label for p in pts)}), {repeat} repeats, serial vs a local Ray of {workers} workers")
    startup_s, distinct = start_ray(workers)
    log(f"Ray start-up: {startup_s:.1f} s (ray.init + a warm-up task on each of {distinct} worker processes)")
    serial_s, ray_s, tables, point_s = [], [], [], {}
    try:
        for r in range(repeat):
            for name, be, walls in (("serial", SERIAL, serial_s), ("Ray", Backend(ray=True), ray_s)):
                def point_log(line: str, tag=f"{name} {r + 1}/{repeat}") -> None:
                    if point_lines and not line.startswith("sweep "):  # not the sweep's heading
                        log(f"    {tag} {line.strip()}")
                wall, tab, sim_s = _timed(pts, width, height, clock_mhz, budget, be, point_log)
                walls.append(wall)
                tables.append(tab)
                for k, v in sim_s.items():
                    point_s.setdefault(k, []).append(v)
                log(f"  {name} run {r + 1}/{repeat}: {wall:6.1f} s (points' simulations "
                    f"{min(sim_s.values()):.1f} .. {max(sim_s.values()):.1f} s)")
    finally:
        stop_ray()
    identical = all(t == tables[0] for t in tables)
    serial, on_ray = statistics.median(serial_s), statistics.median(ray_s)
    ideal = min(workers, len(pts))
    speedup = serial / on_ray
    point_median = {k.split(" ", 1)[1]: round(statistics.median(v), 2) for k, v in point_s.items()}
    longest = max(point_median.values())
    report = {
        "scene": scene, "width": width, "height": height, "config_name": config_name or "default",
        "point_parameter": "sim.threads", "points": [p.label for p in pts], "workers": workers,
        "distinct_worker_processes": distinct, "repeat": repeat,
        "ray_startup_s": round(startup_s, 2),
        # to 0.1 ms: the speed-up must follow from the stored medians even for tiny points
        "serial_s": [round(x, 4) for x in serial_s], "ray_s": [round(x, 4) for x in ray_s],
        "serial_median_s": round(serial, 4), "ray_median_s": round(on_ray, 4),
        "point_simulation_median_s": point_median,
        # no schedule of these points on `ideal` workers can end sooner than this
        "schedule_bound_s": round(max(longest, serial / ideal), 2),
        "speedup": round(speedup, 3), "ideal_speedup": ideal, "ratio_to_ideal": round(ideal / speedup, 3),
        "target_ratio": TARGET_RATIO, "tables_identical": identical,
    }
    report["met"] = identical and report["ratio_to_ideal"] <= TARGET_RATIO
    return report
