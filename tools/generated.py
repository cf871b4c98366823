"""What the generators of generated/ (tools/gen_config.py, tools/gen_registers.py) share: the
command line that writes their outputs or checks that they are current, and the
SystemVerilog lines both emit (package frame, localparams, enums, functions), so that the two
packages are written alike.
"""
from __future__ import annotations

import argparse
import sys
import textwrap
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def main(doc: str, render: Callable[[], dict[Path, str]], errors: tuple[type[Exception], ...],
         source: Path, generator: str) -> int:
    """`generator [--check]`: write every stale output of render(), or with --check only list
    them (exit 1). An error of `errors` while rendering is the source file's fault (exit 2)."""
    ap = argparse.ArgumentParser(description=doc, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--check", action="store_true", help="only check that generated files are current")
    args = ap.parse_args()
    try:
        rendered = render()
    except errors as exc:
        print(f"{source.relative_to(ROOT)}: {exc}", file=sys.stderr)
        return 2
    stale = [path for path, text in rendered.items() if not (path.exists() and path.read_text() == text)]
    if args.check:
        if stale:
            print(f"stale generated files (run python tools/{generator}):", *map(str, stale), sep="\n  ")
            return 1
        return 0
    for path in stale:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(rendered[path])
    return 0


def comment(lead: str, lines: Iterable[str]) -> list[str]:
    """Comment lines (`lead` is "//" or "#"); an empty line is the bare lead."""
    return [f"{lead} {line}" if line else lead for line in lines]


# ---- SystemVerilog -----------------------------------------------------------------------------

def sv_package(name: str, about: Iterable[str], body: Iterable[str]) -> str:
    """A whole package file: the comment `about`, then `body` (indented lines) in the package."""
    return "\n".join([*comment("//", about), f"package {name};", "", *body, "", "endpackage", ""])


def sv_localparam(type_: str, name: str, value: object, doc: str = "") -> str:
    return f"  localparam {type_} {name} = {value};" + (f"  // {doc}" if doc else "")


def sv_enum(base: str, name: str, members: Sequence[tuple[str, object, str]]) -> list[str]:
    """typedef enum `base` {...} `name`; members are (name, value, doc), doc "" for none. Plain
    indices (values 0, 1, ... and no docs) are listed by name only, several to a line."""
    lines = [f"  typedef enum {base} {{"]
    if all(value == i and not doc for i, (_, value, doc) in enumerate(members)):
        text = ", ".join(member for member, _, _ in members)
        lines += textwrap.wrap(text, 100, initial_indent="    ", subsequent_indent="    ")
    else:
        for i, (member, value, doc) in enumerate(members):
            sep = "," if i + 1 < len(members) else ""
            lines.append(f"    {member} = {value}{sep}" + (f"  // {doc}" if doc else ""))
    return lines + [f"  }} {name};"]


def sv_function(ret: str, name: str, args: Iterable[str], decls: Iterable[str], steps: Iterable[str],
                result: str, doc: str = "") -> list[str]:
    """function automatic: its declarations and statements (without the `;`), then return."""
    return [*([f"  // {doc}"] if doc else []),
            f"  function automatic {ret} {name}({', '.join(args)});",
            *(f"    {s};" for s in [*decls, *steps]),
            f"    return {result};", "  endfunction"]
