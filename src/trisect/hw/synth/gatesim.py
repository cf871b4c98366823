"""Gate-level equivalence: Verilator on the mapped SKY130 netlist, with Verilog models of its
cells generated from the liberty, driven by the RTL co-simulation harness of the design's
simulation target (rtl/trisect.core: sim_fp, sim_iu, sim_tu) against the C++ model; and the
whole unit's netlist (SRAM macros as their behavioural models) rendering a frame in the frame
harness (sim_rtu), against `trisect render` pixel by pixel and against the RTL in cycles.

The harness is built and run by the co-simulation's own code (hw.verilator, hw.cosim) with
the netlist in place of the RTL; it writes its result with `--json` in the co-simulation
schema of docs/rtl.md, which becomes a gate-level record (docs/synthesis.md, "gatesim.json").
"""
from __future__ import annotations

import hashlib
import re
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

from trisect._config import IU_CONFIGS
from trisect.config import load_config
from trisect.errors import UserError
from trisect.hw import cosim, frame, sources, verilator
from trisect.hw.synth import liberty
from trisect.hw.synth.area import netlist_cells
from trisect.hw.synth.designs import (DEFAULT_MULT, IU_TOP, SIM_TARGETS, Design,
                                      configured_iu_name, iu_design, make_design, rtu_design, tu_design)
from trisect.hw.synth.flow import Flow, read_state
from trisect.hw.synth.library import write_if_changed
from trisect.hw.synth.process import say
from trisect.render import resolve
from trisect.scene import Scene

GATESIM_LIB = "sky130hd"           # the design library: its netlist is the one simulated
FP_COSIM_TOP_TARGET = SIM_TARGETS["fp"]


@dataclass
class GateSim:
    design: Design          # what is synthesized and simulated
    sim_target: str         # core-file target whose C++ (harness + model) is compiled with it
    args: list              # harness arguments besides --random/--seed/--json
    defines: dict           # -D macros the harness needs to match the netlist's parameters


UNIT = "unit"                      # the whole unit: a frame, not vectors
MACRO_MODELS = Path("verif") / "sram" / "sky130_sram_macros_sim.sv"


def gatesim_names() -> list[str]:
    return ["fp", "tu", "iu", *IU_CONFIGS, UNIT]


def gatesim_design(name: str, mult: str = DEFAULT_MULT) -> GateSim:
    """The gate-level bench `name`: fp (the four FP units), tu, iu (the configured IU) or an
    IU configuration name. The IU and TU designs are those of the main run (same name, so the
    netlist timed there is the one simulated)."""
    if name == "fp":
        top = sources.toplevel(FP_COSIM_TOP_TARGET)
        return GateSim(make_design(top, {}, mult, target=FP_COSIM_TOP_TARGET), FP_COSIM_TOP_TARGET,
                       ["--special"], {})
    if name in ("tu", "tu_step"):
        d = tu_design(mult)
        return GateSim(d, SIM_TARGETS[d.top], [], {})
    if name == "iu":
        name = configured_iu_name()
    if name not in IU_CONFIGS:
        raise UserError(f"unknown gate-level design {name!r} (choose from {', '.join(gatesim_names())})")
    d = iu_design(name, mult)
    p = d.params
    defines = {"IU_FOLD": p["Fold"], "IU_CULL": p["Cull"],
               **{define: p[param] for param, define in zip(cosim.STAGE_PARAMS, cosim.STAGE_DEFINES)}}
    return GateSim(d, SIM_TARGETS[IU_TOP], [], defines)


def _netlist_and_models(flow: Flow, d: Design) -> tuple[Path, Path, int]:
    """The SKY130 netlist of `d` (the main run's, or synthesized now) and the Verilog models of
    the cells it uses, generated from the liberty."""
    gen = flow.elaborate(d)
    mapped = flow.map(d, GATESIM_LIB, gen)
    L = flow.lib(GATESIM_LIB)
    used = sorted(c for c in netlist_cells(mapped / "netlist.v") if c in L.lib.cells)
    models = mapped / "cell_models.v"
    write_if_changed(models, liberty.verilog_models(L.lib, used))
    return mapped / "netlist.v", models, len(used)


def build_gatesim(flow: Flow, gs: GateSim) -> Path:
    """Synthesize the design to SKY130 (or reuse the main run's netlist), generate models of
    the cells it uses from the liberty, and build the simulation target's harness on netlist
    + models instead of the RTL (hw.verilator, cached in build/rtl/gl_<design>)."""
    d = gs.design
    netlist, models, used = _netlist_and_models(flow, d)
    say(f"  [{d.name}] gate-level simulator: the {gs.sim_target} harness on the SKY130 netlist "
        f"({used} cell types)")
    return verilator.build(f"gl_{d.name}", gs.sim_target, sv=[netlist, models],
                           defines=gs.defines, top=d.top, netlist=True, log=say)


def run_gatesim(flow: Flow, gs: GateSim, vectors: int, seed: int) -> dict:
    """Build and run the gate-level bench; the record stored in gatesim.json."""
    harness_digest = sources.rtl_digest(gs.sim_target)  # the sources as the build reads them
    exe = build_gatesim(flow, gs)
    d = gs.design
    label = f"gl_{d.name}_seed{seed}_n{vectors}"
    run, passed = cosim.run_netlist(exe, [*gs.args, "--random", vectors, "--seed", seed], label,
                                  f"gate-level {d.name}")
    r = run.result
    return {"design": d.name, "top": d.top, "target": d.target, "params": d.result_params(),
            "lib": GATESIM_LIB, "harness": r.get("harness", exe.name), "harness_target": gs.sim_target,
            "harness_parameters": r.get("parameters", {}),
            "rtl_digest": read_state(flow.build / "generic" / d.name / "rtl_digest"),
            "harness_digest": harness_digest,
            "seed": seed, "requested": vectors, "vectors": r["vectors"],
            "mismatches": r["mismatches"], "protocol_errors": r.get("protocol_errors", 0),
            "per_op": r["ops"], "first_mismatch": r.get("first_mismatch"),
            "passed": passed, "exit_code": run.exit_code,
            "log": str(verilator.build_root() / "runs" / f"{label}.log")}


_MODULE = re.compile(r"^module (\\\S+|\w+) ?\(.*?^endmodule\n", re.S | re.M)
_HEADER = re.compile(r"^module (\\\S+|\w+) ?\(", re.M)
_INSTANCE = re.compile(r"^(  )(\\\S+|\w+)( +\S+ +\()", re.M)


def split_netlist(netlist: Path, out: Path, top: str) -> tuple[Path, Path, list[str], dict[str, Path]]:
    """The unit's netlist as one file per module, for a build block by block: Verilator
    inlines a whole netlist into one model (about 24 kB of memory per cell, ~22 GB for the
    unit, and one C++ compile of it all), so each block instantiated by `top` is verilated
    on its own into a library (`verilator.build_lib`) and the top links them. Every module
    goes to `out`/lib/<name>.v, found by `-y`, so that a block's verilation reads only its
    own subtree; the escaped names Yosys gives uniquified modules are made plain. Returns a
    file that names the netlist's digest (on the top's build: its cache key), the library
    folder, the blocks' module names, largest first, and per block a file naming the digest
    of its subtree's modules (on that block's build: a block whose gates did not change keeps
    its library)."""
    text = netlist.read_text()
    mods = {m.group(1): m.group(0) for m in _MODULE.finditer(text)}
    if top not in mods:
        raise UserError(f"{netlist} has no module {top}")
    plain = {}
    for name in mods:
        p = name if not name.startswith("\\") else "gl_" + re.sub(r"\W+", "_", name[1:]).strip("_")
        if p in plain.values():
            raise UserError(f"{netlist}: two modules become {p} once their names are made plain")
        plain[name] = p
    blocks = [m.group(2) for m in _INSTANCE.finditer(mods[top]) if m.group(2) in mods]
    lib = out / "lib"
    lib.mkdir(parents=True, exist_ok=True)
    for f in lib.glob("*.v"):
        f.unlink()
    written = {}
    for name in _subtree(mods, top):  # only the top's subtree (the netlist also holds the synthesis wrapper)
        body = _INSTANCE.sub(lambda m: m.group(1) + plain.get(m.group(2), m.group(2)) + m.group(3), mods[name])
        written[name] = _HEADER.sub(lambda m: f"module {plain[name]} (", body, count=1)
        (lib / f"{plain[name]}.v").write_text(written[name])
    stamp = out / "netlist_digest.v"
    digest = hashlib.sha256(text.encode()).hexdigest()
    write_if_changed(stamp, f"// {netlist} sha256 {digest}: its modules are in {lib}/\n")
    (out / "stamps").mkdir(exist_ok=True)
    block_stamps = {}
    for b in blocks:
        h = hashlib.sha256()
        for name in sorted(_subtree(mods, b)):
            h.update(written[name].encode() + b"\0")
        block_stamps[plain[b]] = out / "stamps" / f"{plain[b]}.v"
        write_if_changed(block_stamps[plain[b]], f"// {plain[b]}'s modules in {lib}/: sha256 {h.hexdigest()}\n")
    size = {b: _subtree_cells(mods, b) for b in blocks}
    return stamp, lib, [plain[b] for b in sorted(blocks, key=lambda b: (-size[b], b))], block_stamps


def _subtree(mods: dict, name: str) -> set[str]:
    out, todo = set(), [name]
    while todo:
        n = todo.pop()
        if n not in out:
            out.add(n)
            todo += [m.group(2) for m in _INSTANCE.finditer(mods[n]) if m.group(2) in mods]
    return out


def _subtree_cells(mods: dict, name: str) -> int:
    body = mods[name]
    return body.count("\n  sky130_") + sum(_subtree_cells(mods, m.group(2)) for m in _INSTANCE.finditer(body)
                                           if m.group(2) in mods)


def build_unit_netlist_frame(stamp: Path, lib: Path, blocks: list[str], block_stamps: dict[str, Path], top: str,
                             models: Path, name: str) -> Path:
    """The frame harness on the unit's netlist: each block a library (two verilated at a
    time, the largest first), the top's own cells and the blocks' wrappers verilated with the
    harness and linked with the libraries."""
    block_sv = [models, sources.repo_root() / MACRO_MODELS]
    flags = ["-y", str(lib), "+libext+.v"]

    def one(b: str):
        return verilator.build_lib(b, [lib / f"{b}.v", block_stamps[b], *block_sv], flags=flags, log=say)

    with ThreadPoolExecutor(max_workers=2) as pool:
        built = list(pool.map(one, blocks))
    return frame.build_frame(None, sv=[stamp, models, *(w for _, w in built), lib / f"{top}.v"], netlist=True,
                             name=name, ldflags=" ".join(str(a) for a, _ in built), log=say)


def run_unit_frame(flow: Flow, width: int, height: int, scene: str = "default") -> dict:
    """The whole unit's SKY130 netlist (its SRAM macros as their behavioural models) renders
    a frame in the frame harness; every pixel is compared with `trisect render` and the cycles
    and counters with the same frame through the RTL. The record stored in gatesim.json."""
    d = rtu_design()
    netlist, models, used = _netlist_and_models(flow, d)
    say(f"  [{d.name}] gate-level frame: the {frame.TARGET} harness on the SKY130 netlist ({used} cell "
        f"types) and the macros' models ({MACRO_MODELS})")
    harness_digest = sources.rtl_digest(frame.TARGET)
    stamp, lib, blocks, block_stamps = split_netlist(netlist, netlist.parent / "blocks", d.top)
    say(f"  [{d.name}] {len(blocks)} blocks verilated one by one: {', '.join(blocks)}")
    gl_exe = build_unit_netlist_frame(stamp, lib, blocks, block_stamps, d.top, models, f"gl_{d.name}_frame")
    rtl_exe = frame.build_frame(None, log=say)
    mesh, camera, label = resolve(scene, None)
    sc = Scene.from_mesh(mesh)
    dram = frame.dram_timing(load_config())
    runs = {}
    for what, exe in (("netlist", gl_exe), ("rtl", rtl_exe)):
        runs[what] = frame.run_frame(sc, camera, width, height, exe=exe, dram=dram, log=lambda *a: None,
                                     label=f"gl_{d.name}_{what}_{label}_{width}x{height}")
    gl, rtl = runs["netlist"], runs["rtl"]
    ref = sc.render(camera, width, height)
    cmp = frame.compare(gl, ref, camera.frame(width, height)) if gl.records is not None else None
    differing = cmp.differing if cmp is not None else width * height
    counters_differ = sorted(k for k in rtl.result["counters"]
                             if gl.result["counters"].get(k) != rtl.result["counters"][k])
    passed = (gl.result["status"] == "done" and gl.result["pass"] and differing == 0
              and gl.result["cycles"] == rtl.result["cycles"] and not counters_differ)
    return {"design": UNIT, "top": d.top, "target": d.target, "params": d.result_params(), "lib": GATESIM_LIB,
            "harness": gl_exe.name, "harness_target": frame.TARGET, "harness_digest": harness_digest,
            "rtl_digest": read_state(flow.build / "generic" / d.name / "rtl_digest"),
            "scene": label, "width": width, "height": height, "dram": list(dram),
            "vectors": width * height, "requested": width * height, "mismatches": differing,
            "protocol_errors": gl.result.get("protocol_errors", 0),
            "status": gl.result["status"], "cycles": gl.result["cycles"], "rtl_cycles": rtl.result["cycles"],
            "counters_differ": counters_differ, "wall_seconds": round(gl.seconds, 1),
            "seed": 0, "per_op": {}, "first_mismatch": (cmp.examples[0] if cmp is not None and cmp.examples
                                                       else gl.result.get("first_mismatch")),
            "passed": passed, "exit_code": gl.exit_code, "log": str(gl.log)}
