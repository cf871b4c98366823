"""Running the external tools of the synthesis flow (Yosys, OpenSTA, Verilator, gate-level
harnesses) so that Ctrl-C stops all of them at once.

Every tool runs in its own session (so its own process group), registered while it runs.
A Ctrl-C in the main thread, or `stop_all()`, kills every registered group with SIGKILL and
makes every later `run_logged` in any thread fail with `Interrupted` at once, so a
`trisect synth` with parallel jobs stops within a second (tests/test_synth.py measures it).
"""
from __future__ import annotations

import os
import queue
import re
import signal
import subprocess
import threading
import time
from pathlib import Path

from trisect.errors import Interrupted, ToolFailed
from trisect.parallel import SERIAL, Backend, failures, run_tasks

POLL_S = 0.05  # how often a waiting thread looks at its tool and at the stop flag

_PRINT_LOCK = threading.Lock()
_RUNNING: dict[int, subprocess.Popen] = {}
_RUNNING_LOCK = threading.Lock()
_STOP = threading.Event()


def say(msg: str) -> None:
    """One progress line, never interleaved with another thread's."""
    with _PRINT_LOCK:
        print(msg, flush=True)


def fmt_time(s: float) -> str:
    return f"{int(s // 60)}m{int(s % 60):02d}s" if s >= 60 else f"{s:.1f}s"


def stopped() -> bool:
    return _STOP.is_set()


def reset_stop() -> None:
    """Forget an earlier stop (a new run in the same process, e.g. in tests)."""
    _STOP.clear()


def stop_all() -> None:
    """Kill every running tool (its whole process group) and refuse new ones."""
    _STOP.set()
    with _RUNNING_LOCK:
        procs = list(_RUNNING.values())
    for p in procs:
        _kill_group(p)


def _kill_group(p: subprocess.Popen) -> None:
    try:
        os.killpg(p.pid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):
        pass


def _start(cmd: list[str], **kw) -> subprocess.Popen:
    if _STOP.is_set():
        raise Interrupted()
    # start_new_session: the tool and everything it spawns form one group we can kill.
    p = subprocess.Popen(cmd, start_new_session=True, **kw)
    with _RUNNING_LOCK:
        _RUNNING[p.pid] = p
    return p


def _wait(p: subprocess.Popen, on_tick=None, timeout: float | None = None) -> int:
    """Wait for `p`; on Ctrl-C (KeyboardInterrupt in this thread) or a stop from another
    thread kill its group. Returns the exit code."""
    t0 = time.time()
    try:
        while p.poll() is None:
            if _STOP.is_set():
                _kill_group(p)
                p.wait()
                raise Interrupted()
            if timeout is not None and time.time() - t0 > timeout:
                _kill_group(p)
                p.wait()
                raise ToolFailed(f"{Path(p.args[0]).name} timed out after {timeout:.0f} s")
            time.sleep(POLL_S)
            if on_tick:
                on_tick()
    except KeyboardInterrupt:
        stop_all()
        raise
    finally:
        with _RUNNING_LOCK:
            _RUNNING.pop(p.pid, None)
    if _STOP.is_set() and p.returncode < 0:
        raise Interrupted()
    return p.returncode


def run_capture(cmd: list[str], timeout: float, env: dict | None = None) -> str:
    """Run a short query (e.g. `tool -V`); its stdout+stderr, '' if it cannot start."""
    try:
        p = _start(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, env=env)
    except OSError:
        return ""
    # the output of a version query is a few lines: it fits the pipe, no reader thread needed
    _wait(p, timeout=timeout)
    return p.stdout.read().decode(errors="replace")


def run_logged(cmd: list[str], log: Path, label: str, cwd: Path | None = None,
               env: dict | None = None, heartbeat: float = 30.0, check: bool = True,
               progress_log: Path | None = None) -> tuple[int, float]:
    """Run a tool with its output in `log`, printing a progress line every `heartbeat` s
    (with the last Yosys step of `progress_log`, the tool's own log, when given).
    Returns (exit code, seconds); with `check`, a non-zero exit raises ToolFailed."""
    t0 = time.time()
    next_beat = [t0 + heartbeat]

    def tick():
        if time.time() >= next_beat[0]:
            next_beat[0] += heartbeat
            say(f"    [{label}] {fmt_time(time.time() - t0)} ... {_last_step(progress_log or log)}")

    with open(log, "w") as f:
        p = _start(cmd, stdout=f, stderr=subprocess.STDOUT, cwd=cwd, env=env)
        rc = _wait(p, on_tick=tick)
    if rc != 0 and check:
        tail = "\n".join(log.read_text(errors="replace").splitlines()[-25:])
        raise ToolFailed(f"{label} failed (exit {rc}); log {log}:\n{tail}")
    return rc, time.time() - t0


def _last_step(log: Path) -> str:
    """The last `N. Executing ...` step of a Yosys log, for the progress line."""
    try:
        with open(log, "rb") as f:
            f.seek(max(0, f.seek(0, 2) - 20000))
            lines = f.read().decode(errors="replace").splitlines()
    except OSError:
        return ""
    for line in reversed(lines):
        m = re.match(r"^\s*[\d.]+\. (Executing .*?)(\.|$)", line)
        if m:
            return m.group(1)[:90]
    return ""


def run_jobs(fn, items: list, jobs: int) -> list:
    """fn(item) for every item on `jobs` daemon threads; results in item order.

    Daemon threads (not concurrent.futures, whose workers the interpreter joins at exit):
    after a Ctrl-C the process exits as soon as the main thread returns, even if a worker is
    still inside Python code. A failing tool (ToolFailed) does not stop the other jobs; their
    failures are raised together at the end. Any other exception stops everything."""
    todo: queue.Queue = queue.Queue()
    for i, it in enumerate(items):
        todo.put((i, it))
    done: queue.Queue = queue.Queue()

    def worker():
        while not _STOP.is_set():
            try:
                i, it = todo.get_nowait()
            except queue.Empty:
                return
            try:
                done.put((i, None, fn(it)))
            except BaseException as exc:  # noqa: BLE001 - handed to the main thread
                done.put((i, exc, None))
                if not isinstance(exc, ToolFailed):
                    stop_all()

    threads = [threading.Thread(target=worker, daemon=True)
               for _ in range(max(1, min(jobs, len(items))))]
    for t in threads:
        t.start()
    results: dict[int, object] = {}
    errors: list[BaseException] = []
    try:
        while any(t.is_alive() for t in threads) or not done.empty():
            try:
                i, exc, val = done.get(timeout=POLL_S)
            except queue.Empty:
                continue
            if exc is None:
                results[i] = val
            else:
                errors.append(exc)
    except KeyboardInterrupt:
        stop_all()
        raise
    others = [e for e in errors if not isinstance(e, (ToolFailed, Interrupted))]
    if others:
        raise others[0]
    if _STOP.is_set():
        raise Interrupted()
    if errors:
        raise ToolFailed(f"{len(errors)} job(s) failed; first:\n{errors[0]}")
    return [results[i] for i in range(len(items))]


def run_points(fn, items: list, labels: list[str], jobs: int, be: Backend = SERIAL) -> tuple[list, list[str]]:
    """fn(item) for every item, on `jobs` threads (run_jobs: a failure raises once all have
    run) or as Ray tasks (trisect.parallel: a failed item gives None and a line in the
    failures, the others' results are kept)."""
    if not be.ray:
        return run_jobs(fn, items, jobs), []
    outcomes = run_tasks(fn, items, labels, be)
    return [o.value for o in outcomes], failures(outcomes)
