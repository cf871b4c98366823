"""Area of a mapped netlist: cell instances per module counted in the structural Verilog
Yosys wrote, times each cell's liberty area (not Yosys' `stat`, whose hierarchy semantics and
JSON differ between versions); inclusive of submodules, per module type and per instance of
the top. Black boxes (the SRAM macros of the whole unit) are counted apart, at the area
given for each (their LEF size): `area_um2` is the standard-cell logic only."""
from __future__ import annotations

import re
from pathlib import Path

from trisect.errors import ToolFailed
from trisect.hw.synth.library import LibSetup


def _base(mod: str) -> str:
    return mod.lstrip("\\").split("$", 1)[0]


def netlist_modules(netlist: Path) -> dict[str, dict[str, int]]:
    """Instance counts per module of a structural Verilog netlist written by Yosys:
    {module: {cell type or submodule: count}} (escaped names without the backslash)."""
    mods: dict[str, dict[str, int]] = {}
    cur = None
    inst = re.compile(r"^\s*(\\\S+|[A-Za-z_][\w$]*)\s+(\\\S+|[A-Za-z_][\w$]*)\s*\($")
    with open(netlist) as f:
        for line in f:
            if line.startswith("module "):
                cur = line[7:].split("(", 1)[0].strip().lstrip("\\")
                mods[cur] = {}
            elif line.startswith("endmodule"):
                cur = None
            elif cur is not None:
                m = inst.match(line)
                if m and m.group(1) not in ("module", "input", "output", "inout", "wire", "reg",
                                            "assign", "always", "initial"):
                    t = m.group(1).lstrip("\\")
                    mods[cur][t] = mods[cur].get(t, 0) + 1
    return mods


def analyze_area(netlist: Path, L: LibSetup, top: str,
                 blackboxes: dict[str, float] | None = None) -> dict:
    """Area, cells and flip-flops of `top` and of each module type and instance below it.
    `blackboxes` {cell type: area um2}: instances of these types are not standard cells;
    they are counted per type and instance of the top (`macros`, inclusive of submodules)
    and kept out of `area_um2`."""
    mods = netlist_modules(netlist)
    cells = L.lib.cells
    bb = blackboxes or {}
    local, children, local_bb = {}, {}, {}
    for m, types in mods.items():
        area = ncell = nflop = 0
        ch = {}
        local_bb[m] = {}
        for ct, n in types.items():
            if ct in mods:
                ch[ct] = ch.get(ct, 0) + n
            elif ct in bb:
                local_bb[m][ct] = local_bb[m].get(ct, 0) + n
            elif ct in cells:
                area += cells[ct].area * n
                ncell += n
                nflop += n if ct in L.seq_cells else 0
            else:
                raise ToolFailed(f"unmapped cell type {ct} in module {m} ({netlist})")
        local[m] = (area, ncell, nflop)
        children[m] = ch
    memo = {}

    def incl(m):
        if m not in memo:
            a, c, f = local[m]
            for ch, n in children[m].items():
                ca, cc, cf = incl(ch)
                a, c, f = a + n * ca, c + n * cc, f + n * cf
            memo[m] = (a, c, f)
        return memo[m]

    if top not in mods:
        raise ToolFailed(f"module {top} not in {netlist}")
    a, c, f = incl(top)
    per_type: dict[str, dict] = {}

    def walk(m, mult):
        for ch, n in children[m].items():
            t = _base(ch)
            ca, cc, cf = incl(ch)
            e = per_type.setdefault(t, {"instances": 0, "area_um2": 0.0, "cells": 0, "flops": 0})
            e["instances"] += n * mult
            e["area_um2"] += n * mult * ca
            e["cells"] += n * mult * cc
            e["flops"] += n * mult * cf
            walk(ch, n * mult)

    walk(top, 1)
    for e in per_type.values():
        e["area_um2"] = round(e["area_um2"], 2)
        e["nand2_eq"] = round(e["area_um2"] / L.nand2_area, 1)
    per_inst = {}
    for ch, n in sorted(children[top].items()):
        ca, cc, cf = incl(ch)
        inst = ch.split("$", 1)[1].rsplit(".", 1)[-1] if "$" in ch else ch
        per_inst[inst] = {"module": _base(ch), "area_um2": round(ca * n, 2), "cells": cc * n,
                          "flops": cf * n}
    la, lc, lf = local[top]
    per_inst["(top-level logic)"] = {"module": top, "area_um2": round(la, 2), "cells": lc, "flops": lf}
    out = {
        "area_um2": round(a, 2),
        "area_mm2": round(a / 1e6, 5),
        "cells": c,
        "nand2_eq": round(a / L.nand2_area, 1),
        "flops": f,
        "per_module": dict(sorted(per_type.items())),
        "per_instance": per_inst,
    }
    if blackboxes is not None:
        bmemo: dict[str, dict[str, int]] = {}

        def bb_incl(m):
            if m not in bmemo:
                cnt = dict(local_bb[m])
                for ch, n in children[m].items():
                    for t, k in bb_incl(ch).items():
                        cnt[t] = cnt.get(t, 0) + n * k
                bmemo[m] = cnt
            return bmemo[m]

        def priced(cnt):
            return {"count": sum(cnt.values()),
                    "area_um2": round(sum(bb[t] * k for t, k in cnt.items()), 2),
                    "per_type": dict(sorted(cnt.items()))}

        for ch, n in sorted(children[top].items()):
            inst = ch.split("$", 1)[1].rsplit(".", 1)[-1] if "$" in ch else ch
            per_inst[inst]["macros"] = priced({t: k * n for t, k in bb_incl(ch).items()})
        per_inst["(top-level logic)"]["macros"] = priced(local_bb[top])
        out["macros"] = priced(bb_incl(top))
        out["total_area_um2"] = round(a + out["macros"]["area_um2"], 2)
    return out


def netlist_cells(netlist: Path) -> set[str]:
    """Every cell type or submodule instantiated in a netlist."""
    return {t for types in netlist_modules(netlist).values() for t in types}
