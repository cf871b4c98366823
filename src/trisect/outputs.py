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

Every command checks its outputs before it starts any work (`check_outputs`): a refusal after a
long run loses the run.

    check_outputs([Output("-o", "frame.png", PNG), Output("--stats", "s.json"),
                   Output("--npy", "raw", names=("hit.npy", "t.npy"))], inputs=["mesh.obj"])
"""
from __future__ import annotations

import json
import os
import tempfile
from contextlib import contextmanager
from pathlib import Path
from typing import Any, Iterable, Iterator, NamedTuple

from trisect.errors import UserError

__all__ = ["atomic_path", "atomic_group", "AtomicGroup", "write_text", "write_bytes", "write_json",
           "json_text", "Output", "check_outputs", "PNG"]

PNG = (".png",)  # the only image format trisect writes


class Output(NamedTuple):
    """One output of a command, as the user named it (`path` None: not asked for)."""
    option: str                              # "-o", "--stats": for the messages
    path: str | os.PathLike | None
    suffixes: tuple[str, ...] = ()           # the suffixes its format allows (lower case); () any
    names: tuple[str, ...] | None = None     # a directory that receives these files; None: a file
    parents: bool = False                    # a directory whose missing parents are created


def _same(p: Path):
    """What identifies a file: its inode when it exists (links, case-insensitive file systems),
    else its resolved path."""
    try:
        st = p.stat()
        return st.st_dev, st.st_ino
    except OSError:
        return p.resolve()


def _writable_dir(d: Path, what: str) -> None:
    if not d.is_dir():
        raise UserError(f"{what}: output directory {d} " + ("is not a directory" if d.exists() else "does not exist"))
    if not os.access(d, os.W_OK | os.X_OK):
        raise UserError(f"{what}: cannot write in {d}")


def check_outputs(outs: Iterable[Output], inputs: Iterable[str | os.PathLike | None] = ()) -> None:
    """UserError unless every output can be written as asked, checked before any work: each
    file's directory exists and is writable, the file is not a directory and has a suffix of
    its format; a directory is one (or can be made); no two outputs are the same file and none
    is one of the `inputs`."""
    seen: dict[Any, str] = {_same(Path(p)): f"the input {p}" for p in inputs if p is not None}
    for o in outs:
        if o.path is None:
            continue
        p = Path(o.path)
        if o.names is None:
            if p.is_dir():
                raise UserError(f"{p}: is a directory; {o.option} needs a file name")
            if o.suffixes and p.suffix.lower() not in o.suffixes:
                raise UserError(f"{p}: {o.option} writes {o.suffixes[0][1:].upper()} data: give a name "
                                f"ending in {' or '.join(o.suffixes)}")
            _writable_dir(p.parent, f"{p}")
            files = [p]
        else:
            if p.exists() and not p.is_dir():
                raise UserError(f"{p}: {o.option} needs a directory, and this is a file")
            if not p.exists():
                parent = p.parent
                while o.parents and not parent.exists() and parent != parent.parent:
                    parent = parent.parent  # mkdir(parents=True) makes the rest
                _writable_dir(parent, f"{p}")
            files = [p / n for n in o.names]
            for f in files:
                if f.is_dir():
                    raise UserError(f"{f}: is a directory; {o.option} writes a file of that name")
        for f in files:
            key = _same(f)
            if key in seen:
                raise UserError(f"{o.option} {f} is {seen[key]}: choose another name")
            seen[key] = f"also the output of {o.option}"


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
