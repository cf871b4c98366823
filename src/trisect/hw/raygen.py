"""The ray generator rtl/trisect_raygen.sv in Verilator against render::primary_ray +
bvh::setup_ray (bit for bit) and its cycle model cpp/sim/raygen_ref.hpp (cycle by
cycle), docs/unit.md "Ray generation in hardware". The builds and the runs that
`trisect rtl blocks` makes (trisect.hw.blocks), the timing formulas the docs quote, and the
tests' table (tests/test_raygen.py)."""
from __future__ import annotations

from trisect.hw import cosim, verilator

# name -> (Lanes, PacketWidth, Tile, OutDepth, (add, mul, rec) stages or None = configured).
# Lanes 1 and 3 at every packet width the simulator allows under the configured tile (8);
# then a tile that is not a power of two, a tile of one pixel, a 16-pixel tile, a FIFO too
# small for full throughput (credit stalls with ready held high), and two other FP depths.
RAYGEN_BUILDS = {
    "l3_pw1": (3, 1, 8, 0, None),
    "l3_pw2": (3, 2, 8, 0, None),
    "l3_pw4": (3, 4, 8, 0, None),
    "l3_pw8": (3, 8, 8, 0, None),
    "l1_pw1": (1, 1, 8, 0, None),
    "l1_pw2": (1, 2, 8, 0, None),
    "l1_pw4": (1, 4, 8, 0, None),
    "l1_pw8": (1, 8, 8, 0, None),
    "l3_pw2_t6": (3, 2, 6, 0, None),
    "l1_pw1_t1": (1, 1, 1, 0, None),
    "l3_pw4_t16": (3, 4, 16, 0, None),
    "l3_pw2_d3": (3, 2, 8, 3, None),
    "l3_pw2_s010": (3, 2, 8, 0, (0, 1, 0)),
    "l1_pw4_s332": (1, 4, 8, 0, (3, 3, 2)),
}
# (build, seed offset, rays, options). Mixed frames (cameras, raw bits), mixed ready patterns,
# resets in 10 % of the frames; one run with the output never stalled (every frame's timing
# against the closed form) and one with heavy random backpressure. >= 10^7 rays in all.
RAYGEN_RUNS = [
    *[(name, i, 1_000_000, []) for i, name in enumerate(
        ["l3_pw1", "l3_pw2", "l3_pw4", "l3_pw8", "l1_pw1", "l1_pw2", "l1_pw4", "l1_pw8"])],
    ("l3_pw2", 8, 500_000, ["--backpressure", "0", "--resets", "0"]),
    ("l3_pw2", 9, 300_000, ["--backpressure", "60", "--resets", "30"]),
    ("l3_pw2_t6", 10, 400_000, []),
    ("l1_pw1_t1", 11, 200_000, []),
    ("l3_pw4_t16", 12, 400_000, []),
    ("l3_pw2_d3", 13, 300_000, []),
    ("l3_pw2_s010", 14, 300_000, []),
    ("l1_pw4_s332", 15, 200_000, []),
]


def pipeline(add: int, mul: int, rec: int) -> int:
    """Cycles from the issue of a component to its reciprocal (Tp of trisect_raygen.sv)."""
    return 1 + mul + 2 * add + rec


def latency(lanes: int, add: int, mul: int, rec: int) -> int:
    """Issue of a ray's first component to the first cycle it is valid on the output."""
    return 3 // lanes + pipeline(add, mul, rec)


def default_depth(lanes: int, add: int, mul: int, rec: int) -> int:
    """The output FIFO depth (OutDepth = 0) that sustains one ray per 3 / lanes cycles."""
    beats = 3 // lanes
    return (latency(lanes, add, mul, rec) + beats - 1) // beats + 1


def build_raygen(name: str, log=print):
    lanes, pw, tile, depth, stages = RAYGEN_BUILDS[name]
    params = dict(Lanes=lanes, PacketWidth=pw, Tile=tile, OutDepth=depth)
    defines = dict(RG_LANES=lanes, RG_PW=pw, RG_TILE=tile, RG_DEPTH=depth)
    if stages is not None:
        params.update(zip(("AddStages", "MulStages", "RecStages"), stages))
        defines.update(zip(("IU_ADD_STAGES", "IU_MUL_STAGES", "IU_REC_STAGES"), stages))
    return verilator.build(f"raygen_{name}", "sim_raygen", params=params, defines=defines, log=log)


def run_raygen(seed: int = 1, log=print) -> list[cosim.Run]:
    """The ray generator's runs (RAYGEN_RUNS)."""
    return cosim.run_table(RAYGEN_RUNS, build_raygen, seed, "ray generator", "mixed", log)
