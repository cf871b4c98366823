"""The `trisect` command line. Each subcommand lives in its own module, which exposes
`register(subparsers)`; this file only wires them together."""
from __future__ import annotations

import argparse
import importlib
import math
import sys

# Subcommand modules, in the order `trisect --help` lists them.
COMMANDS = ("trisect.render", "trisect.sim", "trisect.bench", "trisect.synth", "trisect.rtl")

EXIT_OK, EXIT_FAILURE, EXIT_USAGE = 0, 1, 2


class UserError(Exception):
    """A problem with the user's input: printed as one clear line, exit code 2."""


# argparse value types shared by the subcommands: each rejects a bad value with a message
# argparse prints as a usage error (exit code 2).
def vec3(text: str) -> tuple[float, float, float]:
    try:
        v = tuple(float(x) for x in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected X,Y,Z numbers, got {text!r}") from None
    if len(v) != 3:
        raise argparse.ArgumentTypeError(f"expected three comma-separated numbers, got {text!r}")
    return v


def _parse(text: str, kind, what: str):
    try:
        return kind(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected {what}, got {text!r}") from None


def image_size(text: str) -> int:
    n = _parse(text, int, "an integer")
    if not 1 <= n <= 16384:
        raise argparse.ArgumentTypeError(f"must be between 1 and 16384, got {n}")
    return n


def thread_count(text: str) -> int:
    n = _parse(text, int, "an integer")
    if n < 0:
        raise argparse.ArgumentTypeError("must be >= 0 (0 = all cores)")
    return n


def positive_float(text: str) -> float:
    x = _parse(text, float, "a number")
    if not (x > 0 and math.isfinite(x)):
        raise argparse.ArgumentTypeError("must be a positive number")
    return x


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="trisect",
        description="Open ray-triangle intersection hardware: render scenes with the "
        "bit-accurate model, simulate the unit cycle by cycle, synthesize it.",
        epilog="Exit codes: 0 success, 1 a check or benchmark target failed, 2 bad input.",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in COMMANDS:
        importlib.import_module(name).register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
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
    except KeyboardInterrupt:
        print("trisect: interrupted", file=sys.stderr)
        return 130
