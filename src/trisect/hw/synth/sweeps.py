"""The two pipeline-depth sweeps: the FP units alone at Stages 0..N (clock/area trade-off,
and the area floor's unit areas) and the whole IU at several AddStages/MulStages/RecStages.
Every point keeps its design name, complete parameters, target and RTL digest."""
from __future__ import annotations

from trisect._config import IU_CONFIGS, iu_pipeline_latency
from trisect.hw.synth.designs import SWEEP_UNITS, Design, iu_design, make_design
from trisect.hw.synth.flow import Flow, run_designs

DEPTH_LIB = "sky130hd"  # the design library
# Pipeline depths (AddStages/MulStages/RecStages) of the whole-IU depth sweep; the default
# includes the configured depths, whose entry is the main run's (cached).
IU_DEPTHS_DEFAULT = "1/1/1,1/2/2,2/1/2,2/2/2,2/2/3,3/3/3"


def _identity(d: Design, e: dict) -> dict:
    return {"name": d.name, "design": d.top, "target": d.target, "params": d.result_params(),
            "rtl_digest": e["rtl_digest"]}


def sweep_designs(units: list[str], stages: list[int], mult: str, period_ns: float) -> list[Design]:
    return [make_design(SWEEP_UNITS[u], {"Stages": s}, mult, period_ns) for u in units for s in stages]


def run_sweep(flow: Flow, designs: list[Design], lib: str, jobs: int) -> dict:
    results = run_designs(flow, designs, [lib], jobs)
    points = []
    for d in designs:
        e = results[lib][d.name]
        points.append({**_identity(d, e), "unit": d.top, "stages": d.params["Stages"],
                       "area_um2": e["area_um2"], "flops": e["flops"],
                       "critical_path_ns": e["critical_path_ns"], "fmax_mhz": e["fmax_mhz"],
                       "nand2_eq": e["nand2_eq"]})
    return {"library": lib, "period_target_ns": flow.period_ns, "mult": designs[0].mult,
            "points": points}


def depth_designs(config: str, depths: list[tuple[int, int, int]], mult: str,
                  period_ns: float) -> list[Design]:
    """The IU configuration at each (add, mul, rec) depth; at the configured depths it is the
    main run's design (same name, so its netlist is reused)."""
    return [iu_design(config, mult, period_ns, AddStages=a, MulStages=m, RecStages=r)
            for a, m, r in depths]


def run_depth(flow: Flow, config: str, designs: list[Design], jobs: int) -> tuple[dict, dict]:
    """(the depth summary for iu_depth.json, the full entries for synth.json)."""
    results = run_designs(flow, designs, [DEPTH_LIB], jobs)
    points = []
    for d in designs:
        e = results[DEPTH_LIB][d.name]
        p = d.params
        latency = iu_pipeline_latency(p["Fold"], p["AddStages"], p["MulStages"], p["RecStages"],
                                      p["CmpStages"]) + 1  # + the cycle through the output FIFO
        points.append({**_identity(d, e), "add_stages": p["AddStages"], "mul_stages": p["MulStages"],
                       "rec_stages": p["RecStages"], "cmp_stages": p["CmpStages"], "latency": latency,
                       "area_um2": e["area_um2"], "flops": e["flops"],
                       "critical_path_ns": e["critical_path_ns"], "fmax_mhz": e["fmax_mhz"],
                       "mtests_per_s": e["mtests_per_s"], "critical_path": e["critical_path"]})
    summary = {"library": DEPTH_LIB, "config": config, "cycles_per_test": IU_CONFIGS[config]["Fold"],
               "period_target_ns": flow.period_ns, "mult": designs[0].mult, "points": points}
    return summary, results
