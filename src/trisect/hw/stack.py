"""The traversal stack store (rtl/trisect_stack.sv, docs/storage.md "Traversal stack") in
Verilator in front of trisect_mem_port, against its cycle reference cpp/sim/stack_ref.hpp:
the geometries, the build and the run table that `trisect rtl blocks` and tests/test_stack.py
use."""
from __future__ import annotations

from pathlib import Path

from trisect._config import CONFIG
from trisect.hw import cosim, verilator

# name -> (Threads, P, OnChip, Depth, DataWidth). The configured one (sim.threads, packet
# width, sim.stack_entries, traversal.stack_depth; 256-bit memory port), P = 1 with one and
# with four on-chip entries (two entries per beat: two banks), P = 16 (four beats per entry),
# P = 64 on a 512-bit port (eight beats per entry), and OnChip = Depth (never spills; overflow).
GEOMETRIES = {
    "p1_oc1": (4, 1, 1, 16, 256),
    "p1_oc4": (8, 1, 4, 32, 256),
    "p4_oc4": (8, 4, 4, 64, 256),
    "p16_oc2": (4, 16, 2, 32, 256),
    "p64_oc4": (4, 64, 4, 16, 512),
    "p4_ocd": (2, 4, 8, 8, 64),
}

# Runs per geometry: (seed offset, harness options). Run 0: random read and B latency, no extra
# backpressure; run 1: 40 % ready stalls and R / B gaps, long B latency (the refill hazard
# waits), three resets in the middle.
RUNS = [
    (0, ["--gap-pct", "20"]),
    (1, ["--backpressure", "40", "--b-min", "10", "--b-max", "120", "--resets", "3"]),
]
# Requests per run: 6 geometries x 2 runs x 90,000 = 1.08 * 10^6 operations.
REQUESTS = 90_000


def configured() -> dict[str, int]:
    """The configured sizes the top will set (sim.threads, sim.stack_entries,
    traversal.stack_depth)."""
    return {"Threads": int(CONFIG["sim"]["threads"]), "OnChip": int(CONFIG["sim"]["stack_entries"]),
            "Depth": int(CONFIG["traversal"]["stack_depth"])}


def build_stack(name: str, log=print) -> Path:
    threads, p, on_chip, depth, width = GEOMETRIES[name]
    params = dict(Threads=threads, P=p, OnChip=on_chip, Depth=depth, DataWidth=width)
    defines = dict(STACK_THREADS=threads, STACK_P=p, STACK_ONCHIP=on_chip, STACK_DEPTH=depth, STACK_DATAW=width)
    return verilator.build(f"stack_{name}", "sim_stack", params=params, defines=defines, log=log)


def run_stack(seed: int = 1, requests: int = REQUESTS, log=print) -> list[cosim.Run]:
    runs = []
    for name in GEOMETRIES:
        exe = build_stack(name, log)
        for i, (off, opts) in enumerate(RUNS):
            runs.append(cosim.run_harness(exe, ["--seed", seed + off, "--random", requests, *opts],
                                          f"{exe.name}_{i}", f"stack {name}, run {i}", log))
    return runs
