"""The layers, read off the source: each package imports only the ones below it.

    jsl (the program: cli, ablate, report, ...)
      -> jsl.sim (simulator)      jsl.recognizer (recognizer)    (never each other)
           -> jsl.core (recordings, datasets, atomic files, real-data readers)

Every import counts, also those inside functions, so a deferred import cannot hide an
arrow that points up.
"""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
#: source folder -> installed package
PACKAGES = {"core": "jsl.core", "sim": "jsl.sim", "recognizer": "jsl.recognizer", "jsl": "jsl"}
#: what each layer may import from the project (besides itself)
ALLOWED = {
    "jsl.core": set(),
    "jsl.sim": {"jsl.core", "jsl.models", "jsl.assets"},
    "jsl.recognizer": {"jsl.core"},
    "jsl": {"jsl.core", "jsl.sim", "jsl.recognizer"},
}
#: third-party packages a layer must not import
FORBIDDEN = {"jsl.core": {"mujoco", "sklearn", "hmmlearn"}, "jsl.recognizer": {"mujoco"}}


def _modules():
    for folder, package in PACKAGES.items():
        for path in sorted((ROOT / folder).rglob("*.py")):
            rel = path.relative_to(ROOT / folder).with_suffix("")
            parts = [p for p in rel.parts if p != "__init__"]
            name = ".".join([package, *parts])
            is_pkg = path.name == "__init__.py"
            yield package, name, is_pkg, path


def _imports(name: str, is_pkg: bool, path: Path) -> set[str]:
    """Absolute names of every module ``path`` imports (relative imports resolved)."""
    here = name.split(".") if is_pkg else name.split(".")[:-1]
    found = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            found.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = here[: len(here) - node.level + 1]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            found.add(mod)
    return found


def _layer(module: str) -> str | None:
    """The layer a project module belongs to (None: third-party)."""
    if module != "jsl" and not module.startswith("jsl."):
        return None
    for layer in ("jsl.core", "jsl.sim", "jsl.recognizer", "jsl.models", "jsl.assets"):
        if module == layer or module.startswith(layer + "."):
            return layer
    return "jsl"


MODULES = list(_modules())


@pytest.mark.parametrize("package,name,is_pkg,path", MODULES, ids=[m[1] for m in MODULES])
def test_no_arrow_points_up(package, name, is_pkg, path):
    for imported in _imports(name, is_pkg, path):
        layer = _layer(imported)
        top = imported.split(".")[0]
        assert top not in FORBIDDEN.get(package, set()), f"{name} imports {imported}"
        if layer is None or layer == package or imported == "jsl":
            continue
        assert layer in ALLOWED[package], f"{name} ({package}) imports {imported} ({layer})"


def test_nothing_installed_under_a_generic_name():
    import jsl.core
    import jsl.recognizer
    for generic in ("sim", "recognizer", "core", "models", "assets"):
        out = subprocess.run([sys.executable, "-c", f"import {generic}"], capture_output=True,
                             cwd="/")
        assert out.returncode != 0, f"a top-level package {generic!r} is importable"
    assert Path(jsl.core.__file__).parent == ROOT / "core"
    assert Path(jsl.recognizer.__file__).parent == ROOT / "recognizer"


@pytest.mark.parametrize("code, heavy", [
    # commands that render nothing (train, evaluate, import, recognize) never load MuJoCo
    ("from jsl.cli import build_parser; build_parser(); import jsl.recognizer.experiment, "
     "jsl.recognizer.stream, jsl.core.readers", ("jsl.sim", "mujoco")),
    # the recognizer package loads its heavy parts on first use
    ("import jsl.recognizer", ("jsl.sim", "mujoco", "hmmlearn", "sklearn", "cv2")),
    ("import jsl.recognizer as r; r.SignRecognizer; r.load_model", ("jsl.sim", "mujoco")),
], ids=["cli", "recognizer", "recognizer-names"])
def test_imports_stay_light(code, heavy):
    probe = f"import sys; {code}; print(sorted(m for m in {heavy!r} if m in sys.modules))"
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True,
                         check=True)
    assert out.stdout.strip() == "[]"


def test_no_import_circle():
    """No module reaches itself through the project's imports (deferred ones included)."""
    names = {name for _, name, _, _ in MODULES}
    graph = {}
    for package, name, is_pkg, path in MODULES:
        deps = set()
        for imported in _imports(name, is_pkg, path):
            # "from pkg import mod" names the module pkg.mod when there is one
            while imported and imported not in names:
                imported = imported.rpartition(".")[0]
            if imported and imported != name and not name.startswith(imported + "."):
                deps.add(imported)
        graph[name] = deps
    state: dict[str, int] = {}
    path: list[str] = []

    def visit(node: str) -> None:
        state[node] = 1
        path.append(node)
        for dep in sorted(graph.get(node, ())):
            if state.get(dep) == 1:
                cycle = path[path.index(dep):] + [dep]
                raise AssertionError("import circle: " + " -> ".join(cycle))
            if dep not in state:
                visit(dep)
        path.pop()
        state[node] = 2

    for node in sorted(graph):
        if node not in state:
            visit(node)
