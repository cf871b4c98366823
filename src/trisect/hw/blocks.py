"""The co-simulations of the unit's blocks in RTL (docs/unit.md): the control slave
(docs/registers.md), the storage wrapper, the cache, the leaf fetch and the traversal stack
(docs/storage.md), the memory port and the result writer (docs/memory.md), the ray generator
(docs/unit.md), the traversal control and the frustum builder (docs/rtl.md), each harness against its C++
reference, with the runs and counts those docs quote. `trisect rtl blocks` runs them all; the
tests (tests/test_ctrl_regs.py, test_sram_cache.py, test_mem_port.py, test_result_wr.py,
test_leaf_fetch.py, test_stack.py, test_raygen.py, test_tu_ctrl.py, test_frustum.py) run the same tables, two
builds per block unless TRISECT_FULL_TESTS=1, with their own checks.
"""
from __future__ import annotations

from trisect.hw import cosim, verilator
from trisect._config import DESCRIPTORS
from trisect.config import load_config
from trisect.hw.caches import CACHE_PARAMS, CACHE_SHORT, configured_caches
from trisect.hw.ctrl import build_ctrl, run_ctrl
from trisect.hw.frustum import run_frustum
from trisect.hw.leaf import run_leaf
from trisect.hw.raygen import run_raygen
from trisect.hw.stack import run_stack
from trisect.hw.tu_ctrl import run_tu_ctrl

CTRL_TRANSACTIONS = 1_000_000

# (Words, Width, Ports, ByteMask): one macro; tiled 3 x 3 with masks and two ports; a cache
# line 16 macros wide; 300 words of a 512-word dual-port macro.
SRAM_GEOMETRIES = [(512, 32, 1, 1), (1200, 72, 2, 1), (64, 512, 1, 0), (300, 16, 2, 0)]
SRAM_CYCLES = 120_000

CACHE_ACCESSES = 60_000  # per run; two runs per geometry


def _small(line, size, ways, banks, hit, mshrs, repl) -> dict[str, int]:
    return dict(LineBytes=line, SizeBytes=size, Ways=ways, Banks=banks, HitLatency=hit,
                Mshrs=mshrs, Replacement=repl)


CACHE_DEFAULT_DRAM: list[str] = []  # the configured DRAM latency and bandwidth
CACHE_STRESS = ["--dram-latency", "40", "--span", "24"]


def cache_geometries() -> dict[str, tuple[dict, int, list[list[str]]]]:
    """name -> (parameters, memory beat width in bits, the harness options of each run)."""
    return {
        **{k: (v, v["LineBytes"] * 8, [CACHE_DEFAULT_DRAM, CACHE_STRESS]) for k, v in configured_caches().items()},
        # 2 MSHRs, 2 banks, hit latency 2, two beats per line
        "s_lru": (_small(16, 256, 2, 2, 2, 2, 0), 64,
                  [["--dram-cap", "8000", "--dram-latency", "20"],
                   ["--dram-cap", "8000", "--dram-latency", "3", "--span", "40", "--gap-pct", "0"]]),
        # 3 MSHRs (entry ring rounded to 8), 4 banks
        "s_fifo": (_small(32, 512, 4, 4, 1, 3, 1), 128,
                   [["--dram-cap", "16000", "--dram-latency", "15"],
                    ["--dram-cap", "16000", "--dram-latency", "2", "--span", "30", "--gap-pct", "0"]]),
        # random replacement (the model's LCG), hit latency 3
        "s_rand": (_small(32, 512, 4, 2, 3, 4, 2), 256,
                   [["--dram-cap", "32000", "--dram-latency", "25"],
                    ["--dram-cap", "32000", "--dram-latency", "2", "--span", "30", "--gap-pct", "0"]]),
        # Direct mapped: the named configuration tiny-caches (node; index = vertex), one line
        # per beat as the configured builds.
        **{f"tiny_{k}": (v, v["LineBytes"] * 8, [CACHE_DEFAULT_DRAM, CACHE_STRESS])
           for k, v in named_caches("tiny-caches").items() if k in ("node", "index")},
        # direct mapped, FIFO, 4 banks of 2 rows, hit latency 2, 3 MSHRs, two beats per line
        "dm_fifo": (_small(32, 256, 1, 4, 2, 3, 1), 128,
                    [["--dram-cap", "16000", "--dram-latency", "15"],
                     ["--dram-cap", "16000", "--dram-latency", "2", "--span", "20", "--gap-pct", "0"]]),
        # direct mapped, random, one row per bank (Sets = Banks = 4), hit latency 3, 1 MSHR
        "dm_rand": (_small(16, 64, 1, 4, 3, 1, 2), 64,
                    [["--dram-cap", "8000", "--dram-latency", "12"],
                     ["--dram-cap", "8000", "--dram-latency", "2", "--span", "10", "--gap-pct", "0"]]),
        # one set (fully associative), LRU, 2 MSHRs
        "fa_lru": (_small(16, 64, 4, 1, 1, 2, 0), 128,
                   [["--dram-cap", "16000", "--dram-latency", "10"],
                    ["--dram-cap", "16000", "--dram-latency", "2", "--span", "8", "--gap-pct", "0"]]),
        # one line (one set, one way), random, hit latency 2
        "one_line": (_small(32, 32, 1, 1, 2, 2, 2), 256,
                     [["--dram-cap", "32000", "--dram-latency", "6"],
                      ["--dram-cap", "32000", "--dram-latency", "2", "--span", "2", "--gap-pct", "0"]]),
        # over 64 ways (loops Verilator does not unroll), 32 MSHRs = 64 fill entries (the most
        # the harness's 64-bit fill_valid_o takes), FIFO, 2 banks
        "wide": (_small(16, 4096, 128, 2, 1, 32, 1), 128,
                 [["--dram-cap", "16000", "--dram-latency", "60"],
                  ["--dram-cap", "16000", "--dram-latency", "2", "--span", "300", "--gap-pct", "0"]]),
    }


def named_caches(config: str) -> dict[str, dict[str, int]]:
    """configured_caches() of a named configuration (src/trisect/data/configs/NAME.toml)."""
    cfg = load_config(config)["cache"]
    out = {}
    for name, c in cfg.items():
        choices = DESCRIPTORS[f"cache.{name}.replacement"]["choices"]
        out[name] = {param: choices.index(c[key]) if key == "replacement" else int(c[key])
                     for key, param in CACHE_PARAMS.items()}
    return out


# Memory port: name -> (Caches, DataWidth, QueueDepth, RefillBytes). 256-bit data: every
# configured line is a whole number of beats; 64-bit data: 4- to 16-beat bursts, and an AR
# queue that refuses requests (4 entries for 4 readers) in the port mode.
MEM_BUILDS = {"port": (0, 256, 32, 64), "port_w64": (0, 64, 4, 128),
              "caches": (1, 256, 32, 64), "caches_w64": (1, 64, 32, 64)}
# The top's N*/I*/V* parameter of each trisect_cache parameter.
# Port mode, no extra backpressure (AR cycles and usable cycles exact): the configured DRAM, a
# slow bus, a short latency with back-to-back requests. Seeds seed + i, 25,000 reads each.
MEM_EXACT = [[], ["--dram-cap", "25000", "--dram-latency", "20"],
             ["--dram-cap", "8000", "--dram-latency", "1", "--gap-pct", "0"]]
MEM_EXACT_READS = 25_000
# Backpressure (seeds seed + 10 + i, 15,000 reads each); one run with SLVERR responses.
MEM_STALLED = [["--backpressure", "30"], ["--backpressure", "70", "--dram-latency", "2"],
               ["--backpressure", "20", "--slverr"]]
MEM_STALLED_READS = 15_000
# Three caches behind the port (seeds seed + 20 + i, 40,000 accesses each).
MEM_CACHE_RUNS = [[], ["--dram-latency", "40", "--span", "24"], ["--dram-cap", "16000"]]
MEM_CACHE_ACCESSES = 40_000


# Result writer (docs/memory.md "Result writer"): name -> (DataWidth, MaxBursts, QueueDepth).
# 256-bit: two records per beat (the unit's port); 128-bit: one record per beat, fewer bursts
# outstanding; 512-bit: four records per beat, a two-entry queue and two bursts (the input
# stalls often).
RESULT_BUILDS = {"w256": (256, 8, 4), "w128": (128, 4, 3), "w512": (512, 2, 2)}
# (build, seed offset, records, options): without backpressure the timing is checked cycle by
# cycle against ResultPath (cpp/sim/result_ref.hpp); every run checks the image, the
# writer's outputs against WriterRef, counters, misaligned frames, resets and clears in the
# middle of frames. >= 10^6 records in all.
RESULT_RUNS = [
    ("w256", 0, 200_000, []),                                             # mixed orders
    ("w256", 1, 100_000, ["--order", "p2", "--gap-pct", "0"]),            # 2x2 packets back to back
    ("w256", 2, 100_000, ["--order", "p4", "--gap-pct", "0"]),            # 4x4 packets back to back
    ("w256", 3, 100_000, ["--order", "random", "--dram-latency", "40"]),  # long B latency: MaxBursts binds
    ("w256", 4, 150_000, ["--backpressure", "30"]),
    ("w256", 5, 100_000, ["--backpressure", "70", "--spills", "10"]),   # AW shared with spills
    ("w256", 6, 60_000, ["--slverr", "--spills", "20"]),                 # BRESP errors
    ("w256", 7, 60_000, ["--disrupt-pct", "60", "--gap-pct", "0"]),      # resets / clears mid-frame
    ("w128", 8, 100_000, []),
    ("w128", 9, 50_000, ["--backpressure", "30", "--order", "p2"]),
    ("w512", 10, 60_000, ["--gap-pct", "0"]),
    ("w512", 11, 40_000, ["--backpressure", "70", "--order", "p4"]),
]


def build_result(name: str, log=print):
    width, bursts, depth = RESULT_BUILDS[name]
    return verilator.build(f"result_{name}", "sim_result",
                           params=dict(DataWidth=width, MaxBursts=bursts, QueueDepth=depth),
                           defines=dict(RES_DATAW=width, RES_MAXB=bursts, RES_QDEPTH=depth), log=log)


def run_result(seed: int = 1, log=print) -> list[cosim.Run]:
    """The result writer's runs (RESULT_RUNS)."""
    return cosim.run_table(RESULT_RUNS, build_result, seed, "result writer", "defaults", log)


def build_sram(words: int, width: int, ports: int, mask: int, log=print):
    name = f"sram_{words}x{width}_p{ports}_m{mask}"
    return verilator.build(name, "sim_sram", params=dict(Words=words, Width=width, Ports=ports, ByteMask=mask),
                           defines=dict(SRAM_WORDS=words, SRAM_WIDTH=width, SRAM_PORTS=ports, SRAM_MASK=mask),
                           log=log)


def build_cache(name: str, log=print):
    p, memw, _ = cache_geometries()[name]
    defines = dict(CACHE_LINE=p["LineBytes"], CACHE_SIZE=p["SizeBytes"], CACHE_WAYS=p["Ways"],
                   CACHE_BANKS=p["Banks"], CACHE_HIT=p["HitLatency"], CACHE_MSHRS=p["Mshrs"],
                   CACHE_REPL=p["Replacement"], CACHE_MEMW=memw)
    return verilator.build(f"cache_{name}", "sim_cache", params=dict(p, MemWidth=memw), defines=defines, log=log)


def build_mem(name: str, log=print):
    caches, width, depth, refill = MEM_BUILDS[name]
    geo = {f"{c[0].upper()}{CACHE_SHORT[k]}": v for c, g in configured_caches().items() for k, v in g.items()}
    params = dict(Caches=caches, DataWidth=width, QueueDepth=depth, RefillBytes=refill, **geo)
    defines = dict(MEM_CACHES=caches, MEM_DATAW=width, MEM_QDEPTH=depth, MEM_REFILL=refill)
    return verilator.build(f"mem_{name}", "sim_mem", params=params, defines=defines, log=log)


def run_blocks(seed: int = 1, log=print) -> list[cosim.Run]:
    """Every run the block docs quote, in order: control slave, SRAM, cache, memory port, result
    writer, leaf fetch, ray generator, stack, traversal control, frustum builder."""
    runs = [run_ctrl(build_ctrl(log), seed, CTRL_TRANSACTIONS, log=log)]
    for geo in SRAM_GEOMETRIES:
        exe = build_sram(*geo, log=log)
        runs.append(cosim.run_harness(exe, ["--seed", seed, "--random", SRAM_CYCLES], exe.name,
                                      f"SRAM {geo[0]}x{geo[1]}, {geo[2]} port(s)", log))
    for name, (_, _, options) in cache_geometries().items():
        exe = build_cache(name, log)
        for i, opts in enumerate(options):
            runs.append(cosim.run_harness(exe, ["--seed", seed + i, "--random", CACHE_ACCESSES, *opts],
                                          f"{exe.name}_{i}", f"cache {name}, run {i}", log))
    for name in MEM_BUILDS:
        exe = build_mem(name, log)
        if name.startswith("port"):
            plan = [(seed + i, MEM_EXACT_READS, o, "exact") for i, o in enumerate(MEM_EXACT)]
            plan += [(seed + 10 + i, MEM_STALLED_READS, o, "backpressure") for i, o in enumerate(MEM_STALLED)]
        else:
            plan = [(seed + 20 + i, MEM_CACHE_ACCESSES, o, "caches") for i, o in enumerate(MEM_CACHE_RUNS)]
        for k, (s, n, opts, what) in enumerate(plan):
            runs.append(cosim.run_harness(exe, ["--seed", s, "--random", n, *opts], f"{exe.name}_{k}",
                                          f"memory port {name}, {what} {k}", log))
    runs += run_result(seed, log)
    runs += run_leaf(seed, log=log)  # leaf fetch and triangle buffer (trisect.hw.leaf.RUNS)
    runs += run_raygen(seed, log=log)  # ray generator (trisect.hw.raygen.RAYGEN_RUNS)
    runs += run_stack(seed, log=log)  # traversal stack (trisect.hw.stack.GEOMETRIES x RUNS)
    runs += run_tu_ctrl(seed, log=log)  # traversal control (trisect.hw.tu_ctrl.BUILDS x RUNS)
    runs += run_frustum(seed, log=log)  # frustum builder (trisect.hw.frustum.FRUSTUM_RUNS)
    return runs


def summary_table(runs: list[cosim.Run]) -> str:
    rows = ["| harness | vectors | mismatches | pass |", "|---|---:|---:|---|"]
    for r in runs:
        res = r.result
        rows.append(f"| {r.title} | {res['vectors']:,} | {res['mismatches']} | "
                    f"{'yes' if res['pass'] and r.exit_code == 0 else 'NO'} |")
    return "\n".join(rows)
