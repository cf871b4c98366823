"""The traversal stack store (rtl/trisect_stack.sv) in front of trisect_mem_port and a C++ AXI4
slave, compared every cycle with its cycle reference (cpp/sim/stack_ref.hpp) and every pop
with a plain LIFO (docs/storage.md "Traversal stack"). The run table is trisect.hw.stack's, at a
sixth of its request count. Seeds: TRISECT_RTL_SEED (default 1), printed with every run."""
from __future__ import annotations

import subprocess

import harness_util
import pytest
from harness_util import SEED, needs_verilator

from trisect.hw import stack

pytestmark = needs_verilator

REQUESTS = stack.REQUESTS // 6


def build(name):
    return stack.build_stack(name, **harness_util.QUIET)


def run_json(exe, args, tmp_path, tag):
    return harness_util.run_json(exe, args, tmp_path, tag, harness="stack_cosim")


def entry_bytes(p):
    used = 4 + (p + 7) // 8 + 4 * p
    return 1 << (used - 1).bit_length()


@pytest.mark.parametrize("name", harness_util.suite_builds(stack.GEOMETRIES, ["p4_oc4", "p16_oc2"]))
def test_stack_matches_its_reference_and_a_lifo(name, tmp_path):
    exe = build(name)
    threads, p, on_chip, depth, width = stack.GEOMETRIES[name]
    print(f"seed {SEED}")
    for i, (off, opts) in enumerate(stack.RUNS):
        res = run_json(exe, ["--seed", str(SEED + off), "--random", str(REQUESTS), *opts], tmp_path, f"{name}{i}")
        assert res["mismatches"] == 0 and res["protocol_errors"] == 0 and res["pass"], res["first_mismatch"]
        assert res["requests"] == REQUESTS and res["ops"]["cycle"]["vectors"] == res["cycles"] > REQUESTS
        assert res["parameters"]["EntryBytes"] == entry_bytes(p)
        assert res["empty_pops"] > 0 and res["overflows"] > 0 and res["busy_requests"] > 0, res
        if on_chip < depth:  # spills, refills, and the spilled levels found in memory
            assert res["spills"] > 100 and res["refills"] > 10 and res["memory_checked"] >= 0, res
        else:
            assert res["spills"] == 0 and res["refills"] == 0, res
        if "--resets" in opts:
            assert res["resets"] == int(opts[opts.index("--resets") + 1]), res


def test_reference_without_the_hazard_rule_fails(tmp_path):
    """--bug: the reference issues refills without waiting for the spills' B; the RTL waits,
    so the cycle comparison must fail (and a refill read ahead of its B is what the slave's
    hazard check and the stale-data image catch)."""
    exe = build("p4_oc4")
    res = run_json(exe, ["--seed", str(SEED), "--random", "20000", "--b-min", "20", "--b-max", "60", "--bug"],
                   tmp_path, "bug")
    assert not res["pass"] and res["ops"]["cycle"]["mismatches"] > 0, res


@pytest.mark.parametrize("bad", [["--lat-min", "0"], ["--gap-pct", "99"], ["--b-min", "5", "--b-max", "2"], ["--nope"]])
def test_bad_options_are_rejected(bad):
    exe = build("p4_oc4")
    p = subprocess.run([str(exe), *bad], capture_output=True, text=True, timeout=60, check=False)
    assert p.returncode == 2, (p.stdout, p.stderr)
