"""What gets synthesized: a top module with every RTL parameter fixed, the core-file target
whose sources it reads, and the synthesis options that change its netlist.

A design's parameters are complete (every parameter of the top that the project varies,
defaults filled from the generated configuration), so a stored result says exactly what was
synthesized; `result_params` adds the multiplier style, which is a synthesis option, not an
RTL parameter. The readable name (results key, build directory) is derived from them.
"""
from __future__ import annotations

import functools
import re
from dataclasses import dataclass, field

from trisect._config import CONFIG, IU_CONFIGS
from trisect.errors import UserError
from trisect.hw import sources
from trisect.hw.frame import parameters_for

# Top modules and core-file targets (rtl/trisect.core): the names of the cross-area contract.
IU_TOP, TU_TOP = "trisect_iu", "trisect_tu_step"
FP_COSIM_TOP = "trisect_fp_cosim_top"  # the four FP units side by side (verif/fp)
IU_TARGET, TU_TARGET = "synth_iu", "synth_tu"
RTU_TOP, RTU_TARGET = "trisect_rtu", "synth_rtu"   # the whole unit, SRAMs as macro black boxes
FRUSTUM_TARGET = "synth_frustum"                   # the frustum builder (not yet in the unit)
SIM_TARGETS = {"fp": "sim_fp", IU_TOP: "sim_iu", TU_TOP: "sim_tu"}
SWEEP_UNITS = {"mul": "trisect_fp_mul", "add": "trisect_fp_add", "rec": "trisect_fp_rec"}
FP_UNITS = ("trisect_fp_mul", "trisect_fp_add", "trisect_fp_rec", "trisect_fp_cmp")
MULT_STYLES = ("booth", "array")   # radix-4 Booth (`synth -booth`) or Yosys' array multiplier
DEFAULT_MULT = "booth"
DEFAULT_PERIOD_NS = 5.0            # ABC's delay target and the STA clock


@dataclass
class Design:
    name: str                   # results key and build directory, e.g. iu_fold2_cull1
    top: str
    target: str                 # core-file target: the SystemVerilog it reads, its digest
    params: dict                # RTL parameters, each passed with -G
    mult: str = DEFAULT_MULT
    cycles_per_test: int | None = None
    extra: dict = field(default_factory=dict)
    defines: tuple[str, ...] = ()   # -D of the core target's vlogdefine parameters

    @property
    def blackboxes(self) -> bool:
        """Whether the netlist keeps SRAM macro black boxes (priced at their LEF area)."""
        return self.target == RTU_TARGET

    def result_params(self) -> dict:
        """The parameters a result is keyed by: the RTL's plus the multiplier style."""
        return {**self.params, "Mult": self.mult}


def default_params(top: str) -> dict:
    """The parameters of `top` the project varies, at their configured values (what the RTL
    takes when no -G is given: trisect_pkg is generated from the same configuration)."""
    if top == RTU_TOP:
        # An installed package has no RTL to read them from: its entries carry them whole.
        return dict(rtu_params()) if rtl_available() else {}
    return rtl_params(top, CONFIG["iu"])


def rtl_available() -> bool:
    """Whether the RTL sources are here (a checkout), not an installed wheel."""
    try:
        sources.repo_root()
    except UserError:
        return False
    return True


_PKG_VALUE = re.compile(r"localparam\s+(?:int\s+unsigned|bit)\s+(\w+)\s*=\s*(?:1'b)?(\d+)\s*;")
_TOP_PARAM = re.compile(r"^\s*parameter\s+int\s+unsigned\s+(\w+)\s*=\s*(.+?),?\s*(?://.*)?$")


def _package_values(path) -> dict[str, int]:
    return {m.group(1): int(m.group(2)) for m in _PKG_VALUE.finditer(path.read_text())}


@functools.cache
def _rtu_params(key: tuple) -> tuple:
    files = {p.name: p for p in sources.sources(RTU_TARGET)}
    pkgs = {"trisect_pkg": _package_values(files["trisect_pkg.sv"]),
            "trisect_unit_pkg": _package_values(files["trisect_unit_pkg.sv"])}
    out = []
    for line in files["trisect_rtu.sv"].read_text().splitlines():
        m = _TOP_PARAM.match(line)
        if not m:
            continue
        name, val = m.group(1), m.group(2).strip()
        ref = re.fullmatch(r"(?:32'\()?(\w+)::(\w+)\)?", val)
        if ref and ref.group(2) in pkgs.get(ref.group(1), {}):
            out.append((name, pkgs[ref.group(1)][ref.group(2)]))
        elif re.fullmatch(r"\d+", val):
            out.append((name, int(val)))
        else:
            raise UserError(f"trisect_rtu parameter {name} = {val}: not a number or a "
                            "generated-package value, cannot record it")
    if not out:
        raise UserError("no parameters found in trisect_rtu.sv")
    return tuple(out)


def rtu_params() -> tuple:
    """Every parameter of trisect_rtu at its default (the generated packages' values, i.e. the
    configuration, or the literal in the top), as (name, value) pairs in the top's order."""
    files = sources.sources(RTU_TARGET)
    return _rtu_params(tuple((str(p), p.stat().st_mtime_ns) for p in files))


def rtu_config_params(cfg: dict) -> dict:
    """The parameters of trisect_rtu that build the unit a simulator configuration describes:
    the top's defaults with the configuration's -G overrides (trisect.hw.frame.parameters_for,
    the same overrides `trisect rtl frame` builds with)."""
    return {**dict(rtu_params()), **parameters_for(cfg)}


def target_defines(target: str) -> tuple[str, ...]:
    """The `-D` defines of a core-file target: its vlogdefine parameters set to true (or to a
    value: NAME=VALUE)."""
    core = sources.core()
    declared = core.get("parameters") or {}
    out = []
    for item in core["targets"][target].get("parameters") or []:
        name, _, val = str(item).partition("=")
        if declared.get(name, {}).get("paramtype") != "vlogdefine":
            continue
        if val in ("", "true", "True"):
            out.append(name)
        elif val not in ("false", "False"):
            out.append(f"{name}={val}")
    return tuple(out)


def rtl_params(top: str, iu: dict) -> dict:
    """The parameters of `top` that a configuration's [iu] table sets."""
    stages = {"AddStages": iu["add_stages"], "MulStages": iu["mul_stages"],
              "RecStages": iu["rec_stages"], "CmpStages": iu["cmp_stages"]}
    if top == IU_TOP:
        return {"Fold": iu["fold"], "Cull": int(iu["cull"]), "TagBits": iu["tag_bits"], **stages}
    if top == FP_COSIM_TOP:
        return stages
    if top == TU_TOP:
        return {"AddStages": stages["AddStages"], "MulStages": stages["MulStages"],
                "TagBits": iu["tag_bits"]}
    unit_stages = {"trisect_fp_mul": "MulStages", "trisect_fp_add": "AddStages",
                   "trisect_fp_rec": "RecStages", "trisect_fp_cmp": "CmpStages"}
    if top in unit_stages:
        return {"Stages": stages[unit_stages[top]]}
    return {}


def normalize_params(top: str, params: dict) -> dict:
    """`params` completed with the configured defaults and the default multiplier style;
    a parameter the top does not have is an error (for the tops whose parameters we know)."""
    defaults = default_params(top)
    rtl = {k: v for k, v in params.items() if k != "Mult"}
    unknown = sorted(set(rtl) - set(defaults))
    if defaults and unknown:
        raise UserError(f"{top} has no parameter {', '.join(unknown)} "
                        f"(parameters: {', '.join(defaults)})")
    mult = params.get("Mult", DEFAULT_MULT)
    if mult not in MULT_STYLES:
        raise UserError(f"multiplier style {mult!r}: choose from {', '.join(MULT_STYLES)}")
    return {**defaults, **{k: int(v) if isinstance(v, bool) else v for k, v in rtl.items()},
            "Mult": mult}


def iu_config_name(fold: int, cull: int) -> str:
    for name, fc in IU_CONFIGS.items():
        if fc["Fold"] == fold and int(fc["Cull"]) == int(cull):
            return name
    raise UserError(f"no IU configuration with Fold={fold}, Cull={cull} "
                    f"(configurations: {', '.join(IU_CONFIGS)})")


def configured_iu_name() -> str:
    """The IU configuration of config/trisect.toml (the paper's design)."""
    p = default_params(IU_TOP)
    return iu_config_name(p["Fold"], p["Cull"])


def overrides(top: str, params: dict) -> dict:
    """The parameters of `params` whose values differ from the configured ones of `top` (the
    multiplier style aside: it is an option of its own)."""
    defaults = default_params(top)
    return {k: v for k, v in params.items() if k != "Mult" and v != defaults.get(k)}


def design_name(top: str, params: dict, mult: str = DEFAULT_MULT,
                period_ns: float = DEFAULT_PERIOD_NS) -> str:
    """Readable and unique per (top, parameters, options): the IU configuration's name (or
    tu_step) plus every parameter that differs from the configured value; other modules
    with every parameter given."""
    defaults = default_params(top)
    if top == IU_TOP:
        base = iu_config_name(params["Fold"], params["Cull"])
        shown = {k: v for k, v in params.items()
                 if k not in ("Fold", "Cull") and v != defaults.get(k)}
    elif top in (TU_TOP, RTU_TOP):
        base = "tu_step" if top == TU_TOP else "rtu"
        shown = overrides(top, params)
    else:
        base = top.removeprefix("trisect_")
        shown = {k: v for k, v in params.items() if k not in defaults or v != defaults[k]}
    name = base + "".join(f"_{k}{v}" for k, v in sorted(shown.items()))
    if mult != DEFAULT_MULT:
        name += f"_{mult}"
    if period_ns != DEFAULT_PERIOD_NS:
        name += f"_p{period_ns:g}ns"
    return name


def make_design(top: str, params: dict, mult: str = DEFAULT_MULT,
                period_ns: float = DEFAULT_PERIOD_NS, target: str | None = None) -> Design:
    full = normalize_params(top, {**params, "Mult": mult})
    full.pop("Mult")
    if target is None:
        target = target_for(top)
    return Design(name=design_name(top, full, mult, period_ns), top=top, target=target,
                  params=full, mult=mult,
                  cycles_per_test=full["Fold"] if top == IU_TOP else None,
                  defines=target_defines(target))


def iu_design(config: str, mult: str = DEFAULT_MULT, period_ns: float = DEFAULT_PERIOD_NS,
              **stages) -> Design:
    """The IU configuration `config` (a name of IU_CONFIGS), at the configured pipeline
    depths unless `stages` (AddStages=..., ...) says otherwise."""
    if config not in IU_CONFIGS:
        raise UserError(f"unknown IU configuration {config!r} (choose from {', '.join(IU_CONFIGS)})")
    fc = IU_CONFIGS[config]
    return make_design(IU_TOP, {"Fold": fc["Fold"], "Cull": int(fc["Cull"]), **stages},
                       mult, period_ns)


def tu_design(mult: str = DEFAULT_MULT, period_ns: float = DEFAULT_PERIOD_NS) -> Design:
    """The traversal unit's node step, read by the simulator's area model."""
    return make_design(TU_TOP, {}, mult, period_ns)


def rtu_design(params: dict | None = None, mult: str = DEFAULT_MULT,
               period_ns: float = DEFAULT_PERIOD_NS) -> Design:
    """The whole unit (trisect_rtu) at the configured sizes unless `params` overrides some."""
    return make_design(RTU_TOP, params or {}, mult, period_ns)


def target_for(top: str) -> str:
    """The synthesis target whose sources contain `top` (the TU's node step and the whole
    unit have their own)."""
    if top in (TU_TOP, RTU_TOP):
        return {TU_TOP: TU_TARGET, RTU_TOP: RTU_TARGET}[top]
    # a module is in the file of its name (rtl/README.md); the unit's blocks outside the IU's
    # sources are synthesized with the unit's (their SRAMs as macro black boxes)
    for target in (IU_TARGET, RTU_TARGET, FRUSTUM_TARGET):
        if any(p.stem == top for p in sources.sources(target)):
            return target
    return IU_TARGET
