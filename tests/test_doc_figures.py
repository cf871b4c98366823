"""The hardware figures that README.md and docs/ quote are those of the shipped result files
(trisect.hw.doc_figures): a rerun of `trisect synth` / `trisect fpga` that moves a figure
fails here until `trisect synth report` / `trisect fpga report` rewrites the docs' tables and
the README's lines are updated."""
from __future__ import annotations

from pathlib import Path

from trisect.hw import doc_figures, results

REPO = Path(__file__).resolve().parents[1]


def test_docs_tables_are_the_results():
    assert doc_figures.regions(), "no results to generate the tables from"
    assert doc_figures.stale_regions(REPO) == [], "run `trisect synth report` and `trisect fpga report`"


def test_readme_quotes_the_results():
    readme = (REPO / "README.md").read_text()
    lines = doc_figures.readme_lines(results.load("synth.json"), results.load("fpga.json"))
    assert len(lines) == 3  # IU / TU, FPGA, the whole unit
    for line in lines:
        assert line in readme, f"README.md should say: {line}"


def test_readme_names_every_lagging_result():
    """The whole unit's netlist runs may lag the RTL (results.MAY_LAG); README.md then says which,
    of what RTL, and how to refresh it, and carries no such line once they are current."""
    readme = (REPO / "README.md").read_text()
    notices = results.lag_notices()
    for line in notices:
        assert line in readme, f"README.md should say: {line}"
    quoted = [ln for ln in readme.splitlines() if ln.startswith("Lagging: ")]
    assert sorted(quoted) == sorted(notices), "README.md names a lagging result that is current (or another)"


def test_a_moved_figure_is_caught(tmp_path):
    """The check can fail: a result file with another Fmax makes the tables stale."""
    import json
    import shutil

    for name in ("synth.json", "fpga.json"):
        shutil.copy(results.results_dir() / name, tmp_path / name)
    data = json.loads((tmp_path / "synth.json").read_text())
    data["sky130hd"]["iu_fold2_cull1"]["fmax_mhz"] += 1.0
    (tmp_path / "synth.json").write_text(json.dumps(data))
    assert doc_figures.stale_regions(REPO, tmp_path) == ["docs/synthesis.md: region 'synth-results'"]


def test_every_synthesized_unit_has_a_row():
    """The table of synthesized units lists each parameter set once, the configured unit first,
    with a library it was not synthesized in said so; a new entry makes the region stale."""
    import copy

    synth = results.load("synth.json")
    table = doc_figures.unit_variants_table(synth)
    rows = table.splitlines()[2:]
    units = {n for lib in ("sky130hd", "sg13g2") for n, e in synth[lib].items() if e["design"] == "trisect_rtu"}
    assert len(rows) == len(units) and rows[0].startswith("| the configured unit (`rtu`) |")
    extra = copy.deepcopy(synth)
    e = copy.deepcopy(extra["sky130hd"]["rtu"])
    e["params"]["SimThreads"], e["name"] = 4, "rtu_SimThreads4"
    extra["sky130hd"]["rtu_SimThreads4"] = e
    row = doc_figures.unit_variants_table(extra).splitlines()[-1]
    assert row.startswith("| SimThreads=4 |") and row.endswith("| not synthesized |"), row
