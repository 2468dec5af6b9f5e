"""The Java harness plays the reference engine's games exactly as the golden traces recorded them."""

import gzip
import json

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
