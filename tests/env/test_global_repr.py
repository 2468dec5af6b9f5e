import json

import numpy as np
import pytest

from beclone.engine.actions import ATTACK, NONE, PRODUCE, UnitAction, move, wait
from beclone.engine.maps import load_map
from beclone.env import representation
from beclone.env.global_repr import GlobalRepresentation
from tests.env.states import MAPS, random_states


def _plane(obs, x, y, group, n_classes=7):
    """The one-hot value of ``group`` at cell (x, y)."""
    vec = obs[y, x, group * n_classes : (group + 1) * n_classes]
    assert vec.sum() == 1
    return int(np.argmax(vec))


def test_layout_and_initial_observation():
    gs = load_map("8x8/basesWorkers8x8.xml").new_game()
    rep = GlobalRepresentation(8, 8)
    assert rep.observation_shape == (8, 8, 35)
    assert list(rep.action_nvec) == [8, 8, 4, 4]
    obs0 = rep.observe(gs, 0)
    obs1 = rep.observe(gs, 1)
    assert obs0.dtype == np.float32 and obs0.shape == (8, 8, 35)
    assert obs0.reshape(64, 5, 7).sum(axis=2).min() == 1  # every cell: one value per group
    for u in gs.units:
        assert _plane(obs0, u.x, u.y, 0) == min(u.hp, 6)
        assert _plane(obs0, u.x, u.y, 1) == min(u.resources, 6)
        assert _plane(obs0, u.x, u.y, 3) == min(u.type.id + 1, 6)
        assert _plane(obs0, u.x, u.y, 4) == 0
        owner0 = 0 if u.player < 0 else (1 if u.player == 0 else 2)
        owner1 = 0 if u.player < 0 else (1 if u.player == 1 else 2)
        assert _plane(obs0, u.x, u.y, 2) == owner0
        assert _plane(obs1, u.x, u.y, 2) == owner1
    empty = next((x, y) for y in range(8) for x in range(8) if gs.unit_at(x, y) is None)
    assert [_plane(obs0, *empty, g) for g in range(5)] == [0, 0, 0, 0, 0]
    absolute = GlobalRepresentation(8, 8, egocentric=False).observe(gs, 1)
    worker0 = next(u for u in gs.units if u.player == 0)
    assert _plane(absolute, worker0.x, worker0.y, 2) == 1


def test_current_action_plane_shows_pending_action():
    gs = load_map("8x8/basesWorkers8x8.xml").new_game()
    w = next(u for u in gs.units if u.type.name == "Worker" and u.player == 0)
    a = next(a for a in gs.legal_actions(w) if a.type == 1)
    gs.issue(0, [(w.id, a)])
    obs = GlobalRepresentation(8, 8).observe(gs, 0)
    assert _plane(obs, w.x, w.y, 4) == 1


@pytest.mark.parametrize("full", [False, True])
@pytest.mark.parametrize("map_name", MAPS)
def test_mask_equals_legal_commands(map_name, full):
    gm = load_map(map_name)
    rep = GlobalRepresentation(gm.width, gm.height, full_actions=full)
    for gs in random_states(map_name, 25, seed=3):
        for p in (0, 1):
            masks = rep.masks(gs, p)
            assert [len(m) for m in masks] == list(rep.action_nvec)
            assert all(m.dtype == np.int8 for m in masks)
            idle = [u for u in gs.units if u.player == p and gs.is_idle(u)]
            xs, ys, types, dirs = set(), set(), set(), set()
            for u in idle:
                xs.add(u.x)
                ys.add(u.y)
                for a in gs.legal_actions(u, rep.wait_duration):
                    vec = rep.encode(gs, p, u.id, a)
                    if vec is None:  # only produce/attack without full_actions, and non-adjacent attacks
                        adjacent = a.type == ATTACK and abs(a.x - u.x) + abs(a.y - u.y) == 1
                        assert a.type in (PRODUCE, ATTACK) and not (full and (a.type == PRODUCE or adjacent))
                        continue
                    x, y, i, d = vec
                    # every legal command is allowed by the mask, and round-trips
                    assert masks[0][x] and masks[1][y] and masks[2][i]
                    types.add(i)
                    if a.type != NONE:
                        assert masks[3][d]
                        dirs.add(d)
                    assert rep.decode(gs, p, vec) == [(u.id, a)]
            # everything the mask allows is part of some legal command
            if idle:
                assert set(np.flatnonzero(masks[0])) == xs
                assert set(np.flatnonzero(masks[1])) == ys
                assert set(np.flatnonzero(masks[2])) == types
                assert set(np.flatnonzero(masks[3])) == (dirs or {0})
            else:
                assert [list(np.flatnonzero(m)) for m in masks] == [[0], [0], [0], [0]]
            for i in np.flatnonzero(masks[2]) if idle else ():
                cmd_types = {rep.action_types[i]}
                assert any(
                    (a.type, a.unit_type) in cmd_types for u in idle for a in gs.legal_actions(u, rep.wait_duration)
                )


def test_rotation_for_player_one():
    gs = random_states("8x8/basesWorkers8x8.xml", 1, seed=5, every=13)[0]
    plain = GlobalRepresentation(8, 8)
    rot = GlobalRepresentation(8, 8, rotate=True, full_actions=True)
    assert np.array_equal(rot.observe(gs, 0), plain.observe(gs, 0))
    assert np.array_equal(rot.observe(gs, 1), plain.observe(gs, 1)[::-1, ::-1])
    for u in gs.units:
        if u.player == 1 and gs.is_idle(u):
            for a in gs.legal_actions(u, 1):
                vec = rot.encode(gs, 1, u.id, a)
                assert (vec[0], vec[1]) == (7 - u.x, 7 - u.y)
                assert rot.decode(gs, 1, vec) == [(u.id, a)]
                if a.type == 1:
                    assert vec[3] == (a.parameter + 2) % 4
                m = rot.masks(gs, 1)
                assert m[0][vec[0]] and m[1][vec[1]] and m[2][vec[2]]


def test_decode_bad_or_empty_selection():
    gs = load_map("8x8/basesWorkers8x8.xml").new_game()
    rep = GlobalRepresentation(8, 8)
    empty = next((x, y) for y in range(8) for x in range(8) if gs.unit_at(x, y) is None)
    assert rep.decode_counted(gs, 0, [empty[0], empty[1], 1, 0]) == ([], 1)
    enemy = next(u for u in gs.units if u.player == 1)
    assert rep.decode_counted(gs, 0, [enemy.x, enemy.y, 1, 0]) == ([], 1)
    assert rep.decode_counted(gs, 0, [0, 0, 99, 0])[0] == []
    assert rep.decode_counted(gs, 0, "garbage") == ([], 1)
    w = next(u for u in gs.units if u.player == 0 and u.type.name == "Worker")
    assert rep.decode(gs, 0, [w.x, w.y, 0, 3]) == [(w.id, wait(1))]
    assert rep.encode(gs, 0, w.id, move(2)).tolist() == [w.x, w.y, 1, 2]
    assert rep.encode(gs, 0, w.id, UnitAction(4, 2, -1, -1, "Barracks")) is None  # not in the harvest action set


def test_describe_and_factory():
    rep = representation("global", 4, 4, full_actions=True)
    d = json.loads(json.dumps(rep.describe()))
    assert d["name"] == "global" and d["version"] == 1
    assert d["action_nvec"] == [4, 4, 11, 4]
    assert d["action_types"][4:] == [
        "produce_Base",
        "produce_Barracks",
        "produce_Worker",
        "produce_Light",
        "produce_Heavy",
        "produce_Ranged",
        "attack",
    ]
    assert rep.flat_mask(load_map("4x4/basesWorkers4x4.xml").new_game(), 0).shape == (23,)
    with pytest.raises(ValueError, match="representation"):
        representation("local", 4, 4)


@pytest.mark.parametrize("rep_name", ["global", "gridnet"])
def test_partial_observation_hides_unseen_enemies(rep_name):
    gs = load_map("16x16/basesWorkers16x16.xml").new_game()
    full = representation(rep_name, 16, 16).observe(gs, 0)
    part = representation(rep_name, 16, 16, partial=True).observe(gs, 0)
    enemy = [u for u in gs.units if u.player == 1]
    own = [u for u in gs.units if u.player == 0]
    assert enemy and own
    for u in enemy:  # far away at the start: not visible
        assert not np.array_equal(full[u.y, u.x], part[u.y, u.x])
        assert np.array_equal(part[u.y, u.x], part[8, 8])  # reads as an empty cell
    for u in own:
        assert np.array_equal(full[u.y, u.x], part[u.y, u.x])
