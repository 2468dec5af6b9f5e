"""The forward model: copies as the player sees them, running to a decision, playing out exactly."""

import random

from agents.search.forward import advance_to_decision, can_act, play_out, search_state
from agents.search.playout import RandomBiasedPlayout
from beclone.engine.actions import wait
from beclone.engine.maps import load_map
from beclone.engine.serialize import state_json
from beclone.engine.view import View
from tests.engine.pictures import game

MAP8 = "8x8/basesWorkers8x8.xml"


def test_search_state_is_a_copy_of_what_the_player_sees():
    gs = load_map(MAP8).new_game(seed=0)
    full = search_state(View(gs, 0))
    assert full is not gs and state_json(full) == state_json(gs)
    fog = search_state(View(gs, 0, partial=True))
    seen = {u.id for u in View(gs, 0, partial=True).units}
    assert {u.id for u in fog.units} == seen
    assert any(u.player == 1 for u in gs.units) and not any(u.player == 1 for u in fog.units)
    full.issue(0, [(u.id, wait(5)) for u in full.idle_units(0)])
    full.cycle()
    assert gs.time == 0 and not gs.pending


def test_advance_to_decision_stops_at_the_first_idle_unit():
    gs = game("W0 . .\n. . W1", res=(0, 0))
    gs.issue(0, [(0, wait(7))])
    gs.issue(1, [(1, wait(12))])
    assert not can_act(gs, 0) and not can_act(gs, 1)
    assert advance_to_decision(gs)
    assert gs.time == 7 and can_act(gs, 0) and not can_act(gs, 1)
    assert advance_to_decision(gs) and gs.time == 7  # already a decision point
    over = game("W0 . .\n. . .", res=(0, 0))
    assert not advance_to_decision(over) and over.time == 0


def reference_play_out(gs, playout, until):
    """The reference's loop, cycle by cycle, no skipping."""
    while True:
        for p in (0, 1):
            if gs.idle_count(p):
                gs.issue(p, playout.actions(gs, p))
        if gs.cycle() or gs.time >= until:
            return gs.gameover()


def test_play_out_skips_exactly_and_stops_at_the_limit():
    start = load_map("16x16/basesWorkers16x16.xml").new_game(seed=0)
    for seed in range(3):
        a, b = start.clone(), start.clone()
        pa, pb = RandomBiasedPlayout(), RandomBiasedPlayout()
        pa.begin(a, random.Random(seed))
        pb.begin(b, random.Random(seed))
        assert play_out(a, pa, 300) == reference_play_out(b, pb, 300) is False
        assert a.time == b.time == 300
        assert state_json(a) == state_json(b)
    assert start.time == 0


def test_play_out_ends_at_game_over():
    gs = game("W0 W1 . .", res=(0, 0))
    pol = RandomBiasedPlayout()
    pol.begin(gs, random.Random(0))  # attacks weigh 5: someone dies soon
    assert play_out(gs, pol, 10_000)
    assert gs.gameover() and gs.time < 10_000


def test_play_out_stops_after_the_deadline():
    import time

    gs = load_map("16x16/basesWorkers16x16.xml").new_game(seed=0)
    pol = RandomBiasedPlayout()
    pol.begin(gs, random.Random(0))
    assert not play_out(gs, pol, 100_000, deadline=time.perf_counter() - 1)
    assert gs.time == 10  # one step: the first moves finish at cycle 10 (the quiet cycles before are skipped)
    t0 = time.perf_counter()
    over = play_out(gs, pol, 100_000, deadline=t0 + 0.02)
    assert not over and gs.time < 100_000
    assert time.perf_counter() - t0 < 0.02 + 0.2  # wall time: room for a loaded machine
