"""Playout policies: RandomBiased and Random draw exactly as the bots; any policy can play out."""

import random

import pytest

from agents.random_ai import RandomAI, RandomBiasedAI
from agents.search.forward import play_out
from agents.search.playout import (
    PlayoutPolicy,
    PolicyPlayout,
    RandomBiasedPlayout,
    RandomPlayout,
    playout_policy,
)
from beclone.engine.maps import load_map
from beclone.engine.serialize import state_json
from beclone.engine.view import View
from beclone.policy import make_policy
from tests.engine.pictures import game

MAP16 = "16x16/basesWorkers16x16.xml"


# a melee: attacks, harvests and returns (weight 5) beside moves, productions and waits
MELEE = """
$9 W0 .  R1 .  .
B0 L0 W1 .  H1 B1
.  W0 .  L1 .  $9
"""


@pytest.mark.parametrize("board", ["map", "melee"])
@pytest.mark.parametrize(("playout_cls", "bot_cls"), [(RandomBiasedPlayout, RandomBiasedAI), (RandomPlayout, RandomAI)])
def test_same_draws_as_the_bot(playout_cls, bot_cls, board):
    a = load_map(MAP16).new_game(seed=2) if board == "map" else game(MELEE, res=(6, 6))
    b = a.clone()
    playout = playout_cls()
    playout.begin(a, random.Random(9))
    bot = bot_cls()
    bot.rng = random.Random(9)
    views = [View(b, p) for p in (0, 1)]
    commands = 0
    for _ in range(500):
        for p in (0, 1):
            mine, theirs = playout.actions(a, p), bot.act(views[p])
            assert mine == theirs
            commands += len(mine)
            a.issue(p, mine)
            b.issue(p, theirs)
        over = a.cycle()
        assert b.cycle() == over
        if over:
            break
    assert state_json(a) == state_json(b)
    assert commands > 30


def test_any_policy_plays_out_deterministically():
    start = load_map("8x8/basesWorkers8x8.xml").new_game(seed=0)
    before = state_json(start)
    playout = playout_policy("WorkerRush")
    assert isinstance(playout, PolicyPlayout) and isinstance(playout, PlayoutPolicy)
    ends = []
    for _ in range(2):
        g = start.clone()
        playout.begin(g, random.Random(1))
        play_out(g, playout, 400)
        ends.append(state_json(g))
    assert ends[0] == ends[1]
    assert state_json(start) == before
    with pytest.raises(RuntimeError, match="begin"):
        playout.actions(start, 0)


def test_names_and_objects():
    assert isinstance(playout_policy("RandomBiased"), RandomBiasedPlayout)
    assert isinstance(playout_policy("RandomBiasedAI"), RandomBiasedPlayout)
    assert isinstance(playout_policy("Random"), RandomPlayout)
    mine = RandomPlayout()
    assert playout_policy(mine) is mine
    assert isinstance(playout_policy(make_policy("LightRush")), PolicyPlayout)
    with pytest.raises(ValueError, match="playout 3"):
        playout_policy(3)
