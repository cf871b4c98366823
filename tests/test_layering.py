"""The package's layers: the library (scene, mesh I/O, camera, shading, configuration, errors,
outputs) knows nothing of the simulator front end, the hardware flows, the benchmarks or the
CLI; those three know nothing of the CLI; only the CLI builds argument parsers. Checked both by
importing each module in a fresh interpreter and by reading the source."""
from __future__ import annotations

import ast
import json
import pkgutil
import subprocess
import sys
from pathlib import Path

import pytest

import trisect

PKG = Path(trisect.__file__).resolve().parent
LAYERS = ("cli", "sim", "hw", "bench")  # subpackages above the library, in the order they may import


def _modules() -> list[str]:
    out = []
    for info in pkgutil.walk_packages([str(PKG)], prefix="trisect."):
        if info.name.split(".")[-1] in ("__main__",) or info.name == "trisect._core":
            continue
        out.append(info.name)
    return sorted(out)


def _layer(mod: str) -> str:
    parts = mod.split(".")
    return parts[1] if len(parts) > 1 and parts[1] in LAYERS else "library"


def _forbidden(layer: str) -> tuple[str, ...]:
    if layer == "library":
        return tuple(f"trisect.{x}" for x in LAYERS)
    if layer in ("sim", "hw", "bench"):
        return ("trisect.cli",)
    return ()


MODULES = _modules()


def test_every_layer_has_modules():
    layers = {_layer(m) for m in MODULES}
    assert {"library", "cli", "sim", "hw", "bench"} <= layers, sorted(layers)


@pytest.mark.parametrize("mod", [m for m in MODULES if _forbidden(_layer(m))])
def test_import_does_not_pull_a_higher_layer(mod):
    code = ("import json, sys, importlib; importlib.import_module(sys.argv[1]); "
            "print(json.dumps(sorted(m for m in sys.modules if m.startswith('trisect'))))")
    r = subprocess.run([sys.executable, "-c", code, mod], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    loaded = json.loads(r.stdout)
    bad = [m for m in loaded if m.startswith(_forbidden(_layer(mod)))]
    assert not bad, f"importing {mod} ({_layer(mod)}) loads {bad}"


def _source(mod: str) -> Path:
    rel = Path(*mod.split(".")[1:])
    p = PKG / rel / "__init__.py"
    return p if p.exists() else (PKG / rel).with_suffix(".py")


def _trisect_imports(tree: ast.AST):
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            if node.module == "trisect" or node.module.startswith("trisect."):
                yield node, node.module
        elif isinstance(node, ast.ImportFrom) and node.level > 0:
            yield node, "." * node.level + (node.module or "")
        elif isinstance(node, ast.Import):
            for a in node.names:
                if a.name == "trisect" or a.name.startswith("trisect."):
                    yield node, a.name


@pytest.mark.parametrize("mod", MODULES)
def test_source_layering_and_top_level_imports(mod):
    path = _source(mod)
    tree = ast.parse(path.read_text(), str(path))
    forbidden = _forbidden(_layer(mod))
    top = {id(n) for n in tree.body}
    for node, name in _trisect_imports(tree):
        assert not (forbidden and name.startswith(forbidden)), f"{path}:{node.lineno} imports {name}"
        # project modules are imported at the top of the file, not inside functions
        assert id(node) in top or _in_type_checking(tree, node), \
            f"{path}:{node.lineno}: import of {name} inside a function or block"
    if _layer(mod) != "cli":
        src = path.read_text()
        assert "ArgumentParser(" not in src and "add_parser(" not in src, \
            f"{path}: argument parsing belongs in trisect.cli"


def _in_type_checking(tree: ast.AST, target: ast.AST) -> bool:
    for node in tree.body:
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            if any(n is target for n in ast.walk(node)):
                return True
    return False
