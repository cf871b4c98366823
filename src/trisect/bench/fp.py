"""`trisect bench fp`: the host FP path equals the integer reference on >= 1e8 random pairs
per operation plus the special-value cross product, and the reciprocal's error, measured
exhaustively over the significands of chosen exponents.

Both run in C++ in chunks (CHUNK_PAIRS random pairs, one exponent of the REC check) so that
Ctrl-C stops the benchmark between two chunks. Chunk i of the random pairs uses seed
`seed + i`: a run is replayed by its seed.
"""
from __future__ import annotations

import time
from collections.abc import Callable

from trisect import _core
from trisect._config import CONFIG

DEFAULT_PAIRS = 10**8
DEFAULT_SEED = 20261214
DEFAULT_EXPONENTS = (1, 2, 64, 100, 126, 127, 128, 200, 251, 252, 253, 254)
CHUNK_PAIRS = 1 << 20
MAX_PAIRS = 10**12                    # far beyond any check worth running: a larger count is a typo
MAX_SEED = (1 << 63) - 1 - MAX_PAIRS // CHUNK_PAIRS   # seed + chunk stays a uint64 seed
SIGNIFICANDS_PER_EXPONENT = 1 << 24   # 2^23 significands x both signs


def equivalence(pairs: int, seed: int, threads: int) -> dict:
    """Mismatches per operation on the special cross product and `pairs` random pairs."""
    special = _core.check_host_equivalence(0, seed, threads)
    mismatches = dict(special["mismatches"])
    first = special["first_mismatch"]
    done, chunk = 0, 0
    while done < pairs:
        n = min(CHUNK_PAIRS, pairs - done)
        r = _core.check_host_equivalence(n, seed + chunk, threads)
        for op, k in r["mismatches"].items():
            mismatches[op] += k - special["mismatches"][op]  # every call repeats the specials
        first = first or r["first_mismatch"]
        done, chunk = done + n, chunk + 1
    return {"special_pairs": special["special_pairs"], "random_pairs": done, "seed": seed, "chunks": chunk,
            "chunk_pairs": CHUNK_PAIRS, "mismatches": mismatches, "first_mismatch": first}


def rec_error(exponents: tuple[int, ...]) -> dict:
    """The REC check over every significand of `exponents` (one C++ call per exponent)."""
    parts = [_core.check_rec([e]) for e in exponents]
    specials = parts[0]["inputs"] - SIGNIFICANDS_PER_EXPONENT  # the special inputs every call repeats
    worst = max(parts, key=lambda p: p["max_error_ulp"])
    return {"inputs": sum(p["inputs"] for p in parts) - specials * (len(parts) - 1),
            "not_correctly_rounded": sum(p["not_correctly_rounded"] for p in parts),
            "max_ulp": max(p["max_ulp"] for p in parts), "max_error_ulp": worst["max_error_ulp"],
            "worst": worst["worst"], "special_mismatches": parts[0]["special_mismatches"],
            "table_bits": parts[0]["table_bits"], "exponents": list(exponents)}


def run(pairs: int, seed: int, threads: int, log: Callable[[str], None]) -> dict:
    """Both checks; the report has "passed" and the seconds each took."""
    log(f"host vs reference: {pairs:,} random pairs per op, seed {seed}")
    t0 = time.perf_counter()
    eq = equivalence(pairs, seed, threads)
    t_eq = time.perf_counter() - t0
    log(f"  special cross product: {eq['special_pairs']:,} pairs per op")
    for op, n in eq["mismatches"].items():
        log(f"  {op:4s} mismatches: {n}")
    if eq["first_mismatch"]:
        log(f"  first mismatch: {eq['first_mismatch']}")
    log(f"  ({t_eq:.1f} s)")
    t0 = time.perf_counter()
    rec = rec_error(DEFAULT_EXPONENTS)
    t_rec = time.perf_counter() - t0
    r = CONFIG["rec"]
    log(f"REC exhaustive: {rec['inputs']:,} inputs (all 2^23 significands x both signs x "
        f"exponents {DEFAULT_EXPONENTS}, plus specials) in {t_rec:.1f} s")
    log(f"  max distance to the correctly rounded 1/x: {rec['max_ulp']} ulp "
        f"(worst {rec['worst']}); max |rec - 1/x| = {rec['max_error_ulp']:.4f} ulp")
    log(f"  not correctly rounded: {rec['not_correctly_rounded']:,} "
        f"({100 * rec['not_correctly_rounded'] / rec['inputs']:.2f} %); special mismatches: "
        f"{rec['special_mismatches']}")
    log(f"  table: 2^{r['index_bits']} entries x ({r['c0_frac_bits']}+{r['c1_frac_bits']}+"
        f"{r['c2_frac_bits']}) bits = {rec['table_bits']} bits")
    passed = sum(eq["mismatches"].values()) == 0 and rec["max_ulp"] <= 1 and rec["special_mismatches"] == 0
    return {"equivalence": eq, "rec": rec, "seconds": {"equivalence": t_eq, "rec": t_rec}, "passed": passed}
