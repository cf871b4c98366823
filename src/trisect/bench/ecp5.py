"""The FPGA table of `trisect bench paper`: the Saarland RPU's row (Woop, Schmittler and
Slusallek, SIGGRAPH 2005: Xilinx Virtex-II 6000 at 66 MHz, conference 512x384 at 5.5 fps)
against ours on the Lattice ECP5-85 (trisect fpga).

Our rows are the pipeline depths at which both datapaths, the intersection unit of the
configuration and the traversal node step, have a current place-and-route result in
fpga.json. A row's clock is the slower of the two routed Fmax medians, and its conference
frame is simulated at that clock with the configuration at that depth (the depth changes
the latencies, the clock changes the DRAM's latency in cycles). The whole unit
(`trisect fpga --designs rtu`) is packed: where it does not fit, its utilization and the
blocks that take the most are reported and no clock of it exists; without that entry (another
configuration) its size is extrapolated from the SKY130 synthesis and said so.
"""
from __future__ import annotations

import copy
from collections.abc import Callable
from pathlib import Path

from trisect.camera import Camera
from trisect.hw.fpga import device, store
from trisect.hw.results import MissingResult, lookup
from trisect.hw.synth.designs import IU_TOP, RTU_TOP, TU_TOP
from trisect.mesh import Mesh
from trisect.sim.budget import Budget, workload
from trisect.sim.evaluate import prepare, run_prepared
from trisect.sim.hardware import LIB, iu_params, tu_params, unit_params

RPU = {"device": "Xilinx Virtex-II 6000", "clock_mhz": 66.0, "fps": 5.5, "width": 512, "height": 384,
       "what": "whole unit (with shading and memory interface), Woop et al. 2005"}
TARGET_MHZ = RPU["clock_mhz"]
TARGET_FPS = 2 * RPU["fps"]
STAGES = {"AddStages": "add_stages", "MulStages": "mul_stages", "RecStages": "rec_stages",
          "CmpStages": "cmp_stages"}  # IU parameter: configuration key in [iu]


def depth_configs(cfg: dict, directory: Path | None = None) -> list[dict]:
    """`cfg` at every pipeline depth whose IU (of cfg's Fold and Cull) and TU node step both
    have a current FPGA result; the configured depth first when it has one."""
    want = iu_params(cfg)
    out = []
    for e in store.load(directory).get("entries", {}).values():
        p = e.get("params", {})
        if e.get("design") != IU_TOP or any(p.get(k) != want[k] for k in want if k not in STAGES):
            continue
        c = copy.deepcopy(cfg)
        for k, key in STAGES.items():
            c["iu"][key] = p[k]
        out.append(c)
    out.sort(key=lambda c: (iu_params(c) != want, [c["iu"][k] for k in STAGES.values()]))
    return out


def _unit_fpga(cfg: dict, directory: Path | None) -> dict | None:
    """The whole unit's FPGA entry of `cfg`, summarized: utilization, whether it fits, and the
    blocks that take the most of each resource over 100 %."""
    try:
        e = store.lookup(RTU_TOP, unit_params(cfg), directory=directory)
    except MissingResult:
        return None
    u, blocks = e["utilization"], store.block_usage(e)
    over = [] if store.placed(e) else e["over_capacity"]
    key = {"LUT4": "lut4_sites", "MULT18X18D": "mult18", "FF": "ff", "DP16KD": "dp16kd", "LUTRAM": "lutram"}
    why = []
    for k in over:
        if k in key and blocks:
            top = sorted(blocks, key=lambda b: -b[key[k]])[:3]
            why.append(f"{k} {u[k]['used']:,} of {u[k]['available']:,} ({u[k]['percent']:.0f} %): "
                       + ", ".join(f"{b['block']} {b[key[k]]:,}" for b in top))
    return {"measured": True, "fits": store.placed(e), "name": e["name"], "over": over,
            "percent": {k: u[k]["percent"] for k in ("LUT4", "FF", "MULT18X18D", "DP16KD")},
            "fmax_mhz": e["fmax_mhz"]["median"] if store.placed(e) else None,
            "note": ("packed (nextpnr --pack-only), does not fit: " + "; ".join(why) if over else
                     f"placed and routed at {e['fmax_mhz']['median']:.1f} MHz")}


def _unit_ratio(cfg: dict) -> tuple[float, str] | None:
    """The whole unit's SKY130 logic area over its IU's + TU node step's, when all three have
    a current synthesis."""
    try:
        unit = lookup(RTU_TOP, unit_params(cfg), LIB)
        iu, tu = lookup(IU_TOP, iu_params(cfg), LIB), lookup(TU_TOP, tu_params(cfg), LIB)
    except MissingResult:
        return None
    r = unit["area_um2"] / (iu["area_um2"] + tu["area_um2"])
    return r, (f"the whole unit's SKY130 logic is {r:.1f}x the IU's + TU's ({unit['area_um2'] / 1e6:.2f} vs "
               f"{(iu['area_um2'] + tu['area_um2']) / 1e6:.2f} mm^2 of cells) and has {unit['flops']:,} flip-flops")


def rows(cfg: dict, mesh: Mesh, camera: Camera, width: int, height: int, budget: Budget,
         log: Callable[[str], None], directory: Path | None = None) -> dict:
    """{"rows": one per routed depth, "missing": why there is none, "unit": the extrapolation};
    `directory` holds fpga.json (default: the package's results)."""
    points = depth_configs(cfg, directory)
    if not points:
        try:
            store.lookup(IU_TOP, iu_params(cfg), directory=directory)
            store.lookup(TU_TOP, tu_params(cfg), directory=directory)
            why = "no depth with both the IU and the TU routed"
        except MissingResult as exc:
            why = str(exc)
        return {"rows": [], "missing": why, "unit": None, "width": width, "height": height}
    out, work = [], workload(mesh, camera, width, height)
    same_frame = (width, height) == (RPU["width"], RPU["height"])  # else fps do not compare with the RPU's
    for c in points:
        try:
            iu = store.lookup(IU_TOP, iu_params(c), directory=directory)
            tu = store.lookup(TU_TOP, tu_params(c), directory=directory)
        except MissingResult as exc:
            log(f"  ECP5 depth {_depth(c)}: skipped ({exc})")
            continue
        slow = min((iu, "IU"), (tu, "TU"), key=lambda x: x[0]["fmax_mhz"]["median"])
        clock = slow[0]["fmax_mhz"]["median"]
        ev = run_prepared(prepare(c, work, width, height, clock_mhz=clock, budget=budget,
                                  what=f"ECP5 row {_depth(c)}"), mesh, camera, width, height)
        m = ev.metrics
        lut = iu["utilization"]["LUT4"]["used"] + tu["utilization"]["LUT4"]["used"]
        dsp = iu["utilization"]["MULT18X18D"]["used"] + tu["utilization"]["MULT18X18D"]["used"]
        row = {"depth": _depth(c), "iu": iu["name"], "tu": tu["name"],
               "iu_mhz": iu["fmax_mhz"]["median"], "tu_mhz": tu["fmax_mhz"]["median"],
               "iu_seeds": len(iu["seeds"]), "tu_seeds": len(tu["seeds"]),
               "clock_mhz": clock, "limited_by": slow[1], "cycles": m["cycles"], "fps": m["fps"],
               "lut4": lut, "lut4_percent": 100.0 * lut / iu["utilization"]["LUT4"]["available"],
               "ff_available": iu["utilization"]["FF"]["available"], "mult18": dsp, "mult18_percent": 100.0 * dsp / iu["utilization"]["MULT18X18D"]["available"],
               "fps_vs_rpu": m["fps"] / RPU["fps"] if same_frame else None, "configured": iu_params(c) == iu_params(cfg)}
        out.append(row)
        log(f"  ECP5 depth {row['depth']}: IU {row['iu_mhz']:.1f} MHz, TU {row['tu_mhz']:.1f} MHz -> "
            f"{clock:.1f} MHz, {m['cycles']:,} cycles, {m['fps']:.2f} fps"
            + (f" ({row['fps_vs_rpu']:.2f}x the RPU's)" if same_frame else "") + ", "
            f"IU + TU {lut:,} LUT4 ({row['lut4_percent']:.0f} %)")
    unit = _unit_fpga(cfg, directory)
    if unit is None:
        ratio = _unit_ratio(cfg)
        unit = None if ratio is None else {"measured": False, "logic_ratio": ratio[0], "note": ratio[1]}
    return {"rows": out, "missing": None if out else "every routed depth is of other RTL",
            "unit": unit, "width": width, "height": height}


def _depth(c: dict) -> str:
    return "/".join(str(c["iu"][k]) for k in STAGES.values())


def markdown(table: dict) -> list[str]:
    L = ["", f"## The FPGA: the Saarland RPU against the ECP5-85 ({device.DEVICE})", "",
         f"Depth = AddStages/MulStages/RecStages/CmpStages of the IU (the TU node step at the same AddStages and "
         f"MulStages). Clock: the slower of the two routed Fmax medians (`trisect fpga`); conference "
         f"{table['width']}x{table['height']} simulated at that clock at that depth"
         + ("." if (table["width"], table["height"]) == (RPU["width"], RPU["height"]) else
            f" (the RPU's frame is {RPU['width']}x{RPU['height']}: no ratio).") , ""]
    if not table["rows"]:
        return L + [f"No row: {table['missing']}.", ""]
    L += ["| design | depth | clock MHz (IU / TU, seeds) | conference fps | vs RPU | cycles | "
          "LUT4 (IU + TU) | MULT18X18D | what is placed |", "|---|---|---|---|---|---|---|---|---|",
          f"| Saarland RPU, {RPU['device']} | - | {RPU['clock_mhz']:.0f} | {RPU['fps']:.1f} | 1.00x | - | - | - | "
          f"{RPU['what']} |"]
    for r in table["rows"]:
        L.append(f"| trisect, ECP5-85{' (configured depth)' if r['configured'] else ''} | {r['depth']} | "
                 f"**{r['clock_mhz']:.1f}** ({r['iu_mhz']:.1f} / {r['tu_mhz']:.1f}; {r['iu_seeds']} / "
                 f"{r['tu_seeds']}) | {r['fps']:.2f} | "
                 + ("n/a" if r["fps_vs_rpu"] is None else f"{r['fps_vs_rpu']:.2f}x") + f" | {r['cycles']:,} | "
                 f"{r['lut4']:,} ({r['lut4_percent']:.0f} %) | {r['mult18']} ({r['mult18_percent']:.0f} %) | "
                 "IU and TU node step, each alone |")
    L += ["", _unit_sentence(table), ""]
    return L


def _unit_sentence(table: dict) -> str:
    u = table["unit"]
    if u is None:
        return "The whole unit: no FPGA result and no whole-unit synthesis to extrapolate from."
    if u["measured"]:
        p = u["percent"]
        return (f"The whole unit (`trisect fpga --designs {u['name']}`): LUT4 {p['LUT4']:.0f} %, FF {p['FF']:.0f} %, "
                f"MULT18X18D {p['MULT18X18D']:.0f} %, DP16KD {p['DP16KD']:.0f} % of the device; {u['note']}.")
    return (f"The whole unit is not placed. Extrapolated, it does not fit: {u['note']}; at that ratio the unit "
            f"would need about {u['logic_ratio'] * table['rows'][0]['lut4_percent']:.0f} % of the device's LUT4 "
            f"(the device has {table['rows'][0]['ff_available']:,} flip-flops).")


def targets(table: dict) -> list[dict]:
    """Issue 12's FPGA targets on the best routed depth: clock >= the RPU's, conference >= 2x its fps,
    the whole unit fitting (its packed utilization from fpga.json, else not measured)."""
    if not table["rows"]:
        return [{"target": "ECP5 clock and conference fps", "measured": "n/a", "goal": f">= {TARGET_MHZ:g} MHz, "
                 f">= {TARGET_FPS:g} fps", "met": None, "note": table["missing"]}]
    best = max(table["rows"], key=lambda r: r["fps"])
    u = table["unit"]
    return [
        {"target": "ECP5 routed clock", "measured": f"{best['clock_mhz']:.1f} MHz", "goal": f">= {TARGET_MHZ:g} MHz",
         "met": best["clock_mhz"] >= TARGET_MHZ,
         "note": f"depth {best['depth']}, limited by the {best['limited_by']}; IU and TU routed each alone, "
                 + ("the whole unit does not fit, so it has no routed clock" if u and u["measured"] and not u["fits"]
                    else "the rest of the unit not placed")},
        {"target": "ECP5 conference fps", "measured": f"{best['fps']:.2f}", "goal": f">= {TARGET_FPS:g} (2x the RPU)",
         "met": None if best["fps_vs_rpu"] is None else best["fps"] >= TARGET_FPS,
         "note": (f"{best['fps_vs_rpu']:.2f}x the RPU's {RPU['fps']} fps" if best["fps_vs_rpu"] is not None else
                  f"not checked: the frame is not the RPU's {RPU['width']}x{RPU['height']}")
                 + f"; at {best['clock_mhz']:.1f} MHz, depth {best['depth']}"},
        {"target": "whole unit fits the ECP5-85",
         "measured": (("fits" if u["fits"] else ", ".join(f"{k} {u['percent'][k]:.0f} %" for k in u["over"]))
                      if u and u["measured"] else "not placed"),
         "goal": "LUT, DSP, BRAM <= 100 %", "met": bool(u and u["measured"] and u["fits"]),
         "note": u["note"] if u else "no whole-unit synthesis"},
    ]
