"""argparse value types shared by the subcommands: each rejects a bad value with a message
argparse prints as a usage error (exit code 2)."""
from __future__ import annotations

import argparse
import math
import re


def add_command(sub, name: str, help: str, doc: str | None, epilog: str | None = None,
                modes: tuple[str, ...] | None = None) -> argparse.ArgumentParser:
    """One (sub)command in the style of every trisect command: its module's docstring as the
    description, the examples / exit codes as the epilog, both shown as written; with `modes`,
    a leading optional MODE argument whose default is the first."""
    p = sub.add_parser(name, help=help, description=doc, epilog=epilog,
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    if modes:
        p.add_argument("mode", nargs="?", default=modes[0], choices=modes,
                       help=f"what to run (default {modes[0]})")
    return p


def vec3(text: str) -> tuple[float, float, float]:
    try:
        v = tuple(float(x) for x in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected X,Y,Z numbers, got {text!r}") from None
    if len(v) != 3:
        raise argparse.ArgumentTypeError(f"expected three comma-separated numbers, got {text!r}")
    return v


_DECIMAL = re.compile(r"[+-]?[0-9]+")


def decimal_int(text: str) -> int:
    """`text` as a plain ASCII decimal integer, else ValueError: str.isdigit() takes '²' (which
    int() then refuses) and int() takes '１' (as 1), ' 1' and '1_000'."""
    if not _DECIMAL.fullmatch(text):
        raise ValueError(f"not a decimal integer: {text!r}")
    return int(text)


def _parse(text: str, kind, what: str):
    try:
        return kind(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected {what}, got {text!r}") from None


def integer(text: str) -> int:
    """An argparse type: an ASCII decimal integer (the command checks its range)."""
    return _parse(text, decimal_int, "an integer")


def int_in(lo: int, hi: int):
    """An argparse type: an integer in lo..hi."""
    def parse(text: str) -> int:
        n = _parse(text, decimal_int, "an integer")
        if not lo <= n <= hi:
            raise argparse.ArgumentTypeError(f"must be between {lo} and {hi}, got {n}")
        return n
    return parse


image_size = int_in(1, 16384)


def thread_count(text: str) -> int:
    n = _parse(text, decimal_int, "an integer")
    if n < 0:
        raise argparse.ArgumentTypeError("must be >= 0 (0 = all cores)")
    return n


def positive_float(text: str) -> float:
    x = _parse(text, float, "a number")
    if not (x > 0 and math.isfinite(x)):  # also refuses nan, inf and 1e400 (inf)
        raise argparse.ArgumentTypeError(f"must be a positive number, got {text!r}")
    return x


def float_in(lo: float, hi: float):
    """An argparse type: a number in lo..hi (never nan or inf)."""
    def parse(text: str) -> float:
        x = _parse(text, float, "a number")
        if not lo <= x <= hi:  # false for nan
            raise argparse.ArgumentTypeError(f"must be between {lo:g} and {hi:g}, got {text!r}")
        return x
    return parse


def add_flow_options(p: argparse.ArgumentParser, build: str, jobs_help: str, points: str) -> None:
    """--jobs, --out and --build-dir of the hardware flows (results into the package's data),
    and --ray / --address for their independent `points`."""
    p.add_argument("--jobs", type=integer, default=1, help=f"{jobs_help} (default 1)")
    p.add_argument("--out", help="results directory (default: the package's, "
                   "src/trisect/data/results in a checkout)")
    p.add_argument("--build-dir", help=f"work directory (default <repo>/build/{build})")
    add_cluster_options(p, points)


def add_netlist_run_options(p: argparse.ArgumentParser, mode: str) -> None:
    """--vectors and --seed of a harness run against a synthesized netlist."""
    p.add_argument("--vectors", type=integer, default=100_000, help=f"{mode}: random vectors (default 100000)")
    p.add_argument("--seed", type=integer, default=1, help=f"{mode}: random seed (default 1)")


def add_cluster_options(p: argparse.ArgumentParser, what: str) -> None:
    """--ray / --address: run the independent `what` as Ray tasks (trisect.parallel)."""
    g = p.add_argument_group("cluster (optional extra: pip install 'trisect[cluster]')",
                             "Results are those of the serial run. On a cluster every node needs the same\n"
                             "trisect install; the hardware flows also this checkout's path and their tools.")
    g.add_argument("--ray", action="store_true",
                   help=f"run the {what} as Ray tasks on a local Ray started on this machine")
    g.add_argument("--address", metavar="HOST:PORT",
                   help=f"run the {what} as Ray tasks on the running Ray cluster at HOST:PORT (implies --ray)")
