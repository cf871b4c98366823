"""The unit's clock and area, from the synthesis results of exactly the RTL the simulated
configuration describes (trisect.hw.results).

The unit's own synthesis comes first: `trisect_rtu` with every parameter the configuration
sets (trisect synth unit), whose clock is its Fmax with the SRAM macros' datasheet timing and
whose area is its logic (over the placement utilization) plus its macros at their LEF area.
Without that result the run is refused with the command that produces it, unless the caller
asks for the estimate (`--estimate`; every point of a sweep is on the estimate, so that the
points compare on one basis): the clock is then the lower
of the synthesized fmax of the intersection unit `trisect_iu` and of the traversal unit's node
step `trisect_tu_step` with the configuration's parameters, and the area is modelled around
them (trisect.sim.area.area_model), printed as estimated.

A configuration the RTL does not implement (`simulator_only`: trisect.config's rules and every
setting the unit has no parameter for) is simulator only:
its cycles are simulated at the datapaths' clock, but no area and no normalized figure is
reported for it. `--clock-mhz` sets the clock; the area is then reported only when a result
matches. Never a placeholder, never the figure of another configuration.
"""
from __future__ import annotations

from dataclasses import dataclass

from trisect._config import CONFIG
from trisect.hw.frame import not_in_rtl, unit_parameters
from trisect.hw.results import MissingResult, load, lookup, rtl_available
from trisect.hw.synth.designs import IU_TOP as IU_DESIGN, RTU_TOP as UNIT_DESIGN, TU_TOP as TU_DESIGN
from trisect.hw.synth.designs import rtl_params, rtu_config_params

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
    iu: dict | None         # the datapaths' synthesis entries (the estimate's basis)
    tu: dict | None
    missing: str | None     # why there is no area (the lookup's message), else None
    simulator_only: tuple[str, ...] = ()  # settings the RTL does not implement
    unit: dict | None = None  # the whole unit's synthesis entry, when one matches

    @property
    def has_area(self) -> bool:
        if self.simulator_only:
            return False
        return self.unit is not None or (self.iu is not None and self.tu is not None)

    @property
    def estimated(self) -> bool:
        """Whether clock and area are the estimate (no synthesis of this whole unit)."""
        return self.unit is None


def _shipped_unit(lib: str) -> dict | None:
    """In an installed package (no RTL): the parameters the shipped synthesis of the configured
    unit recorded, None when it holds none."""
    shipped = [e for e in load("synth.json").get(lib, {}).values()
               if e.get("design") == UNIT_DESIGN and e.get("name") == "rtu"]
    return {k: v for k, v in shipped[0]["params"].items() if k != "Mult"} if shipped else None


def simulator_only(cfg: dict, lib: str = LIB) -> tuple[str, ...]:
    """The settings of `cfg` the RTL does not implement (trisect.hw.frame.not_in_rtl): the
    unit's parameters are its source's in a checkout, the shipped synthesis' in an installed
    package (none shipped: only the configuration's own rules, the unit is then never found)."""
    if rtl_available():
        return tuple(not_in_rtl(cfg))
    return tuple(not_in_rtl(cfg, _shipped_unit(lib) or unit_parameters(CONFIG)))


def unit_params(cfg: dict, lib: str = LIB) -> dict:
    """The parameters of the whole unit `cfg` describes (one the RTL implements: see
    simulator_only). In a checkout: the RTL top's defaults with the configuration's overrides.
    In an installed package (no RTL): the parameters the shipped synthesis of the configured
    unit recorded, with the configuration's overrides."""
    if rtl_available():
        return rtu_config_params(cfg)
    base = _shipped_unit(lib)
    if base is None:
        raise MissingResult("this package holds no synthesis of the whole unit (trisect synth unit)")
    configured = unit_parameters(CONFIG)
    return {**base, **{k: v for k, v in unit_parameters(cfg).items() if configured.get(k) != v}}


def unit_fmax(entry: dict) -> tuple[float, str]:
    """The whole unit's clock: its Fmax with the SRAM macros' datasheet timing (the macros'
    read paths and minimum period included), and what limits it."""
    mt = entry["macro_timing"]
    return float(mt["fmax_mhz"]), (f"whole-unit Fmax with the SRAM macros' datasheet timing, {entry['source']}; "
                                   f"limited by {mt['limited_by']}")


def hardware(cfg: dict, clock_mhz: float | None = None, lib: str = LIB, *, estimate: bool = False,
             unit: bool = True) -> Hardware:
    """Clock and synthesis entries of the unit `cfg` describes. `clock_mhz` (the user's
    --clock-mhz) sets the clock; without it the clock is the whole unit's synthesized Fmax, or
    with `estimate` and no such result the lower of the IU's and the TU's. `unit` False: the
    estimate even when the unit's synthesis exists (a sweep's points, compared with each other
    on one basis)."""
    only = simulator_only(cfg, lib)
    if only:
        hw = _estimate(cfg, clock_mhz, lib)
        why = "simulator only: " + "; ".join(only) + " - no hardware figure (area, normalized fps/mm^2) for it"
        return Hardware(hw.clock_mhz, hw.clock_source, hw.iu, hw.tu, why, only)
    if not unit:
        return _estimate(cfg, clock_mhz, lib)
    try:
        unit = lookup(UNIT_DESIGN, unit_params(cfg, lib), lib)
    except MissingResult as exc:
        if estimate:
            return _estimate(cfg, clock_mhz, lib)
        if clock_mhz is not None:
            return Hardware(float(clock_mhz), "--clock-mhz", None, None, str(exc))
        raise MissingResult(f"{exc} (about an hour per library); or give --estimate for the estimated clock "
                            "and area (IU and TU node step synthesized, the rest modelled), or --clock-mhz F "
                            "(no area)") from None
    if clock_mhz is not None:
        return Hardware(float(clock_mhz), "--clock-mhz", None, None, None, unit=unit)
    mhz, source = unit_fmax(unit)
    return Hardware(mhz, source, None, None, None, unit=unit)


def _estimate(cfg: dict, clock_mhz: float | None, lib: str) -> Hardware:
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
        return Hardware(tu_mhz, f"ESTIMATE: TU fmax, {tu['source']}; below the IU's {iu_mhz:.1f} MHz", iu, tu, None)
    return Hardware(iu_mhz, f"ESTIMATE: IU fmax, {iu['source']}", iu, tu, None)
