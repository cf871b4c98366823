"""The traversal control around the node step (rtl/trisect_tu_ctrl.sv, docs/rtl.md "Traversal
control") in Verilator against its cycle model cpp/sim/tu_ctrl_ref.hpp: the builds and
the run table that `trisect rtl blocks` and tests/test_tu_ctrl.py use."""
from __future__ import annotations

from pathlib import Path

from trisect._config import CONFIG
from trisect.hw import cosim, verilator

# name -> (Threads, P). The configured one (sim.threads, packet_width^2), single rays with a
# thread count that is not a power of two (the stores' pointers wrap at Threads), 4x4 and 8x8
# packets.
BUILDS = {"p1": (3, 1), "p4": (8, 4), "p16": (8, 16), "p64": (5, 64)}

# Runs per build: (seed offset, node steps, harness options). Random nodes with request gaps
# and output stalls; back to back with no gap or stall (throughput, no bubble); flood (any
# thread, any time: the credits run out) with heavy stalls and resets in the middle; a BVH of
# a random mesh traversed by the harness on the RTL's results (records against bvh::trace),
# with resets. 4 builds x 260,000 = 1.04 * 10^6 node steps.
RUNS = [
    (0, 100_000, ["--gap-pct", "20", "--stall-pct", "20", "--tbest-pct", "3"]),
    (1, 40_000, ["--gap-pct", "0", "--stall-pct", "0"]),
    (2, 60_000, ["--flood", "--stall-pct", "50", "--gap-pct", "10", "--resets", "5"]),
    (3, 60_000, ["--bvh", "3000", "--stall-pct", "10", "--resets", "2"]),
]


def configured() -> dict[str, int]:
    """The configured sizes the top will set (sim.threads, sim.packet_width^2)."""
    return {"Threads": int(CONFIG["sim"]["threads"]), "P": int(CONFIG["sim"]["packet_width"]) ** 2}


def build_tu_ctrl(name: str, log=print) -> Path:
    threads, p = BUILDS[name]
    return verilator.build(f"tu_ctrl_{name}", "sim_tu_ctrl", params=dict(Threads=threads, P=p),
                           defines=dict(TUC_THREADS=threads, TUC_P=p), log=log)


def run_tu_ctrl(seed: int = 1, scale: float = 1.0, log=print) -> list[cosim.Run]:
    """Every build x RUNS; `scale` multiplies the node-step counts (the tests run fewer)."""
    runs = []
    for name in BUILDS:
        exe = build_tu_ctrl(name, log)
        for i, (off, steps, opts) in enumerate(RUNS):
            runs.append(cosim.run_harness(exe, ["--seed", seed + off, "--random", max(1, int(steps * scale)), *opts],
                                          f"{exe.name}_{i}", f"traversal control {name}, run {i}", log))
    return runs
