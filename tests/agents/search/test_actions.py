"""PlayerActionGenerator: every consistent combination once, in the reference's order; random ones consistent."""

import itertools
import random

import pytest

from agents.search.actions import PlayerActionGenerator, unit_choices
from beclone.engine.actions import MOVE, PRODUCE, move
from beclone.engine.legal import ResourceUsage
from tests.engine.pictures import game

# two workers and a base with 10 money: each worker may build a Barracks (5) or a Base (10), the base a Worker (1);
# the workers share neighbouring cells, so some moves and productions claim one cell twice
CROWDED = """
.  .  .  .
.  W0 .  .
B0 .  W0 .
.  .  .  B1
"""


def brute_force(gs, player):
    """Every combination whose actions, added from the last unit to the first, each fit the ledger."""
    choices = unit_choices(gs, player)
    out = []
    for backwards in itertools.product(*(range(len(c.actions)) for c in reversed(choices))):
        combo = backwards[::-1]  # the first unit's choice changes fastest
        ledger = gs.resource_usage()
        ok = True
        for ch, k in reversed(list(zip(choices, combo))):
            if not ledger.try_fit(*ch.usages[k], player, gs.res):
                ok = False
                break
        if ok:
            out.append([(ch.unit.id, ch.actions[k]) for ch, k in reversed(list(zip(choices, combo)))])
    return out


def test_enumeration_is_complete_consistent_and_in_reference_order():
    gs = game(CROWDED, res=(10, 10))
    gen = PlayerActionGenerator(gs, 0)
    assert [c.unit.id for c in gen.choices] == [0, 1, 2]  # unit-list order: W0, B0, W0
    assert gen.size == len(list(itertools.product(*(c.actions for c in gen.choices))))
    listed = list(gen)
    expected = brute_force(gs, 0)
    assert listed == expected  # same combinations, same order (first unit fastest), same pair order
    assert 0 < len(listed) < gen.size  # some combinations clash
    assert len({tuple(pa) for pa in listed}) == len(listed)
    assert dict(listed[0])[1] == dict(listed[1])[1] and dict(listed[0])[2] == dict(listed[1])[2]


def test_every_listed_action_is_legal_and_issues_without_a_clash():
    gs = game(CROWDED, res=(10, 10))
    gen = PlayerActionGenerator(gs, 0)
    spent_twice = 0
    for pa in gen:
        g = gs.clone()
        for uid, a in pa:
            assert g.is_legal(g.unit(uid), a)
        rep = g.issue(0, pa)
        assert rep.issued == len(pa) == 3
        assert rep.invalid == 0 and rep.cancelled == 0, pa
        cost = sum(gs.utt[a.unit_type].cost for _, a in pa if a.type == PRODUCE)
        assert cost <= 10
        spent_twice += cost > 5
    assert spent_twice  # Barracks + Barracks (10) is allowed, Barracks + Barracks + Worker is not


def test_pending_reservations_of_both_players_count():
    gs = game(CROWDED, res=(10, 10))
    # player 1's base will be in no one's way; player 0's first worker already moves right into (2, 1)
    gs.issue(0, [(0, move(1))])
    gen = PlayerActionGenerator(gs, 0)
    assert [c.unit.id for c in gen.choices] == [1, 2]
    assert 2 + 1 * 4 in gen.base.cells
    for pa in gen:
        for uid, a in pa:
            if a.type in (MOVE, PRODUCE):
                assert gs.usage(gs.unit(uid), a)[0] != 2 + 1 * 4


def test_random_is_consistent_seeded_and_in_unit_order():
    gs = game(CROWDED, res=(10, 10))
    gen = PlayerActionGenerator(gs, 0)
    listed = [tuple(sorted(pa)) for pa in gen]
    draws = [gen.random(random.Random(s)) for s in range(200)]
    for pa in draws:
        assert [uid for uid, _ in pa] == [0, 1, 2]
        assert tuple(sorted(pa)) in listed
    assert gen.random(random.Random(5)) == gen.random(random.Random(5))
    assert len({tuple(pa) for pa in draws}) > 20


def test_index_numbers_combinations_and_shuffle_reorders():
    gs = game(CROWDED, res=(10, 10))
    gen = PlayerActionGenerator(gs, 0)
    indices = [gen.index(pa) for pa in gen]
    assert indices == sorted(indices) and len(set(indices)) == len(indices)
    with pytest.raises(ValueError, match="unit 3"):
        gen.index([(3, move(0))])
    before = [c.actions for c in gen.choices]
    gen.shuffle(random.Random(1))
    after = [c.actions for c in gen.choices]
    assert [sorted(map(str, a)) for a in after] == [sorted(map(str, b)) for b in before]
    assert after != before
    for ch in gen.choices:  # usages follow their actions
        assert list(ch.usages) == [gs.usage(ch.unit, a) for a in ch.actions]
    assert sorted(tuple(sorted(pa)) for pa in gen) == sorted(tuple(sorted(pa)) for pa in brute_force(gs, 0))


def test_no_idle_unit_is_an_error():
    gs = game(CROWDED, res=(10, 10))
    gs.issue(1, [(3, gs.legal_actions(gs.unit(3))[-1])])
    with pytest.raises(ValueError, match="player 1 has no idle unit"):
        PlayerActionGenerator(gs, 1)
    assert isinstance(PlayerActionGenerator(gs, 0).base, ResourceUsage)
