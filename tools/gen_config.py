#!/usr/bin/env python3
"""Generate the C++ header, the SystemVerilog packages and the Python view of
config/trisect.toml (the single source of truth): values, key descriptors, the simulator's
per-run key table, the derived quantities and the reciprocal table. trisect_pkg holds the
keys the datapaths' RTL reads (used_by lists "rtl"), trisect_unit_pkg the sizes of the whole
ray tracing unit's blocks (used_by lists "unit": threads, packets, stacks, caches, tiles) and
the unit's own derived rules, which trisect_unit_config.hpp gives the C++ unit simulator;
sibling sub-tables with the same keys ([cache.node],
[cache.index], ...) are emitted through one C++ struct and one Python descriptor per key.

    python tools/gen_config.py           # write generated files
    python tools/gen_config.py --check   # exit 1 if any generated file is stale

The descriptor format is described in docs/configuration.md. This generator checks only that
the file is well formed, that each default lies in its own declared range and that sibling
sub-tables declare the same keys alike but for default and doc; the validator of
configuration values is the C++ one (cpp/sim/config.cpp), which reads the generated table.
"""
from __future__ import annotations

import ast
import math
import sys
import tomllib
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path

import generated
from generated import sv_function, sv_localparam, sv_package

ROOT = Path(__file__).resolve().parent.parent
CONFIG = ROOT / "config" / "trisect.toml"
OUTPUTS = {
    "hpp": ROOT / "generated" / "trisect_config.hpp",
    "sv": ROOT / "generated" / "trisect_pkg.sv",
    "unit_sv": ROOT / "generated" / "trisect_unit_pkg.sv",
    "unit_hpp": ROOT / "generated" / "trisect_unit_config.hpp",
    "py": ROOT / "src" / "trisect" / "_config.py",
}
HEADER = "generated from config/trisect.toml by tools/gen_config.py: do not edit"
U32_MAX = 0xFFFFFFFF
FIELDS = {"default", "derived", "min", "max", "choices", "pow2", "unit", "used_by", "runtime", "doc", "hardware"}
PARTS = ("rtl", "unit", "model", "sim", "python")


class ConfigFileError(Exception):
    """config/trisect.toml is malformed (a message naming the key)."""


# ---- derived quantities ---------------------------------------------------------------------
# Each is written once here, in a small subset of Python expressions (integers, + - * <<,
# comparisons, and/or, `a if c else b`), and translated into a Python function, a C++ constexpr
# function (trisect::cfg) and an SV function. `lets` are named steps in order. Scope "core":
# trisect_pkg and trisect_config.hpp, which the datapaths (IU, TU, FP units) and their netlist
# harnesses read; scope "unit": trisect_unit_pkg and trisect_unit_config.hpp, read by the
# whole unit only, so that a unit-level rule keys no datapath result.

@dataclass(frozen=True)
class Derived:
    params: tuple[str, ...]
    lets: tuple[tuple[str, str], ...]
    result: str
    doc: str
    scope: str = "core"


DERIVED = {
    "iu_pipeline_latency": Derived(
        params=("fold", "add_stages", "mul_stages", "rec_stages", "cmp_stages"),
        lets=(
            ("t_cross", "add_stages"),                                # preprocess subtractor: E1, E2, T
            ("t_dot", "t_cross + mul_stages + add_stages"),           # cross products: P, Q
            ("t_norm", "t_dot + mul_stages + 2 * add_stages"),        # dot products: det, t', u', v'
            # Fold 2 with a combinational REC still waits one cycle for phase B's t', v'.
            ("rec_wait", "1 if fold == 2 and rec_stages == 0 else rec_stages"),
            ("t_scale", "t_norm + rec_wait"),                         # reciprocal of det
            ("t_cmp", "t_scale + mul_stages + add_stages"),           # scaling multiplier, u + v adder
        ),
        result="t_cmp + cmp_stages",                                  # comparators
        doc="Cycles from the IU accepting a request to its result entering the output FIFO "
            "(rtl/trisect_iu.sv); the IU latency to out_valid is this + 1. Culling requests "
            "travel the same pipeline with the same latency."),
    "tu_latency": Derived(
        params=("add_stages", "mul_stages"),
        lets=(),
        result="add_stages + 2 * mul_stages + 3",
        doc="Cycles of one pipelined traversal node step, the slab test on both children "
            "(rtl/trisect_tu_step.sv): subtract, two multiplies, then three compare/select levels."),
    "tag_count": Derived(
        params=("tag_bits",),
        lets=(),
        result="1 << tag_bits",
        doc="Thread tags (rays or packets in flight) a tag of tag_bits bits can name."),
    "probe_min": Derived(
        params=("cull_min_rays", "tu_latency"),
        lets=(),
        result="cull_min_rays if cull_min_rays > tu_latency else tu_latency + 1",
        doc="Rays a visit needs before its leader probes alone (trisect_rtu's ProbeMin): at least "
            "sim.cull_min_rays and more than the node step's latency, since a probe costs a round "
            "trip through the node step that fewer rays would not win back.",
        scope="unit"),
    "culling_built": Derived(
        params=("iu_cull", "probe_rays", "packet_width"),
        lets=(),
        result="1 if iu_cull != 0 and probe_rays <= packet_width * packet_width else 0",
        doc="1 if the unit builds frustum culling (trisect_rtu's Culling): iu.cull is set and a "
            "packet of packet_width^2 rays can hold a probe's probe_rays (probe_min) rays; else no culling "
            "logic exists, the IU's culling datapath included.",
        scope="unit"),
}


def _derived_of(scope: str) -> dict[str, Derived]:
    return {name: d for name, d in DERIVED.items() if d.scope == scope}

_BINOPS = {ast.Add: "+", ast.Sub: "-", ast.Mult: "*", ast.LShift: "<<"}
_CMPOPS = {ast.Eq: "==", ast.NotEq: "!=", ast.Lt: "<", ast.LtE: "<=", ast.Gt: ">", ast.GtE: ">="}


def _translate(expr: str, names: set[str], int_suffix: str) -> str:
    """A derived-quantity expression in C-like syntax (C++ and SV share it)."""

    def tr(n: ast.AST) -> str:
        if isinstance(n, ast.Constant) and type(n.value) is int and n.value >= 0:
            return f"{n.value}{int_suffix}"
        if isinstance(n, ast.Name):
            if n.id not in names:
                raise ConfigFileError(f"derived expression {expr!r}: unknown name {n.id!r}")
            return n.id
        if isinstance(n, ast.BinOp) and type(n.op) in _BINOPS:
            return f"({tr(n.left)} {_BINOPS[type(n.op)]} {tr(n.right)})"
        if isinstance(n, ast.Compare) and len(n.ops) == 1 and type(n.ops[0]) in _CMPOPS:
            return f"({tr(n.left)} {_CMPOPS[type(n.ops[0])]} {tr(n.comparators[0])})"
        if isinstance(n, ast.BoolOp):
            op = " && " if isinstance(n.op, ast.And) else " || "
            return "(" + op.join(tr(v) for v in n.values) + ")"
        if isinstance(n, ast.IfExp):
            return f"({tr(n.test)} ? {tr(n.body)} : {tr(n.orelse)})"
        raise ConfigFileError(f"derived expression {expr!r}: unsupported {ast.dump(n)}")

    return tr(ast.parse(expr, mode="eval").body)


def _derived_python(name: str, d: Derived) -> str:
    args = ", ".join(f"{p}: int" for p in d.params)
    lines = [f"def {name}({args}) -> int:", f'    """{d.doc}"""']
    names = set(d.params)
    for var, e in d.lets:
        _translate(e, names, "")  # same subset as the C++ and SV versions
        names.add(var)
        lines.append(f"    {var} = {e}")
    _translate(d.result, names, "")
    lines.append(f"    return {d.result}")
    return "\n".join(lines)


def _derived_cpp(name: str, d: Derived) -> str:
    args = ", ".join(f"std::uint32_t {p}" for p in d.params)
    lines = [f"// {d.doc}", f"constexpr std::uint32_t {name}({args}) {{"]
    names = set(d.params)
    for var, e in d.lets:
        lines.append(f"  const std::uint32_t {var} = {_translate(e, names, 'u')};")
        names.add(var)
    lines += [f"  return {_translate(d.result, names, 'u')};", "}"]
    return "\n".join(lines)


def _derived_sv(name: str, d: Derived) -> str:
    names = set(d.params)
    steps = []
    for var, e in d.lets:
        steps.append(f"{var} = {_translate(e, names, '')}")
        names.add(var)
    decls = ["int unsigned " + ", ".join(v for v, _ in d.lets)] if d.lets else []
    return "\n".join(sv_function("int unsigned", name, (f"input int unsigned {p}" for p in d.params), decls,
                                 steps, _translate(d.result, names, ""), d.doc))


def evaluate(name: str, args: list[int]) -> int:
    d = DERIVED[name]
    env = dict(zip(d.params, args))
    for var, e in d.lets:
        env[var] = eval(compile(ast.parse(e, mode="eval"), name, "eval"), {}, dict(env))
    return eval(compile(ast.parse(d.result, mode="eval"), name, "eval"), {}, dict(env))


# ---- descriptors -----------------------------------------------------------------------------

@dataclass
class Key:
    path: str                  # "cache.node.size_bytes"
    table: tuple[str, ...]     # ("cache", "node")
    name: str                  # "size_bytes"
    type: str                  # "int" | "real" | "bool" | "choice" (a string from a list)
    default: object
    min: object = None
    max: object = None
    choices: tuple = ()
    pow2: bool = False
    unit: str = ""
    used_by: tuple[str, ...] = ()
    runtime: bool = False
    doc: str = ""
    derived: tuple[str, tuple[str, ...]] | None = None  # (function, argument key paths)
    hardware: object = None    # the one value the RTL implements; others are simulator only

    @property
    def camel(self) -> str:  # SV localparam name, C++ constant name without the k
        return "".join(p.capitalize() for p in "_".join(self.table + (self.name,)).split("_"))


def _parse_derived(path: str, text: str) -> tuple[str, tuple[str, ...]]:
    try:
        call = ast.parse(text, mode="eval").body
    except SyntaxError:
        call = None
    if not (isinstance(call, ast.Call) and isinstance(call.func, ast.Name) and call.func.id in DERIVED
            and not call.keywords):
        raise ConfigFileError(f"{path}: derived must be one of {', '.join(DERIVED)} applied to keys, got {text!r}")
    args = tuple(ast.unparse(a) for a in call.args)
    if len(args) != len(DERIVED[call.func.id].params):
        raise ConfigFileError(f"{path}: {call.func.id} takes {len(DERIVED[call.func.id].params)} arguments")
    if DERIVED[call.func.id].scope != "core":
        raise ConfigFileError(f"{path}: {call.func.id} is a unit-scope function; a key can derive only from "
                              f"core ones ({', '.join(_derived_of('core'))})")
    return call.func.id, args


def _descriptor(table: tuple[str, ...], name: str, d: dict) -> Key:
    path = ".".join(table + (name,))
    extra = set(d) - FIELDS
    if extra:
        raise ConfigFileError(f"{path}: unknown descriptor field(s) {', '.join(sorted(extra))}")
    if not isinstance(d.get("doc"), str) or not d["doc"]:
        raise ConfigFileError(f"{path}: needs a one-line doc")
    used_by = d.get("used_by")
    if not (isinstance(used_by, list) and used_by and set(used_by) <= set(PARTS)):
        raise ConfigFileError(f"{path}: used_by must be a non-empty list of {', '.join(PARTS)}")
    common = dict(path=path, table=table, name=name, unit=d.get("unit", ""), used_by=tuple(used_by),
                  runtime=bool(d.get("runtime", False)), doc=d["doc"])
    if "derived" in d:
        if set(d) & {"default", "min", "max", "choices", "pow2", "runtime"}:
            raise ConfigFileError(f"{path}: a derived key has no default, range or runtime flag")
        return Key(type="int", default=None, derived=_parse_derived(path, d["derived"]), **common)
    if "default" not in d:
        raise ConfigFileError(f"{path}: needs a default (or derived)")
    v = d["default"]
    typ = {bool: "bool", int: "int", float: "real", str: "choice"}.get(type(v))
    if typ is None:
        raise ConfigFileError(f"{path}: default must be an int, float, bool or string")
    k = Key(type=typ, default=v, min=d.get("min"), max=d.get("max"), choices=tuple(d.get("choices", ())),
            pow2=bool(d.get("pow2", False)), hardware=d.get("hardware"), **common)
    _check_descriptor(k)
    if k.hardware is not None:
        if type(k.hardware) is not type(k.default) or not k.runtime:
            raise ConfigFileError(f"{path}: hardware must be a value of the key's type, on a runtime key")
        if k.hardware != k.default:
            raise ConfigFileError(f"{path}: the default must be the hardware value {k.hardware!r}")
    return k


def _check_descriptor(k: Key) -> None:
    """The range is well formed, fits the C++ type, and holds the default (generic checks)."""
    has_range = k.min is not None or k.max is not None
    if k.type == "bool":
        if has_range or k.choices or k.pow2:
            raise ConfigFileError(f"{k.path}: a bool has no range")
        return
    if k.type == "choice":
        if has_range or k.pow2 or not k.choices or not all(isinstance(c, str) for c in k.choices):
            raise ConfigFileError(f"{k.path}: a string key needs choices = [strings]")
    elif k.choices:
        if has_range or not all(type(c) is type(k.default) for c in k.choices):
            raise ConfigFileError(f"{k.path}: choices of the default's type, without min/max")
    else:
        if k.min is None or k.max is None:
            raise ConfigFileError(f"{k.path}: needs min and max (or choices)")
        num = int if k.type == "int" else (int, float)
        if not all(isinstance(x, num) and not isinstance(x, bool) for x in (k.min, k.max)) \
                or not (math.isfinite(k.min) and math.isfinite(k.max) and k.min <= k.max):
            raise ConfigFileError(f"{k.path}: min and max must be finite {k.type}s with min <= max")
    if k.type == "int":
        lo, hi = (min(k.choices), max(k.choices)) if k.choices else (k.min, k.max)
        if lo < 0 or hi > U32_MAX:
            raise ConfigFileError(f"{k.path}: integer range must lie within 0..{U32_MAX} (uint32)")
    if k.pow2 and k.type != "int":
        raise ConfigFileError(f"{k.path}: pow2 applies to integers")
    if k.choices:
        ok = k.default in k.choices
    elif k.type == "choice":
        ok = True
    else:
        ok = k.min <= k.default <= k.max
    if ok and k.pow2:
        ok = k.default > 0 and k.default & (k.default - 1) == 0
    if not ok:
        raise ConfigFileError(f"{k.path}: default {k.default!r} is outside its own range ({allowed(k)})")


def allowed(k: Key) -> str:
    if k.choices:
        return "one of " + ", ".join(map(str, k.choices))
    if k.type == "bool":
        return "true or false"
    return f"{k.min}..{k.max}" + (", a power of two" if k.pow2 else "")


def load(text: str) -> list[Key]:
    """Every key of the file, in file order, derived values evaluated."""
    raw = tomllib.loads(text)
    keys: list[Key] = []

    def walk(table: tuple[str, ...], body: dict) -> None:
        for name, v in body.items():
            if isinstance(v, dict) and ("default" in v or "derived" in v):
                keys.append(_descriptor(table, name, v))
            elif isinstance(v, dict):
                walk(table + (name,), v)
            else:
                raise ConfigFileError(f"{'.'.join(table + (name,))}: expected a descriptor table "
                                      "{ default = ..., ... } (docs/configuration.md)")

    walk((), raw)
    by_path = {k.path: k for k in keys}
    for k in keys:
        if k.derived:
            fn, args = k.derived
            for a in args:
                if a not in by_path or by_path[a].type not in ("int", "bool") or by_path[a].derived:
                    raise ConfigFileError(f"{k.path}: argument {a} is not an integer key")
            k.default = evaluate(fn, [int(by_path[a].default) for a in args])
    return keys


# ---- reciprocal table ------------------------------------------------------------------------

def rec_tables(v: dict) -> tuple[list[int], list[int], list[int]]:
    """Taylor coefficients around each segment midpoint, rounded to nearest."""
    k = v["rec.index_bits"]
    c0, c1, c2 = [], [], []
    for i in range(1 << k):
        x0 = 1 + Fraction(2 * i + 1, 1 << (k + 1))
        c0.append(round((1 / x0) * (1 << v["rec.c0_frac_bits"])))
        c1.append(round((1 / x0**2) * (1 << v["rec.c1_frac_bits"])))
        c2.append(round((1 / x0**3) * (1 << v["rec.c2_frac_bits"])))
    return c0, c1, c2


def check_supported(v: dict) -> None:
    """What the arithmetic implements at all (not a range: the RTL and model assume it)."""
    for name, tab, w in zip(("c0", "c1", "c2"), rec_tables(v),
                            (v["rec.c0_frac_bits"], v["rec.c1_frac_bits"], v["rec.c2_frac_bits"])):
        if max(tab) >= 1 << w:
            raise ConfigFileError(f"rec.{name}_frac_bits: table entries overflow their {w}-bit field")


# ---- outputs ---------------------------------------------------------------------------------

def _camel(parts) -> str:
    return "".join(p.capitalize() for p in "_".join(parts).split("_"))


@dataclass
class SharedTables:
    """Sibling sub-tables declaring the same keys ([cache.node], [cache.index], ...): one C++
    struct and one descriptor per key serve them all; each table has its own defaults and docs."""
    parent: tuple[str, ...]       # ("cache",)
    tables: dict[str, list[Key]]  # "node" -> its keys, in file order

    @property
    def fields(self) -> list[Key]:
        return next(iter(self.tables.values()))

    @property
    def struct(self) -> str:  # C++ struct name
        return _camel(self.parent) + "Params"

    @property
    def py_name(self) -> str:  # prefix of the Python tables
        return "_" + "_".join(self.parent).upper()

    def label(self) -> str:
        return ", ".join(f"[{'.'.join(self.parent + (t,))}]" for t in self.tables)


def _alike(k: Key) -> tuple:
    """What the keys of shared sub-tables have in common: everything but default and doc."""
    return (k.name, k.type, k.min, k.max, k.choices, k.pow2, k.unit, k.used_by, k.runtime, k.derived)


def shared_tables(keys: list[Key]) -> dict[tuple[str, ...], SharedTables]:
    groups: dict[tuple[str, ...], SharedTables] = {}
    for k in keys:
        if len(k.table) == 2:
            g = groups.setdefault(k.table[:1], SharedTables(k.table[:1], {}))
            g.tables.setdefault(k.table[1], []).append(k)
    for g in groups.values():
        if len({tuple(map(_alike, ks)) for ks in g.tables.values()}) != 1:
            raise ConfigFileError(f"[{g.parent[0]}.*]: sub-tables must have the same keys with the same "
                                  "descriptors (only default and doc may differ)")
    return groups


def _has_enum(k: Key) -> bool:
    """A choice key the C++ stores as an enum: the simulator's per-run keys and struct fields."""
    return k.type == "choice" and (k.runtime or len(k.table) == 2)


def _cpp_type(k: Key) -> str:
    if _has_enum(k):
        return _camel([k.name])
    return {"bool": "bool", "int": "std::uint32_t", "choice": "const char*", "real": "double"}[k.type]


def _cpp_literal(k: Key, v) -> str:
    if k.type == "bool":
        return "true" if v else "false"
    if k.type == "int":
        return f"{v}u"
    if k.type == "choice":
        return f"{_camel([k.name])}::k{_camel([v])}" if _has_enum(k) else _cstr(v)
    return repr(float(v))


def _cstr(s: str) -> str:
    return '"' + s.replace("\\", "\\\\").replace('"', '\\"') + '"'


def _derived_call(k: Key, prefix: str, camel_of: dict[str, str]) -> str:
    fn, args = k.derived
    return f"{fn}(" + ", ".join(prefix + camel_of[a] for a in args) + ")"


def gen_hpp(keys: list[Key], tables) -> str:
    camel_of = {k.path: k.camel for k in keys}
    groups = shared_tables(keys)
    out = [f"// {HEADER}", "#pragma once", "", "#include <array>", "#include <cstdint>", "#include <span>",
           "#include <type_traits>", "", "namespace trisect::cfg {", ""]
    out += _hpp_types(keys, groups)
    out.append("// ---- values (config/trisect.toml) ----")
    for k in keys:
        if not k.derived and len(k.table) == 1:
            out.append(f"inline constexpr {_cpp_type(k)} k{k.camel} = {_cpp_literal(k, k.default)};  // {k.doc}")
    for g in groups.values():
        for t, ks in g.tables.items():
            inits = ", ".join(f".{k.name} = {_cpp_literal(k, k.default)}" for k in ks)
            out.append(f"inline constexpr {g.struct} k{_camel(g.parent + (t,))} = {{{inits}}};")
    out += ["", "// ---- derived quantities (tools/gen_config.py DERIVED) ----"]
    for name, d in _derived_of("core").items():
        out += [_derived_cpp(name, d), ""]
    for k in keys:
        if k.derived:
            out.append(f"inline constexpr std::uint32_t k{k.camel} = {_derived_call(k, 'k', camel_of)};  // {k.doc}")
    n = 1 << next(k.default for k in keys if k.path == "rec.index_bits")
    out += ["", "// Reciprocal table: c0, c1, c2 of each segment, fractions of rec.c0/c1/c2_frac_bits bits.",
            "struct RecCoeffs {", "  std::uint32_t c0, c1, c2;", "};",
            f"inline constexpr RecCoeffs kRecTable[{n}] = {{"]
    out += [f"    {{0x{c0:08x}u, 0x{c1:08x}u, 0x{c2:08x}u}}," for c0, c1, c2 in zip(*tables)]
    out += ["};", "", *_hpp_runtime(keys, groups), "}  // namespace trisect::cfg", ""]
    return "\n".join(out)


def _hpp_types(keys: list[Key], groups: dict[tuple[str, ...], SharedTables]) -> list[str]:
    """The enums of choice keys and the structs of shared sub-tables, which the values use."""
    out = ["// ---- types: choice lists, structs of sibling sub-tables ----"]
    enums: dict[str, tuple] = {}
    for k in keys:
        if _has_enum(k) and enums.setdefault(_camel([k.name]), k.choices) != k.choices:
            raise ConfigFileError(f"{k.path}: keys named {k.name} must share one choice list")
    for e, choices in enums.items():
        out.append(f"enum class {e} : std::uint32_t {{ " + ", ".join("k" + _camel([c]) for c in choices) + " };")
        out.append(f"inline constexpr const char* k{e}Names[] = {{" + ", ".join(map(_cstr, choices)) + "};")
    for g in groups.values():
        out += ["", f"// {g.label()}", f"struct {g.struct} {{"]
        out += [f"  {_cpp_type(k)} {k.name};" for k in g.fields] + ["};"]
    return out + [""]


def _run_key(k: Key, name: str, doc: str, path: str, values: str) -> str:
    """One RunKey initializer; name and doc are C++ expressions, path the member pointers from
    RunParams to the field."""
    typ = {"int": "kInt", "real": "kReal", "bool": "kBool", "choice": "kChoice"}[k.type]
    imin, imax = (k.min, k.max) if k.type == "int" and not k.choices else (0, 0)
    rmin, rmax = (float(k.min), float(k.max)) if k.type == "real" else (0.0, 0.0)
    values = values if k.type == "int" and k.choices else "{}"
    names = f"k{_camel([k.name])}Names" if k.type == "choice" else "{}"
    return (f"{{{name}, KeyType::{typ}, {imin}, {imax}, {rmin!r}, {rmax!r}, {'true' if k.pow2 else 'false'}, "
            f"{values}, {names}, {_cstr(k.unit)}, {doc}, set_at<{path}>, get_at<{path}>}}")


def _hpp_runtime(keys: list[Key], groups: dict[tuple[str, ...], SharedTables]) -> list[str]:
    """RunParams (one member per runtime key, defaults from the values above) and kRunKeys, the
    table the simulator parses and validates with (cpp/sim/config.cpp)."""
    runtime = [k for k in keys if k.runtime]
    out = ["// ---- per-run simulator parameters: every `runtime = true` key ----", "", "struct RunParams {"]
    for top in dict.fromkeys(k.table[0] for k in runtime):
        out.append(f"  struct {_camel([top])} {{")
        for k in runtime:
            if k.table == (top,):
                out.append(f"    {_cpp_type(k)} {k.name} = k{k.camel};")
        for t in dict.fromkeys(k.table for k in runtime if len(k.table) == 2 and k.table[0] == top):
            out.append(f"    {groups[t[:1]].struct} {t[1]} = k{_camel(t)};")
        out.append(f"  }} {top};")
    out += ["};", "",
            "enum class KeyType : std::uint8_t { kInt, kReal, kBool, kChoice };",
            "struct KeyValue {",
            "  std::int64_t i = 0;  // kInt, kBool (0/1), kChoice (index into names)",
            "  double r = 0.0;      // kReal",
            "};",
            "struct RunKey {",
            "  const char* name;  // \"section.key\" as in config/trisect.toml",
            "  KeyType type;",
            "  std::int64_t imin, imax;  // kInt: inclusive range",
            "  double rmin, rmax;        // kReal: inclusive range",
            "  bool pow2;",
            "  std::span<const std::int64_t> values;  // kInt: the allowed values, when a choice list",
            "  std::span<const char* const> names;    // kChoice: the allowed strings",
            "  const char* unit;",
            "  const char* doc;",
            "  void (*set)(RunParams&, KeyValue);",
            "  KeyValue (*get)(const RunParams&);",
            "};",
            "",
            "// A stored field <-> KeyValue by the field's type (values are range-checked before set).",
            "template <class T>",
            "constexpr void store_field(T& field, KeyValue v) {",
            "  if constexpr (std::is_same_v<T, double>) field = v.r;",
            "  else if constexpr (std::is_same_v<T, bool>) field = v.i != 0;",
            "  else field = T(v.i);",
            "}",
            "template <class T>",
            "constexpr KeyValue load_field(const T& field) {",
            "  if constexpr (std::is_same_v<T, double>) return {0, field};",
            "  else return {std::int64_t(field), 0.0};",
            "}",
            "// Setter and getter of the RunParams field at a path of member pointers.",
            "template <auto... path>",
            "void set_at(RunParams& p, KeyValue v) { store_field((p .* ... .* path), v); }",
            "template <auto... path>",
            "KeyValue get_at(const RunParams& p) { return load_field((p .* ... .* path)); }",
            "",
            "// kRunKeys in file order from its pieces: single keys and the keys of each shared sub-table.",
            "template <std::size_t... n>",
            "constexpr std::array<RunKey, (n + ...)> join(const std::array<RunKey, n>&... parts) {",
            "  std::array<RunKey, (n + ...)> out{};",
            "  std::size_t i = 0;",
            "  const auto put = [&](const auto& part) { for (const RunKey& k : part) out[i++] = k; };",
            "  (put(parts), ...);",
            "  return out;",
            "}",
            ""]
    values_of: dict[str, str] = {}
    for k in runtime:
        g = groups.get(k.table[:1]) if len(k.table) == 2 else None
        name = f"k{g.struct}{_camel([k.name])}Values" if g else f"k{k.camel}Values"
        values_of[k.path] = name
        if k.type == "int" and k.choices and (not g or k.table[1] == next(iter(g.tables))):
            out.append(f"inline constexpr std::int64_t {name}[] = {{" + ", ".join(map(str, k.choices)) + "};")
    for g in groups.values():
        fields = [k for k in g.fields if k.runtime]
        if not fields:
            continue
        parent, n = g.parent[0], len(fields)
        out += ["", f"// The keys of one of {g.label()}, alike but for name and doc (given in field order).",
                f"template <{g.struct} RunParams::{_camel([parent])}::*table>",
                f"constexpr std::array<RunKey, {n}> {parent}_keys(const char* const (&names)[{n}], "
                f"const char* const (&docs)[{n}]) {{",
                "  return {{"]
        out += [f"      {_run_key(k, f'names[{i}]', f'docs[{i}]', f'&RunParams::{parent}, table, &{g.struct}::{k.name}', values_of[k.path])},"
                for i, k in enumerate(fields)]
        out += ["  }};", "}"]
        for what, attr in (("Names", "path"), ("Docs", "doc")):
            out.append(f"inline constexpr const char* k{_camel([parent])}Key{what}[{len(g.tables)}][{n}] = {{")
            out += ["    {" + ", ".join(_cstr(getattr(k, attr)) for k in ks if k.runtime) + "},"
                    for ks in g.tables.values()]
            out.append("};")
    pieces: list[str] = []
    single: list[str] = []
    for k in runtime:
        if len(k.table) == 1:
            path = f"&RunParams::{k.table[0]}, &RunParams::{_camel(k.table)}::{k.name}"
            single.append(f"        {_run_key(k, _cstr(k.path), _cstr(k.doc), path, values_of[k.path])},")
            continue
        if single:
            pieces.append("\n".join(["    std::to_array<RunKey>({", *single, "    })"]))
            single = []
        g = groups[k.table[:1]]
        i = list(g.tables).index(k.table[1])
        piece = (f"    {k.table[0]}_keys<&RunParams::{_camel(k.table[:1])}::{k.table[1]}>"
                 f"(k{_camel(k.table[:1])}KeyNames[{i}], k{_camel(k.table[:1])}KeyDocs[{i}])")
        if not pieces or pieces[-1] != piece:
            pieces.append(piece)
    if single:
        pieces.append("\n".join(["    std::to_array<RunKey>({", *single, "    })"]))
    out += ["", "inline constexpr auto kRunKeys = join(", ",\n".join(pieces) + ");", ""]
    return out


def gen_sv(keys: list[Key], tables) -> str:
    """trisect_pkg: the keys the RTL reads (used_by lists "rtl"), the derived-quantity functions
    and the reciprocal table."""
    camel_of = {k.path: k.camel for k in keys}
    out = ["  // ---- derived quantities (tools/gen_config.py DERIVED) ----"]
    for name, d in _derived_of("core").items():
        out += [_derived_sv(name, d), ""]
    out.append("  // ---- values the RTL reads (config/trisect.toml, used_by = [\"rtl\", ...]) ----")
    for k in keys:
        if "rtl" not in k.used_by:
            continue
        if k.derived:
            out.append(sv_localparam("int unsigned", k.camel, _derived_call(k, "", camel_of)))
        elif k.type == "bool":
            out.append(sv_localparam("bit", k.camel, f"1'b{int(k.default)}"))
        elif k.type == "int":
            out.append(sv_localparam("int unsigned", k.camel, k.default))
        elif k.type == "choice":
            out.append(sv_localparam("string", k.camel, f'"{k.default}"'))
        else:
            out.append(sv_localparam("real", k.camel, repr(k.default)))
    v = {k.path: k.default for k in keys}
    w_index = v["rec.index_bits"]
    widths = (v["rec.c0_frac_bits"], v["rec.c1_frac_bits"], v["rec.c2_frac_bits"])
    n = 1 << w_index
    for name, tab, w in zip(("RecC0", "RecC1", "RecC2"), tables, widths):
        # one packed constant per coefficient, entry n-1 first: RecC0[idx] is entry idx
        word = sum(int(x) << (w * i) for i, x in enumerate(tab))
        out += ["", f"  // Reciprocal table, one entry per segment: value = entry / 2^{w}.",
                sv_localparam(f"logic [{n - 1}:0][{w - 1}:0]", name, f"{n * w}'h{word:0{(n * w + 3) // 4}x}")]
    return sv_package("trisect_pkg", [HEADER], out)


def gen_unit_sv(keys: list[Key]) -> str:
    """trisect_unit_pkg: the default sizes of the whole unit's blocks (used_by lists "unit").
    A choice key becomes the index of its value among the choices (how the RTL takes it, e.g.
    trisect_cache's Replacement), with the choices in a comment. The frame harness overrides
    them per named configuration (`-G`), exactly as the simulator's runtime keys are set."""
    out = ["  // ---- derived quantities of the whole unit (tools/gen_config.py DERIVED, scope unit) ----"]
    for name, d in _derived_of("unit").items():
        out += [_derived_sv(name, d), ""]
    out.append("  // ---- sizes of the unit's blocks (config/trisect.toml, used_by = [\"unit\", ...]) ----")
    for k in keys:
        if "unit" not in k.used_by:
            continue
        if k.type == "bool":
            out.append(sv_localparam("bit", k.camel, f"1'b{int(k.default)}"))
        elif k.type == "int" and not k.derived:
            out.append(sv_localparam("int unsigned", k.camel, k.default))
        elif k.type == "choice":
            out.append(f"  // {k.camel}: index into {', '.join(map(str, k.choices))}")
            out.append(sv_localparam("int unsigned", k.camel, k.choices.index(k.default)))
        else:
            raise ConfigFileError(f"{k.path}: used_by \"unit\" needs an int, bool or choice key")
    return sv_package("trisect_unit_pkg", [HEADER], out)


def gen_unit_hpp() -> str:
    """trisect_unit_config.hpp: the unit-scope derived quantities for the unit's simulator
    (the whole unit's rules; the datapaths' harnesses do not include it)."""
    out = [f"// {HEADER}", "#pragma once", "", "#include <cstdint>", "", "namespace trisect::cfg {", "",
           "// ---- derived quantities of the whole unit (tools/gen_config.py DERIVED, scope unit) ----"]
    for name, d in _derived_of("unit").items():
        out += [_derived_cpp(name, d), ""]
    out += ["}  // namespace trisect::cfg", ""]
    return "\n".join(out)


def _py_descriptor(k: Key) -> dict:
    return {"type": k.type, "default": k.default, "min": k.min, "max": k.max, "choices": k.choices,
            "pow2": k.pow2, "unit": k.unit, "used_by": k.used_by, "runtime": k.runtime, "doc": k.doc,
            "derived": k.derived, "hardware": k.hardware}


def gen_py(keys: list[Key], tables) -> str:
    groups = shared_tables(keys)
    lines = [f'"""{HEADER}.', "",
             "CONFIG: every value by table and key (derived values included); DESCRIPTORS: each key's",
             "type, range, unit, parts that read it and doc; the derived-quantity functions; IU_CONFIGS;",
             'the reciprocal table."""', ""]
    for g in groups.values():
        lines += [f"# {g.label()} declare the same keys: each key's descriptor once (all but",
                  "# default and doc), then each table's defaults and docs.", f"{g.py_name}_KEYS = {{"]
        for k in g.fields:
            d = _py_descriptor(k)
            del d["default"], d["doc"]
            lines.append(f"    {k.name!r}: {d!r},")
        lines += ["}", f"{g.py_name}_TABLES = {{"]
        for t, ks in g.tables.items():
            defaults, docs = {k.name: k.default for k in ks}, {k.name: k.doc for k in ks}
            lines.append(f"    {t!r}: ({defaults!r}, {docs!r}),")
        lines += ["}", ""]
    lines += ["CONFIG = {"]
    nested: dict = {}
    for k in keys:
        d = nested
        for t in k.table[:1] if len(k.table) == 2 else k.table:
            d = d.setdefault(t, {})
        if len(k.table) == 1:
            d[k.name] = k.default

    def emit(d: dict, table: tuple[str, ...], indent: int) -> None:
        for name, v in d.items():
            if isinstance(v, dict):
                lines.append(" " * indent + f"{name!r}: {{")
                emit(v, table + (name,), indent + 4)
                lines.append(" " * indent + "},")
            else:
                lines.append(" " * indent + f"{name!r}: {v!r},")
        if table in groups:
            lines.append(" " * indent + f"**{{t: dict(defaults) for t, (defaults, _) in {groups[table].py_name}_TABLES.items()}},")

    emit(nested, (), 4)
    lines += ["}", "", "DESCRIPTORS = {"]
    for k in keys:
        if len(k.table) == 1:
            lines.append(f"    {k.path!r}: {_py_descriptor(k)!r},")
        elif k is groups[k.table[:1]].fields[0]:
            g = groups[k.table[:1]]
            lines.append(f"    **{{f\"{'.'.join(g.parent)}.{{t}}.{{name}}\": {{**d, \"default\": defaults[name], "
                         f"\"doc\": docs[name]}}\n"
                         f"       for t, (defaults, docs) in {g.py_name}_TABLES.items() for name, d in {g.py_name}_KEYS.items()}},")
    lines += ["}", ""]
    for name, d in DERIVED.items():
        lines += ["", _derived_python(name, d), ""]
    fold = next(k for k in keys if k.path == "iu.fold")
    lines += ["", "def iu_config_name(fold: int, cull: int) -> str:",
              '    """The one spelling of an IU configuration (RTL parameters Fold, Cull)."""',
              '    return f"iu_fold{int(fold)}_cull{int(cull)}"', "", "",
              "# Every IU configuration the RTL supports: name -> RTL parameters.",
              "IU_CONFIGS = {"]
    for f in fold.choices:
        for c in (0, 1):
            lines.append(f'    "iu_fold{f}_cull{c}": {{"Fold": {f}, "Cull": {c}}},')
    lines += ["}", ""]
    for name, tab in zip(("REC_C0", "REC_C1", "REC_C2"), tables):
        lines.append(f"{name} = {tuple(tab)!r}")
    lines.append("")
    return "\n".join(lines)


def render_all(text: str | None = None) -> dict[str, str]:
    keys = load(CONFIG.read_text() if text is None else text)
    values = {k.path: k.default for k in keys}
    check_supported(values)
    tables = rec_tables(values)
    return {"hpp": gen_hpp(keys, tables), "sv": gen_sv(keys, tables), "unit_sv": gen_unit_sv(keys),
            "unit_hpp": gen_unit_hpp(), "py": gen_py(keys, tables)}


def main() -> int:
    return generated.main(__doc__, lambda: {OUTPUTS[key]: text for key, text in render_all().items()},
                          (ConfigFileError, tomllib.TOMLDecodeError), CONFIG, "gen_config.py")


if __name__ == "__main__":
    sys.exit(main())
