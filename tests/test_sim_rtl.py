"""The simulator's IU timing against the RTL IU (rtl/iu.sv, H3's Verilator harness): the same
back-to-back request stream (tests with a cull every 7th request) is accepted on the same
cycles (one every Fold cycles) and every result is valid on the same cycle (acceptance +
latency; the pipeline never stalls), for Fold 1 and Fold 2."""
from __future__ import annotations

import re
import shutil
import subprocess

import pytest

from trisect import sim

pytestmark = pytest.mark.skipif(shutil.which("verilator") is None,
                                reason="verilator not on PATH: the RTL IU cannot be built")


@pytest.mark.parametrize("fold", [1, 2])
def test_iu_cycles_match_rtl(fold):
    from trisect import rtl
    from trisect.scene import _core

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
    # Same formula as the RTL package's view of the configuration.
    assert timing["latency"] == rtl.iu_latency(fold)
