"""trisect.outputs: a file appears only complete, a failure (any exception, Ctrl-C) leaves the
previous file and no temporary file, and the new file gets the mode a plain write would give."""
from __future__ import annotations

import json
import os
import stat

import pytest

from trisect import outputs


def listing(d):
    return sorted(p.name for p in d.iterdir())


def test_atomic_path_commits_with_plain_mode(tmp_path):
    p = tmp_path / "a.png"
    with outputs.atomic_path(p) as tmp:
        assert tmp.parent == tmp_path and tmp.suffix == ".png" and tmp != p
        assert not p.exists()
        tmp.write_bytes(b"new")
    assert p.read_bytes() == b"new" and listing(tmp_path) == ["a.png"]
    mask = os.umask(0)
    os.umask(mask)
    assert stat.S_IMODE(p.stat().st_mode) == 0o666 & ~mask


@pytest.mark.parametrize("exc", [RuntimeError("boom"), KeyboardInterrupt()])
def test_failure_keeps_previous_and_leaves_nothing(tmp_path, exc):
    p = tmp_path / "s.json"
    p.write_text("previous")
    with pytest.raises(type(exc)):
        with outputs.atomic_path(p) as tmp:
            tmp.write_text("half")
            raise exc
    assert p.read_text() == "previous" and listing(tmp_path) == ["s.json"]


def test_group_renames_all_or_none(tmp_path):
    a, b = tmp_path / "a.npy", tmp_path / "b.npy"
    a.write_text("old a")
    with pytest.raises(OSError):
        with outputs.atomic_group() as g:
            g.path(a).write_text("new a")
            g.path(b).write_text("new b")
            raise OSError(28, "No space left on device")
    assert listing(tmp_path) == ["a.npy"] and a.read_text() == "old a"
    with outputs.atomic_group() as g:
        g.path(a).write_text("new a")
        g.path(b).write_text("new b")
    assert a.read_text() == "new a" and b.read_text() == "new b" and listing(tmp_path) == ["a.npy", "b.npy"]


def test_write_helpers_and_unwritable_path(tmp_path):
    outputs.write_json(tmp_path / "x.json", {"b": 1, "a": [1, 2]})
    text = (tmp_path / "x.json").read_text()
    assert json.loads(text) == {"a": [1, 2], "b": 1} and text.endswith("\n") and text.index('"a"') < text.index('"b"')
    outputs.write_text(tmp_path / "x.md", "# t\n")
    outputs.write_bytes(tmp_path / "x.bin", b"\x00")
    assert listing(tmp_path) == ["x.bin", "x.json", "x.md"]
    (tmp_path / "file").write_text("")
    with pytest.raises(OSError):               # the CLI reports it as one line, exit 2
        outputs.write_text(tmp_path / "file" / "y.txt", "x")
    with pytest.raises(OSError):
        outputs.write_text(tmp_path / "missing-dir" / "y.txt", "x")


def test_check_outputs_refuses_before_any_work(tmp_path):
    """Every output is checked up front: its directory, its format's suffix, a directory that
    is a file, and no two outputs (nor an output and an input) the same file, links and
    spellings included."""
    from trisect.errors import UserError
    from trisect.outputs import PNG, Output, check_outputs

    mesh = tmp_path / "m.obj"
    mesh.write_text("v 0 0 0\n")
    (tmp_path / "raw").mkdir()
    (tmp_path / "link.png").symlink_to(mesh)
    cases = [
        ([Output("-o", tmp_path / "m.png", PNG), Output("--stats", tmp_path / "raw/../m.png")], "also the output of -o"),
        ([Output("--stats", mesh)], "is the input"),
        ([Output("-o", tmp_path / "link.png", PNG)], "is the input"),
        ([Output("-o", tmp_path / "x.jpg", PNG)], "give a name ending in .png"),
        ([Output("-o", tmp_path / "raw", PNG)], "is a directory"),
        ([Output("-o", tmp_path / "no-dir" / "x.png", PNG)], "does not exist"),
        ([Output("-o", mesh / "x.png", PNG)], "is not a directory"),
        ([Output("--npy", mesh, names=("hit.npy",))], "needs a directory"),
        ([Output("--npy", tmp_path / "a" / "b", names=("hit.npy",))], "does not exist"),
        ([Output("-o", tmp_path / "raw" / "hit.npy"), Output("--npy", tmp_path / "raw", names=("hit.npy",))],
         "also the output of -o"),
    ]
    for outs, message in cases:
        with pytest.raises(UserError, match=message):
            check_outputs(outs, inputs=[mesh, None])
    (tmp_path / "raw" / "t.npy").mkdir()
    with pytest.raises(UserError, match="is a directory; --npy writes a file"):
        check_outputs([Output("--npy", tmp_path / "raw", names=("t.npy",))])
    # fine: new names, an upper-case suffix, missing parents of a directory that makes them
    check_outputs([Output("-o", tmp_path / "A.PNG", PNG), Output("--stats", tmp_path / "s.json"), Output("--x", None),
                   Output("--out", tmp_path / "a" / "b", names=("r.md",), parents=True)], inputs=[mesh])
    assert listing(tmp_path) == ["link.png", "m.obj", "raw"]
