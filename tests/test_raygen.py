"""The ray generator (rtl/trisect_raygen.sv) in Verilator against render::primary_ray +
bvh::setup_ray<fp::RefArith> (every ray bit for bit) and its cycle model
cpp/sim/raygen_ref.hpp (every output every cycle), docs/unit.md "Ray generation in
hardware". Two builds (Lanes 3 and Lanes 1) of the table trisect.hw.raygen.RAYGEN_BUILDS,
judged by their JSON results (schema trisect.cosim/1). Seeds: TRISECT_RTL_SEED (default 1)."""
from __future__ import annotations

import subprocess

import harness_util
import pytest
from harness_util import SEED, needs_verilator

from trisect.hw import cosim, raygen

pytestmark = needs_verilator


def build(name):
    return raygen.build_raygen(name, **harness_util.QUIET)


def run_json(exe, args, tmp_path, tag):
    return harness_util.run_json(exe, args, tmp_path, tag, harness="raygen_cosim")


def assert_clean(res, n):
    assert res["pass"] and res["mismatches"] == 0 and res["protocol_errors"] == 0, res["first_mismatch"]
    assert res["rays"] >= n and res["ops"]["ray"]["vectors"] == res["rays"] == res["vectors"]
    assert res["order_checked"] == res["rays"]
    assert res["ops"]["cycle"]["vectors"] == res["cycles"] - 1  # every cycle after the first reset edge


@pytest.mark.parametrize("name", ["l3_pw2", "l1_pw4"])
def test_every_ray_and_cycle_match_the_references(name, tmp_path):
    lanes, pw, tile, _, _ = raygen.RAYGEN_BUILDS[name]
    stages = cosim.configured_stages()[:3]
    print(f"seed {SEED}")
    res = run_json(build(name), ["--seed", str(SEED), "--random", "60000"], tmp_path, name)
    assert_clean(res, 60000)
    # what the stimulus must have covered
    kinds = res["frame_kinds"]
    assert kinds.get("camera", 0) > 10 and kinds.get("raw", 0) > 5 and kinds.get("raw_clamp", 0) > 0, kinds
    assert set(res["ready_modes"]) == {"always", "random", "bursts", "alternate", "fill_first"}, res["ready_modes"]
    assert res["resets"] > 0 and res["restarts_checked"] > 0 and res["spurious_starts"] > 0
    assert res["stall_cycles"] > 1000 and res["credit_full_cycles"] > 100
    for k in ("par_components", "free_components", "nan_components", "inf_components"):
        assert res[k] > 0, k
    # the timing the docs quote
    t = res["timing"]
    assert t["latency"] == raygen.latency(lanes, *stages) and t["beats"] == 3 // lanes
    assert t["first_ray_cycles"]["measured"] == t["first_ray_cycles"]["expected"] == 1 + t["latency"]
    assert t["rays_per_cycle"]["measured"] == pytest.approx(lanes / 3)
    assert res["parameters"]["Depth"] == raygen.default_depth(lanes, *stages)
    assert (res["parameters"]["PacketWidth"], res["parameters"]["Tile"]) == (pw, tile)


def test_unstalled_frames_follow_the_closed_form(tmp_path):
    """Ready held high: every ray of every frame leaves at unstalled_cycle(start, k)."""
    res = run_json(build("l3_pw2"), ["--seed", str(SEED + 1), "--random", "30000", "--backpressure", "0",
                                     "--resets", "0"], tmp_path, "unstalled")
    assert_clean(res, 30000)
    assert list(res["ready_modes"]) == ["always"] and res["stall_cycles"] == 0
    assert res["credit_full_cycles"] == 0 and res["ops"]["timing"]["mismatches"] == 0


def test_harness_catches_a_model_one_cycle_late(tmp_path):
    """--bug: the cycle model's pipeline is one cycle longer; the valid bits must disagree."""
    res = run_json(build("l3_pw2"), ["--seed", str(SEED), "--random", "2000", "--bug"], tmp_path, "bug")
    assert not res["pass"] and res["ops"]["cycle"]["mismatches"] > 0, res["ops"]


def test_harness_rejects_bad_options():
    exe = build("l3_pw2")
    for args in (["--resets", "101"], ["--backpressure", "100"], ["--raw-pct", "200"], ["--frobnicate"],
                 ["--seed"]):
        p = subprocess.run([str(exe), *args], capture_output=True, text=True, timeout=60, check=False)
        assert p.returncode == 2, (args, p.stdout, p.stderr)


def test_blocks_table_covers_the_brief():
    """trisect rtl blocks: Lanes 1 and 3 at packet widths 1, 2, 4 and 8, >= 10^7 rays in all."""
    covered = {raygen.RAYGEN_BUILDS[name][:2] for name, _, _, _ in raygen.RAYGEN_RUNS}
    assert {(lanes, pw) for lanes in (1, 3) for pw in (1, 2, 4, 8)} <= covered
    assert sum(n for _, _, n, _ in raygen.RAYGEN_RUNS) >= 10_000_000
    for name, (lanes, pw, tile, _, _) in raygen.RAYGEN_BUILDS.items():
        assert lanes in (1, 3) and 1 <= pw <= 8 and tile % pw == 0, name
