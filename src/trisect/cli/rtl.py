"""`trisect rtl`: lint, co-simulation and resource report of the SystemVerilog intersection
unit and traversal node step (rtl/, file list rtl/trisect.core), driving Verilator. Needs a
source checkout and `verilator` on PATH.

    trisect rtl lint                    # verilator --lint-only -Wall, every configuration
    trisect rtl cosim [--full]          # FP-unit, IU and TU-step harnesses against the C++ model
    trisect rtl resources               # FP units instantiated per configuration vs paper
    trisect rtl capture SCENE -o FILE   # ray/triangle pairs from a rendered scene

Harness builds are cached in build/rtl/<name> (rebuilt when a source or flag changes); each
harness run leaves its log and JSON result in build/rtl/runs/.
"""
from __future__ import annotations

import argparse
from pathlib import Path

from trisect import outputs
from trisect._config import IU_CONFIGS
from trisect.cli.args import add_command, int_in
from trisect.errors import EXIT_FAILURE, EXIT_OK, EXIT_USAGE, UserError
from trisect.hw import blocks, cosim, lint, resources, streams

MAX_STAGES = 6  # deepest pipeline the --stages option accepts per FP unit
MAX_SEED = 2**64 - 1  # the harnesses' seeds are uint64
MAX_RAYS = 1 << 28  # capture_stream uses at most one frame of primary rays anyway


def register(subparsers) -> None:
    p = add_command(subparsers, "rtl", "lint, co-simulate and count the RTL intersection unit", __doc__)
    sub = p.add_subparsers(dest="rtl_command", metavar="ACTION")
    c = sub.add_parser("cosim", help="run the Verilator harnesses against the C++ model")
    c.add_argument("--full", action="store_true", help="full vector counts (docs/rtl.md)")
    c.add_argument("--seed", type=int_in(0, MAX_SEED), default=1)
    c.add_argument("--config", action="append", choices=list(IU_CONFIGS), metavar="CONFIG",
                   help=f"only this IU configuration ({', '.join(IU_CONFIGS)}; repeatable)")
    c.add_argument("--no-streams", action="store_true", help="skip the bunny/conference streams")
    c.add_argument("--no-fp", action="store_true", help="skip the FP-unit harness")
    c.add_argument("--no-tu", action="store_true", help="skip the traversal node-step harness")
    c.add_argument("--stages", action="append", metavar="ADD/MUL/REC/CMP",
                   help="run the FP units and the IU at these pipeline depths instead of the "
                        "configured ones, e.g. 1/1/1/0 (repeatable; no streams, no TU); the "
                        "measured latency must equal the RTL's timeline")
    c.add_argument("--json", metavar="FILE",
                   help="also write every harness's JSON result, in a list, to FILE")
    c.set_defaults(func=_cmd_cosim)
    b = sub.add_parser("blocks", help="the unit's blocks (control slave, storage wrapper, cache, memory "
                                      "port) against their C++ references, the runs docs/unit.md quotes")
    b.add_argument("--seed", type=int_in(0, MAX_SEED), default=1)
    b.add_argument("--json", metavar="FILE", help="also write every harness's JSON result, in a list, to FILE")
    b.set_defaults(func=_cmd_blocks)
    r = sub.add_parser("resources", help="FP units per configuration beside the paper's counts")
    r.add_argument("--json", metavar="FILE", help="also write the counts as JSON")
    r.set_defaults(func=_cmd_resources)
    li = sub.add_parser("lint", help="verilator --lint-only -Wall on every IU configuration and "
                                     "the TU step")
    li.set_defaults(func=_cmd_lint)
    ca = sub.add_parser("capture", help="write ray/triangle pairs of a manifest scene")
    ca.add_argument("scene")
    ca.add_argument("-o", "--output", required=True)
    ca.add_argument("--rays", type=int_in(1, MAX_RAYS), default=10_000)
    ca.add_argument("--seed", type=int_in(0, MAX_SEED), default=1)
    ca.set_defaults(func=_cmd_capture)
    p.set_defaults(func=_usage(p))


def _usage(parser: argparse.ArgumentParser):
    """`trisect rtl` without an action: the help, exit code 2."""
    def show(args) -> int:
        parser.print_help()
        return EXIT_USAGE
    return show


def parse_stages(items: list[str] | None) -> list[tuple[int, int, int, int]] | None:
    """--stages ADD/MUL/REC/CMP values -> tuples; Fold 2 needs AddStages >= 1
    (rtl/trisect_iu.sv)."""
    if not items:
        return None
    out = []
    for it in items:
        parts = it.split("/")
        if len(parts) != 4 or not all(p.isdigit() for p in parts):
            raise UserError(f"--stages expects ADD/MUL/REC/CMP (e.g. 1/1/1/0), got '{it}'")
        st = tuple(int(p) for p in parts)
        if st[0] < 1 or max(st) > MAX_STAGES:
            raise UserError(f"--stages {it}: AddStages must be in 1..{MAX_STAGES} (Fold 2 needs "
                            f"one), the others in 0..{MAX_STAGES}")
        out.append(st)
    return out


def _cmd_cosim(args) -> int:
    stages = parse_stages(args.stages)
    runs = cosim.cosim(full=args.full, seed=args.seed, configs=args.config,
                       with_streams=not args.no_streams, fp_units=not args.no_fp,
                       tu=not args.no_tu, stages=stages)
    return _verdict(runs, cosim.summary_table(runs), args.json)


def _verdict(runs: list, table: str, json_path: str | None) -> int:
    """The runs' JSON list (--json), their table, every problem, PASS or FAIL."""
    if json_path:
        outputs.write_json(json_path, [r.result for r in runs])
    bad = cosim.problems(runs)
    print("\n" + table)
    for line in bad:
        print(f"FAIL {line}")
    print("== " + ("FAIL" if bad else "PASS"))
    return EXIT_FAILURE if bad else EXIT_OK


def _cmd_resources(args) -> int:
    rows = resources.resources_all()
    print(resources.resources_table(rows))
    print("\npaper: 24 multipliers / 23 adders+subtractors / 6 dividers for the unfolded "
          "preprocess + core; ours counts every unit instantiated in rtl/trisect_iu.sv "
          "(elaborated by Verilator), including the normalize stage's REC, adder, comparators "
          "and scaling multipliers.")
    if args.json:
        outputs.write_json(args.json, rows)
    return EXIT_OK


def _cmd_lint(args) -> int:
    bad = 0
    for res in lint.lint_runs():
        r = lint.lint(*res)
        print(f"{r.name}: {'clean' if r.clean else 'WARNINGS'}")
        if not r.clean:
            print(r.output)
            bad += 1
    return EXIT_FAILURE if bad else EXIT_OK


def _cmd_blocks(args) -> int:
    runs = blocks.run_blocks(args.seed)
    return _verdict(runs, blocks.summary_table(runs), args.json)


def _cmd_capture(args) -> int:
    n = streams.capture_stream(args.scene, args.rays, Path(args.output), args.seed)
    print(f"{n} ray/triangle pairs -> {args.output}")
    return EXIT_OK
