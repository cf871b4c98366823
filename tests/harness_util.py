"""Shared by the tests of the Verilator harnesses of verif/ (the memory port, the SRAM wrapper
and the cache, the control slave): the seed (TRISECT_RTL_SEED, default 1), the skip without
Verilator, a quiet build through trisect.hw.verilator.build, a run judged by its JSON result
(schema trisect.cosim/1), and the configured cache geometries."""
from __future__ import annotations

import json
import os
import re
import shutil
import subprocess

import pytest

from trisect.hw import sources, verilator

SEED = int(os.environ.get("TRISECT_RTL_SEED", "1"))
ROOT = sources.repo_root()
QUIET = {"log": lambda *a: None}

needs_verilator = pytest.mark.skipif(shutil.which("verilator") is None,
                                     reason="verilator not installed (apt-get install verilator)")

# The -G parameters of trisect_cache, by the CacheParams field of generated/trisect_config.hpp.
CACHE_PARAMS = {"line_bytes": "LineBytes", "size_bytes": "SizeBytes", "ways": "Ways", "banks": "Banks",
                "hit_latency": "HitLatency", "mshrs": "Mshrs", "replacement": "Replacement"}
REPLACEMENT = {"kLru": 0, "kFifo": 1, "kRandom": 2}


def configured_caches():
    """{"node" | "index" | "vertex": trisect_cache parameters} from kCacheNode/Index/Vertex of
    generated/trisect_config.hpp (the simulator's values, which the harnesses compile in)."""
    text = (ROOT / "generated" / "trisect_config.hpp").read_text()
    out = {}
    for name in ("Node", "Index", "Vertex"):
        body = re.search(rf"kCache{name} = \{{(.*?)\}};", text).group(1)
        f = {k: (v if v.startswith("k") else v.rstrip("u"))
             for k, v in re.findall(r"\.(\w+) = (?:Replacement::)?(\w+)", body)}
        out[name.lower()] = {param: REPLACEMENT[f[field]] if field == "replacement" else int(f[field])
                             for field, param in CACHE_PARAMS.items()}
    return out


def build(name, target, params, defines):
    """The harness `name` of core target `target` (build/rtl/<name>/), -G params, -D defines."""
    return verilator.build(name, target, params=params, defines=defines, **QUIET)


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
