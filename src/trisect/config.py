"""Configuration: the Python view of config/trisect.toml (generated `_config.py`) and the
simulator's named configurations overlaid on it (NAME.toml files, `--set SECTION.KEY=VALUE`)."""
from __future__ import annotations

import copy
import tomllib
from pathlib import Path

from trisect._config import CONFIG

# Sections and keys a simulator configuration may set (others belong to other parts of the
# project and are not overridable here). Values are type-checked against config/trisect.toml.
SIM_KEYS = {
    "sim": tuple(CONFIG["sim"]),
    "iu": ("fold", "cull", "add_stages", "mul_stages", "rec_stages", "cmp_stages", "tag_bits"),
    "traversal": ("latency", "stack_depth"),
    "render": ("tile",),
    "cache.node": tuple(CONFIG["cache"]["node"]),
    "cache.index": tuple(CONFIG["cache"]["index"]),
    "cache.vertex": tuple(CONFIG["cache"]["vertex"]),
    "dram": tuple(CONFIG["dram"]),
}
# Used by the Python area model only, never sent to the C++ core.
PY_ONLY = {("sim", "placement_utilization"), ("sim", "sram_um2_per_bit"), ("sim", "sram_2p_um2_per_bit")}
POW2 = {("sim", "packet_width")} | {(f"cache.{c}", k) for c in ("node", "index", "vertex")
                                     for k in ("size_bytes", "line_bytes", "ways", "banks")}
REPLACEMENTS = ("lru", "fifo", "random")
PAPER_AREA_MM2 = 2.89


def repo_root() -> Path:
    return Path(__file__).resolve().parents[2]


def config_dir() -> Path:
    return repo_root() / "config" / "sim"


def list_configs() -> list[str]:
    d = config_dir()
    return sorted(p.stem for p in d.glob("*.toml")) if d.is_dir() else []


def _section(cfg: dict, name: str) -> dict:
    if name.startswith("cache."):
        return cfg["cache"][name.split(".", 1)[1]]
    return cfg[name]


def base_config() -> dict:
    """The simulator-relevant part of config/trisect.toml (a deep copy)."""
    return {k: copy.deepcopy(CONFIG[k]) for k in ("sim", "iu", "traversal", "render", "cache", "dram")}


def _set(cfg: dict, section: str, key: str, value, where: str) -> None:
    if section not in SIM_KEYS:
        raise ValueError(f"{where}: unknown section [{section}] (allowed: {', '.join(SIM_KEYS)})")
    if key not in SIM_KEYS[section]:
        raise ValueError(f"{where}: unknown key {key!r} in [{section}] (allowed: {', '.join(SIM_KEYS[section])})")
    sec = _section(cfg, section)
    old = sec[key]
    if isinstance(old, bool):
        ok = isinstance(value, bool)
    elif isinstance(old, int):
        ok = isinstance(value, int) and not isinstance(value, bool)
    elif isinstance(old, float):
        ok = isinstance(value, (int, float)) and not isinstance(value, bool)
        value = float(value) if ok else value
    else:
        ok = isinstance(value, str)
    if not ok:
        raise ValueError(f"{where}: [{section}] {key} must be {type(old).__name__}, got {value!r}")
    sec[key] = value


def validate(cfg: dict, where: str = "config") -> None:
    """Clear errors for values the simulator cannot use (the C++ core checks them again)."""
    for section, keys in SIM_KEYS.items():
        sec = _section(cfg, section)
        for k in keys:
            v = sec[k]
            if isinstance(v, (int, float)) and not isinstance(v, bool) and v < 0:
                raise ValueError(f"{where}: [{section}] {k} must not be negative, got {v}")
            if (section, k) in POW2 and (v <= 0 or v & (v - 1)):
                raise ValueError(f"{where}: [{section}] {k} must be a power of two, got {v}")
    for c in ("node", "index", "vertex"):
        cc = cfg["cache"][c]
        if cc["replacement"] not in REPLACEMENTS:
            raise ValueError(f"{where}: [cache.{c}] replacement must be one of {', '.join(REPLACEMENTS)}, "
                             f"got {cc['replacement']!r}")
        if cc["line_bytes"] * cc["ways"] > cc["size_bytes"]:
            raise ValueError(f"{where}: [cache.{c}] size_bytes must be >= line_bytes * ways")
    s = cfg["sim"]
    if s["threads"] < 1 or s["threads"] > 1 << cfg["iu"]["tag_bits"]:
        raise ValueError(f"{where}: [sim] threads must be in 1..2^iu.tag_bits = {1 << cfg['iu']['tag_bits']}")
    if cfg["iu"]["fold"] not in (1, 2):
        raise ValueError(f"{where}: [iu] fold must be 1 or 2, got {cfg['iu']['fold']}")
    if not 0 < s["placement_utilization"] <= 1:
        raise ValueError(f"{where}: [sim] placement_utilization must be in (0, 1]")
    if s["clock_mhz"] <= 0:
        raise ValueError(f"{where}: [sim] clock_mhz must be > 0")
    for k in ("sram_um2_per_bit", "sram_2p_um2_per_bit"):
        if not s[k] > 0:
            raise ValueError(f"{where}: [sim] {k} must be > 0, got {s[k]}")


def _overlay(cfg: dict, data: dict, where: str) -> None:
    for section, body in data.items():
        if section == "description" and isinstance(body, str):
            continue
        if section == "cache" and isinstance(body, dict):
            for sub, b in body.items():
                if not isinstance(b, dict):
                    raise ValueError(f"{where}: [cache] must contain tables [cache.node|index|vertex]")
                for k, v in b.items():
                    _set(cfg, f"cache.{sub}", k, v, where)
            continue
        if not isinstance(body, dict):
            raise ValueError(f"{where}: unknown top-level key {section!r}")
        for k, v in body.items():
            _set(cfg, section, k, v, where)


def parse_set(items: list[str]) -> list[tuple[str, str, object]]:
    """`--set cache.node.size_bytes=4096` -> (section, key, value); values parsed as TOML."""
    out = []
    for it in items or ():
        if "=" not in it:
            raise ValueError(f"--set {it!r}: expected SECTION.KEY=VALUE")
        lhs, rhs = it.split("=", 1)
        section, _, key = lhs.strip().rpartition(".")
        if not section:
            raise ValueError(f"--set {it!r}: expected SECTION.KEY=VALUE")
        try:
            value = tomllib.loads(f"v = {rhs.strip()}")["v"]
        except tomllib.TOMLDecodeError:
            value = rhs.strip()  # a bare word, e.g. replacement=fifo
        out.append((section, key, value))
    return out


def load_config(name: str | None = None, sets: list[tuple[str, str, object]] | None = None) -> dict:
    """config/trisect.toml + config/sim/NAME.toml (or a .toml path) + --set overrides."""
    cfg = base_config()
    if name:
        p = Path(name)
        if not (p.suffix == ".toml" and p.exists()):
            p = config_dir() / f"{name}.toml"
        if not p.exists():
            raise ValueError(f"unknown simulator configuration {name!r} (known: {', '.join(list_configs()) or 'none'};"
                             f" or give the path of a .toml file)")
        try:
            data = tomllib.loads(p.read_text())
        except tomllib.TOMLDecodeError as exc:
            raise ValueError(f"{p}: not valid TOML: {exc}") from None
        _overlay(cfg, data, str(p))
        validate(cfg, str(p))
    for section, key, value in sets or ():
        _set(cfg, section, key, value, "--set")
    validate(cfg, "--set" if sets else "config")
    return cfg


def core_dict(cfg: dict) -> dict:
    """Flat {"section.key": value} of everything the C++ core reads."""
    out = {}
    for section, keys in SIM_KEYS.items():
        sec = _section(cfg, section)
        for k in keys:
            if (section, k) not in PY_ONLY:
                out[f"{section}.{k}"] = sec[k]
    return out
