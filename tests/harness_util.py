"""Shared by the tests of the Verilator harnesses of verif/ (the memory port, the SRAM wrapper
and the cache, the control slave): the seed (TRISECT_RTL_SEED, default 1), the skip without
Verilator, quiet builds, and a run judged by its JSON result (schema trisect.cosim/1). The
harness builds and run tables are trisect.hw.blocks'."""
from __future__ import annotations

import json
import os
import shutil
import subprocess

import pytest

from trisect.hw import sources

SEED = int(os.environ.get("TRISECT_RTL_SEED", "1"))
ROOT = sources.repo_root()
QUIET = {"log": lambda *a: None}

# The default suite compiles two builds per block harness (the configured geometry and one
# corner); TRISECT_FULL_TESTS=1 compiles every build of the block tables (`trisect rtl blocks`
# runs them all at full length in any case).
FULL = os.environ.get("TRISECT_FULL_TESTS") == "1"


def suite_builds(names, quick) -> list:
    """The build names the suite compiles: `quick` (a subset of `names`), or all with FULL."""
    names = list(names)
    assert set(quick) <= set(names), (quick, names)
    return names if FULL else [n for n in names if n in quick]


needs_verilator = pytest.mark.skipif(shutil.which("verilator") is None,
                                     reason="verilator not installed (apt-get install verilator)")


def run_json(exe, args, tmp_path, tag, harness=None):
    """Runs `exe args --json <tmp_path>/<tag>.json`, prints the first and last line of its
    output, and returns the result; its exit code must agree with its verdict."""
    out = tmp_path / f"{tag}.json"
    p = subprocess.run([str(exe), *args, "--json", str(out)], capture_output=True, text=True,
                       timeout=300, check=False)
    lines = p.stdout.strip().splitlines()
    print(lines[0] if lines else "", "|", lines[-1] if lines else p.stderr[-500:])
    assert out.exists(), p.stdout[-2000:] + p.stderr[-2000:]
    res = json.loads(out.read_text())
    assert res["schema"] == "trisect.cosim/1", res["schema"]
    if harness is not None:
        assert res["harness"] == harness, res["harness"]
    assert (p.returncode == 0) == res["pass"], (p.returncode, res)
    return res
