"""RTL: the core file (rtl/trisect.core) and its reader, Verilator lint, co-simulation against
the C++ model through the harnesses' JSON results (fast subset: the full counts run with
`trisect rtl cosim --full`, docs/rtl.md), resource counts, and Ctrl-C during a run.

The harness builds are cached in build/rtl/ (first run ~1-2 min on 2 cores)."""
from __future__ import annotations

import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from trisect._config import CONFIG, IU_CONFIGS
from trisect.cli import main
from trisect.errors import UserError
from trisect.hw import cosim, lint, resources, sources, verilator

needs_verilator = pytest.mark.skipif(shutil.which("verilator") is None,
                                     reason="verilator not installed (apt-get install verilator)")

SEED = int(os.environ.get("TRISECT_RTL_SEED", "1"))
ROOT = sources.repo_root()
FUSESOC = shutil.which("fusesoc") or str(Path(sys.executable).parent / "fusesoc")
TARGETS = ("lint", "sim_fp", "sim_iu", "sim_tu", "synth_iu", "synth_tu")
VLNV = "trisect:trisect:rtl"
QUIET = {"log": lambda *a: None}


# ---- the core file ---------------------------------------------------------------------------
@pytest.mark.skipif(not Path(FUSESOC).exists(),
                    reason="fusesoc not installed (pip install fusesoc)")
def test_fusesoc_accepts_the_core_file():
    p = subprocess.run([FUSESOC, "--cores-root", str(ROOT / "rtl"), "core-info", VLNV],
                       capture_output=True, text=True, timeout=120, check=False)
    assert p.returncode == 0, p.stdout + p.stderr
    listed = re.findall(r"^(\w+)\s+:", p.stdout.split("Targets:")[1], re.MULTILINE)
    assert set(TARGETS) <= set(listed), p.stdout


@pytest.mark.parametrize("target", TARGETS)
def test_sources_are_the_files_fusesoc_resolves(target):
    """hw.sources reads the core file as FuseSoC does: the same files in the same order, the
    same toplevel."""
    fcore = pytest.importorskip("fusesoc.core", reason="fusesoc not installed")
    from fusesoc.capi2.coreparser import Core2Parser

    core = fcore.Core(Core2Parser(), ROOT / "rtl" / "trisect.core")
    flags = {"target": target, "is_toplevel": True}
    theirs = [(ROOT / "rtl" / f["name"]).resolve() for f in core.get_files(flags)]
    assert sources.sources(target, include_files=True) == theirs
    top = core.get_toplevel(flags)
    assert sources.toplevels(target) == (top.split() if isinstance(top, str) else list(top))


def test_sources_package_first_and_every_module_listed():
    for target in TARGETS:
        sv = sources.sources(target, "systemVerilogSource")
        assert sv[0] == ROOT / "generated" / "trisect_pkg.sv", target
        files = sources.sources(target, include_files=True)
        assert all(p.is_absolute() and p.is_file() for p in files)
    # every RTL file is in a target; every module is prefixed trisect_ and named as its file
    listed = {p for t in TARGETS for p in sources.sources(t)}
    for path in sorted((ROOT / "rtl").glob("*.sv")):
        assert path in listed, f"{path.name} is in no target of rtl/trisect.core"
        names = re.findall(r"^(?:module|package)\s+(\w+)", path.read_text(), re.MULTILINE)
        assert names == [path.stem], (path.name, names)
        assert path.stem.startswith("trisect_")
    assert sources.toplevel("synth_iu") == "trisect_iu"
    assert sources.toplevel("synth_tu") == "trisect_tu_step"


def test_sources_errors_are_user_errors():
    with pytest.raises(UserError, match="no target 'nope'"):
        sources.sources("nope")
    with pytest.raises(UserError, match=r"\d+ toplevels"):
        sources.toplevel("lint")


def test_rtl_digest_follows_the_contents(tmp_path, monkeypatch):
    """The digest is of the files' contents: a copy of the tree gives the same digest, one
    changed byte in one source another; only the target's own files count."""
    before = {t: sources.rtl_digest(t) for t in TARGETS}
    assert len(set(before.values())) == len(TARGETS)
    for d in ("rtl", "generated", "verif", "cpp/model", "cpp/bvh"):
        shutil.copytree(ROOT / d, tmp_path / d)
    monkeypatch.setattr(sources, "repo_root", lambda: tmp_path)
    assert {t: sources.rtl_digest(t) for t in TARGETS} == before
    tu = tmp_path / "rtl" / "trisect_tu_step.sv"
    tu.write_text(tu.read_text() + "\n")
    after = {t: sources.rtl_digest(t) for t in TARGETS}
    assert after["synth_tu"] != before["synth_tu"] and after["sim_tu"] != before["sim_tu"]
    assert after["synth_iu"] == before["synth_iu"] and after["sim_fp"] == before["sim_fp"]


def test_missing_core_file_is_a_user_error(tmp_path, monkeypatch):
    monkeypatch.setattr(sources, "__file__", str(tmp_path / "a" / "b" / "c" / "sources.py"))
    with pytest.raises(UserError, match="source checkout"):
        sources.repo_root()


# ---- lint and resources ----------------------------------------------------------------------
@needs_verilator
@pytest.mark.parametrize("name,top,params", lint.lint_runs(), ids=[r[0] for r in lint.lint_runs()])
def test_lint_clean(name, top, params):
    r = lint.lint(name, top, params)
    assert r.clean, f"verilator -Wall warnings for {name}:\n{r.output}"


def test_lint_covers_every_configuration_and_top():
    names = [r[0] for r in lint.lint_runs()]
    assert names == [*IU_CONFIGS, "trisect_tu_step", "trisect_sram", "trisect_cache", "trisect_ctrl_regs",
                     "trisect_mem_port", "trisect_tu_ctrl", "trisect_raygen", "trisect_frustum", "trisect_result_wr",
                     "trisect_leaf_fetch", "trisect_stack", "trisect_rtu", "trisect_rtu_paper"]


@needs_verilator
def test_resource_counts():
    f1 = resources.resources("iu_fold1_cull1")
    f2 = resources.resources("iu_fold2_cull1")
    f2n = resources.resources("iu_fold2_cull0")
    add, cmp = "trisect_fp_add", "trisect_fp_cmp"
    # unfolded preprocess + core: the paper's 24 multipliers and 23 adders/subtractors
    assert (f1["core_multipliers"], f1["pre_core_adders"]) == (24, 23)
    # folding by 2 halves the core: 1 cross (6 mul, 3 sub) + 2 dot (3 mul, 2 add each), and
    # the preprocess: 6 subtractors (E2 then T on one lane, E1 on the other) instead of 9
    assert (f2["core_multipliers"], f2["pre_core_adders"]) == (12, 13)
    assert f2["by_stage"][add]["preprocess"] == 6 and f1["by_stage"][add]["preprocess"] == 9
    # one REC per unit; culling runs on the cross and dot modules: no multiplier and no adder
    # of its own, one sign comparator per dot module
    assert f1["rec"] == f2["rec"] == 1
    assert f2["multipliers"] == f2n["multipliers"] and f2["adders"] == f2n["adders"]
    assert "cull" not in f2["by_stage"].get(add, {})
    assert f2["by_stage"][cmp]["cull"] == 2 and f1["by_stage"][cmp]["cull"] == 4


# ---- co-simulation, read from the harnesses' JSON --------------------------------------------
def _check_schema(res: dict, harness: str, top: str):
    assert res["schema"] == cosim.SCHEMA and res["harness"] == harness and res["top"] == top
    assert res["seed"] == SEED
    assert res["vectors"] == sum(o["vectors"] for o in res["ops"].values()) > 0
    assert res["mismatches"] == sum(o["mismatches"] for o in res["ops"].values()) \
        + res["protocol_errors"]
    for key in ("parameters", "options", "units", "cycles", "first_mismatch", "pass", "argv"):
        assert key in res, key


@needs_verilator
def test_tu_step_matches_model():
    """Every output bit of the traversal node step against bvh::slab_test / node_step, one
    step per cycle, and its latency equal to traversal.latency (config/trisect.toml)."""
    print(f"seed {SEED}")
    run = cosim.run_harness(cosim.build_tu(**QUIET), ["--seed", SEED, "--random",
                            cosim.FAST["tu_random"]], "test_tu_cosim", "TU", **QUIET)
    res = run.result
    _check_schema(res, "tu_cosim", "trisect_tu_step")
    assert res["pass"] and run.exit_code == 0 and res["mismatches"] == 0, res["first_mismatch"]
    assert res["ops"]["step"]["vectors"] == cosim.FAST["tu_random"]
    unit = res["units"]["tu_step"]
    assert unit["latency"] == {"measured": CONFIG["traversal"]["latency"],
                               "expected": CONFIG["traversal"]["latency"]}
    assert unit["cycles_per_request"]["measured"] == 1
    assert res["parameters"]["TagBits"] == CONFIG["iu"]["tag_bits"]


@needs_verilator
def test_fp_units_match_model():
    print(f"seed {SEED}")
    run = cosim.run_harness(cosim.build_fp(**QUIET),
                            ["--seed", SEED, "--special", "--random", cosim.FAST["fp_random"],
                             "--rec-exp", cosim.FAST["rec_exps"]], "test_fp_cosim", "FP", **QUIET)
    res = run.result
    _check_schema(res, "fp_cosim", "trisect_fp_cosim_top")
    assert res["pass"] and res["mismatches"] == 0, res["first_mismatch"]
    assert set(res["ops"]) == {"add", "sub", "mul", "rec", "cmp"}
    assert all(o["vectors"] > 0 for o in res["ops"].values())
    # the exhaustive exponent sweep: every significand, both signs, through every unit
    assert res["ops"]["rec"]["vectors"] >= 2 * 2**CONFIG["fp"]["man_bits"]
    stages = cosim.configured_stages()
    for unit, depth in zip(("add", "mul", "rec", "cmp"), stages):
        assert res["units"][unit]["latency"] == {"measured": depth, "expected": depth}


@needs_verilator
@pytest.mark.parametrize("config", cosim.FAST_CONFIGS)
def test_iu_matches_model(config):
    print(f"seed {SEED}")
    files = cosim.stream_files(cosim.FAST, SEED, **QUIET)
    args = ["--seed", SEED, "--perf", cosim.FAST["iu_perf"], "--random", cosim.FAST["iu_random"]]
    for f in files:
        args += ["--stream", f]
    fold = IU_CONFIGS[config]["Fold"]
    run = cosim.run_harness(cosim.build_iu(config, **QUIET), args, f"test_{config}_cosim", config,
                            expected_latency=cosim.iu_latency(fold), **QUIET)
    res = run.result
    _check_schema(res, "iu_cosim", "trisect_iu")
    assert res["pass"] and res["mismatches"] == 0, res["first_mismatch"]
    assert cosim.problems([run]) == []
    assert res["parameters"] == {**IU_CONFIGS[config], "TagBits": CONFIG["iu"]["tag_bits"],
                                 **dict(zip(cosim.STAGE_PARAMS, cosim.configured_stages()))}
    iu = res["units"]["iu"]
    assert iu["steady"] and iu["cycles_per_request"]["measured"] == fold
    assert iu["latency"]["measured"] == cosim.iu_latency(fold)
    assert res["ops"]["cull"]["vectors"] > 0 and res["ops"]["tri"]["vectors"] > 0
    assert res["ops"]["stream"]["vectors"] == sum(s["pairs"] for s in res["options"]["streams"])


@needs_verilator
def test_a_broken_unit_is_caught_and_replayed(tmp_path):
    """The harness is not blind: an adder that rounds differently (its sticky bit dropped)
    fails, with the first mismatch in the JSON, and its replay command reproduces it."""
    sv = sources.sources("sim_fp", "systemVerilogSource")
    add = next(p for p in sv if p.name == "trisect_fp_add.sv")
    text = add.read_text()
    good = "|norm[SumBits-2-SigBits:0]);"
    assert good in text
    broken = verilator.build_root() / "broken" / add.name
    broken.parent.mkdir(parents=True, exist_ok=True)
    broken.write_text(text.replace(good, "1'b0);"))
    exe = verilator.build("fp_cosim_broken_add", "sim_fp",
                          sv=[broken if p == add else p for p in sv], **QUIET)
    run = cosim.run_harness(exe, ["--seed", SEED, "--random", 20_000], "test_fp_broken",
                            "broken adder", **QUIET)
    res = run.result
    assert run.exit_code == 1 and not res["pass"]
    assert res["ops"]["add"]["mismatches"] + res["ops"]["sub"]["mismatches"] > 0
    assert res["ops"]["mul"]["mismatches"] == res["ops"]["rec"]["mismatches"] == 0
    first = res["first_mismatch"]
    assert first["op"] in ("add", "sub") and first["replay"].startswith(str(exe))
    assert cosim.problems([run])
    replay_json = tmp_path / "replay.json"
    p = subprocess.run([*first["replay"].split(), "--json", str(replay_json)],
                       capture_output=True, text=True, timeout=120, check=False)
    replay = json.loads(replay_json.read_text())
    assert p.returncode == 1 and not replay["pass"]
    assert replay["ops"][first["op"]] == {"vectors": 1, "mismatches": 1}


# ---- command line ----------------------------------------------------------------------------
def test_cli_rejects_bad_config(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["rtl", "cosim", "--config", "iu_fold3_cull1"])
    assert exc.value.code == 2
    assert "invalid choice" in capsys.readouterr().err


@pytest.mark.parametrize("bad", ["1/1/1", "0/2/3/0", "2/2/x/0", "2/9/3/0", "\u00b2/1/1/1", "\uff11/1/1/1",
                                 " 1/1/1/1", "1_0/1/1/1", "-1/1/1/1", "2/-1/1/1", "1/1/1/1/"])
def test_cli_rejects_bad_stages(bad, capsys):
    """Only plain ASCII decimal digits: str.isdigit() takes '²' (int() then fails) and int()
    takes a fullwidth '１' as 1."""
    assert main(["rtl", "cosim", f"--stages={bad}"]) == 2
    err = capsys.readouterr().err
    assert "--stages" in err and len(err.strip().splitlines()) == 1


@pytest.mark.parametrize("bad", ["-1", "x", str(2**64)])
def test_cli_rejects_bad_seed(bad, capsys):
    with pytest.raises(SystemExit) as exc:
        main(["rtl", "cosim", "--seed", bad])
    assert exc.value.code == 2


@pytest.mark.parametrize("option, value", [
    *[("--clock-mhz", v) for v in ("nan", "inf", "-inf", "1e400", "-5", "0", "x")],
    *[("--dram-bytes-per-cycle", v) for v in ("nan", "inf", "1e400", "0", "-3", "1e-300", "1e7")],
    ("--dram-latency", "0"), ("--reset-at", "0"), ("--backpressure", "\uff11"),
])
def test_frame_numeric_options_are_checked(option, value, capsys):
    """Refused by argparse (exit 2) before anything is built: no NaN or infinity reaching
    round(), no 0 silently ignored, no negative bandwidth clamped."""
    with pytest.raises(SystemExit) as exc:
        main(["rtl", "frame", f"{option}={value}"])
    assert exc.value.code == 2
    assert option in capsys.readouterr().err


def test_frame_clock_out_of_the_timing_range_is_a_usage_error(capsys):
    assert main(["rtl", "frame", "--clock-mhz", "1e-300"]) == 2
    err = capsys.readouterr().err
    assert "DRAM timing at a 1e-300 MHz unit clock" in err and "Traceback" not in err


@pytest.mark.parametrize("argv, message", [
    (["--wave", "\u00b2:5"], "--wave expects FROM:TO"),
    (["--wave", "\uff11:5"], "--wave expects FROM:TO"),
    (["--wave", "5:3"], "--wave expects FROM:TO"),
    (["--wave", "1:2:3"], "--wave expects FROM:TO"),
    (["--wave=-1:3"], "--wave expects FROM:TO"),
    (["-o", "{tmp}/f.jpg"], "give a name ending in .png"),
    (["-o", "{tmp}/f.png", "--stats", "{tmp}/f.png"], "also the output of -o"),
    (["-o", "{tmp}"], "is a directory"),
    (["--stats", "{tmp}/missing/s.json"], "does not exist"),
    (["--wave", "0:5", "--wave-file", "{tmp}/w.vcd"], "give a name ending in .fst"),
    (["{tmp}/m.obj", "--stats", "{tmp}/m.obj"], "is the input"),
    (["--config", "{tmp}/c.toml", "-o", "{tmp}/x.png", "--stats", "{tmp}/c.toml"], "is the input"),
    (["--config", "dual-tu"], "sim.traversal_units = 2 (the RTL has 1)"),
])
def test_frame_refuses_before_building(argv, message, tmp_path, capsys):
    (tmp_path / "m.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    (tmp_path / "c.toml").write_text("[sim]\nthreads = 8\n")
    argv = [a.replace("{tmp}", str(tmp_path)) for a in argv]
    t0 = time.perf_counter()
    assert main(["rtl", "frame", "--width", "8", "--height", "6", "--no-progress", *argv]) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1
    assert time.perf_counter() - t0 < 10
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c.toml", "m.obj"]


def test_capture_and_json_outputs_checked_first(tmp_path, capsys):
    """rtl capture makes no missing directory (no command does) and takes manifest scenes only,
    as its message says; a --json that cannot be written is refused before any harness runs."""
    assert main(["rtl", "capture", "default", "-o", str(tmp_path / "missing" / "x.bin")]) == 2
    assert "does not exist" in capsys.readouterr().err and not (tmp_path / "missing").exists()
    (tmp_path / "m.obj").write_text("v 0 0 0\n")
    assert main(["rtl", "capture", str(tmp_path / "m.obj"), "-o", str(tmp_path / "x.bin")]) == 2
    err = capsys.readouterr().err
    assert "unknown scene" in err and "mesh file" not in err
    for action in ("cosim", "blocks", "resources"):
        assert main(["rtl", action, "--json", str(tmp_path / "missing" / "r.json")]) == 2
        assert "does not exist" in capsys.readouterr().err


def test_every_setting_the_unit_has_no_parameter_for_is_simulator_only():
    """A changed value the RTL top takes no parameter for is simulator only (so trisect sim
    reports no hardware figure, trisect rtl frame refuses it), whichever key it is."""
    from trisect.config import load_config, parse_set
    from trisect.hw import frame as fr

    cfg = load_config(None, parse_set(["sim.cull_min_rays=3", "sim.threads=4"]))
    assert fr.not_in_rtl(cfg) == []  # today every runtime key of the unit is a parameter of the top
    known = set(fr.top_parameters()) - {"SimThreads", "SimCullMinRays"}
    assert fr.unparameterized(cfg, known) == [
        "sim.threads = 4 (the RTL has 8: no parameter of trisect_rtu)",
        "sim.cull_min_rays = 3 (the RTL has 2: no parameter of trisect_rtu)"]
    assert fr.not_in_rtl(load_config()) == [] and fr.parameters_for(load_config("mshr2"))
    with pytest.raises(UserError, match="simulator only"):
        fr.parameters_for(cfg, known)


def _descendants(pid: int) -> list[int]:
    parent = {}
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                parent[int(d.name)] = int((d / "stat").read_text().rsplit(")", 1)[1].split()[1])
            except (OSError, IndexError, ValueError):
                pass
    out, todo = [], [pid]
    while todo:
        p = todo.pop()
        kids = [k for k, pp in parent.items() if pp == p]
        out += kids
        todo += kids
    return out


def _cmdline(pid: int) -> str:
    try:
        return (Path("/proc") / str(pid) / "cmdline").read_bytes().replace(b"\0", b" ").decode()
    except OSError:
        return ""


def _alive(pid: int) -> bool:
    try:
        state = (Path("/proc") / str(pid) / "stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


CTRL_C_RUNS = {
    # a harness run (the full counts take minutes; its build is cached first)
    "cosim": (["rtl", "cosim", "--full", "--no-streams", "--no-tu", "--config", "iu_fold2_cull1"],
              "fp_cosim"),
    # Verilator elaborating the IU configurations one after the other
    "resources": (["rtl", "resources"], "--xml-only"),
}


@needs_verilator
@pytest.mark.parametrize("what", CTRL_C_RUNS)
def test_ctrl_c_stops_within_a_second(what):
    """Ctrl-C (SIGINT to the foreground process group) while a tool runs: trisect exits with
    130 within a second and the tool, in a process group of its own, is gone."""
    args, marker = CTRL_C_RUNS[what]
    if what == "cosim":
        cosim.build_fp(**QUIET)  # cached: the run below starts its harness at once
    p = subprocess.Popen([sys.executable, "-m", "trisect", *args], stdout=subprocess.PIPE,
                         stderr=subprocess.STDOUT, text=True, start_new_session=True, cwd=ROOT)
    try:
        deadline = time.time() + 120
        kids: list[int] = []
        while time.time() < deadline and not kids:
            time.sleep(0.05)
            assert p.poll() is None, p.stdout.read()
            kids = [k for k in _descendants(p.pid) if marker in _cmdline(k)]
        assert kids, f"no {marker} process started"
        time.sleep(0.3)  # inside the tool's run
        tools = _descendants(p.pid)
        t0 = time.perf_counter()
        os.killpg(p.pid, signal.SIGINT)
        rc = p.wait(timeout=10)
        elapsed = time.perf_counter() - t0
    finally:
        if p.poll() is None:
            os.killpg(p.pid, signal.SIGKILL)
    out = p.stdout.read()
    print(f"{what}: stopped in {elapsed:.2f} s")
    assert rc == 130, out[-2000:]
    assert elapsed < 1.0, f"took {elapsed:.2f} s"
    assert "interrupted" in out
    time.sleep(0.2)
    assert not [k for k in tools if _alive(k)], f"a child process survived Ctrl-C: {tools}"


@needs_verilator
@pytest.mark.skipif(os.environ.get("TRISECT_FULL_TESTS") != "1",
                    reason="every block harness at full length (about 40 builds): TRISECT_FULL_TESTS=1; "
                           "the per-block tests run two builds each")
def test_blocks_command_runs_every_block_harness(tmp_path, capsys):
    """`trisect rtl blocks`: every run the block docs quote (trisect.hw.blocks), all passing,
    one JSON result each, from every block's harness."""
    out = tmp_path / "blocks.json"
    assert main(["rtl", "blocks", "--json", str(out)]) == 0
    res = json.loads(out.read_text())
    harnesses = {r["harness"] for r in res}
    assert {"ctrl_cosim", "mem_cosim", "cache_cosim", "sram_cosim", "result_cosim", "stack_cosim"} <= harnesses, harnesses
    assert len(harnesses) >= 9, harnesses
    assert all(r["pass"] and r["mismatches"] == 0 and r["vectors"] > 0 for r in res)
    assert capsys.readouterr().out.rstrip().endswith("== PASS")
