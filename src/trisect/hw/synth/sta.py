"""The static-timing result: the JSON that synth/scripts/sta.tcl writes (schema in
docs/synthesis.md, "STA JSON"), checked and turned into the fields of a synthesis entry."""
from __future__ import annotations

import json
from pathlib import Path

from trisect.errors import ToolFailed

STA_SCHEMA = 1
_REQUIRED = ("period_ns", "slack_ns", "arrival_ns", "required_ns", "setup_ns", "startpoint",
             "endpoint", "cells", "points")


def read_sta_json(path: Path) -> dict:
    """The raw STA JSON; ToolFailed when it is missing, malformed or has no constrained path."""
    try:
        data = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as exc:
        raise ToolFailed(f"OpenSTA wrote no readable timing JSON ({exc}); "
                         f"see {path.parent / 'sta.log'}") from None
    if data.get("schema") != STA_SCHEMA:
        raise ToolFailed(f"{path}: STA JSON schema {data.get('schema')!r}, expected {STA_SCHEMA}")
    if not data.get("constrained"):
        raise ToolFailed(f"OpenSTA: no constrained path in the design; see {path.parent / 'sta.log'}")
    missing = [k for k in _REQUIRED if k not in data]
    if missing:
        raise ToolFailed(f"{path}: STA JSON lacks {', '.join(missing)}")
    return data


def timing_fields(sta: dict, period_ns: float) -> dict:
    """critical path = period - worst slack (so Fmax does not depend on the period, which
    only steers ABC), plus where the path runs."""
    crit = period_ns - sta["slack_ns"]
    if crit <= 0:
        raise ToolFailed(f"OpenSTA: non-positive critical path {crit} ns")
    return {
        "critical_path_ns": round(crit, 4),
        "fmax_mhz": round(1000.0 / crit, 2),
        "slack_ns": round(sta["slack_ns"], 4),
        "setup_ns": round(sta["setup_ns"], 4),
        "critical_path": {"from": sta["startpoint"], "to": sta["endpoint"], "cells": sta["cells"]},
    }
