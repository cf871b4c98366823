"""The configuration source of truth (config/trisect.toml), its generated views, the one
validator (C++, through trisect.config) and the derived quantities."""
from __future__ import annotations

import math
import os
import re
import signal
import subprocess
import sys
import threading
import time
import tomllib
from pathlib import Path

import numpy as np
import pytest

from trisect import _config, _core, config, manifest
from trisect._config import CONFIG, DESCRIPTORS, IU_CONFIGS
from trisect.config import ConfigError, RUNTIME_KEYS
from trisect.errors import UserError

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tools"))
import gen_config  # noqa: E402

TOML = (ROOT / "config" / "trisect.toml").read_text()


# ---- the generator ---------------------------------------------------------------------------

def test_generated_files_are_current():
    res = subprocess.run([sys.executable, str(ROOT / "tools" / "gen_config.py"), "--check"],
                         capture_output=True, text=True)
    assert res.returncode == 0, res.stdout + res.stderr


def test_python_view_matches_descriptors():
    keys = gen_config.load(TOML)
    assert list(DESCRIPTORS) == [k.path for k in keys]
    raw = tomllib.loads(TOML)
    for k in keys:
        node, val = raw, CONFIG
        for part in k.path.split("."):
            node, val = node[part], val[part]
        d = DESCRIPTORS[k.path]
        if "derived" in node:
            fn, args = d["derived"]
            assert node["derived"] == f"{fn}({', '.join(args)})"
        else:
            assert val == node["default"] and type(val) is type(node["default"]), k.path
            assert d["min"] == node.get("min") and d["max"] == node.get("max"), k.path
            assert d["choices"] == tuple(node.get("choices", ())), k.path
        assert d["used_by"] == tuple(node["used_by"]) and d["doc"] == node["doc"], k.path


def test_cpp_key_table_matches_descriptors():
    """The generated C++ table (fields, defaults, ranges) is the descriptors' runtime keys."""
    table = _core.sim_keys()
    assert [e["name"] for e in table] == list(RUNTIME_KEYS)
    for e in table:
        d = DESCRIPTORS[e["name"]]
        assert e["type"] == d["type"] and e["default"] == d["default"], e["name"]
        assert e["pow2"] == d["pow2"] and e["unit"] == d["unit"] and e["doc"] == d["doc"], e["name"]
        assert tuple(e["choices"]) == d["choices"], e["name"]
        assert e.get("min") == d["min"] and e.get("max") == d["max"], e["name"]


def _edited(path: str, **fields) -> str:
    """config/trisect.toml with one descriptor's fields replaced (None removes a field)."""
    raw = tomllib.loads(TOML)
    node = raw
    for part in path.split("."):
        node = node[part]
    for k, v in fields.items():
        if v is None:
            node.pop(k, None)
        else:
            node[k] = v
    return _dump(raw)


def _dump(d: dict, prefix: str = "") -> str:
    def lit(v):
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, str):
            return '"' + v.replace('"', '\\"') + '"'
        if isinstance(v, list):
            return "[" + ", ".join(lit(x) for x in v) + "]"
        if isinstance(v, dict):
            return "{ " + ", ".join(f"{k} = {lit(x)}" for k, x in v.items()) + " }"
        return repr(v)

    out = []
    for name, body in d.items():
        table = f"{prefix}.{name}" if prefix else name
        leaves = {k: v for k, v in body.items() if "default" in v or "derived" in v}
        if leaves:
            out.append(f"[{table}]")
            out += [f"{k} = {lit(v)}" for k, v in leaves.items()]
        subs = {k: v for k, v in body.items() if k not in leaves}
        if subs:
            out.append(_dump(subs, table))
    return "\n".join(out) + "\n"


def test_sv_package_holds_the_keys_the_rtl_reads():
    sv = (ROOT / "generated" / "trisect_pkg.sv").read_text()
    declared = re.findall(r"^  localparam \w+(?: unsigned)? (\w+) =", sv, re.M)
    assert declared == [k.camel for k in gen_config.load(TOML) if "rtl" in k.used_by]


def test_unit_package_holds_the_sizes_of_the_unit():
    """Every key the unit's blocks read, at its configured value (a choice as its index); the
    unit's sizes are not in trisect_pkg, whose digest keys the datapaths' results."""
    sv = (ROOT / "generated" / "trisect_unit_pkg.sv").read_text()
    declared = dict(re.findall(r"^  localparam int unsigned (\w+) = (\d+);", sv, re.M))
    keys = [k for k in gen_config.load(TOML) if "unit" in k.used_by]
    assert list(declared) == [k.camel for k in keys]
    for k in keys:
        want = k.choices.index(k.default) if k.type == "choice" else int(k.default)
        assert int(declared[k.camel]) == want, k.path
    assert {"SimThreads", "SimStackEntries", "CacheVertexBanks", "RenderTile"} <= set(declared)
    assert not {k.camel for k in keys} & {k.camel for k in gen_config.load(TOML) if "rtl" in k.used_by}


def test_dump_round_trips():
    assert gen_config.render_all(_dump(tomllib.loads(TOML))) == gen_config.render_all()


@pytest.mark.parametrize("path, fields, message", [
    ("iu.add_stages", {"default": 9}, "iu.add_stages: default 9 is outside its own range"),
    ("iu.fold", {"default": 3}, "iu.fold: default 3 is outside its own range"),
    ("sim.packet_width", {"default": 3}, "outside its own range"),             # not a power of two
    ("iu.tag_bits", {"max": 1 << 40}, "within 0..4294967295"),                  # beyond uint32
    ("sim.threads", {"min": -1}, "within 0..4294967295"),
    ("dram.latency_ns", {"max": math.inf}, "finite"),
    ("sim.units", {"max": None}, "needs min and max"),
    ("sim.units", {"doc": None}, "needs a one-line doc"),
    ("sim.units", {"used_by": ["gpu"]}, "used_by must be"),
    ("sim.units", {"colour": 1}, "unknown descriptor field"),
    ("sim.units", {"hardware": 2}, "the default must be the hardware value"),
    ("sim.units", {"hardware": True}, "a value of the key's type"),
    ("bvh.max_leaf_size", {"hardware": 6}, "on a runtime key"),
    ("iu.cull", {"min": 0}, "a bool has no range"),
    ("cache.node.replacement", {"choices": None}, "needs choices"),
    ("traversal.latency", {"derived": "tu_latency(iu.add_stages)"}, "takes 2 arguments"),
    ("traversal.latency", {"derived": "latency_of(iu.add_stages)"}, "derived must be one of"),
    ("traversal.latency", {"default": 9}, "a derived key has no default"),
    ("traversal.latency", {"derived": "probe_min(sim.cull_min_rays, iu.add_stages)"}, "a unit-scope function"),
    ("rec.c0_frac_bits", {"default": 1}, "overflow their 1-bit field"),
    ("cache.index.ways", {"max": 512}, r"\[cache\.\*\]: sub-tables must have the same keys"),
    ("cache.vertex.mshrs", {"unit": "lines"}, "only default and doc may differ"),
])
def test_generator_rejects_malformed_descriptors(path, fields, message):
    with pytest.raises(gen_config.ConfigFileError, match=message):
        gen_config.render_all(_edited(path, **fields))


def test_rec_table_fits_its_fields():
    r = CONFIG["rec"]
    assert len(_config.REC_C0) == 1 << r["index_bits"]
    for tab, w in ((_config.REC_C0, r["c0_frac_bits"]), (_config.REC_C1, r["c1_frac_bits"]),
                   (_config.REC_C2, r["c2_frac_bits"])):
        assert max(tab) < 1 << w and min(tab) > 0


# ---- derived quantities ----------------------------------------------------------------------

def _range(path: str) -> range:
    d = DESCRIPTORS[path]
    return range(d["min"], d["max"] + 1)


def test_iu_pipeline_latency_python_equals_cpp():
    n = 0
    for fold in DESCRIPTORS["iu.fold"]["choices"]:
        for a in _range("iu.add_stages"):
            for m in _range("iu.mul_stages"):
                for r in _range("iu.rec_stages"):
                    for c in (0, 1, 8):
                        py = _config.iu_pipeline_latency(fold, a, m, r, c)
                        assert py == _core.cfg_iu_pipeline_latency(fold, a, m, r, c), (fold, a, m, r, c)
                        n += 1
    assert n > 1000
    # The hand sum: pre 2 + cross (3 + 2) + dot (3 + 2 + 2) + rec 4 + mul 3 + add 2 + cmp 1.
    assert _config.iu_pipeline_latency(2, 2, 3, 4, 1) == 24
    # Fold 2 with a combinational REC still waits one cycle for phase B.
    assert _config.iu_pipeline_latency(2, 2, 3, 0, 1) == 21 and _config.iu_pipeline_latency(1, 2, 3, 0, 1) == 20


def test_tu_latency_and_tag_count_python_equal_cpp():
    for a in _range("iu.add_stages"):
        for m in _range("iu.mul_stages"):
            assert _config.tu_latency(a, m) == _core.cfg_tu_latency(a, m) == a + 2 * m + 3
    for b in _range("iu.tag_bits"):
        assert _config.tag_count(b) == _core.cfg_tag_count(b) == 2 ** b
    iu = CONFIG["iu"]
    assert CONFIG["traversal"]["latency"] == _config.tu_latency(iu["add_stages"], iu["mul_stages"])
    assert iu["tags"] == 2 ** iu["tag_bits"]


def test_unit_rules_python_equal_cpp():
    """probe_min and culling_built (unit scope: trisect_unit_pkg, trisect_unit_config.hpp)."""
    lats = sorted({_config.tu_latency(a, m) for a in _range("iu.add_stages") for m in _range("iu.mul_stages")})
    for c in _range("sim.cull_min_rays"):
        for lat in lats:
            pm = _config.probe_min(c, lat)
            assert pm == _core.cfg_probe_min(c, lat) == max(c, lat + 1), (c, lat)
            for cull in (0, 1):
                for w in _range("sim.packet_width"):
                    built = _config.culling_built(cull, pm, w)
                    assert built == _core.cfg_culling_built(cull, pm, w) == int(cull == 1 and pm <= w * w)
    # The default organisation (2 x 2 rays, node step of 9 cycles) builds no culling; the paper's does.
    lat = CONFIG["traversal"]["latency"]
    assert _config.culling_built(1, _config.probe_min(2, lat), 2) == 0
    assert _config.culling_built(1, _config.probe_min(9, lat), 4) == 1


def test_unit_rules_stay_out_of_the_datapaths_files():
    """A unit-scope rule is emitted only where the whole unit reads it: the datapaths' package and
    header, which key their synthesis and netlist-harness results, do not name it."""
    out = gen_config.render_all()
    unit = [n for n, d in gen_config.DERIVED.items() if d.scope == "unit"]
    core = [n for n, d in gen_config.DERIVED.items() if d.scope == "core"]
    assert unit and core
    for name in unit:
        assert f" {name}(" in out["unit_sv"] and f" {name}(" in out["unit_hpp"] and f"def {name}(" in out["py"]
        assert f" {name}(" not in out["sv"] and f" {name}(" not in out["hpp"]
    for name in core:
        assert f" {name}(" in out["sv"] and f" {name}(" in out["hpp"] and f" {name}(" not in out["unit_sv"]


def test_simulator_timing_uses_the_derived_functions():
    cfg = config.load_config(None, [("iu", "add_stages", 1), ("iu", "mul_stages", 3), ("iu", "rec_stages", 0)])
    t = _core.sim_timing(config.core_dict(cfg))
    assert t["latency"] == _config.iu_pipeline_latency(2, 1, 3, 0, 0) + 1
    assert t["tu_latency"] == _config.tu_latency(1, 3) == cfg["traversal"]["latency"]


def test_iu_configs():
    assert IU_CONFIGS == {f"iu_fold{f}_cull{c}": {"Fold": f, "Cull": c}
                          for f in DESCRIPTORS["iu.fold"]["choices"] for c in (0, 1)}
    assert all(_config.iu_config_name(p["Fold"], p["Cull"]) == n for n, p in IU_CONFIGS.items())


# ---- the validator, key by key ---------------------------------------------------------------

def _bad_values(path: str) -> list[tuple[object, str]]:
    """(value, what the message says) for every way a value of this key can be wrong."""
    d = DESCRIPTORS[path]
    t = d["type"]
    out: list[tuple[object, str]] = [([1], "must be"), (None, "must be"), ({"a": 1}, "must be")]
    if t == "int":
        out += [(1.5, "must be int"), (2.0, "must be int"), (True, "must be int"), ("8", "must be int"),
                (10 ** 30, "out of range"), (-10 ** 30, "must not be negative"), (10 ** 5000, "out of range"),
                (2 ** 64, "out of range"), (2 ** 63, "out of range")]
        if d["choices"]:
            out += [(max(d["choices"]) + 1, "is not one of"), (0, "is not one of"), (4294967295, "is not one of"),
                    (-1, "is not one of")]
        else:
            out += [(d["max"] + 1, "out of range"), (4294967295, "out of range"), (-1, "must not be negative")]
            if d["min"] > 0:
                out += [(d["min"] - 1, "out of range")]
            if d["pow2"]:
                odd = next(x for x in range(d["min"] + 1, d["max"]) if x & (x - 1))
                out += [(odd, "power of two")]
    elif t == "real":
        out += [(math.nan, "not a finite number"), (math.inf, "not a finite number"),
                (-math.inf, "not a finite number"), (1e300, "out of range"), (d["max"] * 2 + 1, "out of range"),
                (10 ** 400, "out of range"), (True, "must be float"), ("1.0", "must be float")]
        out += [(-1.0, "must not be negative")] if d["min"] >= 0 else []
        if d["min"] > 0:
            out += [(d["min"] / 2, "out of range")]
    elif t == "bool":
        out += [(1, "must be bool"), ("true", "must be bool"), (0.0, "must be bool")]
    else:
        out += [("plru", "is not one of"), ("", "is not one of"), ("LRU", "is not one of"), (0, "must be str")]
    return out


CASES = [(p, v, what) for p in RUNTIME_KEYS for v, what in _bad_values(p)]


def _case_id(path: str, v) -> str:
    if isinstance(v, int) and abs(v) > 10 ** 12:
        return f"{path}={'-' if v < 0 else ''}2^{abs(v).bit_length() - 1}+"
    return f"{path}={v!r:.20}"


@pytest.mark.parametrize("path, value, what", CASES, ids=[_case_id(p, v) for p, v, _ in CASES])
def test_every_key_range_enforced(path, value, what):
    section, _, key = path.rpartition(".")
    with pytest.raises(ConfigError) as exc:
        config.load_config(None, [(section, key, value)])
    msg = str(exc.value)
    assert isinstance(exc.value, UserError) and isinstance(exc.value, ValueError)
    assert path in msg and what in msg and "\n" not in msg and len(msg) < 300, msg


@pytest.mark.parametrize("path", RUNTIME_KEYS)
def test_every_key_bounds_accepted(path):
    d = DESCRIPTORS[path]
    section, _, key = path.rpartition(".")
    if d["type"] in ("int", "real") and not d["choices"]:
        values = [d["min"], d["max"]]
    else:
        values = list(d["choices"]) or [True, False]
    for v in values:
        try:
            cfg = config.load_config(None, [(section, key, v)])
        except ConfigError as exc:
            # A bound may break a rule relating keys; that message names the rule, not a range.
            assert "range" not in str(exc) and "negative" not in str(exc), exc
            continue
        got = cfg
        for part in path.split("."):
            got = got[part]
        assert got == v


@pytest.mark.parametrize("text, message", [
    ("dram.latency_ns=1e300", "dram.latency_ns = 1e+300 is out of range (allowed: 0..1000000 ns)"),
    ("iu.add_stages=4294967295", "iu.add_stages = 4294967295 is out of range (allowed: 0..8 cycles)"),
    ("iu.tag_bits=40", "iu.tag_bits = 40 is out of range (allowed: 1..16 bits)"),
    ("sim.threads=" + "9" * 5000, "sim.threads: a value of 5000 characters is far outside any allowed range"),
    ("sim.clock_mhz=nan", "sim.clock_mhz = nan is not a finite number"),
    ("sim.threads=65", "sim.threads = 65 exceeds the 2^iu.tag_bits = 64 thread tags"),
    ("traversal.stack_depth=32", "traversal.stack_depth = 32 must be >= bvh.max_depth = 64"),
    ("cache.node.ways=128", "cache.node: size_bytes = 4096 must be >= line_bytes * ways = 8192"),
    ("traversal.latency=3", "traversal.latency is derived (tu_latency of iu.add_stages, iu.mul_stages)"),
    ("iu.tags=3", "iu.tags is derived (tag_count of iu.tag_bits)"),
    ("bvh.max_leaf_size=4", "bvh.max_leaf_size is fixed when the project is built"),
    ("sim.thread=4", "unknown key 'thread' in [sim]"),
    ("cash.node.size_bytes=4096", "unknown section [cash.node]"),
    ("threads=4", "expected SECTION.KEY=VALUE"),
    ("sim.threads", "expected SECTION.KEY=VALUE"),
])
def test_set_messages(text, message):
    with pytest.raises(ConfigError) as exc:
        config.load_config(None, config.parse_set([text]))
    assert message in str(exc.value) and "\n" not in str(exc.value), exc.value


@pytest.mark.parametrize("value, message", [
    ("[" * 2000 + "]" * 2000, "nested too deeply"),
    ("{a=" * 2000 + "1" + "}" * 2000, "nested too deeply"),
    ("8.0", "sim.threads must be int (an integer), got 8.0 (a float)"),
    ("1e3", "got 1000.0 (a float)"),
    ("inf", "got inf (a float)"),
])
def test_set_values_no_key_takes(value, message):
    """A parser's recursion limit is a clear error, and a float for an integer key shows the
    float (the C++ message prints 8.0 as 8)."""
    with pytest.raises(ConfigError, match=re.escape(message)) as exc:
        config.load_config(None, config.parse_set([f"sim.threads={value}"]))
    assert "\n" not in str(exc.value) and len(str(exc.value)) < 200


def test_set_values_parse_as_toml():
    cfg = config.load_config(None, config.parse_set(["cache.vertex.replacement=fifo", "sim.leaf_overlap=true",
                                                     "dram.latency_ns=30", "iu.add_stages=1"]))
    assert cfg["cache"]["vertex"]["replacement"] == "fifo" and cfg["sim"]["leaf_overlap"] is True
    assert cfg["dram"]["latency_ns"] == 30.0 and type(cfg["dram"]["latency_ns"]) is float
    assert cfg["traversal"]["latency"] == _config.tu_latency(1, CONFIG["iu"]["mul_stages"])


def test_core_rejects_bad_dicts_directly():
    """The binding checks types before any conversion: no TypeError, no overflow."""
    for d, message in [({"sim.threads": 10 ** 100}, "out of range"), ({"sim.nope": 1}, "unknown key 'sim.nope'"),
                       ({1: 2}, "keys must be strings"), ({"dram.latency_ns": "60"}, "must be float")]:
        with pytest.raises(ValueError, match=message):
            _core.sim_validate(d)
    _core.sim_validate({})  # the defaults


def test_base_config_validates_and_matches_the_cpp_defaults():
    cfg = config.base_config()
    config.validate(cfg)
    defaults = {e["name"]: e["default"] for e in _core.sim_keys()}
    assert config.core_dict(cfg) == defaults
    with pytest.raises(ConfigError, match="lacks sim.threads"):
        del cfg["sim"]["threads"]
        config.validate(cfg)


# ---- named configurations --------------------------------------------------------------------

def test_named_configs_ship_as_package_data():
    names = config.list_configs()
    assert {"paper", "fold1", "tiny-caches"} <= set(names)
    descriptions = config.describe_configs()
    for n in names:
        assert descriptions[n], f"{n}: no description"
        config.validate(config.load_config(n), n)


@pytest.mark.parametrize("text, message", [
    ("[cache.node]\nsize_bytes = 4096\nbogus = 1\n", "unknown key 'bogus' in [cache.node]"),
    ("[sim]\nthreads = 1e300\n", "sim.threads must be int"),
    ("[dram]\nlatency_ns = 1e300\n", "dram.latency_ns = 1e+300 is out of range"),
    ("threads = 4\n", "unknown top-level key 'threads'"),
    ("[traversal]\nlatency = 4\n", "traversal.latency is derived"),
    ("[sim\nthreads = 4\n", "not valid TOML"),
    ("[sim]\nthreads = " + "9" * 5000 + "\n", "bad.toml"),
    ("[sim]\nthreads = " + "[" * 5000 + "]" * 5000 + "\n", "bad.toml: arrays or tables nested too deeply"),
    ("[sim]\nthreads = " + "9" * 5000 + "\n", "bad.toml: not a configuration file: Exceeds the limit"),
    ("[sim]\nthreads = 8.0\n", "got 8.0"),
])
def test_bad_config_files(tmp_path, text, message):
    p = tmp_path / "bad.toml"
    p.write_text(text)
    with pytest.raises(ConfigError, match=message.replace("[", r"\[").replace("+", r"\+")) as exc:
        config.load_config(str(p))
    assert "\n" not in str(exc.value) and "sys.set_int_max_str_digits" not in str(exc.value)


def test_unreadable_config_files(tmp_path):
    with pytest.raises(ConfigError, match="unknown simulator configuration 'no-such'"):
        config.load_config("no-such")
    with pytest.raises(ConfigError, match="no such configuration file"):
        config.load_config(str(tmp_path / "missing.toml"))
    (tmp_path / "bin.toml").write_bytes(b"\xff\xfe[sim]")
    with pytest.raises(ConfigError, match="not UTF-8"):
        config.load_config(str(tmp_path / "bin.toml"))
    (tmp_path / "big.toml").write_bytes(b"#" * (config.MAX_CONFIG_BYTES + 1))
    with pytest.raises(ConfigError, match="larger than"):
        config.load_config(str(tmp_path / "big.toml"))


# ---- Ctrl-C ----------------------------------------------------------------------------------

def test_sigint_stops_the_simulator_within_a_second():
    """SIGINT during _core.simulate: KeyboardInterrupt out of the call, measured from the signal."""
    if threading.current_thread() is not threading.main_thread():
        pytest.skip("signals are delivered to the main thread")
    e = manifest.get_scene("default")
    mesh, cam = e.load(), e.camera()
    cfg = config.load_config(None, [("sim", "threads", 1), ("sim", "packet_width", 1)])
    sent = []

    def interrupt():
        sent.append(time.perf_counter())
        os.kill(os.getpid(), signal.SIGINT)

    timer = threading.Timer(0.5, interrupt)
    t0 = time.perf_counter()
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            # No progress callback: the interrupt poll alone must notice the signal.
            _core.simulate(np.ascontiguousarray(mesh.vertices, dtype=np.float32),
                           np.ascontiguousarray(mesh.faces, dtype=np.uint32),
                           [float(x) for x in cam.eye], [float(x) for x in cam.target], [float(x) for x in cam.up],
                           float(cam.vfov), 1024, 768, config.core_dict(cfg),
                           CONFIG["bvh"]["max_leaf_size"], CONFIG["bvh"]["sah_bins"])
    finally:
        timer.cancel()
    took = time.perf_counter() - sent[0]
    print(f"KeyboardInterrupt {took * 1000:.0f} ms after SIGINT ({sent[0] - t0:.2f} s into the run)")
    assert took < 1.0
