"""`trisect bench fp`: prove the host FP path equal to the integer reference on >= 1e8
random pairs per operation plus the special-value cross product, and measure the
reciprocal's error exhaustively."""
from __future__ import annotations

import argparse
import json
import time

from . import _core
from ._config import CONFIG

DEFAULT_EXPONENTS = (1, 2, 64, 100, 126, 127, 128, 200, 251, 252, 253, 254)


def run(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(prog="trisect bench fp", description=__doc__)
    ap.add_argument("--pairs", type=float, default=1e8, help="random pairs per operation (default 1e8)")
    ap.add_argument("--seed", type=int, default=20261214, help="random seed (printed; replay with it)")
    ap.add_argument("--threads", type=int, default=0, help="threads (0 = all cores)")
    ap.add_argument("--json", metavar="FILE", help="write the report as JSON")
    args = ap.parse_args(argv)
    if args.pairs < 0:
        ap.error("--pairs must be >= 0")

    print(f"host vs reference: {int(args.pairs):,} random pairs per op, seed {args.seed}")
    t0 = time.perf_counter()
    eq = _core.check_host_equivalence(int(args.pairs), args.seed, args.threads)
    t_eq = time.perf_counter() - t0
    print(f"  special cross product: {eq['special_pairs']:,} pairs per op")
    for op, n in eq["mismatches"].items():
        print(f"  {op:4s} mismatches: {n}")
    if eq["first_mismatch"]:
        print(f"  first mismatch: {eq['first_mismatch']}")
    print(f"  ({t_eq:.1f} s)")

    t0 = time.perf_counter()
    rec = _core.check_rec(list(DEFAULT_EXPONENTS))
    t_rec = time.perf_counter() - t0
    r = CONFIG["rec"]
    print(f"REC exhaustive: {rec['inputs']:,} inputs (all 2^23 significands x both signs x "
          f"exponents {DEFAULT_EXPONENTS}, plus specials) in {t_rec:.1f} s")
    print(f"  max distance to the correctly rounded 1/x: {rec['max_ulp']} ulp "
          f"(worst {rec['worst']}); max |rec - 1/x| = {rec['max_error_ulp']:.4f} ulp")
    print(f"  not correctly rounded: {rec['not_correctly_rounded']:,} "
          f"({100 * rec['not_correctly_rounded'] / rec['inputs']:.2f} %); special mismatches: "
          f"{rec['special_mismatches']}")
    print(f"  table: 2^{r['index_bits']} entries x ({r['c0_frac_bits']}+{r['c1_frac_bits']}+"
          f"{r['c2_frac_bits']}) bits = {rec['table_bits']} bits")
    ok = sum(eq["mismatches"].values()) == 0 and rec["max_ulp"] <= 1 and rec["special_mismatches"] == 0
    print("PASS" if ok else "FAIL")
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"equivalence": eq, "rec": rec, "seconds": {"equivalence": t_eq, "rec": t_rec}}, f, indent=2)
    return 0 if ok else 1
