"""The AXI4 memory master (rtl/trisect_mem_port.sv) in Verilator behind a C++ AXI4 slave whose
read timing is trisect::sim::Dram (docs/memory.md): alone with random clients, and behind
three trisect_cache instances against three trisect::sim::Cache. Every harness is built
through trisect.hw.verilator.build and judged by its JSON result (schema trisect.cosim/1).
Seeds: TRISECT_RTL_SEED (default 1), printed with every run."""
from __future__ import annotations

import harness_util
import pytest
from harness_util import SEED, needs_verilator

pytestmark = needs_verilator

# The top's N*/I*/V* parameter of each trisect_cache parameter.
SHORT = {"LineBytes": "Line", "SizeBytes": "Size", "Ways": "Ways", "Banks": "Banks",
         "HitLatency": "Hit", "Mshrs": "Mshrs", "Replacement": "Repl"}


def configured_caches():
    """-G values of the three caches from kCacheNode/Index/Vertex of generated/trisect_config.hpp
    (the values the harness compiles in)."""
    return {f"{name[0].upper()}{SHORT[k]}": v
            for name, geo in harness_util.configured_caches().items() for k, v in geo.items()}


# name -> (Caches, DataWidth, QueueDepth, RefillBytes). 256-bit data: every configured line is
# a whole number of beats; 64-bit data: 4- to 16-beat bursts, and an AR queue that refuses
# requests (4 entries for 4 readers) in the port mode.
BUILDS = {
    "port": (0, 256, 32, 64),
    "port_w64": (0, 64, 4, 128),
    "caches": (1, 256, 32, 64),
    "caches_w64": (1, 64, 32, 64),
}


def build(name):
    caches, width, depth, refill = BUILDS[name]
    params = dict(Caches=caches, DataWidth=width, QueueDepth=depth, RefillBytes=refill,
                  **configured_caches())
    defines = dict(MEM_CACHES=caches, MEM_DATAW=width, MEM_QDEPTH=depth, MEM_REFILL=refill)
    return harness_util.build(f"mem_{name}", "sim_mem", params, defines)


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


# Port mode, no extra backpressure: AR cycles and usable cycles exact. Configured DRAM (6
# cycles, 64 B/cycle: the 32 B/cycle R channel is the limit), a slow bus, a short latency with
# back-to-back requests.
EXACT = [[], ["--dram-cap", "25000", "--dram-latency", "20"],
         ["--dram-cap", "8000", "--dram-latency", "1", "--gap-pct", "0"]]
# Backpressure: ready stalls and valid gaps, R beats of different IDs interleaved, B reordered;
# one run with SLVERR responses (error_o sticky, cleared by error_clr_i).
STALLED = [["--backpressure", "30"], ["--backpressure", "70", "--dram-latency", "2"],
           ["--backpressure", "20", "--slverr"]]

TOTAL = {}


@pytest.mark.parametrize("name", ["port", "port_w64"])
def test_port_is_cycle_exact_with_the_dram_model(name, tmp_path):
    exe = build(name)
    print(f"seed {SEED}")
    for i, opts in enumerate(EXACT):
        res = run_json(exe, ["--seed", str(SEED + i), "--random", "25000", *opts], tmp_path, f"{name}{i}")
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
        res = run_json(exe, ["--seed", str(SEED + 10 + i), "--random", "15000", *opts], tmp_path, f"{name}_bp{i}")
        assert_clean(res)
        if "--slverr" in opts:
            assert res["error_responses"] > 0 and res["error_clears"] > 0, res
        TOTAL[(name, "bp", i)] = res["requests"]


@pytest.mark.parametrize("name", ["caches", "caches_w64"])
def test_three_caches_behind_the_port_match_the_simulator_caches(name, tmp_path):
    exe = build(name)
    print(f"seed {SEED}")
    for i, opts in enumerate([[], ["--dram-latency", "40", "--span", "24"], ["--dram-cap", "16000"]]):
        res = run_json(exe, ["--seed", str(SEED + 20 + i), "--random", "40000", *opts], tmp_path, f"{name}{i}")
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
