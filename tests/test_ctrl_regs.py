"""The control register map (config/registers.toml) and its AXI4-Lite slave
(rtl/trisect_ctrl_regs.sv): the generator and its views, the docs table, lint, and the
co-simulation against the harness's reference model (verif/ctrl/ctrl_cosim.cpp), which must
also fail when a bug is injected into the model or the master breaks the AXI rules.

The harness build is cached in build/rtl/ctrl_cosim/ (first build ~15 s)."""
from __future__ import annotations

import re
import shutil
import subprocess
import sys
import time
import tomllib

import pytest
from harness_util import QUIET, ROOT, SEED, needs_verilator

from trisect import _regs
from trisect.hw import ctrl, lint, sources

sys.path.insert(0, str(ROOT / "tools"))
import gen_registers  # noqa: E402

TOML = (ROOT / "config" / "registers.toml").read_text()
TRANSACTIONS = 300_000

# ---- the generator and its views ----------------------------------------------------------

def test_generated_register_files_are_current():
    res = subprocess.run([sys.executable, str(ROOT / "tools" / "gen_registers.py"), "--check"],
                         capture_output=True, text=True)
    assert res.returncode == 0, res.stdout + res.stderr


def test_docs_table_is_current_and_prose_kept():
    doc = (ROOT / "docs" / "registers.md").read_text()
    m = gen_registers.load(TOML)
    table = gen_registers.gen_doc_table(m)
    assert table in doc
    # the prose on both sides of the markers survives regeneration
    edited = doc.replace("## Access rules", "## Access rules\n\nA line of prose.")
    out = gen_registers.render_doc(m, edited)
    assert "A line of prose." in out and table in out


def test_check_mode_sees_a_change():
    """A changed map changes every generated view, so --check (which compares them with the
    files) fails on a stale file."""
    changed = TOML.replace("base = 0x100", "base = 0x200")
    new = gen_registers.render_all(changed)
    for path, text in new.items():
        assert path.read_text() != text, path


@pytest.mark.parametrize("edit,message", [
    (("offset = 0x00C", "offset = 0x008"), "also CTRL's"),
    (("offset = 0x00C", "offset = 0x00D"), "not word-aligned"),
    (("base = 0x040", "base = 0x0F0"), "also"),
    (("lsb = 2\nwidth = 1\naccess = \"rw\"", "lsb = 1\nwidth = 1\naccess = \"rw\""), "overlapping"),
    (("align = 16", "align = 12"), "power of two"),
    (("align = \"bvh.node_bytes\"", "align = \"bvh.no_such_key\""), "no such key"),
    (("value = 5", "value = 7"), "numbered"),
])
def test_generator_rejects_a_malformed_map(edit, message):
    assert edit[0] in TOML, edit
    with pytest.raises(gen_registers.RegisterFileError, match=message):
        gen_registers.load(TOML.replace(*edit, 1))


def test_python_view_matches_the_file():
    raw = tomllib.loads(TOML)
    for r in raw["register"]:
        assert _regs.OFFSETS[r["name"]] == r["offset"]
        assert list(_regs.REGISTERS[r["name"]]["fields"]) == [f["name"] for f in r["field"]]
    offsets = [w[0] for w in _regs.WORDS]
    assert offsets == sorted(set(offsets)) and all(o % 4 == 0 and o < 1 << _regs.ADDR_BITS for o in offsets)
    cfg = raw["config"]["register"]
    assert list(_regs.CONFIG) == [c["name"] for c in cfg]
    assert _regs.CONFIG[cfg[0]["name"]]["offsets"][0] == raw["config"]["base"]
    words = sum(2 if c["width"] == 64 else 1 for c in cfg)
    assert _regs.OFFSETS[cfg[-1]["name"]] == raw["config"]["base"] + 4 * (words - 1)
    assert _regs.CONFIG["NODE_BASE"]["align"] == 64  # bvh.node_bytes
    assert [c["name"] for c in raw["counters"]["counter"]] == list(_regs.COUNTERS)
    assert _regs.ERROR_CODES["NONE"]["value"] == 0


def test_sv_and_cpp_views_agree():
    """The SV package and the C++ header are generated from the same map: offsets of the
    singles, the counter and configuration bases, the cfg_t width."""
    sv = (ROOT / "generated" / "trisect_regs_pkg.sv").read_text()
    hpp = (ROOT / "generated" / "trisect_regs.hpp").read_text()
    for name, r in _regs.REGISTERS.items():
        camel = "".join(p.capitalize() for p in name.lower().split("_"))
        assert re.search(rf"Addr{camel} = 12'h{r['offset']:03x};", sv), name
        assert re.search(rf"k{camel} = 0x{r['offset']:03x};", hpp), name
    width = sum(c["width"] for c in _regs.CONFIG.values())
    assert f"kCfgBits = {width};" in hpp
    assert len(re.findall(r"^    logic \[\d+:0\] \w+;", sv, re.MULTILINE)) == len(_regs.CONFIG)


def test_counter_stats_are_simulator_keys():
    """Each counter's `stat` is a key of the cycle simulator's statistics."""
    from trisect import manifest
    from trisect.config import load_config
    from trisect.sim.run import simulate

    entry = manifest.get_scene("default")
    stats = simulate(entry.load(), entry.camera(), load_config(), 16, 12)["stats"]
    named = [c["stat"] for c in _regs.COUNTERS.values() if c["stat"]]
    assert named and all(k in stats for k in named), sorted(set(named) - set(stats))


# ---- lint and co-simulation ---------------------------------------------------------------

@needs_verilator
def test_lint_clean():
    assert "trisect_ctrl_regs" in sources.toplevels("lint")
    r = lint.lint("trisect_ctrl_regs", "trisect_ctrl_regs", {})
    assert r.clean, f"verilator -Wall warnings:\n{r.output}"


@pytest.fixture(scope="module")
def harness():
    if shutil.which("verilator") is None:
        pytest.skip("verilator not installed (apt-get install verilator)")
    return ctrl.build_ctrl(**QUIET)


def test_cosim_random_transactions(harness):
    print(f"ctrl_cosim seed {SEED}, {TRANSACTIONS} transactions")
    t0 = time.perf_counter()
    run = ctrl.run_ctrl(harness, SEED, TRANSACTIONS, **QUIET)
    secs = time.perf_counter() - t0
    r = run.result
    print(f"  {r['vectors']} transactions, {r['cycles']} cycles, {r['mismatches']} mismatches, {secs:.1f} s")
    assert run.exit_code == 0 and r["pass"], r["first_mismatch"]
    assert r["mismatches"] == 0 and r["protocol_errors"] == 0
    assert r["vectors"] >= TRANSACTIONS >= 100_000
    assert all(op["mismatches"] == 0 for op in r["ops"].values())
    assert r["ops"]["cycle"]["vectors"] == r["cycles"] and r["ops"]["reset"]["vectors"] == 5
    unit = r["units"]["ctrl_regs"]
    assert unit["latency"]["measured"] == unit["latency"]["expected"] == 2
    assert unit["read_latency"]["measured"] == unit["read_latency"]["expected"] == 1
    # the stimulus reached what it is for
    for key in ("slverr_writes", "slverr_reads", "config_locked", "starts", "start_refused", "start_ignored",
                "soft_resets", "frames_done", "frames_error", "aw_waits", "w_waits", "ar_waits",
                "preloads", "hi_carry_pairs", "w1c_meets_event", "lo_read_meets_clear", "resets"):
        assert r[key] > 0, key
    assert secs < 60


@pytest.mark.parametrize("bug", ctrl.INJECTABLE_BUGS)
def test_injected_model_bug_fails(harness, bug):
    """A model that breaks one rule (strobes, the HI latch, W1C, SLVERR for read-only words)
    disagrees with the RTL: the run fails, says where, and the replay command reproduces it."""
    run = ctrl.run_ctrl(harness, SEED, 20_000, inject_bug=bug, **QUIET)
    r = run.result
    print(f"  inject {bug}: {r['mismatches']} mismatches, first: {r['first_mismatch']['detail'][:100]}")
    assert run.exit_code == 1 and not r["pass"] and r["mismatches"] > 0
    assert f"--inject-bug {bug}" in r["first_mismatch"]["replay"]
    replay = r["first_mismatch"]["replay"].split()
    p = subprocess.run(replay, capture_output=True, text=True, timeout=60)
    assert p.returncode == 1 and r["first_mismatch"]["detail"] in p.stdout


def test_protocol_violation_stops_the_run(harness):
    """The master drops AWVALID before AWREADY once: the RTL's handshake assertion stops the
    simulation."""
    p = subprocess.run([str(harness), "--seed", str(SEED), "--random", "5000", "--violate-protocol"],
                       capture_output=True, text=True, timeout=60)
    out = p.stdout + p.stderr
    assert p.returncode != 0 and "AWVALID dropped or AW payload changed before AWREADY" in out, out[-2000:]
