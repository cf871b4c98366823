"""The standard-cell libraries: synth/libraries.toml (which cells to use, drive, load) and
the files each run derives from the liberty in build/synth/lib/ (the unzipped liberty for
OpenSTA, the mapping liberty without the excluded cells for Yosys/ABC, ABC's constraints)."""
from __future__ import annotations

import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from trisect.errors import UserError
from trisect.hw.synth import liberty

LIBRARIES_FILE = Path("synth") / "libraries.toml"


@dataclass
class LibSetup:
    name: str
    cfg: dict
    lib: liberty.Library
    full_path: Path        # unzipped liberty for OpenSTA
    map_path: Path         # liberty without the excluded cells, for dfflibmap/abc
    constr_path: Path
    excluded: dict
    nand2_area: float
    load_pf: float
    seq_cells: set = field(default_factory=set)

    def summary(self) -> dict:
        """What the results record about the library."""
        return {"liberty": self.cfg["liberty"], "corner": self.cfg["corner"],
                "nand2_cell": self.cfg["nand2"], "nand2_area_um2": self.nand2_area,
                "excluded_cells": len(self.excluded), "input_driver": self.cfg["driver"],
                "output_load_pf": round(self.load_pf, 6)}


def write_if_changed(path: Path, text: str) -> None:
    """Keep the file (and its mtime) when the text is unchanged."""
    if not path.exists() or path.read_text() != text:
        path.write_text(text)


def load_libraries(repo: Path) -> dict:
    with open(repo / LIBRARIES_FILE, "rb") as f:
        return tomllib.load(f)


def liberty_dir(repo: Path) -> Path:
    """Liberty files are read in place beside the checkout, never copied into it."""
    return repo.parent / "shared" / "data" / "liberty"


def prepare_library(repo: Path, name: str, build: Path) -> LibSetup:
    cfgs = load_libraries(repo)
    if name not in cfgs:
        raise UserError(f"unknown library {name!r} (choose from {', '.join(cfgs)})")
    cfg = cfgs[name]
    src = liberty_dir(repo) / cfg["liberty"]
    if not src.is_file():
        raise UserError(f"liberty file missing: {src} (expected beside the checkout in ../shared)")
    try:
        lib = liberty.read_liberty(src)
    except ValueError as exc:
        raise UserError(f"{src}: {exc}") from None
    d = build / "lib"
    d.mkdir(parents=True, exist_ok=True)
    full = d / f"{name}.lib"
    write_if_changed(full, lib.text)
    map_text, excluded = liberty.mapping_liberty(lib, cfg.get("dont_use", []))
    mp = d / f"{name}.map.lib"
    write_if_changed(mp, map_text)
    for key in ("nand2", "driver"):
        if cfg[key] not in lib.cells or cfg[key] in excluded:
            raise UserError(f"{name}: cell {cfg[key]} ({key}) missing or excluded")
    lcell, lpin = cfg["load_pin"]
    load_pf = lib.cells[lcell].pins[lpin].capacitance * lib.cap_unit_pf * cfg["load_fanout"]
    constr = d / f"{name}.constr"
    # ABC's constraint file takes the load in the library's capacitance unit.
    write_if_changed(constr, f"set_driving_cell {cfg['driver']}\n"
                             f"set_load {load_pf / lib.cap_unit_pf:.6f}\n")
    return LibSetup(name=name, cfg=cfg, lib=lib, full_path=full, map_path=mp, constr_path=constr,
                    excluded=excluded, nand2_area=lib.cells[cfg["nand2"]].area, load_pf=load_pf,
                    seq_cells={c.name for c in lib.cells.values() if c.seq})
