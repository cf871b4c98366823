"""`trisect bench NAME`: benchmarks and long verifications (trisect.bench). They measure and
print ratios against a reference measured in the same run; they are not part of the test
suite. Exit 1 when a check fails (embree: also a missed target); paper and ray exit 3
when they wrote their report but missed a target (each one's --help lists its exit codes)."""
from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

from trisect._config import CONFIG
from trisect.bench import embree, fp, paper, ray_sweep
from trisect.cli.args import add_command, image_size, int_in, integer, positive_float, thread_count
from trisect.cli.sim import (
    BUDGET_HELP,
    add_estimate_option,
    add_simulation_options,
    budget_of,
    check_run_outputs,
    config_of,
)
from trisect.config import parse_set
from trisect.errors import EXIT_FAILURE, EXIT_OK, EXIT_TARGET_MISSED, UserError
from trisect.manifest import get_scene
from trisect.outputs import Output, atomic_group, check_outputs, write_json
from trisect.render import resolve

MAX_THREADS = 1024  # the C++ checks start one std::thread each: far more cannot start at all
MAX_REPEAT = 100  # runs per timing median: more only multiplies the run time


def _pairs(text: str) -> int:
    try:
        x = float(text)  # 1e8 is a natural way to write the pair count
    except ValueError:
        x = math.nan
    if not x.is_integer():  # nan, inf, 1.5: not silently truncated
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}")
    n = int(x)
    if not 0 <= n <= fp.MAX_PAIRS:
        raise argparse.ArgumentTypeError(f"must be in 0..{fp.MAX_PAIRS:.0e}")
    return n


def _threads(text: str) -> int:
    n = thread_count(text)
    if n > MAX_THREADS:
        raise argparse.ArgumentTypeError(f"must be at most {MAX_THREADS} (0 = all cores)")
    return n


def run_fp(args) -> int:
    check_outputs([Output("--json", args.json)])
    report = fp.run(args.pairs, args.seed, args.threads, print)
    print("PASS" if report["passed"] else "FAIL")
    if args.json:
        write_json(args.json, report)
    return EXIT_OK if report["passed"] else EXIT_FAILURE


def run_embree(args) -> int:
    check_outputs([Output("--json", args.json)])
    for name in args.scenes:  # every name before the first scene's benchmark
        get_scene(name)
    try:
        report = embree.run(args.scenes, args.width, args.height, args.repeat, args.threads, args.build_limit,
                            args.render_limit, print)
    except ValueError as exc:
        raise UserError(str(exc)) from None
    if args.json:
        write_json(args.json, report)
    print("embree bench:", "PASS" if report["passed"] else "FAIL", file=sys.stdout if report["passed"] else sys.stderr)
    return EXIT_OK if report["passed"] else EXIT_FAILURE


def run_paper(args) -> int:
    cfg = config_of(args)
    names = [s.strip() for s in args.scenes.split(",") if s.strip()]
    if not names:
        raise UserError(f"--scenes {args.scenes!r}: the list of scenes is empty (the six: {', '.join(paper.SCENES)})")
    out = Path(args.out)
    check_run_outputs(args, [Output("--out", out, names=("report.md", "report.json"), parents=True)])
    try:
        rep = paper.run(names, cfg, args.width, args.height, clock_mhz=args.clock_mhz, budget=budget_of(args),
                        embree=not args.no_embree, repeat=args.repeat, log=print, estimate=args.estimate)
    except ValueError as exc:
        raise UserError(str(exc)) from None
    except RuntimeError as exc:
        print(f"trisect: failure: {exc}", file=sys.stderr)
        return EXIT_FAILURE
    results, targets = rep["results"], rep["targets"]
    if not results:
        print("no scene data found (../shared/data/meshes)", file=sys.stderr)
        return EXIT_FAILURE
    name = args.config or "default"
    md = paper.markdown(results, name, targets, args.width, args.height, rep["fpga"])
    if rep["missing"]:
        md += f"\nSkipped (data not found): {', '.join(rep['missing'])}\n"
    out.mkdir(parents=True, exist_ok=True)
    with atomic_group() as group:
        group.path(out / "report.md").write_text(md)
        group.path(out / "report.json").write_text(json.dumps(
            {"config_name": name, "config": cfg, "paper": rep["paper"], "results": results, "targets": targets,
             "fpga": rep["fpga"]},
            indent=1, sort_keys=True) + "\n")
        files = paper.plots(results, out, group)
    for t in targets:
        met = "not checked" if t["met"] is None else ("ok" if t["met"] else "MISSED")
        print(f"  target {t['target']}: {t['measured']} (goal {t['goal']}) {met} - {t['note']}")
    print(f"wrote {out / 'report.md'}, {out / 'report.json'}, " + ", ".join(str(f) for f in files))
    return EXIT_OK if all(t["met"] is True for t in targets) else EXIT_TARGET_MISSED


def run_ray(args) -> int:
    config_of(args)  # the configuration, --set and the output are checked before Ray starts
    check_run_outputs(args, [Output("--json", args.json)], args.scene)
    try:
        mesh, camera, label = resolve(args.scene, None)
        rep = ray_sweep.run(mesh, camera, label, args.config, parse_set(args.set), args.width, args.height,
                            workers=args.workers, repeat=args.repeat, clock_mhz=args.clock_mhz,
                            budget=budget_of(args), log=print,
                            point_lines=not args.no_progress)
    except ValueError as exc:
        raise UserError(str(exc)) from None
    except RuntimeError as exc:
        print(f"trisect: failure: {exc}", file=sys.stderr)
        return EXIT_FAILURE
    print(f"serial {rep['serial_median_s']:.1f} s, Ray {rep['ray_median_s']:.1f} s (medians of {rep['repeat']}; "
          f"Ray start-up {rep['ray_startup_s']:.1f} s not counted)")
    print(f"speed-up {rep['speedup']:.2f}x of ideal {rep['ideal_speedup']}x: ratio {rep['ratio_to_ideal']:.3f} "
          f"(target <= {rep['target_ratio']}); no schedule of these points can end before "
          f"{rep['schedule_bound_s']:.1f} s (longest point's simulation "
          f"{max(rep['point_simulation_median_s'].values()):.1f} s)")
    print("tables: Ray = serial byte for byte" if rep["tables_identical"] else
          "tables: Ray and serial DIFFER", file=sys.stdout if rep["tables_identical"] else sys.stderr)
    if args.json:
        write_json(args.json, rep)
    if not rep["tables_identical"]:
        return EXIT_FAILURE
    print("ray bench:", "PASS" if rep["met"] else "target MISSED")
    return EXIT_OK if rep["met"] else EXIT_TARGET_MISSED


def register(sub) -> None:
    p = add_command(sub, "bench", "run a benchmark or long verification", __doc__)
    bench = p.add_subparsers(dest="bench", metavar="NAME", required=True)

    f = add_command(bench, "fp", "host FP path vs integer reference (>= 1e8 pairs), REC error", fp.__doc__)
    f.add_argument("--pairs", type=_pairs, default=fp.DEFAULT_PAIRS,
                   help="random pairs per operation (default %(default).0e)")
    f.add_argument("--seed", type=int_in(0, fp.MAX_SEED), default=fp.DEFAULT_SEED, help="random seed (printed; replay with it)")
    f.add_argument("--threads", type=_threads, default=0, help="threads (0 = all cores)")
    f.add_argument("--json", metavar="FILE", help="write the report as JSON")
    f.set_defaults(func=run_fp)

    e = add_command(bench, "embree", "agreement with Embree on the six scenes; build and render time ratios",
                    embree.__doc__)
    e.add_argument("scenes", nargs="*", default=list(embree.BENCH_SCENES), help="manifest scenes (default: all six)")
    e.add_argument("--repeat", type=integer, default=embree.MIN_REPEAT,
                   help=f"runs per timing; the median is reported (>= {embree.MIN_REPEAT})")
    e.add_argument("--width", type=image_size, default=CONFIG["render"]["width"])
    e.add_argument("--height", type=image_size, default=CONFIG["render"]["height"])
    e.add_argument("--threads", type=_threads, default=0, help="threads for both (0 = all cores)")
    e.add_argument("--json", metavar="FILE", help="write all results as JSON")
    e.add_argument("--build-limit", type=positive_float, default=embree.BUILD_LIMIT_S,
                   help="conference BVH build target, seconds (default %(default)s)")
    e.add_argument("--render-limit", type=positive_float, default=embree.RENDER_LIMIT,
                   help="conference render / embreex target ratio (default %(default)s)")
    e.set_defaults(func=run_embree)

    q = add_command(bench, "paper", "simulator on the six scenes: the paper's Tables 1 and 3 side by side, targets",
                    paper.__doc__, BUDGET_HELP + "\n\nexit codes: 0 every target met, 1 failure, 2 bad input, "
                    "3 the report is written but a target was missed (the lines 'target ...: MISSED' say which "
                    "and why), 130 interrupted.")
    q.add_argument("--out", default="out/paper", help="report directory (default %(default)s)")
    q.add_argument("--scenes", default=",".join(paper.SCENES), help="comma-separated subset (default: all six)")
    q.add_argument("--width", type=image_size, default=CONFIG["render"]["width"])
    q.add_argument("--height", type=image_size, default=CONFIG["render"]["height"])
    q.add_argument("--no-embree", action="store_true", help="skip the embreex timing of the same rays")
    q.add_argument("--repeat", type=int_in(1, MAX_REPEAT), default=3, help="runs of conference for the timing median (default 3)")
    add_simulation_options(q)
    add_estimate_option(q)
    q.set_defaults(func=run_paper)

    r = add_command(bench, "ray", "a conference-size sweep serially and on a local Ray: speed-up vs ideal",
                    ray_sweep.__doc__, "needs the cluster extra (pip install 'trisect[cluster]').\n\n"
                    "examples:\n"
                    "  trisect bench ray                          conference 512x384, 2 workers, 3 repeats\n"
                    "  trisect bench ray default --width 64 --height 48 --repeat 1   a quick check\n\n"
                    "exit codes: 0 target met, 1 failure (a point failed, Ray and serial differ), "
                    "2 bad input, 3 target missed, 130 interrupted.")
    r.add_argument("scene", nargs="?", default="conference", help="scene (default %(default)s)")
    r.add_argument("--width", type=image_size, default=CONFIG["render"]["width"])
    r.add_argument("--height", type=image_size, default=CONFIG["render"]["height"])
    r.add_argument("--workers", type=int_in(1, 1024), default=2, help="Ray workers (CPUs; default %(default)s)")
    r.add_argument("--repeat", type=int_in(1, MAX_REPEAT), default=3,
                   help="runs of each (serial, Ray); medians are reported (default %(default)s)")
    r.add_argument("--json", metavar="FILE", help="write the report as JSON")
    add_simulation_options(r)
    r.set_defaults(func=run_ray)
