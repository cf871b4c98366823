"""The store of synthesized results, keyed by what determines them.

The results ship with the package (src/trisect/data/results/, read through
importlib.resources) and `trisect synth` writes them there in a checkout:

    synth.json      every synthesized design per library: {lib: {name: entry}}
    sweep.json      the FP-unit pipeline sweep (points, each with its digest and parameters)
    iu_depth.json   the whole-IU pipeline-depth sweep (likewise)
    gatesim.json    the gate-level equivalence runs
    fpga.json       ECP5 place-and-route entries and post-synthesis runs (trisect.hw.fpga.store)
    synth.md        the markdown report of all of them

An entry is identified by its design (top module), its complete parameter dict (the RTL
parameters plus the multiplier style "Mult"), the library and the period target, and it
carries `rtl_digest`, the digest of the RTL sources it was synthesized from
(trisect.hw.sources.rtl_digest). `lookup` matches all of them: with the RTL sources present
(a checkout) an entry of other RTL does not match; an installed wheel without RTL trusts the
shipped results, which tests/test_synth.py keeps equal to the current RTL.

    entry = lookup("trisect_iu", {"Fold": 2, "Cull": 1, "AddStages": 2, ...})
    entry["fmax_mhz"], entry["area_um2"], entry["per_module"], entry["source"]
"""
from __future__ import annotations

import importlib.resources
import json
import subprocess
from contextlib import contextmanager
from pathlib import Path
from typing import Iterator, NamedTuple

from trisect.errors import UserError
from trisect.hw import sources
from trisect.hw.synth.designs import (DEFAULT_MULT, DEFAULT_PERIOD_NS, IU_TOP, RTU_TOP, TU_TOP, default_params,
                                      iu_config_name, normalize_params, overrides, rtl_available, target_for)
from trisect.outputs import write_json

SYNTH_SCHEMA = 2
FILES = ("synth.json", "sweep.json", "iu_depth.json", "gatesim.json")
# The command that (re)writes each results file, for the messages about a broken one.
WRITTEN_BY = {"synth.json": "trisect synth", "sweep.json": "trisect synth sweep",
              "iu_depth.json": "trisect synth depth", "gatesim.json": "trisect synth gatesim",
              "fpga.json": "trisect fpga"}


class MissingResult(UserError):
    """No stored result matches; the message names the command that produces it."""


def results_dir() -> Path:
    """The package's results directory (in a checkout: src/trisect/data/results)."""
    return Path(str(importlib.resources.files("trisect").joinpath("data", "results")))


def _rerun(*paths: Path) -> str:
    cmds = " or ".join(dict.fromkeys(f"`{WRITTEN_BY.get(p.name, 'trisect synth')}`" for p in paths))
    return f"delete it and rerun the command that wrote it ({cmds})"


def load(name: str, directory: Path | None = None) -> dict:
    """One results file ({} when it does not exist yet); UserError when it is not a JSON object."""
    path = (directory or results_dir()) / name
    if not path.is_file():
        return {}
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except json.JSONDecodeError as exc:
        raise UserError(f"{path} is not valid JSON ({exc}); {_rerun(path)}") from None
    except UnicodeDecodeError:
        raise UserError(f"{path} is not UTF-8 text, so not a results file; {_rerun(path)}") from None
    except RecursionError:  # json recurses into each nested array or object
        raise UserError(f"{path} is nested too deeply to be a results file; {_rerun(path)}") from None
    if not isinstance(data, dict):
        raise UserError(f"{path} holds a JSON {type(data).__name__}, not the object of a results file; "
                        f"{_rerun(path)}")
    return data


@contextmanager
def reading(*paths: Path) -> Iterator[None]:
    """Around code that uses the entries of the results files `paths`: a malformed entry (a key
    missing, a value of the wrong type) becomes a UserError naming the file(s) and the command
    that rewrites them, not a traceback."""
    try:
        yield
    except UserError:
        raise
    except (KeyError, TypeError, ValueError, AttributeError, IndexError, ArithmeticError) as exc:
        raise UserError(f"{' or '.join(map(str, paths))}: a malformed entry ({type(exc).__name__}: {exc}); "
                        f"{_rerun(*paths)}") from None


def check_results_dir(directory: Path, names: tuple[str, ...] = FILES) -> None:
    """UserError unless `directory` holds at least one of the results files `names` (a report
    of nothing is a mistake: a wrong --out)."""
    if not directory.is_dir():
        raise UserError(f"{directory}: no such results directory")
    if not any((directory / n).is_file() for n in names):
        raise UserError(f"{directory} holds no results ({', '.join(names)}): nothing to report; "
                        "give the --out of the run that wrote them")


def library_keys(data: dict) -> list[str]:
    """The library sections of synth.json, the design library first; a UserError for a section
    that is not an object of entries (a report of it would silently leave it out)."""
    libs = [k for k in data if k not in ("meta", "schema")]
    bad = [k for k in libs if not isinstance(data[k], dict)]
    if bad:
        raise UserError(f"synth.json: section {bad[0]!r} is a JSON {type(data[bad[0]]).__name__}, not an object of "
                        f"entries; delete it and rerun the command that wrote it (`{WRITTEN_BY['synth.json']}`)")
    return sorted(libs, key=lambda k: (k != "sky130hd", k != "sg13g2", k))


def _params_text(params: dict) -> str:
    return ", ".join(f"{k}={v}" for k, v in params.items())


def command_for(design: str, params: dict, lib: str = "sky130hd",
                period_ns: float = DEFAULT_PERIOD_NS) -> str:
    """The `trisect synth` command that produces the entry of exactly these parameters."""
    p = normalize_params(design, params)
    mult = p.pop("Mult")
    opts = f" --lib {lib}"
    if mult != DEFAULT_MULT:
        opts += f" --mult {mult}"
    if period_ns != DEFAULT_PERIOD_NS:
        opts += f" --period-ns {period_ns:g}"
    defaults = default_params(design)
    if design == IU_TOP and all(p[k] == defaults[k] for k in p if k not in ("Fold", "Cull")):
        try:
            return f"trisect synth --configs {iu_config_name(p['Fold'], p['Cull'])}{opts}"
        except UserError:
            pass  # not a named configuration: the module command below
    if design == TU_TOP and p == defaults:
        return f"trisect synth --configs tu{opts}"
    if design == RTU_TOP:
        return "trisect synth unit" + "".join(f" -P {k}={v}" for k, v in overrides(design, p).items()) + opts
    return (f"trisect synth module --module {design} "
            + " ".join(f"-P {k}={v}" for k, v in p.items()) + opts)


def current_digest(target: str) -> str | None:
    """The digest of a target's sources now, or None without a checkout (installed wheel)."""
    return sources.rtl_digest(target) if rtl_available() else None


def lookup(design: str, params: dict, lib: str = "sky130hd", *,
           period_ns: float = DEFAULT_PERIOD_NS, directory: Path | None = None) -> dict:
    """The synthesis entry of `design` with exactly `params` (completed with the configured
    defaults and Mult=booth) on `lib` at the period target, synthesized from the current
    RTL; MissingResult otherwise."""
    want = normalize_params(design, params)
    cmd = command_for(design, want, lib, period_ns)
    data = load("synth.json", directory)
    if data and data.get("schema") != SYNTH_SCHEMA:
        raise MissingResult(f"synth.json has schema {data.get('schema')!r}, not {SYNTH_SCHEMA}: "
                            f"rerun `{cmd}`")
    with reading((directory or results_dir()) / "synth.json"):
        found = [(name, e) for name, e in data.get(lib, {}).items()
                 if e.get("design") == design and e.get("params") == want
                 and e.get("period_target_ns") == period_ns]
    what = f"{design} ({_params_text(want)}) on {lib} at a {period_ns:g} ns target"
    if not found:
        raise MissingResult(f"no synthesis result for {what}; produce it with `{cmd}`")
    name, entry = found[0]
    now = current_digest(entry.get("target") or target_for(design))
    if now is not None and entry.get("rtl_digest") != now:
        raise MissingResult(f"the synthesis result for {what} is of other RTL (digest "
                            f"{str(entry.get('rtl_digest'))[:12]}, sources now {now[:12]}); "
                            f"rerun `{cmd}`")
    return {**entry, "source": f"synth.json {lib}.{name}"}


# The whole unit's netlist runs take hours to refresh (its gate-level frame about 1.5 h, its ECP5
# synthesis and packing about 1 h, on two cores), more than a change to the unit can wait for
# within a working session. So they may lag the RTL: a change lands with what every figure is
# computed from current (the unit's synthesis in both libraries, its frames against the
# simulator, the IU and TU results), and these follow. A lagging result is never passed off as
# current: `lag_notices` names each with the RTL it is of, and README.md must carry those
# lines (tests/test_doc_figures.py); `stale()` still lists them. Keyed by results file.
MAY_LAG = {"gatesim.json": "the whole unit's gate-level frame", "fpga.json": "the whole unit's ECP5 synthesis"}


class _Stale(NamedTuple):
    where: str          # the result
    command: str        # what refreshes it
    of: str             # the commit or digest it is of
    lag: str | None     # its MAY_LAG key, when it may lag


def _stale_items(directory: Path | None) -> list[_Stale]:
    if not rtl_available():
        return []
    out = []
    synth = load("synth.json", directory)
    if synth and synth.get("schema") != SYNTH_SCHEMA:
        out.append(_Stale(f"synth.json: schema {synth.get('schema')!r}, not {SYNTH_SCHEMA}", "trisect synth", "", None))
    else:
        for lib in library_keys(synth):
            for name, e in synth[lib].items():
                if e.get("rtl_digest") != current_digest(e["target"]):
                    out.append(_Stale(f"synth.json {lib}.{name}",
                                      command_for(e["design"], e["params"], lib, e["period_target_ns"]),
                                      f"digest {str(e.get('rtl_digest'))[:12]}", None))
    for fname, cmd in (("sweep.json", "trisect synth sweep"), ("iu_depth.json", "trisect synth depth")):
        data = load(fname, directory)
        cmd = data.get("meta", {}).get("command", cmd)
        for p in data.get("points", []):
            if "target" not in p or p.get("rtl_digest") != current_digest(p["target"]):
                out.append(_Stale(f"{fname} {p.get('name', p.get('unit'))}", cmd,
                                  f"digest {str(p.get('rtl_digest'))[:12]}", None))
    fpga = load("fpga.json", directory)
    runs = [("gatesim.json", r) for r in load("gatesim.json", directory).get("runs", [])]
    runs += [("fpga.json postsim", r) for r in fpga.get("postsim", {}).values()]
    for where, r in runs:  # netlist simulations: the RTL and the harness decide them
        if "target" not in r or "harness_target" not in r \
                or r.get("rtl_digest") != current_digest(r["target"]) \
                or r.get("harness_digest") != current_digest(r["harness_target"]):
            out.append(_Stale(f"{where} {r['design']}", r.get("command", "trisect synth gatesim"),
                              f"commit {r['git']}" if r.get("git") else f"digest {str(r.get('rtl_digest'))[:12]}",
                              where if where == "gatesim.json" and r.get("top") == RTU_TOP else None))
    for name, e in fpga.get("entries", {}).items():
        if "target" not in e or e.get("rtl_digest") != current_digest(e["target"]):
            out.append(_Stale(f"fpga.json {name}", e.get("command", "trisect fpga"),
                              f"digest {str(e.get('rtl_digest'))[:12]}",
                              "fpga.json" if e.get("design") == RTU_TOP else None))
    return out


def stale(directory: Path | None = None, *, allow_lag: bool = False) -> list[str]:
    """Every stored result whose digest differs from the current RTL (or that has no digest
    to compare), each with the command that refreshes it; empty without a checkout.
    `allow_lag`: without the whole unit's netlist runs that may lag (MAY_LAG)."""
    return [f"{s.where}: run `{s.command}`" for s in _stale_items(directory) if not (allow_lag and s.lag)]


def lag_notices(directory: Path | None = None, file: str | None = None) -> list[str]:
    """One line per lagging result of MAY_LAG (of results file `file` only, if given), as
    README.md must quote it."""
    return [f"Lagging: {MAY_LAG[s.lag]} is of earlier RTL ({s.of}), not of this checkout's; to refresh it, "
            f"run `{s.command}`." for s in _stale_items(directory) if s.lag and file in (None, s.lag)]


def git_state(repo: Path) -> str:
    """HEAD's short hash, marked when the hardware sources have uncommitted changes."""
    try:
        head = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=repo, capture_output=True,
                              text=True, timeout=30).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--", "rtl", "verif", "generated"],
                               cwd=repo, capture_output=True, text=True, timeout=30).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    return head + (" (rtl/verif modified)" if dirty else "") if head else "unknown"


def merge_synth(path: Path, new: dict, meta: dict) -> dict:
    """Add {lib: {name: entry}} to synth.json at `path` (written atomically)."""
    data = load(path.name, path.parent)
    if data.get("schema") != SYNTH_SCHEMA:
        data = {}  # entries of another schema cannot be matched: start over
    data["schema"] = SYNTH_SCHEMA
    for lib, entries in new.items():
        data.setdefault(lib, {}).update(entries)
    data.setdefault("meta", {}).update(meta)
    path.parent.mkdir(parents=True, exist_ok=True)
    write_json(path, data)
    return data
