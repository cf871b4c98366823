"""Liberty reader for the synthesis flow, and the cell-model generator of the gate-level
simulation.

Three jobs, all driven by what the library itself says (no cell list written by hand):

* `read_liberty(path)`: cell names, areas, pin directions, capacitances, `function`
  attributes, `ff` groups and the byte span of each cell group.
* `mapping_liberty(lib, dont_use)`: the library text without the cells that Yosys/ABC must
  not map to (see `excluded_cells`), written to a build directory for `dfflibmap`/`abc`.
* `verilog_models(lib, cells)`: one plain-Verilog module per used cell, combinational
  outputs from the `function` attribute, flip-flops from the `ff` group (clocked_on,
  next_state, clear, preset). Verilator simulates the mapped netlist with these models.
"""
from __future__ import annotations

import fnmatch
import gzip
import re
from dataclasses import dataclass, field
from pathlib import Path

# --------------------------------------------------------------------------------------
# Tokenizer and group parser

_TOKEN = re.compile(
    r"""
    (?P<ws>\s+|\\\n)                    # blanks and line continuations
  | (?P<comment>/\*.*?\*/|//[^\n]*)
  | (?P<string>"(?:[^"\\]|\\.)*")
  | (?P<punct>[(){}:;,])
  | (?P<word>[^\s(){}:;,"]+)
    """,
    re.VERBOSE | re.DOTALL,
)


@dataclass
class Group:
    """One Liberty group `kind (args) { ... }` with its simple attributes and subgroups."""

    kind: str
    args: list[str]
    attrs: dict[str, str] = field(default_factory=dict)
    groups: list["Group"] = field(default_factory=list)
    start: int = 0  # byte offsets of the group in the source text
    end: int = 0

    def sub(self, kind: str) -> list["Group"]:
        return [g for g in self.groups if g.kind == kind]


def _unquote(s: str) -> str:
    return s[1:-1] if len(s) >= 2 and s[0] == '"' and s[-1] == '"' else s


# Groups whose contents the flow never needs: skipped without building objects (most of the
# file is timing and power tables).
_SKIP_BODIES = {"timing", "internal_power", "leakage_power", "lu_table_template",
                "power_lut_template", "normalized_driver_waveform", "receiver_capacitance",
                "output_current_rise", "output_current_fall", "ccsn_first_stage",
                "ccsn_last_stage", "dynamic_current", "intrinsic_parasitic"}


def parse_liberty(text: str) -> Group:
    """Parse Liberty text into a tree of groups. Raises ValueError on malformed input."""
    tokens = [(m.lastgroup, m.group(), m.start()) for m in _TOKEN.finditer(text)
              if m.lastgroup not in ("ws", "comment")]
    n = len(tokens)
    pos = 0

    def err(msg: str, at: int) -> ValueError:
        off = tokens[at][2] if at < n else len(text)
        line = text.count("\n", 0, off) + 1
        return ValueError(f"liberty parse error at line {line}: {msg}")

    def skip_body(i: int) -> int:
        # i points just after '{'; return the index after the matching '}'.
        depth = 1
        while i < n:
            v = tokens[i][1]
            if tokens[i][0] == "punct":
                if v == "{":
                    depth += 1
                elif v == "}":
                    depth -= 1
                    if depth == 0:
                        return i + 1
            i += 1
        raise err("unterminated group", i)

    def parse_body(group: Group, i: int) -> int:
        # Statements until the closing '}' (or end of text for the root).
        while i < n:
            kind, val, _ = tokens[i]
            if kind == "punct" and val == "}":
                group.end = tokens[i][2] + 1
                return i + 1
            if kind == "punct" and val == ";":
                i += 1
                continue
            if kind not in ("word", "string"):
                raise err(f"unexpected {val!r}", i)
            name = _unquote(val)
            i += 1
            if i >= n:
                raise err("unexpected end of file", i)
            kind2, val2, _ = tokens[i]
            if val2 == ":":
                # simple attribute: name : value ;   (value may be several words)
                i += 1
                parts = []
                while i < n and tokens[i][1] not in (";", "}"):
                    parts.append(_unquote(tokens[i][1]))
                    i += 1
                group.attrs[name] = " ".join(parts)
                continue
            if val2 == "(":
                # group or complex attribute: name ( args ) { ... } | name ( args ) ;
                start_off = tokens[i - 1][2]
                i += 1
                args: list[str] = []
                while i < n and tokens[i][1] != ")":
                    if tokens[i][1] != ",":
                        args.append(_unquote(tokens[i][1]))
                    i += 1
                i += 1  # ')'
                if i < n and tokens[i][1] == "{":
                    if name in _SKIP_BODIES:
                        i = skip_body(i + 1)
                        continue
                    child = Group(name, args, start=start_off)
                    i = parse_body(child, i + 1)
                    group.groups.append(child)
                else:
                    # complex attribute: keep the first argument list (e.g. capacitive_load_unit)
                    group.attrs.setdefault(name, ",".join(args))
                continue
            raise err(f"expected ':' or '(' after {name!r}", i)
        return i

    root = Group("root", [])
    while pos < n:
        kind, val, off = tokens[pos]
        if kind == "word" and val == "library":
            lib = Group("library", [], start=off)
            pos += 1
            if pos >= n or tokens[pos][1] != "(":
                raise err("expected '(' after library", pos)
            pos += 1
            while pos < n and tokens[pos][1] != ")":
                lib.args.append(_unquote(tokens[pos][1]))
                pos += 1
            pos += 1
            if pos >= n or tokens[pos][1] != "{":
                raise err("expected '{' after library (...)", pos)
            pos = parse_body(lib, pos + 1)
            root.groups.append(lib)
        else:
            pos += 1
    libs = root.sub("library")
    if not libs:
        raise ValueError("not a liberty file: no library group")
    return libs[0]


# --------------------------------------------------------------------------------------
# Library model


@dataclass
class Pin:
    name: str
    direction: str
    function: str | None = None
    capacitance: float = 0.0
    three_state: str | None = None
    clock: bool = False


@dataclass
class Seq:
    """`ff` or `latch` group."""

    kind: str  # "ff" | "latch"
    iq: str
    iqn: str
    clocked_on: str | None = None
    next_state: str | None = None
    enable: str | None = None
    data_in: str | None = None
    clear: str | None = None
    preset: str | None = None
    clear_preset_var1: str | None = None


@dataclass
class Cell:
    name: str
    area: float
    pins: dict[str, Pin]
    seq: Seq | None
    dont_use: bool
    is_clock_gate: bool
    start: int
    end: int

    @property
    def inputs(self) -> list[str]:
        return [p.name for p in self.pins.values() if p.direction == "input"]

    @property
    def outputs(self) -> list[str]:
        return [p.name for p in self.pins.values() if p.direction == "output"]

    @property
    def is_sequential(self) -> bool:
        return self.seq is not None


@dataclass
class Library:
    name: str
    path: Path
    text: str
    cells: dict[str, Cell]
    time_unit_ns: float
    cap_unit_pf: float


def _unit_scale(value: str, units: dict[str, float], default: float) -> float:
    m = re.fullmatch(r"\s*([0-9.eE+-]*)\s*([a-zA-Z]+)\s*", value or "")
    if not m:
        return default
    num = float(m.group(1)) if m.group(1) else 1.0
    unit = m.group(2).lower()
    if unit not in units:
        raise ValueError(f"unknown liberty unit {value!r}")
    return num * units[unit]


def read_text(path: Path) -> str:
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"liberty file not found: {path}")
    raw = path.read_bytes()
    if raw[:2] == b"\x1f\x8b":
        raw = gzip.decompress(raw)
    return raw.decode("utf-8", errors="replace")


def read_liberty(path: Path | str) -> Library:
    path = Path(path)
    text = read_text(path)
    lib = parse_liberty(text)
    time_unit = _unit_scale(lib.attrs.get("time_unit", "1ns"),
                            {"ns": 1.0, "ps": 1e-3, "us": 1e3}, 1.0)
    cap = lib.attrs.get("capacitive_load_unit", "1,pf").split(",")
    cap_unit = float(cap[0]) * {"pf": 1.0, "ff": 1e-3}[cap[1].strip().lower()]
    cells: dict[str, Cell] = {}
    for g in lib.sub("cell"):
        name = g.args[0]
        pins: dict[str, Pin] = {}
        for pg in g.sub("pin"):
            for pname in pg.args:
                pins[pname] = Pin(
                    name=pname,
                    direction=pg.attrs.get("direction", ""),
                    function=pg.attrs.get("function"),
                    capacitance=float(pg.attrs.get("capacitance", 0.0) or 0.0),
                    three_state=pg.attrs.get("three_state"),
                    clock=pg.attrs.get("clock", "false") == "true",
                )
        seq = None
        for kind in ("ff", "latch"):
            for sg in g.sub(kind):
                a = sg.attrs
                seq = Seq(kind=kind, iq=sg.args[0], iqn=sg.args[1] if len(sg.args) > 1 else "",
                          clocked_on=a.get("clocked_on"), next_state=a.get("next_state"),
                          enable=a.get("enable"), data_in=a.get("data_in"),
                          clear=a.get("clear"), preset=a.get("preset"),
                          clear_preset_var1=a.get("clear_preset_var1"))
        cells[name] = Cell(
            name=name,
            area=float(g.attrs.get("area", 0.0) or 0.0),
            pins=pins,
            seq=seq,
            dont_use=g.attrs.get("dont_use", "false") == "true",
            is_clock_gate=g.attrs.get("clock_gating_integrated_cell") is not None
            or bool(g.sub("statetable")),
            start=g.start,
            end=g.end,
        )
    return Library(name=lib.args[0] if lib.args else path.stem, path=path, text=text,
                   cells=cells, time_unit_ns=time_unit, cap_unit_pf=cap_unit)


# --------------------------------------------------------------------------------------
# Cell selection for mapping


def excluded_cells(lib: Library, dont_use: list[str]) -> dict[str, str]:
    """Cells the mapper must not use, each with the reason. Besides the library's own
    dont_use flags and the given name patterns (probe, low-power, delay and clock-tree cells),
    every cell the gate-level models cannot describe exactly is excluded: cells without an
    output function (fill, decap, tap, diode, antenna), tri-state outputs, latches, clock
    gates and flip-flops with scan or other multi-input next-state logic."""
    out: dict[str, str] = {}
    for c in lib.cells.values():
        pats = [p for p in dont_use if fnmatch.fnmatchcase(c.name, p)]
        if c.dont_use:
            out[c.name] = "dont_use in library"
        elif pats:
            out[c.name] = f"name matches {pats[0]}"
        elif not c.outputs:
            out[c.name] = "no output pin"
        elif any(c.pins[o].three_state for o in c.outputs):
            out[c.name] = "tri-state output"
        elif c.is_clock_gate:
            out[c.name] = "clock gate / state table"
        elif c.seq and c.seq.kind == "latch":
            out[c.name] = "latch"
        elif c.seq and c.seq.next_state and not re.fullmatch(r"\(?\s*!?\s*\w+\s*\)?",
                                                           c.seq.next_state):
            out[c.name] = f"next_state '{c.seq.next_state}' (scan/enable flop)"
        elif not c.seq and any(not c.pins[o].function for o in c.outputs):
            out[c.name] = "output without function"
    return out


def mapping_liberty(lib: Library, dont_use: list[str]) -> tuple[str, dict[str, str]]:
    """The library text without the excluded cells, and the exclusion reasons."""
    excl = excluded_cells(lib, dont_use)
    spans = sorted((lib.cells[n].start, lib.cells[n].end) for n in excl)
    parts, last = [], 0
    for s, e in spans:
        parts.append(lib.text[last:s])
        last = e
    parts.append(lib.text[last:])
    return "".join(parts), excl


# --------------------------------------------------------------------------------------
# Liberty boolean functions -> Verilog expressions

_FTOK = re.compile(r"\s*(?:(?P<id>[A-Za-z_][A-Za-z0-9_\[\]\.]*)|(?P<const>[01])|(?P<op>[!'()&*|+^]))")


def function_to_verilog(expr: str, pin_map: dict[str, str] | None = None) -> str:
    """Translate a Liberty `function` string to a fully parenthesized Verilog expression.

    Precedence, high to low: postfix ', prefix !, ^, & * (and juxtaposition), | +.
    `pin_map` renames identifiers (e.g. IQ -> the internal state register)."""
    toks: list[tuple[str, str]] = []
    i, s = 0, expr.strip()
    while i < len(s):
        m = _FTOK.match(s, i)
        if not m or m.end() == i:
            if s[i:].strip() == "":
                break
            raise ValueError(f"bad liberty function {expr!r} at {s[i:]!r}")
        kind = m.lastgroup
        toks.append((kind, m.group(kind)))
        i = m.end()
    pos = 0
    pmap = pin_map or {}

    def peek():
        return toks[pos] if pos < len(toks) else (None, None)

    def primary() -> str:
        nonlocal pos
        kind, val = peek()
        if kind == "op" and val == "!":
            pos += 1
            return f"(~{primary()})"
        if kind == "op" and val == "(":
            pos += 1
            inner = or_expr()
            if peek() != ("op", ")"):
                raise ValueError(f"unbalanced parentheses in {expr!r}")
            pos += 1
            node = f"({inner})"
        elif kind == "id":
            pos += 1
            node = pmap.get(val, val)
        elif kind == "const":
            pos += 1
            node = f"1'b{val}"
        else:
            raise ValueError(f"unexpected {val!r} in liberty function {expr!r}")
        while peek() == ("op", "'"):
            pos += 1
            node = f"(~{node})"
        return node

    def left_assoc(operand, ops: tuple[str, ...], verilog_op: str):
        # one precedence level of left-associative binary operators
        def level() -> str:
            nonlocal pos
            node = operand()
            while peek()[0] == "op" and peek()[1] in ops:
                pos += 1
                node = f"({node} {verilog_op} {operand()})"
            return node
        return level

    xor_expr = left_assoc(primary, ("^",), "^")

    def and_expr() -> str:
        nonlocal pos
        node = xor_expr()
        while True:
            kind, val = peek()
            if kind == "op" and val in ("&", "*"):
                pos += 1
            elif kind in ("id", "const") or (kind == "op" and val in ("!", "(")):
                pass  # juxtaposition means AND
            else:
                return node
            node = f"({node} & {xor_expr()})"

    or_expr = left_assoc(and_expr, ("|", "+"), "|")
    out = or_expr()
    if pos != len(toks):
        raise ValueError(f"trailing tokens in liberty function {expr!r}")
    return out


def _cell_model(c: Cell) -> str:
    ins, outs = c.inputs, c.outputs
    ports = ", ".join(ins + outs)
    lines = [f"// {c.name}: area {c.area:g}", f"module {c.name} ({ports});"]
    lines += [f"  input {p};" for p in ins] + [f"  output {p};" for p in outs]
    if c.seq is None:
        for o in outs:
            lines.append(f"  assign {o} = {function_to_verilog(c.pins[o].function)};")
    else:
        sq = c.seq
        if sq.kind != "ff" or not sq.clocked_on or not sq.next_state:
            raise ValueError(f"cell {c.name}: only edge-triggered ff groups are modelled")
        state = {sq.iq: "iq_q", sq.iqn: "iqn_w"} if sq.iqn else {sq.iq: "iq_q"}
        lines.append("  reg iq_q;")
        if sq.iqn:
            lines.append("  wire iqn_w = ~iq_q;")
        lines.append(f"  wire clk_w = {function_to_verilog(sq.clocked_on)};")
        lines.append(f"  wire d_w = {function_to_verilog(sq.next_state, state)};")
        sens = ["posedge clk_w"]
        body = []
        if sq.clear:
            lines.append(f"  wire clr_w = {function_to_verilog(sq.clear)};")
            sens.append("posedge clr_w")
            body.append("if (clr_w) iq_q <= 1'b0;")
        if sq.preset:
            lines.append(f"  wire pre_w = {function_to_verilog(sq.preset)};")
            sens.append("posedge pre_w")
            body.append(("else " if body else "") + "if (pre_w) iq_q <= 1'b1;")
        body.append(("else " if body else "") + "iq_q <= d_w;")
        lines.append(f"  always @({' or '.join(sens)}) begin")
        lines += [f"    {b}" for b in body]
        lines.append("  end")
        for o in outs:
            lines.append(f"  assign {o} = {function_to_verilog(c.pins[o].function, state)};")
    lines.append("endmodule")
    return "\n".join(lines) + "\n"


def verilog_models(lib: Library, cells: list[str] | None = None) -> str:
    """Simulation models of `cells` (default: every cell the mapper may use)."""
    names = sorted(cells) if cells is not None else sorted(lib.cells)
    out = [f"// Cell models generated from {lib.path.name} by trisect.hw.synth.liberty:\n"
           "// combinational outputs from the liberty `function`, flip-flops from the `ff`\n"
           "// group. For gate-level simulation of synthesized netlists only.\n",
           "/* verilator lint_off UNUSEDSIGNAL */\n/* verilator lint_off DECLFILENAME */\n"]
    for n in names:
        if n not in lib.cells:
            raise ValueError(f"cell {n} is not in {lib.path.name}")
        out.append(_cell_model(lib.cells[n]))
    out.append("/* verilator lint_on DECLFILENAME */\n/* verilator lint_on UNUSEDSIGNAL */\n")
    return "\n".join(out)
