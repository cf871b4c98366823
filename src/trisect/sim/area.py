"""Area of the ray tracing units at 130 nm, mm^2 (docs/simulator.md "Area model").

Measured (`unit_area`): the whole unit's synthesis, its standard-cell area / placement
utilization + its SRAM macros at their LEF area, per block.

Estimated (`area_model`, when no synthesis of the whole unit matches and the caller asked for
the estimate): one unit = (IU + traversal_units x TU) standard-cell area / placement
utilization + SRAM.
The IU and TU areas are the synthesized ones of the simulated configuration (trisect.sim.
hardware). SRAM: the caches including tags (single-ported) at sim.sram_um2_per_bit; the thread
stacks and the per-thread ray and hit state (read by the TU while the IU writes hits: two
ports) at sim.sram_2p_um2_per_bit. Every unit has its own logic and SRAM.
"""
from __future__ import annotations

# The macros whose LEF area per bit are sim.sram_um2_per_bit / sim.sram_2p_um2_per_bit.
CACHE_MACRO, STATE_MACRO = "sky130_sram_2kbyte_1rw_32x512_8", "sky130_sram_2kbyte_1rw1r_32x512_8"
SRAM_SOURCE = (f"OpenRAM SKY130 macros (VLSIDA/sky130_sram_macros; sizes in config/sram_macros.toml): "
               f"caches at {CACHE_MACRO}, stacks and ray state at {STATE_MACRO}, LEF area / bits")
# One on-chip stack entry: child reference + ray mask (one bit per ray) + tnear per ray.
REF_BITS, TNEAR_BITS = 32, 32
# Per ray in flight: O, D, 1/D, tmin, tmax (11 words) + hit record t, u, v, prim (4 words) + hit bit.
RAY_STATE_BITS = 15 * 32 + 1


def sram_bits(cfg: dict) -> tuple[int, int]:
    """(stack bits, ray-state bits) of one unit."""
    s = cfg["sim"]
    rays = s["packet_width"] ** 2
    stack = s["threads"] * s["stack_entries"] * (REF_BITS + rays + TNEAR_BITS * rays)
    return stack, s["threads"] * rays * RAY_STATE_BITS


def area_model(cfg: dict, cache_bits: tuple[int, int, int], iu: dict, tu: dict) -> dict:
    """The area of `cfg`'s units; `cache_bits` as the core reports them (node, index, vertex,
    data + tags), `iu`, `tu` the synthesis entries (area_um2, source)."""
    s = cfg["sim"]
    util, per_bit, per_bit_2p = s["placement_utilization"], s["sram_um2_per_bit"], s["sram_2p_um2_per_bit"]
    stack_bits, ray_bits = sram_bits(cfg)
    tus = s["traversal_units"]
    iu_um2, tu_um2 = float(iu["area_um2"]), float(tu["area_um2"])
    out = {
        "basis": "estimate",
        "estimated": True,
        "placement_utilization": util,
        "sram_um2_per_bit": per_bit,
        "sram_2p_um2_per_bit": per_bit_2p,
        "sram_source": SRAM_SOURCE,
        "cache_bits": list(cache_bits),
        "stack_bits": stack_bits,
        "ray_state_bits": ray_bits,
        "sram_mm2": (sum(cache_bits) * per_bit + (stack_bits + ray_bits) * per_bit_2p) / 1e6,
        "iu_logic_mm2": iu_um2 / 1e6,
        "tu_logic_mm2": tus * tu_um2 / 1e6,
        "logic_mm2": (iu_um2 + tus * tu_um2) / 1e6 / util,
        "area_source": (f"IU {iu['source']} + {tus} x TU node step {tu['source']} (its stack and "
                        "ray state are the SRAM; its sequencing logic is not counted)"),
        "units": s["units"],
    }
    out["unit_mm2"] = out["logic_mm2"] + out["sram_mm2"]
    out["total_mm2"] = out["unit_mm2"] * s["units"]
    return out


def unit_area(cfg: dict, entry: dict) -> dict:
    """The area of the unit `cfg` from its own synthesis entry (trisect synth unit): every
    block's standard cells over the placement utilization, its macros at their LEF area."""
    util = cfg["sim"]["placement_utilization"]
    m = entry["macros"]
    blocks = {name: {"logic_mm2": b["area_um2"] / 1e6 / util,
                     "sram_mm2": b.get("macros", {}).get("area_um2", 0.0) / 1e6,
                     "macros": b.get("macros", {}).get("count", 0), "flops": b["flops"]}
              for name, b in entry["per_instance"].items()}
    out = {
        "basis": "synthesis of the whole unit",
        "estimated": False,
        "placement_utilization": util,
        "logic_cells_mm2": entry["area_um2"] / 1e6,
        "logic_mm2": entry["area_um2"] / 1e6 / util,
        "sram_mm2": m["area_um2"] / 1e6,
        "sram_macros": m["count"],
        "sram_macro_types": dict(m["per_type"]),
        "sram_source": m.get("area_source", "LEF SIZE of config/sram_macros.toml"),
        "flops": entry["flops"],
        "blocks": blocks,
        "area_source": (f"whole unit {entry['source']}: standard cells / placement utilization {util} + "
                        f"{m['count']} SRAM macros at their LEF area"),
        "units": cfg["sim"]["units"],
    }
    out["unit_mm2"] = out["logic_mm2"] + out["sram_mm2"]
    out["total_mm2"] = out["unit_mm2"] * out["units"]
    return out
