"""Nothing outside ``beclone/engine/`` reads an engine object's private (underscore) attributes.

The rules live in the engine; everyone else asks its public API. This test
reads the source with ``ast``:

* the engine's private names are collected from the engine's own source: the
  underscored ``__slots__`` of its classes, the underscored attributes it
  assigns (``self._grid = ...``, ``g._rng = ...``), the underscored methods and
  class attributes of its classes, and its modules' underscored top-level names;
* every attribute access ``x._name`` outside the engine whose name is one of
  those is a violation, unless ``x`` is ``self``/``cls`` in a class that does not
  derive from an engine class (an object's own private state);
* so are ``from beclone.engine.<module> import _name`` and ``getattr(x, "_name")``.

No file outside the engine is excepted: the env's encoders, too, read the
board through the engine's legality API (``unit_options``, ``options_keys``).
"""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
ENGINE = ROOT / "beclone" / "engine"
SCANNED = ("beclone", "agents", "benchmarks", "tests")
# tests of the engine test its internals; they are the engine's own
NOT_SCANNED = ("beclone/engine", "tests/engine")


def _private(name: str) -> bool:
    return name.startswith("_") and not (name.startswith("__") and name.endswith("__"))


def engine_private_names() -> set[str]:
    names: set[str] = set()
    for path in ENGINE.glob("*.py"):
        tree = ast.parse(path.read_text(), str(path))
        for node in tree.body:
            if isinstance(node, (ast.FunctionDef, ast.ClassDef)) and _private(node.name):
                names.add(node.name)
            elif isinstance(node, ast.Assign):
                names.update(t.id for t in node.targets if isinstance(t, ast.Name) and _private(t.id))
        for node in ast.walk(tree):
            if isinstance(node, ast.ClassDef):
                for item in node.body:
                    if isinstance(item, (ast.FunctionDef, ast.AsyncFunctionDef)) and _private(item.name):
                        names.add(item.name)
                    elif isinstance(item, ast.Assign):
                        for t in item.targets:
                            if isinstance(t, ast.Name) and t.id == "__slots__":
                                names.update(
                                    e.value
                                    for e in ast.walk(item.value)
                                    if isinstance(e, ast.Constant) and isinstance(e.value, str) and _private(e.value)
                                )
                            elif isinstance(t, ast.Name) and _private(t.id):
                                names.add(t.id)
            elif isinstance(node, ast.Attribute) and isinstance(node.ctx, ast.Store) and _private(node.attr):
                names.add(node.attr)
    return names


ENGINE_CLASSES_MODULE = "beclone.engine"


def _engine_imports(tree: ast.Module) -> set[str]:
    """Names bound in the module to engine objects (``from beclone.engine... import X`` and ``import ... as``)."""
    bound = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith(ENGINE_CLASSES_MODULE):
            bound.update(a.asname or a.name for a in node.names)
        elif isinstance(node, ast.Import):
            for a in node.names:
                if a.name.startswith(ENGINE_CLASSES_MODULE):
                    bound.add(a.asname or a.name.split(".")[0])
    return bound


def violations(source: str, filename: str, private: set[str]) -> list[str]:
    """``file:line: what`` for every read of an engine private attribute in ``source``."""
    tree = ast.parse(source, filename)
    engine_names = _engine_imports(tree)
    out: list[str] = []

    def base_is_engine(base: ast.expr) -> bool:
        if isinstance(base, ast.Name):
            return base.id in engine_names
        if isinstance(base, ast.Attribute):
            return base_is_engine(base.value)
        return False

    def visit(node: ast.AST, engine_class: bool | None) -> None:
        if isinstance(node, ast.ClassDef):
            engine_class = any(base_is_engine(b) for b in node.bases)
        elif isinstance(node, ast.ImportFrom) and node.module and node.module.startswith(ENGINE_CLASSES_MODULE):
            for a in node.names:
                if _private(a.name):
                    out.append(f"{filename}:{node.lineno}: imports {node.module}.{a.name}")
        elif isinstance(node, ast.Attribute) and _private(node.attr) and node.attr in private:
            own = isinstance(node.value, ast.Name) and node.value.id in ("self", "cls") and engine_class is False
            if not own:
                out.append(f"{filename}:{node.lineno}: reads {ast.unparse(node)}")
        elif (
            isinstance(node, ast.Call)
            and isinstance(node.func, ast.Name)
            and node.func.id in ("getattr", "setattr", "hasattr")
            and len(node.args) >= 2
            and isinstance(node.args[1], ast.Constant)
            and isinstance(node.args[1].value, str)
            and node.args[1].value in private
        ):
            out.append(f"{filename}:{node.lineno}: {node.func.id}(..., {node.args[1].value!r})")
        for child in ast.iter_child_nodes(node):
            visit(child, engine_class)

    visit(tree, None)
    return out


def scanned_files() -> list[Path]:
    files = []
    for top in SCANNED:
        for path in sorted((ROOT / top).rglob("*.py")):
            rel = path.relative_to(ROOT).as_posix()
            if any(rel == n or rel.startswith(n + "/") for n in NOT_SCANNED):
                continue
            files.append(path)
    return files


def test_the_checker_knows_the_engine_internals():
    private = engine_private_names()
    assert {"_grid", "_nbrs", "_producing", "_reserved", "_x", "_id", "_type", "_res", "_gs", "_assign"} <= private
    assert len(private) > 40


def test_the_checker_finds_every_kind_of_private_read():
    bad = """
from beclone.engine.game import GameState, _canonical
from beclone.engine.view import View
from beclone.engine import legal

def f(gs, view, u):
    a = gs._grid[3]
    b = view._gs
    c = u._x + u._y
    d = getattr(u, "_hp")
    e = legal._no_neighbours
    return a, b, c, d, e

class Sub(View):
    def g(self):
        return self._gs
"""
    found = violations(bad, "bad.py", engine_private_names())
    assert len(found) == 8, found
    assert any("_canonical" in f for f in found) and any("self._gs" in f for f in found)
    clean = """
from beclone.policy import Policy

class Mine(Policy):
    def __init__(self):
        self._gs = None
        self._grid = []

    def act(self, view):
        rep = object()
        return self._grid, self._gs, getattr(rep, "_template", None)
"""
    assert violations(clean, "clean.py", engine_private_names()) == []


def test_nothing_outside_the_engine_reads_engine_private_attributes():
    private = engine_private_names()
    files = scanned_files()
    rels = {f.relative_to(ROOT).as_posix() for f in files}
    assert {"agents/abstraction.py", "beclone/match.py", "beclone/env/gridnet.py", "beclone/env/global_repr.py"} <= rels
    assert len(files) > 100
    found = []
    for path in files:
        rel = path.relative_to(ROOT).as_posix()
        found += violations(path.read_text(), rel, private)
    assert found == []
