"""Reading nextpnr-ecp5's machine-readable report (`--report FILE`, JSON): utilization per
BEL type, the achieved Fmax per clock and the critical path of each clock pair. Nothing is
read from nextpnr's text log."""
from __future__ import annotations

import json
from pathlib import Path

from trisect.errors import ToolFailed
from trisect.hw.fpga.device import RESOURCES


def read_report(path: Path) -> dict:
    try:
        data = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as exc:
        raise ToolFailed(f"nextpnr report {path} unreadable: {exc}") from None
    for key in ("fmax", "utilization", "critical_paths"):
        if key not in data:
            raise ToolFailed(f"nextpnr report {path} has no {key!r}")
    return data


def utilization(report: dict) -> dict:
    """{resource: {"bel", "used", "available", "percent"}} of the reported resources."""
    util = report["utilization"]
    out = {}
    for name, bel in RESOURCES.items():
        if bel not in util:
            raise ToolFailed(f"nextpnr report has no utilization of {bel}")
        used, avail = int(util[bel]["used"]), int(util[bel]["available"])
        out[name] = {"bel": bel, "used": used, "available": avail,
                     "percent": round(100.0 * used / avail, 2) if avail else 0.0}
    return out


def over_capacity(util: dict) -> list[str]:
    """The resources of `utilization` a design needs more of than the device has."""
    return [k for k, u in util.items() if u["used"] > u["available"]]


def _endpoint(ep: dict) -> str:
    return f"{ep['cell']}.{ep['port']}"


def clock_timing(report: dict) -> dict:
    """Fmax and the critical register-to-register path of the design's one clock."""
    clocks = report["fmax"]
    if len(clocks) != 1:
        raise ToolFailed(f"expected one clock in the nextpnr report, got {sorted(clocks)}")
    (clock, f), = clocks.items()
    same = [cp for cp in report["critical_paths"]
            if cp["from"] == cp["to"] and cp["from"].endswith(clock) and cp["path"]]
    if not same:
        raise ToolFailed(f"nextpnr report: no register-to-register path of clock {clock}")
    path = same[0]["path"]
    delay = {t: round(sum(s["delay"] for s in path if s["type"] == t), 3)
             for t in ("clk-to-q", "logic", "routing", "setup")}
    crit = {"from": _endpoint(path[0]["from"]), "to": _endpoint(path[-1]["to"]),
            "delay_ns": round(sum(s["delay"] for s in path), 3),
            "logic_levels": sum(s["type"] == "logic" for s in path),
            "delay_by_type_ns": delay}
    return {"clock": clock, "fmax_mhz": round(float(f["achieved"]), 2),
            "constraint_mhz": float(f["constraint"]), "critical_path": crit}
