"""The legality and reservation API: unit options, their cache key, the ledger's two consistency tests, and the
view's ledger under partial observability."""

import random

import pytest

from beclone.engine.actions import (
    ATTACK,
    DOWN,
    HARVEST,
    LEFT,
    NONE,
    RETURN,
    RIGHT,
    UP,
    UnitAction,
    move,
    produce,
)
from beclone.engine.legal import ResourceUsage, action_allowed, legal_actions, unit_options, usage
from beclone.engine.maps import load_map
from beclone.engine.view import View
from tests.engine.pictures import game

MAPS = [
    "8x8/basesWorkers8x8.xml",
    "8x8/melee8x8Mixed4.xml",
    "10x10/basesWorkers10x10.xml",
    "16x16/basesWorkers16x16.xml",
]


def _rebuilt(gs, u, none_duration=10):
    """The legal list as the module docstring says it is made from the unit's options."""
    o = unit_options(gs, u)
    out = [UnitAction(ATTACK, -1, u.x + dx, u.y + dy) for dx, dy in o.attacks]
    out += [UnitAction(HARVEST, d) for d in o.harvests] + [UnitAction(RETURN, d) for d in o.returns]
    out += [produce(d, t.name) for t in o.produces for d in o.open]
    out += [move(d) for d in o.moves]
    return out + [UnitAction(NONE, none_duration)]


def _random_states(map_name, seed, cycles=600):
    gs = load_map(map_name).new_game(seed=seed)
    rng = random.Random(seed)
    while gs.time < cycles and not gs.gameover():
        yield gs
        for p in (0, 1):
            acts = []
            for u in gs.idle_units(p):
                acts.append((u.id, rng.choice(gs.legal_actions(u))))
            gs.issue(p, acts)
        gs.cycle()


@pytest.mark.parametrize("map_name", MAPS)
def test_unit_options_are_the_legal_list_taken_apart_and_the_key_caches_them(map_name):
    seen = 0
    cache: dict = {}
    for gs in _random_states(map_name, 1):
        for u in gs.units:
            if u.player < 0:
                continue
            assert legal_actions(gs, u) == _rebuilt(gs, u)
            key = gs.options_key(u)
            if u.type.can_attack and u.type.attack_range > 1:
                assert key is None
                continue
            hit = cache.get(u)
            if hit is not None and hit[0] == key:
                assert hit[1] == gs.unit_options(u)
            cache[u] = (key, gs.unit_options(u))
            seen += 1
    assert seen > 500


def test_options_keys_are_each_units_options_key_in_order():
    checked = 0
    for gs in _random_states("8x8/melee8x8Mixed4.xml", 2, cycles=200):
        units = [u for u in reversed(gs.units) if u.player >= 0]
        keys = gs.options_keys(units)
        assert keys == [gs.options_key(u) for u in units]
        checked += len(keys)
    assert checked > 1000
    gs = game("W0 R1 .", res=(3, 0))
    w, r = gs.unit(0), gs.unit(1)
    assert gs.options_keys([]) == []
    assert gs.options_keys([r, w]) == [None, (0, 0, 3, (r,))]  # a ranged unit has no key; a worker produces


def test_options_of_a_worker_beside_a_pile_an_enemy_and_its_base():
    gs = game(
        """
        $9 W1 .
        B0 W0 .
        .  #  .
        """,
        res=(10, 0),
    )
    o = unit_options(gs, gs.unit(3))
    assert o.attacks == ((0, -1),)  # the enemy worker above
    assert o.harvests == () and o.returns == ()  # no pile adjacent; nothing carried
    assert o.moves == (RIGHT,) and o.open == (RIGHT,)
    assert [t.name for t in o.produces] == ["Base", "Barracks"]
    base = unit_options(gs, gs.unit(2))
    assert base.moves == () and base.open == (DOWN,) and [t.name for t in base.produces] == ["Worker"]


def test_the_ledger_tests_are_microrts_consistent_with_in_both_directions():
    ledger = ResourceUsage({5}, [3, 0])
    money = [4, 2]
    assert not ledger.fits(5, 0, 1, money) and not ledger.admits(5, 0, 1, money)
    assert ledger.fits(6, 1, 0, money) and not ledger.fits(6, 2, 0, money)  # 3 + 2 > 4
    assert ledger.admits(6, 1, 0, money) and not ledger.admits(6, 2, 0, money)
    # player 1 spends nothing: fits ignores player 0's reservation, admits checks it
    over = ResourceUsage((), [5, 0])  # more reserved than player 0 has
    assert over.fits(7, 0, 1, money) and not over.admits(7, 0, 1, money)
    assert over.consistent_with(ResourceUsage({7}, [0, 1]), money)  # other spends only for player 1
    assert not ResourceUsage({7}, [0, 1]).consistent_with(over, money)
    merged = ledger.copy()
    merged.merge(ResourceUsage({8}, [0, 2]))
    merged.add(None, 1, 0)
    assert merged == ResourceUsage({5, 8}, [4, 2]) and ledger == ResourceUsage({5}, [3, 0])


def test_usage_and_action_allowed_follow_the_reference():
    gs = game("W0 . B0 .", res=(1, 0))
    w, b = gs.unit(0), gs.unit(1)
    assert usage(gs, w, move(RIGHT)) == (1, 0) and usage(gs, w, move(UP)) == (-4, 0)  # raw, off the board
    assert usage(gs, b, produce(RIGHT, "Worker")) == (3, 1) and usage(gs, w, UnitAction(NONE, 3)) == (None, 0)
    gs.issue(0, [(1, produce(RIGHT, "Worker"))])
    assert gs.resource_usage() == ResourceUsage({3}, [1, 0])
    assert action_allowed(gs, w, move(RIGHT))  # 1 reserved of 1: a move spends nothing
    assert not action_allowed(gs, w, produce(RIGHT, "Worker"))  # 1 + 1 > 1
    assert not action_allowed(gs, w, move(LEFT))  # off the board
    assert not action_allowed(gs, w, move(RIGHT), ResourceUsage({1}, [0, 0]))


def test_a_partial_view_counts_only_the_reservations_it_can_see():
    gs = game(
        """
        W0 .  .  .  .  .  .  .  .  B1
        .  .  .  .  .  .  .  .  .  .
        """,
        res=(5, 5),
    )
    gs.issue(1, [(1, produce(DOWN, "Worker"))])
    full, fog = View(gs, 0), View(gs, 0, partial=True)
    assert full.reserved_money(1) == 1 and full.reserved_cells() == {19}
    assert gs.reserved_money_by_player() == [0, 1] and gs.reserved_money(1) == 1
    assert fog.reserved_money(1) == 0 and fog.reserved_cells() == set() and fog.free(9, 1)
    assert fog.resource_usage() == ResourceUsage((), [0, 0])
    assert View(gs, 1, partial=True).reserved_money(1) == 1
    gs.issue(0, [(0, move(RIGHT))])  # the ledger follows new issues in the same cycle
    assert fog.reserved_cells() == {1} and not fog.free(1, 0)


def test_the_partial_views_action_check_ignores_money_it_cannot_see():
    gs = game(
        """
        B0 .  .  .  .  .  .  .  .  B1
        .  .  .  .  .  .  .  .  .  .
        .  .  .  .  .  .  .  .  .  .
        .  .  .  .  .  .  .  .  .  .
        .  .  .  .  .  .  .  .  .  .
        .  .  .  .  .  .  .  .  .  .
        .  .  .  .  .  .  .  .  .  .
        """,
        res=(1, 1),
    )
    gs.issue(1, [(1, produce(DOWN, "Worker"))])
    base = gs.unit(0)
    assert gs.reserved_money(1) == 1
    # the reference's test: a produce is refused while any player's reservation plus its spending exceeds money
    assert View(gs, 0).action_allowed(base, produce(RIGHT, "Worker"))
    over = gs.clone()
    over.res[1] = 0  # more reserved than player 1 has: the full view refuses everything
    assert not View(over, 0).action_allowed(over.unit(0), produce(RIGHT, "Worker"))
    assert View(over, 0, partial=True).action_allowed(over.unit(0), produce(RIGHT, "Worker"))
