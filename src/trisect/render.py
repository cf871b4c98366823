"""`trisect render`: render a scene with the bit-accurate functional renderer, write a PNG.

SCENE is a manifest name (`trisect render --list`) or the path of an OBJ/PLY file (optionally
gzipped), which gets an automatic camera framing its bounding box.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

from trisect._config import CONFIG
from trisect.cli.args import image_size, thread_count, vec3

EPILOG = """examples:
  trisect render                          built-in default scene -> default.png
  trisect render office -o office.png --stats office.json
  trisect render mesh.ply.gz --width 256 --height 192
  trisect render bunny --eye=-0.02,0.12,0.3 --vfov 30     override the camera (use = before
                                          a value starting with "-")

exit codes: 0 ok, 1 failure (e.g. the C++ extension is missing), 2 bad input (unknown scene,
unreadable or malformed mesh, missing data, bad option)."""


def register(sub) -> None:
    p = sub.add_parser(
        "render",
        help="render a scene to a PNG (functional renderer, bit-accurate arithmetic)",
        description=__doc__,
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("scene", nargs="?", default="default",
                   help="manifest scene name or mesh file (.obj/.ply, optionally .gz); default: "
                        "the built-in generated scene")
    p.add_argument("--camera", metavar="NAME", help="camera from the manifest (default: the scene's first)")
    p.add_argument("--width", type=image_size, default=CONFIG["render"]["width"], help="image width (default %(default)s)")
    p.add_argument("--height", type=image_size, default=CONFIG["render"]["height"], help="image height (default %(default)s)")
    p.add_argument("-o", "--output", metavar="PNG", help="output image (default: SCENE.png)")
    p.add_argument("--stats", metavar="JSON", help="write statistics (rays, hits, node steps, tests, times, BVH size) as JSON")
    p.add_argument("--npy", metavar="DIR", help="also write raw buffers hit/t/u/v/triangle_id .npy into DIR")
    p.add_argument("--threads", type=thread_count, default=0, metavar="N", help="worker threads (default 0 = all cores)")
    p.add_argument("--reference", action="store_true",
                   help="use the pure-integer reference arithmetic (same bits, slower)")
    p.add_argument("--eye", type=vec3, metavar="X,Y,Z", help="override the camera position")
    p.add_argument("--target", type=vec3, metavar="X,Y,Z", help="override the look-at point")
    p.add_argument("--up", type=vec3, metavar="X,Y,Z", help="override the up vector")
    p.add_argument("--vfov", type=float, metavar="DEG", help="override the vertical field of view")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--list", action="store_true", help="list the manifest scenes and cameras, then exit")
    p.set_defaults(func=run)


def _is_path(s: str) -> bool:
    from trisect.scene import SUPPORTED

    return os.sep in s or s.lower().endswith(SUPPORTED) or Path(s).exists()


def resolve(scene_arg: str, camera_name: str | None):
    """(mesh, camera, label) for a manifest name or a mesh path; SceneError on bad input."""
    from trisect import manifest
    from trisect.scene import Camera, SceneError, load_mesh

    if _is_path(scene_arg):
        if camera_name is not None:
            raise SceneError(f"--camera needs a manifest scene; {scene_arg} is a file (use --eye/--target)")
        mesh = load_mesh(scene_arg)
        lo, hi = mesh.vertices.min(axis=0), mesh.vertices.max(axis=0)
        return mesh, Camera.framing(lo, hi), Path(scene_arg).name.split(".")[0]
    entry = manifest.get_scene(scene_arg)
    camera = entry.camera(camera_name)
    return entry.load(), camera, scene_arg


def run(args) -> int:
    from trisect import cli, manifest, shade
    from trisect.scene import Camera, Scene, SceneError

    try:
        if args.list:
            for name, e in manifest.load_manifest().items():
                where = "generated" if e.file is None else str(e.path)
                print(f"{name:12s} {e.triangles:>8d} triangles  cameras: {', '.join(e.cameras)}  ({where})")
            return 0
        mesh, camera, label = resolve(args.scene, args.camera)
        if any(x is not None for x in (args.eye, args.target, args.up, args.vfov)):
            camera = Camera(args.eye or camera.eye, args.target or camera.target,
                            args.up or camera.up, args.vfov if args.vfov is not None else camera.vfov)
        out = Path(args.output or f"{label}.png")
        for p in [out] + ([Path(args.stats)] if args.stats else []):
            if not p.parent.exists():
                raise SceneError(f"{p}: output directory {p.parent} does not exist")
        t0 = time.perf_counter()
        scene = Scene.from_mesh(mesh)
        build_wall = time.perf_counter() - t0

        from tqdm import tqdm

        # The bar appears only for frames that take longer than a second, only on a terminal.
        bar = tqdm(total=args.height, unit="row", desc=f"render {label}", leave=False,
                   delay=1.0, disable=True if args.no_progress else None, file=sys.stderr)

        def progress(done: int, total: int) -> None:
            bar.total = total
            bar.update(done - bar.n)

        try:
            frame = scene.render(camera, args.width, args.height, threads=args.threads,
                                 reference=args.reference, progress=progress)
        finally:
            bar.close()
        image = shade.shade(frame, scene)
        shade.save_png(image, out)
        written = [str(out)]
        if args.npy:
            written += [str(p) for p in shade.save_npy(frame, args.npy)]
        stats = frame_stats(scene, frame, label, build_wall)
        stats["reference_arithmetic"] = bool(args.reference)
        stats["threads"] = args.threads
        if args.stats:
            Path(args.stats).write_text(json.dumps(stats, indent=2, sort_keys=True) + "\n")
            written.append(args.stats)
    except SceneError as exc:
        raise cli.UserError(str(exc)) from None
    except ValueError as exc:  # bad input rejected by the core (e.g. a camera it cannot use)
        raise cli.UserError(str(exc)) from None
    except OSError as exc:
        raise cli.UserError(f"{exc.filename or ''}: {exc.strerror or exc}") from None
    except RuntimeError as exc:
        print(f"trisect: failure: {exc}", file=sys.stderr)
        return cli.EXIT_FAILURE
    print(f"{label}: {args.width}x{args.height}, {stats['hits']}/{stats['rays']} rays hit, "
          f"{scene.num_triangles} triangles, BVH {stats['bvh_nodes']} nodes depth {stats['bvh_depth']}, "
          f"build {stats['build_seconds']:.2f} s, render {stats['render_seconds']:.2f} s -> {', '.join(written)}")
    if scene.degenerate_triangles or scene.polygons_triangulated:
        print(f"{label}: {scene.degenerate_triangles} degenerate (zero-area) triangles kept, never hit; "
              f"{scene.polygons_triangulated} polygons fan-triangulated")
    return 0


def frame_stats(scene, frame, label: str, build_wall: float) -> dict:
    """The statistics JSON of one frame: core counters + times + sizes."""
    core = dict(frame.stats)
    stats = {
        "scene": label,
        "width": frame.width,
        "height": frame.height,
        "camera": frame.camera.as_dict(),
        "triangles": scene.num_triangles,
        "vertices": scene.num_vertices,
        "degenerate_triangles": scene.degenerate_triangles,
        "polygons_triangulated": scene.polygons_triangulated,
        "render_seconds": frame.seconds,
        "build_wall_seconds": build_wall,
        "hit_fraction": float(frame.hit.mean()),
    }
    stats.update(scene.bvh_stats)
    stats["rays"] = int(core.pop("rays", frame.width * frame.height))
    stats["hits"] = int(core.pop("hits", int(frame.hit.sum())))
    stats["core"] = core      # node steps, ray-triangle tests, culling tests, ... as counted in C++
    for k, v in core.items():  # also flat, for scripts
        stats.setdefault(k, v)
    return stats
