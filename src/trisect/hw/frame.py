"""A whole frame through the RTL ray tracing unit `trisect_rtu` in Verilator (docs/unit.md
"Frame in Verilator"): the harness verif/frame/frame_cosim.cpp (core-file target `sim_rtu`)
puts a Dram-timed C++ memory behind the unit's AXI4 port, programs the camera over
AXI4-Lite, runs to done and reads the hit records back; this module builds it (cached by the
digest of its inputs and -G parameters), writes the memory image and the frame files, runs
it, and compares every pixel with `trisect render`.

    result = run_frame(scene, camera, 32, 24)             # FrameRun: records, JSON, times
    diff = compare(result, scene.render(camera, 32, 24))  # Comparison: differing pixels
    frame = as_frame(result, scene, camera)               # a trisect.Frame of the unit's records

The unit's parameters are the generated packages' localparam names (SimThreads,
CacheNodeSizeBytes, IuFold, ...); a named configuration (src/trisect/data/configs) becomes
-G overrides of the values it changes (`parameters_for`).
"""
from __future__ import annotations

import copy
import hashlib
import re
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Collection

import numpy as np

from trisect import _core, _regs
from trisect.config import ConfigError, core_dict, load_config, simulator_only
from trisect.camera import directions
from trisect.scene import Frame
from trisect._config import CONFIG, DESCRIPTORS
from trisect.errors import Interrupted, ToolFailed, UserError
from trisect.hw import sources, verilator
from trisect.hw.synth import process

TARGET = "sim_rtu"  # the top's RTL filesets + files_sim_frame
TOP = "trisect_rtu"
SCHEMA = "trisect.cosim/1"
RECORD_BYTES = 16
MISS = 0xFFFFFFFF
FILL = 0xA5A5A5A5            # the harness fills the result buffer with 0xa5 before a frame
PAGE = 4096
IMAGE_BASE = 0x0001_0000     # the first array; address 0 stays unused
CYCLES_PER_PIXEL_GUARD = 20_000  # --max-cycles default: far above any real frame
MEM_DATA_WIDTH = 256         # the top's MemDataWidth default (the contract)
MEM_ID_WIDTH = 4

# ---------------------------------------------------------------------------------------------
# parameters


def _camel(path: str) -> str:
    """config key path -> the generated packages' localparam name (tools/gen_config.py)."""
    return "".join(p.capitalize() for p in path.replace(".", "_").split("_"))


_PATHS = {_camel(p): p for p in DESCRIPTORS}  # localparam name -> configuration key


def config_path(param: str) -> str | None:
    """The configuration key whose generated localparam is `param` (CacheNodeMshrs ->
    cache.node.mshrs), None when no key is."""
    return _PATHS.get(param)


def _get(cfg: dict, path: str):
    v = cfg
    for p in path.split("."):
        v = v[p]
    return v


def unit_parameters(cfg: dict) -> dict[str, int]:
    """{localparam name: value} of every key of the unit's and the datapaths' packages
    (used_by "unit" or "rtl", not derived, integer-valued) under configuration `cfg`."""
    out = {}
    for path, d in DESCRIPTORS.items():
        if d["derived"] or not set(d["used_by"]) & {"unit", "rtl"} or d["type"] == "real":
            continue
        try:
            v = _get(cfg, path)
        except (KeyError, TypeError):  # a configuration holds the runtime keys; the rest is fixed
            v = _get(CONFIG, path)
        if d["type"] == "bool":
            v = int(bool(v))
        elif d["type"] == "choice":
            v = d["choices"].index(v)
        out[_camel(path)] = int(v)
    return out


def top_parameters() -> dict[str, str]:
    """{name: default text} of the parameters of rtl/trisect_rtu.sv (its #( ... ) list)."""
    path = sources.repo_root() / "rtl" / f"{TOP}.sv"
    if not path.is_file():
        raise UserError(f"{path} does not exist yet: the RTL top of the unit is not built")
    text = re.sub(r"//[^\n]*", "", path.read_text())
    m = re.search(rf"module\s+{TOP}\b.*?#\s*\((.*?)\)\s*\(", text, re.S)
    if not m:
        return {}
    return dict(re.findall(r"parameter\s+(?:int\s+unsigned\s+|int\s+|bit\s+|logic\s+)?(\w+)\s*=\s*([^,]+)",
                           m.group(1)))


def unparameterized(cfg: dict, known: Collection[str] | None = None) -> list[str]:
    """The settings of `cfg` that change a value for which the unit `trisect_rtu` has no
    parameter (`known`: its parameter names, default parsed from its source): the RTL builds
    only config/trisect.toml's value ("sim.cull_min_rays = 3 (the RTL has 2: no parameter of
    trisect_rtu)")."""
    base, want = unit_parameters(CONFIG), unit_parameters(cfg)
    changed = [k for k, v in want.items() if base.get(k) != v]
    if not changed:
        return []
    known = top_parameters() if known is None else known

    def show(c: dict, k: str) -> str:
        v = _get(c, _PATHS[k])
        return str(v).lower() if isinstance(v, bool) else str(v)

    return [f"{_PATHS[k]} = {show(cfg, k)} (the RTL has {show(CONFIG, k)}: no parameter of {TOP})"
            for k in changed if k not in known]


def not_in_rtl(cfg: dict, known: Collection[str] | None = None) -> list[str]:
    """Every setting of `cfg` the RTL does not implement, so simulator only: those of
    trisect.config.simulator_only and those the unit has no parameter for (`unparameterized`)."""
    return simulator_only(cfg) + unparameterized(cfg, known)


def hardware_config(name: str | None) -> dict:
    """The configuration `name` (named, a .toml path, or None: the default) that the RTL unit is
    built from; a UserError if it cannot be loaded or uses settings only the simulator has."""
    try:
        cfg = load_config(name)
    except ValueError as exc:
        raise UserError(str(exc)) from None
    only = not_in_rtl(cfg)
    if only:
        raise UserError(f"configuration {name}: the RTL does not implement {'; '.join(only)} "
                        "(simulator only: use trisect sim)")
    return cfg


def parameters_for(cfg: dict, known: Collection[str] | None = None) -> dict[str, int]:
    """-G overrides that make the unit `cfg`: the values that differ from config/trisect.toml.
    Each must be a parameter of the top (`known`, default: parsed from its source); a UserError
    otherwise (`unparameterized`)."""
    missing = unparameterized(cfg, known)
    if missing:
        raise UserError(f"the RTL does not implement {'; '.join(missing)} (simulator only: use trisect sim)")
    base, want = unit_parameters(CONFIG), unit_parameters(cfg)
    return {k: v for k, v in want.items() if base.get(k) != v}


def dram_timing(cfg: dict, clock_mhz: float | None = None) -> tuple[int, int]:
    """(latency cycles, millibytes per cycle) of the configuration's DRAM at the unit clock
    `clock_mhz` (default the configuration's sim.clock_mhz): cpp/sim/config.cpp's conversion,
    so the frame's memory is the simulator's."""
    c = copy.deepcopy(cfg)
    if clock_mhz is not None:
        c["sim"]["clock_mhz"] = float(clock_mhz)
    try:
        t = _core.sim_timing(core_dict(c))
    except ValueError as exc:  # a clock out of range, a latency of no cycle at this clock
        raise ConfigError(f"the DRAM timing at a {c['sim']['clock_mhz']:g} MHz unit clock: {exc}") from None
    return int(t["dram_latency_cycles"]), int(t["dram_millibytes_per_cycle"])


def stack_bytes(params: dict[str, int]) -> int:
    """Bytes of the spill area: Threads x TraversalStackDepth x entry bytes
    (rtl/trisect_stack_pkg.sv: the power of two >= 4 + 4 P + ceil(P / 8), P = rays per packet)."""
    full = {**unit_parameters(CONFIG), **params}
    p = full["SimPacketWidth"] ** 2
    used = 4 + 4 * p + (p + 7) // 8
    eb = 1 << (used - 1).bit_length()
    return full["SimThreads"] * full["TraversalStackDepth"] * eb


# ---------------------------------------------------------------------------------------------
# build


def build_frame(params: dict[str, int] | None = None, *, trace: bool = False, sv: list[Path] | None = None,
                netlist: bool = False, name: str | None = None, ldflags: str = "", log=print) -> Path:
    """The harness for the unit with -G `params`, cached in build/rtl/frame_<key> (or
    build/rtl/`name`); `trace` adds FST waveforms (--trace-fst). `sv` replaces the target's
    SystemVerilog (a stub, or with `netlist` a gate-level netlist, compiled unoptimized;
    `ldflags`: the libraries of its blocks). Otherwise optimized (Verilator -O3, gcc -O2): a
    frame runs millions of cycles."""
    params = dict(sorted((params or {}).items()))
    if TARGET not in sources.targets() and sv is None:
        raise UserError(f"rtl/trisect.core has no target {TARGET} (the RTL top {TOP} and its file list)")
    defines = {"FRAME_DATAW": params.get("MemDataWidth", MEM_DATA_WIDTH),
               "FRAME_IDW": params.get("MemIdWidth", MEM_ID_WIDTH), "FRAME_TRACE": int(trace)}
    key = hashlib.sha256(repr((params, trace, [str(p) for p in sv or []])).encode()).hexdigest()[:10]
    what = ", ".join(f"{k}={v}" for k, v in params.items()) or "configured parameters"
    log(f"  the unit's frame harness ({what}{', FST' if trace else ''}; a few minutes to build the first time)")
    try:
        return verilator.build(name or f"frame_{key}", TARGET, params=params, defines=defines, sv=sv, top=TOP,
                               opt="-O0" if netlist else "-O3", netlist=netlist,
                               flags=["-Wno-lint", "-Wno-style", *(() if netlist else verilator.FAST_MAKEFLAGS),
                                      *(["--trace-fst", "--trace-structs"] if trace else [])],
                               ldflags=" ".join(f for f in ["-lz" if trace else "", ldflags] if f), log=log)
    except ToolFailed as exc:
        raise ToolFailed(f"verilator build of the frame harness failed: {exc}") from None


# ---------------------------------------------------------------------------------------------
# memory image and frame file


def _up(x: int, a: int) -> int:
    return (x + a - 1) // a * a


@dataclass
class Layout:
    node_base: int
    tri_index_base: int
    vertex_base: int
    stack_base: int
    stack_bytes: int
    result_base: int


def layout(image: dict, width: int, height: int, stack: int) -> Layout:
    """Base addresses: the three arrays, the stack spill area and the result buffer, each on
    its own 4 KB pages, one after the other from IMAGE_BASE."""
    a = IMAGE_BASE
    bases = []
    for key in ("nodes", "tri_indices", "vertices"):
        bases.append(a)
        a = _up(a + max(1, len(image[key])), PAGE)
    stack_base = a
    a = _up(a + max(1, stack), PAGE)
    if a + width * height * RECORD_BYTES >= 1 << 32:
        raise UserError(f"the memory image and a {width}x{height} result buffer do not fit 32-bit addresses")
    return Layout(*bases, stack_base, stack, a)


def registers(camera_frame: dict, width: int, height: int, lay: Layout, counts: dict[str, int]) -> dict[str, int]:
    """Configuration words by name (generated register map): frame size, camera vectors
    (binary32 bits), bases (LO/HI), scene sizes. Registers the map does not have (yet) are
    left out."""
    def bits(v) -> list[int]:
        return [int(x) for x in np.asarray(v, dtype=np.float32).view(np.uint32)]

    r = {"FRAME_WIDTH": width, "FRAME_HEIGHT": height}
    for vec, name in (("origin", "ORIGIN"), ("dir00", "DIR00"), ("dx", "DIR_DX"), ("dy", "DIR_DY")):
        for axis, b in zip("XYZ", bits(camera_frame[vec])):
            r[f"{name}_{axis}"] = b
    for name, base in (("NODE_BASE", lay.node_base), ("TRI_INDEX_BASE", lay.tri_index_base),
                       ("VERTEX_BASE", lay.vertex_base), ("RESULT_BASE", lay.result_base),
                       ("STACK_BASE", lay.stack_base)):
        r[f"{name}_LO"], r[f"{name}_HI"] = base & 0xFFFFFFFF, base >> 32
    r.update(counts)
    return {k: v for k, v in r.items() if k in config_words()}


def scene_bound(coords) -> int:
    """SCENE_BOUND: the binary32 bits of the largest |coordinate| of the scene's bounding box
    (a (lo, hi) pair, or any array of coordinates, e.g. the vertex array), NaN as +inf:
    model::frustum_magnitude's bound, which the frustum planes' margin needs."""
    flat = np.concatenate([np.asarray(c, dtype=np.float32).ravel() for c in coords]) \
        if isinstance(coords, tuple) else np.asarray(coords, dtype=np.float32).ravel()
    mags = flat.view(np.uint32) & np.uint32(0x7FFFFFFF)
    return int(np.minimum(mags, np.uint32(0x7F800000)).max(initial=0))


def config_words() -> set[str]:
    """Names of the configuration words of the register map (trisect._regs, generated)."""
    return {w[1] for w in _regs.WORDS if w[2] == "RW"}


# ---------------------------------------------------------------------------------------------
# run


def error_name(code: int) -> str:
    for name, d in _regs.ERROR_CODES.items():
        if d["value"] == code:
            return name
    return f"code {code}"


@dataclass
class FrameRun:
    """One harness run: the records as the unit left them (uint32 (height, width, 4): t, u, v
    bits, BVH-order triangle), the harness's JSON, wall times."""
    width: int
    height: int
    records: np.ndarray | None
    result: dict
    exit_code: int
    seconds: float
    registers: dict[str, int]
    log: Path
    tri_id: np.ndarray | None = None

    @property
    def status(self) -> str:
        return self.result["status"]

    @property
    def error(self) -> str:
        """The error code's name (trisect._regs), "NONE" without an error."""
        return error_name(self.result["error_code"])


def run_frame(scene=None, camera=None, width: int = 32, height: int = 24, *, image: dict | None = None,
              camera_frame: dict | None = None, params: dict[str, int] | None = None, exe: Path | None = None,
              dram: tuple[int, int] | None = None, backpressure: int = 0, extra_latency: int = 0,
              jitter_seed: int = 1, reset_at: int = 0, max_cycles: int | None = None,
              wave: tuple[int, int] | None = None, wave_file: Path | None = None,
              reg_overrides: dict[str, int] | None = None, expect_error: str | None = None,
              progress=None, log=print, label: str = "frame") -> FrameRun:
    """Runs one frame. The memory image is `scene.memory_image()` (or `image`: nodes,
    tri_indices, vertices bytes), the camera `camera.frame(width, height)` (or
    `camera_frame`). `dram` = (latency cycles, millibytes per cycle), default the configured
    DRAM at sim.clock_mhz. backpressure / extra_latency / jitter_seed: random AXI stalls and
    extra burst latency. reset_at: reset after that many cycles of the frame, then restart.
    reg_overrides: configuration words replaced after the computed ones (error tests).
    progress(cycles, records_written, pixels) is called about every 0.2 s."""
    if image is None:
        image = scene.memory_image()
    if camera_frame is None:
        camera_frame = camera.frame(width, height)
    params = dict(params or {})
    if exe is None:
        exe = build_frame(params, trace=wave is not None, log=log)
    lat, cap = dram or dram_timing(CONFIG)
    lay = layout(image, width, height, stack_bytes(params))
    counts = {"SCENE_NODES": len(image["nodes"]) // CONFIG["bvh"]["node_bytes"],
              "SCENE_TRIANGLES": len(image["tri_indices"]) // CONFIG["bvh"]["index_bytes"],
              "SCENE_VERTICES": len(image["vertices"]) // CONFIG["bvh"]["vertex_bytes"],
              "SCENE_BOUND": scene_bound(scene.bounds if scene is not None else
                                         np.frombuffer(image["vertices"], dtype="<f4"))}
    regs = registers(camera_frame, width, height, lay, counts)
    for k, v in (reg_overrides or {}).items():
        if k not in config_words():
            raise UserError(f"{k} is not a configuration register of the map (config/registers.toml)")
        regs[k] = int(v) & 0xFFFFFFFF
    runs = verilator.build_root() / "runs"
    runs.mkdir(parents=True, exist_ok=True)
    log_path = runs / f"{label}.log"
    with tempfile.TemporaryDirectory(prefix="frame_", dir=runs) as tmp:
        tmp = Path(tmp)
        lines = [f"# {label}: {width}x{height}"]
        for key, base in (("nodes", lay.node_base), ("tri_indices", lay.tri_index_base),
                          ("vertices", lay.vertex_base)):
            (tmp / f"{key}.bin").write_bytes(bytes(image[key]))
            lines.append(f"load {base:#x} {tmp / f'{key}.bin'}")
        lines += [f"reg {k} {v:#x}" for k, v in regs.items()]
        lines.append(f"stack {lay.stack_base:#x} {lay.stack_bytes}")
        lines.append(f"result {lay.result_base:#x} {width} {height}")
        (tmp / "frame.txt").write_text("\n".join(lines) + "\n")
        rec_path, json_path, prog_path = tmp / "records.bin", tmp / "result.json", tmp / "progress.txt"
        cmd = [str(exe), "--frame", str(tmp / "frame.txt"), "--records", str(rec_path), "--json", str(json_path),
               "--dram-latency", str(lat), "--dram-cap", str(cap),
               "--max-cycles", str(max_cycles or CYCLES_PER_PIXEL_GUARD * width * height + 2_000_000)]
        if backpressure or extra_latency:
            cmd += ["--backpressure", str(backpressure), "--extra-latency", str(extra_latency),
                    "--jitter-seed", str(jitter_seed)]
        if reset_at:
            cmd += ["--reset-at", str(reset_at)]
        if expect_error:
            if expect_error not in _regs.ERROR_CODES:
                raise UserError(f"unknown error code {expect_error!r} (one of {', '.join(_regs.ERROR_CODES)})")
            cmd += ["--expect-error", str(_regs.ERROR_CODES[expect_error]["value"])]
        if wave is not None:
            cmd += ["--wave", f"{wave[0]}:{wave[1]}", "--wave-file", str(Path(wave_file or "frame.fst").resolve())]
        log("  $ " + " ".join(cmd))
        rc, secs = _run(cmd, log_path, prog_path, width * height, progress)
        if not json_path.exists():
            tail = "\n".join(log_path.read_text(errors="replace").splitlines()[-15:])
            raise ToolFailed(f"the frame harness wrote no result (exit {rc}); log {log_path}:\n{tail}")
        import json

        result = json.loads(json_path.read_text())
        if result.get("schema") != SCHEMA:
            raise ToolFailed(f"{json_path}: schema {result.get('schema')!r}, expected {SCHEMA!r}")
        records = None
        if rec_path.exists():
            records = np.fromfile(rec_path, dtype="<u4").reshape(height, width, 4)
    tri_id = np.asarray(image["tri_id"]) if "tri_id" in image else None
    return FrameRun(width, height, records, result, rc, secs, regs, log_path, tri_id)


def _run(cmd: list[str], log_path: Path, prog_path: Path, pixels: int, progress) -> tuple[int, float]:
    """The harness with stdout in the log and its progress lines (stderr) in `prog_path`; Ctrl-C
    kills it (hw.synth.process) and raises KeyboardInterrupt."""
    t0 = time.time()
    last = [0]

    def tick():
        if progress is None:
            return
        try:
            with open(prog_path, "rb") as f:
                f.seek(max(0, f.seek(0, 2) - 200))
                tail = f.read().decode(errors="replace").splitlines()
        except OSError:
            return
        for line in reversed(tail):
            parts = line.split()
            if len(parts) == 4 and parts[0] == "progress":
                cyc, done = int(parts[1]), int(parts[2])
                if (cyc, done) != last[0]:
                    last[0] = (cyc, done)
                    progress(cyc, done, pixels)
                return

    with open(log_path, "w") as out, open(prog_path, "w") as err:
        p = process._start(cmd, stdout=out, stderr=err)
        rc = process._wait(p, on_tick=tick)
    if rc < 0:
        raise ToolFailed(f"the frame harness died (signal {-rc}); log {log_path}")
    with open(prog_path, errors="replace") as f:  # anything but progress lines is a message
        extra = [ln for ln in f.read().splitlines() if not ln.startswith("progress ")]
    if extra:
        with open(log_path, "a") as out:
            out.write("\n".join(extra) + "\n")
    if rc == 2:
        raise UserError("frame harness: " + " ".join(extra[-3:] or ["bad arguments"]))
    if rc == 130:
        raise Interrupted()
    return rc, time.time() - t0


# ---------------------------------------------------------------------------------------------
# comparison with trisect render


@dataclass
class Comparison:
    pixels: int
    differing: int
    not_written: int
    hit_differs: int
    triangle_differs: int
    t_differs: int
    uv_differs: int
    examples: list[dict] = field(default_factory=list)


def unit_triangles(run: FrameRun, tri_id: np.ndarray | None = None) -> np.ndarray:
    """Original face index of each record (-1 for a miss or an invalid index), int64 (h, w)."""
    tri_id = run.tri_id if tri_id is None else tri_id
    prim = run.records[..., 3].astype(np.int64)
    out = np.full(prim.shape, -1, dtype=np.int64)
    ok = (prim != MISS) & (prim < len(tri_id))
    out[ok] = np.asarray(tri_id, dtype=np.int64)[prim[ok]]
    out[(prim != MISS) & ~ok] = -2  # an index outside the scene: a difference of its own
    return out


def compare(run: FrameRun, frame, camera_frame: dict | None = None, examples: int = 10) -> Comparison:
    """Every pixel's record (hit, t, u, v, triangle) against a trisect.Frame of `trisect render`
    (same camera and size): t, u, v bit for bit; u and v only for hits (a miss record's u, v are
    not specified); a record never written counts as differing."""
    rec = run.records
    h, w = run.height, run.width
    tri = unit_triangles(run)
    unit_hit = rec[..., 3] != MISS
    ref_t = np.asarray(frame.t, dtype=np.float32).view(np.uint32)
    ref_u = np.asarray(frame.u, dtype=np.float32).view(np.uint32)
    ref_v = np.asarray(frame.v, dtype=np.float32).view(np.uint32)
    ref_tri = np.asarray(frame.triangle_id, dtype=np.int64)
    ref_hit = np.asarray(frame.hit, dtype=bool)
    unwritten = np.all(rec == FILL, axis=-1)
    d_hit = unit_hit != ref_hit
    d_tri = tri != np.where(ref_hit, ref_tri, -1)
    d_t = rec[..., 0] != ref_t
    both = unit_hit & ref_hit
    d_uv = both & ((rec[..., 1] != ref_u) | (rec[..., 2] != ref_v))
    bad = unwritten | d_hit | d_tri | d_t | d_uv
    ex = []
    for y, x in zip(*np.nonzero(bad)):
        if len(ex) >= examples:
            break
        e = {"x": int(x), "y": int(y), "written": not bool(unwritten[y, x]),
             "unit": {"t": _f(rec[y, x, 0]), "u": _f(rec[y, x, 1]), "v": _f(rec[y, x, 2]),
                      "bvh_triangle": int(rec[y, x, 3]), "triangle": int(tri[y, x]),
                      "bits": [f"{int(b):08x}" for b in rec[y, x]]},
             "render": {"hit": bool(ref_hit[y, x]), "t": float(frame.t[y, x]), "u": float(frame.u[y, x]),
                        "v": float(frame.v[y, x]), "triangle": int(ref_tri[y, x]),
                        "bits": [f"{int(ref_t[y, x]):08x}", f"{int(ref_u[y, x]):08x}", f"{int(ref_v[y, x]):08x}"]}}
        if camera_frame is not None:
            e["ray"] = ray_of(camera_frame, int(x), int(y))
        ex.append(e)
    return Comparison(h * w, int(bad.sum()), int(unwritten.sum()), int(d_hit.sum()), int((d_tri & ~d_hit).sum()),
                      int(d_t.sum()), int(d_uv.sum()), ex)


def _f(b) -> float:
    return float(np.array([b], dtype=np.uint32).view(np.float32)[0])


def ray_of(camera_frame: dict, x: int, y: int) -> dict:
    """The pixel's primary ray as the unit computes it (trisect.camera.directions), for reports."""
    frame = {k: np.asarray(camera_frame[k], dtype=np.float32) for k in ("origin", "dir00", "dx", "dy")}
    d = directions(frame, x, y)
    return {"origin": [float(a) for a in frame["origin"]], "d": [float(a) for a in d],
            "d_bits": [f"{int(b):08x}" for b in d.view(np.uint32)]}


def as_frame(run: FrameRun, scene, camera):
    """A trisect.Frame of the unit's records (original face indices), for trisect.shade."""
    rec = run.records
    tri = unit_triangles(run)
    hit = tri >= 0
    t = rec[..., 0].copy().view(np.float32)
    u = np.where(hit, rec[..., 1].copy().view(np.float32), np.float32(0))
    v = np.where(hit, rec[..., 2].copy().view(np.float32), np.float32(0))
    return Frame(hit=hit, t=t, u=u.astype(np.float32), v=v.astype(np.float32), triangle_id=np.where(hit, tri, -1),
                 camera=camera, width=run.width, height=run.height, stats=dict(run.result.get("counters", {})),
                 seconds=run.seconds)


# The unit's counter registers and the simulator's statistics of the same quantity (each
# counter's `stat` in config/registers.toml; BUSY_CYCLES is the frame's cycles, compared apart).
SIM_COUNTERS = {name: c["stat"] for name, c in _regs.COUNTERS.items() if c["stat"] and c["source"] == "input"}


def against_simulator(run: FrameRun, sim_stats: dict) -> dict[str, tuple[int, int]]:
    """{quantity: (RTL, simulator)}: the frame's cycles and every counter both report, from
    the run and from `trisect sim`'s statistics of the same frame at the same DRAM timing."""
    rtl = run.result["counters"]
    out = {"cycles": (int(run.result["cycles"]), int(sim_stats["cycles"]))}
    out.update({k: (int(rtl[k]), int(sim_stats[v])) for k, v in SIM_COUNTERS.items()})
    return out


def stats_json(run: FrameRun, cmp: Comparison | None, label: str, params: dict[str, int], config: str | None,
               dram: tuple[int, int], simulator: dict[str, tuple[int, int]] | None = None) -> dict:
    """The --stats JSON: every counter, cycles, cycles per second, the comparison."""
    r = run.result
    out = {"scene": label, "width": run.width, "height": run.height, "config": config or "default",
           "parameters": params, "dram_latency_cycles": dram[0], "dram_millibytes_per_cycle": dram[1],
           "status": r["status"], "error": error_name(r["error_code"]), "cycles": r["cycles"], "counters": r["counters"],
           "axi": r["axi"], "options": r["options"], "wall_seconds": run.seconds,
           "sim_seconds": r["sim_seconds"], "cycles_per_second": r["cycles_per_second"],
           "harness_pass": r["pass"], "protocol_errors": r["protocol_errors"],
           "first_problem": r["first_mismatch"], "reset": r["reset"]}
    if cmp is not None:
        out["compare"] = {"pixels": cmp.pixels, "differing_pixels": cmp.differing, "not_written": cmp.not_written,
                          "hit_differs": cmp.hit_differs, "triangle_differs": cmp.triangle_differs,
                          "t_differs": cmp.t_differs, "uv_differs": cmp.uv_differs, "examples": cmp.examples}
    if simulator is not None:
        out["simulator"] = {"equal": all(a == b for a, b in simulator.values()),
                            "values": {k: {"rtl": a, "sim": b} for k, (a, b) in simulator.items()}}
    return out

