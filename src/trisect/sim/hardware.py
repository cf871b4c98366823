"""The unit's clock and block areas, from the synthesis results of exactly the RTL the
simulated configuration describes (trisect.hw.results): the intersection unit
`trisect_iu` with the configuration's Fold, Cull, pipeline depths and tag width, and the
traversal unit's node step `trisect_tu_step` with its own.

A configuration the RTL does not implement (trisect.config.simulator_only: several traversal
units, several units on one bus, leaf overlap) is simulator only: its cycles are simulated at
the datapaths' clock, but no area and no normalized figure is reported for it.

Without a matching result there is no clock: the lookup's MissingResult (which names the
`trisect synth` command that produces the entry) is raised, unless the user gives the clock
(--clock-mhz); then the areas are absent and the report says so. Never a placeholder, never the
figure of another configuration.
"""
from __future__ import annotations

from dataclasses import dataclass

from trisect.config import simulator_only
from trisect.hw.results import MissingResult, lookup
from trisect.hw.synth.designs import IU_TOP as IU_DESIGN, TU_TOP as TU_DESIGN, rtl_params

LIB = "sky130hd"  # the library of the area model (130 nm, as the paper's Table 3)


def iu_params(cfg: dict) -> dict:
    """RTL parameters of the simulated intersection unit (rtl/trisect_iu.sv)."""
    return rtl_params(IU_DESIGN, cfg["iu"])


def tu_params(cfg: dict) -> dict:
    """RTL parameters of the simulated traversal unit's node step (rtl/trisect_tu_step.sv)."""
    return rtl_params(TU_DESIGN, cfg["iu"])


@dataclass(frozen=True)
class Hardware:
    clock_mhz: float
    clock_source: str
    iu: dict | None         # the synthesis entries; None when --clock-mhz stood in for them
    tu: dict | None
    missing: str | None     # why there are no areas (the lookup's message), else None
    simulator_only: tuple[str, ...] = ()  # settings the RTL does not implement

    @property
    def has_area(self) -> bool:
        return self.iu is not None and self.tu is not None and not self.simulator_only


def hardware(cfg: dict, clock_mhz: float | None = None, lib: str = LIB) -> Hardware:
    """Clock and synthesis entries of the unit `cfg` describes. `clock_mhz` (the user's
    --clock-mhz) sets the clock; without it the clock is the lower of the IU's and the TU's
    synthesized fmax (one clock for the unit)."""
    hw = _hardware(cfg, clock_mhz, lib)
    only = tuple(simulator_only(cfg))
    if not only:
        return hw
    why = "simulator only: " + "; ".join(only) + " - no hardware figure (area, normalized fps/mm^2) for it"
    return Hardware(hw.clock_mhz, hw.clock_source, hw.iu, hw.tu, why, only)


def _hardware(cfg: dict, clock_mhz: float | None, lib: str) -> Hardware:
    try:
        iu = lookup(IU_DESIGN, iu_params(cfg), lib)
        tu = lookup(TU_DESIGN, tu_params(cfg), lib)
    except MissingResult as exc:
        if clock_mhz is None:
            raise
        return Hardware(float(clock_mhz), "--clock-mhz", None, None, str(exc))
    if clock_mhz is not None:
        return Hardware(float(clock_mhz), "--clock-mhz", iu, tu, None)
    iu_mhz, tu_mhz = float(iu["fmax_mhz"]), float(tu["fmax_mhz"])
    if tu_mhz < iu_mhz:
        return Hardware(tu_mhz, f"TU fmax, {tu['source']}; below the IU's {iu_mhz:.1f} MHz", iu, tu, None)
    return Hardware(iu_mhz, f"IU fmax, {iu['source']}", iu, tu, None)
