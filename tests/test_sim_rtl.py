"""The simulator against the RTL, cycle for cycle.

0. Whole frames (docs/simulator.md "Following the RTL"): small frames through the unit
   rtl/trisect_rtu.sv in Verilator (`trisect rtl frame`'s harness) and through the
   simulator's core at the same DRAM timing (the configuration's sim.clock_mhz) report the
   same frame cycles and the same value of every counter both have (test_frame_*), the
   paper's organisation (frustum culling) included.

The simulator's IU against the RTL IU (rtl/trisect_iu.sv):

1. The IU co-simulation harness (verif/iu), back to back with a cull every 7th request: the
   RTL accepts exactly one request every Fold cycles with a constant latency (its JSON
   result); both equal the simulator's timing (`_core.sim_timing`).
2. A timed request stream with random gaps and a mix of tests and culls, fed to the RTL
   (a small Verilator driver, below) and to the simulator's IntersectionUnit
   (`_core.sim_iu_schedule`): every request is accepted on the same cycle and every result
   is valid on the same cycle. Fold 1 and Fold 2. Seeds are printed.
"""
from __future__ import annotations

import json
import random
import shutil
import subprocess

import numpy as np
import pytest

import harness_util

import trisect
from harness_util import QUIET, ROOT
from trisect import _core
from trisect._config import iu_config_name
from trisect.config import core_dict, load_config, simulator_only
from trisect.hw import cosim, sources, verilator
from trisect.hw import frame as fr
from trisect.render import resolve
from trisect.sim.run import simulate

pytestmark = pytest.mark.skipif(shutil.which("verilator") is None,
                                reason="verilator not on PATH: the RTL IU cannot be built")

# Drives rtl/trisect_iu.sv with a timed stream read from stdin ("offer_cycle is_cull" per
# line): a request is offered (in_valid_i) from its cycle on until accepted; out_ready_i stays
# high. Writes {"accept": [cycles], "out": [cycles]} to argv[1]: the cycles (counted from the
# first one after reset) in which a request was accepted and in which out_valid_o was high.
DRIVER = r"""
#include <cstdio>
#include <string>
#include <utility>
#include <vector>
#include "Vtrisect_iu.h"
#include "trisect_config.hpp"
#include "verilated.h"
static std::string list(const std::vector<unsigned long>& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + std::to_string(v[i]);
  return s + "]";
}
int main(int argc, char** argv) {
  if (argc < 2) return 2;
  std::vector<std::pair<unsigned long, int>> reqs;
  unsigned long c;
  int k;
  while (std::scanf("%lu %d", &c, &k) == 2) reqs.push_back({c, k});
  Vtrisect_iu top;
  top.out_ready_i = 1;
  top.in_valid_i = 0;
  top.rst_ni = 0;
  for (int i = 0; i < 4; ++i) {
    top.clk_i = 0; top.eval();
    top.clk_i = 1; top.eval();
  }
  top.rst_ni = 1;
  std::vector<unsigned long> acc, out;
  std::size_t next = 0;
  for (unsigned long cycle = 0; out.size() < reqs.size() && cycle < 10000000ul; ++cycle) {
    top.clk_i = 0;
    const bool offer = next < reqs.size() && reqs[next].first <= cycle;
    top.in_valid_i = offer;
    top.in_cull_i = offer ? reqs[next].second : 0;
    top.in_tag_i = next % trisect::cfg::kIuTags;
    top.eval();
    if (top.out_valid_o) out.push_back(cycle);
    if (offer && top.in_ready_o) { acc.push_back(cycle); ++next; }
    top.clk_i = 1;
    top.eval();
  }
  top.final();
  std::FILE* f = std::fopen(argv[1], "w");
  if (!f) return 2;
  std::fprintf(f, "{\"accept\": %s, \"out\": %s}\n", list(acc).c_str(), list(out).c_str());
  std::fclose(f);
  return out.size() == reqs.size() ? 0 : 1;
}
"""


def _timing(fold: int) -> dict:
    cfg = load_config(None, [("iu", "fold", fold), ("iu", "cull", True)])
    return _core.sim_timing(core_dict(cfg)), cfg


@pytest.mark.parametrize("fold", [1, 2])
def test_iu_back_to_back_matches_rtl(fold):
    timing, _ = _timing(fold)
    exe = cosim.build_iu(iu_config_name(fold, 1), log=lambda *a: None)
    run = cosim.run_harness(exe, ["--seed", 5, "--perf", 300], f"sim_rtl_perf_fold{fold}",
                            f"fold {fold}", log=lambda *a: None)
    iu = run.result["units"]["iu"]
    assert run.result["pass"] and iu["steady"], run.result
    assert iu["cycles_per_request"]["measured"] == timing["test_occupancy"] \
        == timing["cull_occupancy"] == fold
    assert iu["latency"]["measured"] == timing["latency"] == timing["cull_latency"]
    assert timing["latency"] == cosim.iu_latency(fold)


@pytest.mark.parametrize("fold", [1, 2])
def test_iu_timed_stream_same_cycles_as_rtl(fold, tmp_path):
    src = verilator.build_root() / "sim_rtl" / "iu_timed_driver.cpp"
    src.parent.mkdir(parents=True, exist_ok=True)
    if not src.exists() or src.read_text() != DRIVER:
        src.write_text(DRIVER)
    config = iu_config_name(fold, 1)
    exe = verilator.build(f"{config}_timed", "sim_iu", params={"Fold": fold, "Cull": 1},
                          cpp=[src], log=lambda *a: None)
    seed = 4242 + fold
    print(f"seed {seed}")
    rng = random.Random(seed)
    reqs, t = [], 0
    for _ in range(400):
        t += rng.choice([0, 0, 0, 1, 1, 2, 3, 7, 25])  # bursts (back-pressure by Fold) and gaps
        reqs.append((t, rng.random() < 0.2))
    out_json = tmp_path / "cycles.json"
    p = subprocess.run([str(exe), str(out_json)], input="".join(f"{c} {int(k)}\n" for c, k in reqs),
                       capture_output=True, text=True, timeout=600, check=False)
    assert p.returncode == 0, p.stdout[-2000:] + p.stderr[-2000:]
    cycles = json.loads(out_json.read_text())
    acc, out = cycles["accept"], cycles["out"]
    _, cfg = _timing(fold)
    model = _core.sim_iu_schedule(core_dict(cfg), reqs)
    assert len(acc) == len(out) == len(model) == len(reqs)
    bad = [(i, a, o, m) for i, (a, o, m) in enumerate(zip(acc, out, model)) if (a, o) != tuple(m)]
    assert not bad, ("first differences (request, rtl accept, rtl out, sim (accept, out)): "
                     f"{bad[:5]}")

# ---- whole frames: trisect rtl frame vs trisect sim ----

needs_frame = pytest.mark.skipif(not (ROOT / "rtl" / "trisect_rtu.sv").exists() or "sim_rtu" not in sources.targets(),
                                 reason="the RTL top rtl/trisect_rtu.sv and its core-file target sim_rtu do not exist")


# fold1 and mshr8 (eight MSHRs, 16 fill entries per cache) are other builds of the unit (minutes
# cold each): with TRISECT_FULL_TESTS=1 only.
# paper: the unit with frustum culling (4x4 packets, trisect_frustum, the leader probe).
CASES = [("default", "default", 32, 24), ("office", "default", 32, 24), ("bunny", "default", 32, 16),
         ("default", "paper", 32, 24),
         *([("default", "fold1", 32, 24), ("default", "mshr8", 32, 24)] if harness_util.FULL else [])]


def _frame_run(scene_name: str, config: str | None, w: int, h: int, **kw):
    cfg = load_config(None if config == "default" else config)
    assert not simulator_only(cfg)
    mesh, camera, _ = resolve(scene_name, None)
    params = fr.parameters_for(cfg)
    run = fr.run_frame(trisect.Scene.from_mesh(mesh), camera, w, h, params=params, dram=fr.dram_timing(cfg),
                       exe=fr.build_frame(params, **QUIET), label=f"test_sim_rtl_{scene_name}_{config}", **kw, **QUIET)
    assert run.status == "done" and run.result["pass"], run.result.get("first_mismatch")
    return run, mesh, camera, cfg


def _frame_compare(scene_name: str, config: str | None, w: int, h: int):
    run, mesh, camera, cfg = _frame_run(scene_name, config, w, h)
    return fr.against_simulator(run, simulate(mesh, camera, cfg, w, h)["stats"])


@needs_frame
@pytest.mark.parametrize("scene_name,config,w,h", CASES)
def test_frame_simulator_equals_rtl(scene_name, config, w, h):
    got = _frame_compare(scene_name, config, w, h)
    for k, (r, s) in got.items():
        print(f"{k:28s} rtl {r:>10} sim {s:>10}")
    differ = {k: v for k, v in got.items() if v[0] != v[1]}
    assert not differ, f"{scene_name} {config} {w}x{h}: RTL vs simulator {differ}"
    assert got["TU_STEPS"][0] > 0 and got["IU_TESTS"][0] > 0 and got["cycles"][0] > 1000
    assert (got["IU_CULLS"][0] > 0) == (config == "paper"), got["IU_CULLS"]


@needs_frame
def test_culling_frame_under_memory_jitter_and_reset():
    """The culling unit (plane slots, frustum builder, leader probe, culling queue) under random
    AXI latency and backpressure, and across a reset in the middle of the frame: the records
    never change; the reset restarts from scratch (the same cycles again)."""
    ref, *_ = _frame_run("default", "paper", 32, 24)
    assert ref.result["counters"]["IU_CULLS"] > 0
    for bp, x, seed in ((40, 30, 11), (70, 120, 12)):
        print(f"backpressure {bp} %, extra latency {x}, jitter seed {seed}")
        run, *_ = _frame_run("default", "paper", 32, 24, backpressure=bp, extra_latency=x, jitter_seed=seed)
        assert np.array_equal(run.records, ref.records)
        assert run.result["cycles"] > ref.result["cycles"] and run.result["counters"]["IU_CULLS"] > 0
    for at in (ref.result["cycles"] // 3, 2 * ref.result["cycles"] // 3):
        run, *_ = _frame_run("default", "paper", 32, 24, reset_at=at)
        assert run.result["reset"]["done"] and run.result["reset"]["records_before"] < 32 * 24
        assert np.array_equal(run.records, ref.records)
        assert run.result["cycles"] == ref.result["cycles"]
        assert run.result["counters"] == ref.result["counters"]


@needs_frame
def test_frame_without_scene_bound_never_culls():
    """SCENE_BOUND 0 (its reset value) turns culling off: no culling request, the same pixels."""
    run, *_ = _frame_run("default", "paper", 32, 24, reg_overrides={"SCENE_BOUND": 0})
    assert run.result["counters"]["IU_CULLS"] == 0 and run.result["counters"]["IU_TESTS"] > 0


def test_frame_comparison_is_not_vacuous():
    """Another frame size gives other cycles: equal numbers above are not a constant."""
    cfg = load_config(None)
    mesh, camera, _ = resolve("default", None)
    a = simulate(mesh, camera, cfg, 32, 24)["stats"]["cycles"]
    b = simulate(mesh, camera, cfg, 32, 16)["stats"]["cycles"]
    assert a != b
