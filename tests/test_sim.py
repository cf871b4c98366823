"""Cycle-level simulator front end (trisect.sim): per-ray results bit-identical to the
functional renderer (built-in default scene always; bunny and office from ../shared/data when
present), metrics, the clock and areas from the synthesis results of exactly the simulated
configuration, the run budget, Ctrl-C, and the `trisect sim` / `trisect sweep` CLI."""
from __future__ import annotations

import json
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from trisect import manifest
from trisect.bench import paper
from trisect.cli import main
from trisect.config import load_config, parse_set, simulator_only
from trisect.errors import EXIT_INTERRUPTED, EXIT_OK, EXIT_USAGE
from trisect.hw import results, sources
from trisect.hw.synth.designs import RTU_TOP as RTU_DESIGN, normalize_params, rtu_config_params, target_for
from trisect.meshgen import terrain_camera, terrain_mesh
from trisect.scene import Scene
from trisect.sim.area import sram_bits
from trisect.sim.budget import Budget, BudgetExceeded, estimate, workload
from trisect.sim.evaluate import evaluate, prepare
from trisect.sim.hardware import (
    IU_DESIGN,
    LIB,
    TU_DESIGN,
    hardware,
    iu_params,
    tu_params,
)
from trisect.sim.metrics import metrics
from trisect.sim.run import simulate

TRISECT = [sys.executable, "-m", "trisect"]


def _same(frame, r, label: str) -> None:
    shape = frame.hit.shape
    hit = np.asarray(r["hit"], dtype=bool).reshape(shape)
    assert hit.sum() > 0, f"{label}: nothing hit"
    diff = hit != frame.hit
    for k in ("t", "u", "v"):
        a = np.asarray(r[k], dtype=np.float32).reshape(shape).view(np.uint32)
        b = np.asarray(getattr(frame, k), dtype=np.float32).view(np.uint32)
        diff |= frame.hit & (a != b)
    diff |= np.asarray(r["triangle_id"]).reshape(shape) != frame.triangle_id
    n = int(diff.sum())
    assert n == 0, f"{label}: {n} of {diff.size} pixels differ from the functional renderer"


def _cfg(sets: list[str], clock_mhz: float = 100.0) -> dict:
    cfg = load_config(None, parse_set(sets))
    cfg["sim"]["clock_mhz"] = clock_mhz
    return cfg


def _check_scene(name: str, width: int, height: int, variants: list[list[str]]) -> None:
    entry = manifest.get_scene(name)
    mesh = entry.load()
    cam = entry.camera()
    frame = Scene.from_mesh(mesh).render(cam, width, height)
    for sets in variants:
        r = simulate(mesh, cam, _cfg(sets), width, height)
        _same(frame, r, f"{name} {sets or 'default config'}")
        if "sim.cull_min_rays=9" in sets:
            assert r["stats"]["iu.culls"] > 0, "culling never ran"
        assert r["stats"]["raygen.rays"] == width * height
        assert r["stats"]["result.hits"] == int(frame.hit.sum())


def test_default_scene_bit_identical():
    # The generated scene needs no files: always runs.
    # culling on the unit engine (the RTL's leader probe) and, with two TUs, on the exploration
    # engine (leader-first)
    _check_scene("default", 160, 120, [[], ["sim.packet_width=4", "sim.cull_min_rays=9", "sim.threads=8"],
                                       ["sim.packet_width=4", "sim.cull_min_rays=9", "sim.traversal_units=2"],
                                       ["sim.packet_width=1", "sim.stack_entries=2", "sim.traversal_units=2"],
                                       ["iu.fold=1", "sim.units=4", "cache.vertex.replacement=random"],
                                       ["sim.leaf_overlap=true", "sim.stack_entries=1"]])


@pytest.mark.parametrize("name", ["bunny", "office"])
def test_manifest_scene_bit_identical(name):
    entry = manifest.get_scene(name)
    if not entry.path.exists():
        pytest.skip(f"{entry.path} not found: the meshes live in ../shared/data/meshes beside the checkout")
    _check_scene(name, 512, 384, [[], ["sim.packet_width=4", "sim.threads=6", "sim.cull_min_rays=9"],
                                  ["sim.leaf_overlap=true", "sim.packet_width=1", "sim.threads=16"]])


def test_metrics_are_consistent():
    entry = manifest.get_scene("default")
    mesh, cam = entry.load(), entry.camera()
    cfg = _cfg([])
    r = simulate(mesh, cam, cfg, 96, 64)
    m = metrics(r, cfg, 100.0, 96, 64)
    s = r["stats"]
    assert m["fps"] == pytest.approx(100e6 / s["cycles"])
    assert 0 < m["utilization"]["traversal"] <= 1 and 0 < m["utilization"]["intersection"] <= 1
    fills = sum(s[f"{c}_cache.fill_bytes"] for c in ("node", "index", "vertex"))
    if "dram.read_bytes" in s:  # the unit engine (docs/simulator.md "Following the RTL")
        # reads: cache fills + stack refill bursts; writes: 16-byte records + spills
        assert s["dram.bytes"] == s["dram.read_bytes"] + s["dram.write_bytes"]
        assert s["dram.read_bytes"] >= fills and s["dram.write_bytes"] >= 16 * 96 * 64
    else:
        assert s["dram.bytes"] == fills + s["sched.stack_bytes"]
    for c in ("node", "index", "vertex"):
        assert s[f"{c}_cache.accesses"] == s[f"{c}_cache.hits"] + s[f"{c}_cache.misses"] + s[f"{c}_cache.merged"]
    with pytest.raises(ValueError, match="simulated at"):
        metrics(r, cfg, 150.0, 96, 64)
    # Single rays follow the renderer's exact path: every TU step is one of its node steps,
    # every IU test one of its ray-triangle tests.
    s = simulate(mesh, cam, _cfg(["sim.packet_width=1"]), 96, 64)["stats"]
    frame = Scene.from_mesh(mesh).render(cam, 96, 64)
    assert s["tu.steps"] == frame.stats["node_steps"]
    assert s["iu.tests"] == frame.stats["tri_tests"]


def test_bandwidth_bound_frame_respects_the_cap():
    # A bus of 0.05 GB/s at 100 MHz = 0.5 B/cycle: the frame is memory bound; the bytes moved
    # never exceed cycles x cap, and the bus is then almost always busy.
    entry = manifest.get_scene("default")
    mesh, cam = entry.load(), entry.camera()
    cfg = _cfg(["dram.bandwidth_gbps=0.05", "sim.units=2"])
    r = simulate(mesh, cam, cfg, 64, 48)
    s = r["stats"]
    assert s["config.dram_bytes_per_cycle"] == pytest.approx(0.5)
    assert s["dram.bytes"] <= s["cycles"] * s["config.dram_bytes_per_cycle"]
    assert metrics(r, cfg, 100.0, 64, 48)["utilization"]["dram_bus"] > 0.9
    _same(Scene.from_mesh(mesh).render(cam, 64, 48), r, "bandwidth bound")


# ---- clock and area from the synthesis results ------------------------------------------

def _entry(design: str, params: dict, fmax: float, area: float) -> dict:
    target = target_for(design)
    return {"design": design, "params": normalize_params(design, params), "period_target_ns": 5.0,
            "target": target, "rtl_digest": sources.rtl_digest(target), "fmax_mhz": fmax, "area_um2": area,
            "per_module": {}}


@pytest.fixture
def fake_results(tmp_path, monkeypatch):
    """A results directory holding what the test writes into it (default: the default IU and TU)."""
    monkeypatch.setattr(results, "results_dir", lambda: tmp_path)
    cfg = load_config()

    def put(entries: dict) -> None:
        results.merge_synth(tmp_path / "synth.json", {LIB: entries}, {})

    put({"iu_fold2_cull1": _entry(IU_DESIGN, iu_params(cfg), 123.4, 400000.0),
         "tu_step": _entry(TU_DESIGN, tu_params(cfg), 150.0, 250000.0)})
    return put


def _unit_entry(cfg: dict, fmax: float, logic_um2: float, macro_um2: float, limited_by: str) -> dict:
    """A whole-unit entry as `trisect synth unit` writes it (the fields the simulator reads)."""
    e = _entry(RTU_DESIGN, rtu_config_params(cfg), fmax + 20.0, logic_um2)
    e["flops"] = 1000
    e["macros"] = {"count": 3, "area_um2": macro_um2, "per_type": {"m": 3}}
    e["per_instance"] = {"u_leaf": {"area_um2": logic_um2 * 0.75, "flops": 600,
                                    "macros": {"count": 0, "area_um2": 0.0}},
                         "u_node_cache": {"area_um2": logic_um2 * 0.25, "flops": 400,
                                          "macros": {"count": 3, "area_um2": macro_um2}}}
    e["macro_timing"] = {"fmax_mhz": fmax, "limited_by": limited_by}
    return e


def test_the_whole_units_synthesis_gives_clock_and_area(fake_results, capsys):
    """With a synthesis of exactly this unit, its Fmax with the macros' timing is the clock and
    its cells over the utilization plus its macros are the area, per block; without one the run
    is refused naming `trisect synth unit` with the configuration's parameters, unless the
    estimate is asked for (printed as such)."""
    cfg = load_config()
    fake_results({"rtu": _unit_entry(cfg, 101.5, 2.0e6, 5.0e6, "sky130_sram_x minimum_period 9 ns")})
    hw = hardware(cfg)
    assert hw.clock_mhz == 101.5 and not hw.estimated and "minimum_period" in hw.clock_source
    entry = manifest.get_scene("default")
    ev = evaluate(entry.load(), entry.camera(), cfg, 32, 24)
    a, util = ev.area, cfg["sim"]["placement_utilization"]
    assert not a["estimated"] and a["logic_mm2"] == pytest.approx(2.0 / util) and a["sram_mm2"] == 5.0
    assert a["total_mm2"] == pytest.approx(2.0 / util + 5.0)
    assert a["blocks"]["u_node_cache"]["sram_mm2"] == 5.0
    assert ev.metrics["normalized_fps_per_mm2"] == pytest.approx(
        ev.metrics["fps"] * 32 * 24 / (1024 * 768) / a["total_mm2"])
    other = load_config(None, parse_set(["sim.threads=4"]))
    with pytest.raises(results.MissingResult, match=r"trisect synth unit -P SimThreads=4 --lib sky130hd"):
        hardware(other)
    est = hardware(other, estimate=True)
    assert est.estimated and est.clock_source.startswith("ESTIMATE") and est.clock_mhz == 123.4
    assert main(["sim", "--no-progress", "--width", "32", "--height", "24", "--set", "sim.threads=4"]) == EXIT_USAGE
    assert "trisect synth unit -P SimThreads=4" in capsys.readouterr().err
    assert main(["sim", "--no-progress", "--width", "32", "--height", "24", "--set", "sim.threads=4",
                 "--estimate"]) == EXIT_OK
    assert "ESTIMATED" in capsys.readouterr().out


def test_clock_and_area_come_from_the_matching_result(fake_results):
    cfg = load_config()
    hw = hardware(cfg, estimate=True)
    assert hw.clock_mhz == 123.4 and "iu_fold2_cull1" in hw.clock_source and hw.has_area
    # A slower TU sets the unit's one clock.
    fake_results({"tu_step": _entry(TU_DESIGN, tu_params(cfg), 111.0, 250000.0)})
    hw = hardware(cfg, estimate=True)
    assert hw.clock_mhz == 111.0 and "TU fmax" in hw.clock_source
    # --clock-mhz wins over the synthesis result; the areas stay.
    hw = hardware(cfg, 50.0, estimate=True)
    assert (hw.clock_mhz, hw.clock_source, hw.has_area) == (50.0, "--clock-mhz", True)
    entry = manifest.get_scene("default")
    ev = evaluate(entry.load(), entry.camera(), cfg, 64, 48, estimate=True)
    a = ev.area
    util = cfg["sim"]["placement_utilization"]
    assert ev.cfg["sim"]["clock_mhz"] == 111.0 and ev.metrics["clock_mhz"] == 111.0
    assert a["logic_mm2"] == pytest.approx((400000.0 + 250000.0) / 1e6 / util)
    # caches at the single-port macro's density, stacks and ray state at the two-port one's
    stack, ray = sram_bits(cfg)
    assert a["sram_mm2"] == pytest.approx((sum(a["cache_bits"]) * 9.63 + (stack + ray) * 17.37) / 1e6)
    assert ev.metrics["normalized_fps_per_mm2"] == pytest.approx(
        ev.metrics["fps"] * 64 * 48 / (1024 * 768) / a["total_mm2"])


def test_other_pipeline_depths_have_no_borrowed_figures(fake_results):
    # Only the default depths are "synthesized": add_stages=1 must find nothing, not the
    # 2-stage unit's clock.
    cfg = load_config(None, parse_set(["iu.add_stages=1"]))
    with pytest.raises(results.MissingResult, match="trisect synth"):
        hardware(cfg, estimate=True)
    hw = hardware(cfg, 90.0, estimate=True)
    assert hw.clock_mhz == 90.0 and not hw.has_area and "trisect synth" in hw.missing
    # Another tag width is another RTL parameter too.
    with pytest.raises(results.MissingResult):
        hardware(load_config(None, parse_set(["iu.tag_bits=7"])), estimate=True)


def test_cli_refuses_unsynthesized_configuration(fake_results, capsys, tmp_path):
    assert main(["sim", "--no-progress", "--width", "32", "--height", "24", "--set", "iu.add_stages=1"]) == EXIT_USAGE
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "AddStages=1" in err and "trisect synth" in err
    st = tmp_path / "s.json"
    assert main(["sim", "--no-progress", "--width", "32", "--height", "24", "--set", "iu.add_stages=1",
                 "--clock-mhz", "90", "--stats", str(st)]) == EXIT_OK
    out = capsys.readouterr().out
    assert "area and normalized fps/mm^2 not reported" in out and "mm^2 (logic" not in out
    data = json.loads(st.read_text())
    assert data["area"] is None and "normalized_fps_per_mm2" not in data["metrics"]
    assert data["metrics"]["clock_mhz"] == 90.0


def test_shipped_results_cover_the_default_configuration():
    # The package's own results (src/trisect/data/results) hold the default whole unit, and
    # the default IU and TU the estimate is made of.
    cfg = load_config()
    hw = hardware(cfg)
    assert hw.has_area and not hw.estimated and hw.clock_mhz == hw.unit["macro_timing"]["fmax_mhz"]
    assert hw.unit["params"]["IuFold"] == cfg["iu"]["fold"] and hw.unit["params"]["SimThreads"] == cfg["sim"]["threads"]
    est = hardware(load_config(None, parse_set(["sim.threads=4"])), estimate=True)
    assert est.estimated and est.iu["params"]["Fold"] == cfg["iu"]["fold"]


# ---- the budget --------------------------------------------------------------------------

@pytest.mark.parametrize("sets", [[], ["sim.packet_width=8", "sim.threads=1"], ["sim.packet_width=4", "sim.cull_min_rays=2"],
                                  ["iu.fold=1", "sim.units=8"], ["dram.bandwidth_gbps=0.01"],
                                  ["dram.latency_ns=5000", "sim.threads=64"], ["sim.stack_entries=1"],
                                  ["cache.node.size_bytes=512", "cache.vertex.size_bytes=128"]])
def test_cycle_estimate_is_above_the_simulated_cycles(sets):
    entry = manifest.get_scene("default")
    mesh, cam = entry.load(), entry.camera()
    cfg = _cfg(sets)
    est = estimate(workload(mesh, cam, 96, 72), cfg, 96, 72)
    cycles = simulate(mesh, cam, cfg, 96, 72)["stats"]["cycles"]
    print(sets, cycles, est.cycles)
    assert cycles <= est.cycles


def test_budget_refuses_before_the_run():
    entry = manifest.get_scene("default")
    mesh, cam = entry.load(), entry.camera()
    work = workload(mesh, cam, 64, 48)
    cfg = load_config()
    est = estimate(work, _cfg([]), 64, 48)
    with pytest.raises(BudgetExceeded, match="--max-cycles"):
        prepare(cfg, work, 64, 48, clock_mhz=100.0, budget=Budget(max_cycles=est.cycles / 2))
    with pytest.raises(BudgetExceeded, match="--max-memory-gb"):
        prepare(cfg, work, 64, 48, clock_mhz=100.0, budget=Budget(max_memory_gb=est.memory_bytes / 2e9))
    assert prepare(cfg, work, 64, 48, clock_mhz=100.0, budget=Budget(max_cycles=est.cycles * 2)).estimate == est


@pytest.mark.parametrize("argv, option", [
    (["--width", "16384", "--height", "16384"], "--max-memory-gb"),       # ~270 M rays
    (["--set", "dram.bandwidth_gbps=0.001", "--set", "dram.latency_ns=1000000"], "--max-cycles"),
    (["--set", "sim.units=1024", "--set", "sim.threads=65536", "--set", "iu.tag_bits=16",
      "--set", "traversal.stack_depth=1024", "--set", "sim.stack_entries=1024"], "--max-memory-gb"),
])
def test_cli_refuses_over_budget_quickly(argv, option):
    t0 = time.perf_counter()
    r = subprocess.run(TRISECT + ["sim", "--no-progress", "--clock-mhz", "100"] + argv,
                       capture_output=True, text=True, timeout=120)
    took = time.perf_counter() - t0
    assert r.returncode == EXIT_USAGE, r.stderr
    assert option in r.stderr and r.stderr.count("\n") == 1, r.stderr
    assert took < 30, f"refusal took {took:.1f} s"


def test_dram_timing_at_the_ends_of_its_range():
    """A latency of no cycle is refused (the memory port answers a cycle later at the
    earliest); the slowest memory the configuration allows still ends the frame (the
    engine's hang guard scales with the memory's time)."""
    entry = manifest.get_scene("default")
    mesh, cam = entry.load(), entry.camera()
    for lat in ("0", "1e-12"):
        with pytest.raises(ValueError, match=r"is no cycle at 100 MHz.*> 0 \(up to 10 ns is one cycle\)"):
            evaluate(mesh, cam, load_config(None, parse_set([f"dram.latency_ns={lat}"])), 8, 6, clock_mhz=100.0)
    fast = evaluate(mesh, cam, load_config(None, parse_set(["dram.latency_ns=10"])), 8, 6, clock_mhz=100.0)
    slow = evaluate(mesh, cam, load_config(None, parse_set(["dram.latency_ns=1000000"])), 8, 6, clock_mhz=100.0)
    thin = evaluate(mesh, cam, load_config(None, parse_set(["dram.bandwidth_gbps=0.001"])), 8, 6, clock_mhz=100.0)
    for k in ("hit", "t", "triangle_id"):
        assert np.array_equal(slow.result[k], fast.result[k]) and np.array_equal(thin.result[k], fast.result[k])
    assert slow.metrics["cycles"] > 100 * fast.metrics["cycles"] and thin.metrics["cycles"] > 10 * fast.metrics["cycles"]


MEMORY_PROBE = """
import json, resource, sys
from trisect import manifest, shade
from trisect.sim.evaluate import evaluate
from trisect.sim.run import frame_of
from trisect.config import load_config
w, h = int(sys.argv[1]), int(sys.argv[2])
e = manifest.get_scene("default"); mesh, cam = e.load(), e.camera()
rss0 = int(open("/proc/self/statm").read().split()[1]) * resource.getpagesize()
ev = evaluate(mesh, cam, load_config(), w, h, clock_mhz=100.0)
img = shade.shade(frame_of(ev.result, cam, w, h), mesh)
# VmHWM, not ru_maxrss: the latter carries over the parent's size across fork + exec
peak = next(int(l.split()[1]) * 1024 for l in open("/proc/self/status") if l.startswith("VmHWM:"))
print(json.dumps({"rss0": rss0, "peak": peak, "estimate": ev.estimate.memory_bytes}))
"""


def test_memory_estimate_bounds_the_run():
    r = subprocess.run([sys.executable, "-c", MEMORY_PROBE, "1024", "768"], capture_output=True, text=True,
                       timeout=300, check=True)
    m = json.loads(r.stdout)
    print(m)
    assert m["peak"] - m["rss0"] <= m["estimate"]


# ---- Ctrl-C ------------------------------------------------------------------------------

def _interrupt(argv: list[str], cwd: Path, after: float) -> tuple[int, float, str]:
    """Start `trisect argv`, SIGINT it `after` seconds later; (exit code, seconds from the
    signal to the exit, stderr)."""
    p = subprocess.Popen(TRISECT + argv, cwd=cwd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    time.sleep(after)
    assert p.poll() is None, "finished before the interrupt: make the run longer"
    t0 = time.perf_counter()
    p.send_signal(signal.SIGINT)
    try:
        _, err = p.communicate(timeout=30)
    finally:
        p.kill()
    return p.returncode, time.perf_counter() - t0, err


@pytest.mark.parametrize("argv", [
    ["sim", "--width", "2048", "--height", "1536", "--clock-mhz", "100", "--no-progress",
     "-o", "f.png", "--stats", "f.json"],
    ["sweep", "default", "--what", "threads", "--width", "1024", "--height", "768", "--clock-mhz", "100",
     "--out", "sweep"],
    ["bench", "fp", "--pairs", "1e10", "--json", "fp.json"],
    pytest.param(["bench", "paper", "--scenes", "conference", "--no-embree", "--repeat", "100", "--clock-mhz", "140",
                  "--out", "paper"], marks=pytest.mark.skipif(
        manifest.get_scene("conference").path is None or not manifest.get_scene("conference").path.exists(),
        reason="conference mesh not found (../shared/data/meshes)")),
])
def test_ctrl_c_stops_within_a_second_and_leaves_nothing(tmp_path, argv):
    rc, took, err = _interrupt(argv, tmp_path, 6.0 if argv[:2] == ["bench", "paper"] else 3.0)
    print(argv[0], f"stopped {took:.3f} s after SIGINT")
    assert rc == EXIT_INTERRUPTED, err
    assert took < 1.0, f"{took:.2f} s from SIGINT to exit"
    assert "Traceback" not in err
    assert list(tmp_path.iterdir()) == [], "an interrupted run left files behind"


# ---- CLI ---------------------------------------------------------------------------------

def test_cli_sim(tmp_path, capsys):
    out, st = tmp_path / "d.png", tmp_path / "d.json"
    rc = main(["sim", "--width", "64", "--height", "48", "--no-progress", "-o", str(out), "--stats", str(st),
               "--clock-mhz", "150"])
    assert rc == EXIT_OK
    text = capsys.readouterr().out
    for word in ("cycles/frame", "fps", "Mrays/s", "tests/s", "node steps/s", "utilization", "hit rates",
                 "MB/s", "traversal : intersection : culling"):
        assert word in text
    assert out.stat().st_size > 0
    data = json.loads(st.read_text())
    assert data["metrics"]["clock_mhz"] == 150.0
    assert data["counters"]["raygen.rays"] == 64 * 48
    assert data["estimate"]["cycles"] >= data["metrics"]["cycles"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["d.json", "d.png"]  # no temporary left


@pytest.mark.parametrize("setting, value, why", [
    ("cache.node.line_bytes", 32, "cache.node.line_bytes < 64 (a BVH node is one line)"),
    ("cache.index.line_bytes", 16, "cache.index.line_bytes < 32 (a line is whole memory beats)"),
    ("cache.vertex.line_bytes", 8, "cache.vertex.line_bytes < 32 (a line is whole memory beats)"),
    ("cache.vertex.banks", 16, "cache.vertex.banks > its 8 sets (a bank holds whole sets)"),
    ("cache.node.banks", 16, "cache.node.banks > its 8 sets (a bank holds whole sets)"),
    ("sim.stack_entries", 3, "sim.stack_entries not a power of two"),
    ("sim.stack_entries", 6, "sim.stack_entries not a power of two"),
    ("sim.threads=1 sim.packet_width", 1, "one ray in flight in all (sim.threads x rays per packet = 1; the "
     "scheduler's ray-state stores have a word per ray and need two)"),
])
def test_geometries_the_rtl_does_not_elaborate_are_simulator_only(setting, value, why):
    """The limits of the RTL's blocks past what the simulator validates (trisect_cache,
    trisect_sched, trisect_stack stop at elaboration on them): simulator only, so that
    `trisect rtl frame` refuses them before a build; the values at the limit stay hardware."""
    cfg = load_config(sets=parse_set(f"{setting}={value}".split()))
    assert simulator_only(cfg) == [f"{why} (not in the RTL unit)"]


@pytest.mark.parametrize("setting, value", [
    ("cache.node.line_bytes", 128), ("cache.index.line_bytes", 32), ("cache.vertex.banks", 8),
    ("cache.node.banks", 8), ("sim.stack_entries", 8), ("sim.stack_entries", 1),
    ("sim.threads=1 sim.packet_width", 2), ("sim.threads=2 sim.packet_width", 1), ("sim.threads", 1),
])
def test_geometries_at_the_rtl_limits_stay_hardware(setting, value):
    assert simulator_only(load_config(sets=parse_set(f"{setting}={value}".split()))) == []


@pytest.mark.parametrize("argv, setting", [
    (["--config", "dual-tu"], "sim.traversal_units = 2 (the RTL has 1)"),
    (["--set", "sim.leaf_overlap=true"], "sim.leaf_overlap = true (the RTL has false)"),
    (["--set", "sim.units=2"], "sim.units = 2 (the RTL has 1)"),
])
def test_simulator_only_settings_get_no_hardware_figure(argv, setting, tmp_path, capsys):
    """A setting no RTL implements is simulated (cycles, fps) but reported as simulator only,
    with no area and no normalized fps/mm^2; the hardware's own values are not marked."""
    st = tmp_path / "s.json"
    assert main(["sim", "--width", "32", "--height", "24", "--no-progress", "--stats", str(st), *argv]) == EXIT_OK
    text = capsys.readouterr().out
    assert text.startswith("SIMULATOR ONLY: " + setting) and "normalized fps/mm^2 " not in text.split("\n", 1)[1]
    data = json.loads(st.read_text())
    assert data["simulator_only"] == [setting] and data["area"] is None
    assert "normalized_fps_per_mm2" not in data["metrics"] and data["metrics"]["fps"] > 0
    assert simulator_only(load_config()) == [] and simulator_only(load_config("fold1")) == []
    # the paper's organisation (frustum culling) is in the RTL unit
    assert simulator_only(load_config("paper")) == [] and simulator_only(load_config("packets4")) == []
    assert main(["sim", "--list-configs"]) == EXIT_OK
    listing = capsys.readouterr().out
    assert "dual-tu" in listing and "[simulator only: sim.traversal_units = 2" in listing
    only = {ln.split()[0] for ln in listing.splitlines() if "simulator only" in ln}
    assert only == {"bus40", "dual-tu"}, listing


def test_cli_sim_bad_input(capsys, tmp_path):
    assert main(["sim", "--config", "no-such-config", "--no-progress"]) == EXIT_USAGE
    assert "no-such-config" in capsys.readouterr().err
    assert main(["sim", "--set", "sim.threads=0", "--no-progress"]) == EXIT_USAGE
    assert main(["sim", "no-such-scene", "--no-progress", "--clock-mhz", "100"]) == EXIT_USAGE
    # the clock is the synthesis result's or --clock-mhz, never a configuration value
    assert main(["sim", "--set", "sim.clock_mhz=120", "--clock-mhz", "100", "--no-progress"]) == EXIT_USAGE
    assert "--clock-mhz" in capsys.readouterr().err
    assert main(["sim", "--no-progress", "--clock-mhz", "100", "--stats", str(tmp_path / "no" / "x.json")]) == EXIT_USAGE
    assert "does not exist" in capsys.readouterr().err


def test_cli_sweep(tmp_path, capsys):
    out = tmp_path / "sw"
    rc = main(["sweep", "default", "--what", "stack,tessellation", "--width", "32", "--height", "24",
               "--clock-mhz", "100", "--out", str(out)])
    assert rc == EXIT_OK
    data = json.loads((out / "sweep.json").read_text())
    assert [r["point"] for r in data["sweeps"]["stack"]] == ["1", "2", "4", "8", "16"]
    tess = data["sweeps"]["tessellation"]
    assert [r["triangles"] for r in tess] == [2 * n * n for n in (32, 64, 128, 256, 512, 1024)]
    assert all(r["clock_mhz"] == 100.0 for r in tess)
    assert {p.name for p in out.iterdir()} == {"sweep.json", "sweep.md", "sweep_stack.png", "sweep_tessellation.png"}
    assert main(["sweep", "default", "--what", "bogus", "--out", str(tmp_path / "x")]) == EXIT_USAGE
    assert not (tmp_path / "x").exists()


def test_cli_sweep_checks_every_point_before_the_first_runs(fake_results, tmp_path, capsys):
    # Fold 1 has no (fake) synthesis result: refused before the Fold 2 point would run.
    out = tmp_path / "sw"
    assert main(["sweep", "default", "--what", "fold", "--width", "32", "--height", "24", "--out", str(out)]) == EXIT_USAGE
    cap = capsys.readouterr()
    assert "Fold=1" in cap.err and "trisect synth" in cap.err and "cycles" not in cap.out
    # over the cycle budget: refused, nothing run, nothing written
    assert main(["sweep", "default", "--what", "stack", "--width", "32", "--height", "24", "--max-cycles", "1000",
                 "--out", str(out)]) == EXIT_USAGE
    cap = capsys.readouterr()
    assert "--max-cycles" in cap.err and "cycles " not in cap.out
    assert not out.exists()


def test_terrain_mesh_is_one_surface_at_every_tessellation():
    a, b = terrain_mesh(4), terrain_mesh(8)
    assert len(a.faces) == 32 and len(b.faces) == 128
    assert len(a.vertices) == 25 and int(a.faces.max()) == 24  # shared vertices
    # every vertex of the coarse grid lies on the fine one
    fine = {tuple(v) for v in b.vertices.round(6)}
    assert all(tuple(v) in fine for v in a.vertices.round(6))
    frame = Scene.from_mesh(b).render(terrain_camera(), 32, 24)
    assert frame.hit.mean() > 0.5, "the sweep's camera must see the surface"
    with pytest.raises(ValueError):
        terrain_mesh(0)


def test_paper_targets_say_by_how_much_and_why():
    area = {"total_mm2": 3.0, "logic_mm2": 2.0, "iu_logic_mm2": 0.8, "tu_logic_mm2": 0.6,
            "placement_utilization": 0.7, "sram_mm2": 1.0, "estimated": True}
    m = {"fps": 20.0, "normalized_fps_per_mm2": 20.0 * 0.25 / 3.0, "cycles": 10**6,
         "utilization": {"intersection": 0.80, "traversal": 0.9},
         "ratio_traversal_intersection_culling": [2.2, 1.0, 0.0], "external_mb_per_s": 300.0,
         "external_bytes": 10**7}
    res = [{"scene": "conference", "metrics": m, "area": area, "sim_seconds": 1.0,
            "sim_seconds_runs": [1.0, 1.0, 1.0], "build_seconds": 0.1, "load_seconds": 1.0}]
    t = {x["target"]: x for x in paper.conference_targets(res)}
    norm = t["normalized fps/mm^2"]
    assert not norm["met"] and "0.76x of the target" in norm["note"]
    # the area the frame rate allows (20 fps: 2.27 mm^2) against the unit's, with its parts
    assert "allows 2.27 mm^2, the unit is 3.00" in norm["note"] and "TU 0.600" in norm["note"]
    assert not t["IU utilization"]["met"] and "traversal:intersection = 2.20:1" in t["IU utilization"]["note"]
    assert not t["external bandwidth"]["met"] and t["simulation wall time"]["met"]
    # from the whole unit's synthesis: the blocks that take the area and what limits the clock
    res[0].update(clock_source="whole-unit Fmax ...; limited by critical path", area={
        "total_mm2": 3.0, "logic_mm2": 2.0, "sram_mm2": 1.0, "estimated": False, "blocks": {
            "u_leaf": {"logic_mm2": 0.9, "sram_mm2": 0.1}, "u_iu": {"logic_mm2": 0.7, "sram_mm2": 0.0},
            "u_node_cache": {"logic_mm2": 0.1, "sram_mm2": 0.5}, "u_mem": {"logic_mm2": 0.01, "sram_mm2": 0.0}}})
    m["clock_mhz"] = 101.0
    note = {x["target"]: x for x in paper.conference_targets(res)}["normalized fps/mm^2"]["note"]
    assert "largest blocks u_leaf 0.90 logic + 0.10 SRAM, u_iu 0.70" in note and "u_mem" not in note
    assert "clock 101.0 MHz (whole-unit Fmax ...; limited by critical path)" in note
    # the second library's unit: its own target (at least the paper), and Table 3 as a range
    res[0]["other_libraries"] = {paper.SECOND_LIB: {"norm": 0.5, "fps": 9.0, "clock_mhz": 40.0, "cycles": 10**6,
                                                   "area_mm2": 4.5, "mb_s": 100.0}}
    t2 = {x["target"]: x for x in paper.conference_targets(res)}[f"normalized fps/mm^2 on {paper.SECOND_LIB}"]
    assert not t2["met"] and t2["goal"] == ">= 1.101 (the paper)" and "0.45x of the paper" in t2["note"]
    res[0].update(triangles=1, hit_fraction=1.0, bvh_nodes=1, bvh_depth=1, clock_source="x", area_missing=None)
    res[0]["area"].update(logic_cells_mm2=1.4, sram_macros=3, area_source="whole unit", placement_utilization=0.7)
    m.update(mrays_per_s=1.0, tests_per_s=1.0, node_steps_per_s=1.0, hit_rate={"node": 1, "index": 1, "vertex": 1},
             utilization={"intersection": 0.8, "traversal": 0.9, "dram_bus": 0.1})
    md = paper.markdown(res, "default", [], 512, 384)
    assert "| conference | 1.667 | 0.500 | 1.101 | 0.45x .. 1.51x |" in md
    # without a synthesis result the area target is not checked, never passed
    res[0].update(area=None, area_missing="no synthesis result for trisect_iu")
    t = {x["target"]: x for x in paper.conference_targets(res)}
    assert t["normalized fps/mm^2"]["met"] is None and "no synthesis result" in t["normalized fps/mm^2"]["note"]


def test_paper_report_gives_each_scenes_coverage():
    """The per-scene table has the camera's screen coverage beside the work it caused."""
    assert paper.coverage(np.array([[True, False], [True, True]])) == 0.75
    with pytest.raises(ValueError, match="empty frame"):
        paper.coverage(np.zeros((0, 4), bool))
    m = {"fps": 20.0, "external_mb_per_s": 100.0, "cycles": 10**6, "clock_mhz": 100.0, "mrays_per_s": 3.9,
         "tests_per_s": 2e7, "node_steps_per_s": 5e7, "external_bytes": 5 * 10**6,
         "utilization": {"traversal": 0.9, "intersection": 0.8, "dram_bus": 0.1},
         "hit_rate": {"node": 0.99, "index": 0.98, "vertex": 0.97},
         "ratio_traversal_intersection_culling": [2.5, 1.0, 0.0]}
    res = [{"scene": "bunny", "triangles": 69451, "metrics": m, "area": None, "area_missing": "no synthesis",
            "clock_source": "given", "bvh_nodes": 15355, "bvh_depth": 17, "sim_seconds": 1.0,
            "hit_fraction": 0.6075}]
    md = paper.markdown(res, "default", [], 512, 384)
    assert "| scene | coverage | cycles/frame |" in md
    assert "| bunny | 60.8% | 1,000,000 |" in md
