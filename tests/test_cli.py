"""`trisect render` end to end: outputs, statistics, help, and exit code 2 with one clear line
(never a traceback) on bad input."""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
from PIL import Image

from trisect import cli
from trisect.limits import MAX_MESH_ENV


def run_cli(*args, cwd=None):
    # not `-m trisect.cli`: that would run a second copy of the module as __main__
    return subprocess.run([sys.executable, "-c", "import sys; from trisect.cli import main; sys.exit(main())",
                           *args], capture_output=True,
                          text=True, cwd=cwd, timeout=300)


def test_render_default_small(tmp_path):
    png, js, npy = tmp_path / "d.png", tmp_path / "s.json", tmp_path / "raw"
    r = run_cli("render", "--width", "96", "--height", "72", "-o", str(png), "--stats", str(js),
                "--npy", str(npy), "--threads", "2")
    assert r.returncode == 0, r.stderr
    im = Image.open(png)
    assert im.size == (96, 72) and im.mode == "RGB"
    s = json.loads(js.read_text())
    for key in ("rays", "hits", "node_steps", "tri_tests", "cull_tests", "build_seconds",
                "render_seconds", "width", "height", "triangles", "bvh_nodes", "bvh_depth",
                "node_bytes", "index_bytes", "vertex_bytes", "camera"):
        assert key in s, key
    assert s["rays"] == 96 * 72 and 0 < s["hits"] < s["rays"]
    assert s["node_bytes"] == 64 * s["bvh_nodes"]
    assert s["node_steps"] > s["rays"] and s["tri_tests"] >= s["hits"]
    hit = np.load(npy / "hit.npy")
    tid = np.load(npy / "triangle_id.npy")
    assert hit.shape == (72, 96) and hit.sum() == s["hits"]
    assert ((tid >= 0) == hit).all()
    assert np.isinf(np.load(npy / "t.npy")[~hit]).all()


def test_render_mesh_path_auto_camera(tmp_path):
    obj = tmp_path / "quad.obj"
    obj.write_text("v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nf 1 2 3 4\n")
    r = run_cli("render", str(obj), "--width", "32", "--height", "24", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "quad.png").exists()
    # the automatic camera frames the bounding box: the quad is seen, not the whole frame
    assert "rays hit" in r.stdout


def test_deterministic_png(tmp_path):
    a, b = tmp_path / "a.png", tmp_path / "b.png"
    for p, th in ((a, "1"), (b, "2")):
        assert run_cli("render", "--width", "64", "--height", "48", "-o", str(p), "--threads", th).returncode == 0
    assert a.read_bytes() == b.read_bytes()


def test_help_and_list():
    r = run_cli("render", "--help")
    assert r.returncode == 0 and "--camera" in r.stdout and "exit codes" in r.stdout
    r = run_cli("render", "--list")
    assert r.returncode == 0 and "office" in r.stdout and "default" in r.stdout


@pytest.mark.parametrize("args, expect", [
    (["nosuchscene"], "unknown scene 'nosuchscene'"),
    (["MISSING.obj"], "file not found"),
    (["default", "--camera", "nope"], "no camera 'nope'"),
    (["--width", "0"], "between 1 and 16384"),
    (["--eye", "1,2"], "three comma-separated numbers"),
    (["--eye", "0,0.6,-5"], "coincide"),
    (["--vfov", "200"], "vfov"),
    (["-o", "/nonexistent-dir/x.png"], "does not exist"),
    (["--threads", "-1"], ">= 0"),
])
def test_bad_input_exit_2(tmp_path, args, expect):
    r = run_cli("render", *args, cwd=tmp_path)
    assert r.returncode == cli.EXIT_USAGE, (r.returncode, r.stderr)
    assert "Traceback" not in r.stderr
    assert expect in r.stderr, r.stderr


@pytest.mark.parametrize("content, expect", [
    ("", "empty file"),
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n", "refers to vertex 9"),
    ("v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n", "non-finite"),
])
def test_bad_mesh_exit_2(tmp_path, content, expect):
    p = tmp_path / "bad.obj"
    p.write_text(content)
    r = run_cli("render", str(p), cwd=tmp_path)
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert str(p) in r.stderr and expect in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1


def test_truncated_gzip_exit_2(tmp_path):
    import gzip
    blob = gzip.compress(b"v 0 0 0\nv 1 0 0\nv 0 1 0\n" * 500 + b"f 1 2 3\n")
    p = tmp_path / "cut.obj.gz"
    p.write_bytes(blob[: len(blob) // 2])
    r = run_cli("render", str(p), cwd=tmp_path)
    assert r.returncode == 2 and "truncated gzip" in r.stderr and "Traceback" not in r.stderr


def test_failed_run_leaves_nothing_and_keeps_previous(tmp_path, monkeypatch, capsys):
    """Outputs are written to temporary files and renamed into place only when all of them are
    complete: a run failing while writing (here: a full disk on the last .npy) leaves no new
    file, no temporary file, and the previous PNG and JSON intact."""
    from trisect import shade

    png, js, npy = tmp_path / "d.png", tmp_path / "s.json", tmp_path / "raw"
    png.write_bytes(b"previous png")
    js.write_text("previous json")
    real = shade.save_npy_buffer

    def full_disk(frame, name, path):
        if name == "triangle_id":
            raise OSError(28, "No space left on device", str(path))
        real(frame, name, path)

    monkeypatch.setattr(shade, "save_npy_buffer", full_disk)
    code = cli.main(["render", "--width", "32", "--height", "24", "-o", str(png), "--stats", str(js),
                     "--npy", str(npy), "--no-progress"])
    err = capsys.readouterr().err
    assert code == cli.EXIT_USAGE and "No space left on device" in err and "Traceback" not in err
    assert png.read_bytes() == b"previous png" and js.read_text() == "previous json"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["d.png", "s.json"]   # no raw/, no temporaries


@pytest.mark.parametrize("args, expect", [
    (["--width", "16384", "--height", "16384"], "budget"),          # 16384^2 frame: about 7 GB
    (["-o", "{tmp}/afile/x.png"], "is not a directory"),
    (["--stats", "{tmp}/afile/s.json"], "is not a directory"),
    (["--npy", "{tmp}/afile"], "needs a directory"),
    (["-o", "{tmp}"], "is a directory"),
    (["--threads", "100000"], "threads must be in"),
])
def test_refused_before_rendering(tmp_path, args, expect):
    (tmp_path / "afile").write_text("x")
    args = [a.replace("{tmp}", str(tmp_path)) for a in args]
    t0 = time.perf_counter()
    r = run_cli("render", "--no-progress", *args, cwd=tmp_path)
    assert r.returncode == cli.EXIT_USAGE, (r.returncode, r.stderr)
    assert expect in r.stderr and "Traceback" not in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1
    assert time.perf_counter() - t0 < 20
    assert sorted(p.name for p in tmp_path.iterdir()) == ["afile"]


def test_mesh_limit_exit_2(tmp_path):
    p = tmp_path / "big.obj"
    p.write_bytes(b"v 0 0 0\n" * 300_000)            # 2.4 MB
    r = subprocess.run([sys.executable, "-c", "import sys; from trisect.cli import main; sys.exit(main())",
                        "render", str(p)], capture_output=True, text=True, cwd=tmp_path, timeout=300,
                       env={**os.environ, MAX_MESH_ENV: "1"})
    assert r.returncode == cli.EXIT_USAGE and MAX_MESH_ENV in r.stderr and "Traceback" not in r.stderr


def test_ctrl_c_exit_130_within_a_second(tmp_path):
    """SIGINT while the C++ renderer traces a large frame: exit 130 within a second, no output
    file, no temporary file, the previous PNG kept."""
    png = tmp_path / "big.png"
    png.write_bytes(b"previous")
    p = subprocess.Popen([sys.executable, "-c", "import sys; from trisect.cli import main; sys.exit(main())",
                          "render", "--width", "4096", "--height", "4096", "--reference", "-o", str(png),
                          "--stats", str(tmp_path / "s.json"), "--no-progress"],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=tmp_path)
    try:
        # the temporary outputs appear just before the BVH build and the render
        deadline = time.monotonic() + 120
        while len(list(tmp_path.iterdir())) < 3 and p.poll() is None and time.monotonic() < deadline:
            time.sleep(0.01)
        time.sleep(1.0)                                 # well inside the render (about a minute)
        assert p.poll() is None, p.communicate()
        sent = time.perf_counter()
        p.send_signal(signal.SIGINT)
        _, err = p.communicate(timeout=30)
        latency = time.perf_counter() - sent
    finally:
        if p.poll() is None:
            p.kill()
            p.communicate()
    print(f"exit {p.returncode} {latency:.3f} s after SIGINT")
    assert p.returncode == cli.EXIT_INTERRUPTED, err
    assert "interrupted" in err and "Traceback" not in err
    assert latency < 1.0
    assert png.read_bytes() == b"previous"
    assert sorted(q.name for q in tmp_path.iterdir()) == ["big.png"]


TRIANGLE = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"


@pytest.mark.parametrize("argv, expect", [
    (["render", "{tmp}/m.obj", "-o", "{tmp}/m.obj"], "give a name ending in .png"),   # would overwrite the mesh
    (["render", "{tmp}/m.obj", "-o", "{tmp}/a.png", "--stats", "{tmp}/m.obj"], "is the input"),
    (["render", "-o", "{tmp}/a.png", "--stats", "{tmp}/a.png"], "also the output of -o"),
    (["render", "-o", "{tmp}/a.png", "--stats", "{tmp}/hit.npy", "--npy", "{tmp}"], "also the output of --stats"),
    (["render", "-o", "{tmp}/out.jpg"], "give a name ending in .png"),
    (["sim", "-o", "{tmp}"], "is a directory"),
    (["sim", "-o", "{tmp}/a.png", "--stats", "{tmp}/a.png"], "also the output of -o"),
    (["sim", "--config", "{tmp}/c.toml", "--stats", "{tmp}/c.toml"], "is the input"),
    (["sim", "--stats", "{tmp}/missing/s.json"], "does not exist"),
    (["sweep", "default", "--out", "{tmp}/m.obj"], "needs a directory"),
    (["bench", "paper", "--out", "{tmp}/m.obj"], "needs a directory"),
    (["bench", "fp", "--json", "{tmp}/missing/r.json"], "does not exist"),
    (["bench", "embree", "--json", "{tmp}"], "is a directory"),
    (["bench", "ray", "default", "--json", "{tmp}/missing/r.json"], "does not exist"),
])
def test_outputs_checked_before_any_work(tmp_path, capsys, argv, expect):
    """Every command checks all its outputs first (trisect.outputs.check_outputs): distinct,
    none an input, in an existing directory, not a directory, a suffix of their format."""
    (tmp_path / "m.obj").write_text(TRIANGLE)
    (tmp_path / "c.toml").write_text("[sim]\nthreads = 8\n")
    t0 = time.perf_counter()
    code = cli.main([a.replace("{tmp}", str(tmp_path)) for a in argv])
    err = capsys.readouterr().err
    assert code == cli.EXIT_USAGE and expect in err and len(err.strip().splitlines()) == 1, err
    assert time.perf_counter() - t0 < 10
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c.toml", "m.obj"]
    assert (tmp_path / "m.obj").read_text() == TRIANGLE


@pytest.mark.parametrize("argv, expect", [
    (["sweep", "default", "--what", ","], "the list of sweeps is empty"),
    (["bench", "paper", "--scenes", " , "], "the list of scenes is empty"),
    (["bench", "embree", "{tmp}/m.obj"], "unknown scene"),
    (["rtl", "capture", "{tmp}/m.obj", "-o", "{tmp}/x.bin"], "unknown scene"),
])
def test_selection_errors_say_what_is_wrong(tmp_path, capsys, argv, expect):
    (tmp_path / "m.obj").write_text(TRIANGLE)
    assert cli.main([a.replace("{tmp}", str(tmp_path)) for a in argv]) == cli.EXIT_USAGE
    err = capsys.readouterr().err
    assert expect in err and "mesh file" not in err and len(err.strip().splitlines()) == 1, err
    assert cli.main(["render", "no-such-scene"]) == cli.EXIT_USAGE
    assert "or give a mesh file path" in capsys.readouterr().err  # render does take one


@pytest.mark.parametrize("argv", [
    ["bench", "embree", "--build-limit", "nan"], ["bench", "embree", "--render-limit", "0"],
    ["bench", "embree", "--build-limit", "inf"],
    ["bench", "paper", "--repeat", "0"], ["bench", "fp", "--pairs", "1.5"], ["bench", "fp", "--pairs", "nan"],
    ["bench", "fp", "--seed", "\uff11"], ["render", "--width", "\uff11\uff10"], ["render", "--threads", "\u00b2"],
    ["sim", "--clock-mhz", "nan"], ["sweep", "--max-cycles", "inf"],
    ["fpga", "--seeds", "\uff11"], ["synth", "--jobs", "\uff12"], ["bench", "embree", "--repeat", "\u00b3"],
    ["fpga", "postsim", "--vectors", "1_0"], ["synth", "gatesim", "--seed", " 1"],
])
def test_numeric_options_refuse_nan_inf_and_non_ascii_digits(argv, capsys):
    with pytest.raises(SystemExit) as exc:
        cli.main(argv)
    assert exc.value.code == cli.EXIT_USAGE and "Traceback" not in capsys.readouterr().err


def test_help_gives_the_exit_codes_the_commands_return(capsys):
    for argv, words in ((["--help"], "3 bench paper or bench ray"), (["bench", "--help"], "paper and ray exit 3")):
        with pytest.raises(SystemExit):
            cli.main(argv)
        assert words in " ".join(capsys.readouterr().out.split()), argv


def test_setting_without_rtl_parameter_is_simulator_only(tmp_path, capsys, monkeypatch):
    """A setting the RTL top has no parameter for (here sim.cull_min_rays, its parameter taken
    away: today every runtime key of the unit has one) makes the run simulator only (cycles, no
    area), not refused as a unit the hardware lookup cannot name."""
    from trisect.hw import frame as fr
    known = [p for p in fr.top_parameters() if p != "SimCullMinRays"]
    monkeypatch.setattr(fr, "top_parameters", lambda: known)
    st = tmp_path / "s.json"
    for extra in ([], ["--clock-mhz", "100"]):
        assert cli.main(["sim", "--set", "sim.cull_min_rays=3", "--width", "16", "--height", "12", "--no-progress",
                         "--stats", str(st), *extra]) == cli.EXIT_OK
        assert capsys.readouterr().out.startswith("SIMULATOR ONLY: sim.cull_min_rays = 3 (the RTL has 2")
        data = json.loads(st.read_text())
        assert data["simulator_only"] == ["sim.cull_min_rays = 3 (the RTL has 2: no parameter of trisect_rtu)"]
        assert data["area"] is None and data["metrics"]["fps"] > 0


@pytest.mark.parametrize("files, expect", [
    ({}, "holds no results"),
    ({"synth.json": b"[]"}, "synth.json holds a JSON list"),
    ({"synth.json": b"\xff\xfe{}"}, "synth.json is not UTF-8 text"),
    ({"synth.json": b"[" * 100_000 + b"]" * 100_000}, "synth.json is nested too deeply"),
    ({"synth.json": json.dumps({"schema": 2, "sky130hd": {"iu": {"area_um2": "big"}}}).encode()},
     "synth.json or"),
    ({"synth.json": json.dumps({"schema": 2, "sky130hd": {"iu": {}}}).encode()}, "KeyError: 'area_um2'"),
    ({"iu_depth.json": json.dumps({"points": [{"add_stages": 1}]}).encode()}, "iu_depth.json: a malformed entry"),
    ({"gatesim.json": json.dumps({"runs": [5]}).encode()}, "gatesim.json: a malformed entry"),
    ({"synth.json": json.dumps({"schema": 2, "sky130hd": 5}).encode()}, "section 'sky130hd' is a JSON int"),
])
def test_synth_report_of_malformed_results(tmp_path, capsys, files, expect):
    """synth report: a results file that is not a JSON object, or an entry it cannot render, is
    one line naming the file and the command that rewrites it; no results at all is an error."""
    for name, data in files.items():
        (tmp_path / name).write_bytes(data)
    assert cli.main(["synth", "report", "--out", str(tmp_path)]) == cli.EXIT_USAGE
    err = capsys.readouterr().err
    assert expect in err and "Traceback" not in err and len(err.strip().splitlines()) == 1, err
    assert files == {} or "rerun the command that wrote it (`trisect synth" in err
    assert not (tmp_path / "synth.md").exists()
