"""The scene manifest (`scenes/manifest.toml`): benchmark meshes, their expected triangle counts
and one fixed camera each (SPEC 2.5). Mesh files are read from the shared data directory
beside the checkout, `<repo>/../shared/data/meshes`, or from `$TRISECT_DATA` when set (the
directory holding the mesh files)."""
from __future__ import annotations

import os
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from trisect.scene import Camera, Mesh, SceneError, load_mesh

__all__ = ["ManifestScene", "load_manifest", "repo_root", "data_dir", "get_scene", "scene_names"]

DEFAULT_NAME = "default"


def repo_root() -> Path:
    """The checkout holding this package (src/trisect/manifest.py -> repo)."""
    return Path(__file__).resolve().parents[2]


def manifest_path() -> Path:
    return repo_root() / "scenes" / "manifest.toml"


def data_dir() -> Path:
    """Where mesh files live: $TRISECT_DATA, else <repo>/../shared/data/meshes."""
    env = os.environ.get("TRISECT_DATA")
    if env:
        return Path(env)
    return repo_root().parent / "shared" / "data" / "meshes"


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
            from trisect import default_scene

            return default_scene.build()
        p = self.path
        if not p.exists():
            raise SceneError(
                f"scene '{self.name}': data file {p} not found (the meshes live in "
                f"../shared/data/meshes beside the checkout; set TRISECT_DATA to their directory)"
            )
        mesh = load_mesh(p)
        if len(mesh.faces) != self.triangles:
            raise SceneError(
                f"scene '{self.name}': {p} has {len(mesh.faces)} triangles, the manifest "
                f"expects {self.triangles} (wrong or modified file?)"
            )
        return mesh


def _vec(entry: dict, key: str, where: str) -> tuple[float, float, float]:
    v = entry.get(key)
    if not (isinstance(v, list) and len(v) == 3 and all(isinstance(x, (int, float)) for x in v)):
        raise SceneError(f"{where}: '{key}' must be a list of three numbers, got {v!r}")
    return tuple(float(x) for x in v)


def _builtin_only() -> dict[str, ManifestScene]:
    """Without a checkout (a non-editable install has no scenes/manifest.toml) only the
    generated scene is available; its camera is the module's copy of the manifest's."""
    from trisect import default_scene

    return {DEFAULT_NAME: ManifestScene(DEFAULT_NAME, "built-in generated scene", None, 0,
                                        {"main": default_scene.CAMERA})}


def load_manifest(path: Path | None = None) -> dict[str, ManifestScene]:
    if path is None and not manifest_path().exists():
        return _builtin_only()
    path = path or manifest_path()
    try:
        data = tomllib.loads(path.read_text())
    except FileNotFoundError:
        raise SceneError(f"{path}: scene manifest not found") from None
    except tomllib.TOMLDecodeError as exc:
        raise SceneError(f"{path}: invalid TOML ({exc})") from None
    scenes = {}
    for name, entry in data.get("scenes", {}).items():
        where = f"{path}: [scenes.{name}]"
        cams = {}
        for cname, c in entry.get("cameras", {}).items():
            cw = f"{where}.cameras.{cname}"
            try:
                cams[cname] = Camera(_vec(c, "eye", cw), _vec(c, "target", cw),
                                     _vec(c, "up", cw), float(c.get("vfov", 60.0)))
            except ValueError as exc:
                raise SceneError(f"{cw}: {exc}") from None
        if not cams:
            raise SceneError(f"{where}: no camera")
        gen = entry.get("generator")
        file = entry.get("file")
        if (gen is None) == (file is None):
            raise SceneError(f"{where}: needs exactly one of 'file' or 'generator'")
        scenes[name] = ManifestScene(name, entry.get("description", ""), file,
                                     int(entry.get("triangles", 0)), cams)
    if not scenes:
        raise SceneError(f"{path}: no [scenes.*] entries")
    return scenes


def scene_names() -> list[str]:
    return list(load_manifest())


def get_scene(name: str) -> ManifestScene:
    scenes = load_manifest()
    if name not in scenes:
        missing = "" if manifest_path().exists() else (
            f"; the scene manifest {manifest_path()} is missing: install from a checkout with pip install -e .")
        raise SceneError(f"unknown scene '{name}' (manifest scenes: {', '.join(scenes)}; or give a mesh "
                         f"file path{missing})")
    return scenes[name]
