"""The frustum builder (rtl/trisect_frustum.sv) in Verilator against model::packet_frustum
(every plane bit for bit, the ok flag) and its timing model cpp/sim/frustum_ref.hpp (the
cycles of every packet), docs/rtl.md "Frustum builder"; and its program's generator
(tools/gen_frustum.py). Seeds: TRISECT_RTL_SEED (default 1)."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import harness_util
import pytest
from harness_util import SEED, needs_verilator

from trisect import _frustum
from trisect.hw import frustum

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tools"))
import gen_frustum  # noqa: E402


def build(name):
    return frustum.build_frustum(name, **harness_util.QUIET)


def run_json(exe, args, tmp_path, tag):
    return harness_util.run_json(exe, args, tmp_path, tag, harness="frustum_cosim")


def assert_clean(res, n):
    assert res["pass"] and res["mismatches"] == 0 and res["protocol_errors"] == 0, res["first_mismatch"]
    assert res["packets"] >= n and res["vectors"] == res["packets"]
    ops = res["ops"]
    assert ops["ok"]["vectors"] == res["packets"] and ops["timing"]["vectors"] >= res["packets"]
    assert ops["plane"]["vectors"] == res["with_frustum"]


def test_generated_program_is_current():
    p = subprocess.run([sys.executable, str(ROOT / "tools" / "gen_frustum.py"), "--check"], capture_output=True,
                       text=True, timeout=60, check=False)
    assert p.returncode == 0, p.stdout + p.stderr


def test_program_checks_catch_a_bad_register_reuse(monkeypatch):
    ops = gen_frustum.program()
    assert len(ops) == _frustum.PROGRAM_LENGTH == _frustum.MUL_OPS + _frustum.ADD_OPS
    gen_frustum.check_program(ops)
    # the first plane's normal n0 written over its first product before n0 reads it
    bad = list(ops)
    i = next(k for k, op in enumerate(bad) if op.unit == "sub" and op.check == "not_nan_inf")
    bad[i - 1] = gen_frustum.Op(bad[i - 1].unit, bad[i - 1].a, bad[i - 1].b, bad[i].a)
    with pytest.raises(ValueError, match="read after|overwritten|read before"):
        gen_frustum.check_program(bad)
    with pytest.raises(ValueError, match="an input, the constant"):
        gen_frustum.check_program([gen_frustum.Op("add", 0, 1, gen_frustum.EPS)])


@needs_verilator
@pytest.mark.parametrize("name", ["cfg", "s00"])
def test_every_plane_and_cycle_match_the_references(name, tmp_path):
    print(f"seed {SEED}")
    res = run_json(build(name), ["--seed", str(SEED), "--random", "40000"], tmp_path, name)
    assert_clean(res, 40000)
    kinds = res["packet_kinds"]
    assert kinds["camera"] > 10000 and kinds["raw"] > 5000 and kinds["degenerate"] > 3000, kinds
    # camera packets mostly make a frustum, the degenerate ones never
    assert res["with_frustum"] > kinds["camera"] // 2
    assert res["resets"] > 100 and res["stall_cycles"] > 1000 and res["presented_early"] > 1000


@needs_verilator
def test_harness_catches_a_model_one_cycle_late(tmp_path):
    res = run_json(build("cfg"), ["--seed", str(SEED), "--random", "500", "--bug"], tmp_path, "bug")
    assert not res["pass"] and res["ops"]["timing"]["mismatches"] > 0, res["ops"]


@needs_verilator
def test_harness_rejects_bad_options():
    exe = build("cfg")
    for args in (["--resets", "101"], ["--backpressure", "100"], ["--frobnicate"], ["--seed"]):
        p = subprocess.run([str(exe), *args], capture_output=True, text=True, timeout=60, check=False)
        assert p.returncode == 2, (args, p.stdout, p.stderr)
