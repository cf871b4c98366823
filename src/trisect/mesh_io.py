"""Reading mesh files: format by extension, optional gzip, and a cap on the bytes read.

`load_mesh` streams the (decompressed) file through a reader that stops at a size limit, so a
small gzip file cannot expand into gigabytes (a "decompression bomb"): the parsers work on
bounded chunks and keep only the mesh they build, so memory stays a small multiple of the
mesh's own size (docs/scenes.md "Limits").
"""
from __future__ import annotations

import gzip
import io
import zlib
from pathlib import Path

from trisect import obj, ply
from trisect.limits import MAX_MESH_ENV, max_mesh_bytes
from trisect.mesh import Mesh, SceneError

__all__ = ["SUPPORTED", "mesh_format", "open_mesh", "load_mesh"]

SUPPORTED = (".obj", ".ply", ".obj.gz", ".ply.gz")
def mesh_format(path: Path) -> str:
    """'obj' or 'ply' from the file name; SceneError for anything else."""
    name = path.name.lower()
    for ext in SUPPORTED:
        if name.endswith(ext):
            return ext.split(".")[1]
    raise SceneError(f"{path}: unknown mesh format (supported: {', '.join(SUPPORTED)})")


def _size(n: int) -> str:
    return f"{n >> 20} MB" if n >= 1 << 20 else f"{n} bytes"


class _LimitedReader(io.RawIOBase):
    """Raw stream over a file (gunzipped when compressed) that turns every read problem into a
    SceneError and refuses to deliver more than `limit` bytes."""

    def __init__(self, path: Path, limit: int) -> None:
        super().__init__()
        self.path, self.limit, self.total = path, limit, 0
        self.compressed = path.name.lower().endswith(".gz")
        try:
            self._file = open(path, "rb")
        except OSError as exc:
            raise SceneError(f"{path}: cannot read: {exc.strerror or exc}") from None
        self._src = gzip.GzipFile(fileobj=self._file, mode="rb") if self.compressed else self._file

    def readable(self) -> bool:
        return True

    def readinto(self, buf) -> int:
        want = min(len(buf), self.limit + 1 - self.total)
        try:
            n = self._src.readinto(memoryview(buf)[:want])
        except EOFError:
            raise SceneError(f"{self.path}: truncated gzip file (ended before the end-of-stream marker)") from None
        except (gzip.BadGzipFile, zlib.error) as exc:
            raise SceneError(f"{self.path}: corrupt gzip file ({exc})") from None
        except OSError as exc:
            what = "corrupt gzip file" if self.compressed else "cannot read"
            raise SceneError(f"{self.path}: {what} ({exc.strerror or exc})") from None
        self.total += n
        if self.total > self.limit:
            raise SceneError(
                f"{self.path}: more than {_size(self.limit)} of mesh data"
                f"{' after decompression' if self.compressed else ''} (the limit that keeps a small "
                f"compressed file from expanding without bound); raise it with "
                f"{MAX_MESH_ENV}=<megabytes>")
        return n

    def close(self) -> None:
        if not self.closed:
            try:
                if self._src is not self._file:
                    self._src.close()
            finally:
                self._file.close()
        super().close()


def open_mesh(path: Path, max_bytes: int | None = None) -> io.BufferedReader:
    """A buffered binary stream of the file's (decompressed) bytes, capped at max_bytes
    (default: max_mesh_bytes()); every read error is a SceneError naming the file."""
    if not path.exists():
        raise SceneError(f"{path}: file not found")
    if path.is_dir():
        raise SceneError(f"{path}: is a directory, not a mesh file")
    limit = max_mesh_bytes() if max_bytes is None else int(max_bytes)
    if limit < 1:
        raise SceneError(f"max_bytes must be positive, got {max_bytes!r}")
    return io.BufferedReader(_LimitedReader(path, limit), buffer_size=1 << 16)


def load_mesh(path: str | Path, *, max_bytes: int | None = None) -> Mesh:
    """Read an OBJ or PLY file (optionally .gz) into a `Mesh`; raise `SceneError` on any problem.

    max_bytes caps the bytes read after decompression (default: trisect.limits.max_mesh_bytes())."""
    path = Path(path)
    kind = mesh_format(path)
    with open_mesh(path, max_bytes) as stream:   # the parsers refuse more than MAX_TRIANGLES as they read
        return obj.parse_obj(path, stream) if kind == "obj" else ply.parse_ply(path, stream)
