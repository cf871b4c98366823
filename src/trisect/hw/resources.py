"""FP units instantiated in the elaborated intersection unit (Verilator --xml-only cell
tree), by pipeline stage, beside the paper's counts for the unfolded preprocess + core."""
from __future__ import annotations

import xml.etree.ElementTree as ET

from trisect.errors import ToolFailed
from trisect._config import IU_CONFIGS
from trisect.hw import sources
from trisect.hw.synth.process import run_logged
from trisect.hw.verilator import build_root, param_args, verilator

# The paper's unit counts for the unfolded preprocess + core.
PAPER = {"multipliers": 24, "adders": 23, "dividers": 6}
FP_UNITS = ("trisect_fp_mul", "trisect_fp_add", "trisect_fp_rec", "trisect_fp_cmp")
CORE_MODULES = ("trisect_cross3", "trisect_dot3")
# Instance names of the IU's own FP units outside the core modules (rtl/trisect_iu.sv).
PREPROCESS_CELLS = ("u_e1", "u_e2", "u_t", "u_e2t")
CULL_CELLS = ("u_add_p2", "u_add_d", "u_lt0")


def _stage(cell, ancestors: list[str]) -> str:
    if any(a.startswith(CORE_MODULES) for a in ancestors):
        return "core"
    if cell.get("name") in PREPROCESS_CELLS:
        return "preprocess"
    if cell.get("name") in CULL_CELLS:
        return "cull"
    return "normalize"


def resources(config: str) -> dict:
    """FP units of IU configuration `config` (a name of IU_CONFIGS), by kind and stage."""
    params = IU_CONFIGS[config]
    top = sources.toplevel("synth_iu")
    out = build_root() / "xml" / config
    out.mkdir(parents=True, exist_ok=True)
    cmd = [verilator(), "--xml-only", *param_args(params), "--Mdir", str(out), "--top-module",
           top, *map(str, sources.sources("synth_iu"))]
    run_logged(cmd, out / "verilator.log", f"verilator --xml-only {config}",
               cwd=sources.repo_root())
    xml = out / f"V{top}.xml"
    if not xml.exists():
        raise ToolFailed(f"verilator --xml-only wrote no {xml}")
    cells = ET.parse(xml).getroot().find(".//cells")
    counts: dict[str, dict[str, int]] = {}

    def walk(cell, ancestors):
        sub = cell.get("submodname", "")
        kind = next((k for k in FP_UNITS if sub.startswith(k)), None)
        if kind:
            stage = _stage(cell, ancestors)
            counts.setdefault(kind, {}).setdefault(stage, 0)
            counts[kind][stage] += 1
            return  # the units' own sub-cells are pipeline registers
        for child in cell.findall("cell"):
            walk(child, ancestors + [sub])

    for cell in cells.findall("cell"):
        walk(cell, [])
    tot = {k: sum(v.values()) for k, v in counts.items()}
    mul, add = counts.get("trisect_fp_mul", {}), counts.get("trisect_fp_add", {})
    return {"config": config, **params, "by_stage": counts,
            "multipliers": tot.get("trisect_fp_mul", 0), "adders": tot.get("trisect_fp_add", 0),
            "rec": tot.get("trisect_fp_rec", 0), "comparators": tot.get("trisect_fp_cmp", 0),
            "core_multipliers": mul.get("core", 0),
            "pre_core_adders": add.get("core", 0) + add.get("preprocess", 0)}


def resources_all() -> list[dict]:
    return [resources(name) for name in IU_CONFIGS]


def resources_table(rows: list[dict]) -> str:
    lines = [("| config | multipliers (core / total) | adders+subtractors (pre+core / total) "
              "| REC | comparators (cull) | cull extra adders |"),
             "|---|---|---|---|---|---|"]
    for r in rows:
        bs = r["by_stage"]
        lines.append(f"| {r['config']} | {r['core_multipliers']} / {r['multipliers']} | "
                     f"{r['pre_core_adders']} / {r['adders']} | {r['rec']} | {r['comparators']} "
                     f"({bs.get('trisect_fp_cmp', {}).get('cull', 0)}) | "
                     f"{bs.get('trisect_fp_add', {}).get('cull', 0)} |")
    lines.append(f"| paper (unfolded pre+core) | {PAPER['multipliers']} | {PAPER['adders']} | "
                 f"{PAPER['dividers']} dividers | - | - |")
    return "\n".join(lines)
