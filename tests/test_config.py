"""The configuration source of truth and its generated views."""
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tools"))
import gen_config  # noqa: E402


def test_generated_files_are_current():
    res = subprocess.run([sys.executable, str(ROOT / "tools" / "gen_config.py"), "--check"],
                         capture_output=True, text=True)
    assert res.returncode == 0, res.stdout + res.stderr


def test_python_view_matches_toml():
    from trisect._config import CONFIG
    assert CONFIG == tomllib.loads((ROOT / "config" / "trisect.toml").read_text())


@pytest.mark.parametrize("section,key,value,message", [
    ("iu", "fold", 3, "iu.fold must be 1 or 2"),
    ("rec", "index_bits", 2, "rec.index_bits"),
    ("bvh", "max_leaf_size", -1, "must not be negative"),
    ("traversal", "stack_depth", 8, "stack_depth must be >= bvh.max_depth"),
])
def test_bad_values_are_rejected(section, key, value, message):
    cfg = tomllib.loads((ROOT / "config" / "trisect.toml").read_text())
    cfg[section][key] = value
    with pytest.raises(SystemExit, match=message):
        gen_config.validate(cfg)


def test_rec_table_fits_its_fields():
    from trisect._config import CONFIG, REC_C0, REC_C1, REC_C2
    r = CONFIG["rec"]
    assert len(REC_C0) == 1 << r["index_bits"]
    for tab, w in ((REC_C0, r["c0_frac_bits"]), (REC_C1, r["c1_frac_bits"]), (REC_C2, r["c2_frac_bits"])):
        assert max(tab) < 1 << w and min(tab) > 0
