"""The text report of one simulated frame (`trisect sim`)."""
from __future__ import annotations

from trisect.sim.evaluate import Evaluation


def format_report(label: str, ev: Evaluation) -> str:
    m = ev.metrics
    u, h = m["utilization"], m["hit_rate"]
    tr, it, cu = m["ratio_traversal_intersection_culling"]
    lines = [
        f"{label}: {m['cycles']:,} cycles/frame at {m['clock_mhz']:.1f} MHz ({ev.hardware.clock_source})",
        f"  {m['fps']:.2f} fps, {m['mrays_per_s']:.2f} Mrays/s, {m['tests_per_s'] / 1e6:.2f} M tests/s, "
        f"{m['node_steps_per_s'] / 1e6:.2f} M node steps/s, {m['culls_per_s'] / 1e6:.3f} M culls/s",
        f"  utilization: TU {u['traversal']:.1%}, IU {u['intersection']:.1%}, ray gen {u['ray_generator']:.1%}, "
        f"threads {u['threads']:.1%}, DRAM bus {u['dram_bus']:.1%}",
        f"  cache hit rates: node {h['node']:.1%}, index {h['index']:.1%}, vertex {h['vertex']:.1%}",
        f"  external: {m['external_bytes'] / 1e6:.2f} MB/frame, {m['external_mb_per_s']:.1f} MB/s",
        f"  traversal : intersection : culling = {tr:.2f} : {it:.2f} : {cu:.3f}  "
        f"(per ray: {m['per_ray']['node_steps']:.1f} steps, {m['per_ray']['tests']:.1f} tests)",
    ]
    a = ev.area
    if ev.hardware.simulator_only:
        lines.insert(0, "SIMULATOR ONLY: " + "; ".join(ev.hardware.simulator_only) +
                     ": no RTL implements this configuration, so no area or normalized fps/mm^2")
    elif a is not None and not a["estimated"]:
        lines.append(f"  area {a['total_mm2']:.3f} mm^2 (logic {a['logic_mm2']:.3f} = cells {a['logic_cells_mm2']:.3f} / "
                     f"{a['placement_utilization']} utilization, SRAM {a['sram_mm2']:.3f} in {a['sram_macros']} macros; "
                     f"{a['area_source']}) -> normalized fps/mm^2 {m['normalized_fps_per_mm2']:.3f}")
        big = sorted(a["blocks"].items(), key=lambda kv: -(kv[1]["logic_mm2"] + kv[1]["sram_mm2"]))[:4]
        lines.append("  largest blocks: " + ", ".join(f"{n} {b['logic_mm2'] + b['sram_mm2']:.3f}" for n, b in big))
    elif a is not None:
        lines.append(f"  area {a['total_mm2']:.3f} mm^2 ESTIMATED (logic {a['logic_mm2']:.3f}, SRAM {a['sram_mm2']:.3f}; "
                     f"{a['area_source']}) -> normalized fps/mm^2 {m['normalized_fps_per_mm2']:.3f} (estimated)")
    else:
        lines.append(f"  area and normalized fps/mm^2 not reported: they need the synthesis result of this "
                     f"configuration ({ev.hardware.missing})")
    return "\n".join(lines)
