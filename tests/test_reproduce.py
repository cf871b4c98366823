"""tools/reproduce.sh: its steps list, its refusal of unknown steps, and that every command it
runs parses with the CLI, benchmarks' options included (a renamed option would otherwise only
show after an hour of runs)."""
from __future__ import annotations

import re
import shlex
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
SCRIPT = REPO / "tools" / "reproduce.sh"


def _steps() -> list[tuple[str, str]]:
    text = SCRIPT.read_text()
    block = text[text.index("STEPS=("):text.index("\n)\n", text.index("STEPS=("))]
    return [(m.group(1), m.group(2)) for m in re.finditer(r'^\s+"(\w+)\|[^|]*\|(.*)"$', block, re.M)]


def test_list_and_unknown_step():
    out = subprocess.run(["bash", str(SCRIPT), "--list"], capture_output=True, text=True, check=True).stdout
    names = [n for n, _ in _steps()]
    assert len(names) >= 10 and all(re.search(rf"^\s+{n}\s", out, re.M) for n in names)
    bad = subprocess.run(["bash", str(SCRIPT), "no_such_step"], capture_output=True, text=True)
    assert bad.returncode == 2 and "unknown step" in bad.stderr


@pytest.mark.parametrize("name,cmd", _steps())
def test_step_commands_parse(name, cmd):
    from trisect.cli import build_parser

    for part in cmd.split("&&"):
        argv = shlex.split(part.replace("$T", "trisect").replace("$JOBS", "2")
                           .replace("$LOG", "out/reproduce"))
        assert argv[0] == "trisect", (name, part)
        try:
            args = build_parser().parse_args(argv[1:])
        except SystemExit as exc:  # argparse's way of saying "bad option"
            pytest.fail(f"step {name}: {part.strip()!r} does not parse (exit {exc.code})")
        assert callable(getattr(args, "func", None)), (name, part)
