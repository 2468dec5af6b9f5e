"""The Java engine's traces replay exactly on our engine (actions in, every state compared)."""

import pytest

from beclone.engine.maps import load_map
from beclone.engine.trace import replay
from tests.conftest import GOLDEN, GOLDEN_GAMES


@pytest.mark.parametrize("name", sorted(GOLDEN_GAMES))
def test_golden_trace_replays_identically(name):
    map_name, _, _, _, winner, final = GOLDEN_GAMES[name]
    gs = load_map(map_name).new_game()
    result = replay(GOLDEN / f"{name}.jsonl.gz", gs)
    assert result.identical, result.message
    assert result.cycles == final
    assert gs.time == final
    assert gs.winner() == winner
