"""What the FPGA flow places and routes: the IU configurations (names of
trisect._config.IU_CONFIGS), the traversal node step (`tu`) and, as small designs for tests
and for comparison, the FP units alone (fp_mul, fp_add, fp_rec, fp_cmp). The designs are the
ASIC flow's (hw.synth.designs): same tops, parameters and names."""
from __future__ import annotations

from trisect._config import IU_CONFIGS
from trisect.errors import UserError
from trisect.hw.synth.designs import (FP_UNITS, Design, configured_iu_name, iu_design, make_design,
                                      tu_design)

FP_NAMES = {u.removeprefix("trisect_"): u for u in FP_UNITS}
# the post-synthesis simulation drives a co-simulation harness, which exists for these
POSTSIM_NAMES = (*IU_CONFIGS, "tu")


def design_names() -> list[str]:
    return [*IU_CONFIGS, "tu", *FP_NAMES]


def default_designs() -> list[str]:
    """The IU as configured (config/trisect.toml) and the traversal node step."""
    return [configured_iu_name(), "tu"]


def fpga_design(name: str) -> Design:
    if name in IU_CONFIGS:
        return iu_design(name)
    if name in ("tu", "tu_step"):
        return tu_design()
    if name in FP_NAMES:
        return make_design(FP_NAMES[name], {})
    raise UserError(f"unknown FPGA design {name!r} (choose from {', '.join(design_names())})")


def parse_designs(text: str) -> list[str]:
    """Comma-separated design names ("all": every IU configuration and the TU)."""
    out = []
    for tok in (t.strip() for t in text.split(",") if t.strip()):
        if tok == "all":
            out += [*IU_CONFIGS, "tu"]
        else:
            fpga_design(tok)  # raises for an unknown name
            out.append("tu" if tok == "tu_step" else tok)
    if not out:
        raise UserError("--designs names no design")
    return list(dict.fromkeys(out))
