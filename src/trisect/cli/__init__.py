"""The `trisect` command line. Each subcommand lives in its own module, which exposes
`register(subparsers)`; this file only wires them together."""
from __future__ import annotations

import argparse
import importlib
import signal
import sys

from trisect.errors import (EXIT_FAILURE, EXIT_INTERRUPTED, EXIT_OK, EXIT_USAGE, Interrupted,
                            ToolFailed, UserError)

# Subcommand modules, in the order `trisect --help` lists them.
COMMANDS = ("trisect.cli.render", "trisect.cli.sim", "trisect.cli.sweep", "trisect.cli.bench", "trisect.cli.synth", "trisect.cli.rtl", "trisect.cli.fpga")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="trisect",
        description="Open ray-triangle intersection hardware: render scenes with the "
        "bit-accurate model, simulate the unit cycle by cycle, synthesize it.",
        epilog="Exit codes: 0 success, 1 a failure (a check failed, a tool failed, bench embree "
        "missed a target), 2 bad input, 3 bench paper or bench ray wrote its report but missed a "
        "target, 130 interrupted.",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in COMMANDS:
        importlib.import_module(name).register(sub)
    return parser


def _terminate(signum, frame):
    # SIGTERM takes the same clean path as Ctrl-C: child tools are killed, partial outputs removed
    raise KeyboardInterrupt


def main(argv: list[str] | None = None) -> int:
    if signal.getsignal(signal.SIGTERM) is signal.SIG_DFL:
        try:
            signal.signal(signal.SIGTERM, _terminate)
        except ValueError:  # not the main thread (main() called from a worker): leave it
            pass
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return EXIT_USAGE
    try:
        return int(args.func(args) or EXIT_OK)
    except UserError as exc:
        print(f"trisect: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except OSError as exc:  # an unwritable output path, a missing input file, a full disk
        print(f"trisect: error: {exc.strerror or exc}"
              + (f": {exc.filename}" if exc.filename else ""), file=sys.stderr)
        return EXIT_USAGE
    except ToolFailed as exc:
        print(f"trisect {args.command}: {exc}", file=sys.stderr)
        return EXIT_FAILURE
    except (KeyboardInterrupt, Interrupted):
        print("trisect: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
