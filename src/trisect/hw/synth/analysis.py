"""Figures derived from the stored results: the area floor of each IU configuration (its FP
units at the area they have synthesized alone) and the issue's targets with their ratios."""
from __future__ import annotations

from trisect.hw.synth.designs import DEFAULT_MULT, IU_TOP, default_params


def configured_iu(e: dict) -> bool:
    """An IU entry at the configured pipeline depths and tag width (not a depth-sweep point)."""
    if e.get("design") != IU_TOP:
        return False
    defaults = default_params(IU_TOP)
    return all(e["params"].get(k) == v for k, v in defaults.items() if k not in ("Fold", "Cull"))


FLOOR_UNITS = ("trisect_fp_mul", "trisect_fp_add", "trisect_fp_rec")


def area_floor(data: dict, sweep: dict, min_mhz: float = 100.0) -> dict:
    """Lower bounds on each SKY130 IU configuration's area from its FP-unit counts alone.

    Per configuration: the instances of each unit type (from the IU's own synthesis) times
    that unit's area synthesized alone (the sweep), once with no register (`Stages` = 0) and
    once at the smallest depth at which the unit alone reaches `min_mhz`; comparators
    (combinational in the IU) at their area there. Registers between units, delay lines,
    operand selects and the result FIFO come on top, so no implementation of the same
    operation order with the same units can be smaller. Empty when the sweep is missing a
    unit, has no Stages-0 point, or is for another library.
    """
    if sweep.get("library") != "sky130hd":
        return {}
    pts: dict = {}
    for p in sweep.get("points", []):
        pts.setdefault(p["unit"], {})[p["stages"]] = p
    at_clock = {}
    for u in FLOOR_UNITS:
        fast = [p for p in pts.get(u, {}).values() if p["fmax_mhz"] >= min_mhz]
        if 0 not in pts.get(u, {}) or not fast:
            return {}
        at_clock[u] = min(fast, key=lambda p: (p["area_um2"], p["stages"]))
    out = {}
    for key, e in sorted(data.get("sky130hd", {}).items()):
        if not configured_iu(e) or e["params"].get("Mult") != sweep.get("mult", DEFAULT_MULT):
            continue  # the sweep's units are mapped with one multiplier style
        pm = e["per_module"]
        n = {u: pm.get(u, {}).get("instances", 0) for u in FLOOR_UNITS + ("trisect_fp_cmp",)}
        cmp_um2 = pm.get("trisect_fp_cmp", {}).get("area_um2", 0.0)
        comb = sum(n[u] * pts[u][0]["area_um2"] for u in FLOOR_UNITS) + cmp_um2
        clock = sum(n[u] * at_clock[u]["area_um2"] for u in FLOOR_UNITS) + cmp_um2
        out[key] = {"counts": n, "comb_um2": comb, "clock_um2": clock, "area_um2": e["area_um2"],
                    "stages_at_clock": {u: at_clock[u]["stages"] for u in FLOOR_UNITS},
                    "min_mhz": min_mhz}
    return out


def targets(data: dict, sweep: dict | None = None) -> list[dict]:
    """The issue's targets, computed from the results (missing entries are reported missing)."""
    sky = data.get("sky130hd", {})
    floor = area_floor(data, sweep or {})
    out = []

    def row(name, value, target, ok, note=""):
        out.append({"target": name, "measured": value, "goal": target, "met": ok, "note": note})

    f2 = sky.get("iu_fold2_cull1")
    if f2:
        fm = f2["fmax_mhz"]
        row("Fold 2 IU clock (SKY130 HD tt)", f"{fm:.1f} MHz ({fm / 2:.1f} M tests/s)",
            ">= 100 MHz (aim 200)", fm >= 100, f"{fm / 100:.2f}x of 100 MHz, {fm / 200:.2f}x of 200 MHz")
        a = f2["area_um2"] / 1e6
        note = f"{a / 0.5:.2f}x of the limit; standard-cell area, no placement utilization"
        fl = floor.get("iu_fold2_cull1")
        if fl:
            note += (f"; its FP units alone need {fl['clock_um2'] / 1e6:.3f} mm2 at "
                     f"{fl['min_mhz']:.0f} MHz ({fl['comb_um2'] / 1e6:.3f} unregistered), see Area floor")
        row("Fold 2 IU logic area (SKY130 HD)", f"{a:.3f} mm2", "<= 0.5 mm2", a <= 0.5, note)
    f1 = sky.get("iu_fold1_cull1")
    if f1 and f2:
        at1 = f1["area_um2"] * 1
        at2 = f2["area_um2"] * 2
        note = f"Fold 2 / Fold 1 = {at2 / at1:.3f}"
        if "iu_fold1_cull1" in floor and "iu_fold2_cull1" in floor:
            r = 2 * floor["iu_fold2_cull1"]["comb_um2"] / floor["iu_fold1_cull1"]["comb_um2"]
            note += f"; FP units alone, unregistered: {r:.3f}, see Area floor"
        row("area x cycles/test, Fold 1 vs Fold 2", f"{at1 / 1e6:.3f} vs {at2 / 1e6:.3f} mm2*cycle",
            "Fold 2 lower (folding pays)", at2 < at1, note)
        t1 = f1["area_um2"] * 1 / f1["fmax_mhz"]
        t2 = f2["area_um2"] * 2 / f2["fmax_mhz"]
        row("area x time/test at Fmax, Fold 1 vs Fold 2",
            f"{t1 / 1e6 * 1e3:.3f} vs {t2 / 1e6 * 1e3:.3f} mm2*ns", "Fold 2 lower", t2 < t1,
            f"Fold 2 / Fold 1 = {t2 / t1:.3f}")
    for fold in (1, 2):
        c0, c1 = sky.get(f"iu_fold{fold}_cull0"), sky.get(f"iu_fold{fold}_cull1")
        if c0 and c1:
            cost = (c1["area_um2"] - c0["area_um2"]) / c0["area_um2"]
            row(f"culling cost, Fold {fold}", f"{cost * 100:+.2f} % area",
                "< 10 % of the IU area", cost < 0.10,
                f"{c1['area_um2'] - c0['area_um2']:.0f} um2; clock {c0['fmax_mhz']:.1f} -> "
                f"{c1['fmax_mhz']:.1f} MHz")
    return out
