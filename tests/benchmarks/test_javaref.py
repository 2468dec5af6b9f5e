"""The Java harness plays the reference engine's games exactly as the golden traces recorded them."""

import gzip
import json
import subprocess

import pytest

from tests.conftest import GOLDEN


def test_game_runner_writes_the_golden_trace(java, tmp_path):
    out = tmp_path / "wr.jsonl"
    games, summary = java.run_games(
        "maps/8x8/basesWorkers8x8.xml", "ai.abstraction.WorkerRush", "ai.abstraction.WorkerRush", trace=out
    )
    assert [(g["winner"], g["cycles"]) for g in games] == [(0, 1365)]
    assert summary["games"] == 1 and summary["cycles"] == 1365 and summary["ns"] > 0
    with gzip.open(GOLDEN / "WR_vs_WR_8x8.jsonl.gz", "rt") as fh:
        gold = [json.loads(line) for line in fh]
    mine = [json.loads(line) for line in out.read_text().splitlines()]
    assert mine == gold


def test_the_harnesses_share_their_options_and_server_loop(java):
    # one "--key value" reader (Harness.options): an unknown option stops the harness, naming it
    for main in ("GameRunner", "SocketGame", "SocketServer"):
        harness = ("GameRunner", "SocketGame", "SocketServer")
        proc = subprocess.run(
            java.java_command(main, "--nope", "1", harness=harness), capture_output=True, text=True, timeout=120
        )
        assert proc.returncode != 0 and "unknown option --nope" in proc.stderr, main
    # one server loop (Harness.serve): a game, then an unknown command and a bad one answered as errors
    with java.JavaSession(harness="Bench") as bench:
        answer = bench.request(
            "games",
            "maps/8x8/basesWorkers8x8.xml",
            "ai.abstraction.WorkerRush",
            "ai.abstraction.LightRush",
            1,
            300,
            2,
            1,
        )
        assert answer["games"] == 1 and len(answer["results"]) == 1
        with pytest.raises(RuntimeError, match="unknown command nonsense"):
            bench.request("nonsense")
        with pytest.raises(RuntimeError, match="ArrayIndexOutOfBounds"):
            bench.request("games", "maps/8x8/basesWorkers8x8.xml")
        assert bench.request("games", "maps/8x8/basesWorkers8x8.xml", "ai.PassiveAI", "ai.PassiveAI", 1, 5, 2, 1)[
            "results"
        ] == [[-1, 5]]
