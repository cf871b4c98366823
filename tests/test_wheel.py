"""The package is whole as a wheel: build it, install it into a fresh virtual environment and run
the CLI from outside the checkout. The manifest, the named simulator configurations and the
synthesis results must come with the wheel (package data), not from the source tree.

Slow-ish (a wheel build reusing build/'s CMake tree, a venv with the runtime dependencies from
the package index): about a minute once pip's cache is warm."""
from __future__ import annotations

import json
import os
import subprocess
import sys
import venv
from pathlib import Path

import pytest

from trisect import manifest

ROOT = Path(__file__).resolve().parents[1]


def _run(cmd, **kw):
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=1200, **kw)
    assert r.returncode == 0, f"{' '.join(map(str, cmd))} failed ({r.returncode}):\n{r.stdout[-3000:]}\n{r.stderr[-3000:]}"
    return r


@pytest.fixture(scope="module")
def wheel_env(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("wheel")
    dist = tmp / "dist"
    # --no-build-isolation: the build requirements are in the test venv; no second compiler run
    # of the dependencies' builds. The CMake tree of build/ is reused, so this is incremental.
    _run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-q",
          "-w", str(dist), str(ROOT)])
    wheels = sorted(dist.glob("trisect-*.whl"))
    assert len(wheels) == 1, wheels
    env_dir = tmp / "venv"
    venv.EnvBuilder(with_pip=True, clear=True).create(env_dir)
    py = env_dir / "bin" / "python"
    _run([str(py), "-m", "pip", "install", "-q", str(wheels[0])])
    return env_dir, tmp


def _cli(env_dir: Path, cwd: Path, *args):
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    env["TRISECT_DATA"] = str(manifest.data_dir())
    return subprocess.run([str(env_dir / "bin" / "trisect"), *args], capture_output=True, text=True,
                          cwd=cwd, env=env, timeout=1200)


def test_wheel_is_not_the_checkout(wheel_env):
    env_dir, tmp = wheel_env
    r = subprocess.run([str(env_dir / "bin" / "python"), "-c",
                        "import trisect, pathlib; print(pathlib.Path(trisect.__file__).resolve())"],
                       capture_output=True, text=True, cwd=tmp, check=True)
    where = Path(r.stdout.strip())
    assert env_dir.resolve() in where.parents, where
    assert (ROOT / "src") not in where.parents, where


def test_wheel_lists_every_scene_and_config(wheel_env):
    env_dir, tmp = wheel_env
    r = _cli(env_dir, tmp, "render", "--list")
    assert r.returncode == 0, r.stderr
    for name in manifest.scene_names():
        assert name in r.stdout, f"{name} missing from the installed wheel's scene list:\n{r.stdout}"
    r = _cli(env_dir, tmp, "sim", "--list-configs")
    assert r.returncode == 0, r.stderr
    shipped = sorted(p.stem for p in (ROOT / "src" / "trisect" / "data" / "configs").glob("*.toml"))
    assert {"paper", "fold1", "tiny-caches"} <= set(shipped), shipped
    for cfg in shipped:
        assert cfg in r.stdout, f"{cfg} missing from the installed wheel's configurations:\n{r.stdout}"


def test_wheel_renders_the_default_scene(wheel_env):
    env_dir, tmp = wheel_env
    out = tmp / "default.png"
    r = _cli(env_dir, tmp, "render", "--width", "64", "--height", "48", "-o", str(out))
    assert r.returncode == 0, r.stderr
    assert out.stat().st_size > 0


def test_wheel_simulates_with_measured_figures(wheel_env):
    path = manifest.get_scene("conference").path
    if path is None or not path.exists():
        pytest.skip(f"conference mesh not found in {manifest.data_dir()}")
    env_dir, tmp = wheel_env
    stats = tmp / "conference.json"
    r = _cli(env_dir, tmp, "sim", "conference", "--width", "64", "--height", "48", "--no-progress",
             "--stats", str(stats))
    assert r.returncode == 0, r.stderr
    text = stats.read_text()
    assert "placeholder" not in text.lower(), text
    s = json.loads(text)
    assert s["metrics"]["cycles"] > 0
    assert s["metrics"]["clock_mhz"] > 0 and s["area"]["total_mm2"] > 0
    assert "synth" in json.dumps(s["clock_source"]).lower(), s["clock_source"]
