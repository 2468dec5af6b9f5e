"""Property tests: random legal and illegal action streams through many games.

Each example draws a board, a unit-type table, a conflict policy and a seed;
the seed drives a stream of orders that mixes legal actions, malformed and
illegal ones, orders for busy, foreign and missing units, second orders for a
unit in the same player action. After every issue
and every cycle the invariants must hold: no exception, one unit per cell at
most, resources conserved (piles + carried + players' money + spent on
production + what died with its unit), hit points within bounds, and the
same seed always gives the same trace.

The literal check re-does microRTS's ``issueSafe`` + ``issue`` the way the
reference does it, a loop over every pending assignment in issue order for
each new action, and asserts that the engine's incremental reservations give
the same effective actions, the same cancellations and the same draws of the
game's generator, under all three conflict policies.
"""

import random

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from beclone.engine.actions import ATTACK, DX, DY, HARVEST, MOVE, NONE, PRODUCE, RETURN, UnitAction
from beclone.engine.game import CANCEL_ALTERNATING, CANCEL_RANDOM, GameState
from beclone.engine.maps import load_map
from beclone.engine.trace import TraceWriter, replay, unit_records
from beclone.engine.view import View
from tests.engine.pictures import game

MAPS = [
    "4x4/basesWorkers4x4.xml",
    "8x8/basesWorkers8x8Obstacle.xml",
    "8x8/basesWorkersBarracks8x8.xml",
    "melee4x4light2.xml",
    "8x8/melee8x8Mixed4.xml",
]
CROWDED = """
$9 W0 W0 B0 .  .
W0 .  W0 K0 .  W1
.  L0 R0 .  H1 W1
#  W0 .  L1 W1 K1
.  .  W1 .  W1 B1
$9 .  .  .  W1 $9
"""
POLICIES = ["cancel-both", "cancel-random", "alternating"]
TYPE_NAMES = ["Worker", "Base", "Barracks", "Light", "Heavy", "Ranged"]


def _new_game(board: str, utt: int, policy: str, seed: int) -> GameState:
    if board == "crowded":
        return game(CROWDED, res=(3, 4), utt=utt, conflicts=policy, seed=seed)
    return load_map(board).new_game(utt=utt, conflict_policy=policy, seed=seed)


def _orders(gs: GameState, player: int, rng: random.Random) -> list[tuple[int, UnitAction]]:
    """A mix of legal orders (biased like RandomBiasedAI) for idle units and garbage of every kind."""
    out = []
    for u in list(gs.units):
        if u.player != player and rng.random() > 0.05:
            continue
        r = rng.random()
        if not gs.is_idle(u) and r < 0.9:
            continue
        if r < 0.65 and gs.is_idle(u):
            legal = gs.legal_actions(u)
            weights = [5 if a.type in (ATTACK, HARVEST, RETURN) else 1 for a in legal]
            out.append((u.id, rng.choices(legal, weights)[0]))
        elif r < 0.9 or not gs.is_idle(u):
            t = rng.randrange(6)
            a = UnitAction(
                t,
                rng.randrange(-2, 16) if t == NONE else rng.randrange(-1, 5),
                rng.randrange(-1, gs.width + 1),
                rng.randrange(-1, gs.height + 1),
                rng.choice(TYPE_NAMES) if t == PRODUCE else None,
            )
            out.append((u.id, a))
    if rng.random() < 0.1:
        out.append((gs.next_id + rng.randrange(5), UnitAction(MOVE, 0)))
    for _ in range(2):  # a second action for a unit already ordered (Mayari does this)
        if out and rng.random() < 0.3:
            uid = rng.choice(out)[0]
            u = gs.unit(uid)
            if u is not None:
                out.append((uid, rng.choice(gs.legal_actions(u))))
    rng.shuffle(out)
    return out


def _check_invariants(gs: GameState, all_units: dict, spent: list[int], total: int) -> None:
    cells = set()
    for u in gs.units:
        assert u.alive
        assert (u.x, u.y) not in cells, f"two units on ({u.x},{u.y}) at t={gs.time}"
        cells.add((u.x, u.y))
        assert gs.unit_at(u.x, u.y) is u and gs.unit(u.id) is u
        assert 0 <= u.x < gs.width and 0 <= u.y < gs.height and not gs.is_wall(u.x, u.y)
        if not u.type.is_resource:
            assert 1 <= u.hp <= u.type.hp
            assert 0 <= u.resources <= u.type.harvest_amount
        else:
            assert u.resources >= 1
    assert sum(1 for c in range(gs.width * gs.height) if gs._grid[c] is not None) == len(gs.units)
    assert all(r >= 0 for r in gs.res)
    assert set(gs.pending) <= {u.id for u in gs.units}
    for p in (0, 1):
        assert gs.idle_count(p) == sum(1 for u in gs.units if u.player == p and gs.is_idle(u))
        assert gs.idle_ids(p) == {u.id for u in gs.idle_units(p)}
    held = sum(u.resources for u in gs.units)
    lost = sum(u._res for u in all_units.values() if not u.alive)
    assert held + sum(gs.res) + spent[0] + lost == total, f"resources not conserved at t={gs.time}"


def _structure(g: GameState) -> tuple:
    """Everything a game state is made of, in comparable form."""
    pend = sorted((uid, a.seq, a.finish, a.cell, a.cost, str(a.action), a.time) for uid, a in g.pending.items())
    return (
        g.time,
        list(g.res),
        g.next_id,
        g._seq,
        g._cancel_counter,
        unit_records(g),
        pend,
        sorted((c, a.unit.id) for c, a in g._reserved.items()),
        [sorted((k, a.unit.id) for k, a in d.items()) for d in g._producing],
        list(g._busy),
        list(g._counts),
        {t: sorted(a.unit.id for a in lst) for t, lst in g._by_finish.items()},
        [vars(s) for s in g.stats],
        g.rng.getstate(),
    )


def _check_clone(gs: GameState, orders: list) -> None:
    """A clone is the same state; clones given the same orders run the same next cycles."""
    a, b = gs.clone(), gs.clone()
    assert _structure(a) == _structure(gs) == _structure(b.clone())
    for p in (0, 1):  # a partial copy is the clone without the units out of sight
        view = View(gs, p, partial=True)
        seen = {u.id for u in view.units}
        dropped = gs.clone()
        for u in list(dropped.units):
            if u.id not in seen:
                dropped.drop_unit(u)
        assert _structure(view.game_copy()) == _structure(dropped)
    for g in (a, b):
        for p in (0, 1):
            g.issue(p, orders[p])
        for _ in range(30):
            g.cycle()
    assert unit_records(a) == unit_records(b) and a.res == b.res
    assert a.idle_count(0) == sum(1 for u in a.units if u.player == 0 and a.is_idle(u))


def _play(gs: GameState, seed: int, cycles: int, writer: TraceWriter | None = None) -> list:
    """Drive a stream of orders through ``gs``, checking invariants; return the state records."""
    rng = random.Random(seed)
    all_units = {u.id: u for u in gs.units}
    total = sum(u.resources for u in gs.units) + sum(gs.res)
    spent = [0]
    gs.events = []
    states = [(gs.time, list(gs.res), unit_records(gs))]
    if writer:
        writer.init(gs)
    for _ in range(cycles):
        orders = [_orders(gs, p, rng) for p in (0, 1)]
        if gs.time % 50 == 25:
            _check_clone(gs, orders)
        for p in (0, 1):
            if writer:
                writer.actions(gs.time, p, orders[p])
            gs.issue(p, orders[p])
            _check_invariants(gs, all_units, spent, total)
        gs.events.clear()
        over = gs.cycle()
        for ev in gs.events:
            if ev[0] == "produce":
                spent[0] += gs.utt[ev[3]].cost
                new = gs.unit(ev[2])
                if new is not None:
                    all_units[new.id] = new
        if writer:
            writer.after_cycle(gs)
        _check_invariants(gs, all_units, spent, total)
        states.append((gs.time, list(gs.res), unit_records(gs)))
        if over:
            break
    return states


games = st.tuples(
    st.sampled_from(MAPS + ["crowded", "crowded"]),
    st.sampled_from([1, 2, 3]),
    st.sampled_from(POLICIES),
    st.integers(0, 2**32 - 1),
)


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(games)
def test_random_streams_keep_the_invariants_and_are_deterministic(spec):
    board, utt, policy, seed = spec
    first = _play(_new_game(board, utt, policy, seed), seed, 300)
    second = _play(_new_game(board, utt, policy, seed), seed, 300)
    assert first == second


@settings(max_examples=8, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(games)
def test_a_written_trace_replays_identically(tmp_path, spec):
    board, utt, policy, seed = spec
    path = tmp_path / f"game{seed}.jsonl.gz"
    with TraceWriter(path) as w:
        states = _play(_new_game(board, utt, policy, seed), seed, 120, writer=w)
    result = replay(path, _new_game(board, utt, policy, seed))
    assert result.identical, result.message
    assert result.cycles == len(states) - 1


# ------------------------------------------------------ literal reference
def _java_equal(a: UnitAction, b: UnitAction) -> bool:
    """microRTS's ``UnitAction.equals``."""
    if a.type != b.type:
        return False
    if a.type == ATTACK:
        return (a.x, a.y) == (b.x, b.y)
    if a.type == PRODUCE:
        return a.parameter == b.parameter and a.unit_type == b.unit_type
    return a.parameter == b.parameter


def _eta(gs: GameState, unit, a: UnitAction) -> int:
    if a.type == NONE:
        return a.parameter
    if a.type in (MOVE, RETURN):
        return unit.type.move_time
    if a.type == HARVEST:
        return unit.type.harvest_time
    if a.type == ATTACK:
        return unit.type.attack_time
    return gs.utt[a.unit_type].produce_time


def _usage(gs: GameState, unit, a: UnitAction) -> tuple[set[int], dict[int, int]]:
    """``UnitAction.resourceUsage``: the cells and money an action uses."""
    if a.type not in (MOVE, PRODUCE):
        return set(), {}
    cell = unit.x + DX[a.parameter] + (unit.y + DY[a.parameter]) * gs.width
    return {cell}, ({unit.player: gs.utt[a.unit_type].cost} if a.type == PRODUCE else {})


def _consistent(gs: GameState, old: tuple, new: tuple) -> bool:
    """``old.consistentWith(new, gs)`` of ``ResourceUsage``."""
    if old[0] & new[0]:
        return False
    for p, amount in new[1].items():
        if amount and old[1].get(p, 0) + amount > 0 and old[1].get(p, 0) + amount > gs.res[p]:
            return False
    return True


def _literal_issue(gs: GameState, player: int, actions, rng: random.Random, counter: list[int]) -> list:
    """The pending assignments after microRTS would issue ``actions``: [unit ID, action, issue time]."""
    pend = [[a.unit, a.action, a.time] for a in sorted(gs.pending.values(), key=lambda a: a.seq)]
    for uid, action in actions:
        u = gs.unit(uid)
        if u is None or u.player != player:
            continue  # unknown or foreign: never issued
        eta = _eta(gs, u, action)
        if not any(_java_equal(action, ok) for ok in gs.legal_actions(u, eta)):
            action = UnitAction(NONE, eta)
        ru = _usage(gs, u, action)
        for e in pend:
            if _consistent(gs, _usage(gs, e[0], e[1]), ru):
                continue
            if e[2] == gs.time:
                if gs.conflict_policy == CANCEL_RANDOM:
                    cancel_new = rng.randrange(2) == 0
                    cancel_old = not cancel_new
                elif gs.conflict_policy == CANCEL_ALTERNATING:
                    cancel_new = counter[0] % 2 == 0
                    cancel_old = not cancel_new
                    counter[0] += 1
                else:
                    cancel_new = cancel_old = True
                m = min(_eta(gs, e[0], e[1]), _eta(gs, u, action))
                if cancel_old:
                    e[1] = UnitAction(NONE, m)
                if cancel_new:
                    action = UnitAction(NONE, m)
            else:
                action = UnitAction(NONE, -1)
        # unitActions.put: a unit that has a pending action keeps its place with the new one
        mine = next((i for i, e in enumerate(pend) if e[0] is u), None)
        if mine is None:
            pend.append([u, action, gs.time])
        else:
            pend[mine] = [u, action, gs.time]
    return [[e[0].id, e[1], e[2]] for e in pend]


def _literal_run(board: str, policy: str, seed: int, cycles: int) -> int:
    gs = _new_game(board, 2, policy, seed)
    rng = random.Random(seed)
    conflicts = 0
    for _ in range(cycles):
        orders = [_orders(gs, p, rng) for p in (0, 1)]
        for p in (0, 1):
            mirror = random.Random()
            mirror.setstate(gs.rng.getstate())
            counter = [gs._cancel_counter]
            expected = _literal_issue(gs, p, orders[p], mirror, counter)
            conflicts += gs.issue(p, orders[p]).cancelled
            got = [[a.unit.id, a.action, a.time] for a in sorted(gs.pending.values(), key=lambda a: a.seq)]
            assert [[i, str(a), t] for i, a, t in got] == [[i, str(a), t] for i, a, t in expected], f"t={gs.time}"
            assert mirror.getstate() == gs.rng.getstate() and counter[0] == gs._cancel_counter
            for a in gs.pending.values():  # reservations match the pending actions
                cells, money = _usage(gs, a.unit, a.action)
                assert a.cell == (next(iter(cells)) if cells else -1) and a.cost == sum(money.values())
        assert set(gs.reserved_cells()) == {a.cell for a in gs.pending.values() if a.cell >= 0}
        if gs.cycle():
            break
    return conflicts


@pytest.mark.parametrize("policy", POLICIES)
def test_incremental_reservations_match_the_literal_pairwise_check(policy):
    conflicts = sum(_literal_run(board, policy, seed, 120) for seed, board in enumerate(["crowded"] * 4 + MAPS))
    assert conflicts > 20  # the streams do exercise the conflict rules


@pytest.mark.slow
@pytest.mark.parametrize("policy", POLICIES)
def test_incremental_reservations_match_the_literal_pairwise_check_long(policy):
    for seed in range(40):
        _literal_run("crowded" if seed % 2 else MAPS[seed % len(MAPS)], policy, 1000 + seed, 400)


def _play_idle_only(gs: GameState, seed: int, cycles: int, skip: bool) -> dict:
    """Orders only in cycles where some unit is idle; with ``skip``, quiet cycles are jumped over."""
    rng = random.Random(seed)
    seen = {}
    while gs.time < cycles and not gs.gameover():
        if skip and not gs.idle_count(0) and not gs.idle_count(1):
            gs.skip_quiet_cycles(cycles)
            if gs.time >= cycles:
                break
        if gs.idle_count(0) or gs.idle_count(1):
            for p in (0, 1):
                gs.issue(p, [(uid, a) for uid, a in _orders(gs, p, rng) if gs.unit(uid) and gs.is_idle(gs.unit(uid))])
        gs.cycle()
        seen[gs.time] = (list(gs.res), unit_records(gs))
    seen[gs.time] = (list(gs.res), unit_records(gs))
    return seen


@settings(max_examples=10, deadline=None)
@given(games)
def test_skipping_quiet_cycles_plays_the_same_game(spec):
    board, utt, policy, seed = spec
    every = _play_idle_only(_new_game(board, utt, policy, seed), seed, 300, skip=False)
    skipping = _play_idle_only(_new_game(board, utt, policy, seed), seed, 300, skip=True)
    assert set(skipping) <= set(every) and max(every) == max(skipping)
    for t, state in skipping.items():
        assert every[t] == state, f"t={t}"
