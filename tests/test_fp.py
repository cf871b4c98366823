"""Python view of the bit-accurate arithmetic (the heavy proofs run in C++ and in
`trisect bench fp`)."""
import json

import numpy as np
import pytest

from trisect import _core
from trisect.bench import fp
from trisect.cli import main

SEED = 1214


def _bits(x):
    return np.asarray(x, dtype=np.float32).view(np.uint32)


def test_ops_match_numpy_on_normal_range():
    rng = np.random.default_rng(SEED)
    print("seed", SEED)
    a = rng.uniform(-1e3, 1e3, 200_000).astype(np.float32)
    b = rng.uniform(-1e3, 1e3, 200_000).astype(np.float32)
    ab, bb = _bits(a), _bits(b)
    # Away from underflow and overflow, RNE binary32 equals numpy's float32 arithmetic.
    np.testing.assert_array_equal(_core.fp_add(ab, bb), _bits(a + b))
    np.testing.assert_array_equal(_core.fp_sub(ab, bb), _bits(a - b))
    np.testing.assert_array_equal(_core.fp_mul(ab, bb), _bits(a * b))
    np.testing.assert_array_equal(_core.fp_lt(ab, bb), a < b)


def test_specials():
    nan = np.uint32(0x7FC00000)
    r = _core.fp_mul(_bits([0.0, np.inf, 1e-40]), _bits([np.inf, 2.0, 1.0]))
    assert list(r) == [nan, 0x7F800000, 0]  # 0*inf = NaN, inf*2 = inf, subnormal*1 = 0
    assert _core.fp_rec(_bits([2.0]))[0] == _bits([0.5])[0]


def test_rec_error_on_exponent_127():
    rep = _core.check_rec([127])
    assert rep["max_ulp"] <= 1 and rep["special_mismatches"] == 0


def test_bad_arguments_raise():
    with pytest.raises(ValueError, match="same length"):
        _core.fp_add(_bits([1.0, 2.0]), _bits([1.0]))
    with pytest.raises(ValueError, match="exponents"):
        _core.check_rec([0])
    with pytest.raises(ValueError, match="rays must have shape"):
        _core.iu_intersect(np.zeros((2, 7), np.uint32), np.zeros((2, 9), np.uint32), False)


def test_batch_intersection_folded_equals_unfolded():
    rng = np.random.default_rng(SEED)
    rays = rng.integers(0, 2**32, (5000, 8), dtype=np.uint32)
    tris = rng.integers(0, 2**32, (5000, 9), dtype=np.uint32)
    a = _core.iu_intersect(rays, tris, False)
    b = _core.iu_intersect(rays, tris, True)
    for k in ("hit", "t", "u", "v", "det"):
        np.testing.assert_array_equal(a[k], b[k])


def test_bench_fp_chunks_add_up(monkeypatch):
    # `trisect bench fp` runs the checks in chunks (for Ctrl-C); the chunked counts must be the
    # counts of one call: the specials once, every random pair once.
    monkeypatch.setattr(fp, "CHUNK_PAIRS", 1000)
    eq = fp.equivalence(2500, SEED, 0)
    print("seed", SEED)
    assert eq["random_pairs"] == 2500 and eq["chunks"] == 3
    assert eq["special_pairs"] == _core.check_host_equivalence(0, SEED, 0)["special_pairs"]
    assert sum(eq["mismatches"].values()) == 0
    both = _core.check_rec([126, 127])
    merged = fp.rec_error((126, 127))
    for k in ("inputs", "not_correctly_rounded", "max_ulp", "max_error_ulp", "special_mismatches", "table_bits"):
        assert merged[k] == both[k], k


def test_bench_fp_cli(tmp_path):
    out = tmp_path / "fp.json"
    assert main(["bench", "fp", "--pairs", "1e4", "--json", str(out)]) == 0
    data = json.loads(out.read_text())
    assert data["passed"] and data["equivalence"]["random_pairs"] == 10**4
    assert data["rec"]["inputs"] > 12 * 2**24


@pytest.mark.parametrize("argv", [["--pairs", "inf"], ["--pairs", "-1"], ["--pairs", "1e13"], ["--pairs", "x"],
                                  ["--seed", "-1"], ["--seed", str(2**64)], ["--threads", "100000"]])
def test_bench_fp_bad_options(argv, capsys):
    with pytest.raises(SystemExit) as exc:
        main(["bench", "fp", *argv])
    assert exc.value.code == 2
    assert "error: argument" in capsys.readouterr().err
