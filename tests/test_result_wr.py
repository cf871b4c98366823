"""The result writer (rtl/trisect_result_wr.sv) as writer 1 of trisect_mem_port in Verilator,
behind a C++ AXI4 slave, against the cycle models of cpp/sim/result_ref.hpp
(docs/memory.md "Result writer"). The runs are trisect.hw.blocks.RESULT_RUNS at a fifth of
their records (the `trisect rtl blocks` table runs them whole). Every harness is built through
trisect.hw.verilator.build and judged by its JSON result (schema trisect.cosim/1). Seeds:
TRISECT_RTL_SEED (default 1), printed with every run."""
from __future__ import annotations

import shutil
import subprocess

import harness_util
import pytest
from harness_util import ROOT, SEED, needs_verilator

from trisect.hw import blocks

pytestmark = needs_verilator
SCALE = 5


def build(name):
    return blocks.build_result(name, **harness_util.QUIET)


def run_json(exe, args, tmp_path, tag):
    return harness_util.run_json(exe, args, tmp_path, tag, harness="result_cosim")


def assert_clean(res):
    assert res["mismatches"] == 0 and res["protocol_errors"] == 0 and res["pass"], res["first_mismatch"]
    assert res["vectors"] == res["records"] > 0 and res["frames"] > 0
    assert res["misaligned_frames"] > 0 and res["ops"]["image"]["vectors"] > 0
    assert res["ops"]["counters"]["vectors"] >= 4 * res["frames"]
    assert res["ops"]["cycle"]["vectors"] == res["cycles"]


@pytest.mark.parametrize("k", [k for k, r in enumerate(blocks.RESULT_RUNS)
                               if r[0] in harness_util.suite_builds(blocks.RESULT_BUILDS, ["w256", "w128"])])
def test_result_writer_against_its_models(k, tmp_path):
    """Image byte for byte, every output against WriterRef, and without backpressure every
    rec_ready / wr_done / done_o cycle against ResultPath."""
    name, off, n, opts = blocks.RESULT_RUNS[k]
    print(f"seed {SEED + off}")
    res = run_json(build(name), ["--seed", str(SEED + off), "--random", str(n // SCALE), *opts], tmp_path, f"r{k}")
    assert_clean(res)
    exact = "--backpressure" not in opts and "--spills" not in opts
    assert res["options"]["exact_timing"] == exact
    if exact:
        assert res["ops"]["timing"]["vectors"] == res["cycles"], res["ops"]
    if "--slverr" in opts:
        assert res["error_responses"] > 0 and res["error_clears"] > 0, res
    if "--spills" in opts:
        assert res["spill_bursts"] > 100, res
    if "--disrupt-pct" in opts:
        assert res["resets"] > 0 and res["clears"] > 0, res


def test_throughput_follows_the_documented_rule(tmp_path):
    """Back to back, one record per cycle; with a B latency L > MaxBursts - 2 and no merging
    (random order) one beat per (L + 2) / MaxBursts cycles."""
    exe = build("w256")
    res = run_json(exe, ["--seed", str(SEED), "--random", "20000", "--order", "p4", "--gap-pct", "0"], tmp_path, "fast")
    assert_clean(res)
    assert res["cycles"] / res["records_taken"] < 1.1, res
    res = run_json(exe, ["--seed", str(SEED), "--random", "20000", "--order", "random", "--gap-pct", "0",
                         "--dram-latency", "40"], tmp_path, "slow")
    assert_clean(res)
    per = res["cycles"] / res["records_taken"]
    assert 0.95 * 42 / 8 < per < 1.15 * 42 / 8, per


def test_harness_catches_a_wrong_timing_model(tmp_path):
    """--bug: ResultPath with one cycle more of B latency: the wr_done cycles must differ."""
    res = run_json(build("w256"), ["--seed", str(SEED), "--random", "5000", "--bug"], tmp_path, "bug")
    assert not res["pass"] and res["ops"]["timing"]["mismatches"] > 0, res["ops"]


@pytest.mark.parametrize("bad", [["--backpressure", "200"], ["--order", "zigzag"], ["--no-such-flag"],
                                 ["--max-width", "0"], ["--seed"]])
def test_harness_rejects_bad_options(bad):
    p = subprocess.run([str(build("w256")), *bad], capture_output=True, text=True, timeout=60, check=False)
    assert p.returncode == 2, (p.stdout, p.stderr)
    assert p.stderr.strip(), "no message"


# A frame of two records (pixels 0 and 1, one beat) at an aligned base, start_i in cycle 0:
# taken in cycles 1 and 2 (merged, the beat full: pushed in 2), command in 3, data in 4, W on
# AXI in 5, B in 5 + L, done_o from 6 + L (docs/memory.md "Result writer", timing).
REF_PROGRAM = r"""
#include <cstdio>
#include "sim/result_ref.hpp"
int main() {
  using namespace trisect::result;
  const unsigned L = 6;
  ResultPath p(Params{}, L);
  long taken[2] = {-1, -1}, bcycle = -1, done = -1;
  unsigned next = 0;
  for (unsigned now = 0; now < 40; ++now) {
    const ResultPath::Out o = p.outputs();
    if (o.wr_done && bcycle < 0) bcycle = now;
    if (o.w.done && done < 0) done = now;
    ResultPath::In in;
    in.start = now == 0;
    in.base = 0x1000;
    in.frame_records = 2;
    in.rec_valid = next < 2;
    in.rec.pixel = next;
    in.rec.prim = 7;
    if (in.rec_valid && o.w.rec_ready) taken[next++] = now;
    p.step(in);
  }
  std::printf("%ld %ld %ld %ld\n", taken[0], taken[1], bcycle, done);
  return !(taken[0] == 1 && taken[1] == 2 && bcycle == 5 + L && done == 6 + L);
}
"""


@pytest.mark.skipif(shutil.which("g++") is None, reason="no g++")
def test_reference_model_is_header_only_and_follows_the_documented_timing(tmp_path):
    """cpp/sim/result_ref.hpp compiles alone (no Verilator: cpp/sim can include it) and
    gives the documented cycles for the smallest frame."""
    src, exe = tmp_path / "ref.cpp", tmp_path / "ref"
    src.write_text(REF_PROGRAM)
    p = subprocess.run(["g++", "-std=c++20", "-Wall", "-Wextra", "-Werror", "-O1", f"-I{ROOT / 'cpp'}",
                        str(src), "-o", str(exe)], capture_output=True, text=True, timeout=120, check=False)
    assert p.returncode == 0, p.stderr
    p = subprocess.run([str(exe)], capture_output=True, text=True, timeout=30, check=False)
    print(p.stdout)
    assert p.returncode == 0, p.stdout
