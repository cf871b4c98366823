"""The hardware figures quoted in README.md and docs/, generated from the stored results so
that a quoted number cannot drift from the result file it comes from.

Tables in docs/ sit between `<!-- begin NAME -->` and `<!-- end NAME -->` and are rewritten
by `update_docs` (`trisect synth report`, `trisect fpga report`); README's one-line results
are checked as exact text (tests/test_doc_figures.py), since a comment cannot sit inside a
markdown table.
"""
from __future__ import annotations

import re
from pathlib import Path

from trisect._config import CONFIG, iu_pipeline_latency, tu_latency
from trisect.hw import results, sources
from trisect.hw.fpga import report as fpga_report
from trisect.hw.fpga import store as fpga_store
from trisect.hw.synth.designs import RTU_TOP, overrides
from trisect.outputs import write_text

SYNTH_ROWS = (  # (label, library, entry name)
    ("Fold 1, no culling", "sky130hd", "iu_fold1_cull0"),
    ("Fold 1, culling", "sky130hd", "iu_fold1_cull1"),
    ("Fold 2, no culling", "sky130hd", "iu_fold2_cull0"),
    ("**Fold 2, culling** (the paper's design)", "sky130hd", "iu_fold2_cull1"),
    ("Fold 2, culling, IHP SG13G2", "sg13g2", "iu_fold2_cull1"),
    ("TU node step (`rtl/trisect_tu_step.sv`, both children per cycle)", "sky130hd", "tu_step"),
    ("TU node step, IHP SG13G2", "sg13g2", "tu_step"),
)
FPGA_LABELS = {"iu_fold2_cull1": "IU, Fold 2 + culling (`iu_fold2_cull1`)",
               "tu_step": "TU node step (`tu_step`)", "rtu": "the whole unit (`rtu`)"}
CONFIGURED = ("sky130hd", "iu_fold2_cull1")
UNIT = "rtu"  # the whole unit at the configured sizes (`trisect synth unit`)
UNIT_LIBS = (("sky130hd", "SKY130 HD"), ("sg13g2", "SG13G2"))


def _unit_entries(synth: dict) -> list[tuple[str, dict]]:
    return [(label, synth[lib][UNIT]) for lib, label in UNIT_LIBS if UNIT in synth.get(lib, {})]


def _utilization() -> float:
    return CONFIG["sim"]["placement_utilization"]


def _unit_mm2(e: dict, u: float) -> float:
    """The unit's area: standard cells over the placement utilization, plus the macros."""
    return (e["area_um2"] / u + e["macros"]["area_um2"]) / 1e6


def _rate(e: dict) -> str:
    if e.get("mtests_per_s") is not None:
        return f"{e['mtests_per_s']:.1f} M"
    return f"{e['fmax_mhz']:.0f} M steps" if e["lib"] == "sky130hd" else ""


def synth_table(synth: dict) -> str:
    L = ["| configuration | area (mm²) | NAND2 eq | flip-flops | critical path | Fmax | tests/s |",
         "|---|---:|---:|---:|---:|---:|---:|"]
    for label, lib, name in SYNTH_ROWS:
        e = synth[lib][name]
        bold = (lib, name) == CONFIGURED
        area, mhz = f"{e['area_um2'] / 1e6:.3f}", f"{e['fmax_mhz']:.1f} MHz"
        if bold:
            area, mhz = f"**{area}**", f"**{mhz}**"
        L.append(f"| {label} | {area} | {e['nand2_eq'] / 1e3:.0f} k | {e['flops']:,} | "
                 f"{e['critical_path_ns']:.2f} ns | {mhz} | {_rate(e)} |")
    return "\n".join(L)


def unit_table(synth: dict) -> str:
    """The whole unit per library: logic, macros, total, flops, both clocks."""
    ents, u = _unit_entries(synth), _utilization()
    L = ["| | " + " | ".join(label for label, _ in ents) + " |", "|---|" + "---:|" * len(ents)]

    def row(what, fmt):
        L.append(f"| {what} | " + " | ".join(fmt(e) for _, e in ents) + " |")

    def mt(e):
        m = e["macro_timing"]
        return f"{m['fmax_mhz']:.1f} MHz ({1000 / m['fmax_mhz']:.2f} ns)"

    row("logic (standard cells, raw)", lambda e: f"{e['area_um2'] / 1e6:.3f} mm²")
    row(f"logic / {u} placement utilization", lambda e: f"{e['area_um2'] / u / 1e6:.3f} mm²")
    row("SRAM: OpenRAM macros at their LEF size",
        lambda e: f"{e['macros']['count']} macros, {e['macros']['area_um2'] / 1e6:.3f} mm²"
        + (" (SKY130 macros: estimate)" if e["macros"].get("estimated") else ""))
    row(f"**unit** (logic / {u} + macros)",
        lambda e: f"**{_unit_mm2(e, u):.3f} mm²**")
    row("cells / flip-flops", lambda e: f"{e['cells']:,} / {e['flops']:,}")
    row("Fmax, macro pins unconstrained (the logic alone)",
        lambda e: f"**{e['fmax_mhz']:.1f} MHz** ({e['critical_path_ns']:.2f} ns)")
    row("Fmax with the macros' datasheet timing (the unit's clock)", mt)
    return "\n".join(L)


def _variant(e: dict) -> str:
    """The parameters in which a whole-unit entry differs from the configured unit."""
    over = overrides(RTU_TOP, e["params"])
    return ", ".join(f"{k}={v}" for k, v in sorted(over.items())) or "the configured unit (`rtu`)"


def unit_variants_table(synth: dict) -> str:
    """Every synthesized whole unit, one row per parameter set (the configured unit first):
    logic, unit area and clock (the macros' datasheet timing) in each library."""
    u = _utilization()
    names = sorted({n for lib, _ in UNIT_LIBS for n, e in synth.get(lib, {}).items()
                    if e.get("design") == RTU_TOP}, key=lambda n: (n != UNIT, n))
    L = ["| unit: parameters other than the configured unit's | " + " | ".join(
             f"{label}: logic, unit, clock" for _, label in UNIT_LIBS) + " |",
         "|---|" + "---|" * len(UNIT_LIBS)]
    for n in names:
        ents = [synth.get(lib, {}).get(n) for lib, _ in UNIT_LIBS]
        first = next(e for e in ents if e)
        cells = [f"{e['area_um2'] / 1e6:.3f} mm², {_unit_mm2(e, u):.3f} mm², "
                 f"{e['macro_timing']['fmax_mhz']:.1f} MHz" if e else "not synthesized" for e in ents]
        L.append(f"| {_variant(first)} | " + " | ".join(cells) + " |")
    return "\n".join(L)


def _util(e: dict, k: str) -> str:
    u = e["utilization"][k]
    return f"{u['used']:,} ({u['percent']:.1f} %)" if u["used"] else "0"


STAGE_PARAMS = ("AddStages", "MulStages", "RecStages", "CmpStages")


def _depth_of(e: dict) -> str:
    return "/".join(str(e["params"][k]) for k in STAGE_PARAMS if k in e["params"])


def _at_other_depth(e: dict) -> bool:
    """An IU or node step placed at pipeline depths other than the configured ones."""
    if e["design"] not in ("trisect_iu", "trisect_tu_step"):
        return False
    iu = CONFIG["iu"]
    want = {"AddStages": iu["add_stages"], "MulStages": iu["mul_stages"], "RecStages": iu["rec_stages"],
            "CmpStages": iu["cmp_stages"]}
    return any(e["params"][k] != want[k] for k in STAGE_PARAMS if k in e["params"])


def fpga_depth_table(fpga: dict) -> str:
    """Seed 1 of the configured IU and node step against the same designs at other depths."""
    L = ["| design | depth | latency (cycles) | LUT4 | FF | Fmax, seed 1 | critical path, seed 1 |",
         "|---|---|---:|---:|---:|---:|---:|"]
    ents = sorted(((n, e) for n, e in fpga["entries"].items() if e["design"] in ("trisect_iu", "trisect_tu_step")),
                  key=lambda kv: (kv[1]["design"], _at_other_depth(kv[1]), kv[0]))
    for n, e in ents:
        p, s1 = e["params"], next((s for s in e["per_seed"] if s["seed"] == 1), None)
        if s1 is None:
            continue
        lat = (iu_pipeline_latency(p["Fold"], p["AddStages"], p["MulStages"], p["RecStages"], p["CmpStages"]) + 1
               if e["design"] == "trisect_iu" else tu_latency(p["AddStages"], p["MulStages"]))
        L.append(f"| `{n}` | {_depth_of(e)}{'' if _at_other_depth(e) else ' (configured)'} | {lat} | "
                 f"{e['utilization']['LUT4']['used']:,} | {e['utilization']['FF']['used']:,} | "
                 f"**{s1['fmax_mhz']:.2f} MHz** | {s1['critical_path_ns']:.2f} ns, {s1['logic_levels']} levels |")
    return "\n".join(L)


def fpga_table(fpga: dict) -> str:
    """The place-and-route table of the designs at their configured depths (fpga_depth_table
    has the others)."""
    L = ["| design | LUT4 (of 83,640) | FF (of 83,640) | MULT18X18D (of 156) | DP16KD (of 208) | "
         "Fmax median | min .. max (spread) | seeds |",
         "|---|---:|---:|---:|---:|---:|---:|---:|"]
    entries = sorted(((n, e) for n, e in fpga["entries"].items() if not _at_other_depth(e)),
                     key=lambda kv: (kv[0] not in FPGA_LABELS, kv[1]["design"], kv[0]))
    for name, e in entries:
        f = e["fmax_mhz"]
        cells = (f"| {FPGA_LABELS.get(name, name)} | {_util(e, 'LUT4')} | {_util(e, 'FF')} | "
                 f"{_util(e, 'MULT18X18D')} | {_util(e, 'DP16KD')} | ")
        if not fpga_store.placed(e):
            L.append(cells + f"**does not fit** ({', '.join(e['over_capacity'])} over 100 %) | "
                     "not placed: packed only | - |")
            continue
        L.append(cells + f"**{f['median']:.2f} MHz** | "
                 f"{f['min']:.2f} .. {f['max']:.2f} ({f['spread_mhz']:.2f} MHz, "
                 f"{f['spread_percent']:.1f} %) | {len(e['seeds'])} |")
    per = "; ".join(f"`{n}` " + " / ".join(f"{p['fmax_mhz']:.2f}" for p in e["per_seed"])
                    + f" (seed{'s' if len(e['seeds']) > 1 else ''} {' / '.join(map(str, e['seeds']))})"
                    for n, e in entries if fpga_store.placed(e))
    L += ["", f"Per seed (MHz): {per}."]
    return "\n".join(L)


def readme_lines(synth: dict, fpga: dict) -> list[str]:
    """The README's results-at-a-glance cells for the IU / TU synthesis, the FPGA and the
    whole unit."""
    iu, tu = synth["sky130hd"]["iu_fold2_cull1"], synth["sky130hd"]["tu_step"]
    out = [f"{iu['area_um2'] / 1e6:.3f} mm², {iu['fmax_mhz']:.1f} MHz ({iu['mtests_per_s']:.1f} M tests/s); "
           f"TU node step {tu['area_um2'] / 1e6:.3f} mm², {tu['fmax_mhz']:.0f} MHz"]
    fi, ft = fpga["entries"].get("iu_fold2_cull1"), fpga["entries"].get("tu_step")
    if fi and ft:
        out.append(f"Fold 2 + culling {fi['utilization']['LUT4']['used']:,} LUT4, "
                   f"{fi['utilization']['MULT18X18D']['used']} MULT18X18D, {fi['fmax_mhz']['median']:.1f} MHz "
                   f"routed (median of {len(fi['seeds'])} seeds, spread {fi['fmax_mhz']['spread_percent']:.1f} %); "
                   f"TU {ft['utilization']['LUT4']['used']:,} LUT4, {ft['utilization']['MULT18X18D']['used']} DSP, "
                   f"{ft['fmax_mhz']['median']:.1f} MHz")
    ents, u = dict(_unit_entries(synth)), _utilization()
    sky, sg = ents.get("SKY130 HD"), ents.get("SG13G2")
    if sky and sg:
        tot = [_unit_mm2(e, u) for e in (sky, sg)]
        out.append(f"logic {sky['area_um2'] / 1e6:.3f} ({sg['area_um2'] / 1e6:.3f}) mm² of standard cells "
                   f"+ {sky['macros']['count']} OpenRAM SRAM macros {sky['macros']['area_um2'] / 1e6:.3f} mm² "
                   f"= {tot[0]:.2f} ({tot[1]:.2f}) mm² with {u} placement utilization; "
                   f"{sky['fmax_mhz']:.1f} ({sg['fmax_mhz']:.1f}) MHz, "
                   f"{sky['macro_timing']['fmax_mhz']:.1f} MHz with the macros' timing")
    return out


def regions(directory: Path | None = None) -> dict[str, dict[str, str]]:
    """{docs file: {region name: generated text}} from the stored results."""
    synth, fpga = results.load("synth.json", directory), results.load("fpga.json", directory)
    out: dict[str, dict[str, str]] = {}
    if synth:
        out["docs/synthesis.md"] = {"synth-results": synth_table(synth)}
        if _unit_entries(synth):
            out["docs/synthesis.md"]["unit-results"] = unit_table(synth)
            out["docs/synthesis.md"]["unit-variants"] = unit_variants_table(synth)
    if fpga.get("entries"):
        out["docs/fpga.md"] = {"fpga-results": fpga_table(fpga), "fpga-depth": fpga_depth_table(fpga)}
        if UNIT in fpga["entries"]:
            out["docs/fpga.md"]["fpga-unit"] = "\n\n".join([*results.lag_notices(directory, "fpga.json"),
                                                            fpga_report.block_table(fpga["entries"][UNIT])])
    return out


def _pattern(name: str) -> re.Pattern:
    return re.compile(rf"(<!-- begin {re.escape(name)} -->\n)(.*?)(\n<!-- end {re.escape(name)} -->)", re.S)


def stale_regions(repo: Path, directory: Path | None = None) -> list[str]:
    """Every marked region of docs/ whose text differs from the results (or is missing)."""
    bad = []
    for rel, regs in regions(directory).items():
        text = (repo / rel).read_text()
        for name, body in regs.items():
            m = _pattern(name).search(text)
            if not m or m.group(2) != body:
                bad.append(f"{rel}: region '{name}'" + ("" if m else " (markers missing)"))
    return bad


def update_docs(repo: Path, directory: Path | None = None) -> list[Path]:
    """Rewrite the marked regions of docs/ from the results; the files that changed."""
    changed = []
    for rel, regs in regions(directory).items():
        path = repo / rel
        if not path.is_file():
            continue
        text = new = path.read_text()
        for name, body in regs.items():
            new = _pattern(name).sub(lambda m, b=body: m.group(1) + b + m.group(3), new)
        if new != text:
            write_text(path, new)
            changed.append(path)
    return changed


def refresh(out: Path) -> list[Path]:
    """After a report of `out` was written: when `out` holds the shipped results (which the
    docs quote) in a checkout, rewrite the docs' tables from them."""
    if not results.rtl_available() or out.resolve() != results.results_dir().resolve():
        return []
    return update_docs(sources.repo_root(), out)
