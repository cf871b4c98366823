"""One configuration on one view of a scene, the unit of every front end (`trisect sim`,
each point of `trisect sweep`, each scene of `trisect bench paper`): the unit's clock and
areas, the budget check, the simulated frame, its metrics and its area."""
from __future__ import annotations

import copy
from dataclasses import dataclass

from trisect.camera import Camera
from trisect.config import base_config, validate
from trisect.errors import UserError
from trisect.mesh import Mesh
from trisect.sim.area import area_model, unit_area
from trisect.sim.budget import Budget, Estimate, Workload, estimate as budget_estimate, workload
from trisect.sim.hardware import LIB, Hardware, hardware
from trisect.sim.metrics import metrics, normalized_fps_per_mm2
from trisect.sim.run import Progress, simulate


@dataclass
class Evaluation:
    cfg: dict               # the configuration as simulated (sim.clock_mhz = the unit clock)
    hardware: Hardware
    estimate: Estimate
    result: dict            # trisect.sim.run.simulate's dict
    metrics: dict           # with normalized_fps_per_mm2 when the area is known
    area: dict | None       # None when the clock came from --clock-mhz without a synthesis result


@dataclass
class Prepared:
    """A configuration ready to run: its clock fixed and its estimate within the budget."""
    cfg: dict
    hardware: Hardware
    estimate: Estimate


def prepare(cfg: dict, work: Workload, width: int, height: int, *, clock_mhz: float | None = None,
            budget: Budget | None = None, lib: str = LIB, what: str = "the run",
            estimate: bool = False, unit: bool = True) -> Prepared:
    """Everything that can refuse a run, before it starts: the synthesis lookup (MissingResult;
    `estimate` allows the estimated clock and area, `unit` False always takes them:
    trisect.sim.hardware), the clock's range,
    the budget (BudgetExceeded)."""
    if cfg["sim"]["clock_mhz"] != base_config()["sim"]["clock_mhz"]:
        raise UserError("sim.clock_mhz is the unit clock: it comes from the synthesis results, or from "
                        "--clock-mhz; it cannot be set in a configuration")
    cfg = copy.deepcopy(cfg)
    hw = hardware(cfg, clock_mhz, lib, estimate=estimate, unit=unit)
    cfg["sim"]["clock_mhz"] = hw.clock_mhz  # the core turns the DRAM's ns and GB/s into cycles with it
    validate(cfg, "--clock-mhz" if clock_mhz is not None else "unit clock")
    est = budget_estimate(work, cfg, width, height)
    (budget or Budget()).check(est, what)
    return Prepared(cfg, hw, est)


def run_prepared(p: Prepared, mesh: Mesh, camera: Camera, width: int, height: int,
                 progress: Progress | None = None) -> Evaluation:
    r = simulate(mesh, camera, p.cfg, width, height, progress)
    m = metrics(r, p.cfg, p.hardware.clock_mhz, width, height)
    area = None
    if p.hardware.has_area:
        area = (unit_area(p.cfg, p.hardware.unit) if p.hardware.unit is not None
                else area_model(p.cfg, tuple(r["cache_bits"]), p.hardware.iu, p.hardware.tu))
        m["normalized_fps_per_mm2"] = normalized_fps_per_mm2(m["fps"], width, height, area["total_mm2"])
    return Evaluation(p.cfg, p.hardware, p.estimate, r, m, area)


def evaluate(mesh: Mesh, camera: Camera, cfg: dict, width: int, height: int, *,
             clock_mhz: float | None = None, budget: Budget | None = None, lib: str = LIB,
             progress: Progress | None = None, work: Workload | None = None,
             estimate: bool = False) -> Evaluation:
    """prepare + run_prepared; `work` (trisect.sim.budget.workload of this view) is measured
    when not given."""
    if work is None:
        work = workload(mesh, camera, width, height)
    return run_prepared(prepare(cfg, work, width, height, clock_mhz=clock_mhz, budget=budget, lib=lib,
                                estimate=estimate),
                        mesh, camera, width, height, progress)
