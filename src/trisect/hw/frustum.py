"""The frustum builder rtl/trisect_frustum.sv in Verilator against model::packet_frustum (every
plane bit for bit, the ok flag) and its timing model cpp/sim/frustum_ref.hpp (the cycles of
every packet), docs/rtl.md "Frustum builder". The builds and the runs that `trisect rtl
blocks` makes (trisect.hw.blocks) and the tests' table (tests/test_frustum.py)."""
from __future__ import annotations

from trisect.hw import cosim, verilator

# name -> (AddStages, MulStages, TagBits); None = the configured stages.
FRUSTUM_BUILDS = {
    "cfg": (None, None, 6),
    "s00": (0, 0, 1),
    "s31": (3, 1, 3),
}
# (build, seed offset, packets, options): mixed backpressure and resets; a run never stalled
# and without resets; heavy backpressure with many resets; the other stage counts.
FRUSTUM_RUNS = [
    ("cfg", 0, 400_000, []),
    ("cfg", 1, 100_000, ["--backpressure", "0", "--resets", "0"]),
    ("cfg", 2, 100_000, ["--backpressure", "70", "--resets", "30"]),
    ("s00", 3, 200_000, []),
    ("s31", 4, 200_000, []),
]


def build_frustum(name: str, log=print):
    add, mul, tag = FRUSTUM_BUILDS[name]
    params, defines = {"TagBits": tag}, {"FR_TAG_BITS": tag}
    if add is not None:
        params.update(AddStages=add, MulStages=mul)
        defines.update(IU_ADD_STAGES=add, IU_MUL_STAGES=mul)
    return verilator.build(f"frustum_{name}", "sim_frustum", params=params, defines=defines, log=log)


def run_frustum(seed: int = 1, log=print) -> list[cosim.Run]:
    """The frustum builder's runs (FRUSTUM_RUNS)."""
    return cosim.run_table(FRUSTUM_RUNS, build_frustum, seed, "frustum builder", "mixed", log)
