import pytest

from agents.swarm import WorkerSwarm
from beclone.match import play_match
from beclone.policy import PolicyError, make_policy

MAP = "8x8/basesWorkers8x8.xml"


@pytest.mark.parametrize("opponent", ["Idle", "Random", "WorkerRush", "WorkerDefense", "LightRush"])
@pytest.mark.parametrize("seat", [0, 1])
def test_beats_the_league_pool_from_both_seats(opponent, seat):
    players = [make_policy("WorkerSwarm"), make_policy(opponent)]
    if seat:
        players.reverse()
    result = play_match(MAP, *players, max_cycles=2000, seed=3)
    assert result.winner == seat and result.reason == "elimination"


def test_waves_wait_for_the_army():
    # with an army that never reaches the wave size, nobody leaves home and Idle survives
    result = play_match(MAP, WorkerSwarm(wave=99, guard=0), make_policy("Idle"), max_cycles=600)
    assert result.winner == -1
    assert result.players[0].produced > 3


def test_arguments_are_checked():
    with pytest.raises(PolicyError, match="argument wave"):
        WorkerSwarm(wave=-1)
    assert make_policy("WorkerSwarm", harvesters=2).harvesters == 2
