"""Cycle-level simulator (trisect.sim): per-ray results bit-identical to the functional
renderer (built-in default scene always; bunny and office from ../shared/data when present),
configuration overlay and validation, the `trisect sim` CLI."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from trisect import cli, manifest, sim
from trisect.scene import Scene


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


def _check_scene(name: str, width: int, height: int, variants: list[list[str]]) -> None:
    entry = manifest.get_scene(name)
    mesh = entry.load()
    cam = entry.camera()
    frame = Scene(mesh.vertices, mesh.faces).render(cam, width, height)
    for sets in variants:
        cfg = sim.load_config(None, sim.parse_set(sets))
        r = sim.simulate(mesh, cam, cfg, width, height)
        _same(frame, r, f"{name} {sets or 'default config'}")
        if "sim.cull_min_rays=9" in sets:
            assert r["stats"]["iu.culls"] > 0, "culling never ran"
        assert r["stats"]["raygen.rays"] == width * height
        assert r["stats"]["result.hits"] == int(frame.hit.sum())


def test_default_scene_bit_identical():
    # The generated scene needs no files: always runs.
    _check_scene("default", 160, 120, [[], ["sim.packet_width=4", "sim.cull_min_rays=9", "sim.threads=8"],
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


def test_named_configs_load_and_validate():
    names = sim.list_configs()
    assert names, "config/sim/*.toml: no named configurations"
    for n in names:
        cfg = sim.load_config(n)
        sim.validate(cfg, n)


@pytest.mark.parametrize("sets, message", [
    (["sim.threads=-1"], "negative"),
    (["sim.threads=0"], "threads"),
    (["cache.node.size_bytes=3000"], "power of two"),
    (["cache.vertex.ways=3"], "power of two"),
    (["cache.node.sizebytes=4096"], "unknown key"),
    (["cash.node.size_bytes=4096"], "unknown section"),
    (["iu.fold=3"], "fold"),
    (["cache.index.replacement=plru"], "replacement"),
    (["sim.threads=1.5"], "must be int"),
    (["dram.bandwidth_gbps=-2"], "negative"),
])
def test_bad_values_rejected(sets, message):
    with pytest.raises(ValueError, match=message):
        sim.load_config(None, sim.parse_set(sets))


def test_bad_named_config_file(tmp_path):
    p = tmp_path / "bad.toml"
    p.write_text("[cache.node]\nsize_bytes = 4096\nbogus = 1\n")
    with pytest.raises(ValueError, match="unknown key 'bogus'"):
        sim.load_config(str(p))
    with pytest.raises(ValueError, match="unknown simulator configuration"):
        sim.load_config("no-such-config")


def test_core_rejects_unknown_key():
    from trisect.scene import _core

    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], dtype=np.float32)
    f = np.array([[0, 1, 2]], dtype=np.uint32)
    with pytest.raises(ValueError, match="unknown key"):
        _core().simulate(v, f, [0.3, 0.3, 1.0], [0.3, 0.3, 0.0], [0, 1, 0], 40.0, 4, 4, {"sim.nope": 1}, 4, 16)
    with pytest.raises(ValueError, match="power of two"):
        _core().simulate(v, f, [0.3, 0.3, 1.0], [0.3, 0.3, 0.0], [0, 1, 0], 40.0, 4, 4,
                         {"cache.node.size_bytes": 3000}, 4, 16)


def test_metrics_are_consistent():
    entry = manifest.get_scene("default")
    mesh, cam = entry.load(), entry.camera()
    cfg = sim.load_config()
    r = sim.simulate(mesh, cam, cfg, 96, 64)
    m = sim.metrics(r, cfg, 100.0, 96, 64)
    s = r["stats"]
    assert m["fps"] == pytest.approx(100e6 / s["cycles"])
    assert 0 < m["utilization"]["traversal"] <= 1 and 0 < m["utilization"]["intersection"] <= 1
    assert s["dram.bytes"] == sum(s[f"{c}_cache.fill_bytes"] for c in ("node", "index", "vertex")) + \
        s["sched.stack_bytes"]
    for c in ("node", "index", "vertex"):
        assert s[f"{c}_cache.accesses"] == s[f"{c}_cache.hits"] + s[f"{c}_cache.misses"] + s[f"{c}_cache.merged"]
    # Single rays follow the renderer's exact path: every TU step is one of its node steps,
    # every IU test one of its ray-triangle tests.
    cfg1 = sim.load_config(None, [("sim", "packet_width", 1)])
    s = sim.simulate(mesh, cam, cfg1, 96, 64)["stats"]
    frame = Scene(mesh.vertices, mesh.faces).render(cam, 96, 64)
    assert s["tu.steps"] == frame.stats["node_steps"]
    assert s["iu.tests"] == frame.stats["tri_tests"]


def test_cli_sim(tmp_path, capsys):
    out, st = tmp_path / "d.png", tmp_path / "d.json"
    rc = cli.main(["sim", "--width", "64", "--height", "48", "--no-progress", "-o", str(out), "--stats", str(st),
                   "--clock-mhz", "150"])
    assert rc == 0
    text = capsys.readouterr().out
    for word in ("cycles/frame", "fps", "Mrays/s", "tests/s", "node steps/s", "utilization", "hit rates",
                 "MB/s", "traversal : intersection : culling"):
        assert word in text
    assert out.stat().st_size > 0
    data = json.loads(st.read_text())
    assert data["metrics"]["clock_mhz"] == 150.0
    assert data["counters"]["raygen.rays"] == 64 * 48


def test_cli_sim_bad_input(capsys):
    assert cli.main(["sim", "--config", "no-such-config", "--no-progress"]) == cli.EXIT_USAGE
    assert "unknown simulator configuration" in capsys.readouterr().err
    assert cli.main(["sim", "--set", "sim.threads=0", "--no-progress"]) == cli.EXIT_USAGE
    assert cli.main(["sim", "no-such-scene", "--no-progress"]) == cli.EXIT_USAGE


def test_bandwidth_bound_frame_respects_the_cap():
    # A bus of 0.05 GB/s at 100 MHz = 0.5 B/cycle: the frame is memory bound; the bytes moved
    # never exceed cycles x cap, and the bus is then almost always busy.
    entry = manifest.get_scene("default")
    mesh, cam = entry.load(), entry.camera()
    cfg = sim.load_config(None, [("dram", "bandwidth_gbps", 0.05), ("sim", "units", 2)])
    r = sim.simulate(mesh, cam, cfg, 64, 48)
    s = r["stats"]
    cap = s["config.dram_bytes_per_cycle"]
    assert cap == pytest.approx(0.5)
    assert s["dram.bytes"] <= s["cycles"] * cap
    m = sim.metrics(r, cfg, 100.0, 64, 48)
    assert m["utilization"]["dram_bus"] > 0.9
    _same(Scene(mesh.vertices, mesh.faces).render(cam, 64, 48), r, "bandwidth bound")


def test_synthesis_results_give_clock_and_area(monkeypatch):
    fake = {"sky130hd": {"iu_fold2_cull1": {"fmax_mhz": 123.4, "area_um2": 400000.0}}}
    monkeypatch.setattr(sim, "synthesis_results", lambda: fake)
    cfg = sim.load_config()
    mhz, src = sim.clock(cfg, None)
    assert mhz == 123.4 and "iu_fold2_cull1" in src and cfg["sim"]["clock_mhz"] == 123.4
    a = sim.area_model(cfg, (1000, 2000, 3000))
    assert not a["placeholder"]
    assert a["logic_mm2"] == pytest.approx(2 * 0.4 / cfg["sim"]["placement_utilization"])
    # caches at the single-port macro's density, stacks and ray state at the two-port one's
    assert a["sram_mm2"] == pytest.approx((6000 * 9.63 + (a["stack_bits"] + a["ray_state_bits"]) * 17.37) / 1e6)
    # With per-module areas the TU is estimated from the IU's FP modules.
    fake["sky130hd"]["iu_fold2_cull1"]["per_module"] = {
        "fp_mul": {"instances": 15, "area_um2": 15 * 9000.0}, "fp_add": {"instances": 20, "area_um2": 20 * 4000.0},
        "fp_cmp": {"instances": 6, "area_um2": 6 * 500.0}}
    a = sim.area_model(cfg, (1000, 2000, 3000))
    tu = 14 * 9000.0 + 12 * 4000.0 + 27 * 500.0
    assert a["logic_mm2"] == pytest.approx((400000.0 + tu) / 1e6 / cfg["sim"]["placement_utilization"])
    assert "FP modules" in a["area_source"] and not a["tu_synthesized"]
    # A synthesized TU node step replaces the estimate, and a slower TU sets the unit clock.
    fake["sky130hd"]["tu_step"] = {"fmax_mhz": 111.0, "area_um2": 250000.0}
    a = sim.area_model(cfg, (1000, 2000, 3000))
    assert a["tu_synthesized"] and "tu_step" in a["area_source"]
    assert a["logic_mm2"] == pytest.approx((400000.0 + 250000.0) / 1e6 / cfg["sim"]["placement_utilization"])
    mhz, src = sim.clock(sim.load_config(), None)
    assert mhz == 111.0 and "TU fmax" in src
    fake["sky130hd"]["tu_step"]["fmax_mhz"] = 200.0
    assert sim.clock(sim.load_config(), None)[0] == 123.4
    # --clock-mhz wins over the synthesis result; no result at all is a labelled placeholder.
    assert sim.clock(sim.load_config(), 50.0) == (50.0, "--clock-mhz")
    monkeypatch.setattr(sim, "synthesis_results", lambda: None)
    mhz, src = sim.clock(sim.load_config(), None)
    assert "PLACEHOLDER" in src and sim.area_model(sim.load_config(), (0, 0, 0))["placeholder"]


def test_paper_targets_say_by_how_much_and_why():
    from trisect import paper
    area = {"total_mm2": 3.0, "logic_mm2": 2.0, "iu_logic_mm2": 0.8, "tu_logic_mm2": 0.6,
            "tu_synthesized": True, "placement_utilization": 0.7, "sram_mm2": 1.0, "placeholder": False}
    metrics = {"fps": 20.0, "normalized_fps_per_mm2": 20.0 * 0.25 / 3.0, "cycles": 10**6,
               "utilization": {"intersection": 0.80, "traversal": 0.9},
               "ratio_traversal_intersection_culling": [2.2, 1.0, 0.0], "external_mb_per_s": 300.0,
               "external_bytes": 10**7}
    res = [{"scene": "conference", "metrics": metrics, "area": area, "sim_seconds": 1.0,
            "sim_seconds_runs": [1.0, 1.0, 1.0], "build_seconds": 0.1, "load_seconds": 1.0}]
    t = {x["target"]: x for x in paper.conference_targets(res)}
    norm = t["normalized fps/mm^2"]
    assert not norm["met"] and "0.76x of the target" in norm["note"]
    # the area the frame rate allows (20 fps: 2.27 mm^2) against the unit's, with its parts
    assert "allows 2.27 mm^2, the unit is 3.00" in norm["note"] and "TU 0.600" in norm["note"]
    assert not t["IU utilization"]["met"] and "traversal:intersection = 2.20:1" in t["IU utilization"]["note"]
    assert not t["external bandwidth"]["met"] and t["simulation wall time"]["met"]
