"""The leaf fetch and triangle buffer (rtl/trisect_leaf_fetch.sv) in Verilator between an index
and a vertex trisect_cache behind trisect_mem_port, against its cycle model
cpp/sim/leaf_ref.hpp (docs/storage.md "Leaf fetch and triangle buffer"): builds and the run
table that `trisect rtl blocks` and tests/test_leaf_fetch.py use."""
from __future__ import annotations

from trisect._config import CONFIG
from trisect.hw import cosim, verilator
from trisect.hw.caches import CACHE_SHORT, configured_caches

# Cache geometry: (line, size, ways, banks, hit latency, MSHRs, replacement 0 lru / 1 fifo / 2 random).
CACHE_KEYS = tuple(CACHE_SHORT)
SHORT = tuple(CACHE_SHORT.values())


def _configured(name: str) -> tuple[int, ...]:
    c = configured_caches()[name]
    return tuple(c[k] for k in CACHE_KEYS)


def builds() -> dict[str, dict]:
    """name -> Threads, MaxLeaf, Slots, DataWidth, index and vertex cache geometry."""
    return {
        # the configured unit: its threads, leaf size, slots and caches
        "cfg": dict(threads=CONFIG["sim"]["threads"], max_leaf=CONFIG["bvh"]["max_leaf_size"],
                    slots=CONFIG["leaf"]["slots"], width=256, icache=_configured("index"),
                    vcache=_configured("vertex")),
        # 64-byte lines, random replacement, hit latency 2, 2 MSHRs; 2 slots, 64-bit memory
        "l64": dict(threads=4, max_leaf=6, slots=2, width=64, icache=(64, 2048, 2, 1, 2, 2, 2),
                    vcache=(64, 1024, 4, 4, 2, 3, 1)),
        # the node format's largest leaf (15), 16-byte lines, hit latency 3, 8 slots
        "m15": dict(threads=8, max_leaf=15, slots=8, width=128, icache=(16, 256, 2, 2, 3, 4, 1),
                    vcache=(16, 512, 4, 2, 1, 6, 0)),
    }


# (build, options, triangles): seeds seed + i. Over the table >= 10^6 triangles.
RUNS = [
    ("cfg", ["--concurrency", "3"], 300_000),
    ("cfg", ["--concurrency", "4", "--gap-pct", "0", "--dram-latency", "40", "--reset-every", "20000"], 150_000),
    ("cfg", ["--concurrency", "2", "--dram-cap", "16000", "--locality", "20"], 100_000),
    ("l64", ["--concurrency", "4", "--gap-pct", "5", "--reset-every", "30000"], 200_000),
    ("l64", ["--concurrency", "2", "--dram-latency", "3", "--dram-cap", "8000"], 100_000),
    ("m15", ["--concurrency", "4", "--gap-pct", "0", "--bad-ppm", "5000", "--reset-every", "25000"], 150_000),
    ("m15", ["--concurrency", "3", "--dram-latency", "25", "--vertices", "600000"], 100_000),
]


def build_leaf(name: str, log=print):
    b = builds()[name]
    params = dict(Threads=b["threads"], MaxLeaf=b["max_leaf"], Slots=b["slots"], DataWidth=b["width"],
                  **{f"I{s}": v for s, v in zip(SHORT, b["icache"])},
                  **{f"V{s}": v for s, v in zip(SHORT, b["vcache"])})
    defines = dict(LEAF_THREADS=b["threads"], LEAF_MAXLEAF=b["max_leaf"], LEAF_SLOTS=b["slots"],
                   LEAF_DATAW=b["width"], LEAF_ICACHE=",".join(map(str, b["icache"])),
                   LEAF_VCACHE=",".join(map(str, b["vcache"])))
    return verilator.build(f"leaf_{name}", "sim_leaf", params=params, defines=defines, log=log)


def run_leaf(seed: int = 1, runs=None, scale: float = 1.0, log=print) -> list[cosim.Run]:
    out = []
    for i, (name, opts, tris) in enumerate(runs if runs is not None else RUNS):
        exe = build_leaf(name, log)
        out.append(cosim.run_harness(exe, ["--seed", seed + i, "--random", max(1000, int(tris * scale)), *opts],
                                     f"{exe.name}_{i}", f"leaf fetch {name}, run {i}", log))
    return out
