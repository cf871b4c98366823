"""What the FPGA flow places and routes: the IU configurations (names of
trisect._config.IU_CONFIGS), the traversal node step (`tu`) and, as small designs for tests
and for comparison, the FP units alone (fp_mul, fp_add, fp_rec, fp_cmp), and the whole ray tracing
unit as configured (`rtu`, trisect_rtu; its storage as behavioural arrays, which synth_ecp5 maps
onto block RAM or LUT RAM, instead of the ASIC flow's SRAM macros) or with other configuration
values (`rtu_CacheIndexMshrs8_CacheNodeMshrs8_CacheVertexMshrs8`: `trisect synth unit`'s names). The designs are the
ASIC flow's (hw.synth.designs): same tops, parameters and names, so also the pipeline depths
of `trisect synth depth`: iu_fold2_cull1_AddStages3_MulStages3 is that IU at AddStages 3 and
MulStages 3 (the other depths as configured), tu_step_MulStages4 the node step likewise."""
from __future__ import annotations

import re

from trisect._config import DESCRIPTORS, IU_CONFIGS
from trisect.config import load_config
from trisect.errors import UserError
from trisect.hw.frame import config_path
from trisect.hw.synth.designs import (FP_UNITS, IU_TOP, RTU_TOP, TU_TOP, Design, configured_iu_name,
                                      default_params, iu_design, make_design, overrides, rtu_config_params,
                                      rtu_design, tu_design)

FP_NAMES = {u.removeprefix("trisect_"): u for u in FP_UNITS}
# the post-synthesis simulation drives a co-simulation harness, which exists for these
POSTSIM_NAMES = (*IU_CONFIGS, "tu")
UNIT = "rtu"


def design_names() -> list[str]:
    return [*IU_CONFIGS, "tu", UNIT, *FP_NAMES]


def default_designs() -> list[str]:
    """The IU as configured (config/trisect.toml) and the traversal node step."""
    return [configured_iu_name(), "tu"]


STAGE_KEYS = {"AddStages": "iu.add_stages", "MulStages": "iu.mul_stages", "RecStages": "iu.rec_stages",
              "CmpStages": "iu.cmp_stages"}  # a depth parameter and the configuration value it overrides


def _stages(name: str, base: str, top: str) -> dict[str, int]:
    """The depth parameters of `name` = base + _<Param><n>..., each within the configuration's range."""
    out: dict[str, int] = {}
    for tok in name[len(base) + 1:].split("_"):
        m = re.fullmatch(r"([A-Za-z]+)([0-9]+)", tok)
        if m and m[1] in out:
            raise UserError(f"FPGA design {name!r}: {m[1]} given twice")
        if not m or m[1] not in STAGE_KEYS or m[1] not in default_params(top):
            raise UserError(f"FPGA design {name!r}: {tok!r} is not a pipeline depth of {base} (e.g. "
                            f"{base}_{'_'.join(sorted(k + '3' for k in STAGE_KEYS if k in default_params(top)))})")
        d = DESCRIPTORS[STAGE_KEYS[m[1]]]
        if not d["min"] <= int(m[2]) <= d["max"]:
            raise UserError(f"FPGA design {name!r}: {m[1]} must be in {d['min']}..{d['max']}")
        out[m[1]] = int(m[2])
    return out


def _unit_design(name: str) -> Design:
    """rtu_<Param><n>...: the whole unit with those top parameters, each a configuration value
    (its localparam name, e.g. CacheNodeMshrs8 = cache.node.mshrs 8), checked as the
    configuration checks it; the names `trisect synth unit` gives its variants."""
    sets = []
    for tok in name[len(UNIT) + 1:].split("_"):
        m = re.fullmatch(r"([A-Za-z]+)([0-9]+)", tok)
        path = config_path(m[1]) if m else None
        if path is None:
            raise UserError(f"FPGA design {name!r}: {tok!r} is not a unit parameter of the configuration "
                            f"with its value (e.g. {UNIT}_CacheNodeMshrs8)")
        section, _, key = path.rpartition(".")
        sets.append((section, key, bool(int(m[2])) if DESCRIPTORS[path]["type"] == "bool" else int(m[2])))
    try:
        cfg = load_config(None, sets)
    except ValueError as exc:
        raise UserError(f"FPGA design {name!r}: {exc}") from None
    d = rtu_design(overrides(RTU_TOP, rtu_config_params(cfg)))
    if d.name != name:
        raise UserError(f"FPGA design {name!r} is spelled {d.name!r} (parameters in alphabetical order, "
                        "configured values left out)")
    return d


def fpga_design(name: str) -> Design:
    if name in IU_CONFIGS:
        return iu_design(name)
    if name in ("tu", "tu_step"):
        return tu_design()
    if name in FP_NAMES:
        return make_design(FP_NAMES[name], {})
    if name == UNIT:
        return rtu_design()
    if name.startswith(UNIT + "_"):
        return _unit_design(name)
    for base, top in [*((c, IU_TOP) for c in IU_CONFIGS), ("tu_step", TU_TOP)]:
        if name.startswith(base + "_"):
            stages = _stages(name, base, top)
            d = iu_design(base, **stages) if top == IU_TOP else make_design(TU_TOP, stages)
            if d.name != name:  # one spelling per design, so that fpga.json has one entry for it
                raise UserError(f"FPGA design {name!r} is spelled {d.name!r} (depths in alphabetical order, "
                                "configured values left out)")
            return d
    raise UserError(f"unknown FPGA design {name!r} (choose from {', '.join(design_names())}, or one of the "
                    "IU configurations or tu_step at other pipeline depths, e.g. iu_fold2_cull1_MulStages3, "
                    "or the unit with other configuration values, e.g. rtu_CacheNodeMshrs8)")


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
