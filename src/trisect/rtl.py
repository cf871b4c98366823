"""`trisect rtl`: lint, co-simulation and resource report of the SystemVerilog intersection
unit and traversal node step (rtl/), driving Verilator. Needs a checkout (the RTL and harness sources) and
`verilator` on PATH.

    trisect rtl lint                    # verilator --lint-only -Wall, every configuration
    trisect rtl cosim [--full]          # FP-unit, IU and TU-step harnesses against the C++ model
    trisect rtl resources               # FP units instantiated per configuration vs paper
    trisect rtl capture SCENE -o FILE   # ray/triangle pairs from a rendered scene

Harness builds are cached in build/h3-rtl/<name> (rebuilt when a source or flag changes).
"""
from __future__ import annotations

import fcntl
import hashlib
import json
import os
import shutil
import subprocess
import sys
import time
import xml.etree.ElementTree as ET
from pathlib import Path

from trisect._config import CONFIG

# Every IU configuration the project ships: (Fold, Cull).
CONFIGS = ((1, 1), (1, 0), (2, 1), (2, 0))
PAPER = {"multipliers": 24, "adders": 23, "dividers": 6}
RTL_FILES = ("fp_pkg.sv", "trisect_pipe.sv", "trisect_fifo.sv", "fp_add.sv", "fp_mul.sv",
             "fp_rec.sv", "fp_cmp.sv", "cross3.sv", "dot3.sv", "iu.sv")
# The traversal unit's node step (its own top; the IU's sources do not include it).
TU_FILES = ("tu_step.sv",)
MODEL_CPP = ("fp32.cpp", "fp32_verify.cpp", "intersect.cpp")
STREAM_WORDS = 18  # ray o,d,tmin,tmax; v0,v1,v2; id (little-endian uint32 each)

# Full counts (docs/rtl.md) and the fast subset of the default test suite. 11.2 M random IU
# requests with 10 % culling = >= 10^7 random ray/triangle pairs (+ the scene streams).
FULL = {"fp_random": 10_000_000, "rec_exps": "1,2,64,126,127,128,200,253,254",
        "iu_random": 11_200_000, "iu_perf": 10_000, "stream_rays": 40_000, "tu_random": 10_000_000}
FAST = {"fp_random": 300_000, "rec_exps": "127", "iu_random": 100_000, "iu_perf": 2_000,
        "stream_rays": 2_000, "tu_random": 100_000}


def repo_root() -> Path:
    root = Path(__file__).resolve().parents[2]
    if not (root / "rtl" / "iu.sv").exists():
        from trisect.errors import UserError
        raise UserError(f"the RTL sources are not beside this package ({root}/rtl): "
                        "run from a source checkout")
    return root


def build_root() -> Path:
    return repo_root() / "build" / "h3-rtl"


def verilator() -> str:
    exe = shutil.which("verilator")
    if exe is None:
        from trisect.errors import UserError
        raise UserError("verilator not found on PATH (Debian: apt-get install verilator)")
    return exe


def rtl_sources(root: Path | None = None) -> list[Path]:
    root = root or repo_root()
    return ([root / "rtl" / "lint.vlt", root / "generated" / "trisect_pkg.sv"]
            + [root / "rtl" / f for f in RTL_FILES])


def tu_sources(root: Path | None = None) -> list[Path]:
    root = root or repo_root()
    units = ("fp_pkg.sv", "trisect_pipe.sv", "fp_add.sv", "fp_mul.sv", "fp_cmp.sv")
    return ([root / "rtl" / "lint.vlt", root / "generated" / "trisect_pkg.sv"]
            + [root / "rtl" / f for f in units + TU_FILES])


def iu_latency(fold: int, cfg: dict = CONFIG) -> int:
    """Cycles from acceptance (in_valid_i && in_ready_o) to out_valid_o with an empty output
    FIFO; the formula of rtl/iu.sv (TNorm + RecWait + Mul + Add + Cmp, + 1 for the FIFO)."""
    iu = cfg["iu"]
    a, m, r, c = iu["add_stages"], iu["mul_stages"], iu["rec_stages"], iu["cmp_stages"]
    t_norm = (a) + (m + a) + (m + 2 * a)
    rec_wait = 1 if (fold == 2 and r == 0) else r
    return t_norm + rec_wait + m + a + c + 1


def _gparams(fold: int, cull: int) -> list[str]:
    return [f"-GFold={fold}", f"-GCull={cull}"]


def lint(fold: int | None, cull: int | None) -> tuple[bool, str]:
    """verilator -Wall of one IU configuration, or of the TU node step (fold None)."""
    root = repo_root()
    if fold is None:
        cmd = [verilator(), "--lint-only", "-Wall", "--top-module", "tu_step", *map(str, tu_sources(root))]
    else:
        cmd = [verilator(), "--lint-only", "-Wall", *_gparams(fold, cull), "--top-module", "iu",
               *map(str, rtl_sources(root))]
    p = subprocess.run(cmd, capture_output=True, text=True, cwd=root)
    return p.returncode == 0 and not p.stderr.strip(), p.stderr


def _build(name: str, top: str, sv: list[Path], cpp: list[Path], defines: list[str],
           gparams: list[str], log=print) -> Path:
    """Verilator --cc --exe --build into build/h3-rtl/<name>; cached by a hash of inputs."""
    root = repo_root()
    out = build_root() / name
    exe = out / f"{name}"
    cflags = (f"-std=c++20 -O2 -ffp-contract=off -fno-fast-math -I{root / 'cpp'} "
              f"-I{root / 'generated'} " + " ".join(f"-D{d}" for d in defines))
    cmd = [verilator(), "--cc", "--exe", "--build", "-O1", "--x-assign", "unique",
           "--x-initial", "unique", "--assert", "-Wno-fatal", "-j", "2", *gparams,
           "--Mdir", str(out), "--top-module", top, "-o", name,
           *map(str, sv), *map(str, cpp), "-CFLAGS", cflags, "-LDFLAGS", "-pthread"]
    h = hashlib.sha256(" ".join(cmd).encode())
    for f in [*sv, *cpp, *sorted((root / "cpp" / "model").glob("*.hpp")),
              *sorted((root / "cpp" / "bvh").glob("*.hpp")), *sorted((root / "verif").glob("*.hpp")),
              root / "generated" / "trisect_config.hpp"]:
        h.update(f.read_bytes())
    stamp = out / "inputs.sha256"
    out.mkdir(parents=True, exist_ok=True)
    # concurrent test runs share the cache: one builder at a time per harness
    with open(out.parent / f".{name}.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if exe.exists() and stamp.exists() and stamp.read_text() == h.hexdigest():
            return exe
        stamp.unlink(missing_ok=True)
        log(f"  building {name} (verilator, cached in {out.relative_to(root)})")
        t0 = time.perf_counter()
        p = subprocess.run(["nice", "-n", "10", *cmd], capture_output=True, text=True, cwd=root)
        if p.returncode != 0:
            raise RuntimeError(f"verilator build of {name} failed:\n{p.stdout[-4000:]}\n{p.stderr[-4000:]}")
        stamp.write_text(h.hexdigest())
        log(f"  built {name} in {time.perf_counter() - t0:.0f} s")
    return exe


def build_fp(log=print, stages=None) -> Path:
    """FP harness; `stages` = (add, mul, rec, cmp) overrides the configured depths."""
    root = repo_root()
    sv = rtl_sources(root) + [root / "verif" / "fp" / "fp_cosim_top.sv"]
    cpp = [root / "verif" / "fp" / "fp_cosim.cpp"] + [root / "cpp" / "model" / f for f in MODEL_CPP]
    name, gp = "fp_cosim", []
    if stages is not None:
        name += "_s" + "".join(map(str, stages))
        gp = [f"-G{k}Stages={v}" for k, v in zip(("Add", "Mul", "Rec", "Cmp"), stages)]
    return _build(name, "fp_cosim_top", sv, cpp, [], gp, log)


# Non-default pipeline depths exercised by the full run (the Stages parameters and the
# Fold-2 RecStages = 0 path): add, mul, rec, cmp.
ALT_STAGES = (1, 1, 0, 1)


def stage_cfg(stages) -> dict:
    """The configuration with the IU's (add, mul, rec, cmp) pipeline depths replaced."""
    a, m, r, c = stages
    return {"iu": {**CONFIG["iu"], "add_stages": a, "mul_stages": m, "rec_stages": r,
                   "cmp_stages": c}}


def build_iu(fold: int, cull: int, log=print, stages=None) -> Path:
    root = repo_root()
    cpp = [root / "verif" / "iu" / "iu_cosim.cpp"] + [root / "cpp" / "model" / f for f in MODEL_CPP]
    defines = [f"IU_FOLD={fold}", f"IU_CULL={cull}", f"IU_TAG_BITS={CONFIG['iu']['tag_bits']}"]
    name, gp = f"iu_cosim_f{fold}c{cull}", _gparams(fold, cull)
    if stages is not None:
        name += "_s" + "".join(map(str, stages))
        gp += [f"-G{k}Stages={v}" for k, v in zip(("Add", "Mul", "Rec", "Cmp"), stages)]
    return _build(name, "iu", rtl_sources(root), cpp, defines, gp, log)


def build_tu(log=print) -> Path:
    root = repo_root()
    cpp = [root / "verif" / "tu" / "tu_cosim.cpp"] + [root / "cpp" / "model" / f for f in MODEL_CPP]
    return _build("tu_cosim", "tu_step", tu_sources(root), cpp, [], [], log)


# ---- resource report ------------------------------------------------------------------------
def resources(fold: int, cull: int) -> dict:
    """FP units instantiated in the elaborated IU (Verilator --xml-only cell tree), by stage."""
    root = repo_root()
    out = build_root() / f"xml_f{fold}c{cull}"
    out.mkdir(parents=True, exist_ok=True)
    cmd = [verilator(), "--xml-only", *_gparams(fold, cull), "--Mdir", str(out),
           "--top-module", "iu", *map(str, rtl_sources(root))]
    p = subprocess.run(cmd, capture_output=True, text=True, cwd=root)
    if p.returncode != 0:
        raise RuntimeError(f"verilator --xml-only failed:\n{p.stderr}")
    tree = ET.parse(out / "Viu.xml")
    cells = tree.getroot().find(".//cells")
    counts: dict[str, dict[str, int]] = {}

    def walk(cell, ancestors):
        sub = cell.get("submodname", "")
        kind = next((k for k in ("fp_mul", "fp_add", "fp_rec", "fp_cmp") if sub.startswith(k)), None)
        if kind:
            if any(a.startswith(("cross3", "dot3")) for a in ancestors):
                stage = "core"
            elif cell.get("name") in ("u_e1", "u_e2", "u_t", "u_e2t"):
                stage = "preprocess"
            elif cell.get("name") in ("u_add_p2", "u_add_d", "u_lt0"):
                stage = "cull"
            else:
                stage = "normalize"
            counts.setdefault(kind, {}).setdefault(stage, 0)
            counts[kind][stage] += 1
            return  # the units' own sub-cells are pipeline registers
        for child in cell.findall("cell"):
            walk(child, ancestors + [sub])

    for top in cells.findall("cell"):
        walk(top, [])
    tot = {k: sum(v.values()) for k, v in counts.items()}
    return {"fold": fold, "cull": cull, "by_stage": counts,
            "multipliers": tot.get("fp_mul", 0), "adders": tot.get("fp_add", 0),
            "rec": tot.get("fp_rec", 0), "comparators": tot.get("fp_cmp", 0),
            "core_multipliers": counts.get("fp_mul", {}).get("core", 0),
            "pre_core_adders": counts.get("fp_add", {}).get("core", 0)
            + counts.get("fp_add", {}).get("preprocess", 0)}


def resources_table(rows: list[dict]) -> str:
    lines = ["| config | multipliers (core / total) | adders+subtractors (pre+core / total) "
             "| REC | comparators (cull) | cull extra adders |",
             "|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| Fold {r['fold']}, Cull {'on' if r['cull'] else 'off'} | "
                     f"{r['core_multipliers']} / {r['multipliers']} | "
                     f"{r['pre_core_adders']} / {r['adders']} | {r['rec']} | {r['comparators']} "
                     f"({r['by_stage'].get('fp_cmp', {}).get('cull', 0)}) | "
                     f"{r['by_stage'].get('fp_add', {}).get('cull', 0)} |")
    lines.append(f"| paper (unfolded pre+core) | {PAPER['multipliers']} | {PAPER['adders']} | "
                 f"{PAPER['dividers']} dividers | - | - |")
    return "\n".join(lines)


# ---- ray/triangle streams from real scenes ---------------------------------------------------
def capture_stream(scene: str, rays: int, out: Path, seed: int = 1) -> int:
    """Pairs a traversal would test on `scene`'s primary rays: the hit triangle (embreex) and
    the triangles sharing a vertex with it, with tmax = +inf or the closest hit's t; missing
    rays against random triangles. Writes STREAM_WORDS uint32 per pair; returns the count."""
    import numpy as np
    from embreex.mesh_construction import TriangleMesh
    from embreex.rtcore_scene import EmbreeScene

    from trisect.manifest import get_scene

    ms = get_scene(scene)
    mesh = ms.load()
    v = np.ascontiguousarray(mesh.vertices, np.float32)
    f = np.ascontiguousarray(mesh.faces, np.int64)
    w, h = CONFIG["render"]["width"], CONFIG["render"]["height"]
    o, d = ms.camera().rays(w, h)
    rng = np.random.default_rng(seed)
    pick = rng.choice(len(o), size=min(rays, len(o)), replace=False)
    o, d = o[pick], d[pick]
    es = EmbreeScene()
    TriangleMesh(es, v, f.astype(np.int32))
    r = es.run(o, d, output=1)
    prim, tfar = np.asarray(r["primID"]), np.asarray(r["tfar"], np.float32)
    # faces incident to each vertex (CSR)
    order = np.argsort(f.ravel(), kind="stable")
    face_of = order // 3
    starts = np.concatenate([[0], np.cumsum(np.bincount(f.ravel(), minlength=len(v)))])
    recs = []
    for i in range(len(o)):
        if prim[i] < 0:
            tris = rng.integers(0, len(f), 2)
            tmaxs = [np.float32(np.inf)] * 2
        else:
            near = np.unique(np.concatenate([face_of[starts[x]:starts[x + 1]] for x in f[prim[i]]]))
            near = near[near != prim[i]][:7]
            tris = np.concatenate([[prim[i]], near])
            tmaxs = [np.float32(np.inf) if (k + i) % 2 else tfar[i] for k in range(len(tris))]
        for tri, tmax in zip(tris, tmaxs):
            rec = np.empty(STREAM_WORDS, np.float32)
            rec[0:3], rec[3:6], rec[6], rec[7] = o[i], d[i], 0.0, tmax
            rec[8:17] = v[f[tri]].ravel()
            recs.append((rec.view(np.uint32), int(tri)))
    arr = np.empty((len(recs), STREAM_WORDS), np.uint32)
    for k, (rec, tri) in enumerate(recs):
        arr[k] = rec
        arr[k, 17] = tri
    out.parent.mkdir(parents=True, exist_ok=True)
    arr.astype("<u4").tofile(out)
    return len(arr)


# ---- co-simulation driver -------------------------------------------------------------------
def summarize_log(text: str) -> str:
    """Markdown table of a `trisect rtl cosim` log: vectors and mismatches per unit and
    configuration, latency and throughput per IU configuration."""
    import re
    rows = ["| harness | vectors | mismatches | latency (cycles) | cycles / request |",
            "|---|---:|---:|---:|---:|"]
    for block in re.split(r"^== ", text, flags=re.M)[1:]:
        title = re.sub(r" \((full|fast) counts.*$| \(latency formula.*$", "",
                       block.splitlines()[0].strip())
        if title in ("PASS", "FAIL"):
            continue
        for unit, n, bad in re.findall(r"^\s+(add|mul|rec|cmp) vectors\s+(\d+)\s+mismatches (\d+)",
                                       block, flags=re.M):
            rows.append(f"| {title}: {unit} | {int(n):,} | {bad} | - | - |")
        m = re.search(r"^\s*steps (\d+) \(.*mismatches (\d+)", block, flags=re.M)
        if m:
            lat = re.search(r"latency: (\d+) cycles", block)
            rows.append(f"| {title} | {int(m.group(1)):,} node steps | {m.group(2)} | "
                        f"{lat.group(1) if lat else '?'} | 1 |")
        m = re.search(r"tests (\d+) \(triangle (\d+), cull (\d+);.*mismatches (\d+)", block)
        if m:
            lat = re.search(r"latency: (\d+) cycles", block)
            thr = re.search(r"throughput: \d+ requests, ([\d.]+) cycles", block)
            rows.append(f"| {title} | {int(m.group(1)):,} ({int(m.group(2)):,} "
                        f"tri + {int(m.group(3)):,} cull) | {m.group(4)} | "
                        f"{lat.group(1) if lat else '?'} | {thr.group(1) if thr else '?'} |")
    return "\n".join(rows)


def _run(cmd: list[str], log) -> tuple[int, str]:
    log("  $ " + " ".join(cmd))
    t0 = time.perf_counter()
    p = subprocess.run(cmd, capture_output=True, text=True)
    text = p.stdout + p.stderr
    for line in text.strip().splitlines():
        log("    " + line)
    log(f"    ({time.perf_counter() - t0:.1f} s, exit {p.returncode})")
    return p.returncode, text


def cosim(full: bool = False, seed: int = 1, configs=None, streams: bool = True, log=print,
          fp_units: bool = True, tu: bool = True, stages=None) -> int:
    """Builds and runs every harness; returns 0 when all pass with zero mismatches.
    `stages`: (add, mul, rec, cmp) depths to run the FP units and the IU configurations at
    instead of the configured ones (no streams, no TU)."""
    counts = FULL if full else FAST
    only = configs is not None
    configs = configs or (CONFIGS if full else ((1, 1), (2, 1)))
    rc = 0
    if fp_units and not stages:
        log(f"== FP units ({'full' if full else 'fast'} counts, seed {seed})")
        fp = build_fp(log)
        code, _ = _run([str(fp), "--seed", str(seed), "--special", "--random",
                        str(counts["fp_random"]), "--rec-exp", counts["rec_exps"]], log)
        rc |= code
    fp_depths = stages or (((0, 0, 0, 0), (1, 1, 1, 1), (3, 3, 2, 2)) if full else ())
    if fp_units:  # other pipeline depths (full: with the default 2, 2, 3, 0, REC at 0-3)
        for st in fp_depths:
            log(f"== FP units, stages add/mul/rec/cmp {st}")
            exe = build_fp(log, st)
            code, _ = _run([str(exe), "--seed", str(seed), "--special", "--random",
                            str(counts["fp_random"] // (10 if full else 1))], log)
            rc |= code
    if stages:
        streams, tu = False, False
    stream_files = []
    if streams:
        for scene in ("bunny", "conference"):
            path = build_root() / "streams" / f"{scene}_{counts['stream_rays']}_s{seed}.bin"
            if not path.exists():
                try:
                    n = capture_stream(scene, counts["stream_rays"], path, seed)
                    log(f"  captured {n} ray/triangle pairs from {scene} -> {path}")
                except Exception as exc:  # data missing: say so, never pretend it ran
                    log(f"  SKIPPED stream {scene}: {exc}")
                    continue
            stream_files.append(path)
    runs = [(f, c, st) for st in stages for f, c in configs] if stages else \
        [(f, c, None) for f, c in configs]
    if full and not only and not stages:
        runs += [(2, 1, ALT_STAGES), (1, 1, ALT_STAGES)]
    for fold, cull, stages in runs:
        cfg = stage_cfg(stages) if stages else CONFIG
        lat = iu_latency(fold, cfg)
        extra = f", stages add/mul/rec/cmp {stages}" if stages else ""
        log(f"== IU Fold {fold} Cull {cull}{extra} (latency formula {lat} cycles)")
        exe = build_iu(fold, cull, log, stages)
        n = counts["iu_random"] // (10 if full and stages is not None else 1)  # depth variants: 1/10
        cmd = [str(exe), "--seed", str(seed), "--perf", str(counts["iu_perf"]), "--random", str(n)]
        for s in stream_files if stages is None else []:
            cmd += ["--stream", str(s)]
        code, text = _run(cmd, log)
        if f"latency: {lat} cycles" not in text:
            log(f"  FAIL: measured latency differs from the formula ({lat} cycles)")
            code = 1
        rc |= code
    if tu:
        log(f"== TU node step ({'full' if full else 'fast'} counts, seed {seed}; "
            f"traversal.latency {CONFIG['traversal']['latency']})")
        exe = build_tu(log)
        code, _ = _run([str(exe), "--seed", str(seed), "--random", str(counts["tu_random"])], log)
        rc |= code
    log("== " + ("PASS" if rc == 0 else "FAIL"))
    return 1 if rc else 0


def cosim_logged(full: bool, seed: int, configs, streams: bool, fp_units: bool, tu: bool = True,
                 stages=None) -> int:
    lines: list[str] = []

    def log(msg: str) -> None:
        print(msg, flush=True)
        lines.append(msg)

    rc = cosim(full=full, seed=seed, configs=configs, streams=streams, log=log, fp_units=fp_units,
               tu=tu, stages=stages)
    print("\n" + summarize_log("\n".join(lines)))
    return rc


# ---- CLI ---------------------------------------------------------------------------------------
def register(subparsers) -> None:
    p = subparsers.add_parser("rtl", help="lint, co-simulate and count the RTL intersection unit",
                              description=__doc__, formatter_class=_raw())
    sub = p.add_subparsers(dest="rtl_command", metavar="ACTION")
    c = sub.add_parser("cosim", help="run the Verilator harnesses against the C++ model")
    c.add_argument("--full", action="store_true", help="full vector counts (docs/rtl.md)")
    c.add_argument("--seed", type=int, default=1)
    c.add_argument("--config", action="append", metavar="FOLD,CULL",
                   help="only this configuration, e.g. 2,1 (repeatable)")
    c.add_argument("--no-streams", action="store_true", help="skip the bunny/conference streams")
    c.add_argument("--no-fp", action="store_true", help="skip the FP-unit harness")
    c.add_argument("--no-tu", action="store_true", help="skip the traversal node-step harness")
    c.add_argument("--stages", action="append", metavar="ADD/MUL/REC/CMP",
                   help="run the FP units and the IU at these pipeline depths instead of the "
                        "configured ones, e.g. 1/1/1/0 (repeatable; no streams, no TU); the "
                        "measured latency must equal the RTL's timeline")
    c.set_defaults(func=_cmd_cosim)
    r = sub.add_parser("resources", help="FP units per configuration beside the paper's counts")
    r.add_argument("--json", metavar="FILE", help="also write the counts as JSON")
    r.set_defaults(func=_cmd_resources)
    li = sub.add_parser("lint", help="verilator --lint-only -Wall on every IU configuration and the TU step")
    li.set_defaults(func=_cmd_lint)
    ca = sub.add_parser("capture", help="write ray/triangle pairs of a manifest scene")
    ca.add_argument("scene")
    ca.add_argument("-o", "--output", required=True)
    ca.add_argument("--rays", type=int, default=10_000)
    ca.add_argument("--seed", type=int, default=1)
    ca.set_defaults(func=_cmd_capture)
    p.set_defaults(func=lambda args: (p.print_help(), 2)[1])


def _raw():
    import argparse
    return argparse.RawDescriptionHelpFormatter


def _parse_configs(items):
    from trisect.errors import UserError
    if not items:
        return None
    out = []
    for it in items:
        try:
            fold, cull = (int(x) for x in it.split(","))
        except ValueError:
            raise UserError(f"--config expects FOLD,CULL (e.g. 2,1), got '{it}'") from None
        if (fold, cull) not in CONFIGS:
            raise UserError(f"--config {it}: Fold must be 1 or 2 and Cull 0 or 1")
        out.append((fold, cull))
    return out


def _cmd_cosim(args) -> int:
    if args.seed < 0:
        from trisect.errors import UserError
        raise UserError("--seed must be >= 0")
    return cosim_logged(full=args.full, seed=args.seed, configs=_parse_configs(args.config),
                        streams=not args.no_streams, fp_units=not args.no_fp, tu=not args.no_tu,
                        stages=_parse_stages(args.stages))


def _parse_stages(items):
    """--stages A/M/R/C values -> tuples; Fold 2 needs AddStages >= 1 (rtl/iu.sv)."""
    if not items:
        return None
    from trisect.errors import UserError
    out = []
    for it in items:
        parts = it.split("/")
        if len(parts) != 4 or not all(p.isdigit() for p in parts):
            raise UserError(f"--stages expects ADD/MUL/REC/CMP (e.g. 1/1/1/0), got '{it}'")
        st = tuple(int(p) for p in parts)
        if st[0] < 1 or max(st) > 6:
            raise UserError(f"--stages {it}: AddStages must be in 1..6 (Fold 2 needs one), "
                            "the others in 0..6")
        out.append(st)
    return out


def _cmd_resources(args) -> int:
    rows = [resources(f, c) for f, c in CONFIGS]
    print(resources_table(rows))
    print("\npaper: 24 multipliers / 23 adders+subtractors / 6 dividers for the unfolded "
          "preprocess + core; ours counts every unit instantiated in rtl/iu.sv (elaborated by "
          "Verilator); the normalize stage adds 1 REC, 1 adder, 5 comparators and 3 scaling "
          "multipliers (Fold 1) or 2 (Fold 2: u and v in phase A, t in phase B).")
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=2) + "\n")
    return 0


def _cmd_lint(args) -> int:
    bad = 0
    for fold, cull in [*CONFIGS, (None, None)]:
        ok, text = lint(fold, cull)
        name = "TU node step" if fold is None else f"Fold {fold} Cull {cull}"
        print(f"{name}: {'clean' if ok else 'WARNINGS'}")
        if not ok:
            print(text)
            bad += 1
    return 1 if bad else 0


def _cmd_capture(args) -> int:
    from trisect.errors import UserError
    from trisect.scene import SceneError
    if args.rays <= 0:
        raise UserError("--rays must be positive")
    try:
        n = capture_stream(args.scene, args.rays, Path(args.output), args.seed)
    except SceneError as exc:
        raise UserError(str(exc)) from None
    print(f"{n} ray/triangle pairs -> {args.output}")
    return 0


if __name__ == "__main__":
    from trisect.cli import main
    sys.exit(main(["rtl", *sys.argv[1:]]))
