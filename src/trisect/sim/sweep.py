"""Design-space sweeps (`trisect sweep`): each point is one simulated frame of one
configuration; the result is one table per sweep (JSON and markdown) and its plot.

Every point's configuration is the base configuration (named configuration + --set) plus
the point's own values, loaded and validated like any other; every point runs at its own
unit clock (the synthesized fmax of its IU and TU, e.g. Fold 1 vs 2) unless --clock-mhz fixes
one for all. Every point is checked (synthesis lookup, budget) before the first one runs.
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from trisect import manifest
from trisect.camera import Camera
from trisect.config import load_config
from trisect.mesh import Mesh
from trisect.meshgen import terrain_camera, terrain_mesh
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
    prepared: Prepared | None = None


def row(p: Point, ev: Evaluation, triangles: int) -> dict:
    m, a, r = ev.metrics, ev.area, ev.result
    return {"point": p.label, "cycles": m["cycles"], "clock_mhz": m["clock_mhz"],
            "clock_source": ev.hardware.clock_source, "fps": m["fps"], "mb_s": m["external_mb_per_s"],
            "tu": m["utilization"]["traversal"], "iu": m["utilization"]["intersection"],
            "bus": m["utilization"]["dram_bus"], "node_hit": m["hit_rate"]["node"],
            "vertex_hit": m["hit_rate"]["vertex"], "culls_per_ray": m["per_ray"]["culls"],
            "area_mm2": a["total_mm2"] if a else None, "norm": m.get("normalized_fps_per_mm2"),
            "triangles": triangles, "sim_s": r["sim_seconds"]}


def plan(whats: list[str], config_name: str | None, sets: Sets, mesh: Mesh, camera: Camera,
         log: Callable[[str], None]) -> list[Point]:
    """The points of the sweeps `whats`; the scenes whose data is missing are skipped (logged)."""
    for w in whats:
        if w not in SWEEPS:
            raise ValueError(f"unknown sweep {w!r} (known: {', '.join(SWEEPS)})")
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
               progress: Callable[[str], tuple[Callable[[], None], Progress]] | None = None) -> dict[str, list[dict]]:
    """Run the points in order: first every check that needs no mesh file (synthesis lookup,
    and the budget of the points on the sweep's own scene), then each point, checking the
    budget of a point on another mesh just before it runs. `progress(label)` gives a point's
    (close, callback) pair of a progress display."""
    shared: dict[int, Workload] = {}  # the workload of the mesh the configuration points share

    def prep(p: Point, work: Workload) -> Prepared:
        return prepare(p.cfg, work, width, height, clock_mhz=clock_mhz, budget=budget,
                       what=f"sweep {p.sweep} point {p.label}")

    for p in points:
        if isinstance(p.mesh, Mesh):
            if id(p.mesh) not in shared:
                shared[id(p.mesh)] = workload(p.mesh, p.camera, width, height)
            p.prepared = prep(p, shared[id(p.mesh)])
        else:
            hardware(p.cfg, clock_mhz)  # the synthesis lookup now; the budget needs the mesh
    tables: dict[str, list[dict]] = {}
    said: set[str] = set()
    for p in points:
        mesh = p.mesh if isinstance(p.mesh, Mesh) else p.mesh()
        prepared = p.prepared or prep(p, workload(mesh, p.camera, width, height))
        close, cb = progress(f"{p.sweep} {p.label}") if progress else (lambda: None, None)
        try:
            ev = run_prepared(prepared, mesh, p.camera, width, height, cb)
        finally:
            close()
        r = row(p, ev, int(len(mesh.faces)))
        r["area_missing"] = ev.hardware.missing
        if p.sweep not in tables:
            log(f"sweep {p.sweep}:")
        if ev.hardware.missing and ev.hardware.missing not in said:
            said.add(ev.hardware.missing)
            log(f"  (area n/a where there is no synthesis result: {ev.hardware.missing})")
        tables.setdefault(p.sweep, []).append(r)
        area = "n/a" if r["area_mm2"] is None else f"{r['area_mm2']:.2f}"
        norm = "n/a" if r["norm"] is None else f"{r['norm']:.3f}"
        log(f"  {p.label:>16s}: {r['cycles']:>10,d} cycles {r['clock_mhz']:6.1f} MHz {r['fps']:8.2f} fps "
            f"{r['mb_s']:8.1f} MB/s TU {r['tu']:.0%} IU {r['iu']:.0%} bus {r['bus']:.0%} area {area} "
            f"norm {norm} ({r['sim_s']:.1f} s)")
    return tables


def markdown(tables: dict[str, list[dict]], title: str) -> str:
    def num(x, fmt):
        return "n/a" if x is None else format(x, fmt)

    md = [f"# {title}", ""]
    for w, rows in tables.items():
        md += [f"## {w}", "", "| point | cycles | MHz | fps | MB/s | TU | IU | bus | node hit | area mm^2 | "
               "norm fps/mm^2 |", "|---|---|---|---|---|---|---|---|---|---|---|"]
        for r in rows:
            md.append(f"| {r['point']} | {r['cycles']:,} | {r['clock_mhz']:.1f} | {r['fps']:.2f} | {r['mb_s']:.1f} | "
                      f"{r['tu']:.1%} | {r['iu']:.1%} | {r['bus']:.1%} | {r['node_hit']:.1%} | "
                      f"{num(r['area_mm2'], '.2f')} | {num(r['norm'], '.3f')} |")
        md.append("")
    missing = sorted({r["area_missing"] for rows in tables.values() for r in rows if r["area_missing"]})
    if missing:
        md += ["Points with area n/a have no synthesis result (the clock was given with --clock-mhz):", ""]
        md += [f"* {m}" for m in missing] + [""]
    return "\n".join(md)
