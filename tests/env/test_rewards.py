import numpy as np
import pytest

from beclone.engine.actions import DOWN, LEFT, RIGHT, UP, harvest, move, produce, return_
from beclone.engine.maps import load_map
from beclone.env import rewards as R

MAP = "4x4/baseTwoWorkersMaxResources4x4.xml"  # resource (0,0), base (1,1), workers 7 at (1,0) and 9 at (0,1)


def _step(gs, cmds0=(), cmds1=()):
    gs.events = events = []
    gs.issue(0, list(cmds0))
    gs.issue(1, list(cmds1))
    gs.cycle()
    gs.events = None
    return R.compute(events, 0, gs), R.compute(events, 1, gs)


def _c(vec, name):
    return float(vec[R.REWARD_NAMES.index(name)])


def test_names_and_weights():
    assert R.REWARD_NAMES[:6] == (
        "win_loss",
        "resource_gather",
        "produce_worker",
        "produce_building",
        "attack",
        "produce_combat_unit",
    )
    assert R.REWARD_NAMES[6:] == (
        "harvest_completed",
        "return_completed",
        "shaping_empty_move",
        "shaping_harvest_bonus",
    )
    w = R.weight_vector()
    assert w.tolist() == [0, 0, 0, 0, 0, 0, 1, 1, 0, 0]
    g = R.weight_vector(R.GYM_MICRORTS_WEIGHTS)
    assert g[:6].tolist() == pytest.approx([10, 1, 1, 0.2, 1, 4])
    with pytest.raises(ValueError, match="unknown component"):
        R.weight_vector({"gold": 1.0})


def test_harvest_counts_at_issue_and_at_completion():
    gs = load_map(MAP).new_game()
    r0, r1 = _step(gs, [(7, harvest(LEFT))])
    assert _c(r0, "resource_gather") == 1 and _c(r0, "harvest_completed") == 0
    assert not r1.any()
    total = np.zeros(R.N_COMPONENTS)
    for _ in range(gs.utt["Worker"].harvest_time - 1):
        total += _step(gs)[0]
    assert _c(total, "harvest_completed") == 1 and _c(total, "shaping_harvest_bonus") == 1
    assert _c(total, "resource_gather") == 0
    assert gs.unit(7).resources == 1
    # the return: issue-time +1, completion-time + the amount delivered
    r0, _ = _step(gs, [(7, return_(DOWN))])
    assert _c(r0, "resource_gather") == 1 and _c(r0, "return_completed") == 0
    total = np.zeros(R.N_COMPONENTS)
    for _ in range(gs.utt["Worker"].move_time - 1):
        total += _step(gs)[0]
    assert _c(total, "return_completed") == 1
    assert gs.res[0] == 6


def test_illegal_commands_earn_nothing_but_shaping_penalises_empty_return():
    gs = load_map(MAP).new_game()
    r0, _ = _step(gs, [(7, return_(DOWN))])  # carrying nothing: illegal, becomes a wait
    assert _c(r0, "resource_gather") == 0
    assert _c(r0, "shaping_empty_move") == -1


def test_empty_move_penalty_only_away_from_resources():
    gs = load_map(MAP).new_game()
    r0, _ = _step(gs, [(7, move(RIGHT))])  # from (1,0) to (2,0): farther from the pile at (0,0)
    assert _c(r0, "shaping_empty_move") == -1
    gs = load_map(MAP).new_game()
    gs.issue(0, [(9, move(DOWN))])
    for _ in range(10):
        gs.cycle()
    r0, _ = _step(gs, [(9, move(UP))])  # back toward the pile
    assert _c(r0, "shaping_empty_move") == 0


def test_production_components():
    gs = load_map(MAP).new_game()
    r0, _ = _step(gs, [(4, produce(RIGHT, "Worker")), (7, produce(RIGHT, "Barracks"))])
    # counted when issued: the barracks (5 of our 5) then clashes with the worker's 1 and
    # cancel-both cancels both, which the completion-time components would not have paid for
    assert _c(r0, "produce_worker") == 1
    assert _c(r0, "produce_building") == 0
    assert gs.stats[0].cancelled == 2


def test_win_loss_at_game_over():
    gs = load_map("4x4/basesWorkers4x4.xml").new_game()
    for u in [u for u in gs.units if u.player == 1]:
        gs.remove_unit(u)
    r0, r1 = _step(gs)
    assert _c(r0, "win_loss") == 1 and _c(r1, "win_loss") == -1
