"""synth.md: the markdown report of every stored result (synth.json, the sweeps, the
gate-level runs). Generated, never edited by hand."""
from __future__ import annotations

from pathlib import Path

from trisect._config import CONFIG
from trisect.hw import results
from trisect.hw.synth.analysis import area_floor, configured_iu, targets
from trisect.outputs import write_text


def floor_markdown(floor: dict) -> list[str]:
    any_e = next(iter(floor.values()))
    mhz, st = any_e["min_mhz"], any_e["stages_at_clock"]
    L = ["## Area floor (SKY130 HD): the FP units alone", "",
         "Instances of each unit type in the IU times the unit's area synthesized alone (pipeline "
         f"sweep below): with no register, and at the smallest depth at which the unit alone "
         f"reaches {mhz:.0f} MHz (" + ", ".join(f"{u} Stages={s}" for u, s in st.items()) + "); "
         "comparators at their area in the IU. Registers between units, delay lines, operand "
         "selects and the result FIFO come on top: the same operation order on the same units "
         "cannot be smaller.", "",
         "| design | trisect_fp_mul | trisect_fp_add | trisect_fp_rec | trisect_fp_cmp | floor, unregistered (mm2) | floor at "
         f"{mhz:.0f} MHz (mm2) | measured (mm2) | floor / measured | floor / 0.5 mm2 |",
         "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for key, e in floor.items():
        n = e["counts"]
        L.append(f"| {key} | {n['trisect_fp_mul']} | {n['trisect_fp_add']} | {n['trisect_fp_rec']} | {n['trisect_fp_cmp']} | "
                 f"{e['comb_um2'] / 1e6:.3f} | {e['clock_um2'] / 1e6:.3f} | {e['area_um2'] / 1e6:.3f} | "
                 f"{e['clock_um2'] / e['area_um2']:.2f} | {e['clock_um2'] / 5e5:.2f} |")
    L.append("")
    for c in ("cull0", "cull1"):
        f1, f2 = floor.get(f"iu_fold1_{c}"), floor.get(f"iu_fold2_{c}")
        if f1 and f2:
            L.append(f"Folding ({c}): area x cycles/test of the unregistered floors, Fold 2 / Fold 1 = "
                     f"2 x {f2['comb_um2'] / 1e6:.3f} / {f1['comb_um2'] / 1e6:.3f} = "
                     f"{2 * f2['comb_um2'] / f1['comb_um2']:.3f} (at {mhz:.0f} MHz: "
                     f"{2 * f2['clock_um2'] / f1['clock_um2']:.3f}).")
    L.append("")
    return L


# the simulator's placement utilization (config/trisect.toml sim.placement_utilization)
UTILIZATION = CONFIG["sim"]["placement_utilization"]
UNIT_CLOCK_MHZ = 125.0   # the whole unit's logic clock target (docs/synthesis.md "The whole unit")


def unit_markdown(data: dict) -> list[str]:
    """The whole-unit entries (trisect_rtu with macro black boxes): per block, macros, total,
    both timings, and the logic against the simulator's (IU + TU) / utilization estimate."""
    L = []
    for lib in results.library_keys(data):
        for key, e in sorted(data[lib].items()):
            if "macros" not in e or e.get("design") != "trisect_rtu":
                continue
            m, mt = e["macros"], e.get("macro_timing", {})
            est = "; **estimated**: no OpenRAM macros of this library here, the SKY130 macros' LEF " \
                "area" if m.get("estimated") else ""
            L += [f"## The whole unit: {lib} {key}", "",
                  f"`trisect_rtu`: every `trisect_sram` of more than `FlopMaxBits` bits tiled from "
                  f"OpenRAM SKY130 macros, kept as black boxes and priced at their LEF size "
                  f"({m.get('area_source', 'LEF')}){est}; smaller ones in flip-flops (logic). "
                  "Logic = standard cells, raw (no placement utilization); per instance of the top, "
                  "inclusive of its submodules. RTL digest "
                  f"`{str(e.get('rtl_digest'))[:12]}`.", "",
                  "| block | module | logic (mm2) | NAND2 eq | flops | share of logic | macros | macro area (mm2) |",
                  "|---|---|---:|---:|---:|---:|---|---:|"]
            rows = sorted(e["per_instance"].items(), key=lambda kv: -kv[1]["area_um2"])
            nand2 = e["area_um2"] / e["nand2_eq"] if e["nand2_eq"] else 1.0
            for inst, b in rows:
                bm = b.get("macros", {})
                kinds = ", ".join(f"{k} x {n}" for k, n in bm.get("per_type", {}).items()) or "-"
                L.append(f"| {inst} | {b['module']} | {b['area_um2'] / 1e6:.4f} | "
                         f"{b['area_um2'] / nand2:,.0f} | {b['flops']:,} | "
                         f"{b['area_um2'] / e['area_um2'] * 100:.1f} % | {kinds} | "
                         f"{bm.get('area_um2', 0.0) / 1e6:.3f} |")
            L += [f"| **unit** | trisect_rtu | **{e['area_um2'] / 1e6:.3f}** | {e['nand2_eq']:,.0f} | "
                  f"{e['flops']:,} | 100 % | {m['count']} macros | **{m['area_um2'] / 1e6:.3f}** |", "",
                  f"Total (logic + macros): **{e['total_area_um2'] / 1e6:.3f} mm2** "
                  f"(logic / {UTILIZATION} + macros: "
                  f"{(e['area_um2'] / UTILIZATION + m['area_um2']) / 1e6:.3f} mm2).", ""]
            cp = e["critical_path"]
            L += [f"Fmax, macro pins unconstrained ({e.get('timing_macros', '')}): "
                  f"**{e['fmax_mhz']:.1f} MHz** ({e['critical_path_ns']:.3f} ns), `{cp['from']}` -> "
                  f"`{cp['to']}`, {cp['cells']} cells, through {' > '.join(cp.get('through', []))} "
                  f"(>= {UNIT_CLOCK_MHZ:g} MHz: {'met' if e['fmax_mhz'] >= UNIT_CLOCK_MHZ else '**not met**'}).",
                  ""]
            bp = e.get("block_paths")
            if bp:
                L += [f"Worst path ending in each block (macro pins unconstrained; the slowest "
                      f"{sum(b['endpoints'] for b in bp.values()):,} endpoints of the unit, each with its worst "
                      "path; a block's paths over a period are counted among those):", "",
                      "| block | worst path (ns) | MHz | starts in | endpoints > 8 ns (125 MHz) | > 10 ns | > 12 ns |",
                      "|---|---:|---:|---|---:|---:|---:|"]
                for inst, b in sorted(bp.items(), key=lambda kv: -kv[1]["worst_path_ns"]):
                    o = b["over_ns"]
                    L.append(f"| {inst} | {b['worst_path_ns']:.3f} | {1000 / b['worst_path_ns']:.1f} | {b['from']} | "
                             f"{o['8.0']:,} | {o['10.0']:,} | {o['12.0']:,} |")
                L.append("")
            if mt:
                pc = mt["paths"]["critical_path"]
                L += [f"Fmax with the macros' timing ({mt.get('note', '')}): **{mt['fmax_mhz']:.1f} MHz** "
                      f"({mt['period_ns']:.3f} ns, limited by {mt['limited_by']}); worst setup path "
                      f"{mt['paths']['critical_path_ns']:.3f} ns, `{pc['from']}` -> `{pc['to']}`, "
                      f"through {' > '.join(pc.get('through', []))}.", ""]
            iu, tu = data[lib].get("iu_fold2_cull1"), data[lib].get("tu_step")
            if iu and tu:
                s = iu["area_um2"] + tu["area_um2"]
                L += [f"Against the simulator's estimate (IU + TU node step) / {UTILIZATION} = "
                      f"({iu['area_um2'] / 1e6:.3f} + {tu['area_um2'] / 1e6:.3f}) / {UTILIZATION} = "
                      f"{s / UTILIZATION / 1e6:.3f} mm2: the unit's logic / {UTILIZATION} is "
                      f"{e['area_um2'] / UTILIZATION / 1e6:.3f} mm2 "
                      f"({e['area_um2'] / s:.2f}x; raw {e['area_um2'] / 1e6:.3f} against "
                      f"{s / 1e6:.3f} mm2).", ""]
    return L


def synth_markdown(data: dict, sweep: dict) -> list[str]:
    """The sections of synth.json (its targets and area floor with the FP-unit sweep)."""
    meta = data.get("meta", {})
    L = []
    if meta:
        L += [f"Tools: {meta.get('tools', {}).get('yosys', '?')}; OpenSTA "
              f"{meta.get('tools', {}).get('opensta', '?')}. ABC delay target "
              f"{meta.get('period_target_ns', '?')} ns. Last run {meta.get('date', '?')} at commit "
              f"{meta.get('git', '?')}; each entry carries the digest of its RTL sources "
              "(`rtl_digest`).", ""]
    libs = results.library_keys(data)
    if libs:
        L += ["## Area and clock", "",
              "| library | design | area (um2) | NAND2 eq | cells | flops | critical path (ns) "
              "| Fmax (MHz) | cycles/test | M tests/s |",
              "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|"]
        for lib in libs:
            for key, e in sorted(data[lib].items()):
                cpt = e.get("cycles_per_test")
                L.append(f"| {lib} | {key} | {e['area_um2']:,.0f} | {e['nand2_eq']:,.0f} | "
                         f"{e['cells']:,} | {e['flops']:,} | {e['critical_path_ns']:.3f} | "
                         f"{e['fmax_mhz']:.1f} | {cpt if cpt else '-'} | "
                         f"{e.get('mtests_per_s', '-') if cpt else '-'} |")
        L.append("")
        cross = [(k, data["sky130hd"][k], data["sg13g2"][k]) for k in sorted(data.get("sky130hd", {}))
                 if k in data.get("sg13g2", {})]
        if cross:
            L += ["## Cross-check SKY130 HD vs IHP SG13G2", "",
                  "| design | SKY130 um2 | SG13G2 um2 | ratio | SKY130 NAND2 | SG13G2 NAND2 | "
                  "NAND2 ratio | SKY130 MHz | SG13G2 MHz |", "|---|---:|---:|---:|---:|---:|---:|---:|---:|"]
            for k, a, b in cross:
                L.append(f"| {k} | {a['area_um2']:,.0f} | {b['area_um2']:,.0f} | "
                         f"{b['area_um2'] / a['area_um2']:.2f} | {a['nand2_eq']:,.0f} | "
                         f"{b['nand2_eq']:,.0f} | {b['nand2_eq'] / a['nand2_eq']:.2f} | "
                         f"{a['fmax_mhz']:.1f} | {b['fmax_mhz']:.1f} |")
            L.append("")
        tg = targets(data, sweep)
        if tg:
            L += ["## Targets (issue 3)", "", "| target | measured | goal | met | ratio / note |",
                  "|---|---|---|---|---|"]
            for t in tg:
                L.append(f"| {t['target']} | {t['measured']} | {t['goal']} | "
                         f"{'yes' if t['met'] else '**no**'} | {t['note']} |")
            L.append("")
        L += unit_markdown(data)
        floor = area_floor(data, sweep)
        if floor:
            L += floor_markdown(floor)
        sky = data.get("sky130hd", {})
        for fold in (1, 2):
            c0, c1 = sky.get(f"iu_fold{fold}_cull0"), sky.get(f"iu_fold{fold}_cull1")
            if not (c0 and c1):
                continue
            L += [f"### Cost of culling, Fold {fold} (SKY130 HD, cull1 - cull0 per module type)", "",
                  "| module | instances | area cull0 (um2) | area cull1 (um2) | delta (um2) | "
                  "delta flops |", "|---|---:|---:|---:|---:|---:|"]
            z = {"instances": 0, "area_um2": 0.0, "flops": 0}
            for m in sorted(set(c0["per_module"]) | set(c1["per_module"])):
                a, b = c0["per_module"].get(m, z), c1["per_module"].get(m, z)
                L.append(f"| {m} | {a['instances']} -> {b['instances']} | {a['area_um2']:,.0f} | "
                         f"{b['area_um2']:,.0f} | {b['area_um2'] - a['area_um2']:+,.0f} | "
                         f"{b['flops'] - a['flops']:+,} |")
            la = c0["per_instance"].get("(top-level logic)", {}).get("area_um2", 0.0)
            lb = c1["per_instance"].get("(top-level logic)", {}).get("area_um2", 0.0)
            L += [f"| (iu top-level logic) | | {la:,.0f} | {lb:,.0f} | {lb - la:+,.0f} | |",
                  f"| **IU total** | | {c0['area_um2']:,.0f} | {c1['area_um2']:,.0f} | "
                  f"**{c1['area_um2'] - c0['area_um2']:+,.0f}** | {c1['flops'] - c0['flops']:+,} |", ""]
        for lib in libs:
            for key, e in sorted(data[lib].items()):
                if lib != "sky130hd" or not configured_iu(e):
                    continue
                L += [f"### {lib} {key}: area per module type", "",
                      "Inclusive of submodules (types nest: a trisect_fp_mul inside trisect_cross3 counts in both).",
                      "", "| module | instances | area (um2) | NAND2 eq | flops | share of IU |",
                      "|---|---:|---:|---:|---:|---:|"]
                for m, pm in e["per_module"].items():
                    L.append(f"| {m} | {pm['instances']} | {pm['area_um2']:,.0f} | "
                             f"{pm['nand2_eq']:,.0f} | {pm['flops']:,} | "
                             f"{pm['area_um2'] / e['area_um2'] * 100:.1f} % |")
                cp = e.get("critical_path", {})
                L += ["", f"Critical path: `{cp.get('from')}` -> `{cp.get('to')}`, "
                          f"{cp.get('cells')} cells, {e['critical_path_ns']:.3f} ns.", ""]
    return L


def sweep_markdown(sweep: dict) -> list[str]:
    L = []
    if sweep.get("points"):
        L += ["## Pipeline depth sweep (FP units alone)", "",
              f"Library {sweep.get('library')}, ABC delay target {sweep.get('period_target_ns')} ns. "
              "Stages = pipeline registers inside the unit; every port registered by the wrapper.",
              "", "| unit | Stages | area (um2) | flops | critical path (ns) | Fmax (MHz) |",
              "|---|---:|---:|---:|---:|---:|"]
        for p in sweep["points"]:
            L.append(f"| {p['unit']} | {p['stages']} | {p['area_um2']:,.0f} | {p['flops']} | "
                     f"{p['critical_path_ns']:.3f} | {p['fmax_mhz']:.1f} |")
        L += ["", "![pipeline sweep](sweep.png)", ""]
    return L


def depth_markdown(depth: dict) -> list[str]:
    L = []
    if depth.get("points"):
        cpt = depth["cycles_per_test"]
        L += [f"## Pipeline depth of the whole IU ({depth['config']}, {depth['library']})", "",
              "`trisect synth depth`: the IU synthesized at each AddStages / MulStages / RecStages "
              "(the FP units' `Stages` parameters; comparators stay combinational). Latency = "
              "cycles from acceptance to `out_valid_o` (the RTL timeline, `trisect._config.iu_pipeline_latency` + 1, "
              "which the co-simulation harness checks).", "",
              "| add/mul/rec | latency | area (mm2) | flops | critical path (ns) | Fmax (MHz) | "
              "M tests/s | area x time/test (mm2 ns) | critical path |",
              "|---|---:|---:|---:|---:|---:|---:|---:|---|"]
        for p in depth["points"]:
            cp = p.get("critical_path", {})
            L.append(f"| {p['add_stages']}/{p['mul_stages']}/{p['rec_stages']} | {p['latency']} | "
                     f"{p['area_um2'] / 1e6:.3f} | {p['flops']:,} | {p['critical_path_ns']:.3f} | "
                     f"{p['fmax_mhz']:.1f} | {p['mtests_per_s']:.1f} | "
                     f"{p['area_um2'] / 1e6 * cpt * p['critical_path_ns']:.2f} | "
                     f"`{cp.get('from')}` -> `{cp.get('to')}` |")
        L += ["", "![IU pipeline depth](iu_depth.png)", ""]
    return L


def gatesim_markdown(gls: dict) -> list[str]:
    L = []
    if gls.get("runs"):
        L += ["## Gate-level equivalence (SKY130 HD netlist vs C++ model)", "",
              "Verilator on the mapped netlist with cell models generated from the liberty, "
              "driven by the RTL co-simulation harness (random gaps and backpressure, scoreboard "
              "by tag, every output bit compared with the model).", "",
              "| design | harness | vectors | mismatches | result | seed | commit | rtl_digest |",
              "|---|---|---:|---:|---|---:|---|---|"]
        for r in gls["runs"]:
            L.append(f"| {r['design']} | {r['harness']} | {r['vectors']:,} | {r['mismatches']} | "
                     f"{'PASS' if r['passed'] else '**FAIL**'} | {r['seed']} | {r.get('git', '?')} | "
                     f"{str(r.get('rtl_digest', '?'))[:12]} |")
        L.append("")
    return L


def write_markdown(res_dir: Path) -> Path:
    """Rewrite res_dir/synth.md from the JSON files beside it; a malformed entry is a UserError
    naming its file."""
    data, sweep, depth, gls = (results.load(n, res_dir) for n in ("synth.json", "sweep.json", "iu_depth.json",
                                                                     "gatesim.json"))
    L = ["# trisect synthesis results", "",
         "Generated by `trisect synth` (docs/synthesis.md); do not edit by hand. "
         "Standard-cell area only (no placement utilization, no SRAM), typical corner, "
         "ideal clock, no wire load; every port registered by a timing wrapper.", ""]
    with results.reading(res_dir / "synth.json", res_dir / "sweep.json"):
        L += synth_markdown(data, sweep)
    with results.reading(res_dir / "sweep.json"):
        L += sweep_markdown(sweep)
    with results.reading(res_dir / "iu_depth.json"):
        L += depth_markdown(depth)
    with results.reading(res_dir / "gatesim.json"):
        L += gatesim_markdown(gls)
    path = res_dir / "synth.md"
    return write_text(path, "\n".join(L) + "\n")
