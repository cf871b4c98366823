"""FPGA flow (docs/fpga.md): the nextpnr report reader, the I/O wrapper, the result store and
its lookup, bad input, Ctrl-C during a run, and one fast end-to-end run: the FP multiplier
alone through synth_ecp5, nextpnr-ecp5 (one seed) and ecppack. The IU and TU runs (3 seeds)
and the post-synthesis simulation of the IU are `trisect fpga` commands, not tests; their
shipped results are checked against the current RTL here."""
from __future__ import annotations

import importlib.util
import json
import re
import subprocess
import sys

import pytest
from interrupt_util import assert_clean_interrupt, interrupt_once_a_tool_runs

from trisect import cli
from trisect.errors import UserError
from trisect.hw import results, sources
from trisect.hw.fpga import cell_models, device, store
from trisect.hw.fpga.designs import default_designs, fpga_design, parse_designs
from trisect.hw.fpga.flow import WRAP_TOP, FpgaFlow, run_designs
from trisect.hw.fpga.pnr_report import clock_timing, over_capacity, utilization
from trisect.hw.fpga.wrapper import wrapper_verilog
from trisect.hw.synth.designs import IU_TOP, RTU_TOP, TU_TOP
from trisect.errors import ToolFailed


def _tools_missing() -> str | None:
    try:
        device.tools()
    except UserError as exc:
        return str(exc)
    return None


TOOLS_MISSING = _tools_missing()
RESOURCES = ("LUT4", "FF", "MULT18X18D", "DP16KD")


def _segment(kind: str, delay: float, frm: str, to: str) -> dict:
    return {"type": kind, "delay": delay, "from": {"cell": frm, "port": "Q", "loc": [1, 1]},
            "to": {"cell": to, "port": "DI", "loc": [2, 2]}}


def test_report_reader_sums_the_critical_path_and_computes_percentages():
    clk = "$glbnet$clk_i"
    path = [_segment("clk-to-q", 0.5, "r1", "r1"), _segment("routing", 1.25, "r1", "l1"),
            _segment("logic", 0.75, "l1", "l1"), _segment("routing", 0.5, "l1", "r2"),
            _segment("setup", 0.25, "r2", "r2")]
    report = {"fmax": {clk: {"achieved": 123.456, "constraint": 100}},
              "critical_paths": [{"from": "<async>", "to": f"posedge {clk}", "path": path[:2]},
                                 {"from": f"posedge {clk}", "to": f"posedge {clk}", "path": path}],
              "utilization": {bel: {"used": 10, "available": 40} for bel in device.RESOURCES.values()}}
    t = clock_timing(report)
    assert t["fmax_mhz"] == 123.46 and t["constraint_mhz"] == 100
    cp = t["critical_path"]
    assert cp["delay_ns"] == 3.25 and cp["logic_levels"] == 1
    assert cp["from"] == "r1.Q" and cp["to"] == "r2.DI"
    assert cp["delay_by_type_ns"] == {"clk-to-q": 0.5, "logic": 0.75, "routing": 1.75, "setup": 0.25}
    u = utilization(report)
    assert set(RESOURCES) <= set(u) and u["LUT4"] == {"bel": "TRELLIS_COMB", "used": 10,
                                                      "available": 40, "percent": 25.0}
    report["fmax"]["other"] = report["fmax"][clk]
    with pytest.raises(ToolFailed, match="one clock"):
        clock_timing(report)
    del report["utilization"]["DP16KD"]
    with pytest.raises(ToolFailed, match="DP16KD"):
        utilization(report)


def test_wrapper_chains_every_port_bit_but_the_clock():
    ports = [("input", "clk_i", 1), ("input", "rst_ni", 1), ("input", "a_i", 32),
             ("output", "y_o", 32), ("output", "valid_o", 1)]
    text, chains = wrapper_verilog(ports, "blk")
    assert chains == {"in_bits": 33, "out_bits": 33}
    assert ".a_i(in_q[32:1])" in text and ".valid_o(out_w[32:32])" in text
    assert ".clk_i(clk_i)" in text
    with pytest.raises(UserError, match="clk_i"):
        wrapper_verilog([("input", "clock", 1), ("output", "y", 1)], "blk")
    with pytest.raises(UserError, match="no outputs"):
        wrapper_verilog([("input", "clk_i", 1)], "blk")


def test_design_names():
    assert parse_designs("all")[-1] == "tu" and "iu_fold2_cull1" in parse_designs("all")
    assert parse_designs("tu_step,fp_mul") == ["tu", "fp_mul"]
    assert fpga_design("tu").top == TU_TOP and fpga_design(default_designs()[0]).top == IU_TOP
    assert fpga_design("rtu").top == RTU_TOP and parse_designs("rtu,tu") == ["rtu", "tu"]
    assert "rtu" not in parse_designs("all")  # the whole unit is half an hour's synthesis: named, not implied


def test_unit_names_with_other_configuration_values():
    """rtu_<Param><n>...: the unit at other configuration values, named as `trisect synth unit`
    names its variants, each value checked as the configuration checks it."""
    from trisect.config import load_config
    from trisect.sim.hardware import unit_params

    d = fpga_design("rtu_CacheIndexMshrs8_CacheNodeMshrs8_CacheVertexMshrs8")
    assert d.top == RTU_TOP and all(d.params[f"Cache{c}Mshrs"] == 8 for c in ("Node", "Index", "Vertex"))
    assert d.params == store.rtl_params(RTU_TOP, unit_params(load_config("mshr8")))  # what bench paper looks up
    assert fpga_design("rtu_IuCull0").params["IuCull"] == 0
    assert store.command_for(RTU_TOP, d.params) == f"trisect fpga --designs {d.name}"
    for bad, message in [("rtu_CacheNodeMshrs8_CacheIndexMshrs8", "is spelled 'rtu_CacheIndexMshrs8_CacheNodeMshrs8'"),
                         ("rtu_SimThreads8", "is spelled 'rtu'"),
                         ("rtu_CacheNodeMshrs0", "cache.node.mshrs = 0 is out of range"),
                         ("rtu_MemIdWidth8", "not a unit parameter of the configuration"),
                         ("rtu_LeafSlots2", "leaf.slots is fixed when the project is built"),
                         ("rtu_", "not a unit parameter"), ("rtu_CacheNodeMshrs\uff11", "not a unit parameter")]:
        with pytest.raises(UserError, match=re.escape(message)):
            fpga_design(bad)
    with pytest.raises(UserError, match="unknown FPGA design"):
        parse_designs("iu_fold3_cull0")


def test_design_names_at_other_pipeline_depths():
    """The ASIC depth sweep's names place the same designs: one spelling each, the
    configuration's ranges."""
    d = fpga_design("iu_fold2_cull1_AddStages3_MulStages3")
    assert d.top == IU_TOP and (d.params["AddStages"], d.params["MulStages"], d.params["RecStages"]) == (3, 3, 3)
    t = fpga_design("tu_step_MulStages4")
    assert t.top == TU_TOP and (t.params["AddStages"], t.params["MulStages"]) == (2, 4)
    assert parse_designs("tu_step_AddStages3_MulStages3") == ["tu_step_AddStages3_MulStages3"]
    for bad, message in [("iu_fold2_cull1_MulStages3_AddStages3", "is spelled 'iu_fold2_cull1_AddStages3_MulStages3'"),
                         ("iu_fold2_cull1_MulStages2", "is spelled 'iu_fold2_cull1'"),
                         ("iu_fold2_cull1_MulStages9", "MulStages must be in 0..8"),
                         ("iu_fold2_cull1_Fold1", "not a pipeline depth"),
                         ("tu_step_RecStages3", "not a pipeline depth of tu_step"),
                         ("tu_step_MulStages3_MulStages3", "given twice"),
                         ("iu_fold2_cull1_", "not a pipeline depth")]:
        with pytest.raises(UserError, match=re.escape(message)):
            fpga_design(bad)
    assert store.command_for(IU_TOP, d.params) == "trisect fpga --designs iu_fold2_cull1_AddStages3_MulStages3"


def _routed(name: str, mhz: float, lut: int, dsp: int) -> dict:
    d = fpga_design(name)
    res = {k: {"used": u, "available": a} for k, u, a in (("LUT4", lut, 83640), ("FF", 1, 83640),
                                                        ("MULT18X18D", dsp, 156))}
    return {**_entry(name, sources.rtl_digest(d.target)), "fmax_mhz": {"median": mhz}, "seeds": [1, 2, 3],
            "utilization": res}


def test_ecp5_rows_simulate_each_routed_depth_at_its_slower_clock(tmp_path):
    """bench paper's FPGA table: a row per depth with both datapaths routed, clocked by the
    slower one, the frame simulated at that depth and clock; a depth without its TU is no row."""
    from trisect.bench import ecp5
    from trisect.config import load_config
    from trisect.render import resolve
    from trisect.sim.budget import Budget
    from trisect.sim.evaluate import evaluate

    store.merge(tmp_path, "entries", {
        "iu_fold2_cull1": _routed("iu_fold2_cull1", 46.0, 20000, 60),
        "tu_step": _routed("tu", 52.0, 19000, 56),
        "iu_fold2_cull1_AddStages3_MulStages3": _routed("iu_fold2_cull1_AddStages3_MulStages3", 71.0, 21000, 60),
        "tu_step_AddStages3_MulStages3": _routed("tu_step_AddStages3_MulStages3", 68.5, 19500, 56),
        "iu_fold2_cull1_AddStages4_MulStages4": _routed("iu_fold2_cull1_AddStages4_MulStages4", 90.0, 22000, 60),
    }, {})
    mesh, cam, _ = resolve("default", None)
    cfg = load_config(None, [])
    table = ecp5.rows(cfg, mesh, cam, 32, 24, Budget(), lambda s: None, directory=tmp_path)
    rows = table["rows"]
    assert [r["depth"] for r in rows] == ["2/2/3/0", "3/3/3/0"] and rows[0]["configured"]
    assert [(r["clock_mhz"], r["limited_by"]) for r in rows] == [(46.0, "IU"), (68.5, "TU")]
    assert rows[1]["lut4"] == 40500 and rows[1]["mult18"] == 116
    deeper = load_config(None, [("iu", "add_stages", 3), ("iu", "mul_stages", 3)])
    want = evaluate(mesh, cam, deeper, 32, 24, clock_mhz=68.5).metrics["cycles"]
    assert rows[1]["cycles"] == want != rows[0]["cycles"]
    assert rows[1]["fps_vs_rpu"] is None  # 32x24 is not the RPU's frame
    md = "\n".join(ecp5.markdown(table))
    assert "Saarland RPU" in md and "| 3/3/3/0 | **68.5**" in md and "no ratio" in md
    met = {t["target"]: t["met"] for t in ecp5.targets(table)}
    assert met == {"ECP5 routed clock": True, "ECP5 conference fps": None, "whole unit fits the ECP5-85": False}
    assert table["unit"]["measured"] is False  # no FPGA entry of the unit: extrapolated, and said so
    # with the unit's packed entry: its utilization, and the blocks that take the most
    flow = _CannedFlow(tmp_path / "build", {"rtu": _util(LUT4=309052, MULT18X18D=273)})
    store.merge(tmp_path, "entries", run_designs(flow, [fpga_design("rtu")], [1], 1)[0], {})
    table = ecp5.rows(cfg, mesh, cam, 32, 24, Budget(), lambda s: None, directory=tmp_path)
    fits = next(t for t in ecp5.targets(table) if t["target"] == "whole unit fits the ECP5-85")
    assert fits["met"] is False and fits["measured"] == "LUT4 370 %, MULT18X18D 175 %"
    assert "LUT4 309,052 of 83,640 (370 %): u_leaf 920, u_iu 308" in fits["note"]
    assert "MULT18X18D 273 of 156 (175 %): u_iu 60" in fits["note"]
    assert "`trisect fpga --designs rtu`" in "\n".join(ecp5.markdown(table))
    empty = ecp5.rows(cfg, mesh, cam, 32, 24, Budget(), lambda s: None, directory=tmp_path / "none")
    assert empty["rows"] == [] and "trisect fpga --designs" in empty["missing"]


def _util(**used) -> dict:
    avail = {"LUT4": 83640, "FF": 83640, "MULT18X18D": 156, "DP16KD": 208, "LUTRAM": 10455, "IO": 365}
    return {k: {"bel": device.RESOURCES[k], "used": used.get(k, 1), "available": a,
                "percent": round(100.0 * used.get(k, 1) / a, 2)} for k, a in avail.items()}


def _stat(top: str, blocks: dict[str, dict]) -> dict:
    """Yosys `stat -json` of the wrapper around `top`, `top` instantiating one module per
    block ({instance: cells}), named as slang names them."""
    mods = {f"\\{WRAP_TOP}": {"num_cells_by_type": {"LUT4": 7, "TRELLIS_FF": 9, top: 1}},
            f"\\{top}": {"num_cells_by_type": {"LUT4": 5, **{f"m{i}${top}.{b}": 1 for i, b in enumerate(blocks)}}}}
    for i, (b, cells) in enumerate(blocks.items()):
        mods[f"\\m{i}${top}.{b}"] = {"num_cells_by_type": {**cells, "$scopeinfo": 2}}
    return {"modules": mods}


class _CannedFlow(FpgaFlow):
    """The flow's bookkeeping (pack first, place only what fits, entries) on canned tool
    results: build directories as synth_ecp5 leaves them, pack and place-and-route reports."""

    def __init__(self, build, packed: dict):
        self.build, self.freq_mhz, self.ecppack = build, 100.0, None
        self.versions, self.packed, self.placed = {"nextpnr": "canned"}, packed, []

    def synth(self, d, nobram=False):
        out = self.design_dir(d)
        out.mkdir(parents=True, exist_ok=True)
        blocks = {"u_leaf": {"LUT4": 900, "CCU2C": 10, "TRELLIS_FF": 40},
                  "u_iu": {"LUT4": 300, "MULT18X18D": 60, "TRELLIS_DPR16X4": 2}} if d.top == RTU_TOP else {}
        (out / "stat.json").write_text(json.dumps(_stat(d.top, blocks)))
        (out / "chains.json").write_text(json.dumps({"in_bits": 3, "out_bits": 2}))
        (out / "rtl_digest").write_text(sources.rtl_digest(d.target))
        (out / "synth_runtime_s").write_text("12.5")
        return out

    def pack(self, d):
        util = self.packed[d.name]
        return {"utilization": util, "over": over_capacity(util), "runtime_s": 1.0}

    def pnr(self, d, seed):
        self.placed.append((d.name, seed))
        cp = {"from": "a.Q", "to": "b.D", "delay_ns": 10.0, "logic_levels": 3, "delay_by_type_ns": {}}
        return {"seed": seed, "fmax_mhz": 100.0 - seed, "critical_path": cp, "utilization": self.packed[d.name],
                "runtime_s": 2.0}


def test_a_design_that_does_not_fit_is_packed_not_placed(tmp_path):
    """Every design is packed first; one over the device's capacity gets its packed
    utilization and per-block cells (no seeds, no clock), the others are placed at every
    seed; the report, the docs table and the block table show both kinds."""
    from trisect.hw import doc_figures
    from trisect.hw.fpga import report

    flow = _CannedFlow(tmp_path, {"rtu": _util(LUT4=309052, MULT18X18D=273),
                                  "fp_mul": _util(LUT4=326, MULT18X18D=4)})
    entries, failed = run_designs(flow, [fpga_design("rtu"), fpga_design("fp_mul")], [1, 2], 1)
    assert failed == [] and flow.placed == [("fp_mul", 1), ("fp_mul", 2)]
    unit, mul = entries["rtu"], entries["fp_mul"]
    assert not store.placed(unit) and store.placed(mul) and mul["fmax_mhz"]["median"] == 98.5
    assert unit["over_capacity"] == ["LUT4", "MULT18X18D"] and unit["seeds"] == [] and unit["per_seed"] == []
    assert unit["utilization"]["LUT4"]["percent"] == 369.5 and unit["runtime_s"] == {"synth": 12.5, "pack": 1.0}
    cells = unit["yosys_cells"]
    assert cells["block"] == {"CCU2C": 10, "LUT4": 1205, "MULT18X18D": 60, "TRELLIS_DPR16X4": 2, "TRELLIS_FF": 40}
    assert cells["wrapper"] == {"LUT4": 7, "TRELLIS_FF": 9} and "sub_blocks" not in mul["yosys_cells"]
    assert cells["sub_blocks"]["(top level)"] == {"LUT4": 5}
    rows = store.block_usage(unit)
    assert [(r["block"], r["lut4_sites"]) for r in rows] == [("u_leaf", 920), ("u_iu", 308), ("(top level)", 5)]
    store.merge(tmp_path, "entries", entries, {})
    md = report.markdown(store.load(tmp_path))
    assert "| rtu | 309,052 / 83,640 (369.5 %) |" in md and "does not fit | LUT4, MULT18X18D over 100 %" in md
    assert "### rtu: the blocks" in md and "| `u_leaf` | 920 (1.1 %) | 900 | 10 | 0 | 40 | 0 | 0 |" in md
    assert "| all blocks | 1,233 (1.5 %) |" in md
    table = doc_figures.fpga_table(store.load(tmp_path))
    assert "**does not fit** (LUT4, MULT18X18D over 100 %)" in table and "`rtu` " not in table.split("Per seed")[1]
    assert "fpga-unit" in doc_figures.regions(tmp_path)["docs/fpga.md"]
    report.write_markdown(tmp_path)  # and the picture of the blocks against the device
    assert (tmp_path / report.UNIT_PNG).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize("text, message", [
    (None, "holds no results"), ("[]", "not the object"), ('{"schema": 7, "entries": {}}', "schema 7"),
    ('{"schema": 1, "entries": {"x": {"utilization": 5}}}', "malformed entry"),
    (b"\xff\xfe", "not UTF-8"),
])
def test_fpga_report_of_a_broken_results_file_is_one_clear_error(tmp_path, capsys, text, message):
    if isinstance(text, bytes):
        (tmp_path / "fpga.json").write_bytes(text)
    elif text is not None:
        (tmp_path / "fpga.json").write_text(text)
    assert cli.main(["fpga", "report", "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert not (tmp_path / "fpga.md").exists()


def test_yosys_statistics_of_unnamed_sub_blocks_are_refused(tmp_path):
    from trisect.hw.fpga.flow import _yosys_cells

    stat = _stat("trisect_rtu", {"u_a": {"LUT4": 1}})
    stat["modules"]["\\trisect_rtu"]["num_cells_by_type"]["plain_module"] = 1
    stat["modules"]["\\plain_module"] = {"num_cells_by_type": {"LUT4": 2}}
    (tmp_path / "stat.json").write_text(json.dumps(stat))
    with pytest.raises(ToolFailed, match="not named"):
        _yosys_cells(tmp_path / "stat.json", "trisect_rtu")


def test_mult18x18d_model_covers_only_the_bypassed_configuration():
    v = cell_models.mult18x18d_model()
    assert v.count("module MULT18X18D") == 1 and "$fatal" in v
    for p in ("REG_INPUTA_CLK", "REG_PIPELINE_CLK", "REG_OUTPUT_CLK"):
        assert f'{p} != "NONE"' in v
    with pytest.raises(UserError, match="DP16KD"):
        cell_models.check_cells({"LUT4": 3, "DP16KD": 1})


@pytest.mark.parametrize("argv, message", [
    (["fpga", "--designs", "iu_fold9_cull0"], "unknown FPGA design"),
    (["fpga", "--designs", "tu_step_MulStages3_AddStages3"], "is spelled"),
    (["fpga", "--seeds", "0"], "--seeds"),
    (["fpga", "--seeds", "33"], "--seeds"),
    (["fpga", "--jobs", "0"], "--jobs"),
    (["fpga", "--freq-mhz", "-5"], "--freq-mhz"),
    (["fpga", "postsim", "--designs", "fp_mul"], "harness"),
    (["fpga", "postsim", "--designs", "rtu"], "harness"),
])
def test_bad_input_is_a_usage_error(argv, message, capsys):
    assert cli.main(argv) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and message in err and "Traceback" not in err


def test_non_integer_seed_count_is_a_usage_error(capsys):
    with pytest.raises(SystemExit) as exc:
        cli.main(["fpga", "--seeds", "three"])
    assert exc.value.code == 2


def _entry(name: str, digest: str | None) -> dict:
    d = fpga_design(name)
    return {"design": d.top, "name": d.name, "target": d.target, "params": dict(d.params),
            "device": device.DEVICE, "freq_target_mhz": device.DEFAULT_FREQ_MHZ,
            "rtl_digest": digest, "fmax_mhz": {"median": 80.0}}


def test_lookup_matches_parameters_constraint_and_rtl_digest(tmp_path):
    d = fpga_design("iu_fold2_cull1")
    now = sources.rtl_digest(d.target)
    store.merge(tmp_path, "entries", {"iu_fold2_cull1": _entry("iu_fold2_cull1", now),
                                      "tu_step": _entry("tu", "0" * 64)}, {})
    e = store.lookup(IU_TOP, {"Fold": 2, "Cull": 1}, directory=tmp_path)
    assert e["name"] == "iu_fold2_cull1" and e["source"] == "fpga.json entries.iu_fold2_cull1"
    with pytest.raises(results.MissingResult, match="--designs iu_fold1_cull0"):
        store.lookup(IU_TOP, {"Fold": 1, "Cull": 0}, directory=tmp_path)
    with pytest.raises(results.MissingResult, match="--freq-mhz 66"):
        store.lookup(IU_TOP, {"Fold": 2, "Cull": 1}, freq_mhz=66.0, directory=tmp_path)
    with pytest.raises(results.MissingResult, match="other RTL"):
        store.lookup(TU_TOP, {}, directory=tmp_path)
    with pytest.raises(UserError, match="no parameter"):
        store.lookup(IU_TOP, {"Folds": 2}, directory=tmp_path)


def test_shipped_results_are_of_the_current_rtl():
    """Every stored FPGA figure was produced from the RTL as it is now, but the whole unit's,
    which may lag (results.MAY_LAG: README.md then says so)."""
    data = store.load()
    entries = data.get("entries", {})
    assert entries, "no FPGA results shipped: run `trisect fpga`"
    for name, e in entries.items():
        if e["design"] != RTU_TOP or e["rtl_digest"] == sources.rtl_digest(e["target"]):
            store.lookup(e["design"], e["params"], freq_mhz=e["freq_target_mhz"])
        if not store.placed(e):  # packed only: it needs more of a resource than the device has
            assert e["over_capacity"] == over_capacity(e["utilization"]) != [], name
            assert e["seeds"] == [] and e["critical_path"] is None, name
            continue
        fmax = [s["fmax_mhz"] for s in e["per_seed"]]
        assert e["seeds"] == [s["seed"] for s in e["per_seed"]] and min(fmax) > 0, name
        assert e["fmax_mhz"]["min"] == min(fmax) and e["fmax_mhz"]["max"] == max(fmax), name
    # the configured IU over at least three placer seeds (issue 12)
    iu = store.lookup(IU_TOP, {})
    assert len(iu["seeds"]) >= 3, iu["seeds"]
    for name, r in data.get("postsim", {}).items():
        assert r["rtl_digest"] == sources.rtl_digest(r["target"]), name
        assert r["harness_digest"] == sources.rtl_digest(r["harness_target"]), name


@pytest.mark.skipif(TOOLS_MISSING is not None, reason=str(TOOLS_MISSING))
def test_fp_mul_placed_and_routed(tmp_path):
    """The flow end to end on the FP multiplier, one seed: utilization from nextpnr's JSON
    report, a routed Fmax, the significand product on MULT18X18D blocks, a bitstream, and
    the stored entry found by lookup."""
    out = tmp_path / "out"
    rc = cli.main(["fpga", "--designs", "fp_mul", "--seeds", "1", "--build-dir",
                   str(tmp_path / "build"), "--out", str(out)])
    assert rc == 0
    data = json.loads((out / "fpga.json").read_text())
    e = data["entries"]["fp_mul"]
    print(json.dumps({k: e[k] for k in ("utilization", "fmax_mhz", "critical_path")}, indent=1))
    for k in RESOURCES:
        u = e["utilization"][k]
        assert set(u) == {"bel", "used", "available", "percent"}
        assert u["available"] > 0 and u["percent"] == round(100 * u["used"] / u["available"], 2)
    assert e["utilization"]["LUT4"]["available"] == 83640  # the LFE5U-85F
    # placement does not change the packing: the pack step's utilization is the routed one
    packed = utilization(json.loads((tmp_path / "build" / "fp_mul" / "pack" / "report.json").read_text()))
    assert {k: packed[k]["used"] for k in RESOURCES} == {k: e["utilization"][k]["used"] for k in RESOURCES}
    assert e["utilization"]["MULT18X18D"]["used"] >= 1
    block = e["yosys_cells"]["block"]
    assert block.get("MULT18X18D", 0) >= 1 and not any(c.startswith("$") for c in block)
    assert e["fmax_mhz"]["median"] > 0 and e["seeds"] == [1]
    cp = e["critical_path"]
    assert cp["delay_ns"] > 0 and cp["logic_levels"] >= 1
    assert abs(1000 / cp["delay_ns"] - e["fmax_mhz"]["median"]) < 0.05 * e["fmax_mhz"]["median"]
    assert e["rtl_digest"] == sources.rtl_digest(e["target"]) and e["tools"]["nextpnr"] != "unknown"
    if device.find_ecppack():
        assert e["bitstream"]["bytes"] > 100_000
        assert (tmp_path / "build" / e["bitstream"]["file"]).is_file()
    found = store.lookup("trisect_fp_mul", {}, directory=out)
    assert found["fmax_mhz"] == e["fmax_mhz"]
    assert "fp_mul" in (out / "fpga.md").read_text()
    # the same run as Ray tasks (a local Ray): the same entry but for the run times
    if importlib.util.find_spec("ray") is not None:
        out_ray = tmp_path / "out_ray"
        # in a child process: Ray's runtime stays out of the test process
        subprocess.run([sys.executable, "-m", "trisect", "fpga", "--designs", "fp_mul", "--seeds", "1",
                        "--build-dir", str(tmp_path / "build"), "--out", str(out_ray), "--ray"],
                       check=True, capture_output=True)
        e_ray = json.loads((out_ray / "fpga.json").read_text())["entries"]["fp_mul"]
        assert _without_times(e_ray) == _without_times(e)


def _without_times(x):
    if isinstance(x, dict):
        return {k: _without_times(v) for k, v in x.items() if k != "runtime_s"}
    return [_without_times(v) for v in x] if isinstance(x, list) else x


@pytest.mark.skipif(TOOLS_MISSING is not None, reason=str(TOOLS_MISSING))
def test_ctrl_c_stops_the_flow_within_a_second(tmp_path):
    """SIGINT while a tool runs: exit 130 within a second, no tool left, no result file."""
    cmd = [sys.executable, "-m", "trisect", "fpga", "--designs", "fp_add", "--seeds", "1",
           "--build-dir", str(tmp_path / "build"), "--out", str(tmp_path / "out")]
    assert_clean_interrupt(interrupt_once_a_tool_runs(cmd))
    assert not (tmp_path / "out" / "fpga.json").exists()
