"""MonteCarlo: candidates as the reference lists them, round-robin playouts, the best mean; built from the pieces."""

from agents.search.actions import PlayerActionGenerator
from agents.search.monte_carlo import MonteCarlo
from beclone.engine.maps import load_map
from beclone.engine.serialize import state_json
from beclone.engine.view import View
from beclone.match import Match, play_match
from beclone.policy import make_policy
from tests.agents.search.test_actions import CROWDED
from tests.agents.search.test_naive_mcts import snapshot
from tests.engine.pictures import game

MAP8 = "8x8/basesWorkers8x8.xml"


def test_registered_with_the_reference_defaults():
    p = make_policy("MonteCarlo")
    assert isinstance(p, MonteCarlo)
    assert (p.budget.seconds, p.budget.iterations, p.lookahead, p.max_actions) == (0.1, None, 100, 100)


def test_candidates_all_or_a_random_few():
    gs = game(CROWDED, res=(10, 10))
    every = {tuple(sorted(pa)) for pa in PlayerActionGenerator(gs, 0)}
    mc = MonteCarlo(time_budget=None, iterations=1, max_actions=None, seed=0)
    mc.reset(0, View(gs, 0))
    mc.budget.start()
    listed = mc.candidate_actions(gs, 0)
    assert {tuple(sorted(pa)) for pa in listed} == every and len(listed) == len(every)
    few = MonteCarlo(time_budget=None, iterations=1, max_actions=5, seed=0)
    few.reset(0, View(gs, 0))
    few.budget.start()
    picked = few.candidate_actions(gs, 0)
    assert len(picked) == 5 and all(tuple(sorted(pa)) in every for pa in picked)
    # up to twice max_actions combinations: all of them listed, then cut down at random
    cut = MonteCarlo(time_budget=None, iterations=1, max_actions=len(every) // 2 + 1, seed=0)
    cut.reset(0, View(gs, 0))
    cut.budget.start()
    kept = cut.candidate_actions(gs, 0)
    assert len(kept) == len(every) // 2 + 1 and all(tuple(sorted(pa)) in every for pa in kept)


def test_round_robin_and_best_mean():
    gs = load_map(MAP8).new_game(seed=0)
    mc = MonteCarlo(time_budget=None, iterations=12, max_actions=5, lookahead=50, seed=1)
    view = View(gs, 0)
    mc.reset(0, view)
    before = snapshot(gs)
    pa = mc.act(view)
    assert snapshot(gs) == before
    assert PlayerActionGenerator(gs, 0).size > 10  # so the candidates are 5 random ones
    assert len(mc.candidates) == 5 and mc.counts == [3, 3, 2, 2, 2]
    means = [v / c for v, c in zip(mc.values, mc.counts)]
    assert pa == mc.candidates[means.index(max(means))]
    assert mc.last.iterations == 12


def test_same_seed_same_game_and_beats_idle():
    def final(seed):
        mc = MonteCarlo(time_budget=None, iterations=6, lookahead=40, seed=seed)
        m = Match(MAP8, (mc, make_policy("Idle")), max_cycles=200)
        m.play()
        return state_json(m.gs)

    assert final(1) == final(1)
    assert len({final(1), final(2), final(3)}) > 1
    r = play_match(MAP8, MonteCarlo(time_budget=None, iterations=10, lookahead=30, seed=0), make_policy("Idle"), seed=0)
    assert (r.winner, r.reason) == (0, "elimination"), r
