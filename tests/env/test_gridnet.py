import numpy as np
import pytest

from beclone.engine.actions import ATTACK, DOWN, LEFT, MOVE, NONE, PRODUCE, RIGHT, UP, UnitAction, move, produce
from beclone.engine.maps import load_map, map_path, parse_map
from beclone.env import representation
from beclone.env.gridnet import CELL_MASK, MONEY_STEPS, GridnetRepresentation
from tests.env.states import MAPS, random_states

SMALL = "4x4/baseTwoWorkersMaxResources4x4.xml"  # resource (0,0), base 4 (1,1), workers 7 (1,0) and 9 (0,1)


def _map(units: str, w: int = 5, h: int = 5, money: int = 5):
    text = f"""<rts.PhysicalGameState width="{w}" height="{h}"><terrain>{"0" * (w * h)}</terrain>
    <players><rts.Player ID="0" resources="{money}"/><rts.Player ID="1" resources="{money}"/></players>
    <units>{units}</units></rts.PhysicalGameState>"""
    return parse_map(text, "test").new_game()


def _unit(uid, kind, player, x, y, hp=1, res=0):
    return f'<rts.units.Unit type="{kind}" ID="{uid}" player="{player}" x="{x}" y="{y}" resources="{res}" hitpoints="{hp}"/>'


def test_observation_planes_match_gym_microrts():
    gs = load_map("8x8/basesWorkers8x8.xml").new_game()
    rep = GridnetRepresentation(8, 8)
    assert rep.observation_shape == (8, 8, 27)
    o0, o1 = rep.observe(gs, 0), rep.observe(gs, 1)
    for u in gs.units:
        planes = np.flatnonzero(o0[u.y, u.x])
        owner = 10 if u.player < 0 else (11 if u.player == 0 else 12)
        assert planes.tolist() == [min(u.hp, 4), 5 + min(u.resources, 4), owner, 14 + u.type.id, 21]
        if u.player == 0:  # the check done on gym-microrts 0.6.0: [0,1,0] for player 0, [0,0,1] from player 1
            assert o0[u.y, u.x, 10:13].tolist() == [0, 1, 0]
            assert o1[u.y, u.x, 10:13].tolist() == [0, 0, 1]
    empty = [(x, y) for y in range(8) for x in range(8) if gs.unit_at(x, y) is None]
    for x, y in empty:
        assert np.flatnonzero(o0[y, x]).tolist() == [0, 5, 10, 13, 21]
    w = next(u for u in gs.units if u.player == 0 and u.type.name == "Worker")
    a = next(a for a in gs.legal_actions(w) if a.type == MOVE)
    gs.issue(0, [(w.id, a)])
    assert np.flatnonzero(rep.observe(gs, 0)[w.y, w.x]).tolist()[-1] == 22  # action plane: move


def test_masks_of_the_start_of_the_harvest_map():
    gs = load_map(SMALL).new_game()
    rep = GridnetRepresentation(4, 4)
    m = rep.flat_mask(gs, 0).reshape(16, CELL_MASK)
    worker = m[1 + 0 * 4]  # worker 7 at (1, 0)
    assert worker[0:6].tolist() == [1, 1, 1, 0, 1, 0]
    assert worker[6:10].tolist() == [0, 1, 0, 0]  # move right
    assert worker[10:14].tolist() == [0, 0, 0, 1]  # harvest left
    assert worker[14:18].tolist() == [0, 0, 0, 0]
    assert worker[18:22].tolist() == [0, 1, 0, 0]  # produce right
    assert worker[22:29].tolist() == [0, 0, 1, 0, 0, 0, 0]  # Barracks
    assert not worker[29:].any()
    base = m[1 + 1 * 4]
    assert base[0:6].tolist() == [1, 0, 0, 0, 1, 0]
    assert base[18:22].tolist() == [0, 1, 1, 0]
    assert base[22:29].tolist() == [0, 0, 0, 1, 0, 0, 0]  # Worker
    others = [c for c in range(16) if c not in (1, 4, 5)]
    assert not m[others].any()  # cells without an own idle unit: all zero
    assert not rep.flat_mask(gs, 1).reshape(16, CELL_MASK)[[1, 4, 5]].any()


def test_attack_window_index():
    gs = _map(_unit(1, "Ranged", 0, 1, 1) + _unit(2, "Worker", 1, 3, 2) + _unit(3, "Worker", 1, 1, 0))
    rep = GridnetRepresentation(5, 5)
    m = rep.flat_mask(gs, 0).reshape(25, CELL_MASK)[1 + 1 * 5]
    hits = set(np.flatnonzero(m[29:]))
    assert hits == {(3 + 1) * 7 + 3 + 2, (3 - 1) * 7 + 3 + 0}
    vec = np.zeros(25 * 7, dtype=np.int64)
    vec[(1 + 5) * 7 + 0] = ATTACK
    vec[(1 + 5) * 7 + 6] = (3 + 1) * 7 + 3 + 2
    assert rep.decode(gs, 0, vec) == [(1, UnitAction(ATTACK, -1, 3, 2))]


@pytest.mark.parametrize("rotate", [False, True])
@pytest.mark.parametrize("map_name", MAPS)
def test_mask_equals_legal_commands_and_round_trip(map_name, rotate):
    gm = load_map(map_name)
    rep = GridnetRepresentation(gm.width, gm.height, rotate=rotate)
    hw = gm.width * gm.height
    for gs in random_states(map_name, 20, seed=4, money=8):
        for p in (0, 1):
            m = rep.flat_mask(gs, p).reshape(hw, CELL_MASK)
            expect = np.zeros_like(m)
            for u in gs.units:
                if u.player != p or not gs.is_idle(u):
                    continue
                for a in gs.legal_actions(u, rep.noop_duration):
                    vec = rep.encode(gs, p, u.id, a)
                    assert vec is not None
                    cell = int(np.flatnonzero(vec.reshape(hw, 7).any(axis=1))[0]) if vec.any() else None
                    if cell is None:  # a no-op: all zeros
                        c = u.x + u.y * gm.width
                        cell = hw - 1 - c if rotate and p == 1 else c
                    comp = vec.reshape(hw, 7)[cell]
                    offsets = np.array([0, 6, 10, 14, 18, 22, 29])
                    used = [0] + ([comp[0]] if MOVE <= comp[0] <= PRODUCE else []) + ([5] if comp[0] == PRODUCE else [])
                    used += [6] if comp[0] == ATTACK else []
                    for k in used:
                        expect[cell, offsets[k] + comp[k]] = 1
                    cmds = rep.decode(gs, p, vec)
                    # kept, unless it clashes with a pending reservation (fromVectorAction drops it)
                    over = any(gs.reserved_money(q) > gs.res[q] for q in (0, 1))
                    assert ((u.id, a) in cmds) != (over or not gs.action_allowed(u, a))
            # the mask allows exactly what some legal command uses
            assert np.array_equal(m, expect)
    # masks() splits the same mask into h*w*7 int8 arrays
    masks = rep.masks(gs, 0)
    assert len(masks) == hw * 7 and all(x.dtype == np.int8 for x in masks)
    assert np.array_equal(np.concatenate(masks), rep.flat_mask(gs, 0))


def test_rotation_mirrors_board_and_masks():
    gs = random_states("8x8/basesWorkersBarracks8x8.xml", 1, seed=9, every=17)[0]
    plain, rot = GridnetRepresentation(8, 8), GridnetRepresentation(8, 8, rotate=True)
    assert np.array_equal(rot.observe(gs, 1), plain.observe(gs, 1)[::-1, ::-1])
    m, r = plain.flat_mask(gs, 1).reshape(64, 78), rot.flat_mask(gs, 1).reshape(64, 78)
    assert np.array_equal(r[:, :6], m[::-1, :6])
    assert np.array_equal(r[:, 6:10], m[::-1, 6:10][:, [2, 3, 0, 1]])
    assert np.array_equal(r[:, 29:], m[::-1, 29:][:, ::-1])


def test_clashing_commands_dropped_in_cell_order():
    # two workers of player 0 both move into (2, 1): the one in the earlier cell wins
    gs = _map(_unit(1, "Worker", 0, 2, 0) + _unit(2, "Worker", 0, 1, 1) + _unit(3, "Base", 1, 4, 4, hp=10))
    rep = GridnetRepresentation(5, 5)
    vec = np.zeros(25 * 7, dtype=np.int64)
    vec[(2 + 0 * 5) * 7 : (2 + 0 * 5) * 7 + 2] = [MOVE, DOWN]
    vec[(1 + 1 * 5) * 7 : (1 + 1 * 5) * 7 + 2] = [MOVE, RIGHT]
    cmds, dropped = rep.decode_counted(gs, 0, vec)
    assert cmds == [(1, move(DOWN))] and dropped == 1
    # a cell reserved by a pending move of the other player is refused too
    gs2 = _map(_unit(1, "Worker", 0, 2, 0) + _unit(4, "Worker", 1, 3, 1) + _unit(3, "Base", 1, 4, 4, hp=10))
    gs2.issue(1, [(4, move(LEFT))])
    vec2 = np.zeros(25 * 7, dtype=np.int64)
    vec2[2 * 7 : 2 * 7 + 2] = [MOVE, DOWN]
    assert rep.decode_counted(gs2, 0, vec2) == ([], 1)


def test_money_clash_after_the_first_reservation():
    # 3 money: a Worker (1) by the first base is kept, the second base's Worker too (2 <= 3);
    # with 1 money the first is kept unchecked (nothing reserved yet), the second is dropped
    units = _unit(1, "Base", 0, 0, 0, hp=10) + _unit(2, "Base", 0, 3, 3, hp=10) + _unit(3, "Base", 1, 4, 0, hp=10)
    rep = GridnetRepresentation(5, 5)
    vec = np.zeros(25 * 7, dtype=np.int64)
    for c in (0, 3 + 3 * 5):
        vec[c * 7 : c * 7 + 7] = [PRODUCE, 0, 0, 0, DOWN, 3, 0]
    assert len(rep.decode(_map(units, money=3), 0, vec)) == 2
    cmds, dropped = rep.decode_counted(_map(units, money=1), 0, vec)
    assert cmds == [(1, produce(DOWN, "Worker"))] and dropped == 1


def test_noop_and_unproducible_type():
    gs = load_map(SMALL).new_game()
    rep = GridnetRepresentation(4, 4)
    vec = np.zeros(16 * 7, dtype=np.int64)
    assert sorted(rep.decode(gs, 0, vec)) == [
        (4, UnitAction(NONE, 1)),
        (7, UnitAction(NONE, 1)),
        (9, UnitAction(NONE, 1)),
    ]
    vec[5 * 7 : 5 * 7 + 7] = [PRODUCE, 0, 0, 0, RIGHT, 4, 0]  # the base asked for a Light: goes to the engine
    cmds = dict(rep.decode(gs, 0, vec))
    assert cmds[4] == produce(RIGHT, "Light")
    rep_ = gs.issue(0, [(4, cmds[4])])
    assert rep_.illegal == 1 and gs.pending[4].action.type == NONE
    assert rep.decode_counted(gs, 0, np.zeros(5)) == ([], 1)


def test_factory_and_describe():
    rep = representation("gridnet", 16, 16)
    assert len(rep.action_nvec) == 16 * 16 * 7 and rep.mask_size == 16 * 16 * 78
    assert rep.describe()["observation_shape"] == [16, 16, 27]
    assert rep.action_nvec[:7].tolist() == [6, 4, 4, 4, 4, 7, 49]
    assert rep.describe()["cell_nvec"] == [6, 4, 4, 4, 4, 7, 49] and rep.describe()["n_cells"] == 256
    small = GridnetRepresentation(4, 4)
    gs = load_map(SMALL).new_game()
    assert small.encode(gs, 0, 7, UnitAction(ATTACK, -1, 3, 3)).reshape(16, 7)[1].tolist() == [5, 0, 0, 0, 0, 0, 47]
    assert small.encode(gs, 0, 7, move(UP)).reshape(16, 7)[1].tolist() == [1, 0, 0, 0, 0, 0, 0]
    assert small.encode(gs, 0, 7, UnitAction(ATTACK, -1, 3, 3 + 4)) is None


def test_money_planes_are_the_observers_money_as_a_thermometer():
    plain = GridnetRepresentation(5, 5)
    rep = GridnetRepresentation(5, 5, money=True, rotate=True)
    assert rep.observation_shape == (5, 5, 27 + len(MONEY_STEPS)) and "money" not in plain.describe()["options"]
    assert rep.describe()["options"]["money"] is True
    gs = _map(_unit(1, "Base", 0, 1, 1) + _unit(2, "Base", 1, 3, 3), money=5)
    gs.res[1] = 11
    for player, money in ((0, 5), (1, 11)):
        obs = rep.observe(gs, player)
        # the unit planes are the plain layout's, the money planes the same in every cell
        base = plain.observe(gs, player)
        assert np.array_equal(obs[:, :, :27], np.rot90(base, 2) if player == 1 else base)
        want = [float(money >= step) for step in MONEY_STEPS]
        assert (obs[:, :, 27:] == np.array(want, dtype=np.float32)).all()
    gs.res[0] = 40  # beyond the last step: every plane set
    assert rep.observe(gs, 0)[:, :, 27:].all()
    gs.res[0] = 0
    assert not rep.observe(gs, 0)[:, :, 27:].any()


def test_seat_plane_tells_the_two_seats_apart_where_the_rotated_planes_are_alike():
    rep = GridnetRepresentation(8, 8, rotate=True, money=True, seat=True)
    alone = GridnetRepresentation(8, 8, rotate=True, seat=True)
    assert rep.observation_shape == (8, 8, 27 + len(MONEY_STEPS) + 1) and alone.observation_shape == (8, 8, 28)
    assert rep.describe()["options"]["seat"] is True
    assert "seat" not in GridnetRepresentation(8, 8).describe()["options"]
    gs = load_map(map_path("8x8/basesWorkers8x8A.xml")).new_game()
    plain = GridnetRepresentation(8, 8, rotate=True, money=True)
    o0, o1 = rep.observe(gs, 0), rep.observe(gs, 1)
    # the map is the same turned half round: without the plane both seats see one observation
    assert np.array_equal(plain.observe(gs, 0), plain.observe(gs, 1))
    assert np.array_equal(o0[:, :, :-1], plain.observe(gs, 0)) and np.array_equal(o1[:, :, :-1], o0[:, :, :-1])
    assert not o0[:, :, -1].any() and o1[:, :, -1].all()
    assert np.array_equal(alone.observe(gs, 1)[:, :, 27], o1[:, :, -1])


def test_waits_only_decode_as_the_general_path_short_money_included():
    """Rows of waits alone take a shortcut; it drops and keeps exactly what the cell-by-cell path does."""
    units = (
        _unit(1, "Base", 0, 0, 0, hp=10)
        + _unit(2, "Base", 0, 3, 3, hp=10)
        + _unit(3, "Base", 1, 4, 0, hp=10)
        + _unit(4, "Worker", 1, 4, 4)
    )
    rep = GridnetRepresentation(5, 5)
    seen_short = 0
    for money in (0, 1, 2, 5):
        gs = _map(units, money=money)
        gs.issue(0, [(1, produce(DOWN, "Worker"))])
        short = _map(units, money=money)
        short.issue(0, [(1, produce(DOWN, "Worker"))])
        short.res = [0, money]  # less money than the pending production reserves: every command is dropped
        states = [gs, short] + random_states("8x8/basesWorkersBarracks8x8.xml", 6, seed=3, money=money)
        for g in states:
            r = rep if g.width == 5 else GridnetRepresentation(g.width, g.height)
            for p in (0, 1):
                own = r.idle_units(g, p)
                if not own:
                    continue
                rows = [[NONE, 0, 0, 0, 0, 0, 0] for _ in own]
                fast = r.decode_units(g, p, own, rows, skip_waits=True)
                cmds, dropped = r.decode_units(g, p, own, rows, skip_waits=False)
                assert fast == ([], dropped)
                assert len(cmds) + dropped == len(own)
                seen_short += dropped > 0
    assert seen_short > 0
