"""The scene manifest: benchmark meshes, their expected triangle counts and fixed cameras
(SPEC 2.5), shipped as package data `trisect/data/scenes.toml` (read through
importlib.resources, so an installed wheel has it too).

Mesh files are not package data: they are read from `$TRISECT_DATA` when set (the directory
holding the mesh files), else from `../shared/data/meshes` beside a source checkout.
"""
from __future__ import annotations

import os
import tomllib
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

from trisect import default_scene
from trisect.camera import Camera
from trisect.mesh import Mesh, SceneError
from trisect.mesh_io import load_mesh

__all__ = ["ManifestScene", "load_manifest", "data_dir", "get_scene", "scene_names", "DATA_ENV"]

DATA_ENV = "TRISECT_DATA"
_RESOURCE = ("data", "scenes.toml")


def data_dir() -> Path:
    """Where mesh files live: $TRISECT_DATA, else ../shared/data/meshes beside the checkout
    (src/trisect/manifest.py -> <checkout>/../shared/data/meshes)."""
    env = os.environ.get(DATA_ENV)
    if env:
        return Path(env)
    return Path(__file__).resolve().parents[3] / "shared" / "data" / "meshes"


@dataclass
class ManifestScene:
    name: str
    description: str
    file: str | None                       # None for the generated default scene
    triangles: int
    cameras: dict[str, Camera] = field(default_factory=dict)

    @property
    def path(self) -> Path | None:
        return None if self.file is None else data_dir() / self.file

    def camera(self, name: str | None = None) -> Camera:
        if name is None:
            return next(iter(self.cameras.values()))
        if name not in self.cameras:
            raise SceneError(
                f"scene '{self.name}' has no camera '{name}' (cameras: {', '.join(self.cameras)})"
            )
        return self.cameras[name]

    def load(self) -> Mesh:
        """The mesh; SceneError when the data is missing or has the wrong triangle count."""
        if self.file is None:
            mesh = default_scene.build()
            where = "the generated scene"
        else:
            p = self.path
            if not p.exists():
                raise SceneError(
                    f"scene '{self.name}': data file {p} not found (the meshes live in "
                    f"../shared/data/meshes beside the checkout; set {DATA_ENV} to their directory)"
                )
            mesh = load_mesh(p)
            where = str(p)
        if len(mesh.faces) != self.triangles:
            raise SceneError(
                f"scene '{self.name}': {where} has {len(mesh.faces)} triangles, the manifest "
                f"expects {self.triangles} (wrong or modified file?)"
            )
        return mesh


def _vec(entry: dict, key: str, where: str) -> tuple[float, float, float]:
    v = entry.get(key)
    if not (isinstance(v, list) and len(v) == 3 and all(isinstance(x, (int, float)) for x in v)):
        raise SceneError(f"{where}: '{key}' must be a list of three numbers, got {v!r}")
    return tuple(float(x) for x in v)


def _read(path: Path | None) -> tuple[str, str]:
    """(text, name for messages) of the given manifest file, or of the packaged one."""
    if path is not None:
        try:
            return Path(path).read_text(encoding="utf-8"), str(path)
        except FileNotFoundError:
            raise SceneError(f"{path}: scene manifest not found") from None
    res = resources.files("trisect").joinpath(*_RESOURCE)
    try:
        return res.read_text(encoding="utf-8"), "trisect/" + "/".join(_RESOURCE)
    except FileNotFoundError:
        raise SceneError(f"the package data trisect/{'/'.join(_RESOURCE)} is missing: a broken "
                         "install (reinstall trisect)") from None


def load_manifest(path: Path | None = None) -> dict[str, ManifestScene]:
    """The scenes of a manifest file (default: the packaged one), in file order."""
    text, name = _read(path)
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise SceneError(f"{name}: invalid TOML ({exc})") from None
    scenes = {}
    for sname, entry in data.get("scenes", {}).items():
        where = f"{name}: [scenes.{sname}]"
        cams = {}
        for cname, c in entry.get("cameras", {}).items():
            cw = f"{where}.cameras.{cname}"
            vfov = c.get("vfov", 60.0)
            if not isinstance(vfov, (int, float)):
                raise SceneError(f"{cw}: 'vfov' must be a number of degrees, got {vfov!r}")
            try:
                cams[cname] = Camera(_vec(c, "eye", cw), _vec(c, "target", cw), _vec(c, "up", cw), float(vfov))
            except ValueError as exc:
                raise SceneError(f"{cw}: {exc}") from None
        if not cams:
            raise SceneError(f"{where}: no camera")
        gen = entry.get("generator")
        file = entry.get("file")
        if (gen is None) == (file is None):
            raise SceneError(f"{where}: needs exactly one of 'file' or 'generator'")
        if gen is not None and gen != default_scene.__name__:
            raise SceneError(f"{where}: unknown generator {gen!r} (known: {default_scene.__name__})")
        if file is not None and not isinstance(file, str):
            raise SceneError(f"{where}: 'file' must be a file name, got {file!r}")
        tri = entry.get("triangles")
        if not (isinstance(tri, int) and tri > 0):
            raise SceneError(f"{where}: 'triangles' must be a positive whole number, got {tri!r}")
        scenes[sname] = ManifestScene(sname, str(entry.get("description", "")), file, tri, cams)
    if not scenes:
        raise SceneError(f"{name}: no [scenes.*] entries")
    return scenes


def scene_names() -> list[str]:
    return list(load_manifest())


def get_scene(name: str, *, or_file: bool = False) -> ManifestScene:
    """The manifest scene `name`; SceneError naming the known ones (and, `or_file`, saying that
    the caller also takes a mesh file path)."""
    scenes = load_manifest()
    if name not in scenes:
        raise SceneError(f"unknown scene '{name}' (manifest scenes: {', '.join(scenes)}"
                         + ("; or give a mesh file path)" if or_file else ")"))
    return scenes[name]
