"""The leaf fetch and triangle buffer (rtl/trisect_leaf_fetch.sv) between an index and a vertex
trisect_cache behind trisect_mem_port, against its cycle model cpp/sim/leaf_ref.hpp on two
trisect::sim::Cache (docs/storage.md "Leaf fetch and triangle buffer"): every cache request and
outcome, every leaf-ready cycle, every triangle read back bit for bit, the caches' counters.
The runs are trisect.hw.leaf.RUNS scaled down (the full table is `trisect rtl blocks`).
Seeds: TRISECT_RTL_SEED (default 1), printed with every run."""
from __future__ import annotations

import subprocess

import harness_util
import pytest
from harness_util import SEED, needs_verilator

from trisect.hw import leaf

pytestmark = needs_verilator

SCALE = 0.02


def build(name):
    return leaf.build_leaf(name, **harness_util.QUIET)


def run_json(exe, args, tmp_path, tag):
    return harness_util.run_json(exe, args, tmp_path, tag, harness="leaf_cosim")


def assert_clean(res, slots):
    assert res["mismatches"] == 0 and res["protocol_errors"] == 0 and res["pass"], res["first_mismatch"]
    assert all(v["model"] == v["rtl"] for v in res["counters"].values()), res["counters"]
    assert res["triangles_checked"] >= res["options"]["random"] > 0
    c = res["counters"]
    # the stimulus reaches hits, misses, merges and bank conflicts of the vertex cache (a merge
    # needs two leaves in flight: a leaf's own list has each line once)
    for k in ("hits", "misses", "bank_conflicts", *(["merged"] if slots > 1 else [])):
        assert c[f"vertex.{k}"]["rtl"] > 0, (k, c)


@pytest.mark.parametrize("i", [i for i, r in enumerate(leaf.RUNS)
                               if r[0] in harness_util.suite_builds(dict.fromkeys(r[0] for r in leaf.RUNS), ["cfg", "m15"])])
def test_leaf_fetch_matches_its_cycle_model(i, tmp_path):
    name, opts, tris = leaf.RUNS[i]
    exe = build(name)
    n = max(2000, int(tris * SCALE))
    if "--reset-every" in opts:  # the shorter run still resets several times
        opts = [*opts[:opts.index("--reset-every")], "--reset-every", "3000", *opts[opts.index("--reset-every") + 2:]]
    print(f"seed {SEED + i}")
    res = run_json(exe, ["--seed", str(SEED + i), "--random", str(n), *opts], tmp_path, f"{name}{i}")
    assert_clean(res, leaf.builds()[name]["slots"])
    if "--reset-every" in opts:
        assert res["resets"] > 0, res
    if "--bad-ppm" in opts:
        assert res["leaves_bad_index"] > 0, res  # an index outside the vertex array ends its leaf


def test_model_bug_is_caught(tmp_path):
    """The reference without the vertex list's dedup must fail (requests and timing differ). On
    the 8-slot build: with one slot the first difference is a leaf request the harness, driven
    by the reference, then withdraws, and the RTL's handshake assertion stops the run."""
    exe = build("m15")
    res = run_json(exe, ["--seed", str(SEED), "--random", "3000", "--bug"], tmp_path, "bug")
    assert not res["pass"] and res["ops"]["request"]["mismatches"] > 0, res


def test_bad_options_are_rejected():
    exe = build("cfg")
    for bad in (["--concurrency", "0"], ["--concurrency", "9"], ["--gap-pct", "100"], ["--vertices", "1"],
                ["--no-such-flag"]):
        p = subprocess.run([str(exe), *bad], capture_output=True, text=True, timeout=60, check=False)
        assert p.returncode == 2, (bad, p.stdout, p.stderr)
