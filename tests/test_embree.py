"""Cross-check against Embree (embreex) with the same primary rays on office and bunny at
512x384: the issue's agreement criteria. Skipped, with the reason, when ../shared is missing."""
from __future__ import annotations

import json

import pytest

from trisect import manifest
from trisect._config import CONFIG
from trisect.bench.embree import CRITERIA, Embree, compare
from trisect.cli import main
from trisect.scene import Scene

pytest.importorskip("embreex", reason="embreex (Embree 4 bindings) is not installed: pip install embreex")


@pytest.mark.parametrize("name", ["office", "bunny"])
def test_agreement_with_embree(name):
    entry = manifest.get_scene(name)
    if not entry.path.exists():
        pytest.skip(f"mesh data missing: {entry.path} (put ../shared beside the checkout or set TRISECT_DATA)")
    mesh = entry.load()
    o, d = entry.camera().rays(CONFIG["render"]["width"], CONFIG["render"]["height"])
    ours = Scene.from_mesh(mesh).intersect(o, d)
    emb = Embree(mesh.vertices, mesh.faces).trace(o, d)
    a = compare(mesh.vertices, mesh.faces, o, d, ours, emb)
    print(name, a.as_dict())
    assert a.hits_trisect > 0.2 * a.rays, "camera must see the model for the check to mean anything"
    assert a.hit_agreement >= CRITERIA["hit_agreement"]
    assert a.same_id >= CRITERIA["same_id"]
    assert a.t_within >= CRITERIA["t_within_1e-4"]
    assert a.causes["other"] <= 0.0001 * a.rays, a.causes


def test_bench_command_small(tmp_path):
    """`trisect bench embree` end to end on one scene at a small size: JSON with the ratios."""
    entry = manifest.get_scene("bunny")
    if not entry.path.exists():
        pytest.skip(f"mesh data missing: {entry.path}")
    out = tmp_path / "e.json"
    rc = main(["bench", "embree", "bunny", "--width", "64", "--height", "48", "--repeat", "3", "--json", str(out)])
    data = json.loads(out.read_text())
    r = data["results"][0]
    assert rc == 0 and data["passed"]
    for key in ("bvh_build_seconds", "embree_build_seconds", "build_ratio", "render_seconds",
                "embree_seconds", "embree_single_thread_seconds", "render_ratio", "render_ratio_per_core"):
        assert r[key] > 0, key
    assert r["agreement"]["rays"] == 64 * 48
    assert main(["bench", "embree", "bunny", "--repeat", "2"]) == 2  # medians need three runs
