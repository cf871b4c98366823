"""The memory wrapper (rtl/trisect_sram.sv) and the cache (rtl/trisect_cache.sv) in Verilator
against their C++ models (docs/storage.md): every harness built through
trisect.hw.verilator.build, run, and judged by its JSON result (schema trisect.cosim/1).
Seeds: TRISECT_RTL_SEED (default 1), printed with every run."""
from __future__ import annotations

import pytest
from harness_util import QUIET, SEED, needs_verilator, run_json, suite_builds

from trisect.hw import blocks, sram

pytestmark = needs_verilator

SRAM_GEOMETRIES = blocks.SRAM_GEOMETRIES


def build_sram(words, width, ports, mask):
    return blocks.build_sram(words, width, ports, mask, **QUIET)


@pytest.mark.parametrize("geo", SRAM_GEOMETRIES, ids=[f"{w}x{b}_p{p}_m{m}" for w, b, p, m in SRAM_GEOMETRIES])
def test_sram_behavioural_and_macros_match_the_model(geo, tmp_path):
    exe = build_sram(*geo)
    print(f"seed {SEED}")
    res = run_json(exe, ["--seed", str(SEED), "--random", str(blocks.SRAM_CYCLES)], tmp_path, "sram")
    assert res["mismatches"] == 0 and res["pass"], res["first_mismatch"]
    ops = res["ops"]
    assert ops["read_a"]["vectors"] > 10_000 and ops["write"]["vectors"] > 10_000
    if geo[2] == 2:
        assert ops["read_b"]["vectors"] > 10_000 and ops["read_b"]["read_during_write"] > 1_000


def test_sram_harness_catches_a_wrong_read_during_write_rule(tmp_path):
    exe = build_sram(1200, 72, 2, 1)
    res = run_json(exe, ["--seed", str(SEED), "--random", "20000", "--bug"], tmp_path, "sram_bug")
    assert not res["pass"] and res["ops"]["read_b"]["mismatches"] > 0


def test_sram_tiling_and_macro_table():
    m = sram.macros()
    assert (m["sky130_sram_2kbyte_1rw1r_32x512_8"].width_um, m["sky130_sram_2kbyte_1rw1r_32x512_8"].height_um) == (683.1, 416.54)
    assert (m["sky130_sram_2kbyte_1rw_32x512_8"].width_um, m["sky130_sram_2kbyte_1rw_32x512_8"].height_um) == (483.86, 326.1)
    t = sram.tiling(1200, 72, 2)
    assert (t.macro.name, t.across, t.down) == ("sky130_sram_2kbyte_1rw1r_32x512_8", 3, 3)
    assert t.area_um2 == pytest.approx(9 * 683.1 * 416.54)
    t = sram.tiling(64, 512, 1)
    assert (t.macro.name, t.across, t.down) == ("sky130_sram_1kbyte_1rw_32x256_8", 16, 1)
    assert sram.tiling(512, 32, 1).count == 1 and sram.tiling(513, 33, 1).count == 4
    # arrays up to storage.flop_max_bits stay flip-flops (no macros), larger ones are tiled
    limit = sram.CONFIG["storage"]["flop_max_bits"]
    assert sram.in_flops(limit // 32, 32) and not sram.in_flops(limit // 32 + 1, 32)
    assert sram.macro_count(limit // 32, 32, 2) == {}
    assert sram.macro_count(1200, 72, 2) == {"sky130_sram_2kbyte_1rw1r_32x512_8": 9}
    assert sram.in_flops(2, 1, flop_max_bits=2) and not sram.in_flops(2, 2, flop_max_bits=3)


# ---- cache ----------------------------------------------------------------------------------
CACHES = blocks.cache_geometries()


def build_cache(name):
    return blocks.build_cache(name, **QUIET)


@pytest.mark.parametrize("name", suite_builds(CACHES, ["node", "vertex", "s_lru", "s_rand", "tiny_node", "dm_fifo"]))
def test_cache_is_cycle_exact_with_the_simulator(name, tmp_path):
    exe = build_cache(name)
    print(f"seed {SEED}")
    total, seen = 0, {}
    for i, opts in enumerate(CACHES[name][2]):
        res = run_json(exe, ["--seed", str(SEED + i), "--random", str(blocks.CACHE_ACCESSES), *opts], tmp_path, f"{name}{i}")
        assert res["mismatches"] == 0 and res["pass"], res["first_mismatch"]
        c = res["counters"]
        assert all(v["model"] == v["rtl"] for v in c.values()), c
        assert res["fills_checked"] == res["accesses"] == 60000
        total += res["accesses"]
        for k, v in c.items():
            seen[k] = seen.get(k, 0) + v["model"]
    assert total >= 100_000
    # the runs together reach every outcome
    assert all(seen[k] > 0 for k in ("hits", "misses", "merged", "fill_conflicts", "mshr_stalls")), seen


def test_cache_table_has_direct_mapped_and_one_set_geometries():
    """The named configuration tiny-caches (direct mapped) is in the table as its toml says,
    and direct-mapped builds cover every replacement policy (the policy then has no choice,
    but each value must build and keep the model's LCG in step), plus one-set and one-row-per-bank
    corners."""
    named = blocks.named_caches("tiny-caches")
    assert all(v["Ways"] == 1 for v in named.values()), named
    params = [p for p, _, _ in CACHES.values()]
    assert all(v in params for v in named.values()), (named, params)
    assert {p["Replacement"] for p in params if p["Ways"] == 1} == {0, 1, 2}
    sets = {p["SizeBytes"] // (p["LineBytes"] * p["Ways"]) for p in params}
    assert 1 in sets
    assert any(p["SizeBytes"] // (p["LineBytes"] * p["Ways"]) == p["Banks"] > 1 and p["Ways"] == 1 for p in params)


@pytest.mark.parametrize("geo,message", [
    (dict(LineBytes=32, SizeBytes=256, Ways=4, Banks=4), "must not exceed the sets"),
    (dict(LineBytes=32, SizeBytes=256, Ways=1, MemWidth=512), "whole number of MemWidth"),
    (dict(LineBytes=64, SizeBytes=256, Ways=8), "at least one set"),
    (dict(Ways=3), "powers of two"),
    (dict(Replacement=3), "0 lru, 1 fifo, 2 random"),
])
def test_cache_refuses_an_unsupported_geometry_at_elaboration(geo, message):
    from trisect.hw import lint

    res = lint.lint("cache_refuse", "trisect_cache", geo)
    assert not res.clean and "USERERROR" in res.output and message in res.output, res.output[-2000:]


def test_cache_direct_mapped_corners_lint_clean():
    from trisect.hw import lint

    for name in ("tiny_node", "dm_rand", "one_line"):
        p, memw, _ = CACHES[name]
        res = lint.lint(f"cache_{name}", "trisect_cache", dict(p, MemWidth=memw))
        assert res.clean, res.output[-2000:]


def test_cache_harness_catches_a_timing_bug(tmp_path):
    """The model with hit latency + 1 must disagree with the RTL."""
    exe = build_cache("vertex")
    res = run_json(exe, ["--seed", str(SEED), "--random", "5000", "--bug"], tmp_path, "cache_bug")
    assert not res["pass"] and res["mismatches"] > 0


def test_area_model_per_bit_is_the_macro_table():
    """The simulator's SRAM area per bit is its macro's LEF area over its bits (one table)."""
    from trisect._config import CONFIG
    from trisect.sim import area

    table = sram.macros()
    for key, name in (("sram_um2_per_bit", area.CACHE_MACRO), ("sram_2p_um2_per_bit", area.STATE_MACRO)):
        m = table[name]
        assert CONFIG["sim"][key] == round(m.area_um2 / (m.words * m.width), 2), (key, name)
