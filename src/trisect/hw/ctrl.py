"""The control-register slave's co-simulation (verif/ctrl/ctrl_cosim.cpp against its C++
reference model of docs/registers.md), built from the core file's sim_ctrl target.

    exe = build_ctrl()
    run = run_ctrl(exe, seed=1, transactions=100_000)   # a cosim.Run; run.result is the JSON
"""
from __future__ import annotations

from pathlib import Path

from trisect.hw import cosim, verilator

# The model bugs the harness can inject (--inject-bug): each must make a run fail.
INJECTABLE_BUGS = ("wstrb", "hi_latch", "w1c", "slverr")


def build_ctrl(log=print) -> Path:
    return verilator.build("ctrl_cosim", "sim_ctrl", log=log)


def run_ctrl(exe: Path, seed: int = 1, transactions: int = 100_000, *, inject_bug: str | None = None,
             violate_protocol: bool = False, label: str | None = None, log=print) -> cosim.Run:
    args = ["--seed", seed, "--random", transactions]
    if inject_bug:
        args += ["--inject-bug", inject_bug]
    if violate_protocol:
        args.append("--violate-protocol")
    label = label or "ctrl_cosim" + (f"_bug_{inject_bug}" if inject_bug else "") + \
        ("_violate" if violate_protocol else "")
    return cosim.run_harness(exe, args, label, "control registers", log=log)
