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

from trisect.hw import results, sources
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
               "tu_step": "TU node step (`tu_step`)"}
CONFIGURED = ("sky130hd", "iu_fold2_cull1")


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


def _util(e: dict, k: str) -> str:
    u = e["utilization"][k]
    return f"{u['used']:,} ({u['percent']:.1f} %)" if u["used"] else "0"


def fpga_table(fpga: dict) -> str:
    L = ["| design | LUT4 (of 83,640) | FF (of 83,640) | MULT18X18D (of 156) | DP16KD (of 208) | "
         "Fmax median | min .. max (spread) | seeds |",
         "|---|---:|---:|---:|---:|---:|---:|---:|"]
    for name, e in fpga["entries"].items():
        f = e["fmax_mhz"]
        L.append(f"| {FPGA_LABELS.get(name, name)} | {_util(e, 'LUT4')} | {_util(e, 'FF')} | "
                 f"{_util(e, 'MULT18X18D')} | {_util(e, 'DP16KD')} | **{f['median']:.2f} MHz** | "
                 f"{f['min']:.2f} .. {f['max']:.2f} ({f['spread_mhz']:.2f} MHz, "
                 f"{f['spread_percent']:.1f} %) | {len(e['seeds'])} |")
    seeds = " / ".join(str(s) for s in next(iter(fpga["entries"].values()))["seeds"])
    per = ", ".join(f"{n.split('_')[0].upper()} " + " / ".join(f"{p['fmax_mhz']:.2f}" for p in e["per_seed"])
                    for n, e in fpga["entries"].items())
    L += ["", f"Per seed (MHz, seeds {seeds}): {per}."]
    return "\n".join(L)


def readme_lines(synth: dict, fpga: dict) -> list[str]:
    """The README's results-at-a-glance cells for the IU / TU synthesis and the FPGA."""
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
    return out


def regions(directory: Path | None = None) -> dict[str, dict[str, str]]:
    """{docs file: {region name: generated text}} from the stored results."""
    synth, fpga = results.load("synth.json", directory), results.load("fpga.json", directory)
    out: dict[str, dict[str, str]] = {}
    if synth:
        out["docs/synthesis.md"] = {"synth-results": synth_table(synth)}
    if fpga.get("entries"):
        out["docs/fpga.md"] = {"fpga-results": fpga_table(fpga)}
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
