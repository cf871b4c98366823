"""The simulator's IU against the RTL IU (rtl/iu.sv), cycle for cycle.

1. H3's co-simulation harness, back to back (tests with a cull every 7th request): the RTL
   accepts exactly one request every Fold cycles with a constant latency; both equal the
   simulator's timing (`_core.sim_timing`).
2. A timed request stream with random gaps and a mix of tests and culls, fed to the RTL
   (a small Verilator driver, below) and to the simulator's IntersectionUnit
   (`_core.sim_iu_schedule`): every request is accepted on the same cycle and every result
   is valid on the same cycle. Fold 1 and Fold 2. Seeds are printed.
"""
from __future__ import annotations

import random
import re
import shutil
import subprocess

import pytest

from trisect import sim

pytestmark = pytest.mark.skipif(shutil.which("verilator") is None,
                                reason="verilator not on PATH: the RTL IU cannot be built")

# Drives rtl/iu.sv with a timed stream read from stdin ("offer_cycle is_cull" per line): a
# request is offered (in_valid_i) from its cycle on until accepted; out_ready_i stays high.
# Prints "acc C" when a request is accepted in cycle C and "out C" when out_valid_o is high in
# cycle C (cycles counted from the first one after reset).
DRIVER = r"""
#include <cstdio>
#include <utility>
#include <vector>
#include "Viu.h"
#include "verilated.h"
int main(int argc, char** argv) {
  Verilated::commandArgs(argc, argv);
  std::vector<std::pair<unsigned long, int>> reqs;
  unsigned long c;
  int k;
  while (std::scanf("%lu %d", &c, &k) == 2) reqs.push_back({c, k});
  Viu top;
  top.out_ready_i = 1;
  top.in_valid_i = 0;
  top.rst_ni = 0;
  for (int i = 0; i < 4; ++i) {
    top.clk_i = 0; top.eval();
    top.clk_i = 1; top.eval();
  }
  top.rst_ni = 1;
  std::size_t next = 0, outs = 0;
  for (unsigned long cycle = 0; outs < reqs.size() && cycle < 10000000ul; ++cycle) {
    top.clk_i = 0;
    const bool offer = next < reqs.size() && reqs[next].first <= cycle;
    top.in_valid_i = offer;
    top.in_cull_i = offer ? reqs[next].second : 0;
    top.in_tag_i = next & ((1u << IU_TAG_BITS) - 1);
    top.eval();
    if (top.out_valid_o) { std::printf("out %lu\n", cycle); ++outs; }
    if (offer && top.in_ready_o) { std::printf("acc %lu\n", cycle); ++next; }
    top.clk_i = 1;
    top.eval();
  }
  top.final();
  return outs == reqs.size() ? 0 : 1;
}
"""


def _core():
    from trisect.scene import _core as c

    return c()


@pytest.mark.parametrize("fold", [1, 2])
def test_iu_back_to_back_matches_rtl(fold):
    from trisect import rtl

    cfg = sim.load_config(None, [("iu", "fold", fold), ("iu", "cull", True)])
    timing = _core().sim_timing(sim.core_dict(cfg))
    exe = rtl.build_iu(fold, 1, log=lambda *a: None)
    p = subprocess.run([str(exe), "--seed", "5", "--perf", "300"], capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stdout + p.stderr
    lat = re.search(r"latency: (\d+) cycles from acceptance to out_valid_o", p.stdout)
    thr = re.search(r"([\d.]+) cycles per accepted request \(Fold (\d)\): (.*)", p.stdout)
    assert lat and thr, p.stdout
    assert thr.group(3).strip() == "exactly one every Fold cycles"
    assert float(thr.group(1)) == timing["test_occupancy"] == timing["cull_occupancy"] == fold
    assert int(lat.group(1)) == timing["latency"] == timing["cull_latency"]
    assert timing["latency"] == rtl.iu_latency(fold)


@pytest.mark.parametrize("fold", [1, 2])
def test_iu_timed_stream_same_cycles_as_rtl(fold):
    from trisect import rtl

    root = rtl.repo_root()
    src = root / "build" / "h5-sim-rtl" / "iu_timed_driver.cpp"
    src.parent.mkdir(parents=True, exist_ok=True)
    if not src.exists() or src.read_text() != DRIVER:
        src.write_text(DRIVER)
    exe = rtl._build(f"h5_iu_timed_f{fold}", "iu", rtl.rtl_sources(root), [src],
                     [f"IU_TAG_BITS={sim.CONFIG['iu']['tag_bits']}"], rtl._gparams(fold, 1), log=lambda *a: None)
    seed = 4242 + fold
    print(f"seed {seed}")
    rng = random.Random(seed)
    reqs, t = [], 0
    for _ in range(400):
        t += rng.choice([0, 0, 0, 1, 1, 2, 3, 7, 25])  # bursts (back-pressure by Fold) and gaps
        reqs.append((t, rng.random() < 0.2))
    p = subprocess.run([str(exe)], input="".join(f"{c} {int(k)}\n" for c, k in reqs),
                       capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stdout[-2000:] + p.stderr[-2000:]
    acc = [int(x) for x in re.findall(r"^acc (\d+)$", p.stdout, re.M)]
    out = [int(x) for x in re.findall(r"^out (\d+)$", p.stdout, re.M)]
    cfg = sim.load_config(None, [("iu", "fold", fold), ("iu", "cull", True)])
    model = _core().sim_iu_schedule(sim.core_dict(cfg), reqs)
    assert len(acc) == len(out) == len(model) == len(reqs)
    bad = [(i, a, o, m) for i, (a, o, m) in enumerate(zip(acc, out, model)) if (a, o) != tuple(m)]
    assert not bad, f"first differences (request, rtl accept, rtl out, sim (accept, out)): {bad[:5]}"
