"""The traversal control around the node step (rtl/trisect_tu_ctrl.sv) in Verilator against its
cycle model cpp/sim/tu_ctrl_ref.hpp (docs/rtl.md "Traversal control"): every output
every cycle, the documented timing, and in the BVH runs the hit records of a packet traversal
driven by the RTL's results against bvh::trace. The builds and the run table are
trisect.hw.tu_ctrl's (the tests run a tenth of the node steps `trisect rtl blocks` runs).
Seeds: TRISECT_RTL_SEED (default 1), printed with every run."""
from __future__ import annotations

import subprocess

import harness_util
import pytest
from harness_util import SEED, needs_verilator

from trisect._config import CONFIG
from trisect.hw import tu_ctrl

pytestmark = needs_verilator

SCALE = 0.1
L = int(CONFIG["traversal"]["latency"])


def build(name):
    return tu_ctrl.build_tu_ctrl(name, **harness_util.QUIET)


def run_json(exe, args, tmp_path, tag):
    return harness_util.run_json(exe, [str(a) for a in args], tmp_path, tag, harness="tu_ctrl_cosim")


def assert_clean(res):
    assert res["mismatches"] == 0 and res["protocol_errors"] == 0 and res["pass"], res["first_mismatch"]
    assert res["bubbles"] == 0 and res["order_errors"] == 0
    # every read compared; the steps of visits a reset dropped have no result
    assert res["node_steps"] <= res["node_steps_model"] <= res["ops"]["step"]["vectors"], res
    if res["resets_done"] == 0:
        assert res["node_steps"] == res["node_steps_model"] == res["ops"]["step"]["vectors"], res
    u = res["units"]["tu_ctrl"]
    assert u["latency"]["measured"] == u["latency"]["expected"] == L + 3
    assert u["first_read"]["measured"] == 1




def test_configured_build_is_the_default():
    assert tu_ctrl.BUILDS["p4"] == (tu_ctrl.configured()["Threads"], tu_ctrl.configured()["P"])


@pytest.mark.parametrize("name", harness_util.suite_builds(tu_ctrl.BUILDS, ["p4", "p16"]))
def test_traversal_control_matches_its_cycle_model(name, tmp_path):
    exe = build(name)
    threads, p = tu_ctrl.BUILDS[name]
    print(f"seed {SEED}, Threads {threads}, P {p}")
    for i, (off, steps, opts) in enumerate(tu_ctrl.RUNS):
        n = int(steps * SCALE)
        res = run_json(exe, ["--seed", SEED + off, "--random", n, *opts], tmp_path, f"{name}_{i}")
        assert_clean(res)
        assert res["parameters"]["P"] == p and res["parameters"]["Threads"] == threads
        assert res["node_steps"] >= (n if res["resets_done"] == 0 else n // 2), res
        cov = res["coverage"]
        assert cov["pops"] > 0 and cov["pushes"] > 0 and cov["near_child_1"] > 0, cov
        if p > 1 and "--bvh" not in opts:
            assert cov["late_leaders"] > 0, cov
        if "--flood" in opts:
            assert res["ready_low_cycles"] > 100 and res["max_visits_in_flight"] == threads, res
            assert res["resets_done"] >= 1
        if "--gap-pct" in opts and opts[opts.index("--gap-pct") + 1] == "0" and "--flood" not in opts:
            assert res["exact_latency_visits"] > res["visits"] // 2, res
        if "--bvh" in opts:
            assert res["rays_checked"] >= 100 and res["record_differences"] == 0, res
            assert res["ops"]["record"]["mismatches"] == 0


@pytest.mark.parametrize("bug", [1, 2])
def test_harness_catches_a_wrong_model(bug, tmp_path):
    """--bug 1: the model's results one cycle late; --bug 2: its ties go to child 1."""
    res = run_json(build("p4"), ["--seed", SEED, "--random", 20000, "--bug", bug], tmp_path, f"bug{bug}")
    assert not res["pass"] and res["ops"]["visit"]["mismatches"] > 0, res["ops"]
    assert res["first_mismatch"]["replay"].endswith(f"--bug {bug}")


@pytest.mark.parametrize("args", [["--stall-pct", "100"], ["--bug", "3"], ["--bvh", "100", "--flood"],
                                  ["--random", "0"], ["--nope"]])
def test_bad_options_are_rejected(args):
    p = subprocess.run([str(build("p4")), *args], capture_output=True, text=True, timeout=60, check=False)
    assert p.returncode == 2 and p.stderr.strip(), (p.returncode, p.stderr)
