"""`trisect sim`: one frame of primary rays through the cycle-level simulator of the ray
tracing unit (C++, trisect._core.simulate), with cycles per frame, fps, Mrays/s, tests/s,
node steps/s, unit utilizations, cache hit rates, external MB/s, the traversal : intersection
: culling ratio (the paper's Fig. 8) and the unit's area. The per-ray results are
bit-identical to `trisect render`.

Configuration: config/trisect.toml overlaid by a named configuration (--config NAME, or a
.toml path) and by --set SECTION.KEY=VALUE. Clock and area: the synthesis of exactly the
whole unit this configuration describes (`trisect synth unit`: its Fmax with the SRAM macros'
timing, its logic and macros per block); without one the run is refused with the `trisect
synth unit -P ...` command that produces it, unless --estimate asks for the estimate (the
synthesized IU and TU node step, the rest modelled, printed as ESTIMATE) or --clock-mhz gives
the clock (then no area is reported). Settings the RTL does not implement are
"simulator only" (below): such a run reports cycles and fps but no area and no normalized
figure. See docs/simulator.md.
"""
from __future__ import annotations

import argparse
import sys

from trisect import shade
from trisect._config import CONFIG
from trisect.cli.args import add_command, image_size, positive_float
from trisect.config import HARDWARE_VALUES, config_file, describe_configs, load_config, parse_set
from trisect.errors import EXIT_FAILURE, EXIT_OK, UserError
from trisect.outputs import PNG, Output, atomic_group, check_outputs, json_text
from trisect.render import resolve, scene_source
from trisect.sim.budget import (
    DEFAULT_MAX_CYCLES,
    DEFAULT_MAX_MEMORY_GB,
    Budget,
    workload,
)
from trisect.sim.evaluate import prepare, run_prepared
from trisect.sim.hardware import hardware, simulator_only
from trisect.sim.report import format_report
from trisect.sim.run import frame_of

BUDGET_HELP = (f"budget: every run is estimated before it starts (simulated cycles, memory) and\n"
               f"refused when the estimate exceeds {DEFAULT_MAX_CYCLES:.0e} cycles or {DEFAULT_MAX_MEMORY_GB:g} GB; "
               f"--max-cycles and\n--max-memory-gb raise the limits (docs/simulator.md \"Budget\").")

SIMULATOR_ONLY_HELP = ("simulator only (for exploration; the RTL implements only the value given): " +
                       ", ".join(f"{k} (RTL: {str(v).lower() if isinstance(v, bool) else v})"
                                 for k, v in HARDWARE_VALUES.items()) +
                       ". A run with another value reports no area or normalized fps/mm^2.")

EPILOG = BUDGET_HELP + "\n\n" + SIMULATOR_ONLY_HELP + """

examples:
  trisect sim                              built-in default scene, default configuration
  trisect sim conference --stats conf.json -o conf.png
  trisect sim office --config paper
  trisect sim bunny --set sim.threads=16 --estimate   no synthesis of that unit: the estimate
  trisect sim --set iu.add_stages=1 --clock-mhz 120   no synthesis result: no area
  trisect sim --list-configs

exit codes: 0 ok, 1 failure, 2 bad input (unknown scene or configuration, bad value, no
synthesis result, over budget), 130 interrupted."""


def add_simulation_options(p: argparse.ArgumentParser) -> None:
    """The options every simulating command shares (sim, sweep, bench paper)."""
    p.add_argument("--config", metavar="NAME", help="named simulator configuration (or a .toml path); "
                   "see trisect sim --list-configs")
    p.add_argument("--set", action="append", metavar="SECTION.KEY=VALUE", default=[],
                   help="override one configuration value (repeatable), e.g. --set sim.threads=16")
    p.add_argument("--clock-mhz", type=positive_float, metavar="F",
                   help="unit clock; default: the synthesized Fmax of the whole unit this configuration "
                        "describes (trisect synth unit); without that result the clock must be given here "
                        "(no area is then reported) or estimated (--estimate)")
    p.add_argument("--max-cycles", type=positive_float, default=DEFAULT_MAX_CYCLES, metavar="N",
                   help="refuse a run estimated above N simulated cycles (default %(default).0e)")
    p.add_argument("--max-memory-gb", type=positive_float, default=DEFAULT_MAX_MEMORY_GB, metavar="GB",
                   help="refuse a run estimated above GB of memory (default %(default)g)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")


def add_estimate_option(p: argparse.ArgumentParser) -> None:
    p.add_argument("--estimate", action="store_true",
                   help="when no synthesis of this whole unit exists, use the estimate: the clock of the "
                        "synthesized IU and TU node step, the area modelled around them (printed as ESTIMATE)")


def budget_of(args) -> Budget:
    return Budget(max_cycles=args.max_cycles, max_memory_gb=args.max_memory_gb)


def config_of(args) -> dict:
    """The configuration the options describe; bad values are a UserError."""
    try:
        return load_config(args.config, parse_set(args.set))
    except ValueError as exc:
        raise UserError(str(exc)) from None


def progress_bar(label: str, disable: bool):
    """(bar, callback) for the core's progress reports; the bar must be closed."""
    from tqdm import tqdm  # slow to import

    bar = tqdm(total=1, unit="ray", unit_scale=True, desc=f"sim {label}", leave=False, delay=0.5,
               disable=True if disable else None, file=sys.stderr)

    def cb(done: int, total: int) -> None:
        bar.total = total
        bar.update(done - bar.n)

    return bar, cb


def check_run_outputs(args, outs: list[Output], scene: str | None = None) -> None:
    """The outputs of a simulating command, checked before any work (trisect.outputs): none may
    be its --config file or the mesh of `scene`."""
    mesh_file = scene_source(scene)[1] if scene is not None else None
    check_outputs(outs, inputs=[config_file(args.config), mesh_file])


def run(args) -> int:
    if args.list_configs:
        for name, description in describe_configs().items():
            only = simulator_only(load_config(name))
            print(f"{name:16s} {description}" + (f" [simulator only: {'; '.join(only)}]" if only else ""))
        return EXIT_OK
    cfg = config_of(args)
    check_run_outputs(args, [Output("-o", args.output, PNG), Output("--stats", args.stats)], args.scene)
    W, H = args.width, args.height
    try:
        hardware(cfg, args.clock_mhz, estimate=args.estimate)  # refuse a missing result before loading anything
        mesh, camera, label = resolve(args.scene, args.camera)
        prepared = prepare(cfg, workload(mesh, camera, W, H), W, H, clock_mhz=args.clock_mhz,
                           budget=budget_of(args), estimate=args.estimate)
        bar, cb = progress_bar(label, args.no_progress)
        try:
            ev = run_prepared(prepared, mesh, camera, W, H, cb)
        finally:
            bar.close()
    except ValueError as exc:  # bad scene, camera or configuration value (the core's too)
        raise UserError(str(exc)) from None
    except RuntimeError as exc:
        print(f"trisect: failure: {exc}", file=sys.stderr)
        return EXIT_FAILURE
    m, r = ev.metrics, ev.result
    print(format_report(f"{label} {W}x{H}", ev))
    print(f"  simulated in {r['sim_seconds']:.2f} s wall ({m['cycles'] / max(r['sim_seconds'], 1e-9) / 1e6:.1f} "
          f"M cycles/s; BVH build {r['build_seconds']:.2f} s)")
    with atomic_group() as group:  # every output or none
        if args.output:
            shade.save_png(shade.shade(frame_of(r, camera, W, H), mesh), group.path(args.output))
        if args.stats:
            out = {"scene": label, "width": W, "height": H, "camera": camera.as_dict(),
                   "config_name": args.config or "default", "config": ev.cfg,
                   "clock_source": ev.hardware.clock_source, "metrics": m, "area": ev.area,
                   "area_missing": ev.hardware.missing, "simulator_only": list(ev.hardware.simulator_only),
                   "estimate": ev.estimate.as_dict(),
                   "counters": r["stats"], "bvh_nodes": r["bvh_nodes"], "bvh_depth": r["bvh_depth"],
                   "iu_latency": r["iu_latency"], "cull_latency": r["cull_latency"],
                   "wall_seconds": r["wall_seconds"]}
            group.path(args.stats).write_text(json_text(out))
    return EXIT_OK


def register(sub) -> None:
    p = add_command(sub, "sim", "cycle-level simulation of one frame (cycles, fps, bandwidth, utilization)",
                    __doc__, EPILOG)
    p.add_argument("scene", nargs="?", default="default",
                   help="manifest scene name or mesh file; default: the built-in generated scene")
    p.add_argument("--camera", metavar="NAME", help="camera from the manifest")
    p.add_argument("--width", type=image_size, default=CONFIG["render"]["width"],
                   help="image width (default %(default)s)")
    p.add_argument("--height", type=image_size, default=CONFIG["render"]["height"],
                   help="image height (default %(default)s)")
    p.add_argument("-o", "--output", metavar="PNG", help="write the shaded image of the simulated results")
    p.add_argument("--stats", metavar="JSON", help="write every counter, the metrics, config and area as JSON")
    p.add_argument("--list-configs", action="store_true", help="list the named configurations, then exit")
    add_simulation_options(p)
    add_estimate_option(p)
    p.set_defaults(func=run)
