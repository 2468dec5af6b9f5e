"""Random and RandomBiased: legal, reservation-consistent, seeded, and weighted as the reference."""

import pytest

from agents.random_ai import BIASED_WEIGHT, REGULAR_WEIGHT, RandomAI, RandomBiasedAI
from beclone.engine.actions import ATTACK, HARVEST, MOVE, NONE, RETURN, wait
from beclone.engine.maps import load_map
from beclone.engine.view import View
from beclone.match import play_match
from beclone.policy import make_policy
from tests.engine.pictures import game

MAP8 = "8x8/basesWorkers8x8.xml"


@pytest.mark.parametrize("cls", [RandomAI, RandomBiasedAI])
def test_every_action_is_legal_and_no_two_claim_one_cell(cls):
    gs = load_map("16x16/basesWorkers16x16.xml").new_game(seed=1)
    bots = [cls(seed=7), cls(seed=8)]
    views = [View(gs, p) for p in (0, 1)]
    for p in (0, 1):
        bots[p].reset(p, views[p])
    for _ in range(600):
        for p in (0, 1):
            acts = bots[p].act(views[p])
            cells = set(gs.reserved_cells())
            for uid, a in acts:
                u = gs.unit(uid)
                assert u.player == p and gs.is_idle(u) and gs.is_legal(u, a), (uid, a)
                cell, cost = gs.usage(u, a)
                if cell is not None:
                    assert cell not in cells
                    cells.add(cell)
            rep = gs.issue(p, acts)
            assert rep.illegal == 0 and rep.replaced == rep.duplicate == 0
        if gs.cycle():
            break


@pytest.mark.parametrize("name", ["Random", "RandomBiased"])
def test_same_seed_same_game_other_seed_other_game(name):
    a = play_match(MAP8, make_policy(name), make_policy(name), seed=3, max_cycles=800)
    b = play_match(MAP8, make_policy(name), make_policy(name), seed=3, max_cycles=800)
    assert a.to_dict() | {"players": None} == b.to_dict() | {"players": None}
    assert [p.produced_by_type for p in a.players] == [p.produced_by_type for p in b.players]
    others = {
        (r.winner, r.cycles, r.players[0].produced)
        for r in (play_match(MAP8, make_policy(name), make_policy(name), seed=s, max_cycles=800) for s in (4, 5, 6))
    }
    assert len(others | {(a.winner, a.cycles, a.players[0].produced)}) > 1


def test_biased_weights_five_to_one():
    # a worker next to a pile, no money: harvest weighs 5, each of three moves and the wait 1
    gs = game(
        """
        .  .  .
        $9 W0 .
        .  .  .
        """,
        res=(0, 0),
    )
    worker = gs.units[1]
    view = View(gs, 0)
    legal = view.legal_actions(worker)
    kinds = [a.type for a in legal]
    assert kinds.count(HARVEST) == 1 and kinds.count(MOVE) == 3 and kinds.count(NONE) == 1
    bot = RandomBiasedAI(seed=11)
    bot.reset(0, view)
    n = 6000
    counts = {}
    for _ in range(n):
        ((uid, a),) = bot.act(view)
        counts[a.type] = counts.get(a.type, 0) + 1
    total = BIASED_WEIGHT + 4 * REGULAR_WEIGHT
    assert counts[HARVEST] / n == pytest.approx(BIASED_WEIGHT / total, abs=0.03)
    assert counts[NONE] / n == pytest.approx(REGULAR_WEIGHT / total, abs=0.02)
    assert {ATTACK, RETURN}.isdisjoint(counts)


def test_uniform_random_draws_each_legal_action_about_equally():
    gs = game(
        """
        .  .  .
        $9 W0 .
        .  .  .
        """,
        res=(0, 0),
    )
    view = View(gs, 0)
    bot = RandomAI(seed=2)
    bot.reset(0, view)
    n = 5000
    seen = {}
    for _ in range(n):
        ((_, a),) = bot.act(view)
        seen[a] = seen.get(a, 0) + 1
    assert set(seen) == set(view.legal_actions(gs.units[1]))
    for c in seen.values():
        assert c / n == pytest.approx(1 / len(seen), abs=0.03)


def test_random_players_return_nothing_when_nothing_is_idle():
    gs = load_map(MAP8).new_game()
    for p in (0, 1):
        gs.issue(p, [(u.id, wait(5)) for u in gs.units if u.player == p])
    for cls in (RandomAI, RandomBiasedAI):
        bot = cls(seed=0)
        view = View(gs, 0)
        bot.reset(0, view)
        state = bot.rng.getstate()
        assert bot.act(view) == [] and bot.rng.getstate() == state


def test_worker_rush_beats_random_biased():
    for seed in range(4):
        r = play_match(MAP8, make_policy("WorkerRush"), make_policy("RandomBiased"), seed=seed)
        assert r.winner == 0 and r.reason == "elimination"


def test_random_biased_beats_random_mostly():
    wins = sum(
        play_match(MAP8, make_policy("RandomBiased"), make_policy("Random"), seed=s, max_cycles=3000).winner == 0
        for s in range(6)
    )
    assert wins >= 4


@pytest.mark.parametrize("name", ["Random", "RandomBiased"])
def test_skipping_idle_free_cycles_keeps_random_games_identical(name):
    states = []
    full = play_match(MAP8, make_policy(name), make_policy("WorkerRush"), seed=5, on_cycle=lambda gs: states.append(1))
    fast = play_match(MAP8, make_policy(name), make_policy("WorkerRush"), seed=5)
    assert (fast.winner, fast.cycles) == (full.winner, full.cycles)
    assert [p.produced_by_type for p in fast.players] == [p.produced_by_type for p in full.players]
    assert [(p.harvested, p.lost, p.killed) for p in fast.players] == [
        (p.harvested, p.lost, p.killed) for p in full.players
    ]
