"""`trisect bench NAME`: benchmark and long-verification commands. They measure and print
ratios against a reference measured in the same run; they are not part of the test suite.
Each benchmark is a function `run(argv) -> int` in its own module."""
from __future__ import annotations

import argparse
import importlib

# name -> (module, one-line description)
BENCHES = {
    "fp": ("trisect.fp_bench", "host FP path vs integer reference (>= 1e8 pairs), REC error"),
    "embree": ("trisect.embree_bench", "agreement with Embree on the six scenes; build and render time ratios"),
    "paper": ("trisect.paper", "simulator on the six scenes: the paper's Tables 1 and 3 side by side, targets"),
}


def register(sub) -> None:
    p = sub.add_parser(
        "bench",
        help="run a benchmark or long verification",
        description="Benchmarks:\n" + "\n".join(f"  {k:10s} {d}" for k, (_, d) in BENCHES.items()),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("name", choices=sorted(BENCHES), help="which benchmark")
    p.add_argument("rest", nargs=argparse.REMAINDER, help="options of that benchmark (see NAME --help)")
    p.set_defaults(func=lambda a: importlib.import_module(BENCHES[a.name][0]).run(a.rest))
