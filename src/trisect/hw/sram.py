"""The OpenRAM SKY130 macro table (config/sram_macros.toml) and the tiling rule of
rtl/trisect_sram.sv (Macros = 1): which macro an array of (words, width, ports) uses, how many
side by side (32-bit macros for the width) and how many banks deep, and the macros' total LEF
area. The rule is the RTL's: arrays of at most storage.flop_max_bits bits are flip-flops
(no macros), larger ones 256-word macros when words <= 256, else 512-word ones.
"""
from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass
from pathlib import Path

from trisect._config import CONFIG
from trisect.errors import UserError

TABLE = Path("config") / "sram_macros.toml"


@dataclass(frozen=True)
class Macro:
    name: str
    words: int
    width: int
    ports: str          # "1rw" or "1rw1r"
    width_um: float
    height_um: float
    source_commit: str

    @property
    def area_um2(self) -> float:
        return self.width_um * self.height_um


@dataclass(frozen=True)
class Tiling:
    macro: Macro
    across: int         # macros side by side (width)
    down: int           # banks (depth)

    @property
    def count(self) -> int:
        return self.across * self.down

    @property
    def area_um2(self) -> float:
        return self.count * self.macro.area_um2


def table_path() -> Path:
    return Path(__file__).resolve().parents[3] / TABLE


def macros(path: Path | None = None) -> dict[str, Macro]:
    path = path or table_path()
    with open(path, "rb") as f:
        data = tomllib.load(f)
    out = {}
    for name, m in data.get("macro", {}).items():
        out[name] = Macro(name, int(m["words"]), int(m["width"]), str(m["ports"]),
                          float(m["lef_width_um"]), float(m["lef_height_um"]),
                          str(m["source_commit"]))
    return out


def tiling(words: int, width: int, ports: int, path: Path | None = None) -> Tiling:
    """The macros trisect_sram #(.Words(words), .Width(width), .Ports(ports), .Macros(1))
    instantiates."""
    if ports not in (1, 2):
        raise UserError(f"sram: ports must be 1 (1rw) or 2 (1rw1r), not {ports}")
    if words < 2 or width < 1:
        raise UserError(f"sram: need words >= 2 and width >= 1 (got {words} x {width})")
    kind = "1rw" if ports == 1 else "1rw1r"
    depth = 256 if words <= 256 else 512
    cands = [m for m in macros(path).values() if m.ports == kind and m.words == depth]
    if len(cands) != 1:
        raise UserError(f"sram: {TABLE} has {len(cands)} {kind} macros of {depth} words")
    m = cands[0]
    return Tiling(m, math.ceil(width / m.width), math.ceil(words / m.words))


def in_flops(words: int, width: int, flop_max_bits: int | None = None) -> bool:
    """True when trisect_sram (Macros = 1) keeps the array in flip-flops: at most
    FlopMaxBits = storage.flop_max_bits bits."""
    limit = CONFIG["storage"]["flop_max_bits"] if flop_max_bits is None else flop_max_bits
    return words * width <= limit


def macro_count(words: int, width: int, ports: int) -> dict[str, int]:
    """Macros per type that trisect_sram (Macros = 1, the configured FlopMaxBits) instantiates:
    {} for an array in flip-flops."""
    if in_flops(words, width):
        return {}
    t = tiling(words, width, ports)
    return {t.macro.name: t.count}
