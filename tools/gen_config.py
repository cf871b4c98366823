#!/usr/bin/env python3
"""Generate the C++ header, the SystemVerilog package and the Python view of
config/trisect.toml (the single source of truth), including the reciprocal table.

    python tools/gen_config.py           # write generated files
    python tools/gen_config.py --check   # exit 1 if any generated file is stale
"""
from __future__ import annotations

import argparse
import sys
import tomllib
from fractions import Fraction
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
CONFIG = ROOT / "config" / "trisect.toml"
OUTPUTS = {
    "hpp": ROOT / "generated" / "trisect_config.hpp",
    "sv": ROOT / "generated" / "trisect_pkg.sv",
    "py": ROOT / "src" / "trisect" / "_config.py",
}
HEADER = "generated from config/trisect.toml by tools/gen_config.py: do not edit"


def rec_tables(rec: dict) -> tuple[list[int], list[int], list[int]]:
    """Taylor coefficients around each segment midpoint, rounded to nearest."""
    k = rec["index_bits"]
    c0, c1, c2 = [], [], []
    for i in range(1 << k):
        x0 = 1 + Fraction(2 * i + 1, 1 << (k + 1))
        c0.append(round((1 / x0) * (1 << rec["c0_frac_bits"])))
        c1.append(round((1 / x0**2) * (1 << rec["c1_frac_bits"])))
        c2.append(round((1 / x0**3) * (1 << rec["c2_frac_bits"])))
    return c0, c1, c2


def flatten(cfg: dict) -> list[tuple[str, str, object]]:
    """(section, key, value) for every scalar, in file order; a sub-table [a.b] is section a_b."""
    out = []
    for s, body in cfg.items():
        for k, v in body.items():
            out += flatten({f"{s}_{k}": v}) if isinstance(v, dict) else [(s, k, v)]
    return out


def camel(section: str, key: str) -> str:
    return "".join(p.capitalize() for p in f"{section}_{key}".split("_"))


def validate(cfg: dict) -> None:
    fp, rec, iu = cfg["fp"], cfg["rec"], cfg["iu"]
    if (fp["exp_bits"], fp["man_bits"]) != (8, 23):
        raise SystemExit("config: only binary32 (exp_bits=8, man_bits=23) is implemented")
    if iu["fold"] not in (1, 2):
        raise SystemExit(f"config: iu.fold must be 1 or 2, got {iu['fold']}")
    if not 4 <= rec["index_bits"] <= 10:
        raise SystemExit("config: rec.index_bits must be in 4..10")
    for s, k, v in flatten(cfg):
        if isinstance(v, (int, float)) and not isinstance(v, bool) and v < 0:
            raise SystemExit(f"config: {s}.{k} must not be negative")
    if cfg["traversal"]["stack_depth"] < cfg["bvh"]["max_depth"]:
        raise SystemExit("config: traversal.stack_depth must be >= bvh.max_depth")


def gen_hpp(cfg: dict, tables) -> str:
    out = [f"// {HEADER}", "#pragma once", "#include <cstdint>", "", "namespace trisect::cfg {", ""]
    for s, k, v in flatten(cfg):
        name = "k" + camel(s, k)
        if isinstance(v, bool):
            out.append(f"inline constexpr bool {name} = {'true' if v else 'false'};")
        elif isinstance(v, int):
            out.append(f"inline constexpr std::uint32_t {name} = {v}u;")
        elif isinstance(v, str):
            out.append(f'inline constexpr const char* {name} = "{v}";')
        else:
            out.append(f"inline constexpr double {name} = {v!r};")
    n = 1 << cfg["rec"]["index_bits"]
    for name, tab in zip(("kRecC0", "kRecC1", "kRecC2"), tables):
        out.append("")
        out.append(f"inline constexpr std::uint32_t {name}[{n}] = {{")
        for i in range(0, n, 8):
            out.append("    " + ", ".join(f"0x{x:08x}u" for x in tab[i:i + 8]) + ",")
        out.append("};")
    out += ["", "}  // namespace trisect::cfg", ""]
    return "\n".join(out)


def gen_sv(cfg: dict, tables) -> str:
    out = [f"// {HEADER}", "package trisect_pkg;", ""]
    for s, k, v in flatten(cfg):
        name = camel(s, k)
        if isinstance(v, bool):
            out.append(f"  localparam bit {name} = 1'b{int(v)};")
        elif isinstance(v, int):
            out.append(f"  localparam int unsigned {name} = {v};")
        elif isinstance(v, str):
            out.append(f'  localparam string {name} = "{v}";')
        else:
            # Reals are software-only (SAH costs); keep them visible but not synthesised.
            out.append(f"  localparam real {name} = {v!r};")
    rec = cfg["rec"]
    k = rec["index_bits"]
    widths = (rec["c0_frac_bits"], rec["c1_frac_bits"], rec["c2_frac_bits"])
    for name, tab, w in zip(("rec_c0", "rec_c1", "rec_c2"), tables, widths):
        out += ["", f"  // Reciprocal table: value = entry / 2^{w}.",
                f"  function automatic logic [{w - 1}:0] {name}(input logic [{k - 1}:0] idx);",
                "    unique case (idx)"]
        for i, x in enumerate(tab):
            assert x < (1 << w), "table entry overflows its field"
            out.append(f"      {k}'d{i}: {name} = {w}'h{x:x};")
        out += ["      default: " + name + f" = '0;", "    endcase", "  endfunction"]
    out += ["", "endpackage", ""]
    return "\n".join(out)


def gen_py(cfg: dict, tables) -> str:
    lines = [f'"""{HEADER}."""', "", "CONFIG = {"]
    for s, body in cfg.items():
        lines.append(f"    {s!r}: {{")
        for k, v in body.items():
            lines.append(f"        {k!r}: {v!r},")
        lines.append("    },")
    lines.append("}")
    for name, tab in zip(("REC_C0", "REC_C1", "REC_C2"), tables):
        lines.append(f"{name} = {tuple(tab)!r}")
    lines.append("")
    return "\n".join(lines)


def render_all() -> dict[str, str]:
    cfg = tomllib.loads(CONFIG.read_text())
    validate(cfg)
    tables = rec_tables(cfg["rec"])
    return {"hpp": gen_hpp(cfg, tables), "sv": gen_sv(cfg, tables), "py": gen_py(cfg, tables)}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--check", action="store_true", help="only check that generated files are current")
    args = ap.parse_args()
    stale = []
    for key, text in render_all().items():
        path = OUTPUTS[key]
        if path.exists() and path.read_text() == text:
            continue
        stale.append(path)
        if not args.check:
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(text)
    if args.check and stale:
        print("stale generated files (run python tools/gen_config.py):", *map(str, stale), sep="\n  ")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
