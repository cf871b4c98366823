"""The AXI4 memory master (rtl/trisect_mem_port.sv) in Verilator behind a C++ AXI4 slave whose
read timing is trisect::sim::Dram (docs/memory.md): alone with random clients, and behind
three trisect_cache instances against three trisect::sim::Cache. Every harness is built
through trisect.hw.verilator.build and judged by its JSON result (schema trisect.cosim/1).
Seeds: TRISECT_RTL_SEED (default 1), printed with every run."""
from __future__ import annotations

import harness_util
import pytest
from harness_util import SEED, needs_verilator

from trisect.hw import blocks

pytestmark = needs_verilator

BUILDS = blocks.MEM_BUILDS


def build(name):
    return blocks.build_mem(name, **harness_util.QUIET)


def run_json(exe, args, tmp_path, tag):
    return harness_util.run_json(exe, args, tmp_path, tag, harness="mem_cosim")


def assert_simulator_timing(res):
    """The simulator's Dram alone (three Caches on one Dram, reads at their request cycle) is
    exact for the RTL iff the bus moves at most one beat per cycle (docs/memory.md)."""
    beat_mb = res["parameters"]["DataWidth"] // 8 * 1000
    if res["options"]["dram_cap_millibytes"] <= beat_mb:
        assert res["model_timing_differences"] == 0, res
    else:
        assert res["model_timing_differences"] > 0, res


def assert_clean(res):
    assert res["mismatches"] == 0 and res["protocol_errors"] == 0 and res["pass"], res["first_mismatch"]
    c = res["counters"]
    assert all(v["model"] == v["rtl"] for v in c.values()), c
    assert res["lines_checked"] == res["lines"] > 0


EXACT, STALLED = blocks.MEM_EXACT, blocks.MEM_STALLED
TOTAL = {}


@pytest.mark.parametrize("name", ["port", "port_w64"])
def test_port_is_cycle_exact_with_the_dram_model(name, tmp_path):
    exe = build(name)
    print(f"seed {SEED}")
    for i, opts in enumerate(EXACT):
        res = run_json(exe, ["--seed", str(SEED + i), "--random", str(blocks.MEM_EXACT_READS), *opts], tmp_path, f"{name}{i}")
        assert_clean(res)
        assert res["ops"]["ar"]["vectors"] == res["lines"] and res["write_bursts"] > 1000
        # same-cycle requests occur, and the one-AR rule never moves a usable cycle
        assert res["delayed_ars"] > 10 and res["ar_rule_differences"] == 0, res
        assert_simulator_timing(res)
        TOTAL[(name, i)] = res["requests"]


@pytest.mark.parametrize("name", ["port", "port_w64"])
def test_port_under_backpressure_loses_nothing(name, tmp_path):
    exe = build(name)
    print(f"seed {SEED}")
    for i, opts in enumerate(STALLED):
        res = run_json(exe, ["--seed", str(SEED + 10 + i), "--random", str(blocks.MEM_STALLED_READS), *opts], tmp_path, f"{name}_bp{i}")
        assert_clean(res)
        if "--slverr" in opts:
            assert res["error_responses"] > 0 and res["error_clears"] > 0, res
        TOTAL[(name, "bp", i)] = res["requests"]


@pytest.mark.parametrize("name", ["caches", "caches_w64"])
def test_three_caches_behind_the_port_match_the_simulator_caches(name, tmp_path):
    exe = build(name)
    print(f"seed {SEED}")
    for i, opts in enumerate(blocks.MEM_CACHE_RUNS):
        res = run_json(exe, ["--seed", str(SEED + 20 + i), "--random", str(blocks.MEM_CACHE_ACCESSES), *opts], tmp_path, f"{name}{i}")
        assert_clean(res)
        assert res["accesses"] >= 40000 and res["fills_checked"] == res["accesses"]
        c = res["counters"]
        for k in ("hits", "misses", "merged", "bank_conflicts", "mshr_stalls"):
            assert sum(c[f"{cache}.{k}"]["model"] for cache in ("node", "index", "vertex")) > 0, k
        assert c["node.mem_busy"]["rtl"] == c["index.mem_busy"]["rtl"] == c["vertex.mem_busy"]["rtl"] == 0
        assert res["delayed_ars"] > 10 and res["ar_rule_differences"] == 0, res
        assert_simulator_timing(res)
        TOTAL[(name, i)] = res["requests"]


def test_request_total():
    """The runs above together: at least 10^5 requests (reads of the port mode, cache requests)."""
    if len(TOTAL) < 10:
        pytest.skip("needs the co-simulation tests of this file in the same session")
    print(f"requests in all: {sum(TOTAL.values())}")
    assert sum(TOTAL.values()) >= 100_000, TOTAL


def test_harness_catches_a_model_without_the_one_ar_rule(tmp_path):
    """--bug: the reference puts every read on the bus in its request cycle (the simulator's
    Dram timing, without the one-AR-per-cycle rule): the AR cycles must disagree."""
    for name in ("port", "caches"):
        res = run_json(build(name), ["--seed", str(SEED), "--random", "5000", "--bug"], tmp_path, f"{name}_bug")
        assert not res["pass"] and res["ops"]["ar"]["mismatches"] > 0, res["ops"]
