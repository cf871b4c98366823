"""The FPGA results, src/trisect/data/results/fpga.json (written by `trisect fpga`, shipped
with the package), and their lookup.

    {"schema": 1,
     "entries": {name: entry},        # place and route (hw.fpga.flow.FpgaFlow.entry), or the
                                      # packed utilization of a design that does not fit
                                      # (FpgaFlow.unplaced_entry: fmax_mhz null, over_capacity)
     "postsim": {name: record},       # post-synthesis simulation (hw.fpga.postsim)
     "meta": {...}}

An entry is identified like an ASIC result (hw.results): design (top module), complete RTL
parameter dict, device, clock constraint, and the RTL digest it was built from; `lookup`
matches all of them (the digest only where the RTL sources are present, a checkout).
"""
from __future__ import annotations

from pathlib import Path

from trisect.hw import results
from trisect.hw.fpga import device
from trisect.errors import UserError
from trisect.hw.fpga.designs import design_names, fpga_design
from trisect.hw.synth.designs import design_name, normalize_params
from trisect.outputs import write_json

FPGA_FILE = "fpga.json"
FPGA_SCHEMA = 1


def load(directory: Path | None = None) -> dict:
    data = results.load(FPGA_FILE, directory)
    if data and data.get("schema") != FPGA_SCHEMA:
        return {}  # another schema's entries cannot be matched
    return data


def rtl_params(design: str, params: dict) -> dict:
    """`params` completed with the configured defaults (the multiplier style is an ASIC
    synthesis option: synth_ecp5 puts every multiplier on MULT18X18D blocks)."""
    p = normalize_params(design, params)
    p.pop("Mult")
    return p


def command_for(design: str, params: dict, freq_mhz: float = device.DEFAULT_FREQ_MHZ) -> str:
    name = design_name(design, rtl_params(design, params))
    name = "tu" if name == "tu_step" else name
    opt = "" if freq_mhz == device.DEFAULT_FREQ_MHZ else f" --freq-mhz {freq_mhz:g}"
    try:
        fpga_design(name)
    except UserError:
        return (f"`trisect fpga` places the named designs only ({', '.join(design_names())}, and the IU "
                f"configurations and tu_step at other pipeline depths); {name} is not one of them")
    return f"trisect fpga --designs {name}{opt}"


def lookup(design: str, params: dict, *, freq_mhz: float = device.DEFAULT_FREQ_MHZ,
           directory: Path | None = None) -> dict:
    """The place-and-route entry of `design` with exactly `params` at the constraint
    `freq_mhz`, from the current RTL; results.MissingResult otherwise."""
    want = rtl_params(design, params)
    cmd = command_for(design, want, freq_mhz)
    what = (f"{design} ({', '.join(f'{k}={v}' for k, v in want.items())}) on {device.DEVICE} "
            f"at a {freq_mhz:g} MHz constraint")
    found = [(n, e) for n, e in load(directory).get("entries", {}).items()
             if e.get("design") == design and e.get("params") == want
             and e.get("device") == device.DEVICE and e.get("freq_target_mhz") == freq_mhz]
    if not found:
        raise results.MissingResult(f"no FPGA result for {what}; produce it with `{cmd}`")
    name, entry = found[0]
    now = results.current_digest(entry["target"])
    if now is not None and entry.get("rtl_digest") != now:
        raise results.MissingResult(f"the FPGA result for {what} is of other RTL (digest "
                                    f"{str(entry.get('rtl_digest'))[:12]}, sources now "
                                    f"{now[:12]}); rerun `{cmd}`")
    return {**entry, "source": f"{FPGA_FILE} entries.{name}"}


def placed(entry: dict) -> bool:
    """Whether an entry was placed and routed (else the design does not fit the device and
    the entry has its packed utilization only)."""
    return entry.get("fmax_mhz") is not None


def lut4_sites(cells: dict) -> int:
    """The LUT4 sites (nextpnr's TRELLIS_COMB) Yosys' cells take: a LUT4 one, a CCU2C carry
    cell two, a DPR16X4 LUT RAM four (its slice pair's LUTs). nextpnr's packer adds a few
    feed-through LUTs on top, so the sum over the blocks is a little below its count."""
    return cells.get("LUT4", 0) + 2 * cells.get("CCU2C", 0) + 4 * cells.get("TRELLIS_DPR16X4", 0)


def block_usage(entry: dict) -> list[dict]:
    """Yosys' cells of each sub-block of a design synthesized with its blocks kept (the
    whole unit), the largest in LUT4 sites first; [] for other designs."""
    rows = [{"block": b, "lut4_sites": lut4_sites(c), "lut4": c.get("LUT4", 0), "ccu2c": c.get("CCU2C", 0),
             "lutram": c.get("TRELLIS_DPR16X4", 0), "ff": c.get("TRELLIS_FF", 0),
             "mult18": c.get("MULT18X18D", 0), "dp16kd": c.get("DP16KD", 0)}
            for b, c in entry.get("yosys_cells", {}).get("sub_blocks", {}).items()]
    return sorted(rows, key=lambda r: (-r["lut4_sites"], r["block"]))


def merge(directory: Path, section: str, new: dict, meta: dict) -> dict:
    """Add {name: entry} to `section` ("entries" or "postsim") of fpga.json in `directory`
    (written atomically)."""
    data = load(directory)
    data["schema"] = FPGA_SCHEMA
    data.setdefault(section, {}).update(new)
    data.setdefault("meta", {}).update(meta)
    directory.mkdir(parents=True, exist_ok=True)
    write_json(directory / FPGA_FILE, data)
    return data
