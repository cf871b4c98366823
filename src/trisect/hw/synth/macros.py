"""The OpenRAM SKY130 SRAM macros in the synthesis of the whole unit (docs/synthesis.md,
"The whole unit"): black boxes in the netlist, priced at their LEF area
(config/sram_macros.toml through trisect.hw.sram), and an abstract liberty for OpenSTA in two
timing modes:

* ``unconstrained``: the cells have pins and area but no timing arcs, so no path starts at a
  macro output or ends at a macro input: the Fmax is that of the standard-cell logic alone
  (register to register). This is the entry's `critical_path_ns` / `fmax_mhz`.
* ``datasheet``: the OpenRAM TT 1.8 V 25 C characterization of each macro (its .lib in
  VLSIDA/sky130_sram_macros at the commit of config/sram_macros.toml), reduced to one scalar
  per arc, the largest value of each table: setup of every input to the rising clock, and the
  read data launched from the FALLING clock edge as OpenRAM models it (so a read has half a
  cycle plus the clock-to-dout before the logic behind it). The entry's `macro_timing`.

The numbers below are copied from those files by hand (they are not in the repository):
setup_rising rise/fall constraint, falling_edge cell_rise/cell_fall, rise/fall_transition,
minimum_period. The dual-port macros' files carry round analytical values (setup 0.103 ns for
every pin, 0.38-0.53 ns clock to dout, a 1.8-2.0 ns minimum period) rather than a
characterization like the single-port ones'; they are used as they are, and say so.
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

from trisect.errors import ToolFailed, UserError
from trisect.hw import sram

BLACKBOX_FILE = Path("rtl") / "sram_macros" / "sky130_sram_macros_bb.sv"
TIMING_MODES = ("unconstrained", "datasheet")
SOURCE_REPO = "https://github.com/VLSIDA/sky130_sram_macros"


@dataclass(frozen=True)
class MacroTiming:
    clk_to_dout_ns: float    # from the falling clock edge (OpenRAM's timing_type falling_edge)
    dout_transition_ns: float
    setup_ns: float          # of every input to the rising edge of its port's clock
    min_period_ns: float     # the macro's own minimum_period
    source: str              # the .lib it comes from, <commit>:<path>
    characterized: bool      # False: the file's round analytical values


_SP = "b586c52392fd710ba78d0430f258a6ac62d7a3f1"
_DP = "965df150c754fe2b3f93a0bd1f9883eb114279b2"
DATASHEET = {
    "sky130_sram_2kbyte_1rw_32x512_8": MacroTiming(
        3.563, 1.283, -1.524, 8.125,
        f"{_SP}:sky130_sram_2kbyte_1rw_32x512_8/sky130_sram_2kbyte_1rw_32x512_8_TT_1p8V_25C.lib", True),
    "sky130_sram_1kbyte_1rw_32x256_8": MacroTiming(
        3.019, 1.159, -1.494, 7.188,
        f"{_SP}:sky130_sram_1kbyte_1rw_32x256_8/sky130_sram_1kbyte_1rw_32x256_8_TT_1p8V_25C.lib", True),
    "sky130_sram_2kbyte_1rw1r_32x512_8": MacroTiming(
        0.529, 0.016, 0.103, 1.956,
        f"{_DP}:sky130_sram_2kbyte_1rw1r_32x512_8/sky130_sram_2kbyte_1rw1r_32x512_8_TT_1p8V_25C.lib", False),
    "sky130_sram_1kbyte_1rw1r_32x256_8": MacroTiming(
        0.484, 0.016, 0.103, 1.791,
        f"{_DP}:sky130_sram_1kbyte_1rw1r_32x256_8/sky130_sram_1kbyte_1rw1r_32x256_8_TT_1p8V_25C.lib", False),
}


@dataclass(frozen=True)
class Port:
    direction: str   # input / output
    width: int
    name: str


def blackbox_ports(path: Path) -> dict[str, list[Port]]:
    """{macro: ports} of the `(* blackbox *)` modules declared in `path`."""
    text = re.sub(r"//[^\n]*", "", path.read_text())
    out = {}
    for m in re.finditer(r"\(\*\s*blackbox\s*\*\)\s*module\s+(\w+)\s*\((.*?)\);", text, re.S):
        ports = []
        for decl in m.group(2).split(","):
            d = re.fullmatch(r"\s*(input|output)\s+(?:logic|wire)?\s*(?:\[(\d+):(\d+)\])?\s*(\w+)\s*",
                             decl)
            if not d:
                raise ToolFailed(f"{path}: cannot read port declaration {decl.strip()!r} of {m.group(1)}")
            width = abs(int(d.group(2)) - int(d.group(3))) + 1 if d.group(2) else 1
            ports.append(Port(d.group(1), width, d.group(4)))
        out[m.group(1)] = ports
    if not out:
        raise ToolFailed(f"{path}: no (* blackbox *) module")
    return out


def macro_areas(repo: Path) -> dict[str, float]:
    """{macro: LEF area in um2} from config/sram_macros.toml."""
    return {n: m.area_um2 for n, m in sram.macros(repo / sram.TABLE).items()}


def _clock_of(port: str) -> str:
    """The clock of a macro pin: port 1 (addr1, csb1, dout1) runs on clk1."""
    return "clk1" if port.endswith("1") and port != "clk1" else "clk0"


def liberty(repo: Path, mode: str, library: str = "trisect_sram_macros") -> str:
    """An abstract liberty of every black-box macro: LEF area, pins, and (mode datasheet) the
    scalar arcs of DATASHEET. Units ns / pF, like both standard-cell libraries."""
    if mode not in TIMING_MODES:
        raise UserError(f"macro timing {mode!r}: choose from {', '.join(TIMING_MODES)}")
    ports = blackbox_ports(repo / BLACKBOX_FILE)
    areas = macro_areas(repo)
    missing = sorted(set(ports) - set(areas))
    if missing:
        raise UserError(f"{sram.TABLE} has no entry (LEF size) for {', '.join(missing)}")
    widths = sorted({p.width for ps in ports.values() for p in ps if p.width > 1})
    L = [f"/* generated by trisect synth (src/trisect/hw/synth/macros.py), timing mode {mode}:",
         "   OpenRAM SKY130 macros as black boxes, area = LEF SIZE from config/sram_macros.toml */",
         f"library ({library}) {{",
         '  delay_model : "table_lookup";', '  time_unit : "1ns";', '  voltage_unit : "1V";',
         '  current_unit : "1mA";', '  capacitive_load_unit (1, pF);', '  pulling_resistance_unit : "1kohm";',
         "  nom_voltage : 1.8; nom_temperature : 25; nom_process : 1.0;",
         "  input_threshold_pct_rise : 50; input_threshold_pct_fall : 50;",
         "  output_threshold_pct_rise : 50; output_threshold_pct_fall : 50;",
         "  slew_lower_threshold_pct_rise : 10; slew_upper_threshold_pct_rise : 90;",
         "  slew_lower_threshold_pct_fall : 10; slew_upper_threshold_pct_fall : 90;"]
    for w in widths:
        L += [f"  type (bus{w}) {{ base_type : array; data_type : bit; bit_width : {w}; "
              f"bit_from : {w - 1}; bit_to : 0; downto : true; }}"]

    def scalar(group: str, value: float) -> str:
        return f'{group} (scalar) {{ values ("{value:g}"); }}'

    for name, ps in ports.items():
        t = DATASHEET.get(name) if mode == "datasheet" else None
        if mode == "datasheet" and t is None:
            raise UserError(f"no datasheet timing for macro {name} (src/trisect/hw/synth/macros.py)")
        L += [f"  cell ({name}) {{", f"    area : {areas[name]:.4f};", "    dont_use : true;"]
        for p in ps:
            clock = p.name in ("clk0", "clk1")
            body = [f"direction : {p.direction};"]
            if p.direction == "input":
                body.append("capacitance : 0.00689;")  # OpenRAM's pin capacitance (pF)
            if clock:
                body.append("clock : true;")
                if t:
                    body.append(f'timing () {{ related_pin : "{p.name}"; timing_type : minimum_period; '
                                f'{scalar("rise_constraint", t.min_period_ns)} '
                                f'{scalar("fall_constraint", t.min_period_ns)} }}')
            elif t and p.direction == "input":
                body.append(f'timing () {{ related_pin : "{_clock_of(p.name)}"; timing_type : setup_rising; '
                            f'{scalar("rise_constraint", t.setup_ns)} {scalar("fall_constraint", t.setup_ns)} }}')
            elif t:
                body.append(f'timing () {{ related_pin : "{_clock_of(p.name)}"; timing_type : falling_edge; '
                            f'timing_sense : non_unate; {scalar("cell_rise", t.clk_to_dout_ns)} '
                            f'{scalar("cell_fall", t.clk_to_dout_ns)} '
                            f'{scalar("rise_transition", t.dout_transition_ns)} '
                            f'{scalar("fall_transition", t.dout_transition_ns)} }}')
            if p.width > 1:
                L += [f"    bus ({p.name}) {{ bus_type : bus{p.width}; " + " ".join(body) + " }"]
            else:
                L += [f"    pin ({p.name}) {{ " + " ".join(body) + " }"]
        L.append("  }")
    L.append("}")
    return "\n".join(L) + "\n"


def timing_note(mode: str, lib: str) -> str:
    """How the macro pins were timed, for the entry and the report."""
    if mode == "unconstrained":
        return ("macro pins unconstrained (no arcs): register-to-register paths of the standard "
                "cells only")
    note = ("OpenRAM TT 1.8 V datasheet arcs (largest table value): setup to the rising clock, "
            "read data from the falling edge; dual-port macros' values are OpenRAM's analytical "
            "defaults, not characterized")
    if lib != "sky130hd":
        note += f"; on {lib} the SKY130 macros' timing is an estimate (no macros of this library)"
    return note
