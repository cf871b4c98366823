"""Independent tasks serially or on Ray (trisect.parallel): a sweep on a local Ray gives the
serial run's result byte for byte; a failing task is reported and the others kept; the
default run never imports Ray."""
from __future__ import annotations

import json
import signal
import subprocess
import sys

import pytest

from trisect.errors import UserError
from trisect.parallel import SERIAL, backend, failures, run_tasks

SWEEP = ["sweep", "default", "--what", "fold", "--width", "32", "--height", "24", "--clock-mhz", "100",
         "--no-progress"]


# the task function of the failure tests: importable on a Ray worker (a function of this
# test module would not be), and it fails on "x"
TASK = int
BAD = "b: ValueError: invalid literal for int() with base 10: 'x'"


def test_serial_tasks_keep_going_after_a_failure():
    out = run_tasks(TASK, ["1", "x", "4"], ["a", "b", "c"], SERIAL)
    assert [o.value for o in out] == [1, None, 4]
    assert failures(out) == [BAD]


@pytest.mark.parametrize("address", ["nohost", ":6379", "host:", "host:99999", "host:x", "host:\u00b2",
                                     "host:\uff11"])
def test_bad_address(address):
    with pytest.raises(UserError, match="HOST:PORT"):
        backend(False, address)


def test_unreachable_cluster_is_one_clear_error_within_seconds():
    """ray.init would retry an address nobody listens on for minutes: a TCP probe first."""
    import socket
    import time

    pytest.importorskip("ray", reason="the cluster extra (pip install .[cluster]) is not installed")

    with socket.socket() as s:  # a port that was free a moment ago: nothing listens there
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    t = time.monotonic()
    with pytest.raises(UserError, match="no Ray cluster head answers"):
        run_tasks(TASK, ["1"], ["a"], backend(False, f"127.0.0.1:{port}"))
    assert time.monotonic() - t < 10


def test_default_sweep_does_not_import_ray(tmp_path):
    code = (f"import sys; from trisect.cli import main; rc = main({SWEEP + ['--out', str(tmp_path)]!r}); "
            "assert rc == 0, rc; assert 'ray' not in sys.modules, 'serial run imported ray'")
    subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True)


def _hang(signum, frame):
    raise TimeoutError("a local Ray run took more than 300 s")


def test_sweep_on_local_ray_equals_serial(tmp_path):
    pytest.importorskip("ray", reason="the cluster extra (pip install .[cluster]) is not installed")
    signal.signal(signal.SIGALRM, _hang)  # fail rather than hang the suite if Ray cannot start
    signal.alarm(300)
    try:
        _sweep_on_local_ray_equals_serial(tmp_path)
    finally:
        signal.alarm(0)


def _sweep_on_local_ray_equals_serial(tmp_path):
    # Ray in a child process: its runtime (threads, ~300 MB) stays out of the test process
    trisect = [sys.executable, "-m", "trisect"]
    subprocess.run(trisect + SWEEP + ["--out", str(tmp_path / "serial")], check=True, capture_output=True)
    subprocess.run(trisect + SWEEP + ["--out", str(tmp_path / "ray"), "--ray"], check=True, capture_output=True)
    for name in ("sweep.json", "sweep.md"):
        assert (tmp_path / "ray" / name).read_bytes() == (tmp_path / "serial" / name).read_bytes(), name
    # on Ray too, a failing task is one failed outcome and the others come back
    code = ("import json; from trisect.parallel import backend, failures, run_tasks; "
            "out = run_tasks(int, ['x', '8'], ['b', 'good'], backend(True, None), progress=False); "
            "print(json.dumps([[o.value for o in out], failures(out)]))")
    r = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True)
    values, failed = json.loads(r.stdout.strip().splitlines()[-1])
    assert values == [None, 8] and failed == [BAD]


def test_ray_bench_runs_and_compares_tables(tmp_path):
    """`trisect bench ray` on a tiny sweep: it times both runs and finds the tables equal (its
    speed-up on points this small is not the point; the benchmark runs conference)."""
    pytest.importorskip("ray", reason="the cluster extra (pip install .[cluster]) is not installed")
    out = tmp_path / "bench.json"
    r = subprocess.run([sys.executable, "-m", "trisect", "bench", "ray", "default", "--width", "16", "--height", "12",
                        "--repeat", "1", "--clock-mhz", "100", "--no-progress", "--json", str(out)],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode in (0, 3), r.stderr  # 3: the tiny points miss the speed-up target, as expected
    rep = json.loads(out.read_text())
    assert rep["tables_identical"] and rep["distinct_worker_processes"] == 2
    assert len(rep["points"]) == 8 and len(rep["serial_s"]) == len(rep["ray_s"]) == 1
    assert rep["speedup"] == pytest.approx(rep["serial_median_s"] / rep["ray_median_s"], rel=0.02)
    assert rep["met"] == (rep["ratio_to_ideal"] <= rep["target_ratio"])


@pytest.mark.parametrize("bad", [["--workers", "0"], ["--repeat", "0"], ["--set", "sim.threads=0"]])
def test_ray_bench_refuses_bad_options(bad):
    r = subprocess.run([sys.executable, "-m", "trisect", "bench", "ray", "default", *bad], capture_output=True,
                       text=True, timeout=60)
    assert r.returncode == 2, r.stderr
