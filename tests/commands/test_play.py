"""`beclone play`: one game from the command line, its printout, trace, GIF and errors."""

import json

import pytest

from beclone.cli import main
from beclone.commands.play import parse_bot_args, parse_value
from beclone.engine.maps import load_map
from beclone.engine.trace import replay

MAP8 = "8x8/basesWorkers8x8.xml"


def test_play_prints_winner_cycles_and_player_table(capsys):
    assert main(["play", MAP8, "--p0", "WorkerRush", "--p1", "LightRush"]) == 0
    out = capsys.readouterr().out
    assert "winner: player 0 (WorkerRush) at cycle 195 (elimination)" in out
    header = next(line for line in out.splitlines() if line.startswith("player"))
    for col in ("harvested", "returned", "produced", "lost", "killed", "invalid", "produced by type"):
        assert col in header
    assert "Worker 3" in out


def test_play_json_and_defaults_match_the_reference(capsys):
    assert main(["play", MAP8, "--p0", "LightRush", "--p1", "WorkerDefense", "--json"]) == 0
    r = json.loads(capsys.readouterr().out)
    assert (r["winner"], r["cycles"], r["reason"]) == (0, 659, "elimination")


def test_play_limits_and_bot_arguments(capsys):
    args = ["play", MAP8, "--p0", "RandomBiased", "--p0-arg", "seed=4", "--p1", "Idle", "--max-cycles", "40"]
    assert main(args + ["--json"]) == 0
    r = json.loads(capsys.readouterr().out)
    assert r["cycles"] <= 40 and r["players"][0]["name"] == "RandomBiased"
    assert main(["play", MAP8, "--p0", "WorkerRush", "--p0-arg", "pathfinding=bfs", "--p1", "Idle", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["winner"] == 0


def test_trace_replays_and_gif_is_written(tmp_path, capsys):
    trace, gif = tmp_path / "g.jsonl.gz", tmp_path / "g.gif"
    args = [
        "play",
        MAP8,
        "--p0",
        "WorkerRush",
        "--p1",
        "Random",
        "--seed",
        "3",
        "--trace",
        str(trace),
        "--gif",
        str(gif),
    ]
    assert main(args + ["--gif-every", "20"]) == 0
    out = capsys.readouterr().out
    assert "trace:" in out and "gif:" in out
    assert gif.read_bytes()[:6] in (b"GIF89a", b"GIF87a")
    res = replay(trace, load_map(MAP8).new_game(seed=3))
    assert res.identical, res.message


def test_ansi_shows_frames(capsys):
    assert (
        main(["play", MAP8, "--p0", "WorkerRush", "--p1", "Idle", "--ansi", "--delay", "0", "--max-cycles", "5"]) == 0
    )
    out = capsys.readouterr().out
    assert out.count("t=") >= 5 and "draw at cycle 5" in out


@pytest.mark.parametrize(
    "args,needle",
    [
        (["--p0", "NoSuchBot", "--p1", "Idle"], "unknown policy 'NoSuchBot'; known names:"),
        (["--p0", "WorkerRush", "--p1", "Idle", "--p0-arg", "oops"], "--p0-arg 'oops': expected KEY=VALUE"),
        (["--p0", "WorkerRush", "--p1", "Idle", "--p1-arg", "bogus=1"], "bad arguments"),
        (["--p0", "WorkerRush", "--p1", "Idle", "--max-cycles", "0"], "--max-cycles 0"),
        (["--p0", "agents.rush:Nope", "--p1", "Idle"], "has no attribute"),
    ],
)
def test_bad_input_exits_2_with_one_sentence(args, needle, capsys):
    assert main(["play", MAP8, *args]) == 2
    err = capsys.readouterr().err
    assert needle in err and "Traceback" not in err


def test_unknown_map_exits_2(capsys):
    assert main(["play", "nowhere/none.xml", "--p0", "Idle", "--p1", "Idle"]) == 2
    assert "none.xml" in capsys.readouterr().err


def test_a_crashing_bot_is_reported_as_a_fault(tmp_path, capsys):
    bot = tmp_path / "bad.py"
    bot.write_text(
        "class Bad:\n    def reset(self, player, view):\n        pass\n    def act(self, view):\n        return 1 / 0\n"
    )
    assert main(["play", MAP8, "--p0", f"{bot}:Bad", "--p1", "Idle"]) == 0
    out = capsys.readouterr().out
    assert "winner: player 1" in out and "(crash)" in out and "fault: player 0" in out and "ZeroDivisionError" in out


def test_value_parsing():
    assert parse_value("3") == 3 and parse_value("0.5") == 0.5 and parse_value("true") is True
    assert parse_value("none") is None and parse_value("bfs") == "bfs"
    assert parse_bot_args(["seed=1", "pathfinding=bfs"], "--p0-arg") == {"seed": 1, "pathfinding": "bfs"}
