"""The RTL file list, read from the FuseSoC core file rtl/trisect.core (the only place the
file order is written). Every hardware flow asks this module for a target's files:

    sources("synth_iu")                         # [.../generated/trisect_pkg.sv, ...]
    sources("sim_iu", "cppSource")              # the harness and model C++ of the build
    toplevel("synth_tu")                        # "trisect_tu_step"
    rtl_digest("synth_iu")                      # sha256 hex of the files' contents, in order

Targets: lint, sim_fp, sim_iu, sim_tu, synth_iu, synth_tu (and default).
"""
from __future__ import annotations

import functools
import hashlib
from pathlib import Path

import yaml

from trisect.errors import UserError

CORE_FILE = Path("rtl") / "trisect.core"


def repo_root() -> Path:
    """The source checkout this package sits in; the RTL is not part of an installed wheel."""
    root = Path(__file__).resolve().parents[3]
    if not (root / CORE_FILE).is_file():
        raise UserError(f"the RTL sources are not beside this package ({root / CORE_FILE} is "
                        "missing): the hardware flows need a source checkout")
    return root


@functools.cache
def _core(path: Path, mtime_ns: int) -> dict:
    with open(path, encoding="utf-8") as f:
        text = f.read()
    if not text.startswith("CAPI=2:"):
        raise UserError(f"{path}: not a FuseSoC CAPI2 core file (first line must be 'CAPI=2:')")
    try:
        core = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise UserError(f"{path}: {exc}".replace("\n", " ")) from None
    if not isinstance(core, dict) or not isinstance(core.get("targets"), dict) \
            or not isinstance(core.get("filesets"), dict):
        raise UserError(f"{path}: a core file needs 'filesets' and 'targets' mappings")
    return core


def core() -> dict:
    """The parsed core file (cached until the file changes)."""
    path = repo_root() / CORE_FILE
    return _core(path, path.stat().st_mtime_ns)


def targets() -> list[str]:
    return list(core()["targets"])


def _target(target: str) -> dict:
    tgts = core()["targets"]
    if target not in tgts:
        raise UserError(f"no target '{target}' in {CORE_FILE} (targets: {', '.join(tgts)})")
    return tgts[target]


def _entries(target: str):
    """(path relative to rtl/, attributes) of each file of `target`, in core order."""
    filesets = core()["filesets"]
    for name in _target(target).get("filesets", []):
        if name not in filesets:
            raise UserError(f"{CORE_FILE}: target '{target}' names an unknown fileset '{name}'")
        fs = filesets[name]
        for entry in fs.get("files", []):
            if isinstance(entry, str):
                rel, attrs = entry, {}
            else:
                ((rel, attrs),) = entry.items()
                attrs = attrs or {}
            yield rel, {"file_type": fs.get("file_type", ""), **attrs}


def sources(target: str, file_type: str | None = None, include_files: bool = False) -> list[Path]:
    """Absolute paths of `target`'s files in the core file's order (the generated package
    first). `file_type` keeps only that FuseSoC type (systemVerilogSource, cppSource, vlt);
    headers (is_include_file) are left out unless `include_files`."""
    rtl_dir = repo_root() / CORE_FILE.parent
    out = []
    for rel, attrs in _entries(target):
        if attrs.get("is_include_file") and not include_files:
            continue
        if file_type is not None and attrs["file_type"] != file_type:
            continue
        out.append((rtl_dir / rel).resolve())
    return out


def toplevels(target: str) -> list[str]:
    top = _target(target).get("toplevel")
    if not top:
        raise UserError(f"{CORE_FILE}: target '{target}' has no toplevel")
    return [top] if isinstance(top, str) else list(top)


def toplevel(target: str) -> str:
    """The target's top module (a target with several, such as lint: see `toplevels`)."""
    tops = toplevels(target)
    if len(tops) != 1:
        raise UserError(f"{CORE_FILE}: target '{target}' has {len(tops)} toplevels "
                        f"({', '.join(tops)}): ask for toplevels()")
    return tops[0]


def rtl_digest(target: str) -> str:
    """sha256 hex of the contents of every file of `target` (headers included), in order:
    what a synthesized or simulated result of the target is keyed by."""
    h = hashlib.sha256()
    for path in sources(target, include_files=True):
        data = path.read_bytes()
        h.update(len(data).to_bytes(8, "little"))  # file boundaries count, not just bytes
        h.update(data)
    return h.hexdigest()
