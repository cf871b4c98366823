"""`trisect sweep`: design-space sweeps of the cycle-level simulator; each point is one
simulated frame. Writes OUT/sweep.json, OUT/sweep.md and one plot per sweep, all at the end
(an interrupted or refused sweep writes nothing)."""
from __future__ import annotations

import json
import sys
from pathlib import Path

from trisect import manifest
from trisect._config import CONFIG
from trisect.cli.args import add_cluster_options, add_command, image_size
from trisect.cli.sim import (
    BUDGET_HELP,
    add_simulation_options,
    budget_of,
    check_run_outputs,
    config_of,
    progress_bar,
)
from trisect.config import parse_set
from trisect.errors import EXIT_FAILURE, EXIT_OK, UserError
from trisect.outputs import Output, atomic_group
from trisect.parallel import backend
from trisect.render import resolve
from trisect.sim.plots import sweep_plots
from trisect.sim.sweep import SWEEPS, check_sweeps, markdown, plan, run_sweeps

DEFAULT_SCENE = "conference"


def _bar(label: str):
    bar, cb = progress_bar(label, False)
    return bar.close, cb


def run(args) -> int:
    base = config_of(args)
    whats = [w.strip() for w in args.what.split(",") if w.strip()]
    try:
        check_sweeps(whats)
    except ValueError as exc:
        raise UserError(f"--what {args.what!r}: {exc}") from None
    scene = args.scene
    if scene is None:
        e = manifest.get_scene(DEFAULT_SCENE)
        scene = DEFAULT_SCENE if e.path is not None and e.path.exists() else "default"
    out = Path(args.out)
    check_run_outputs(args, [Output("--out", out, names=("sweep.json", "sweep.md"), parents=True)], scene)
    W, H = args.width, args.height
    be = backend(args.ray, args.address)
    try:
        mesh, camera, label = resolve(scene, None)
        points = plan(whats, args.config, parse_set(args.set), mesh, camera, print)
        print(f"trisect sweep on {label} {W}x{H}, config {args.config or 'default'}, {len(points)} points "
              f"({be.name})")
        tables, failed = run_sweeps(points, W, H, clock_mhz=args.clock_mhz, budget=budget_of(args), log=print,
                                    progress=None if args.no_progress else _bar,
                                    backend=be)
    except ValueError as exc:
        raise UserError(str(exc)) from None
    if not tables:
        for line in failed:
            print(f"trisect sweep: point failed: {line}", file=sys.stderr)
        print("trisect sweep: every point failed; nothing written", file=sys.stderr)
        return EXIT_FAILURE
    out.mkdir(parents=True, exist_ok=True)
    with atomic_group() as group:
        group.path(out / "sweep.json").write_text(json.dumps(
            {"scene": label, "width": W, "height": H, "config_name": args.config or "default", "config": base,
             "clock_mhz_option": args.clock_mhz, "sweeps": tables}, indent=1, sort_keys=True) + "\n")
        group.path(out / "sweep.md").write_text(markdown(tables, f"trisect sweep: {label} {W}x{H}"))
        files = sweep_plots(tables, out, group)
    print(f"wrote {out / 'sweep.md'}, {out / 'sweep.json'}" + "".join(f", {f}" for f in files))
    for line in failed:
        print(f"trisect sweep: point failed: {line}", file=sys.stderr)
    return EXIT_FAILURE if failed else EXIT_OK


def register(sub) -> None:
    p = add_command(sub, "sweep", "design-space sweeps of the simulator (threads, Fold, packets, caches, units)",
                    __doc__ + "\n\nsweeps:\n" + "\n".join(f"  {k:13s} {d}" for k, d in SWEEPS.items()),
                    BUDGET_HELP + "\nEvery point is checked before the first one runs.")
    p.add_argument("scene", nargs="?", default=None,
                   help=f"scene (default: {DEFAULT_SCENE} when its data is present, else the built-in scene)")
    p.add_argument("--what", default=",".join(SWEEPS), help="comma-separated sweeps (default: all)")
    p.add_argument("--out", default="out/sweep", help="output directory (default %(default)s)")
    p.add_argument("--width", type=image_size, default=CONFIG["render"]["width"])
    p.add_argument("--height", type=image_size, default=CONFIG["render"]["height"])
    add_simulation_options(p)
    add_cluster_options(p, "points")
    p.set_defaults(func=run)
