"""Shared by the tests that interrupt a hardware flow: the process table, and SIGINT sent to a
`trisect` command once one of its tools is running."""
from __future__ import annotations

import signal
import subprocess
import time
from dataclasses import dataclass, field
from pathlib import Path


def procs() -> list[tuple[int, str, int, int]]:
    """(pid, state, parent, process group) of every process."""
    out = []
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                fields = (d / "stat").read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            out.append((int(d.name), fields[0], int(fields[1]), int(fields[2])))
    return out


def children(pid: int) -> list[int]:
    return [p for p, state, parent, _ in procs() if parent == pid and state != "Z"]


def running_in_group(pgid: int) -> list[int]:
    """Live members of a process group (a zombie is dead: only its exit status is left, and
    init may be slow to reap it in a container)."""
    return [p for p, state, _, group in procs() if group == pgid and state != "Z"]


@dataclass
class Interrupted:
    returncode: int
    seconds: float               # from SIGINT to exit
    stderr: str
    tools: list[int] = field(default_factory=list)  # tool processes running at the signal


def interrupt_once_a_tool_runs(cmd: list[str], settle: float = 0.5, wait: float = 120) -> Interrupted:
    """Starts `cmd`, waits until it has a child process (a tool), lets it run `settle` seconds,
    sends SIGINT and measures how long the command takes to exit."""
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.time() + wait
        kids: list[int] = []
        while time.time() < deadline and not kids and proc.poll() is None:
            time.sleep(0.1)
            kids = children(proc.pid)
        assert kids, f"no tool started: {proc.communicate()}"
        time.sleep(settle)
        kids = children(proc.pid)
        t0 = time.monotonic()
        proc.send_signal(signal.SIGINT)
        rc = proc.wait(timeout=10)
        elapsed = time.monotonic() - t0
    finally:
        if proc.poll() is None:
            proc.kill()
    err = proc.stderr.read()
    print(f"SIGINT -> exit {rc} in {elapsed:.3f} s; tools running at the signal: {kids}")
    return Interrupted(rc, elapsed, err, kids)


def assert_clean_interrupt(r: Interrupted, bound_s: float = 1.0) -> None:
    """Exit 130 within the bound, one line on stderr, no tool process group left."""
    assert r.returncode == 130, r.stderr
    assert r.seconds < bound_s, r.seconds
    assert "Traceback" not in r.stderr and r.stderr.strip().splitlines()[-1].startswith("trisect: interrupted")
    for pid in r.tools:
        assert not running_in_group(pid)
