"""`trisect render`: render a scene with the bit-accurate functional renderer, write a PNG.

SCENE is a manifest name (`trisect render --list`) or the path of an OBJ/PLY file (optionally
gzipped), which gets an automatic camera framing its bounding box.
"""
from __future__ import annotations

import sys
import time
from pathlib import Path

from trisect import manifest, outputs, shade
from trisect._config import CONFIG
from trisect.camera import Camera
from trisect.cli.args import add_command, image_size, thread_count, vec3
from trisect.errors import EXIT_FAILURE, UserError
from trisect.render import check_output_frame, frame_stats, resolve, scene_source
from trisect.scene import Scene

EPILOG = """examples:
  trisect render                          built-in default scene -> default.png
  trisect render office -o office.png --stats office.json
  trisect render mesh.ply.gz --width 256 --height 192
  trisect render bunny --eye=-0.02,0.12,0.3 --vfov 30     override the camera (use = before
                                          a value starting with "-")

Outputs are written to temporary files and renamed into place when the frame is complete: a
failed or interrupted run (Ctrl-C stops the renderer within a second) leaves no output and
keeps any previous file. Limits (docs/scenes.md): mesh files up to $TRISECT_MAX_MESH_MB
(default 1024) MB after decompression; frames up to $TRISECT_MAX_FRAME_MB (default 4096) MB.

exit codes: 0 ok, 1 failure (an internal error of the C++ core), 2 bad input (unknown scene,
unreadable or malformed mesh, missing data, bad option, output not writable, over a limit),
130 interrupted."""


def register(sub) -> None:
    p = add_command(sub, "render", "render a scene to a PNG (functional renderer, bit-accurate arithmetic)",
                    __doc__, EPILOG)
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


def run(args) -> int:
    if args.list:
        for name, e in manifest.load_manifest().items():
            where = "generated" if e.file is None else str(e.path)
            print(f"{name:12s} {e.triangles:>8d} triangles  cameras: {', '.join(e.cameras)}  ({where})")
        return 0
    # Everything that can be refused is refused before the mesh is loaded or a pixel traced.
    check_output_frame(args.width, args.height)
    label, mesh_file = scene_source(args.scene)
    out = Path(args.output or f"{label}.png")
    npy_dir = Path(args.npy) if args.npy else None
    outputs.check_outputs([outputs.Output("-o", out, outputs.PNG), outputs.Output("--stats", args.stats),
                           outputs.Output("--npy", npy_dir, names=tuple(f"{n}.npy" for n in shade.NPY_BUFFERS))],
                          inputs=[mesh_file])
    mesh, camera, label = resolve(args.scene, args.camera)
    if any(x is not None for x in (args.eye, args.target, args.up, args.vfov)):
        camera = Camera(args.eye or camera.eye, args.target or camera.target,
                        args.up or camera.up, args.vfov if args.vfov is not None else camera.vfov)
    made_npy_dir = False
    try:
        if npy_dir is not None and not npy_dir.exists():
            npy_dir.mkdir()            # its parent must exist, as for -o and --stats
            made_npy_dir = True
        # The temporary files are created up front (an unwritable directory fails before the
        # render) and renamed into place only when every output is complete.
        with outputs.atomic_group() as group:
            png_tmp = group.path(out)
            stats_tmp = group.path(args.stats) if args.stats else None
            npy_tmp = ({name: group.path(npy_dir / f"{name}.npy") for name in shade.NPY_BUFFERS}
                       if npy_dir is not None else {})
            scene, stats = _render(args, mesh, camera, label, png_tmp, stats_tmp, npy_tmp)
    except RuntimeError as exc:  # the extension is missing or broken: not the user's input
        _remove_dir(npy_dir if made_npy_dir else None)
        print(f"trisect: failure: {exc}", file=sys.stderr)
        return EXIT_FAILURE
    except BaseException:
        _remove_dir(npy_dir if made_npy_dir else None)
        raise
    files = [str(out)] + ([args.stats] if args.stats else []) + (
        [str(npy_dir / f"{n}.npy") for n in shade.NPY_BUFFERS] if npy_dir is not None else [])
    print(f"{label}: {args.width}x{args.height}, {stats['hits']}/{stats['rays']} rays hit, "
          f"{scene.num_triangles} triangles, BVH {stats['bvh_nodes']} nodes depth {stats['bvh_depth']}, "
          f"build {stats['build_seconds']:.2f} s, render {stats['render_seconds']:.2f} s -> {', '.join(files)}")
    if scene.degenerate_triangles or scene.polygons_triangulated:
        print(f"{label}: {scene.degenerate_triangles} degenerate (zero-area) triangles kept, never hit; "
              f"{scene.polygons_triangulated} polygons fan-triangulated")
    return 0


def _remove_dir(d: Path | None) -> None:
    """Remove the --npy directory this run created (only if it is still empty)."""
    if d is not None:
        try:
            d.rmdir()
        except OSError:
            pass


def _render(args, mesh, camera, label, png_tmp, stats_tmp, npy_tmp) -> tuple[Scene, dict]:
    """Build, render, shade and write every output to its temporary path."""
    try:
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
    except ValueError as exc:    # rejected by the C++ core (std::invalid_argument)
        raise UserError(str(exc)) from None
    shade.save_png(shade.shade(frame, scene), png_tmp, atomic=False)
    for name, p in npy_tmp.items():
        shade.save_npy_buffer(frame, name, p)
    stats = frame_stats(scene, frame, label, build_wall)
    stats["reference_arithmetic"] = bool(args.reference)
    stats["threads"] = args.threads
    if stats_tmp is not None:
        stats_tmp.write_text(outputs.json_text(stats), encoding="utf-8")
    return scene, stats
