"""``GameState.issue`` against the reference itself: games of a player that gives busy units actions,
gives one unit two actions in one player action and gives illegal actions (``benchmarks/java/ChaosAI.java``),
recorded on the Java engine, replay state for state on ours."""

import subprocess

import pytest

from beclone.engine.maps import load_map
from beclone.engine.trace import replay

GAMES = [  # map, ChaosAI seed, conflict policy (1 cancel-both, 3 alternating), opponent
    ("8x8/melee8x8Mixed4.xml", 1, 1, "ChaosAI"),
    ("8x8/basesWorkersBarracks8x8.xml", 2, 1, "ChaosAI"),
    ("8x8/melee8x8Mixed4.xml", 3, 3, "ChaosAI"),
    ("NoWhereToRun9x8.xml", 4, 1, "ai.abstraction.WorkerRush"),
]
POLICY = {1: "cancel-both", 3: "alternating"}


@pytest.mark.parametrize("map_name,seed,conflict,opponent", GAMES)
def test_java_games_with_busy_and_repeated_orders_replay_identically(
    java, tmp_path, map_name, seed, conflict, opponent
):
    trace = tmp_path / "chaos.jsonl"
    cmd = java.java_command(
        "GameRunner",
        *("--map", f"maps/{map_name}", "--ai0", "ChaosAI", "--ai1", opponent),
        *("--max-cycles", "400", "--conflict", str(conflict), "--trace", str(trace)),
        harness=("GameRunner", "ChaosAI"),
        jvm=(f"-Dbeclone.chaos.seed={seed}",),
    )
    subprocess.run(cmd, check=True, capture_output=True, text=True, cwd=java.ROOT, timeout=120)
    gs = load_map(map_name).new_game(conflict_policy=POLICY[conflict])
    result = replay(trace, gs)
    assert result.identical, result.message
    chaos = gs.stats[0]
    assert chaos.replaced > 20 and chaos.duplicate > 10 and chaos.illegal > 10 and chaos.cancelled > 0
    # the refusing rule is not Java's: the same actions give another game
    strict = replay(trace, load_map(map_name).new_game(conflict_policy=POLICY[conflict], busy_units="refuse"))
    assert not strict.identical
