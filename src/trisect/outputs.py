"""Atomic output files: every file trisect writes (PNG, JSON, markdown, NPY, ...) is written to a
temporary sibling and renamed onto its destination only when writing succeeded.

So a failed or interrupted run (an exception, Ctrl-C) leaves nothing behind and the previous
file at that path survives intact; a reader never sees a half-written file (the rename is atomic
on POSIX file systems). Only a process killed outright (SIGKILL, power loss) can leave a hidden
`.NAME.tmp-*` file in the destination directory.

    with atomic_path("frame.png") as tmp:       # tmp: a temporary path beside frame.png
        image.save(tmp)                         # frame.png appears only if this succeeds

    with atomic_group() as group:               # several files: all renamed at the end
        np.save(group.path("a.npy"), a)
        np.save(group.path("b.npy"), b)

Errors creating or renaming the file are OSError (the CLI reports them as one line, exit 2).
"""
from __future__ import annotations

import json
import os
import tempfile
from contextlib import contextmanager
from pathlib import Path
from typing import Any, Iterator

__all__ = ["atomic_path", "atomic_group", "AtomicGroup", "write_text", "write_bytes", "write_json",
           "json_text"]


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _temp_sibling(path: Path) -> Path:
    # Same directory (so the rename stays on one file system) and same suffix (np.save and
    # PIL look at the suffix).
    fd, name = tempfile.mkstemp(prefix=f".{path.name}.tmp-", suffix=path.suffix, dir=path.parent)
    os.close(fd)
    return Path(name)


def _commit(tmp: Path, path: Path) -> None:
    # mkstemp creates mode 0600; give the file the mode a plain open() would have.
    os.chmod(tmp, 0o666 & ~_umask())
    os.replace(tmp, path)


def _discard(tmp: Path) -> None:
    try:
        tmp.unlink()
    except FileNotFoundError:
        pass


@contextmanager
def atomic_path(path: str | os.PathLike) -> Iterator[Path]:
    """Yield a temporary path beside `path`; rename it onto `path` when the block succeeds,
    remove it when the block raises (any exception, including KeyboardInterrupt)."""
    path = Path(path)
    tmp = _temp_sibling(path)
    try:
        yield tmp
        _commit(tmp, path)
    except BaseException:
        _discard(tmp)
        raise


class AtomicGroup:
    """Temporary paths for several outputs, renamed together when the group's block succeeds."""

    def __init__(self) -> None:
        self._pending: list[tuple[Path, Path]] = []

    def path(self, path: str | os.PathLike) -> Path:
        """A temporary path that becomes `path` when the group commits."""
        path = Path(path)
        tmp = _temp_sibling(path)
        self._pending.append((tmp, path))
        return tmp

    def _commit(self) -> None:
        while self._pending:
            tmp, path = self._pending[0]
            _commit(tmp, path)
            self._pending.pop(0)

    def _discard(self) -> None:
        for tmp, _ in self._pending:
            _discard(tmp)
        self._pending.clear()


@contextmanager
def atomic_group() -> Iterator[AtomicGroup]:
    """A group of atomic outputs: every path from `group.path(...)` is renamed into place when
    the block succeeds; when it raises, none is and every temporary file is removed."""
    group = AtomicGroup()
    try:
        yield group
        group._commit()
    except BaseException:
        group._discard()
        raise


def write_bytes(path: str | os.PathLike, data: bytes) -> Path:
    with atomic_path(path) as tmp:
        tmp.write_bytes(data)
    return Path(path)


def write_text(path: str | os.PathLike, text: str) -> Path:
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return Path(path)


def json_text(obj: Any) -> str:
    """The JSON text trisect writes: two-space indent, sorted keys, a final newline (stable diffs)."""
    return json.dumps(obj, indent=2, sort_keys=True) + "\n"


def write_json(path: str | os.PathLike, obj: Any) -> Path:
    """Write `obj` as json_text(obj), atomically."""
    return write_text(path, json_text(obj))
