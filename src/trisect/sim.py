"""`trisect sim` and `trisect sweep`: the cycle-level simulator of the ray tracing unit.

`trisect sim` simulates one frame of primary rays cycle by cycle (C++, `trisect._core.simulate`)
and prints cycles per frame, fps, Mrays/s, tests/s, node steps/s, unit utilizations, cache hit
rates, external MB/s and the traversal : intersection : culling ratio (the paper's Fig. 8).
The per-ray results are bit-identical to `trisect render`.

Configuration: config/trisect.toml ([sim], [iu], [traversal], [cache.*], [dram]) overlaid by a
named file config/sim/NAME.toml (`--config NAME`, or a path) and by `--set KEY=VALUE`.
Clock: `--clock-mhz`, else the IU fmax from the synthesis results (synth/results/synth.json),
else the config's sim.clock_mhz, which is reported as a placeholder. See docs/simulator.md.
"""
from __future__ import annotations

import argparse
import copy
import json
import math
import sys
import time
import tomllib
from pathlib import Path

from trisect._config import CONFIG
from trisect.cli.args import image_size, positive_float

from trisect.config import (PAPER_AREA_MM2, SIM_KEYS, base_config, config_dir, core_dict,  # noqa: F401
                            list_configs, load_config, parse_set, repo_root, validate)


# ---- clock and area ------------------------------------------------------------------------

def synthesis_results() -> dict | None:
    p = repo_root() / "synth" / "results" / "synth.json"
    if not p.exists():
        return None
    try:
        return json.loads(p.read_text())
    except (OSError, json.JSONDecodeError):
        return None


def synthesized_iu(cfg: dict) -> dict | None:
    """The SKY130 HD entry of the IU variant of this configuration (fold, cull), if synthesized."""
    data = synthesis_results()
    if not data:
        return None
    key = f"iu_fold{cfg['iu']['fold']}_cull{int(bool(cfg['iu']['cull']))}"
    e = data.get("sky130hd", {}).get(key)
    if not e or "fmax_mhz" not in e or "area_um2" not in e:
        return None
    out = {"key": key, "fmax_mhz": float(e["fmax_mhz"]), "area_um2": float(e["area_um2"]),
           "source": "synth/results/synth.json sky130hd." + key}
    # Area of one instance of each FP module inside the IU (per_module is inclusive, by type).
    per = e.get("per_module") or {}
    unit = {}
    for mod in ("fp_mul", "fp_add", "fp_cmp"):
        m = per.get(mod)
        if m and m.get("instances") and m.get("area_um2"):
            unit[mod] = float(m["area_um2"]) / int(m["instances"])
    if len(unit) == 3:
        out["fp_unit_um2"] = unit
    return out


# Operations of one traversal-unit step (both child boxes, bvh::slab_test twice + the near
# child choice): per box 6 subtractions, 6 multiplications by 1/D, 1 multiplication by the
# slab scale, 12 min/max and 1 comparison; plus one comparison for the order.
TU_OPS = {"fp_mul": 14, "fp_add": 12, "fp_cmp": 27}


def synthesized_tu() -> dict | None:
    """The SKY130 HD entry of the traversal unit's node step (rtl/tu_step.sv), if synthesized."""
    data = synthesis_results()
    e = (data or {}).get("sky130hd", {}).get("tu_step")
    if not e or "fmax_mhz" not in e or "area_um2" not in e:
        return None
    return {"fmax_mhz": float(e["fmax_mhz"]), "area_um2": float(e["area_um2"]),
            "source": "synth/results/synth.json sky130hd.tu_step"}


def tu_logic_um2(iu: dict) -> tuple[float, str]:
    """Standard-cell area of one traversal unit: the synthesized node-step datapath, else an
    estimate from the IU's synthesized FP modules."""
    tu = synthesized_tu()
    if tu:
        return tu["area_um2"], (f"TU node-step datapath synthesized, rtl/tu_step.sv ({tu['source']}); "
                                "its stack and ray state are SRAM below, its sequencing logic is not counted")
    unit = iu.get("fp_unit_um2")
    if unit:
        a = sum(n * unit[m] for m, n in TU_OPS.items())
        return a, ("TU estimated from the IU's synthesized FP modules: "
                   + ", ".join(f"{n} x {m}" for m, n in TU_OPS.items()) + "; pipeline registers not counted")
    return iu["area_um2"], "TU estimated = one IU: no per-module areas in the synthesis result"


def clock(cfg: dict, clock_mhz: float | None) -> tuple[float, str]:
    """The unit clock and where it came from; also stored as cfg sim.clock_mhz, which the core
    uses to turn the DRAM latency (ns) and bandwidth (GB/s) into cycles."""
    if clock_mhz is not None:
        if not clock_mhz > 0:
            raise ValueError("--clock-mhz must be > 0")
        mhz, src = float(clock_mhz), "--clock-mhz"
    elif (iu := synthesized_iu(cfg)) is not None:
        mhz, src = iu["fmax_mhz"], f"IU fmax, {iu['source']}"
        tu = synthesized_tu()
        if tu and tu["fmax_mhz"] < mhz:  # one clock for the unit: the slower block sets it
            mhz, src = tu["fmax_mhz"], f"TU fmax ({tu['source']}), below the IU's {iu['fmax_mhz']:.1f} MHz"
    else:
        mhz, src = float(cfg["sim"]["clock_mhz"]), "PLACEHOLDER: config sim.clock_mhz (no synthesis result)"
    cfg["sim"]["clock_mhz"] = mhz
    return mhz, src


def area_model(cfg: dict, cache_bits: tuple[int, int, int]) -> dict:
    """Area of one ray tracing unit at 130 nm, mm^2 (docs/simulator.md "Area model").

    logic = (IU + traversal_units x TU) standard-cell area / placement utilization. The IU
    area is the synthesized one; the traversal unit's is the synthesized node step
    (rtl/tu_step.sv) when synth.json has it, else estimated from the IU's synthesized FP
    modules (TU_OPS: 14 mul, 12 add, 27 cmp), or as one IU when the result has no
    per-module areas - stated in area_source. SRAM: the caches incl. tags
    (single-ported) at sram_um2_per_bit, the thread stacks and per-thread ray/hit state (two
    ports) at sram_2p_um2_per_bit.
    """
    s = cfg["sim"]
    iu = synthesized_iu(cfg)
    util = s["placement_utilization"]
    per_bit, per_bit_2p = s["sram_um2_per_bit"], s["sram_2p_um2_per_bit"]
    threads, depth, pw = s["threads"], s["stack_entries"], s["packet_width"]
    rays_per_thread = pw * pw
    # on-chip stack entry: child reference (32) + ray mask (rays) + tnear per ray (32 each)
    stack_bits = threads * depth * (32 + rays_per_thread + 32 * rays_per_thread)
    # per ray: O, D, 1/D, tmin, tmax (11 x 32) + hit record t, u, v, prim (4 x 32) + hit bit
    ray_bits = threads * rays_per_thread * (15 * 32 + 1)
    out = {
        "placement_utilization": util,
        "sram_um2_per_bit": per_bit,
        "sram_2p_um2_per_bit": per_bit_2p,
        "sram_source": "OpenRAM SKY130 macros (VLSIDA/sky130_sram_macros): caches at "
                       "sky130_sram_2kbyte_1rw_32x512_8, LEF SIZE 483.86 x 326.1 um = 157,787 um^2 / "
                       "16,384 bits; stacks and ray state at sky130_sram_2kbyte_1rw1r_32x512_8, "
                       "LEF SIZE 683.1 x 416.54 um = 284,538 um^2 / 16,384 bits",
        "cache_bits": list(cache_bits),
        "stack_bits": stack_bits,
        "ray_state_bits": ray_bits,
        "sram_mm2": (sum(cache_bits) * per_bit + (stack_bits + ray_bits) * per_bit_2p) / 1e6,
    }
    if iu:
        tus = s["traversal_units"]
        tu_um2, tu_note = tu_logic_um2(iu)
        out["iu_logic_mm2"] = iu["area_um2"] / 1e6
        out["tu_logic_mm2"] = tus * tu_um2 / 1e6
        out["tu_synthesized"] = synthesized_tu() is not None
        out["logic_mm2"] = (iu["area_um2"] + tus * tu_um2) / 1e6 / util
        out["area_source"] = f"{iu['source']} + {tus} TU ({tu_note})"
        out["placeholder"] = False
    else:
        # No synthesis result: the paper's whole-chip area stands in for the logic (one TU;
        # each further TU adds half of it, the TU's share under the same TU = IU estimate).
        out["logic_mm2"] = PAPER_AREA_MM2 * (1 + s["traversal_units"]) / 2
        out["area_source"] = "PLACEHOLDER: no synthesis result; logic area = the paper's 2.89 mm^2"
        out["placeholder"] = True
    out["unit_mm2"] = out["logic_mm2"] + out["sram_mm2"]
    out["units"] = s["units"]
    out["total_mm2"] = out["unit_mm2"] * s["units"]  # every unit has its own logic and SRAM
    return out


# ---- running ---------------------------------------------------------------------------------

def simulate(mesh, camera, cfg: dict, width: int, height: int, progress=None) -> dict:
    """Run the C++ simulator on a loaded mesh; returns the core's dict plus parsed stats."""
    from trisect.scene import _core

    core = _core()
    if not hasattr(core, "simulate"):
        raise RuntimeError("trisect._core was built without the simulator; rebuild (pip install -e .)")
    import numpy as np

    v = np.ascontiguousarray(mesh.vertices, dtype=np.float32)
    f = np.ascontiguousarray(mesh.faces, dtype=np.uint32)
    cfgb = CONFIG["bvh"]
    t0 = time.perf_counter()
    r = core.simulate(v, f, list(map(float, camera.eye)), list(map(float, camera.target)),
                      list(map(float, camera.up)), float(camera.vfov), int(width), int(height),
                      core_dict(cfg), int(cfgb["max_leaf_size"]), int(cfgb["sah_bins"]), progress)
    r = dict(r)
    r["wall_seconds"] = time.perf_counter() - t0
    r["stats"] = json.loads(r.pop("stats_json"))
    return r


def metrics(r: dict, cfg: dict, clock_mhz: float, width: int, height: int) -> dict:
    """Derived numbers of one simulated frame at `clock_mhz`."""
    s = r["stats"]
    if abs(s["config.clock_mhz"] - clock_mhz) > 1e-9 * clock_mhz:
        raise ValueError(f"metrics at {clock_mhz} MHz of a frame simulated at {s['config.clock_mhz']} MHz "
                         "(the DRAM timing depends on the clock)")
    cycles = max(int(s["cycles"]), 1)
    units = int(s["units"])
    fps = clock_mhz * 1e6 / cycles
    rays = width * height

    def rate(h, a):
        return s[h] / s[a] if s[a] else 0.0

    tests, steps, culls = s["iu.tests"], s["tu.steps"], s["iu.culls"]
    m = {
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
    return m


def normalized_fps_per_mm2(fps: float, width: int, height: int, area_mm2: float) -> float:
    """The paper's Table 3: fps x pixels / (1024 x 768) / area (mm^2 at 130 nm)."""
    return fps * (width * height) / (1024 * 768) / area_mm2


def format_report(label: str, m: dict, clock_src: str, area: dict | None = None) -> str:
    u, h = m["utilization"], m["hit_rate"]
    tr, it, cu = m["ratio_traversal_intersection_culling"]
    lines = [
        f"{label}: {m['cycles']:,} cycles/frame at {m['clock_mhz']:.1f} MHz ({clock_src})",
        f"  {m['fps']:.2f} fps, {m['mrays_per_s']:.2f} Mrays/s, {m['tests_per_s'] / 1e6:.2f} M tests/s, "
        f"{m['node_steps_per_s'] / 1e6:.2f} M node steps/s, {m['culls_per_s'] / 1e6:.3f} M culls/s",
        f"  utilization: TU {u['traversal']:.1%}, IU {u['intersection']:.1%}, ray gen {u['ray_generator']:.1%}, "
        f"threads {u['threads']:.1%}, DRAM bus {u['dram_bus']:.1%}",
        f"  cache hit rates: node {h['node']:.1%}, index {h['index']:.1%}, vertex {h['vertex']:.1%}",
        f"  external: {m['external_bytes'] / 1e6:.2f} MB/frame, {m['external_mb_per_s']:.1f} MB/s",
        f"  traversal : intersection : culling = {tr:.2f} : {it:.2f} : {cu:.3f}  "
        f"(per ray: {m['per_ray']['node_steps']:.1f} steps, {m['per_ray']['tests']:.1f} tests)",
    ]
    if area:
        lines.append(f"  area {area['total_mm2']:.3f} mm^2 (logic {area['logic_mm2']:.3f}, SRAM {area['sram_mm2']:.3f}; "
                     f"{area['area_source']}) -> normalized fps/mm^2 {m.get('normalized_fps_per_mm2', 0):.3f}")
    return "\n".join(lines)


def _resolve_scene(scene_arg: str, camera_name: str | None):
    from trisect.render import resolve

    return resolve(scene_arg, camera_name)


def _progress_bar(label: str, disable: bool):
    from tqdm import tqdm

    bar = tqdm(total=1, unit="ray", unit_scale=True, desc=f"sim {label}", leave=False, delay=0.5,
               disable=True if disable else None, file=sys.stderr)

    def cb(done: int, total: int) -> None:
        bar.total = total
        bar.update(done - bar.n)

    return bar, cb


def run(args) -> int:
    from trisect import cli
    from trisect.scene import SceneError

    try:
        if args.list_configs:
            for n in list_configs():
                desc = tomllib.loads((config_dir() / f"{n}.toml").read_text()).get("description", "")
                print(f"{n:16s} {desc}")
            return 0
        cfg = load_config(args.config, parse_set(args.set))
        mhz, src = clock(cfg, args.clock_mhz)
        mesh, camera, label = _resolve_scene(args.scene, args.camera)
        for p in [args.output, args.stats]:
            if p and not Path(p).parent.exists():
                raise ValueError(f"{p}: output directory {Path(p).parent} does not exist")
        bar, cb = _progress_bar(label, args.no_progress)
        try:
            r = simulate(mesh, camera, cfg, args.width, args.height, cb)
        finally:
            bar.close()
        m = metrics(r, cfg, mhz, args.width, args.height)
        area = area_model(cfg, tuple(r["cache_bits"]))
        m["normalized_fps_per_mm2"] = normalized_fps_per_mm2(m["fps"], args.width, args.height, area["total_mm2"])
        print(format_report(f"{label} {args.width}x{args.height}", m, src, area))
        print(f"  simulated in {r['sim_seconds']:.2f} s wall ({m['cycles'] / r['sim_seconds'] / 1e6:.1f} M cycles/s; "
              f"BVH build {r['build_seconds']:.2f} s)")
        if args.output:
            _write_png(r, mesh, camera, args.width, args.height, args.output)
        if args.stats:
            out = {"scene": label, "width": args.width, "height": args.height, "camera": camera.as_dict(),
                   "config_name": args.config or "default", "config": cfg, "clock_source": src,
                   "metrics": m, "area": area, "counters": r["stats"], "bvh_nodes": r["bvh_nodes"],
                   "bvh_depth": r["bvh_depth"], "iu_latency": r["iu_latency"],
                   "cull_latency": r["cull_latency"], "wall_seconds": r["wall_seconds"]}
            Path(args.stats).write_text(json.dumps(out, indent=2, sort_keys=True) + "\n")
    except (SceneError, ValueError) as exc:
        raise cli.UserError(str(exc)) from None
    except OSError as exc:
        raise cli.UserError(f"{exc.filename or ''}: {exc.strerror or exc}") from None
    except RuntimeError as exc:
        print(f"trisect: failure: {exc}", file=sys.stderr)
        return cli.EXIT_FAILURE
    return 0


def _write_png(r: dict, mesh, camera, width: int, height: int, path: str) -> None:
    import numpy as np

    from trisect import shade
    from trisect.scene import Frame

    shape = (height, width)
    frame = Frame(hit=np.asarray(r["hit"], dtype=bool).reshape(shape), t=np.asarray(r["t"]).reshape(shape),
                  u=np.asarray(r["u"]).reshape(shape), v=np.asarray(r["v"]).reshape(shape),
                  triangle_id=np.asarray(r["triangle_id"]).reshape(shape), camera=camera, width=width,
                  height=height, stats={}, seconds=r["wall_seconds"])
    shade.save_png(shade.shade(frame, mesh), path)


EPILOG = """examples:
  trisect sim                              built-in default scene, default configuration
  trisect sim conference --stats conf.json -o conf.png
  trisect sim office --config paper --clock-mhz 100
  trisect sim bunny --set sim.threads=8 --set cache.node.size_bytes=4096
  trisect sim --list-configs

exit codes: 0 ok, 1 failure, 2 bad input (unknown scene or configuration, bad value)."""


def add_common(p: argparse.ArgumentParser) -> None:
    p.add_argument("--config", metavar="NAME", help="named configuration config/sim/NAME.toml (or a .toml path)")
    p.add_argument("--set", action="append", metavar="SECTION.KEY=VALUE", default=[],
                   help="override one configuration value (repeatable), e.g. --set sim.threads=16")
    p.add_argument("--clock-mhz", type=positive_float, metavar="F",
                   help="unit clock (default: IU fmax from synth/results/synth.json, else sim.clock_mhz)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")


def register(sub) -> None:
    p = sub.add_parser("sim", help="cycle-level simulation of one frame (cycles, fps, bandwidth, utilization)",
                       description=__doc__, epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("scene", nargs="?", default="default",
                   help="manifest scene name or mesh file; default: the built-in generated scene")
    p.add_argument("--camera", metavar="NAME", help="camera from the manifest")
    p.add_argument("--width", type=image_size, default=CONFIG["render"]["width"], help="image width (default %(default)s)")
    p.add_argument("--height", type=image_size, default=CONFIG["render"]["height"], help="image height (default %(default)s)")
    p.add_argument("-o", "--output", metavar="PNG", help="write the shaded image of the simulated results")
    p.add_argument("--stats", metavar="JSON", help="write every counter, the metrics, config and area as JSON")
    p.add_argument("--list-configs", action="store_true", help="list the named configurations, then exit")
    add_common(p)
    p.set_defaults(func=run)
    register_sweep(sub)


# ---- trisect sweep ---------------------------------------------------------------------------

SWEEPS = ("threads", "fold", "packet", "cache", "stack", "units", "scenes", "tessellation")
SWEEP_HELP = """design-space sweeps (each point is one simulated frame):
  threads  sim.threads 1..64 (latency hiding: fps vs threads)
  fold     iu.fold 1, 2
  packet   sim.packet_width 1, 2, 4, 8 at ~32 rays in flight (threads = 32 / rays per packet)
  cache    all three caches scaled x1/8 .. x8 (MB/s vs cache size)
  stack    sim.stack_entries 1..16 on-chip entries per thread stack (spill traffic vs SRAM)
  units    1..32 units sharing one bus at the config's bus, 1..256 at 40 GB/s (where it saturates)
  scenes   fps against triangle count over the six scenes
  tessellation  one generated surface (rolling terrain) tessellated from 2k to 2M triangles,
           same camera: fps against triangle count with the picture unchanged (logarithmic cost)"""


def terrain_mesh(n: int):
    """A rolling height field of n x n quads (2 n^2 triangles) over [-1, 1]^2 with shared
    vertices: the same surface at every n, only the tessellation changes."""
    import numpy as np

    from trisect.scene import Mesh

    g = np.linspace(-1.0, 1.0, n + 1)
    x, z = np.meshgrid(g, g)
    y = 0.08 * np.sin(5.0 * x) * np.cos(4.0 * z) + 0.05 * np.sin(11.0 * x + 3.0 * z)
    v = np.stack([x, y, z], axis=-1).reshape(-1, 3).astype(np.float32)
    i = np.arange(n)
    a = (i[:, None] * (n + 1) + i[None, :]).ravel()
    b, c, d = a + 1, a + n + 1, a + n + 2
    f = np.concatenate([np.stack([a, c, b], 1), np.stack([b, c, d], 1)]).astype(np.uint32)
    return Mesh(vertices=v, faces=f, name=f"terrain{n}")


def _sweep_points(what: str, cfg: dict) -> list[tuple[str, list[tuple[str, str, object]]]]:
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
                cc = cfg["cache"][c]
                size = max(cc["line_bytes"] * cc["ways"], int(cc["size_bytes"] * 2.0 ** k))
                sets.append((f"cache.{c}", "size_bytes", size))
            total = sum(s[2] for s in sets)
            pts.append((f"{total}", sets))
        return pts
    if what == "stack":
        return [(str(n), [("sim", "stack_entries", n)]) for n in (1, 2, 4, 8, 16)]
    if what == "units":
        pts = []
        for bus in (cfg["dram"]["bandwidth_gbps"], 40.0):
            # beyond 32 on the 40 GB/s bus: to find where it saturates
            for n in (1, 2, 4, 8, 16, 32) + ((64, 128, 256) if bus == 40.0 else ()):
                pts.append((f"{n}@{bus:g}GB/s", [("sim", "units", n), ("dram", "bandwidth_gbps", float(bus))]))
        return pts
    raise ValueError(f"unknown sweep {what!r} (known: {', '.join(SWEEPS)})")


def sweep_run(args) -> int:
    from trisect import cli, manifest
    from trisect.scene import SceneError

    try:
        base = load_config(args.config, parse_set(args.set))
        mhz, src = clock(base, args.clock_mhz)
        whats = [w.strip() for w in args.what.split(",") if w.strip()]
        for w in whats:
            if w not in SWEEPS:
                raise ValueError(f"unknown sweep {w!r} (known: {', '.join(SWEEPS)})")
        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        scene_name = args.scene
        if scene_name is None:
            e = manifest.get_scene("conference")
            scene_name = "conference" if e.path is not None and e.path.exists() else "default"
        mesh, camera, label = _resolve_scene(scene_name, None)
    except (SceneError, ValueError) as exc:
        raise cli.UserError(str(exc)) from None
    W, H = args.width, args.height
    print(f"trisect sweep on {label} {W}x{H}, config {args.config or 'default'}, clock {mhz:.1f} MHz ({src})")
    tables: dict[str, list[dict]] = {}

    def point(cfg, mesh_, cam_, tag):
        # Each point at its own clock: the synthesized fmax of its IU variant when there is
        # one (e.g. Fold 1 vs 2), else --clock-mhz / the placeholder, flagged in the table.
        pmhz, psrc = clock(cfg, args.clock_mhz)
        r = simulate(mesh_, cam_, cfg, W, H)
        m = metrics(r, cfg, pmhz, W, H)
        area = area_model(cfg, tuple(r["cache_bits"]))
        m["normalized_fps_per_mm2"] = normalized_fps_per_mm2(m["fps"], W, H, area["total_mm2"])
        row = {"point": tag, "cycles": m["cycles"], "fps": m["fps"], "mb_s": m["external_mb_per_s"],
               "tu": m["utilization"]["traversal"], "iu": m["utilization"]["intersection"],
               "bus": m["utilization"]["dram_bus"], "node_hit": m["hit_rate"]["node"],
               "vertex_hit": m["hit_rate"]["vertex"], "area_mm2": area["total_mm2"],
               "norm": m["normalized_fps_per_mm2"], "culls_per_ray": m["per_ray"]["culls"],
               "area_placeholder": area["placeholder"], "clock_mhz": pmhz,
               "clock_placeholder": psrc.startswith("PLACEHOLDER"),
               "sim_s": r["sim_seconds"]}
        print(f"  {tag:>16s}: {m['cycles']:>10,d} cycles {pmhz:6.1f}{'*' if psrc.startswith('PLACEHOLDER') else ''} MHz "
              f"{m['fps']:8.2f} fps {m['external_mb_per_s']:8.1f} MB/s "
              f"TU {row['tu']:.0%} IU {row['iu']:.0%} bus {row['bus']:.0%} area {row['area_mm2']:.2f}"
              f"{' (PLACEHOLDER)' if area['placeholder'] else ''} "
              f"norm {row['norm']:.3f} ({r['sim_seconds']:.1f} s)", flush=True)
        return row

    for w in whats:
        print(f"sweep {w}:")
        rows = []
        if w == "tessellation":
            from trisect.scene import Camera

            cam = Camera((0.0, 0.9, 1.6), (0.0, -0.1, -0.2), (0.0, 1.0, 0.0), 50.0)
            for n in (32, 64, 128, 256, 512, 1024):
                msh = terrain_mesh(n)
                row = point(base, msh, cam, f"{2 * n * n} tris")
                row["triangles"] = 2 * n * n
                rows.append(row)
        elif w == "scenes":
            for n in ("office", "conference", "bunny", "sponza", "sibenik", "dragon"):
                e = manifest.get_scene(n)
                if e.path is None or not e.path.exists():
                    print(f"  {n}: SKIPPED ({e.path} not found)")
                    continue
                msh = e.load()
                row = point(base, msh, e.camera(), n)
                row["triangles"] = int(len(msh.faces))
                rows.append(row)
        else:
            for tag, sets in _sweep_points(w, base):
                cfg = copy.deepcopy(base)
                for sec, k, v in sets:
                    _set(cfg, sec, k, v, f"sweep {w}")
                validate(cfg, f"sweep {w}")
                rows.append(point(cfg, mesh, camera, tag))
        tables[w] = rows
    (out / "sweep.json").write_text(json.dumps({"scene": label, "width": W, "height": H, "clock_mhz": mhz,
                                                "clock_source": src, "config": base, "sweeps": tables},
                                               indent=1, sort_keys=True) + "\n")
    md = [f"# trisect sweep: {label} {W}x{H}, {mhz:.1f} MHz ({src})", ""]
    for w, rows in tables.items():
        md += [f"## {w}", "", "| point | cycles | MHz | fps | MB/s | TU | IU | bus | node hit | area mm^2 | norm fps/mm^2 |",
               "|---|---|---|---|---|---|---|---|---|---|---|"]
        for r in rows:
            md.append(f"| {r['point']} | {r['cycles']:,} | {r['clock_mhz']:.1f}"
                      f"{' (placeholder)' if r['clock_placeholder'] else ''} | {r['fps']:.2f} | {r['mb_s']:.1f} | {r['tu']:.1%} | "
                      f"{r['iu']:.1%} | {r['bus']:.1%} | {r['node_hit']:.1%} | {r['area_mm2']:.2f}"
                      f"{' (placeholder)' if r['area_placeholder'] else ''} | {r['norm']:.3f} |")
        md.append("")
    (out / "sweep.md").write_text("\n".join(md))
    files = _sweep_plots(tables, out)
    print(f"wrote {out / 'sweep.md'}, {out / 'sweep.json'}" + "".join(f", {f}" for f in files))
    return 0


def _sweep_plots(tables: dict, out: Path) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    files = []

    def save(fig, name):
        fig.tight_layout()
        fig.savefig(out / name, dpi=120)
        plt.close(fig)
        files.append(out / name)

    def log2_plot(rows, xlabel, key, ylabel, title, name, right=(), right_label="", right_ylim=None, x=None):
        """One series over a log2 x axis; `right` = (key, label) series on a twin axis."""
        xs = [x(r) for r in rows] if x else [int(r["point"]) for r in rows]
        fig, ax = plt.subplots(figsize=(6, 3.5))
        ax.plot(xs, [r[key] for r in rows], "o-")
        ax.set_xscale("log", base=2)
        ax.set_xlabel(xlabel)
        ax.set_ylabel(ylabel)
        if right:
            ax2 = ax.twinx()
            for i, ((k, label), style) in enumerate(zip(right, ("s--", "^--"))):
                ax2.plot(xs, [r[k] for r in rows], style, color=f"C{1 + i}", label=label)
            if right_ylim:
                ax2.set_ylim(*right_ylim)
            ax2.set_ylabel(right_label)
            ax2.legend(loc="best", fontsize=8)
        ax.set_title(title)
        save(fig, name)

    if "threads" in tables:
        log2_plot(tables["threads"], "threads in flight", "fps", "fps", "latency hiding: fps vs threads",
                  "sweep_threads.png", right=(("iu", "IU util"), ("tu", "TU util")),
                  right_label="utilization", right_ylim=(0, 1.05))
    if "cache" in tables:
        log2_plot(tables["cache"], "total cache size (KiB: node + index + vertex)", "mb_s", "external MB/s",
                  "bandwidth vs cache size", "sweep_cache.png", x=lambda r: int(r["point"]) / 1024)
    if "stack" in tables:
        log2_plot(tables["stack"], "on-chip entries per thread stack", "mb_s", "external MB/s",
                  "stack spills vs stack SRAM", "sweep_stack.png", right=(("norm", "norm. fps/mm²"),),
                  right_label="normalized fps/mm²")
    if "units" in tables:
        rows = tables["units"]
        fig, ax = plt.subplots(figsize=(6, 3.5))
        for bus in sorted({r["point"].split("@")[1] for r in rows}):
            rr = [r for r in rows if r["point"].endswith("@" + bus)]
            ax.plot([int(r["point"].split("@")[0]) for r in rr], [r["fps"] for r in rr], "o-", label=f"bus {bus}")
        ax.set_xscale("log", base=2)
        ax.set_yscale("log")
        ax.set_xlabel("ray tracing units sharing one bus")
        ax.set_ylabel("fps")
        ax.legend()
        ax.set_title("fps vs units (bandwidth saturation)")
        save(fig, "sweep_units.png")
    for w, title in (("scenes", "fps vs scene size (six scenes)"),
                     ("tessellation", "fps vs triangles, one surface tessellated finer")):
        rows = tables.get(w)
        if not rows:
            continue
        fig, ax = plt.subplots(figsize=(6, 3.5))
        ax.plot([r["triangles"] for r in rows], [r["fps"] for r in rows], "o-" if w == "tessellation" else "o")
        if w == "scenes":
            for r in rows:
                ax.annotate(r["point"], (r["triangles"], r["fps"]), fontsize=8)
        ax.set_xscale("log")
        ax.set_xlabel("triangles (log)")
        ax.set_ylabel("fps")
        ax.set_title(title)
        save(fig, f"sweep_{w}.png")
    for w in ("fold", "packet"):
        if w in tables:
            rows = tables[w]
            fig, ax = plt.subplots(figsize=(5, 3.2))
            ax.bar([r["point"] for r in rows], [r["fps"] for r in rows])
            ax.set_xlabel(w)
            ax.set_ylabel("fps")
            ax.set_title(f"fps vs {w}")
            save(fig, f"sweep_{w}.png")
    return files


def register_sweep(sub) -> None:
    p = sub.add_parser("sweep", help="design-space sweeps of the simulator (threads, Fold, packets, caches, units)",
                       description=SWEEP_HELP, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("scene", nargs="?", default=None,
                   help="scene (default: conference when its data is present, else the built-in scene)")
    p.add_argument("--what", default=",".join(SWEEPS), help="comma-separated sweeps (default: all)")
    p.add_argument("--out", default="out/sweep", help="output directory (default %(default)s)")
    p.add_argument("--width", type=image_size, default=CONFIG["render"]["width"])
    p.add_argument("--height", type=image_size, default=CONFIG["render"]["height"])
    add_common(p)
    p.set_defaults(func=sweep_run)
