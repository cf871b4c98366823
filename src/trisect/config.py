"""The simulator's per-run configuration, built on the key descriptors of config/trisect.toml
(the generated `trisect._config`).

A configuration is a nested dict like the file ({"sim": {"threads": 8, ...}, "cache":
{"node": {...}}, ...}): `base_config()` holds the defaults, a named configuration (package
data `trisect/data/configs/NAME.toml`, or the path of a .toml file) and `--set SECTION.KEY=VALUE`
overlay the keys marked `runtime`, and `validate()` hands every value to the one validator, the
C++ one (`trisect._core.sim_validate`, cpp/sim/config.cpp), which checks types, each key's range
and the rules relating keys. Derived keys (traversal.latency, iu.tags) are recomputed after.
Errors are `ConfigError`: a `UserError` (one line, exit 2) and a `ValueError`.
"""
from __future__ import annotations

import copy
import tomllib
from importlib import resources
from importlib.resources.abc import Traversable
from pathlib import Path

from trisect import _config, _core
from trisect._config import CONFIG, DESCRIPTORS
from trisect.errors import UserError

# Keys a run may change, in file order; the top-level tables that hold them.
RUNTIME_KEYS = tuple(p for p, d in DESCRIPTORS.items() if d["runtime"])
SECTIONS = tuple(dict.fromkeys(p.split(".", 1)[0] for p in RUNTIME_KEYS))
# A configuration file is a few hundred bytes; refuse to read anything absurdly larger.
MAX_CONFIG_BYTES = 1 << 20


class ConfigError(UserError, ValueError):
    """A configuration that cannot be used: unknown key, bad value, unreadable file."""


def config_dir() -> Traversable:
    """The named configurations shipped with the package."""
    return resources.files("trisect") / "data" / "configs"


def list_configs() -> list[str]:
    d = config_dir()
    return sorted(p.name[:-5] for p in d.iterdir() if p.name.endswith(".toml")) if d.is_dir() else []


def describe_configs() -> dict[str, str]:
    """Name -> the `description` line of each named configuration."""
    return {n: _read(config_dir() / f"{n}.toml", n).get("description", "") for n in list_configs()}


# Keys whose other values the RTL does not implement (config/trisect.toml `hardware`).
HARDWARE_VALUES = {p: d["hardware"] for p, d in DESCRIPTORS.items() if d.get("hardware") is not None}


def simulator_only(cfg: dict) -> list[str]:
    """The settings of `cfg` that exist only in the simulator ("sim.traversal_units = 2 (the RTL
    has 1)"), for exploration: no area, clock or normalized figure is reported for them."""
    out = []
    for path, hw in HARDWARE_VALUES.items():
        v = _get(cfg, path)
        if v != hw:
            show = (lambda x: str(x).lower()) if isinstance(hw, bool) else str
            out.append(f"{path} = {show(v)} (the RTL has {show(hw)})")
    if not out:  # the rest of what the RTL unit does not build (cpp/sim/unit.cpp says what)
        why = _core.sim_rtl_unsupported(core_dict(cfg))
        if why:
            out.append(f"{why} (not in the RTL unit)")
    return out


def base_config() -> dict:
    """The tables of config/trisect.toml that hold simulator keys, as defaults (a deep copy)."""
    return {s: copy.deepcopy(CONFIG[s]) for s in SECTIONS}


def _get(cfg: dict, path: str):
    d = cfg
    for part in path.split("."):
        d = d[part]
    return d


def _put(cfg: dict, path: str, value) -> None:
    *tables, key = path.split(".")
    d = cfg
    for t in tables:
        d = d.setdefault(t, {})
    d[key] = value


def _set(cfg: dict, section: str, key: str, value, where: str) -> None:
    """Store one raw value; the validator checks it. Only the key's existence is checked here."""
    path = f"{section}.{key}"
    d = DESCRIPTORS.get(path)
    if d is not None and d["derived"]:
        fn, args = d["derived"]
        raise ConfigError(f"{where}: {path} is derived ({fn} of {', '.join(args)}); set those instead")
    if d is not None and not d["runtime"]:
        raise ConfigError(f"{where}: {path} is fixed when the project is built (config/trisect.toml); "
                          "a run cannot change it")
    if d is None:
        known = [p.rpartition(".")[2] for p in RUNTIME_KEYS if p.rpartition(".")[0] == section]
        if known:
            raise ConfigError(f"{where}: unknown key {key!r} in [{section}] (known: {', '.join(known)})")
        tables = dict.fromkeys(p.rpartition(".")[0] for p in RUNTIME_KEYS)
        raise ConfigError(f"{where}: unknown section [{section}] (known: {', '.join(tables)})")
    _put(cfg, path, value)


def _leaves(data: dict, prefix: str = ""):
    """(dotted path, value) of every key in a parsed TOML document; descriptor paths stop the walk."""
    for k, v in data.items():
        path = f"{prefix}.{k}" if prefix else k
        if isinstance(v, dict) and path not in DESCRIPTORS:
            yield from _leaves(v, path)
        else:
            yield path, v


def _overlay(cfg: dict, data: dict, where: str) -> None:
    for path, value in _leaves(data):
        if path == "description" and isinstance(value, str):
            continue
        section, _, key = path.rpartition(".")
        if not section:
            raise ConfigError(f"{where}: unknown top-level key {key!r} (expected tables such as [sim], [iu])")
        _set(cfg, section, key, value, where)


def _read(src: Traversable | Path, where: str) -> dict:
    try:
        with src.open("rb") as f:
            raw = f.read(MAX_CONFIG_BYTES + 1)
    except OSError as exc:
        raise ConfigError(f"{where}: cannot read: {exc.strerror or exc}") from None
    if len(raw) > MAX_CONFIG_BYTES:
        raise ConfigError(f"{where}: larger than {MAX_CONFIG_BYTES} bytes: not a configuration file")
    try:
        return tomllib.loads(raw.decode("utf-8"))
    except UnicodeDecodeError:
        raise ConfigError(f"{where}: not UTF-8 text") from None
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{where}: not valid TOML: {exc}") from None
    except ValueError as exc:  # e.g. an integer with more digits than Python converts
        raise ConfigError(f"{where}: not a configuration file: {str(exc).split(';')[0]}") from None
    except RecursionError:  # tomllib recurses into each nested array or inline table
        raise ConfigError(f"{where}: arrays or tables nested too deeply: not a configuration file") from None


def parse_set(items: list[str] | None) -> list[tuple[str, str, object]]:
    """`--set cache.node.size_bytes=4096` -> (section, key, value); values parsed as TOML, a bare
    word (replacement=fifo) as a string."""
    out = []
    for it in items or ():
        lhs, eq, rhs = it.partition("=")
        section, _, key = lhs.strip().rpartition(".")
        if not eq or not section or not key:
            raise ConfigError(f"--set {it[:80]!r}: expected SECTION.KEY=VALUE")
        try:
            value = tomllib.loads(f"v = {rhs.strip()}")["v"]
        except tomllib.TOMLDecodeError:
            value = rhs.strip()
        except ValueError:  # Python refuses integers of more than 4300 digits
            raise ConfigError(f"--set {lhs.strip()}: a value of {len(rhs.strip())} characters is far outside "
                              "any allowed range") from None
        except RecursionError:  # tomllib recurses into each nested array or inline table
            raise ConfigError(f"--set {lhs.strip()}: arrays or tables nested too deeply: no key takes "
                              "such a value") from None
        out.append((section, key, value))
    return out


def core_dict(cfg: dict) -> dict:
    """Flat {"section.key": value} of every runtime key: what the C++ core reads."""
    try:
        return {p: _get(cfg, p) for p in RUNTIME_KEYS}
    except (KeyError, TypeError):
        missing = [p for p in RUNTIME_KEYS if not _has(cfg, p)]
        raise ConfigError(f"configuration lacks {', '.join(missing[:5])}") from None


def _has(cfg: dict, path: str) -> bool:
    try:
        _get(cfg, path)
        return True
    except (KeyError, TypeError):
        return False


def validate(cfg: dict, where: str = "config") -> None:
    """The C++ validator on every runtime value: ConfigError naming the key and what is allowed."""
    values = core_dict(cfg)
    for path, v in values.items():
        if DESCRIPTORS[path]["type"] == "int" and isinstance(v, float):  # the C++ message shows 8.0 as 8
            raise ConfigError(f"{where}: {path} must be int (an integer), got {v!r} (a float)")
    try:
        _core.sim_validate(values)
    except ValueError as exc:
        raise ConfigError(f"{where}: {exc}") from None


def _normalize(cfg: dict) -> None:
    """After validation: reals as float (a TOML 4 is an int) and derived keys recomputed."""
    for path, d in DESCRIPTORS.items():
        if path.split(".", 1)[0] not in cfg:
            continue
        if d["type"] == "real" and d["runtime"]:
            _put(cfg, path, float(_get(cfg, path)))
        elif d["derived"]:
            fn, args = d["derived"]
            _put(cfg, path, getattr(_config, fn)(*(int(_get(cfg, a)) for a in args)))


def config_file(name: str | None) -> Path | None:
    """The file a --config value names when it is a path rather than a named configuration."""
    return Path(name) if name and (name.endswith(".toml") or "/" in name or "\\" in name) else None


def load_config(name: str | None = None, sets: list[tuple[str, str, object]] | None = None) -> dict:
    """Defaults + the named configuration (or .toml path) + --set overrides, validated."""
    cfg = base_config()
    if name:
        src: Traversable | Path | None = config_file(name)
        if src is not None:
            if not src.is_file():
                raise ConfigError(f"{name}: no such configuration file")
        elif name in list_configs():
            src = config_dir() / f"{name}.toml"
        else:
            raise ConfigError(f"unknown simulator configuration {name!r} (known: {', '.join(list_configs()) or 'none'};"
                              " or give the path of a .toml file)")
        where = str(src) if isinstance(src, Path) else name
        _overlay(cfg, _read(src, where), where)
        validate(cfg, where)
    for section, key, value in sets or ():
        _set(cfg, section, key, value, "--set")
    validate(cfg, "--set" if sets else "config")
    _normalize(cfg)
    return cfg
