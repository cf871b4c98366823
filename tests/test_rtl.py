"""RTL intersection unit: Verilator lint, co-simulation against the C++ model (fast subset:
the full counts run with `trisect rtl cosim --full`, docs/rtl.md), resource counts.

The harness builds are cached in build/h3-rtl/ (first run ~1-2 min on 2 cores)."""
from __future__ import annotations

import os
import shutil

import pytest

from trisect import rtl

pytestmark = pytest.mark.skipif(shutil.which("verilator") is None,
                                reason="verilator not installed (apt-get install verilator)")

SEED = int(os.environ.get("TRISECT_RTL_SEED", "1"))


@pytest.mark.parametrize("fold,cull", [*rtl.CONFIGS, (None, None)])
def test_lint_clean(fold, cull):
    ok, text = rtl.lint(fold, cull)
    what = "the TU node step" if fold is None else f"Fold {fold} Cull {cull}"
    assert ok, f"verilator -Wall warnings for {what}:\n{text}"


def test_tu_step_matches_model():
    """Every output bit of the traversal node step against bvh::slab_test / node_step, and its
    latency equal to traversal.latency (config/trisect.toml)."""
    log = []
    exe = rtl.build_tu(log.append)
    code, text = rtl._run([str(exe), "--seed", str(SEED), "--random", str(rtl.FAST["tu_random"])],
                          log.append)
    print(f"seed {SEED}\n" + "\n".join(log))
    assert code == 0, text
    assert f"latency: {rtl.CONFIG['traversal']['latency']} cycles" in text
    assert f"compared {rtl.FAST['tu_random']} mismatches 0" in text


def test_fp_units_match_model():
    log = []
    exe = rtl.build_fp(log.append)
    code, text = rtl._run([str(exe), "--seed", str(SEED), "--special", "--random",
                           str(rtl.FAST["fp_random"]), "--rec-exp", rtl.FAST["rec_exps"]],
                          log.append)
    print(f"seed {SEED}\n" + "\n".join(log))
    assert code == 0, text
    for unit in ("add", "mul", "rec", "cmp"):
        assert f"{unit} vectors" in text and "mismatches 0" in text


@pytest.mark.parametrize("fold,cull", [(1, 1), (2, 1)])
def test_iu_matches_model(fold, cull):
    log = []
    exe = rtl.build_iu(fold, cull, log.append)
    cmd = [str(exe), "--seed", str(SEED), "--perf", str(rtl.FAST["iu_perf"]),
           "--random", str(rtl.FAST["iu_random"])]
    from trisect.manifest import data_dir
    if data_dir().exists():
        for scene in ("bunny", "conference"):
            path = rtl.build_root() / "streams" / f"{scene}_{rtl.FAST['stream_rays']}_s{SEED}.bin"
            if not path.exists():
                rtl.capture_stream(scene, rtl.FAST["stream_rays"], path, SEED)
            cmd += ["--stream", str(path)]
    code, text = rtl._run(cmd, log.append)
    print(f"seed {SEED}\n" + "\n".join(log))
    assert code == 0, text
    assert "exactly one every Fold cycles" in text
    assert f"latency: {rtl.iu_latency(fold)} cycles" in text
    assert "mismatches 0" in text


def test_resource_counts():
    f1 = rtl.resources(1, 1)
    f2 = rtl.resources(2, 1)
    f2n = rtl.resources(2, 0)
    # unfolded preprocess + core: the paper's 24 multipliers and 23 adders/subtractors
    assert (f1["core_multipliers"], f1["pre_core_adders"]) == (24, 23)
    # folding by 2 halves the core: 1 cross (6 mul, 3 sub) + 2 dot (3 mul, 2 add each), and
    # the preprocess: 6 subtractors (E2 then T on one lane, E1 on the other) instead of 9
    assert (f2["core_multipliers"], f2["pre_core_adders"]) == (12, 13)
    assert f2["by_stage"]["fp_add"]["preprocess"] == 6 and f1["by_stage"]["fp_add"]["preprocess"] == 9
    # one REC per unit; culling runs on the cross and dot modules: no multiplier and no adder
    # of its own, one sign comparator per dot module
    assert f1["rec"] == f2["rec"] == 1
    assert f2["multipliers"] == f2n["multipliers"] and f2["adders"] == f2n["adders"]
    assert "cull" not in f2["by_stage"].get("fp_add", {})
    assert f2["by_stage"]["fp_cmp"]["cull"] == 2 and f1["by_stage"]["fp_cmp"]["cull"] == 4

def test_cli_rejects_bad_config(capsys):
    from trisect.cli import main
    assert main(["rtl", "cosim", "--config", "3,1"]) == 2
    assert "Fold must be 1 or 2" in capsys.readouterr().err
    assert main(["rtl", "cosim", "--config", "x"]) == 2


@pytest.mark.parametrize("bad", ["1/1/1", "0/2/3/0", "2/2/x/0", "2/9/3/0"])
def test_cli_rejects_bad_stages(bad, capsys):
    from trisect.cli import main
    assert main(["rtl", "cosim", "--stages", bad]) == 2
    assert "--stages" in capsys.readouterr().err
