"""The memory wrapper (rtl/trisect_sram.sv) and the cache (rtl/trisect_cache.sv) in Verilator
against their C++ models (docs/storage.md): every harness built through
trisect.hw.verilator.build, run, and judged by its JSON result (schema trisect.cosim/1).
Seeds: TRISECT_RTL_SEED (default 1), printed with every run."""
from __future__ import annotations

import pytest
from harness_util import QUIET, SEED, needs_verilator, run_json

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


# ---- cache ----------------------------------------------------------------------------------
CACHES = blocks.cache_geometries()


def build_cache(name):
    return blocks.build_cache(name, **QUIET)


@pytest.mark.parametrize("name", list(CACHES))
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
