"""NaiveMCTS: microRTS's defaults, a sound tree, deterministic with an iteration budget, the real game untouched."""

import gc
import time

import pytest

from agents.search.evaluation import SimpleSqrtEvaluationFunction3
from agents.search.naive_mcts import NaiveMCTS, Node
from agents.search.playout import RandomBiasedPlayout
from beclone.engine.maps import load_map
from beclone.engine.serialize import state_json
from beclone.engine.view import View
from beclone.match import Match, play_match
from beclone.policy import make_policy
from tests.engine.pictures import game

MAP8 = "8x8/basesWorkers8x8.xml"


def snapshot(gs):
    """Everything a search could have changed in a game."""
    return (
        state_json(gs),
        gs.time,
        gs.next_id,
        gs.rng.getstate(),
        [vars(s).copy() for s in gs.stats],
        sorted(gs.reserved_cells()),
        [gs.reserved_money(p) for p in (0, 1)],
        gs.unit_counts(),
    )


def play_until(policies, cycles, seed=0, map_name=MAP8, partial=False):
    m = Match(map_name, policies, seed=seed, max_cycles=cycles, partial=partial)
    m.play()
    return m


def test_registered_with_the_reference_defaults():
    p = make_policy("NaiveMCTS")
    assert isinstance(p, NaiveMCTS) and p.name == "NaiveMCTS"
    assert (p.budget.seconds, p.budget.iterations) == (0.1, None)
    assert (p.lookahead, p.max_depth) == (100, 10)
    assert (p.epsilon_l, p.epsilon_g, p.epsilon_0) == (0.3, 0.0, 0.4)
    assert isinstance(p.playout, RandomBiasedPlayout)
    assert isinstance(p.evaluation, SimpleSqrtEvaluationFunction3)
    assert p.force_exploration and p.acts_only_when_idle


def test_a_decision_leaves_the_real_game_untouched():
    # unit-type table 3 draws damage from the game's generator: the playouts draw from copies of it
    m = Match(MAP8, (make_policy("RandomBiased"), make_policy("RandomBiased")), utt=3, seed=4, max_cycles=2000)
    while m.gs.time < 150 and not m.cycle_step():
        pass
    gs = m.gs
    mcts = NaiveMCTS(time_budget=None, iterations=40, seed=1)
    view = View(gs, 0)
    mcts.reset(0, view)
    while not gs.idle_units(0):
        m.cycle_step()
    before = snapshot(gs)
    pa = mcts.act(view)
    assert snapshot(gs) == before
    assert pa and mcts.last.iterations == 40
    idle = {u.id for u in gs.idle_units(0)}
    assert {uid for uid, _ in pa} == idle
    for uid, a in pa:
        assert gs.is_legal(gs.unit(uid), a)
    rep = gs.issue(0, pa)
    assert rep.invalid == 0


def test_the_tree_adds_up():
    gs = load_map(MAP8).new_game(seed=0)
    mcts = NaiveMCTS(time_budget=None, iterations=60, seed=3)
    mcts.reset(0, View(gs, 0))
    pa = mcts.act(View(gs, 0))
    root = mcts.tree
    assert root.count == 60 and root.player == 0 and root.maximizing
    assert sum(c.count for c in root.children) == 60
    assert root.total == pytest.approx(sum(c.total for c in root.children))
    for visits in root.visits:  # every iteration tried one action of every unit
        assert sum(visits) == 60
    # at cycle 0 both players are idle: after player 0's action, player 1 moves at the same cycle
    assert all(c.player == 1 and not c.maximizing and c.gs.time == 0 for c in root.children)
    assert pa == NaiveMCTS.best(root) == max(root.children, key=lambda c: c.count).pa

    def walk(node: Node):
        yield node
        for c in node.children:
            yield from walk(c)

    nodes = list(walk(root))
    assert max(n.depth for n in nodes) <= mcts.max_depth
    assert len({n.gs.time for n in nodes}) > 1
    assert len(nodes) == 1 + sum(len(n.children) for n in nodes)


def test_same_seed_same_game_other_seed_other_game():
    def final_state(seed):
        m = play_until((NaiveMCTS(time_budget=None, iterations=5, lookahead=40, seed=seed), make_policy("Idle")), 250)
        return state_json(m.gs)

    a = final_state(1)
    assert final_state(1) == a
    assert final_state(2) != a or final_state(3) != a


@pytest.mark.parametrize(("opponent", "seed"), [("Idle", 2), ("Random", 0)])
def test_beats_idle_and_random_on_8x8_with_a_small_budget(opponent, seed):
    mcts = NaiveMCTS(time_budget=None, iterations=10, lookahead=30, seed=seed)
    r = play_match(MAP8, mcts, make_policy(opponent), max_cycles=3000, seed=seed)
    assert (r.winner, r.reason) == (0, "elimination"), r


@pytest.mark.slow
@pytest.mark.parametrize("opponent", ["Idle", "Random"])
def test_beats_idle_and_random_on_8x8_over_seeds(opponent):
    results = [
        play_match(
            MAP8, NaiveMCTS(time_budget=None, iterations=10, lookahead=30, seed=s), make_policy(opponent), seed=s
        )
        for s in range(6)
    ]
    assert all((r.winner, r.reason) == (0, "elimination") for r in results), results


def timed(policy):
    """Wrap the policy's act to record each decision's (CPU seconds of this thread, wall seconds)."""
    spent = []
    act = policy.act

    def act_timed(view):
        c0, w0 = time.thread_time(), time.perf_counter()
        out = act(view)
        spent.append((time.thread_time() - c0, time.perf_counter() - w0))
        return out

    policy.act = act_timed
    return spent


def test_time_budget_is_respected():
    budget = 0.04
    mcts = NaiveMCTS(time_budget=budget, seed=1)
    spent = timed(mcts)
    # the heap of a long test session makes a full garbage collection take longer than the budget; the search
    # does not control when one happens, so none happens while it is timed
    gc.collect()
    gc.disable()
    try:
        r = play_until((mcts, make_policy("RandomBiased")), 120, seed=0).result()
    finally:
        gc.enable()
    assert r.fault == "" and r.cycles == 120
    searched = [s for s in spent if s[1] > 0.001]
    assert len(searched) == mcts.total.decisions > 3
    assert mcts.total.iterations > mcts.total.decisions  # it used the budget, not one iteration each time
    # The budget is wall-clock time; a loaded machine may stop the process for a while, which the thread's CPU
    # time does not count: so the CPU time of the decisions is within the budget (and a little bookkeeping),
    # but for at most one (the interpreter's own work can land in any decision), and the wall time on average
    cpus = sorted(cpu for cpu, _ in searched)
    assert cpus[-2] <= budget + 0.01
    assert cpus[-1] <= 5 * budget
    assert sum(wall for _, wall in searched) / len(searched) <= budget + 0.02


def test_under_fog_it_searches_what_it_sees():
    # a worker 2 cells from ours is in sight (a worker sees 3 cells), the base at the far end is not
    gs = game("W0 . W1 . . . . . . . . B1\n. . . . . . . . . . . .", res=(0, 0))
    view = View(gs, 0, partial=True)
    mcts = NaiveMCTS(time_budget=None, iterations=8, lookahead=30, seed=2)
    mcts.reset(0, view)
    before = snapshot(gs)
    pa = mcts.act(view)
    assert snapshot(gs) == before
    assert [uid for uid, _ in pa] == [0]
    assert (mcts.last.decisions, mcts.last.iterations) == (1, 8)
    assert sorted(u.id for u in mcts.tree.gs.units) == [0, 1]  # the hidden base is not in the look-ahead


def test_under_fog_with_no_enemy_in_sight_it_plays_its_playout_move():
    gs = load_map(MAP8).new_game(seed=0)
    view = View(gs, 0, partial=True)
    assert not [u for u in view.units if u.player == 1]
    mcts = NaiveMCTS(time_budget=None, iterations=8, seed=2)
    mcts.reset(0, view)
    pa = mcts.act(view)
    assert {uid for uid, _ in pa} == {u.id for u in gs.idle_units(0)}
    assert mcts.last.decisions == 0  # no search: every state would score alike
    m = play_until(
        (NaiveMCTS(time_budget=None, iterations=6, lookahead=30, seed=2), make_policy("Idle")), 300, partial=True
    )
    assert m.result().fault == "" and m.gs.time == 300


def test_bad_parameters():
    with pytest.raises(ValueError, match="time budget.*iteration budget"):
        NaiveMCTS(time_budget=None, iterations=None)
    assert NaiveMCTS(time_budget=0, iterations=100).budget.seconds is None  # as a configuration file writes it
    with pytest.raises(ValueError, match="epsilon_0"):
        NaiveMCTS(epsilon_0=1.5)
    with pytest.raises(ValueError, match="max_depth"):
        NaiveMCTS(max_depth=-1)
    with pytest.raises(ValueError, match="iterations"):
        NaiveMCTS(iterations=1.5)


def test_a_playout_longer_than_the_budget_is_cut_short():
    # one playout lasts a whole game: on 24x24 a game of random play takes hundreds of milliseconds
    # (on 8x8 a fast machine finishes one within the budget)
    gs = load_map("24x24/basesWorkers24x24.xml").new_game(seed=0)
    view = View(gs, 0)
    mcts = NaiveMCTS(time_budget=0.01, lookahead=1_000_000, seed=0)
    mcts.reset(0, view)
    gc.collect()
    gc.disable()  # a full garbage collection of a long test session's heap is not the search's time
    try:
        c0 = time.thread_time()
        pa = mcts.act(view)
        spent = time.thread_time() - c0
    finally:
        gc.enable()
    assert spent < 0.01 + 0.02
    assert {uid for uid, _ in pa} == {u.id for u in gs.idle_units(0)}
    assert mcts.tree.count == 0  # the cut playout is not counted


def test_clone_leaves_the_tree_behind():
    gs = load_map(MAP8).new_game(seed=0)
    mcts = NaiveMCTS(time_budget=None, iterations=5, seed=0)
    mcts.reset(0, View(gs, 0))
    mcts.act(View(gs, 0))
    copy = mcts.clone()
    assert mcts.tree is not None and copy.tree is None
    assert (copy.budget.iterations, copy.seed) == (5, 0)
