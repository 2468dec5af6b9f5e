"""The Java engine's traces replay exactly on our engine (actions in, every state compared).

The competition bots' games (CoacAI, Mayari) are not all repeatable in Java,
because the bots draw from unseeded generators, but the engine is: the
recorded actions replayed here must give every recorded state. Their unit IDs
have gaps (Mayari's look-ahead advances Java's global ID counter), so units are
paired by creation, and Mayari sometimes gives one unit two actions in one
player action, which the engine must resolve as Java does (the later replaces
the earlier, after the conflict checks).
"""

import gzip
import json

import pytest

from beclone.engine.maps import load_map
from beclone.engine.trace import replay
from tests.conftest import GOLDEN, GOLDEN_GAMES

# competition games: trace -> (map, winner, final cycle)
COMPETITION_GAMES = {
    "CoacAI_vs_WR_8x8": ("8x8/basesWorkers8x8.xml", 0, 846),
    "Mayari_vs_WR_8x8": ("8x8/basesWorkers8x8.xml", 1, 440),
    "Mayari_vs_LD_NoWhereToRun9x8": ("NoWhereToRun9x8.xml", 0, 795),
    "CoacAI_vs_HR_16x16": ("16x16/basesWorkers16x16.xml", 0, 1130),
    "Mayari_vs_RR_10x10": ("10x10/basesWorkers10x10.xml", 0, 555),
    "Mayari_vs_CoacAI_12x12": ("12x12/basesWorkers12x12.xml", 1, 1266),
    "CoacAI_vs_Mayari_10x10": ("10x10/basesWorkers10x10.xml", 0, 1100),
}


def _records(name: str) -> list[dict]:
    with gzip.open(GOLDEN / f"{name}.jsonl.gz", "rt") as fh:
        return [json.loads(line) for line in fh]


def _two_action_cycles(name: str) -> list[tuple[int, int, int]]:
    """(time, player, unit ID) of every player action that lists one unit more than once."""
    out = []
    for rec in _records(name):
        if "issue_player" in rec:
            ids = [uid for uid, _ in rec["actions"]]
            out += sorted({(rec["t"], rec["issue_player"], uid) for uid in ids if ids.count(uid) > 1})
    return out


@pytest.mark.parametrize("name", sorted(GOLDEN_GAMES))
def test_golden_trace_replays_identically(name):
    map_name, _, _, _, winner, final = GOLDEN_GAMES[name]
    gs = load_map(map_name).new_game()
    result = replay(GOLDEN / f"{name}.jsonl.gz", gs)
    assert result.identical, result.message
    assert result.cycles == final
    assert gs.time == final
    assert gs.winner() == winner
    assert result.renumbered == 0  # the classic bots never clone states: IDs without gaps


@pytest.mark.parametrize("name", sorted(COMPETITION_GAMES))
def test_competition_trace_replays_identically(name):
    map_name, winner, final = COMPETITION_GAMES[name]
    gs = load_map(map_name).new_game()
    result = replay(GOLDEN / f"{name}.jsonl.gz", gs)
    assert result.identical, result.message
    assert (result.cycles, gs.time, gs.winner()) == (final, final, winner)
    assert sum(s.invalid for s in gs.stats) == 0


def test_mayari_vs_workerrush_has_id_gaps_and_replays_deterministically():
    """Deterministic in Java (3 of 3 reruns identical); its produced units' IDs have gaps."""
    gs = load_map("8x8/basesWorkers8x8.xml").new_game()
    result = replay(GOLDEN / "Mayari_vs_WR_8x8.jsonl.gz", gs)
    assert result.identical, result.message
    assert result.renumbered > 0
    gaps = sorted(t for t, e in result.ids.items() if t != e)
    assert all(t > e for t, e in result.ids.items() if t != e)  # Java's counter ran ahead
    assert gaps[0] > max(u.id for u in load_map("8x8/basesWorkers8x8.xml").units)
    # Mayari gives no unit two actions in this game: those cycles are in the NoWhereToRun game below
    assert _two_action_cycles("Mayari_vs_WR_8x8") == []


def test_mayari_two_actions_for_one_unit_replay_as_in_java():
    name = "Mayari_vs_LD_NoWhereToRun9x8"
    twice = _two_action_cycles(name)
    assert len(twice) >= 20 and {p for _, p, _ in twice} == {0}  # Mayari is player 0
    gs = load_map("NoWhereToRun9x8.xml").new_game()
    result = replay(GOLDEN / f"{name}.jsonl.gz", gs)
    assert result.identical, result.message
    assert gs.stats[0].duplicate == len(twice) and gs.stats[1].duplicate == 0
    # refusing the second action (the engine's former rule) leaves the Java game at the first such cycle
    strict = load_map("NoWhereToRun9x8.xml").new_game(busy_units="refuse")
    diverged = replay(GOLDEN / f"{name}.jsonl.gz", strict)
    assert not diverged.identical and diverged.time == twice[0][0] + 1
