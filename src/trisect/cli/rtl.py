"""`trisect rtl`: lint, co-simulation and resource report of the SystemVerilog intersection
unit and traversal node step (rtl/, file list rtl/trisect.core), driving Verilator. Needs a
source checkout and `verilator` on PATH.

    trisect rtl lint                    # verilator --lint-only -Wall, every configuration
    trisect rtl cosim [--full]          # FP-unit, IU and TU-step harnesses against the C++ model
    trisect rtl resources               # FP units instantiated per configuration vs paper
    trisect rtl capture SCENE -o FILE   # ray/triangle pairs from a rendered scene
    trisect rtl frame [SCENE]           # a whole frame through the RTL unit trisect_rtu

Harness builds are cached in build/rtl/<name> (rebuilt when a source or flag changes); each
harness run leaves its log and JSON result in build/rtl/runs/.
"""
from __future__ import annotations

import argparse
import copy
import sys
import time
from pathlib import Path

from trisect import outputs, shade
from trisect._config import CONFIG, IU_CONFIGS
from trisect.cli.args import add_command, decimal_int, float_in, image_size, int_in, positive_float
from trisect.config import config_file
from trisect.errors import EXIT_FAILURE, EXIT_OK, EXIT_USAGE, UserError
from trisect.hw import blocks, cosim, lint, resources, streams
from trisect.hw import frame as fr
from trisect.manifest import get_scene
from trisect.outputs import PNG, Output
from trisect.render import resolve, scene_source
from trisect.scene import Scene
from trisect.sim.hardware import hardware
from trisect.sim.run import simulate

MAX_STAGES = 6  # deepest pipeline the --stages option accepts per FP unit
MAX_SEED = 2**64 - 1  # the harnesses' seeds are uint64
MAX_RAYS = 1 << 28  # capture_stream uses at most one frame of primary rays anyway
# --dram-bytes-per-cycle: the harness counts millibytes per cycle (so 0.001 is the finest step)
DRAM_BYTES_PER_CYCLE = (0.001, 1e6)
FST = (".fst",)  # the waveform format of the --trace-fst build


def register(subparsers) -> None:
    p = add_command(subparsers, "rtl", "lint, co-simulate and count the RTL intersection unit", __doc__)
    sub = p.add_subparsers(dest="rtl_command", metavar="ACTION")
    c = sub.add_parser("cosim", help="run the Verilator harnesses against the C++ model")
    c.add_argument("--full", action="store_true", help="full vector counts (docs/rtl.md)")
    c.add_argument("--seed", type=int_in(0, MAX_SEED), default=1)
    c.add_argument("--config", action="append", choices=list(IU_CONFIGS), metavar="CONFIG",
                   help=f"only this IU configuration ({', '.join(IU_CONFIGS)}; repeatable)")
    c.add_argument("--no-streams", action="store_true", help="skip the bunny/conference streams")
    c.add_argument("--no-fp", action="store_true", help="skip the FP-unit harness")
    c.add_argument("--no-tu", action="store_true", help="skip the traversal node-step harness")
    c.add_argument("--stages", action="append", metavar="ADD/MUL/REC/CMP",
                   help="run the FP units and the IU at these pipeline depths instead of the "
                        "configured ones, e.g. 1/1/1/0 (repeatable; no streams, no TU); the "
                        "measured latency must equal the RTL's timeline")
    c.add_argument("--json", metavar="FILE",
                   help="also write every harness's JSON result, in a list, to FILE")
    c.set_defaults(func=_cmd_cosim)
    b = sub.add_parser("blocks", help="the unit's blocks (control slave, storage wrapper, cache, memory "
                                      "port, result writer, leaf fetch, ray generator, stack, traversal "
                                      "control, frustum builder) against their C++ references, the runs docs/unit.md quotes")
    b.add_argument("--seed", type=int_in(0, MAX_SEED), default=1)
    b.add_argument("--json", metavar="FILE", help="also write every harness's JSON result, in a list, to FILE")
    b.set_defaults(func=_cmd_blocks)
    r = sub.add_parser("resources", help="FP units per configuration beside the paper's counts")
    r.add_argument("--json", metavar="FILE", help="also write the counts as JSON")
    r.set_defaults(func=_cmd_resources)
    li = sub.add_parser("lint", help="verilator --lint-only -Wall on every IU configuration and "
                                     "the TU step")
    li.set_defaults(func=_cmd_lint)
    ca = sub.add_parser("capture", help="write ray/triangle pairs of a manifest scene")
    ca.add_argument("scene")
    ca.add_argument("-o", "--output", required=True)
    ca.add_argument("--rays", type=int_in(1, MAX_RAYS), default=10_000)
    ca.add_argument("--seed", type=int_in(0, MAX_SEED), default=1)
    ca.set_defaults(func=_cmd_capture)
    _register_frame(sub)
    p.set_defaults(func=_usage(p))


def _usage(parser: argparse.ArgumentParser):
    """`trisect rtl` without an action: the help, exit code 2."""
    def show(args) -> int:
        parser.print_help()
        return EXIT_USAGE
    return show


def parse_stages(items: list[str] | None) -> list[tuple[int, int, int, int]] | None:
    """--stages ADD/MUL/REC/CMP values -> tuples; Fold 2 needs AddStages >= 1
    (rtl/trisect_iu.sv)."""
    if not items:
        return None
    out = []
    for it in items:
        try:
            st = tuple(decimal_int(p) for p in it.split("/"))
        except ValueError:
            st = ()
        if len(st) != 4:
            raise UserError(f"--stages expects ADD/MUL/REC/CMP (e.g. 1/1/1/0), got '{it}'")
        if st[0] < 1 or min(st) < 0 or max(st) > MAX_STAGES:
            raise UserError(f"--stages {it}: AddStages must be in 1..{MAX_STAGES} (Fold 2 needs "
                            f"one), the others in 0..{MAX_STAGES}")
        out.append(st)
    return out


def _cmd_cosim(args) -> int:
    stages = parse_stages(args.stages)
    _check_json(args)
    runs = cosim.cosim(full=args.full, seed=args.seed, configs=args.config,
                       with_streams=not args.no_streams, fp_units=not args.no_fp,
                       tu=not args.no_tu, stages=stages)
    return _verdict(runs, cosim.summary_table(runs), args.json)


def _check_json(args) -> None:
    """--json, checked before the harnesses run."""
    outputs.check_outputs([Output("--json", args.json)])


def _verdict(runs: list, table: str, json_path: str | None) -> int:
    """The runs' JSON list (--json), their table, every problem, PASS or FAIL."""
    if json_path:
        outputs.write_json(json_path, [r.result for r in runs])
    bad = cosim.problems(runs)
    print("\n" + table)
    for line in bad:
        print(f"FAIL {line}")
    print("== " + ("FAIL" if bad else "PASS"))
    return EXIT_FAILURE if bad else EXIT_OK


def _cmd_resources(args) -> int:
    _check_json(args)
    rows = resources.resources_all()
    print(resources.resources_table(rows))
    print("\npaper: 24 multipliers / 23 adders+subtractors / 6 dividers for the unfolded "
          "preprocess + core; ours counts every unit instantiated in rtl/trisect_iu.sv "
          "(elaborated by Verilator), including the normalize stage's REC, adder, comparators "
          "and scaling multipliers.")
    if args.json:
        outputs.write_json(args.json, rows)
    return EXIT_OK


def _cmd_lint(args) -> int:
    bad = 0
    for res in lint.lint_runs():
        r = lint.lint(*res)
        print(f"{r.name}: {'clean' if r.clean else 'WARNINGS'}")
        if not r.clean:
            print(r.output)
            bad += 1
    return EXIT_FAILURE if bad else EXIT_OK


def _cmd_blocks(args) -> int:
    _check_json(args)
    runs = blocks.run_blocks(args.seed)
    return _verdict(runs, blocks.summary_table(runs), args.json)


def _cmd_capture(args) -> int:
    outputs.check_outputs([Output("-o", args.output)], inputs=[get_scene(args.scene).path])
    n = streams.capture_stream(args.scene, args.rays, Path(args.output), args.seed)
    print(f"{n} ray/triangle pairs -> {args.output}")
    return EXIT_OK


# ---- trisect rtl frame ---------------------------------------------------------------------

FRAME_DOC = """Builds the RTL ray tracing unit (rtl/trisect_rtu.sv, core-file target sim_rtu) with
Verilator, puts the scene's memory image (docs/bvh.md "Memory image") into a C++ memory behind
its AXI4 port with the simulator's DRAM latency and bandwidth, programs the camera and the
scene over AXI4-Lite, runs to done, reads every pixel's hit record from the result buffer and
compares it with `trisect render` (same camera and size): hit, t, u, v bit for bit and the
triangle (the unit's BVH-order index mapped through the image's tri_id). Writes the PNG shaded
from the unit's records and, with --stats, a JSON of every counter (cycles, busy cycles, cache
hits / misses / bank conflicts, bytes read and written, node steps, tests, rays), the AXI
traffic, wall time and simulated cycles per second.

The build is cached in build/rtl/frame_<digest> (a few minutes the first time); --config NAME
builds the unit with that configuration's sizes (-G overrides of the top's parameters) and runs
its DRAM timing. docs/unit.md "Frame in Verilator"."""

FRAME_EPILOG = """examples:
  trisect rtl frame                              default scene, 512x384 -> default_rtl.png
  trisect rtl frame --width 32 --height 24       a small frame (seconds once built)
  trisect rtl frame conference --stats conf.json -o conf_rtl.png
  trisect rtl frame --config tiny-caches --backpressure 30 --extra-latency 40
  trisect rtl frame --reset-at 5000              reset mid-frame, restart: the same records
  trisect rtl frame office --width 128 --height 96 --config fold1 --against-sim
                                                 cycles and counters equal to trisect sim
  trisect rtl frame --width 32 --height 24 --wave 0:2000 --wave-file f.fst

Outputs are written only when the run is complete (temporary files renamed into place); Ctrl-C
stops the harness at once and leaves no output.

exit codes: 0 every pixel identical and the frame done; 1 differing pixels, an error status,
a hang (--max-cycles) or a harness failure; 2 bad input (unknown scene or configuration, a
configuration the RTL does not implement, no RTL top yet, verilator missing); 130 interrupted."""


def _register_frame(sub) -> None:
    f = sub.add_parser("frame", help="a whole frame through the RTL unit in Verilator, compared with trisect render",
                       description=FRAME_DOC, epilog=FRAME_EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    f.add_argument("scene", nargs="?", default="default",
                   help="manifest scene name or mesh file (.obj/.ply, optionally .gz); default: the built-in scene")
    f.add_argument("--camera", metavar="NAME", help="camera from the manifest (default: the scene's first)")
    f.add_argument("--width", type=image_size, default=CONFIG["render"]["width"], help="image width (default %(default)s)")
    f.add_argument("--height", type=image_size, default=CONFIG["render"]["height"],
                   help="image height (default %(default)s)")
    f.add_argument("--config", metavar="NAME", help="named configuration (or a .toml path; trisect sim --list-configs): "
                   "the unit's sizes as -G parameters, its DRAM timing")
    f.add_argument("-o", "--output", metavar="PNG", help="output image from the unit's records (default: SCENE_rtl.png)")
    f.add_argument("--stats", metavar="JSON", help="write every counter, cycles, cycles/s and the comparison as JSON")
    f.add_argument("--no-compare", action="store_true", help="do not render the reference frame")
    f.add_argument("--against-sim", action="store_true",
                   help="also run trisect sim on the same frame at the same DRAM timing and compare the cycles and "
                        "every counter both report (exit 1 if any differs); not with AXI jitter, --reset-at or "
                        "DRAM overrides, which the simulator does not model")
    f.add_argument("--clock-mhz", type=positive_float, metavar="F", help="unit clock for the DRAM timing in cycles "
                   "(default: the synthesized clock trisect sim uses for this configuration)")
    f.add_argument("--dram-latency", type=int_in(1, 10**7), metavar="CYCLES", help="DRAM latency in cycles (overrides)")
    f.add_argument("--dram-bytes-per-cycle", type=float_in(*DRAM_BYTES_PER_CYCLE), metavar="B",
                   help=f"DRAM bandwidth cap in bytes per cycle, {DRAM_BYTES_PER_CYCLE[0]:g}..{DRAM_BYTES_PER_CYCLE[1]:g} "
                        "(overrides)")
    f.add_argument("--backpressure", type=int_in(0, 90), default=0, metavar="PCT",
                   help="random ready stalls / valid gaps on every AXI channel, percent of cycles")
    f.add_argument("--extra-latency", type=int_in(0, 10**6), default=0, metavar="CYCLES",
                   help="random extra latency per burst, up to CYCLES")
    f.add_argument("--jitter-seed", type=int_in(1, MAX_SEED), default=1, metavar="S",
                   help="seed of the random stalls and latencies (printed)")
    f.add_argument("--reset-at", type=int_in(1, 2**62), metavar="CYCLE",
                   help="reset the unit CYCLE cycles into the frame, then restart it (the records must not change)")
    f.add_argument("--max-cycles", type=int_in(1, 2**62), metavar="N",
                   help="hang guard: fail after N cycles without done or error (default 20000 per pixel + 2e6)")
    f.add_argument("--wave", metavar="FROM:TO", help="FST waveform of these cycles (a build with --trace-fst)")
    f.add_argument("--wave-file", metavar="FST", help="waveform file (default SCENE_rtl.fst)")
    f.add_argument("--no-progress", action="store_true", help="no progress bar")
    f.set_defaults(func=_cmd_frame)


def parse_wave(text: str | None) -> tuple[int, int] | None:
    """--wave FROM:TO -> (FROM, TO) cycles."""
    if text is None:
        return None
    try:
        a, b = (decimal_int(x) for x in text.split(":"))
    except ValueError:  # not two decimal integers
        a = b = -1
    if not 0 <= a <= b:
        raise UserError(f"--wave expects FROM:TO cycles with 0 <= FROM <= TO, got {text!r}")
    return a, b


def _cmd_frame(args) -> int:
    wave = parse_wave(args.wave)
    cfg = fr.hardware_config(args.config)
    if args.against_sim and (args.backpressure or args.extra_latency or args.reset_at is not None
                             or args.dram_latency is not None or args.dram_bytes_per_cycle is not None):
        raise UserError("--against-sim compares with the simulator's memory timing: drop --backpressure, "
                        "--extra-latency, --reset-at, --dram-latency and --dram-bytes-per-cycle")
    params = fr.parameters_for(cfg)
    # The DRAM's ns and GB/s in cycles of the unit clock trisect sim uses (the synthesized
    # fmax), so that the two count the same cycles.
    clock = args.clock_mhz if args.clock_mhz is not None else hardware(cfg, estimate=True).clock_mhz
    lat, cap = fr.dram_timing(cfg, clock)
    if args.dram_latency is not None:
        lat = args.dram_latency
    if args.dram_bytes_per_cycle is not None:
        cap = round(args.dram_bytes_per_cycle * 1000)
    label, mesh_file = scene_source(args.scene)
    out = Path(args.output or f"{label}_rtl.png")
    wave_file = Path(args.wave_file or f"{label}_rtl.fst") if wave else None
    outputs.check_outputs([Output("-o", out, PNG), Output("--stats", args.stats), Output("--wave-file", wave_file, FST)],
                          inputs=[mesh_file, config_file(args.config)])
    mesh, camera, _ = resolve(args.scene, args.camera)
    scene = Scene.from_mesh(mesh)
    exe = fr.build_frame(params, trace=wave is not None)
    W, H = args.width, args.height
    print(f"{label}: {W}x{H}, {scene.num_triangles} triangles, {scene.bvh_stats['bvh_nodes']} BVH nodes; "
          f"configuration {args.config or 'default'}{' (' + ', '.join(f'{k}={v}' for k, v in params.items()) + ')' if params else ''}; "
          f"DRAM {lat} cycles, {cap / 1000:g} B/cycle"
          + (f"; AXI jitter seed {args.jitter_seed}: {args.backpressure} % stalls, up to {args.extra_latency} extra cycles"
             if args.backpressure or args.extra_latency else ""))
    from tqdm import tqdm

    bar = tqdm(total=W * H, unit="px", desc=f"rtl frame {label}", leave=False, delay=0.5,
               disable=True if args.no_progress else None, file=sys.stderr)

    def progress(cycles: int, done: int, total: int) -> None:
        bar.update(done - bar.n)
        bar.set_postfix_str(f"{cycles:,} cycles", refresh=False)

    try:
        run = fr.run_frame(scene, camera, W, H, params=params, exe=exe, dram=(lat, cap),
                           backpressure=args.backpressure, extra_latency=args.extra_latency,
                           jitter_seed=args.jitter_seed, reset_at=args.reset_at or 0, max_cycles=args.max_cycles,
                           wave=wave, wave_file=wave_file,
                           progress=progress, log=lambda *a: None, label=f"frame_{label}")
    finally:
        bar.close()
    res = run.result
    cmp = None
    if not args.no_compare and run.records is not None:
        t0 = time.perf_counter()
        ref = scene.render(camera, W, H)
        cmp = fr.compare(run, ref, camera.frame(W, H))
        ref_s = time.perf_counter() - t0
    against = None
    if args.against_sim and res["status"] == "done":
        t0 = time.perf_counter()
        at_clock = copy.deepcopy(cfg)
        at_clock["sim"]["clock_mhz"] = float(clock)  # the clock the frame's DRAM timing came from
        against = fr.against_simulator(run, simulate(mesh, camera, at_clock, W, H)["stats"])
        sim_s = time.perf_counter() - t0
    with outputs.atomic_group() as group:
        if run.records is not None:
            shade.save_png(shade.shade(fr.as_frame(run, scene, camera), scene), group.path(out), atomic=False)
        if args.stats:
            outputs.write_json(group.path(args.stats), fr.stats_json(run, cmp, label, params, args.config, (lat, cap),
                                                                      against))
    c = res["counters"]
    status = res["status"] + (f" {run.error}" if res["status"] == "error" else "")
    print(f"{label}: {status} in {res['cycles']:,} cycles (busy {c.get('BUSY_CYCLES', 0):,}); "
          f"{res['records_written']:,}/{W * H:,} records; wall {run.seconds:.1f} s, "
          f"{res['cycles_per_second']:,.0f} simulated cycles/s")
    if c:
        print(f"  rays {c.get('RAYS', 0):,}, hits {c.get('RESULT_HITS', 0):,}, node steps {c.get('TU_STEPS', 0):,}, "
              f"tests {c.get('IU_TESTS', 0):,}; node cache {c.get('NODE_CACHE_HITS', 0):,} hits / "
              f"{c.get('NODE_CACHE_MISSES', 0):,} misses, index {c.get('INDEX_CACHE_HITS', 0):,} / "
              f"{c.get('INDEX_CACHE_MISSES', 0):,}, vertex {c.get('VERTEX_CACHE_HITS', 0):,} / "
              f"{c.get('VERTEX_CACHE_MISSES', 0):,}; DRAM read {c.get('DRAM_READ_BYTES', 0):,} B, "
              f"written {c.get('DRAM_WRITE_BYTES', 0):,} B")
    bad = not res["pass"] or run.exit_code != 0
    if res["first_mismatch"]:
        print(f"  harness: {res['protocol_errors']} problems, first: {res['first_mismatch']['detail']}")
    if cmp is not None:
        print(f"{cmp.differing} differing pixels of {cmp.pixels:,} against trisect render ({ref_s:.1f} s)"
              + (f": {cmp.not_written} not written, hit {cmp.hit_differs}, triangle {cmp.triangle_differs}, "
                 f"t {cmp.t_differs}, u/v {cmp.uv_differs}" if cmp.differing else ""))
        for e in cmp.examples[:5]:
            print(f"  pixel ({e['x']}, {e['y']}): unit t={e['unit']['t']!r} u={e['unit']['u']!r} v={e['unit']['v']!r} "
                  f"triangle {e['unit']['triangle']} (BVH {e['unit']['bvh_triangle']:#x}); render hit={e['render']['hit']} "
                  f"t={e['render']['t']!r} u={e['render']['u']!r} v={e['render']['v']!r} triangle {e['render']['triangle']}")
        bad |= cmp.differing > 0
    if against is not None:
        differ = {k: v for k, v in against.items() if v[0] != v[1]}
        print(f"against trisect sim ({sim_s:.1f} s): cycles {against['cycles'][0]:,} / {against['cycles'][1]:,}; "
              + (f"{len(differ)} of {len(against)} quantities differ:" if differ
                 else f"all {len(against)} quantities (cycles and every counter) equal"))
        for k, (a, b) in differ.items():
            print(f"  {k}: rtl {a:,} sim {b:,} ({b - a:+,})")
        bad |= bool(differ)
    elif args.against_sim:
        print("against trisect sim: not compared (the frame did not finish)")
        bad = True
    files = (([str(out)] if run.records is not None else []) + ([args.stats] if args.stats else [])
             + ([str(wave_file)] if wave else []))
    print(f"-> {', '.join(files) or 'no output'}; harness log {run.log}")
    return EXIT_FAILURE if bad else EXIT_OK
