"""The README's Python examples run as written (from a temporary folder)."""

import re
from pathlib import Path

import pytest

README = Path(__file__).resolve().parents[1] / "README.md"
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
