"""benchmarks/engine_history.py: commits' engine benchmark side by side (tiny budgets: one short game)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from benchmarks import engine_history

ROOT = Path(__file__).resolve().parents[2]
MAP = "8x8/basesWorkers8x8.xml"

pytestmark = pytest.mark.skipif(
    subprocess.run(["git", "rev-parse", "HEAD"], cwd=ROOT, capture_output=True).returncode != 0,
    reason="needs the git checkout (the script exports commits with git archive)",
)


def _rows(out: str) -> list[list[str]]:
    return [line.split() for line in out.splitlines() if line.startswith(MAP)]


@pytest.mark.parametrize("extra", [[], ["--same-process"]])
def test_the_same_commit_twice_plays_the_same_games(capsys, extra):
    assert engine_history.main(["HEAD", "HEAD", "--games", "1", "--rounds", "2", "--maps", MAP, *extra]) == 0
    out = capsys.readouterr().out
    assert out.startswith("$ python benchmarks/engine_history.py HEAD HEAD")
    assert "load average" in out.splitlines()[2]
    rows = _rows(out)
    assert [r[1] for r in rows] == ["HEAD", "HEAD"]
    assert all(r[3] == "2" for r in rows)  # games: one per round
    assert all(float(r[4]) > 0 for r in rows)  # cycles per CPU second
    assert rows[0][8] == "1.000"  # the first commit against itself, round by round
    assert rows[0][9] == rows[1][9]  # the outcome digests
    assert [r[10] for r in rows] == ["yes", "yes"]


def test_chunks_split_a_round_and_every_tree_plays_the_same_parts(capsys):
    args = ["HEAD", "HEAD", "--games", "2", "--chunks", "2", "--rounds", "1", "--maps", MAP, "--same-process"]
    assert engine_history.main(args) == 0
    rows = _rows(capsys.readouterr().out)
    assert [r[3] for r in rows] == ["2", "2"]
    assert rows[0][9] == rows[1][9]


def test_a_play_in_process_uses_the_exported_tree_and_leaves_this_process_as_it_was(tmp_path):
    import beclone.engine.game

    sha, folder = engine_history.export("HEAD", tmp_path)
    assert len(sha) == 40 and (folder / "benchmarks" / "engine.py").is_file()
    mine = sys.modules["beclone.engine.game"]
    play = engine_history.load_in_process(folder)
    assert sys.modules["beclone.engine.game"] is mine
    here = play(MAP, 1, 0)
    assert sys.modules["beclone.engine.game"] is mine is beclone.engine.game
    assert here["games"] == 1 and here["cycles"] > 0
    apart = engine_history.measure(folder, MAP, 1, 0)  # the same tree in a fresh process
    assert (apart["cycles"], apart["digest"]) == (here["cycles"], here["digest"])


def test_an_unknown_commit_is_one_clear_error(tmp_path):
    with pytest.raises(SystemExit, match="no-such-commit: not a commit"):
        engine_history.export("no-such-commit", tmp_path)


def test_chunks_must_divide_the_games(capsys):
    with pytest.raises(SystemExit) as e:
        engine_history.main(["HEAD", "--games", "3", "--chunks", "2", "--same-process"])
    assert e.value.code == 2
    assert "--chunks must be a positive divisor of --games (3)" in capsys.readouterr().err


@pytest.mark.parametrize("extra", [[], ["--same-process"]])
def test_bot_games_of_the_same_commit_twice_are_the_same_games(capsys, extra):
    pairing = f"{MAP}:WorkerRush:WorkerDefense:400"
    assert engine_history.main(["HEAD", "HEAD", "--games", "1", "--rounds", "1", "--bots", pairing, *extra]) == 0
    rows = [line.split() for line in capsys.readouterr().out.splitlines() if line.startswith("bots:")]
    assert [r[0] for r in rows] == [f"bots:{pairing}"] * 2
    assert all(float(r[4]) > 0 for r in rows)
    assert rows[0][9] == rows[1][9] and [r[10] for r in rows] == ["yes", "yes"]


def test_a_bot_pairing_is_map_bot_bot_and_an_optional_limit():
    assert engine_history.bots_workload(f"{MAP}:WorkerRush:LightRush") == f"bots:{MAP}:WorkerRush:LightRush:3000"
    with pytest.raises(SystemExit, match="expected MAP:BOT:BOT or MAP:BOT:BOT:LIMIT"):
        engine_history.bots_workload(f"{MAP}:WorkerRush")
