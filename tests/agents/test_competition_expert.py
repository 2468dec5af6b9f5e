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


def _open_sides(view, x, y):
    """Neighbours of (x, y) inside the map with no wall, building or resource pile on them."""
    n = 0
    for nx, ny in ((x, y - 1), (x + 1, y), (x, y + 1), (x - 1, y)):
        if 0 <= nx < view.width and 0 <= ny < view.height and not view.is_wall(nx, ny):
            o = view.unit_at(nx, ny)
            n += o is None or o.type.can_move
    return n


def test_walled_barracks_stands_with_four_open_sides():
    # behind the wall the barracks goes where nothing can seal it (not a corner, not against the base)
    m = Match("NoWhereToRun9x8.xml", (make_policy("Idle"), make_policy("CompetitionExpert")), max_cycles=600)
    while not m.over and not any(u.type.name == "Barracks" for u in View(m.gs, 1).my_units()):
        m.cycle_step()
    view = View(m.gs, 1)
    (barracks,) = [u for u in view.my_units() if u.type.name == "Barracks"]
    assert _open_sides(view, barracks.x, barracks.y) == 4


def test_many_bases_build_a_reachable_barracks_in_a_worker_war():
    # FourBasesWorkers8x8 is crowded: the enemy's workers stand within reach of our bases from the
    # start, yet with money to spare a barracks is built (on a site a worker can walk to, with room)
    m = Match("8x8/FourBasesWorkers8x8.xml", (make_policy("CompetitionExpert"), make_policy("Idle")), max_cycles=500)
    while not m.over and m.gs.time < 400:
        m.cycle_step()
    view = View(m.gs, 0)
    barracks = [u for u in view.my_units() if u.type.name == "Barracks"]
    assert barracks and all(_open_sides(view, b.x, b.y) >= 1 for b in barracks)


def test_trains_nothing_into_a_dead_end():
    # a barracks in the corner next to a pile: its one free neighbour leads nowhere once a unit stands there
    from beclone.engine.game import GameState
    from beclone.engine.state import Unit
    from beclone.engine.units import unit_type_table

    utt = unit_type_table(2)
    units = [
        Unit(1, utt["Barracks"], 0, 0, 0, 4, 0),
        Unit(2, utt["Resource"], -1, 2, 0, 1, 10),
        Unit(3, utt["Resource"], -1, 1, 1, 1, 10),
        Unit(4, utt["Base"], 0, 0, 2, 10, 0),
        Unit(5, utt["Worker"], 0, 0, 3, 1, 0),
        Unit(6, utt["Base"], 1, 7, 7, 10, 0),
    ]
    gs = GameState(8, 8, bytes(64), [20, 0], units, utt)
    bot = CompetitionExpert()
    bot.reset(0, View(gs, 0))
    trained = [a for _, a in bot.act(View(gs, 0)) if a.unit_type == "Ranged"]
    assert trained == []  # (1, 0) is free, but its only other neighbours are a pile and a wall
    gs2 = GameState(8, 8, bytes(64), [20, 0], [u for u in units if u.id != 2], utt)
    bot.reset(0, View(gs2, 0))
    assert [a for _, a in bot.act(View(gs2, 0)) if a.unit_type == "Ranged"]


@pytest.mark.parametrize(
    "path,opponent,seat",
    [
        ("8x8/basesWorkers8x8A.xml", "Mayari", 1),
        ("8x8/basesWorkers8x8A.xml", "CoacAI", 1),
        ("8x8/FourBasesWorkers8x8.xml", "CoacAI", 0),
        ("NoWhereToRun9x8.xml", "Mayari", 1),
    ],
)
def test_beats_the_competition_winners(path, opponent, seat):
    # the seats these bots used to win from (one seed each; the tournament plays ten per seat);
    # on basesWorkers8x8A from seat 1 the game against Mayari is won by saving the troops' money
    players = [make_policy("CompetitionExpert"), make_policy(opponent)]
    if seat:
        players.reverse()
    result = play_match(path, *players, max_cycles=3000, seed=0)
    assert result.winner == seat and result.reason == "elimination", result


def test_arguments_are_checked():
    with pytest.raises(PolicyError, match="argument wave"):
        CompetitionExpert(wave=-1)
    with pytest.raises(PolicyError, match="argument save"):
        CompetitionExpert(save=-2)
    with pytest.raises(PolicyError, match="argument wall_room"):
        CompetitionExpert(wall_room="4")
    with pytest.raises(PolicyError, match="argument troop"):
        CompetitionExpert(troop="Archer")
    assert make_policy("CompetitionExpert", harvesters=3).harvesters == 3
