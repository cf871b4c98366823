"""Whole frames through the RTL ray tracing unit trisect_rtu in Verilator (verif/frame,
trisect.hw.frame, `trisect rtl frame`; docs/unit.md "Frame in Verilator"): every pixel's hit
record against `trisect render`, the same frame under random AXI latency and backpressure and
across a reset in the middle, and the frames that must end with an error status (no
triangles, a misaligned base, a BVH deeper than the stack) instead of hanging."""
from __future__ import annotations

import json
import os
import struct
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import trisect
from harness_util import QUIET, ROOT, needs_verilator
from trisect.hw import frame as fr
from trisect.hw import sources
from trisect.render import resolve

W, H = 32, 24

pytestmark = [
    needs_verilator,
    pytest.mark.skipif(not (ROOT / "rtl" / "trisect_rtu.sv").exists() or "sim_rtu" not in sources.targets(),
                       reason="the RTL top rtl/trisect_rtu.sv and its core-file target sim_rtu do not exist yet"),
]


@pytest.fixture(scope="module")
def exe():
    # TRISECT_FRAME_EXE: an already built harness (e.g. of a locally patched RTL) instead.
    if os.environ.get("TRISECT_FRAME_EXE"):
        return Path(os.environ["TRISECT_FRAME_EXE"])
    return fr.build_frame({}, **QUIET)


@pytest.fixture(scope="module")
def default_scene():
    mesh, camera, _ = resolve("default", None)
    return trisect.Scene.from_mesh(mesh), camera


@pytest.fixture(scope="module")
def reference(exe, default_scene):
    """The default scene at 32x24 through the unit, memory always ready."""
    scene, camera = default_scene
    return fr.run_frame(scene, camera, W, H, exe=exe, label="test_frame_ref", **QUIET)


def _summary(run):
    r = run.result
    return (f"{r['status']} {run.error} cycles {r['cycles']} records {r['records_written']}/{r['pixels']} "
            f"first problem {r['first_mismatch']}")


def test_default_scene_matches_render(reference, default_scene):
    scene, camera = default_scene
    run = reference
    assert run.status == "done" and run.result["pass"], _summary(run)
    cmp = fr.compare(run, scene.render(camera, W, H), camera.frame(W, H))
    print(f"{cmp.differing} differing pixels of {cmp.pixels}; {run.result['cycles']} cycles, "
          f"{run.result['cycles_per_second']:.0f} cycles/s; counters {run.result['counters']}")
    assert cmp.differing == 0, cmp.examples[:3]
    frame = scene.render(camera, W, H)
    assert frame.hit.sum() > W * H // 4, "the test frame must hit something"
    c = run.result["counters"]
    assert c["RAYS"] == W * H and c["RESULT_HITS"] == int(frame.hit.sum())
    axi = run.result["axi"]  # the counters against what the memory saw
    assert c["DRAM_WRITE_BYTES"] == axi["write_bytes"] >= 16 * W * H  # records + stack spills
    assert c["DRAM_READ_BYTES"] == axi["read_bytes"]
    assert c["DRAM_READ_BYTES"] > 0 and c["TU_STEPS"] > 0 and c["IU_TESTS"] > 0
    assert c["BUSY_CYCLES"] > 0 and c["BUSY_CYCLES"] <= run.result["cycles"] + 2


def test_comparison_can_fail(reference, default_scene):
    """A frame of another camera must differ (the comparison is not vacuous)."""
    scene, camera = default_scene
    other = trisect.Camera(camera.eye, tuple(t + 0.5 for t in camera.target), camera.up, camera.vfov)
    cmp = fr.compare(reference, scene.render(other, W, H))
    assert cmp.differing > 0


def test_random_latency_and_backpressure(exe, reference, default_scene):
    scene, camera = default_scene
    runs = [fr.run_frame(scene, camera, W, H, exe=exe, backpressure=bp, extra_latency=x, jitter_seed=seed,
                         label=f"test_frame_jitter{seed}", **QUIET)
            for bp, x, seed in ((30, 20, 3), (60, 100, 4))]
    for run in runs:
        assert run.status == "done" and run.result["pass"], _summary(run)
        assert np.array_equal(run.records, reference.records)
        assert run.result["cycles"] != reference.result["cycles"]
        axi = run.result["axi"]
        assert axi["ar_stalls"] + axi["w_stalls"] + axi["aw_stalls"] > 0 and axi["extra_latency_cycles"] > 0
    assert runs[1].result["cycles"] > reference.result["cycles"]


def test_reset_mid_frame_then_restart(exe, reference, default_scene):
    scene, camera = default_scene
    at = reference.result["cycles"] // 2
    run = fr.run_frame(scene, camera, W, H, exe=exe, reset_at=at, label="test_frame_reset", **QUIET)
    assert run.status == "done" and run.result["pass"], _summary(run)
    assert run.result["reset"]["done"] and run.result["reset"]["records_before"] < W * H  # really mid-frame
    assert np.array_equal(run.records, reference.records)
    # A reset clears every state; the memory's timing restarts too: the same cycles again.
    assert run.result["cycles"] == reference.result["cycles"]


@pytest.mark.parametrize("regs, code", [
    ({"SCENE_TRIANGLES": 0}, "EMPTY_SCENE"),
    ({"SCENE_NODES": 0}, "EMPTY_SCENE"),
    ("node+32", "MISALIGNED_BASE"),
    ("vertex+2", "MISALIGNED_BASE"),
    ("result+8", "MISALIGNED_BASE"),
])
def test_start_errors(exe, default_scene, regs, code):
    scene, camera = default_scene
    if isinstance(regs, str):
        what, off = regs.split("+")
        lay = fr.layout(scene.memory_image(), W, H, fr.stack_bytes({}))
        base = {"node": lay.node_base, "vertex": lay.vertex_base, "result": lay.result_base}[what]
        regs = {f"{what.upper()}_BASE_LO": base + int(off)}
    run = fr.run_frame(scene, camera, W, H, exe=exe, reg_overrides=regs, expect_error=code,
                       max_cycles=100_000, label="test_frame_err", **QUIET)
    assert run.status == "error" and run.error == code and run.result["pass"], _summary(run)
    assert run.result["records_written"] == 0


def deep_image(levels: int) -> dict:
    """A node DAG `levels` deep (node i's two children are both node i + 1, boxes around
    everything, so every ray visits both and pushes one per level), one triangle in the leaves:
    deeper than any stack of fewer than `levels` - 1 entries."""
    big = struct.pack("<6f", -1e4, -1e4, -1e4, 1e4, 1e4, 1e4)
    nodes = b""
    leaf = (1 << 31) | (0 << 4) | 1
    for i in range(levels):
        c = (i + 1, i + 1) if i + 1 < levels else (leaf, leaf)
        nodes += big + big + struct.pack("<2I", *c) + bytes(8)
    return {"nodes": nodes, "tri_indices": struct.pack("<3I", 0, 1, 2),
            "vertices": struct.pack("<9f", -1, -1, -5, 1, -1, -5, 0, 1, -5), "tri_id": np.zeros(1, np.int64)}


def test_bvh_deeper_than_the_stack(exe, default_scene):
    _, camera = default_scene
    depth = fr.unit_parameters(fr.CONFIG)["TraversalStackDepth"]
    run = fr.run_frame(camera=camera, width=8, height=8, image=deep_image(depth + 16), exe=exe,
                       expect_error="STACK_OVERFLOW", max_cycles=3_000_000, label="test_frame_deep", **QUIET)
    assert run.status == "error" and run.error == "STACK_OVERFLOW" and run.result["pass"], _summary(run)


def test_harness_rejects_bad_options(exe, tmp_path):
    p = subprocess.run([str(exe), "--frame", str(tmp_path / "missing.txt")], capture_output=True, text=True, timeout=30)
    assert p.returncode == 2 and "cannot read" in p.stderr
    (tmp_path / "f.txt").write_text("reg NO_SUCH_REGISTER 1\nresult 0x1000 4 4\n")
    p = subprocess.run([str(exe), "--frame", str(tmp_path / "f.txt")], capture_output=True, text=True, timeout=30)
    assert p.returncode == 2 and "NO_SUCH_REGISTER" in p.stderr
    p = subprocess.run([str(exe), "--frame", str(tmp_path / "f.txt"), "--backpressure", "95"], capture_output=True,
                       text=True, timeout=30)
    assert p.returncode == 2 and "backpressure" in p.stderr


@pytest.mark.skipif(bool(os.environ.get("TRISECT_FRAME_EXE")), reason="the CLI builds the repository's RTL")
def test_cli_frame(exe, tmp_path):
    png, stats = tmp_path / "f.png", tmp_path / "f.json"
    p = subprocess.run([sys.executable, "-m", "trisect", "rtl", "frame", "--width", "16", "--height", "12",
                        "-o", str(png), "--stats", str(stats), "--no-progress", "--against-sim"],
                       capture_output=True, text=True, timeout=600, cwd=ROOT)
    print(p.stdout[-1500:], p.stderr[-1500:])
    assert p.returncode == 0, p.stdout + p.stderr
    assert "0 differing pixels" in p.stdout and "all 17 quantities (cycles and every counter) equal" in p.stdout
    s = json.loads(stats.read_text())
    assert s["compare"]["differing_pixels"] == 0 and s["cycles"] > 0 and s["cycles_per_second"] > 0
    assert set(s["counters"]) >= {"CYCLES", "BUSY_CYCLES", "NODE_CACHE_HITS", "DRAM_READ_BYTES", "DRAM_WRITE_BYTES"}
    sim = s["simulator"]
    assert sim["equal"] and sim["values"]["cycles"] == {"rtl": s["cycles"], "sim": s["cycles"]}
    assert set(sim["values"]) == {"cycles", *fr.SIM_COUNTERS} and len(fr.SIM_COUNTERS) == 16
    assert png.stat().st_size > 0


@pytest.mark.parametrize("argv, words", [
    (["--against-sim", "--backpressure", "20"], "--against-sim compares with the simulator's memory timing"),
    (["--against-sim", "--reset-at", "100"], "drop --backpressure, --extra-latency, --reset-at"),
])
def test_cli_frame_refuses_before_building(argv, words, tmp_path):
    """Options the simulator comparison cannot honour are refused at once with exit 2."""
    p = subprocess.run([sys.executable, "-m", "trisect", "rtl", "frame", "--width", "8", "--height", "8", *argv],
                       capture_output=True, text=True, timeout=120, cwd=ROOT)
    assert p.returncode == 2 and words in p.stderr, p.stdout + p.stderr


def test_cli_frame_refuses_a_geometry_the_rtl_does_not_build(tmp_path):
    toml = tmp_path / "short-node-lines.toml"
    toml.write_text("[cache.node]\nline_bytes = 32\n")
    p = subprocess.run([sys.executable, "-m", "trisect", "rtl", "frame", "--width", "8", "--height", "8",
                        "--config", str(toml)], capture_output=True, text=True, timeout=120, cwd=ROOT)
    assert p.returncode == 2, p.stdout + p.stderr
    assert "the RTL does not implement cache.node.line_bytes < 64 (a BVH node is one line)" in p.stderr


@pytest.mark.skipif(bool(os.environ.get("TRISECT_FRAME_EXE")), reason="the CLI builds the repository's RTL")
def test_cli_ctrl_c_stops_cleanly(exe, tmp_path):
    """SIGINT while the harness runs: exit 130 within seconds, no output, no run directory,
    no harness process left."""
    import glob
    import signal
    import time

    runs = fr.verilator.build_root() / "runs"
    before = set(glob.glob(str(runs / "frame_*")))
    png, stats = tmp_path / "i.png", tmp_path / "i.json"
    p = subprocess.Popen([sys.executable, "-m", "trisect", "rtl", "frame", "--width", "256", "--height", "192",
                          "-o", str(png), "--stats", str(stats), "--no-progress"], cwd=ROOT,
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 300
    while time.time() < deadline and not (set(glob.glob(str(runs / "frame_*" / "progress.txt"))) - before):
        assert p.poll() is None, p.communicate()
        time.sleep(0.2)
    time.sleep(1.0)
    p.send_signal(signal.SIGINT)
    t0 = time.monotonic()
    _, err = p.communicate(timeout=30)
    assert p.returncode == 130, err
    assert time.monotonic() - t0 < 10
    assert not png.exists() and not stats.exists() and not list(tmp_path.iterdir())
    assert set(glob.glob(str(runs / "frame_*"))) <= before
    ps = subprocess.run(["ps", "-eo", "args"], capture_output=True, text=True).stdout
    assert str(exe) not in ps
