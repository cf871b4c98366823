"""Co-simulation of the RTL against the C++ model: the FP-unit, intersection-unit and
traversal node-step harnesses (verif/), built with Verilator (hw.verilator) and run with
`--json PATH`. Results are read from that JSON (schema "trisect.cosim/1", docs/rtl.md),
never from the harness's stdout.

    results = cosim(full=False, seed=1)     # every harness of the fast (or full) run
    problems(results)                       # [] when everything passed
    summary_table(results)                  # markdown: vectors, mismatches, latency, rate
"""
from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

from trisect._config import CONFIG, IU_CONFIGS, iu_pipeline_latency
from trisect.errors import ToolFailed, UserError
from trisect.hw import streams, verilator
from trisect.hw.synth.process import run_logged

SCHEMA = "trisect.cosim/1"

# Full counts (docs/rtl.md) and the fast subset of the default test suite. 11.2 M random IU
# requests with 10 % culling = >= 10^7 random ray/triangle pairs (+ the scene streams).
FULL = {"fp_random": 10_000_000, "rec_exps": "1,2,64,126,127,128,200,253,254",
        "iu_random": 11_200_000, "iu_perf": 10_000, "stream_rays": 40_000, "tu_random": 10_000_000}
FAST = {"fp_random": 300_000, "rec_exps": "127", "iu_random": 100_000, "iu_perf": 2_000,
        "stream_rays": 2_000, "tu_random": 100_000}
FAST_CONFIGS = ("iu_fold1_cull1", "iu_fold2_cull1")
STREAM_SCENES = ("bunny", "conference")

# Pipeline depths (add, mul, rec, cmp) of the RTL parameters AddStages .. CmpStages.
STAGE_PARAMS = ("AddStages", "MulStages", "RecStages", "CmpStages")
STAGE_DEFINES = ("IU_ADD_STAGES", "IU_MUL_STAGES", "IU_REC_STAGES", "IU_CMP_STAGES")
# Other depths of the full run: the FP units at these, and the IU at ALT_STAGES (its
# Stages parameters and Fold 2's RecStages = 0 path). Depth variants run a tenth of the counts.
FULL_FP_STAGES = ((0, 0, 0, 0), (1, 1, 1, 1), (3, 3, 2, 2))
ALT_STAGES = (1, 1, 0, 1)
VARIANT_DIVISOR = 10


def configured_stages() -> tuple[int, int, int, int]:
    iu = CONFIG["iu"]
    return iu["add_stages"], iu["mul_stages"], iu["rec_stages"], iu["cmp_stages"]


def iu_latency(fold: int, stages: tuple[int, int, int, int] | None = None) -> int:
    """Cycles from acceptance to out_valid_o with an empty output FIFO: the pipeline and one
    cycle through the FIFO."""
    return iu_pipeline_latency(fold, *(stages or configured_stages())) + 1


def _variant(stages) -> tuple[str, dict, dict]:
    """Name suffix, -G parameters and -D defines of a pipeline-depth variant."""
    if stages is None:
        return "", {}, {}
    return ("_s" + "".join(map(str, stages)), dict(zip(STAGE_PARAMS, stages)),
            dict(zip(STAGE_DEFINES, stages)))


def build_fp(stages=None, log=print) -> Path:
    """The FP-unit harness; `stages` = (add, mul, rec, cmp) overrides the configured depths."""
    sfx, params, defines = _variant(stages)
    return verilator.build(f"fp_cosim{sfx}", "sim_fp", params=params, defines=defines, log=log)


def build_iu(config: str, stages=None, log=print) -> Path:
    """The IU harness of IU configuration `config` (a name of IU_CONFIGS)."""
    if config not in IU_CONFIGS:
        raise UserError(f"unknown IU configuration '{config}' (one of {', '.join(IU_CONFIGS)})")
    sfx, params, defines = _variant(stages)
    fold, cull = IU_CONFIGS[config]["Fold"], IU_CONFIGS[config]["Cull"]
    return verilator.build(f"{config}_cosim{sfx}", "sim_iu",
                           params={"Fold": fold, "Cull": cull, **params},
                           defines={"IU_FOLD": fold, "IU_CULL": cull, **defines}, log=log)


def build_tu(log=print) -> Path:
    return verilator.build("tu_cosim", "sim_tu", log=log)


@dataclass
class Run:
    """One harness run: what it is, how it was built, and the harness's JSON result."""
    label: str          # file name of its log and JSON under build/rtl/runs/
    title: str          # for the summary table
    exit_code: int
    result: dict        # the JSON the harness wrote
    expected_latency: int | None = None  # the Python formula's value, checked against it


def run_harness(exe: Path, args: list[str], label: str, title: str, log=print,
                expected_latency: int | None = None) -> Run:
    """Runs `exe args --json ...`; the harness's output goes to build/rtl/runs/<label>.log
    (and to `log`), its result is read from build/rtl/runs/<label>.json."""
    runs = verilator.build_root() / "runs"
    runs.mkdir(parents=True, exist_ok=True)
    json_path, log_path = runs / f"{label}.json", runs / f"{label}.log"
    json_path.unlink(missing_ok=True)
    cmd = [str(exe), *map(str, args), "--json", str(json_path)]
    log("  $ " + " ".join(cmd))
    rc, secs = run_logged(cmd, log_path, label, check=False)
    for line in log_path.read_text(errors="replace").strip().splitlines():
        log("    " + line)
    log(f"    ({secs:.1f} s, exit {rc})")
    if not json_path.exists():
        raise ToolFailed(f"{label}: the harness wrote no result (exit {rc}); log {log_path}")
    result = json.loads(json_path.read_text())
    if result.get("schema") != SCHEMA:
        raise ToolFailed(f"{json_path}: schema {result.get('schema')!r}, expected {SCHEMA!r}")
    return Run(label, title, rc, result, expected_latency)


def run_table(table, build, seed: int, title: str, default: str, log=print) -> list[Run]:
    """A block's harness runs: `table` is [(build name, seed offset, vectors, options)], each
    build made once by `build(name, log)`; a run's title is "<title> <build>, <options>"
    (`default` when it has none)."""
    runs, exes = [], {}
    for k, (name, off, n, opts) in enumerate(table):
        exe = exes.get(name) or exes.setdefault(name, build(name, log))
        what = " ".join(opts) or default
        runs.append(run_harness(exe, ["--seed", seed + off, "--random", n, *opts], f"{exe.name}_{k}",
                                f"{title} {name}, {what}", log))
    return runs


def run_netlist(exe: Path, args: list[str], label: str, title: str) -> tuple[Run, bool]:
    """A harness run against a synthesized netlist (gate-level or FPGA post-synthesis), and
    whether it compared vectors and found no mismatch."""
    run = run_harness(exe, args, label, title, log=lambda line: None)
    r = run.result
    for k in ("vectors", "mismatches", "pass", "ops"):
        if k not in r:
            raise ToolFailed(f"{label}: no {k!r} in the harness result")
    return run, run.exit_code == 0 and bool(r["pass"]) and r["mismatches"] == 0 and r["vectors"] > 0


def problems(runs: list[Run]) -> list[str]:
    """Why the run failed, one line per problem; [] when every harness passed."""
    out = []
    for r in runs:
        res = r.result
        if not res["pass"] or r.exit_code != 0:
            out.append(f"{r.title}: FAIL (exit {r.exit_code}, {res['mismatches']} mismatches)")
        if res["vectors"] == 0:
            out.append(f"{r.title}: no vector compared")
        if r.expected_latency is not None:
            (unit,) = res["units"].values()
            got = unit["latency"]["measured"]
            if got != r.expected_latency:
                out.append(f"{r.title}: latency {got} cycles, the formula gives "
                           f"{r.expected_latency} (trisect._config.iu_pipeline_latency + 1)")
    return out


def stream_files(counts: dict, seed: int, log=print) -> list[Path]:
    """The scene streams of the IU run, captured once into build/rtl/streams/; a scene whose
    data is missing is reported and left out."""
    files = []
    for scene in STREAM_SCENES:
        path = verilator.build_root() / "streams" / f"{scene}_{counts['stream_rays']}_s{seed}.bin"
        if not path.exists():
            path.parent.mkdir(parents=True, exist_ok=True)
            try:
                n = streams.capture_stream(scene, counts["stream_rays"], path, seed)
            except UserError as exc:  # the mesh data is not installed: say so, never pretend
                log(f"  SKIPPED stream {scene}: {exc}")
                continue
            log(f"  captured {n} ray/triangle pairs from {scene} -> {path}")
        files.append(path)
    return files


def cosim(full: bool = False, seed: int = 1, configs=None, with_streams: bool = True,
          fp_units: bool = True, tu: bool = True, stages=None, log=print) -> list[Run]:
    """Builds and runs every harness of the fast (or `full`) run. `configs`: IU configuration
    names (default: all for the full run, FAST_CONFIGS otherwise). `stages`: a list of
    (add, mul, rec, cmp) depths to run the FP units and the IU configurations at instead of
    the configured ones (no streams, no TU)."""
    counts = FULL if full else FAST
    only = configs is not None
    configs = list(configs or (IU_CONFIGS if full else FAST_CONFIGS))
    which = "full" if full else "fast"
    runs: list[Run] = []
    if fp_units and not stages:
        log(f"== FP units ({which} counts, seed {seed})")
        runs.append(run_harness(build_fp(log=log),
                                ["--seed", seed, "--special", "--random", counts["fp_random"],
                                 "--rec-exp", counts["rec_exps"]],
                                "fp_cosim", "FP units", log))
    fp_depths = stages or (FULL_FP_STAGES if full else ())
    if fp_units:
        for st in fp_depths:
            log(f"== FP units, stages add/mul/rec/cmp {st}")
            n = counts["fp_random"] // (VARIANT_DIVISOR if full else 1)
            sfx = _variant(st)[0]
            runs.append(run_harness(build_fp(st, log), ["--seed", seed, "--special", "--random", n],
                                    f"fp_cosim{sfx}", f"FP units, stages {st}", log))
    if stages:
        with_streams, tu = False, False
    files = stream_files(counts, seed, log) if with_streams else []
    iu_runs = ([(c, st) for st in stages for c in configs] if stages
               else [(c, None) for c in configs])
    if full and not only and not stages:
        iu_runs += [("iu_fold2_cull1", ALT_STAGES), ("iu_fold1_cull1", ALT_STAGES)]
    for config, st in iu_runs:
        lat = iu_latency(IU_CONFIGS[config]["Fold"], st)
        extra = f", stages add/mul/rec/cmp {st}" if st else ""
        log(f"== IU {config}{extra} (latency formula {lat} cycles)")
        exe = build_iu(config, st, log)
        n = counts["iu_random"] // (VARIANT_DIVISOR if full and st is not None else 1)
        args = ["--seed", seed, "--perf", counts["iu_perf"], "--random", n]
        for f in files if st is None else []:
            args += ["--stream", f]
        sfx = _variant(st)[0]
        runs.append(run_harness(exe, args, f"{config}_cosim{sfx}", f"IU {config}{extra}", log,
                                expected_latency=lat))
    if tu:
        log(f"== TU node step ({which} counts, seed {seed}; "
            f"traversal.latency {CONFIG['traversal']['latency']})")
        runs.append(run_harness(build_tu(log), ["--seed", seed, "--random", counts["tu_random"]],
                                "tu_cosim", "TU node step", log,
                                expected_latency=CONFIG["traversal"]["latency"]))
    return runs


def _rate(unit: dict) -> str:
    cpr = unit.get("cycles_per_request")
    if not cpr or cpr["measured"] is None:
        return "-"
    return f"{cpr['measured']:g}"


def summary_table(runs: list[Run]) -> str:
    """Markdown table of the runs' JSON: vectors and mismatches per harness and operation,
    measured latency and cycles per request."""
    rows = ["| harness | vectors | mismatches | latency (cycles) | cycles / request |",
            "|---|---:|---:|---:|---:|"]
    for r in runs:
        res = r.result
        units = res["units"]
        if res["harness"] == "fp_cosim":
            unit_of = {"add": "add", "sub": "add", "mul": "mul", "rec": "rec", "cmp": "cmp"}
            for op, o in res["ops"].items():
                lat = units[unit_of[op]]["latency"]["measured"]
                rows.append(f"| {r.title}: {op} | {o['vectors']:,} | {o['mismatches']} | "
                            f"{'-' if lat is None else lat} | - |")
            continue
        (unit,) = units.values()
        lat = unit["latency"]["measured"]
        parts = " + ".join(f"{o['vectors']:,} {op}" for op, o in res["ops"].items() if o["vectors"])
        rows.append(f"| {r.title} | {res['vectors']:,} ({parts}) | {res['mismatches']} | "
                    f"{'-' if lat is None else lat} | {_rate(unit)} |")
    return "\n".join(rows)
