"""The README's Python examples run as written (from a temporary folder); its tour names every module where it is."""

import ast
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
BLOCKS = re.findall(r"```python\n(.*?)```", README.read_text(), re.S)


def test_the_readme_has_python_examples():
    assert len(BLOCKS) >= 3


@pytest.mark.parametrize("index", range(len(BLOCKS)))
def test_readme_python_example_runs(index, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code = BLOCKS[index]
    namespace: dict = {"__name__": "readme_example"}
    exec(compile(code, f"README.md python block {index}", "exec"), namespace)
    if "MyBot" in namespace:  # the bot example: it must play a game as a policy
        from beclone.match import play_match
        from beclone.policy import make_policy

        result = play_match("8x8/basesWorkers8x8.xml", namespace["MyBot"](), make_policy("WorkerRush"))
        assert result.reason in ("elimination", "time_limit")


def _tour() -> set[str]:
    """The paths the README's tour names: its tree of folders, each line's files in the folder it stands in."""
    text = README.read_text()
    block = re.search(r"## A tour\n\n```\n(.*?)```", text, re.S).group(1)
    named: set[str] = set()
    folders: list[str] = []  # the folder of each indentation level
    for line in block.splitlines():
        if not line.strip():
            continue
        indent = len(line) - len(line.lstrip())
        words = line.split()
        level = indent // 2
        structural = indent % 2 == 0 and level <= len(folders) and words[0].endswith(("/", ".py"))
        if structural:
            folders = folders[:level] + ([words[0]] if words[0].endswith("/") else [])
            if words[0].endswith(".py"):
                named.add("".join(folders) + words[0])
            words = words[1:]
        here = "".join(folders)
        named.add(here.rstrip("/"))
        # every other file or folder the line names lies in the folder the line stands in
        # (``file.py:Class``, a spec's form, names no file)
        for name in re.findall(r"(?<![\w./])((?:\w+/)*\w+\.(?:py|java)|\w+/)(?=[\s,);:]|$)(?!:\w)", " ".join(words)):
            named.add((here + name).rstrip("/"))
    return named


def test_the_tour_names_every_module_where_it_is():
    named = _tour()
    assert {"beclone/engine/game.py", "beclone/env/vector.py", "agents/search", "beclone/config.py"} <= named
    missing = sorted(n for n in named if not (ROOT / n).exists())
    assert not missing, f"the README's tour names what is not there: {missing}"
    modules = {
        str(p.relative_to(ROOT))
        for pkg in ("beclone", "agents")
        for p in (ROOT / pkg).rglob("*.py")
        if p.name not in ("__init__.py", "__main__.py") and "search" not in p.parts
    }
    packages = {
        str(p.parent.relative_to(ROOT)) for pkg in ("beclone", "agents") for p in (ROOT / pkg).rglob("__init__.py")
    }
    # the tour names commands/ as "one module per `beclone` subcommand"; a bot's module may be named
    # by the agents package's own table instead (``agents.<module>:Class``)
    table = ast.get_docstring(ast.parse((ROOT / "agents" / "__init__.py").read_text())) or ""
    in_table = {f"agents/{m}.py" for m in re.findall(r"agents\.(\w+)[:`]", table)}
    unnamed = sorted(m for m in (modules | packages) - named - in_table if not m.startswith("beclone/commands/"))
    assert not unnamed, f"the README's tour does not name {unnamed}"
