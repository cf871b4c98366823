"""Verilator builds of the co-simulation harnesses, cached in build/rtl/<name>/.

A build is reused while its inputs are unchanged: the verilator command line, the Verilator
version and the contents of every file of the core-file target (headers included,
`sources.rtl_digest`). Concurrent runs share the cache; a lock lets one builder per harness
work at a time. Builds and harness runs go through `hw.synth.process`, which kills the tool's
whole process group on Ctrl-C.
"""
from __future__ import annotations

import fcntl
import hashlib
import shutil
import time
from pathlib import Path

from trisect.errors import ToolFailed, UserError
from trisect.hw import sources
from trisect.hw.synth.process import run_capture, run_logged

BUILD_DIR = Path("build") / "rtl"
# The harnesses compare bits with the C++ model: no contraction, no fast math.
CXXFLAGS = "-std=c++20 -O2 -ffp-contract=off -fno-fast-math"
# --x-assign/--x-initial unique: registers without reset start random (seeded by the
# harness), so an undefined value that reaches an output is a mismatch.
CHECK_FLAGS = ("--x-assign", "unique", "--x-initial", "unique", "--assert", "-Wno-fatal")
# A netlist's C++ compiled without optimization (gcc -O0 compiles it about 4x faster).
NETLIST_MAKEFLAGS = ("-MAKEFLAGS", "OPT_FAST=-O0 OPT_SLOW=-O0 OPT_GLOBAL=-O0")
# A model that runs millions of cycles: its per-cycle code at gcc -O2 instead of Verilator's
# -Os (the unit's frame: 1.6x the simulated cycles per second, office 256x192).
FAST_MAKEFLAGS = ("-MAKEFLAGS", "OPT_FAST=-O2")


def build_root() -> Path:
    return sources.repo_root() / BUILD_DIR


def verilator() -> str:
    exe = shutil.which("verilator")
    if exe is None:
        raise UserError("verilator not found on PATH (Debian: apt-get install verilator)")
    return exe


def version() -> str:
    return run_capture([verilator(), "--version"], timeout=30).strip()


def param_args(params: dict[str, int]) -> list[str]:
    """-G<name>=<value> for each RTL parameter."""
    return [f"-G{k}={int(v)}" for k, v in params.items()]


def build(name: str, target: str, *, params: dict[str, int] | None = None,
          defines: dict[str, int] | None = None, sv: list[Path] | None = None,
          cpp: list[Path] | None = None, top: str | None = None, netlist: bool = False,
          opt: str = "-O1", flags: list[str] | tuple = (), ldflags: str = "", log=print) -> Path:
    """`verilator --cc --exe --build` of core-file `target` into build/rtl/<name>; returns the
    executable. `params` become -G parameters, `defines` -D macros of the C++; `sv` (e.g. a
    gate-level netlist) or `cpp` (another driver) replace the target's SystemVerilog or C++
    sources, `top` its toplevel. `netlist`: the sources are a cell netlist, compiled without
    optimization (gcc -O0 compiles its C++ about 4x faster; a run of a netlist is short).
    `opt` is Verilator's optimization level, `flags` more Verilator options (e.g. --trace-fst),
    `ldflags` more linker flags."""
    root = sources.repo_root()
    out = build_root() / name
    exe = out / name
    sv = list(sv) if sv is not None else sources.sources(target, "systemVerilogSource")
    cpp = list(cpp) if cpp is not None else sources.sources(target, "cppSource")
    top = top or sources.toplevel(target)
    include_dirs = sorted({p.parent for p in sources.sources(target, include_files=True)
                           if p.suffix == ".hpp"} | {root / "cpp"})
    cflags = " ".join([CXXFLAGS, *(f"-I{d}" for d in include_dirs),
                       *(f"-D{k}={v}" for k, v in (defines or {}).items())])
    cmd = [verilator(), "--cc", "--exe", "--build", opt, *CHECK_FLAGS, "-j", "2", *flags,
           *(NETLIST_MAKEFLAGS if netlist else []),
           *param_args(params or {}), "--Mdir", str(out), "--top-module", top, "-o", name,
           *map(str, sv), *map(str, cpp), "-CFLAGS", cflags, "-LDFLAGS", " ".join(["-pthread", *ldflags.split()])]
    h = hashlib.sha256("\0".join([version(), *cmd]).encode())
    h.update(sources.rtl_digest(target).encode())
    for f in [*sv, *cpp]:  # replacements are not part of the target's digest
        h.update(f.read_bytes())
    _build_cached(name, out, exe, cmd, h.hexdigest(), log)
    return exe


def build_lib(name: str, sv: list[Path], *, flags: list[str] | tuple = (), log=print) -> tuple[Path, Path]:
    """The netlist module `name` (in `sv`) verilated on its own into a library (--lib-create):
    build/rtl/<name>/lib<name>.a and the wrapper <name>.sv, a module of the same name and
    ports that a larger model instantiates in its place (docs/synthesis.md, the whole unit).
    Compiled unoptimized, as netlists are. Cached like `build`: the command line and the
    contents of `sv` (a file that only names the digest of the folder `flags` point -y to
    belongs there)."""
    out = build_root() / name
    cmd = [verilator(), "--cc", "--build", "-O1", *CHECK_FLAGS, "-Wno-lint", "-Wno-style", "-j", "2", *flags,
           *NETLIST_MAKEFLAGS,
           "--lib-create", name, "--top-module", name, "--Mdir", str(out), *map(str, sv)]
    h = hashlib.sha256("\0".join([version(), *cmd]).encode())
    for f in sv:
        h.update(f.read_bytes())
    _build_cached(name, out, out / f"lib{name}.a", cmd, h.hexdigest(), log)
    return out / f"lib{name}.a", out / f"{name}.sv"


def _build_cached(name: str, out: Path, product: Path, cmd: list[str], digest: str, log) -> None:
    """Run `cmd` (a Verilator build in `out` making `product`) unless `product` was built
    from the same inputs (`digest`); one builder per name at a time."""
    root = sources.repo_root()
    stamp = out / "inputs.sha256"
    out.mkdir(parents=True, exist_ok=True)
    with open(out.parent / f".{name}.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if product.exists() and stamp.exists() and stamp.read_text() == digest:
            return
        stamp.unlink(missing_ok=True)
        # Inputs changed: compile from scratch. make's dependency files of the last build may
        # name headers that no longer exist (make then stops), and objects are cheap to redo.
        for f in [*out.glob("*.d"), *out.glob("*.o"), *out.glob("*.a")]:
            f.unlink()
        log(f"  building {name} (verilator, cached in {out.relative_to(root)})")
        t0 = time.perf_counter()
        try:
            run_logged(["nice", "-n", "10", *cmd], out / "build.log", f"verilator {name}", cwd=root)
        except ToolFailed as exc:
            raise ToolFailed(f"verilator build of {name} failed: {exc}") from None
        stamp.write_text(digest)
        log(f"  built {name} in {time.perf_counter() - t0:.0f} s")
