import pytest

from agents.competition_expert import CompetitionExpert
from beclone.engine.view import View
from beclone.match import Match, play_match
from beclone.policy import PolicyError, make_policy

MAPS = {
    "8x8/basesWorkers8x8A.xml": False,
    "8x8/FourBasesWorkers8x8.xml": False,
    "NoWhereToRun9x8.xml": True,
}


@pytest.mark.parametrize("path", sorted(MAPS))
def test_reads_the_plan_from_the_map(path):
    m = Match(path, (make_policy("CompetitionExpert"), make_policy("Idle")), max_cycles=10)
    assert m.policies[0].walled is MAPS[path]


@pytest.mark.parametrize("path", sorted(MAPS))
def test_plays_legal_games_and_beats_idle(path):
    for seat in (0, 1):
        players = [make_policy("CompetitionExpert"), make_policy("Idle")]
        if seat:
            players.reverse()
        result = play_match(path, *players, max_cycles=2000, seed=1)
        assert result.winner == seat and result.reason == "elimination", (path, seat, result)
        me = result.players[seat]
        assert me.illegal == 0 and me.invalid == 0 and result.fault_player == -1


@pytest.mark.parametrize("seat", [0, 1])
def test_beats_worker_rush(seat):
    players = [make_policy("CompetitionExpert"), make_policy("WorkerRush")]
    if seat:
        players.reverse()
    result = play_match("8x8/basesWorkers8x8A.xml", *players, max_cycles=1500, seed=0)
    assert result.winner == seat and result.reason == "elimination"


def test_deterministic_for_a_seed():
    def game():
        return play_match(
            "8x8/FourBasesWorkers8x8.xml",
            make_policy("CompetitionExpert"),
            make_policy("RandomBiased"),
            max_cycles=600,
            seed=5,
        ).digest

    assert game() == game()


def test_walled_plan_trains_ranged_units_and_digs():
    # on NoWhereToRun9x8 the resource wall cuts the bases apart: barracks, ranged units, and the wall thins
    m = Match("NoWhereToRun9x8.xml", (make_policy("CompetitionExpert"), make_policy("Idle")), max_cycles=1200)
    wall0 = sum(u.resources for u in View(m.gs, 0).units if u.type.is_resource)
    while not m.over and m.gs.time < 600:
        m.cycle_step()
    view = View(m.gs, 0)
    names = [u.type.name for u in view.my_units()]
    assert "Barracks" in names and "Ranged" in names
    assert sum(u.resources for u in view.units if u.type.is_resource) < wall0


def test_arguments_are_checked():
    with pytest.raises(PolicyError, match="argument wave"):
        CompetitionExpert(wave=-1)
    with pytest.raises(PolicyError, match="argument troop"):
        CompetitionExpert(troop="Archer")
    assert make_policy("CompetitionExpert", harvesters=3).harvesters == 3
