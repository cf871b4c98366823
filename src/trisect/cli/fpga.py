"""`trisect fpga`: the intersection unit, the traversal node step and the whole ray tracing
unit on a Lattice ECP5 LFE5U-85F (docs/fpga.md).

Modes:
  pnr      (default) Yosys synth_ecp5, nextpnr-ecp5's packing, and, for a design that fits
           the device, place and route at --seeds placer seeds: utilization (LUT4, FF,
           MULT18X18D, DP16KD), routed Fmax (median and spread over the seeds), critical
           path, bitstream (ecppack). A design that does not fit is reported with its packed
           utilization (and, for the whole unit, each block's cells) and no clock.
  postsim  post-synthesis simulation of the ECP5 netlist with the ECP5 cell models, driven
           by the co-simulation harness against the bit-accurate model
  report   rewrite fpga.md from fpga.json
"""
from __future__ import annotations

import datetime as _dt
import time
from pathlib import Path

from trisect.cli.args import add_command, add_flow_options, add_netlist_run_options, integer
from trisect.errors import EXIT_FAILURE, EXIT_OK, UserError
from trisect.parallel import backend
from trisect.hw import doc_figures, results, sources
from trisect.hw.fpga import device, store
from trisect.hw.fpga.designs import (POSTSIM_NAMES, default_designs, design_names, fpga_design,
                                     parse_designs)
from trisect.hw.fpga.flow import FpgaFlow, run_designs
from trisect.hw.fpga.postsim import run_postsim
from trisect.hw.fpga.report import write_markdown
from trisect.hw.synth import process
from trisect.hw.synth.process import fmt_time, say

MODES = ("pnr", "postsim", "report")
MAX_SEEDS = 32


def _validate(args) -> list[str]:
    """Every option checked before any tool starts; the design names."""
    if not 1 <= args.seeds <= MAX_SEEDS:
        raise UserError(f"--seeds must be in 1..{MAX_SEEDS}, got {args.seeds}")
    if args.jobs < 1:
        raise UserError(f"--jobs must be >= 1, got {args.jobs}")
    backend(args.ray, args.address)
    if (args.ray or args.address) and args.mode != "pnr":
        raise UserError("--ray / --address run the synthesis and the placer seeds of `trisect fpga` as "
                        f"Ray tasks; mode '{args.mode}' runs on this machine")
    if not 0 < args.freq_mhz <= 1000:
        raise UserError(f"--freq-mhz must be in (0, 1000], got {args.freq_mhz:g}")
    if args.vectors < 1:
        raise UserError(f"--vectors must be >= 1, got {args.vectors}")
    names = parse_designs(args.designs) if args.designs else default_designs()
    if args.mode == "postsim":
        bad = [n for n in names if n not in POSTSIM_NAMES]
        if bad:
            raise UserError(f"post-synthesis simulation needs a co-simulation harness: "
                            f"{', '.join(bad)} has none (choose from {', '.join(POSTSIM_NAMES)})")
    return names


def _meta(flow: FpgaFlow, repo: Path, command: str) -> dict:
    return {"tools": flow.versions, "device": device.DEVICE, "package": device.PACKAGE,
            "command": command, "git": results.git_state(repo),
            "date": _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")}


def main_fpga(args) -> int:
    names = _validate(args)
    out = Path(args.out) if args.out else results.results_dir()
    if args.mode == "report":
        results.check_results_dir(out, (store.FPGA_FILE,))
        md, docs = write_markdown(out), doc_figures.refresh(out)
        say(f"wrote {md}" + "".join(f", updated {d}" for d in docs))
        return EXIT_OK
    repo = sources.repo_root()
    # absolute: YoWASP only sees the directories it mounts (tools.yowasp_env), not the cwd
    build = Path(args.build_dir).resolve() if args.build_dir else repo / "build" / "fpga"
    build.mkdir(parents=True, exist_ok=True)
    t0 = time.time()
    process.reset_stop()
    rc = EXIT_OK
    flow = FpgaFlow(repo, build, args.freq_mhz, bitstream=not args.no_bitstream)
    freq = "" if args.freq_mhz == device.DEFAULT_FREQ_MHZ else f" --freq-mhz {args.freq_mhz:g}"
    if args.mode == "pnr":
        seeds = list(range(1, args.seeds + 1))
        command = f"trisect fpga --designs {','.join(names)} --seeds {args.seeds}{freq}"
        say(f"trisect fpga: {len(names)} design(s) x {len(seeds)} seed(s) on {device.DEVICE} "
            f"{device.PACKAGE}, {args.freq_mhz:g} MHz constraint, {args.jobs} job(s); "
            f"build dir {build}")
        entries, failed = run_designs(flow, [fpga_design(n) for n in names], seeds, args.jobs,
                                      backend(args.ray, args.address))
        for e in entries.values():
            e["command"] = command
        if entries:
            store.merge(out, "entries", entries, _meta(flow, repo, command))
        for line in failed:
            say(f"trisect fpga: failed: {line}")
            rc = EXIT_FAILURE
    else:
        recs = {}
        for n in names:
            r = run_postsim(flow, n, args.vectors, args.seed)
            say(f"  post-synthesis {r['design']}: {r['vectors']:,} vectors, {r['mismatches']} "
                f"mismatches -> {'PASS' if r['passed'] else 'FAIL'} (seed {r['seed']}; "
                f"{r['netlist']})")
            if not r["passed"]:
                rc = EXIT_FAILURE
                if r.get("first_mismatch"):
                    say(f"  first mismatch: {r['first_mismatch']}")
            recs[r["design"]] = r
        store.merge(out, "postsim", recs, _meta(flow, repo, recs[next(iter(recs))]["command"]))
    md = write_markdown(out)
    say(f"trisect fpga: done in {fmt_time(time.time() - t0)}; results in {out / store.FPGA_FILE} "
        f"({md.name})")
    return rc


EPILOG = f"""designs: {', '.join(design_names())}, all (IU configurations + tu)

examples:
  trisect fpga                                   the configured IU and the TU node step, 3 seeds
  trisect fpga --designs iu_fold2_cull1,tu --seeds 3 --jobs 2
  trisect fpga --designs rtu                     the whole unit as configured (synth_ecp5 ~30 min, 4 GB)
  trisect fpga --designs fp_mul --seeds 1        one FP unit alone (a quick check)
  trisect fpga postsim --designs iu_fold2_cull1 --vectors 100000
  trisect fpga report                            rewrite fpga.md from fpga.json

exit codes: 0 ok, 1 a tool failed or post-synthesis mismatches, 2 bad input, 130 interrupted."""


def register(sub) -> None:
    p = add_command(sub, "fpga", "place and route on a Lattice ECP5-85 (Yosys + nextpnr)", __doc__,
                    EPILOG, modes=MODES)
    p.add_argument("--designs", help="comma-separated designs (default: the configured IU and tu)")
    p.add_argument("--seeds", type=integer, default=3, help="placer seeds 1..N (default 3)")
    p.add_argument("--freq-mhz", type=float, default=device.DEFAULT_FREQ_MHZ,
                   help=f"clock constraint for nextpnr (default {device.DEFAULT_FREQ_MHZ:g})")
    p.add_argument("--no-bitstream", action="store_true", help="skip ecppack")
    add_netlist_run_options(p, "postsim")
    add_flow_options(p, "fpga", "tools run at once", "synthesis runs and placer seeds")
    p.set_defaults(func=main_fpga)
