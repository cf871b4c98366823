"""Design-space sweeps (`trisect sweep`): each point is one simulated frame of one
configuration; the result is one table per sweep (JSON and markdown) and its plot.

Every point's configuration is the base configuration (named configuration + --set) plus
the point's own values, loaded and validated like any other; every point runs at its own
unit clock (the synthesized fmax of its IU and TU, e.g. Fold 1 vs 2) unless --clock-mhz fixes
one for all. Every point is checked (synthesis lookup, budget) before the first one runs.
The points are independent tasks (trisect.parallel): in turn, or as Ray tasks; the tables
do not depend on which (the wall time of a point is logged, not stored).
"""
from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass

from trisect import manifest
from trisect.camera import Camera
from trisect.config import load_config
from trisect.mesh import Mesh
from trisect.meshgen import terrain_camera, terrain_mesh
from trisect.parallel import SERIAL, Backend, Outcome, failures, run_tasks
from trisect.sim.budget import Budget, Workload, workload
from trisect.sim.evaluate import Evaluation, Prepared, prepare, run_prepared
from trisect.sim.hardware import hardware
from trisect.sim.run import Progress

SWEEPS = {
    "threads": "sim.threads 1..64 (latency hiding: fps vs threads)",
    "fold": "iu.fold 1, 2",
    "packet": "sim.packet_width 1, 2, 4, 8 at ~32 rays in flight (threads = 32 / rays per packet)",
    "cache": "all three caches scaled x1/8 .. x8 (MB/s vs cache size)",
    "stack": "sim.stack_entries 1..16 on-chip entries per thread stack (spill traffic vs SRAM)",
    "units": "1..32 units sharing one bus at the config's bus, 1..256 at 40 GB/s (where it saturates)",
    "scenes": "fps against triangle count over the six scenes",
    "tessellation": "one generated surface (rolling terrain) tessellated from 2k to 2M triangles, same camera: "
                    "fps against triangle count with the picture unchanged",
}
SCENES = ("office", "conference", "bunny", "sponza", "sibenik", "dragon")
TERRAIN_SIZES = (32, 64, 128, 256, 512, 1024)   # quads per side: 2k .. 2M triangles
BUS_40_GBPS = 40.0                              # the paper's bus for "dozens of units"

Sets = list[tuple[str, str, object]]


def config_points(what: str, base: dict) -> list[tuple[str, Sets]]:
    """(label, overrides) of the points of a configuration sweep."""
    if what == "threads":
        return [(str(t), [("sim", "threads", t)]) for t in (1, 2, 4, 8, 16, 32, 64)]
    if what == "fold":
        return [(str(f), [("iu", "fold", f)]) for f in (1, 2)]
    if what == "packet":
        return [(str(p), [("sim", "packet_width", p), ("sim", "threads", max(1, 32 // (p * p)))])
                for p in (1, 2, 4, 8)]
    if what == "cache":
        pts = []
        for k in (-3, -2, -1, 0, 1, 2, 3):
            sets = []
            for c in ("node", "index", "vertex"):
                cc = base["cache"][c]
                sets.append((f"cache.{c}", "size_bytes",
                             max(cc["line_bytes"] * cc["ways"], int(cc["size_bytes"] * 2.0 ** k))))
            pts.append((str(sum(v for _, _, v in sets)), sets))
        return pts
    if what == "stack":
        return [(str(n), [("sim", "stack_entries", n)]) for n in (1, 2, 4, 8, 16)]
    if what == "units":
        pts = []
        for bus in (base["dram"]["bandwidth_gbps"], BUS_40_GBPS):
            # beyond 32 on the 40 GB/s bus: to find where it saturates
            for n in (1, 2, 4, 8, 16, 32) + ((64, 128, 256) if bus == BUS_40_GBPS else ()):
                pts.append((f"{n}@{bus:g}GB/s", [("sim", "units", n), ("dram", "bandwidth_gbps", float(bus))]))
        return pts
    raise ValueError(f"unknown sweep {what!r} (known: {', '.join(SWEEPS)})")


@dataclass
class Point:
    sweep: str
    label: str
    mesh: Mesh | Callable[[], Mesh]   # a callable: loaded when the point runs
    camera: Camera
    cfg: dict


def row(label: str, ev: Evaluation, triangles: int) -> dict:
    m, a = ev.metrics, ev.area
    return {"point": label, "cycles": m["cycles"], "clock_mhz": m["clock_mhz"],
            "clock_source": ev.hardware.clock_source, "fps": m["fps"], "mb_s": m["external_mb_per_s"],
            "tu": m["utilization"]["traversal"], "iu": m["utilization"]["intersection"],
            "bus": m["utilization"]["dram_bus"], "node_hit": m["hit_rate"]["node"],
            "vertex_hit": m["hit_rate"]["vertex"], "culls_per_ray": m["per_ray"]["culls"],
            "area_mm2": a["total_mm2"] if a else None, "norm": m.get("normalized_fps_per_mm2"),
            "triangles": triangles, "area_missing": ev.hardware.missing,
            "simulator_only": list(ev.hardware.simulator_only)}


@dataclass
class PointTask:
    """One point as a task: everything it needs, plain data (a Ray task pickles it)."""
    sweep: str
    label: str
    mesh: Mesh | Callable[[], Mesh]
    camera: Camera
    width: int
    height: int
    prepared: Prepared | None          # None: prepared in the task once its mesh is loaded
    cfg: dict
    clock_mhz: float | None
    budget: Budget


def run_point(task: PointTask, progress=None) -> dict:
    """The task of one point: {"row": table row, "sim_s": wall seconds of the simulation}."""
    mesh = task.mesh if isinstance(task.mesh, Mesh) else task.mesh()
    prepared = task.prepared or prepare(task.cfg, workload(mesh, task.camera, task.width, task.height),
                                        task.width, task.height, clock_mhz=task.clock_mhz, budget=task.budget,
                                        what=f"sweep {task.sweep} point {task.label}", unit=False)
    close, cb = progress(f"{task.sweep} {task.label}") if progress else (lambda: None, None)
    try:
        ev = run_prepared(prepared, mesh, task.camera, task.width, task.height, cb)
    finally:
        close()
    return {"row": row(task.label, ev, int(len(mesh.faces))), "sim_s": ev.result["sim_seconds"]}


def check_sweeps(whats: list[str]) -> None:
    """ValueError unless `whats` names at least one sweep and only known ones."""
    if not whats:
        raise ValueError(f"the list of sweeps is empty (known: {', '.join(SWEEPS)})")
    for w in whats:
        if w not in SWEEPS:
            raise ValueError(f"unknown sweep {w!r} (known: {', '.join(SWEEPS)})")


def plan(whats: list[str], config_name: str | None, sets: Sets, mesh: Mesh, camera: Camera,
         log: Callable[[str], None]) -> list[Point]:
    """The points of the sweeps `whats`; the scenes whose data is missing are skipped (logged)."""
    check_sweeps(whats)
    base = load_config(config_name, sets)
    points = []
    for w in whats:
        if w == "tessellation":
            points += [Point(w, f"{2 * n * n} tris", (lambda n=n: terrain_mesh(n)), terrain_camera(), base)
                       for n in TERRAIN_SIZES]
        elif w == "scenes":
            for name in SCENES:
                e = manifest.get_scene(name)
                if e.path is None or not e.path.exists():
                    log(f"sweep scenes: {name} skipped ({e.path} not found)")
                    continue
                points.append(Point(w, name, e.load, e.camera(), base))
        else:
            points += [Point(w, tag, mesh, camera, load_config(config_name, list(sets) + pts))
                       for tag, pts in config_points(w, base)]
    return points


def run_sweeps(points: list[Point], width: int, height: int, *, clock_mhz: float | None,
               budget: Budget, log: Callable[[str], None],
               progress: Callable[[str], tuple[Callable[[], None], Progress]] | None = None,
               backend: Backend = SERIAL,
               sim_seconds: dict[str, float] | None = None) -> tuple[dict[str, list[dict]], list[str]]:
    """Run the points: first every check that needs no mesh file (synthesis lookup, and the
    budget of the points on the sweep's own scene), then each point as a task (a point on
    another mesh checks its budget when its mesh is loaded). `progress(label)` gives a
    point's (close, callback) pair of a progress display (serial runs). Returns the tables
    (failed points left out) and the failures ('sweep point: error'); `sim_seconds`, when
    given, gets each finished point's simulation wall seconds ('sweep point': s)."""
    shared: dict[int, Workload] = {}  # the workload of the mesh the configuration points share
    tasks = []
    for p in points:
        prepared = None
        if isinstance(p.mesh, Mesh):
            if id(p.mesh) not in shared:
                shared[id(p.mesh)] = workload(p.mesh, p.camera, width, height)
            prepared = prepare(p.cfg, shared[id(p.mesh)], width, height, clock_mhz=clock_mhz, budget=budget,
                               what=f"sweep {p.sweep} point {p.label}", unit=False)
        else:
            hardware(p.cfg, clock_mhz, unit=False)  # the synthesis lookup now; the budget needs the mesh
        tasks.append(PointTask(p.sweep, p.label, p.mesh, p.camera, width, height, prepared, p.cfg,
                               clock_mhz, budget))
    said: set[str] = set()
    logged: set[str] = set()

    def done(o: Outcome) -> None:
        sweep = o.label.split(" ", 1)[0]
        if sweep not in logged:
            logged.add(sweep)
            log(f"sweep {sweep}:")
        if not o.ok:
            log(f"  {o.label.split(' ', 1)[1]:>16s}: FAILED: {o.error}")
            return
        r = o.value["row"]
        if sim_seconds is not None:
            sim_seconds[o.label] = o.value["sim_s"]
        if r["simulator_only"]:
            if (sweep, "simulator only") not in said:
                said.add((sweep, "simulator only"))
                log("  (every point's clock and area are the estimate, IU + TU node step synthesized and the rest "
                    "modelled, so that the points compare on one basis; points marked 'sim only' use settings no "
                    "RTL implements: no area or normalized figure)")
        elif r["area_missing"] and r["area_missing"] not in said:
            said.add(r["area_missing"])
            log(f"  (area n/a where there is no synthesis result: {r['area_missing']})")
        area = "n/a" if r["area_mm2"] is None else f"{r['area_mm2']:.2f}"
        norm = "n/a" if r["norm"] is None else f"{r['norm']:.3f}"
        log(f"  {r['point']:>16s}: {r['cycles']:>10,d} cycles {r['clock_mhz']:6.1f} MHz {r['fps']:8.2f} fps "
            f"{r['mb_s']:8.1f} MB/s TU {r['tu']:.0%} IU {r['iu']:.0%} bus {r['bus']:.0%} area {area} "
            f"norm {norm} ({o.value['sim_s']:.1f} s)" + (" sim only" if r["simulator_only"] else ""))

    fn = functools.partial(run_point, progress=progress) if not backend.ray else run_point
    outcomes = run_tasks(fn, tasks, [f"{t.sweep} {t.label}" for t in tasks], backend, on_done=done,
                         progress=progress is not None)
    tables: dict[str, list[dict]] = {}
    for t, o in zip(tasks, outcomes):
        if o.ok:
            tables.setdefault(t.sweep, []).append(o.value["row"])
    return tables, failures(outcomes)


def markdown(tables: dict[str, list[dict]], title: str) -> str:
    def num(x, fmt):
        return "n/a" if x is None else format(x, fmt)

    md = [f"# {title}", ""]
    for w, rows in tables.items():
        md += [f"## {w}", "", "| point | cycles | MHz | fps | MB/s | TU | IU | bus | node hit | area mm^2 | "
               "norm fps/mm^2 |", "|---|---|---|---|---|---|---|---|---|---|---|"]
        for r in rows:
            md.append(f"| {r['point']}{' (sim only)' if r['simulator_only'] else ''} | {r['cycles']:,} | {r['clock_mhz']:.1f} | {r['fps']:.2f} | {r['mb_s']:.1f} | "
                      f"{r['tu']:.1%} | {r['iu']:.1%} | {r['bus']:.1%} | {r['node_hit']:.1%} | "
                      f"{num(r['area_mm2'], '.2f')} | {num(r['norm'], '.3f')} |")
        md.append("")
    md += ["Every point's clock and area are the estimate (the synthesized IU and TU node step, the rest "
           "modelled: docs/simulator.md \"Area model\"), so that the points compare on one basis; the measured "
           "unit (`trisect sim`, `trisect bench paper`) is far larger and slower.", ""]
    only = sorted({"; ".join(r["simulator_only"]) for rows in tables.values() for r in rows if r["simulator_only"]})
    if only:
        md += ["Points marked (sim only) use settings no RTL implements (config/trisect.toml `hardware`); "
               "they are for exploration, with no area or normalized figure:", ""]
        md += [f"* {m}" for m in only] + [""]
    missing = sorted({r["area_missing"] for rows in tables.values() for r in rows
                      if r["area_missing"] and not r["simulator_only"]})
    if missing:
        md += ["Points with area n/a have no synthesis result (the clock was given with --clock-mhz):", ""]
        md += [f"* {m}" for m in missing] + [""]
    return "\n".join(md)
