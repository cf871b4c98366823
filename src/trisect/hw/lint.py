"""`verilator --lint-only -Wall` of every top of the core file's lint target: the
intersection unit in each IU configuration (trisect._config.IU_CONFIGS), the traversal
node step, the blocks, and the whole unit in the default configuration and in the paper's
(frustum culling built). Clean means no warning at all (the only waivers are in rtl/lint.vlt)."""
from __future__ import annotations

from dataclasses import dataclass

from trisect._config import IU_CONFIGS
from trisect.config import load_config
from trisect.hw import sources
from trisect.hw.frame import parameters_for
from trisect.hw.synth.process import run_logged
from trisect.hw.verilator import build_root, param_args, verilator

IU_TOP = "trisect_iu"
RTU_TOP = "trisect_rtu"


@dataclass
class LintResult:
    name: str          # what was linted: an IU configuration name or the top module
    top: str
    params: dict
    clean: bool
    output: str        # Verilator's messages ("" when clean)


def lint_runs() -> list[tuple[str, str, dict]]:
    """(name, top, parameters) of each lint run: every top of the lint target, the IU once
    per configuration, the unit in the default and the paper's configuration."""
    runs = []
    for top in sources.toplevels("lint"):
        if top == IU_TOP:
            runs += [(name, top, params) for name, params in IU_CONFIGS.items()]
        elif top == RTU_TOP:
            runs += [(top, top, {}), (f"{top}_paper", top, parameters_for(load_config("paper")))]
        else:
            runs.append((top, top, {}))
    return runs


def lint(name: str, top: str, params: dict) -> LintResult:
    root = sources.repo_root()
    log = build_root() / "lint" / f"{name}.log"
    log.parent.mkdir(parents=True, exist_ok=True)
    cmd = [verilator(), "--lint-only", "-Wall", *param_args(params), "--top-module", top,
           *map(str, sources.sources("lint"))]
    rc, _ = run_logged(cmd, log, f"lint {name}", cwd=root, check=False)
    text = log.read_text(errors="replace").strip()
    return LintResult(name, top, dict(params), rc == 0 and not text, text)


def lint_all() -> list[LintResult]:
    return [lint(*run) for run in lint_runs()]
