"""No import cycles among the modules of ``beclone/`` and ``agents/``, read from the source with ``ast``.

Two graphs are checked. The modules' import-time imports (top level, outside
``if TYPE_CHECKING:``) must have no cycle at all. With the imports inside
functions added (the lazy ones, made to keep heavy packages out of light
paths), there must be none either, but for one pattern: a package whose
functions load its own submodules on demand (``beclone.trained`` loading
``beclone.trained.policy``, which imports the package), which is the
package handing out its parts, not two modules leaning on each other.
"""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("beclone", "agents")


def _modules() -> dict[str, Path]:
    out = {}
    for pkg in PACKAGES:
        for f in (ROOT / pkg).rglob("*.py"):
            parts = list(f.relative_to(ROOT).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts = parts[:-1]
            out[".".join(parts)] = f
    return out


MODULES = _modules()


def _imports(name: str, path: Path) -> tuple[set[str], set[str]]:
    """``(import-time imports, imports inside functions)`` of one module, as module names of the project."""
    top: set[str] = set()
    lazy: set[str] = set()
    package = name.split(".") if path.name == "__init__.py" else name.split(".")[:-1]

    def targets(node: ast.AST) -> list[str]:
        if isinstance(node, ast.Import):
            return [a.name for a in node.names]
        assert isinstance(node, ast.ImportFrom)
        base = node.module or ""
        if node.level:
            base = ".".join(package[: len(package) - node.level + 1] + ([node.module] if node.module else []))
        # ``from pkg import sub`` imports the module pkg.sub when there is one
        return [f"{base}.{a.name}" if f"{base}.{a.name}" in MODULES else base for a in node.names]

    def walk(nodes, inside_function: bool) -> None:
        for node in nodes:
            if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
                continue
            if isinstance(node, (ast.Import, ast.ImportFrom)):
                (lazy if inside_function else top).update(t for t in targets(node) if t in MODULES and t != name)
            deeper = inside_function or isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda))
            walk(ast.iter_child_nodes(node), deeper)

    walk(ast.parse(path.read_text(), str(path)).body, False)
    return top, lazy


def _cycle(graph: dict[str, set[str]]) -> list[str] | None:
    done: set[str] = set()

    def visit(node: str, path: list[str]) -> list[str] | None:
        if node in path:
            return path[path.index(node) :] + [node]
        if node in done:
            return None
        for dep in sorted(graph[node]):
            found = visit(dep, path + [node])
            if found:
                return found
        done.add(node)
        return None

    for mod in sorted(graph):
        found = visit(mod, [])
        if found:
            return found
    return None


def _graphs() -> tuple[dict[str, set[str]], dict[str, set[str]]]:
    top, every = {}, {}
    for name, path in MODULES.items():
        t, lazy = _imports(name, path)
        top[name] = t
        # a package loading its own submodules on demand is not a cycle (see the module docstring)
        every[name] = t | {m for m in lazy if not (path.name == "__init__.py" and m.startswith(name + "."))}
    return top, every


def test_no_module_imports_itself_back():
    top, every = _graphs()
    assert len(top) > 100 and "beclone.env.vector" in top and "agents.search.playout" in top
    assert "beclone.match" in top["beclone.env.vector"]  # the graph sees the imports
    assert _cycle(top) is None, "import cycle at import time: " + " -> ".join(_cycle(top) or [])
    assert _cycle(every) is None, "import cycle (lazy imports included): " + " -> ".join(_cycle(every) or [])


def test_the_check_finds_a_cycle():
    assert _cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert _cycle({"a": {"b"}, "b": set()}) is None
