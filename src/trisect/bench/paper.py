"""`trisect bench paper`: the paper's six-scene experiment on the cycle-level simulator.

The six scenes of ../shared/data/meshes at 512x384 with the manifest's cameras through the
simulator; a report (Markdown + JSON + PNG plots) with Table 1 (fps, external MB/s) and Table 3
(normalized fps/mm^2 = fps x pixels / (1024 x 768) / area at 130 nm) beside the paper's values
(SPEC.md), per-scene cycles, Mrays/s, tests/s, node steps/s, utilizations, hit rates and the
traversal : intersection : culling ratio, and each camera's screen coverage (the fraction of
the primary rays that hit the scene, `hit_fraction` in the JSON as in `trisect render --stats`):
frame rate and bandwidth follow the camera as much as the mesh, so a row is only comparable to
the paper's when both frames are filled alike. The paper's human body, tree and skull could not
be obtained; sponza, sibenik and dragon stand in for them (SPEC 2.5).

Targets checked on conference (issue 4): simulation <= TARGET_WALL_S wall (aim AIM_WALL_S,
ratio to embreex's single-thread time for the same rays printed); normalized fps/mm^2 >=
2 x 1.101; IU utilization >= 85 %; external bandwidth <= 254.17 MB/s.
"""
from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from trisect import manifest
from trisect.bench import ecp5
from trisect.bench.embree import Embree
from trisect.outputs import AtomicGroup
from trisect.sim.budget import Budget, workload
from trisect.sim.evaluate import Evaluation, prepare, run_prepared
from trisect.sim.hardware import hardware
from trisect.sim.plots import FigureFiles, pyplot
from trisect.sim.run import simulate

SCENES = ("office", "conference", "bunny", "sponza", "sibenik", "dragon")
# Paper, Table 1 (512x384, primary rays) and Table 3 (normalized fps/mm^2, this design).
PAPER = {
    "office": {"scene": "office", "fps": 22.69, "mb_s": 121.39, "norm": 1.971},
    "conference": {"scene": "conference", "fps": 12.76, "mb_s": 254.17, "norm": 1.101},
    "bunny": {"scene": "bunny", "fps": 24.65, "mb_s": 249.03, "norm": 2.1388},
    "sponza": {"scene": "human body", "fps": 36.46, "mb_s": 188.97, "norm": None},
    "sibenik": {"scene": "tree", "fps": 27.48, "mb_s": 425.24, "norm": None},
    "dragon": {"scene": "skull", "fps": 58.43, "mb_s": 78.95, "norm": None},
}
TARGET_NORM = 2 * PAPER["conference"]["norm"]
SECOND_LIB = "sg13g2"  # the project's second 130 nm library: the paper's is unknown, so a range
TARGET_IU = 0.85
TARGET_MB_S = PAPER["conference"]["mb_s"]
TARGET_WALL_S = 30.0
AIM_WALL_S = 5.0


def coverage(hit: np.ndarray) -> float:
    """Screen coverage of a frame: the fraction of its primary rays that hit the scene. A
    frame half background does half the work, so fps and MB/s are read beside it."""
    if hit.size == 0:
        raise ValueError("coverage of an empty frame")
    return float(np.count_nonzero(hit) / hit.size)


def simulate_scene(name: str, cfg: dict, width: int, height: int, *, clock_mhz: float | None, budget: Budget,
                   embree: bool, repeat: int, log: Callable[[str], None], estimate: bool = False) -> dict:
    """One scene: the evaluation, `repeat` runs for the timing median (each must give the
    same frame), and optionally embreex's single-thread time for the same rays."""
    entry = manifest.get_scene(name)
    t0 = time.perf_counter()
    mesh = entry.load()
    load_s = time.perf_counter() - t0
    cam = entry.camera()
    p = prepare(cfg, workload(mesh, cam, width, height), width, height, clock_mhz=clock_mhz, budget=budget,
                what=f"scene {name}", estimate=estimate)
    ev: Evaluation = run_prepared(p, mesh, cam, width, height)
    r = ev.result
    walls = [r["sim_seconds"]]
    for _ in range(repeat - 1):
        r2 = simulate(mesh, cam, p.cfg, width, height)
        walls.append(r2["sim_seconds"])
        if r2["stats"] != r["stats"] or not np.array_equal(r2["t"], r["t"]):
            raise RuntimeError(f"{name}: the simulator is not deterministic (two runs differ)")
    m = ev.metrics
    other = {}
    if not ev.hardware.estimated and clock_mhz is None:
        # the same frame on the second library's unit (its own clock and area): the range
        q = prepare(cfg, workload(mesh, cam, width, height), width, height, budget=budget, lib=SECOND_LIB,
                    what=f"scene {name} ({SECOND_LIB})")
        e2 = run_prepared(q, mesh, cam, width, height)
        m2 = e2.metrics
        other[SECOND_LIB] = {"clock_mhz": m2["clock_mhz"], "cycles": m2["cycles"], "fps": m2["fps"],
                             "mb_s": m2["external_mb_per_s"], "area_mm2": e2.area["total_mm2"],
                             "norm": m2["normalized_fps_per_mm2"], "clock_source": e2.hardware.clock_source,
                             "macros_estimated": True}
    res = {"scene": name, "triangles": int(len(mesh.faces)), "metrics": m, "area": ev.area,
           "area_missing": ev.hardware.missing, "clock_source": ev.hardware.clock_source,
           "estimate": ev.estimate.as_dict(), "counters": r["stats"], "bvh_nodes": r["bvh_nodes"],
           "bvh_depth": r["bvh_depth"], "sim_seconds": float(np.median(walls)), "sim_seconds_runs": walls,
           "build_seconds": r["build_seconds"], "load_seconds": load_s,
           "hit_fraction": coverage(r["hit"]), "other_libraries": other}
    if embree:
        o, d = cam.rays(width, height)
        e = Embree(mesh.vertices, mesh.faces)
        ts = []
        for _ in range(max(repeat, 1)):
            t1 = time.perf_counter()
            e.trace(o, d, threads=1)
            ts.append(time.perf_counter() - t1)
        res["embree_trace_seconds"] = float(np.median(ts))
    norm = m.get("normalized_fps_per_mm2")
    log(f"  {name:11s} {res['triangles']:>7d} tris, coverage {res['hit_fraction']:4.0%}: {m['cycles']:>10,d} "
        f"cycles, {m['fps']:7.2f} fps, {m['external_mb_per_s']:7.1f} MB/s, IU {m['utilization']['intersection']:.1%}, "
        f"TU {m['utilization']['traversal']:.1%}, norm {'n/a' if norm is None else f'{norm:.3f}/mm2'}"
        + "".join(f" ({lib} {o['norm']:.3f} at {o['clock_mhz']:.1f} MHz)" for lib, o in other.items()) + ", "
        f"sim {res['sim_seconds']:.2f} s ({m['cycles'] / res['sim_seconds'] / 1e6:.1f} Mcycles/s)"
        + (f", embreex 1 thread {res['embree_trace_seconds']:.2f} s" if embree else ""))
    return res


def _fmt(x, nd=2):
    return "n/a" if x is None else f"{x:.{nd}f}"


def markdown(results: list[dict], cfg_name: str, targets: list[dict], width: int, height: int,
             fpga: dict | None = None) -> str:
    first = results[0]
    area, m0 = first["area"], first["metrics"]
    L = [f"# trisect vs the paper: six scenes at {width}x{height} (`trisect bench paper`)", "",
         f"Configuration `{cfg_name}`; clock {m0['clock_mhz']:.1f} MHz ({first['clock_source']}). "]
    if area and not area["estimated"]:
        L[-1] += (f"Area {area['total_mm2']:.3f} mm^2 = logic {area['logic_mm2']:.3f} (standard cells "
                  f"{area['logic_cells_mm2']:.3f} / placement utilization {area['placement_utilization']}) + "
                  f"SRAM {area['sram_mm2']:.3f} ({area['sram_macros']} macros at their LEF area), from the "
                  f"{area['area_source']}.")
    elif area:
        L[-1] += (f"Area {area['total_mm2']:.3f} mm^2 = logic {area['logic_mm2']:.3f} ({area['area_source']}; "
                  f"placement utilization {area['placement_utilization']}) + SRAM {area['sram_mm2']:.3f} "
                  f"(caches {sum(area['cache_bits']):,} bits at {area['sram_um2_per_bit']} um^2/bit, stacks and "
                  f"ray state {area['stack_bits'] + area['ray_state_bits']:,} bits at "
                  f"{area['sram_2p_um2_per_bit']} um^2/bit; {area['sram_source']}).")
    else:
        L[-1] += f"No area and no normalized fps/mm^2: {first['area_missing']}."
    L += ["", "The paper's human body, tree and skull could not be obtained; sponza, sibenik and dragon stand in "
          "(their paper columns are the originals' numbers, not the same scenes).", "",
          "## Table 1: frame rate and external bandwidth", "",
          "| scene | triangles | fps (ours) | fps (paper) | MB/s (ours) | MB/s (paper) |", "|---|---|---|---|---|---|"]
    for r in results:
        p, m = PAPER[r["scene"]], r["metrics"]
        L.append(f"| {r['scene']} (paper: {p['scene']}) | {r['triangles']:,} | {m['fps']:.2f} | {p['fps']:.2f} | "
                 f"{m['external_mb_per_s']:.1f} | {p['mb_s']:.2f} |")
    second = any(r.get("other_libraries") for r in results)
    L += ["", "## Table 3: normalized fps/mm^2 = fps x pixels/(1024x768) / area (130 nm)", ""]
    if second:
        o = next(r["other_libraries"][SECOND_LIB] for r in results if r.get("other_libraries"))
        L += [f"Two 130 nm libraries, the paper's being unknown: SKY130 HD (above) and {SECOND_LIB} (the whole "
              f"unit's {SECOND_LIB} synthesis: {o['clock_mhz']:.1f} MHz, {o['area_mm2']:.3f} mm^2, its SRAM the "
              "SKY130 macros' LEF area, an estimate; each frame simulated at that clock).", "",
              f"| scene | ours, SKY130 HD | ours, {SECOND_LIB} | paper (this design) | ratio |", "|---|---|---|---|---|"]
    else:
        L += ["| scene | ours | paper (this design) | ratio |", "|---|---|---|---|"]
    for r in results:
        p, ours = PAPER[r["scene"]], r["metrics"].get("normalized_fps_per_mm2")
        two = (r.get("other_libraries") or {}).get(SECOND_LIB, {}).get("norm")
        ratio = ours / p["norm"] if p["norm"] and ours is not None else None
        if second:
            lo = two / p["norm"] if p["norm"] and two is not None else None
            span = f"{_fmt(lo)}x .. {_fmt(ratio)}x" if ratio and lo else _fmt(ratio)
            L.append(f"| {r['scene']} | {_fmt(ours, 3)} | {_fmt(two, 3)} | {_fmt(p['norm'], 3)} | {span} |")
        else:
            L.append(f"| {r['scene']} | {_fmt(ours, 3)} | {_fmt(p['norm'], 3)} | {_fmt(ratio)}{'x' if ratio else ''} |")
    L += ["", "## Per scene", "",
          "| scene | coverage | cycles/frame | Mrays/s | M tests/s | M node steps/s | TU util | IU util | DRAM bus | "
          "node/index/vertex hit | trav : int : cull | MB/frame | BVH nodes/depth | sim s |",
          "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in results:
        m = r["metrics"]
        u, h = m["utilization"], m["hit_rate"]
        tr, it, cu = m["ratio_traversal_intersection_culling"]
        L.append(f"| {r['scene']} | {r['hit_fraction']:.1%} | {m['cycles']:,} | {m['mrays_per_s']:.2f} | "
                 f"{m['tests_per_s'] / 1e6:.1f} | {m['node_steps_per_s'] / 1e6:.1f} | {u['traversal']:.1%} | "
                 f"{u['intersection']:.1%} | {u['dram_bus']:.1%} | "
                 f"{h['node']:.1%} / {h['index']:.1%} / {h['vertex']:.1%} | "
                 f"{tr:.2f} : {it:.0f} : {cu:.3f} | {m['external_bytes'] / 1e6:.2f} | "
                 f"{r['bvh_nodes']:,} / {r['bvh_depth']} | {r['sim_seconds']:.2f} |")
    if fpga is not None:
        L += ecp5.markdown(fpga)
    L += ["", "## Targets (conference)", "", "| target | measured | goal | met | note |", "|---|---|---|---|---|"]
    for t in targets:
        met = "not checked" if t["met"] is None else ("yes" if t["met"] else "NO")
        L.append(f"| {t['target']} | {t['measured']} | {t['goal']} | {met} | {t['note']} |")
    L += ["", "Plots: `fps.png` (fps per scene vs paper), `utilization.png` (per unit), `bandwidth.png` "
          "(MB/s per scene vs paper).", ""]
    return "\n".join(L)


def plots(results: list[dict], out: Path, group: AtomicGroup) -> list[Path]:
    """The report's three plots, written into `out` through `group`."""
    plt = pyplot()
    names = [r["scene"] for r in results]
    x = np.arange(len(names))
    figures = FigureFiles(out, group)
    save = figures.save

    def bars(key_ours, key_paper, ylabel, fname, title):
        fig, ax = plt.subplots(figsize=(7, 3.6))
        ax.bar(x - 0.2, [key_ours(r) for r in results], 0.4, label="trisect (simulated)")
        ax.bar(x + 0.2, [PAPER[n][key_paper] for n in names], 0.4, label="paper (Table 1)")
        ax.set_xticks(x, [f"{n}\n({PAPER[n]['scene']})" if PAPER[n]["scene"] != n else n for n in names], fontsize=8)
        ax.set_ylabel(ylabel)
        ax.set_title(title)
        ax.legend()
        save(fig, fname)

    bars(lambda r: r["metrics"]["fps"], "fps", "frames/s", "fps.png", "fps per scene, 512x384 primary rays")
    bars(lambda r: r["metrics"]["external_mb_per_s"], "mb_s", "MB/s", "bandwidth.png", "external bandwidth per scene")
    fig, ax = plt.subplots(figsize=(7, 3.6))
    units = ("traversal", "intersection", "ray_generator", "dram_bus")
    for i, k in enumerate(units):
        ax.bar(x + (i - 1.5) * 0.2, [r["metrics"]["utilization"][k] for r in results], 0.2, label=k)
    ax.set_xticks(x, names, fontsize=8)
    ax.set_ylim(0, 1.05)
    ax.set_ylabel("utilization")
    ax.set_title("unit utilization per scene", pad=22)
    ax.legend(fontsize=7, ncol=4, loc="lower center", bbox_to_anchor=(0.5, 1.0), frameon=False)
    save(fig, "utilization.png")
    return figures.files


def conference_targets(results: list[dict]) -> list[dict]:
    """The four targets on conference, each with by how much it is met or missed and why."""
    out = []
    conf = next((r for r in results if r["scene"] == "conference"), None)
    if conf is None:
        return out
    m = conf["metrics"]
    wall = conf["sim_seconds"]
    note = (f"median of {len(conf['sim_seconds_runs'])} runs; {wall / TARGET_WALL_S:.2f}x of the limit, "
            f"{wall / AIM_WALL_S:.2f}x of the {AIM_WALL_S:g} s aim")
    if "embree_trace_seconds" in conf:
        note += f"; {wall / conf['embree_trace_seconds']:.1f}x embreex single-thread ({conf['embree_trace_seconds']:.2f} s)"
    note += (f"; {m['cycles'] / wall / 1e6:.1f} M simulated cycles/s; plus BVH build {conf['build_seconds']:.2f} s "
             f"and mesh load {conf['load_seconds']:.2f} s")
    out.append({"target": "simulation wall time", "measured": f"{wall:.2f} s",
                "goal": f"<= {TARGET_WALL_S:g} s (aim {AIM_WALL_S:g} s)", "met": wall <= TARGET_WALL_S, "note": note})
    a = conf["area"]
    goal = f">= {TARGET_NORM:.3f} (2 x {PAPER['conference']['norm']})"
    if a is None:
        out.append({"target": "normalized fps/mm^2", "measured": "n/a", "goal": goal, "met": None,
                    "note": f"no area: {conf['area_missing']}"})
    else:
        n = m["normalized_fps_per_mm2"]
        # why: the area this frame rate allows against the unit's area and what it is made of
        allowed = f"; at {m['fps']:.2f} fps the target allows {a['total_mm2'] * n / TARGET_NORM:.2f} mm^2, the unit is "
        if a["estimated"]:
            why = (f"{allowed}{a['total_mm2']:.2f} ESTIMATED (logic {a['logic_mm2']:.2f} = (IU {a['iu_logic_mm2']:.3f} "
                   f"+ TU {a['tu_logic_mm2']:.3f}) / {a['placement_utilization']}, SRAM {a['sram_mm2']:.2f})")
        else:  # the blocks that take the area, and what limits the clock
            big = sorted(a["blocks"].items(), key=lambda kv: -(kv[1]["logic_mm2"] + kv[1]["sram_mm2"]))[:3]
            why = (f"{allowed}{a['total_mm2']:.2f} (logic {a['logic_mm2']:.2f}, SRAM macros {a['sram_mm2']:.2f}); "
                   "largest blocks " + ", ".join(f"{b} {v['logic_mm2']:.2f} logic + {v['sram_mm2']:.2f} SRAM"
                                                 for b, v in big)
                   + f"; clock {m['clock_mhz']:.1f} MHz ({conf['clock_source']})")
        out.append({"target": "normalized fps/mm^2", "measured": f"{n:.3f}", "goal": goal, "met": n >= TARGET_NORM,
                    "note": f"{n / TARGET_NORM:.2f}x of the target" + ("" if n >= TARGET_NORM else why)})
    o = (conf.get("other_libraries") or {}).get(SECOND_LIB)
    if o is not None:
        goal2 = PAPER["conference"]["norm"]
        out.append({"target": f"normalized fps/mm^2 on {SECOND_LIB}", "measured": f"{o['norm']:.3f}",
                    "goal": f">= {goal2} (the paper)", "met": o["norm"] >= goal2,
                    "note": f"{o['norm'] / goal2:.2f}x of the paper; {o['fps']:.2f} fps at {o['clock_mhz']:.1f} MHz "
                            f"({o['cycles']:,} cycles), {o['area_mm2']:.2f} mm^2 (SKY130 macros: estimate)"})
    iu = m["utilization"]["intersection"]
    out.append({"target": "IU utilization", "measured": f"{iu:.1%}", "goal": f">= {TARGET_IU:.0%}",
                "met": iu >= TARGET_IU,
                "note": f"TU {m['utilization']['traversal']:.1%}; traversal:intersection = "
                        f"{m['ratio_traversal_intersection_culling'][0]:.2f}:1"})
    bw = m["external_mb_per_s"]
    out.append({"target": "external bandwidth", "measured": f"{bw:.1f} MB/s", "goal": f"<= {TARGET_MB_S} MB/s",
                "met": bw <= TARGET_MB_S, "note": f"{bw / TARGET_MB_S:.2f}x of the paper's; "
                                                  f"{m['external_bytes'] / 1e6:.2f} MB/frame"})
    return out


def run(scenes: list[str], cfg: dict, width: int, height: int, *, clock_mhz: float | None, budget: Budget,
        embree: bool, repeat: int, log: Callable[[str], None], estimate: bool = False,
        fpga_rows: bool = True) -> dict:
    """Every scene of `scenes` whose data is present (conference `repeat` times for the
    timing), and with conference the FPGA rows (trisect.bench.ecp5); the synthesis lookup
    happens before any scene is loaded."""
    if repeat < 1:
        raise ValueError(f"--repeat must be >= 1, got {repeat}")
    for n in scenes:
        if n not in PAPER:
            raise ValueError(f"unknown scene {n!r} (the paper's six: {', '.join(SCENES)})")
    hw = hardware(cfg, clock_mhz, estimate=estimate)
    log(f"trisect bench paper: {width}x{height}, clock {hw.clock_mhz:.1f} MHz ({hw.clock_source})")
    results, missing = [], []
    for n in scenes:
        e = manifest.get_scene(n)
        if e.path is None or not e.path.exists():
            missing.append(n)
            log(f"  {n:11s} SKIPPED: {e.path} not found")
            continue
        results.append(simulate_scene(n, cfg, width, height, clock_mhz=clock_mhz, budget=budget, embree=embree,
                                      repeat=repeat if n == "conference" else 1, log=log, estimate=estimate))
    targets, fpga = conference_targets(results), None
    if any(r["scene"] == "conference" for r in results) and fpga_rows:
        e = manifest.get_scene("conference")
        log("the ECP5 rows (conference at each routed depth's clock):")
        fpga = ecp5.rows(cfg, e.load(), e.camera(), width, height, budget, log)
        targets += ecp5.targets(fpga)
    return {"results": results, "missing": missing, "targets": targets, "paper": PAPER, "fpga": fpga}
