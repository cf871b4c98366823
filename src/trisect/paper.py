"""`trisect bench paper`: the paper's six-scene experiment on the cycle-level simulator.

Renders the six scenes of ../shared/data/meshes at 512x384 with the manifest's cameras through
the simulator and writes a report (Markdown + JSON + PNG plots) with Table 1 (fps, external
MB/s) and Table 3 (normalized fps/mm^2 = fps x pixels / (1024 x 768) / area at 130 nm) beside
the paper's values (SPEC.md), per-scene cycles, Mrays/s, tests/s, node steps/s, utilizations,
hit rates and the traversal : intersection : culling ratio. The paper's human body, tree and
skull could not be obtained; sponza, sibenik and dragon stand in for them (SPEC 2.5).

Targets checked on conference (issue 4): simulation <= 30 s wall (aim 5 s, ratio to embreex's
single-thread time for the same rays printed); normalized fps/mm^2 >= 2 x 1.101; IU utilization
>= 85 %; external bandwidth <= 254 MB/s. Exit 1 when a target is missed.
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from trisect import sim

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
PAPER_AREA_MM2 = 2.89
TARGET_NORM = 2 * 1.101
TARGET_IU = 0.85
TARGET_MB_S = 254.17
TARGET_WALL_S = 30.0


def simulate_scene(name: str, cfg: dict, clock_mhz: float, width: int, height: int, embree: bool, log,
                   repeat: int = 1) -> dict:
    import numpy as np

    from trisect import manifest

    entry = manifest.get_scene(name)
    t0 = time.perf_counter()
    mesh = entry.load()
    load_s = time.perf_counter() - t0
    cam = entry.camera()
    r = sim.simulate(mesh, cam, cfg, width, height)
    walls = [r["sim_seconds"]]
    for _ in range(repeat - 1):  # timing: median of several runs; every run must give the same frame
        r2 = sim.simulate(mesh, cam, cfg, width, height)
        walls.append(r2["sim_seconds"])
        if r2["stats"] != r["stats"] or not np.array_equal(r2["t"], r["t"]):
            raise RuntimeError(f"{name}: the simulator is not deterministic (two runs differ)")
    r["sim_seconds"] = float(np.median(walls))
    m = sim.metrics(r, cfg, clock_mhz, width, height)
    area = sim.area_model(cfg, tuple(r["cache_bits"]))
    m["normalized_fps_per_mm2"] = sim.normalized_fps_per_mm2(m["fps"], width, height, area["total_mm2"])
    res = {"scene": name, "triangles": int(len(mesh.faces)), "metrics": m, "area": area,
           "counters": r["stats"], "bvh_nodes": r["bvh_nodes"], "bvh_depth": r["bvh_depth"],
           "sim_seconds": r["sim_seconds"], "sim_seconds_runs": walls, "build_seconds": r["build_seconds"], "load_seconds": load_s,
           "hit_fraction": float(np.count_nonzero(r["hit"]) / (width * height))}
    if embree:
        from trisect.embree_bench import Embree

        o, d = cam.rays(width, height)
        e = Embree(mesh.vertices, mesh.faces)
        t1 = time.perf_counter()
        ts = []
        for _ in range(max(repeat, 1)):
            t1 = time.perf_counter()
            e.trace(o, d, threads=1)
            ts.append(time.perf_counter() - t1)
        res["embree_trace_seconds"] = float(np.median(ts))
    log(f"  {name:11s} {res['triangles']:>7d} tris: {m['cycles']:>10,d} cycles, {m['fps']:7.2f} fps, "
        f"{m['external_mb_per_s']:7.1f} MB/s, IU {m['utilization']['intersection']:.1%}, "
        f"TU {m['utilization']['traversal']:.1%}, norm {m['normalized_fps_per_mm2']:.3f}/mm2, "
        f"sim {r['sim_seconds']:.2f} s ({m['cycles'] / r['sim_seconds'] / 1e6:.1f} Mcycles/s)"
        + (f", embreex 1 thread {res['embree_trace_seconds']:.2f} s" if embree else ""))
    return res


def _fmt(x, nd=2):
    return "n/a" if x is None else f"{x:.{nd}f}"


def markdown(results: list[dict], cfg_name: str, clock_mhz: float, clock_src: str, targets: list[dict],
             width: int, height: int) -> str:
    area = results[0]["area"]
    L = [f"# trisect vs the paper: six scenes at {width}x{height} (`trisect bench paper`)", "",
         f"Configuration `{cfg_name}`; clock {clock_mhz:.1f} MHz ({clock_src}). "
         f"Area {area['total_mm2']:.3f} mm^2 = logic {area['logic_mm2']:.3f} ({area['area_source']}; "
         f"placement utilization {area['placement_utilization']}) + SRAM {area['sram_mm2']:.3f} "
         f"(caches {sum(area['cache_bits']):,} bits at {area['sram_um2_per_bit']} um^2/bit, stacks and ray "
         f"state {area['stack_bits'] + area['ray_state_bits']:,} bits at {area['sram_2p_um2_per_bit']} "
         f"um^2/bit; {area['sram_source']}).", "",
         "The paper's human body, tree and skull could not be obtained; sponza, sibenik and dragon stand in "
         "(their paper columns are the originals' numbers, not the same scenes).", "",
         "## Table 1: frame rate and external bandwidth", "",
         "| scene | triangles | fps (ours) | fps (paper) | MB/s (ours) | MB/s (paper) |", "|---|---|---|---|---|---|"]
    for r in results:
        p, m = PAPER[r["scene"]], r["metrics"]
        L.append(f"| {r['scene']} (paper: {p['scene']}) | {r['triangles']:,} | {m['fps']:.2f} | {p['fps']:.2f} | "
                 f"{m['external_mb_per_s']:.1f} | {p['mb_s']:.2f} |")
    L += ["", "## Table 3: normalized fps/mm^2 = fps x pixels/(1024x768) / area (130 nm)", "",
          "| scene | ours | paper (this design) | ratio |", "|---|---|---|---|"]
    for r in results:
        p, m = PAPER[r["scene"]], r["metrics"]
        ratio = m["normalized_fps_per_mm2"] / p["norm"] if p["norm"] else None
        L.append(f"| {r['scene']} | {m['normalized_fps_per_mm2']:.3f} | {_fmt(p['norm'], 3)} | "
                 f"{_fmt(ratio)}{'x' if ratio else ''} |")
    L += ["", "## Per scene", "",
          "| scene | cycles/frame | Mrays/s | M tests/s | M node steps/s | TU util | IU util | DRAM bus | "
          "node/index/vertex hit | trav : int : cull | MB/frame | BVH nodes/depth | sim s |",
          "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in results:
        m = r["metrics"]
        u, h = m["utilization"], m["hit_rate"]
        tr, it, cu = m["ratio_traversal_intersection_culling"]
        L.append(f"| {r['scene']} | {m['cycles']:,} | {m['mrays_per_s']:.2f} | {m['tests_per_s'] / 1e6:.1f} | "
                 f"{m['node_steps_per_s'] / 1e6:.1f} | {u['traversal']:.1%} | {u['intersection']:.1%} | "
                 f"{u['dram_bus']:.1%} | {h['node']:.1%} / {h['index']:.1%} / {h['vertex']:.1%} | "
                 f"{tr:.2f} : {it:.0f} : {cu:.3f} | {m['external_bytes'] / 1e6:.2f} | "
                 f"{r['bvh_nodes']:,} / {r['bvh_depth']} | {r['sim_seconds']:.2f} |")
    L += ["", "## Targets (conference)", "", "| target | measured | goal | met | note |", "|---|---|---|---|---|"]
    for t in targets:
        L.append(f"| {t['target']} | {t['measured']} | {t['goal']} | {'yes' if t['met'] else 'NO'} | {t['note']} |")
    L += ["", "Plots: `fps.png` (fps per scene vs paper), `utilization.png` (per unit), `bandwidth.png` "
          "(MB/s per scene vs paper).", ""]
    return "\n".join(L)


def plots(results: list[dict], out: Path) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    names = [r["scene"] for r in results]
    x = np.arange(len(names))
    files = []

    def bars(key_ours, key_paper, ylabel, fname, title):
        fig, ax = plt.subplots(figsize=(7, 3.6))
        ax.bar(x - 0.2, [key_ours(r) for r in results], 0.4, label="trisect (simulated)")
        ax.bar(x + 0.2, [PAPER[n][key_paper] for n in names], 0.4, label="paper (Table 1)")
        ax.set_xticks(x, [f"{n}\n({PAPER[n]['scene']})" if PAPER[n]["scene"] != n else n for n in names], fontsize=8)
        ax.set_ylabel(ylabel)
        ax.set_title(title)
        ax.legend()
        fig.tight_layout()
        fig.savefig(out / fname, dpi=120)
        plt.close(fig)
        files.append(out / fname)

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
    fig.tight_layout()
    fig.savefig(out / "utilization.png", dpi=120)
    plt.close(fig)
    files.append(out / "utilization.png")
    return files


def conference_targets(results: list[dict]) -> list[dict]:
    out = []
    conf = next((r for r in results if r["scene"] == "conference"), None)
    if conf is None:
        return out
    m = conf["metrics"]
    wall = conf["sim_seconds"]
    note = (f"median of {len(conf['sim_seconds_runs'])} runs; {wall / TARGET_WALL_S:.2f}x of the limit, "
            f"{wall / 5.0:.2f}x of the 5 s aim")
    if "embree_trace_seconds" in conf:
        note += f"; {wall / conf['embree_trace_seconds']:.1f}x embreex single-thread ({conf['embree_trace_seconds']:.2f} s)"
    note += (f"; {m['cycles'] / wall / 1e6:.1f} M simulated cycles/s; plus BVH build {conf['build_seconds']:.2f} s "
             f"and mesh load {conf['load_seconds']:.2f} s")
    out.append({"target": "simulation wall time", "measured": f"{wall:.2f} s", "goal": "<= 30 s (aim 5 s)",
                "met": wall <= TARGET_WALL_S, "note": note})
    n = m["normalized_fps_per_mm2"]
    placeholder = conf["area"]["placeholder"]
    a = conf["area"]
    # why: the area this frame rate allows against the unit's area and what it is made of
    allowed = n and a["total_mm2"] * n / TARGET_NORM
    why = (f"; at {m['fps']:.2f} fps the target allows {allowed:.2f} mm^2, the unit is {a['total_mm2']:.2f} "
           f"(logic {a['logic_mm2']:.2f}")
    if "iu_logic_mm2" in a:
        why += (f" = (IU {a['iu_logic_mm2']:.3f} + TU {a['tu_logic_mm2']:.3f}"
                f"{'' if a.get('tu_synthesized') else ' estimated'}) / {a['placement_utilization']}")
    why += f", SRAM {a['sram_mm2']:.2f})"
    out.append({"target": "normalized fps/mm^2", "measured": f"{n:.3f}", "goal": f">= {TARGET_NORM:.3f} (2 x 1.101)",
                "met": n >= TARGET_NORM,
                "note": f"{n / TARGET_NORM:.2f}x of the target" + (" (PLACEHOLDER area/clock)" if placeholder else "")
                        + ("" if n >= TARGET_NORM else why)})
    iu = m["utilization"]["intersection"]
    out.append({"target": "IU utilization", "measured": f"{iu:.1%}", "goal": ">= 85 %", "met": iu >= TARGET_IU,
                "note": f"TU {m['utilization']['traversal']:.1%}; traversal:intersection = "
                        f"{m['ratio_traversal_intersection_culling'][0]:.2f}:1"})
    bw = m["external_mb_per_s"]
    out.append({"target": "external bandwidth", "measured": f"{bw:.1f} MB/s", "goal": "<= 254.17 MB/s",
                "met": bw <= TARGET_MB_S, "note": f"{bw / TARGET_MB_S:.2f}x of the paper's; "
                                                  f"{m['external_bytes'] / 1e6:.2f} MB/frame"})
    return out


def run(argv: list[str]) -> int:
    p = argparse.ArgumentParser(prog="trisect bench paper", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--out", default="out/paper", help="report directory (default %(default)s)")
    p.add_argument("--scenes", default=",".join(SCENES), help="comma-separated subset (default: all six)")
    p.add_argument("--width", type=int, default=512)
    p.add_argument("--height", type=int, default=384)
    p.add_argument("--no-embree", action="store_true", help="skip the embreex timing of the same rays")
    p.add_argument("--repeat", type=int, default=3, help="runs of conference for the timing median (default 3)")
    sim.add_common(p)
    a = p.parse_args(argv)
    from trisect import cli, manifest

    try:
        cfg = sim.load_config(a.config, sim.parse_set(a.set))
        mhz, src = sim.clock(cfg, a.clock_mhz)
        names = [s.strip() for s in a.scenes.split(",") if s.strip()]
        for n in names:
            if n not in PAPER:
                raise ValueError(f"unknown scene {n!r} (the paper's six: {', '.join(SCENES)})")
        out = Path(a.out)
        out.mkdir(parents=True, exist_ok=True)
        print(f"trisect bench paper: {a.width}x{a.height}, config {a.config or 'default'}, clock {mhz:.1f} MHz ({src})")
        results, missing = [], []
        for n in names:
            e = manifest.get_scene(n)
            if e.path is None or not e.path.exists():
                missing.append(n)
                print(f"  {n:11s} SKIPPED: {e.path} not found")
                continue
            results.append(simulate_scene(n, cfg, mhz, a.width, a.height, not a.no_embree, print,
                                          a.repeat if n == "conference" else 1))
    except ValueError as exc:
        raise cli.UserError(str(exc)) from None
    except RuntimeError as exc:
        print(f"trisect: failure: {exc}", file=sys.stderr)
        return 1
    if not results:
        print("no scene data found (../shared/data/meshes)", file=sys.stderr)
        return 1
    targets = conference_targets(results)
    md = markdown(results, a.config or "default", mhz, src, targets, a.width, a.height)
    if missing:
        md += f"\nSkipped (data not found): {', '.join(missing)}\n"
    (out / "report.md").write_text(md)
    (out / "report.json").write_text(json.dumps({"config_name": a.config or "default", "config": cfg,
                                                 "clock_mhz": mhz, "clock_source": src, "paper": PAPER,
                                                 "results": results, "targets": targets},
                                                indent=1, sort_keys=True) + "\n")
    files = plots(results, out)
    for t in targets:
        print(f"  target {t['target']}: {t['measured']} (goal {t['goal']}) {'ok' if t['met'] else 'MISSED'} - {t['note']}")
    print(f"wrote {out / 'report.md'}, {out / 'report.json'}, " + ", ".join(str(f) for f in files))
    return 0 if all(t["met"] for t in targets) else 1
