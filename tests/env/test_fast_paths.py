"""The fast paths of the env checked against literal versions: masks from the engine's legal actions,
observations written whole, a per-block sampler, rewards from the weights of the moment."""

import numpy as np
import pytest

from beclone.engine.actions import ATTACK, NONE, PRODUCE
from beclone.env import rewards as R
from beclone.env.global_repr import GlobalRepresentation
from beclone.env.gridnet import CELL_MASK, GridnetRepresentation
from beclone.env.sampling import sample_masked
from beclone.env.vector import VecEnv
from tests.env.states import MAPS, random_states

MIXED8 = "8x8/melee8x8Mixed6.xml"  # Light, Heavy and Ranged units
MAP8 = "8x8/basesWorkers8x8.xml"


def gridnet_mask_from_legal_actions(rep: GridnetRepresentation, gs, player: int) -> np.ndarray:
    """The GridNet mask built literally: every legal action of every own idle unit, as the engine lists them."""
    m = np.zeros((rep.n_cells, CELL_MASK), dtype=bool)
    flip = rep.rotate and player == 1
    for u in gs.units:
        if u.player != player or not gs.is_idle(u):
            continue
        c = u.x + u.y * gs.width
        cell = m[rep.n_cells - 1 - c if flip else c]
        for a in gs.legal_actions(u, rep.noop_duration):
            cell[a.type] = True
            if a.type == NONE:
                continue
            if a.type == ATTACK:
                dx, dy = a.x - u.x, a.y - u.y
                if flip:
                    dx, dy = -dx, -dy
                cell[29 + (3 + dy) * 7 + 3 + dx] = True
                continue
            d = (a.parameter + 2) % 4 if flip else a.parameter
            cell[(6, 10, 14, 18)[a.type - 1] + d] = True
            if a.type == PRODUCE:
                cell[22 + gs.utt[a.unit_type].id] = True
    return m.reshape(-1)


def global_mask_from_legal_actions(rep: GlobalRepresentation, gs, player: int) -> np.ndarray:
    """The global representation's mask built literally from the engine's legal actions."""
    w, h = rep.width, rep.height
    flip = rep.rotate and player == 1
    xs, ys, types, dirs = set(), set(), set(), set()
    for u in gs.units:
        if u.player != player or not gs.is_idle(u):
            continue
        xs.add(w - 1 - u.x if flip else u.x)
        ys.add(h - 1 - u.y if flip else u.y)
        for a in gs.legal_actions(u, rep.wait_duration):
            parts = rep._encode_parts(gs, u, a)
            if parts is None:
                continue
            types.add(parts[0])
            if parts[0]:
                dirs.add((parts[1] + 2) % 4 if flip else parts[1])
    if not xs:
        xs, ys, types = {0}, {0}, {0}
    dirs = dirs or {0}
    m = np.zeros(rep.mask_size, dtype=bool)
    n_types = len(rep.action_types)
    for x in xs:
        m[x] = True
    for y in ys:
        m[w + y] = True
    for i in types:
        m[w + h + i] = True
    for d in dirs:
        m[w + h + n_types + d] = True
    return m


@pytest.mark.parametrize("map_name", MAPS)
@pytest.mark.parametrize("options", [{}, {"rotate": True, "noop_duration": 4}])
def test_gridnet_masks_read_from_the_board_equal_the_legal_actions(map_name, options):
    for money in (None, 0, 3):
        for gs in random_states(map_name, 15, seed=11, money=money):
            rep = GridnetRepresentation(gs.width, gs.height, **options)
            for p in (0, 1):
                assert np.array_equal(rep.flat_mask(gs, p), gridnet_mask_from_legal_actions(rep, gs, p))


@pytest.mark.parametrize("map_name", MAPS)
@pytest.mark.parametrize("options", [{}, {"full_actions": True}, {"full_actions": True, "rotate": True}])
def test_global_masks_read_from_the_board_equal_the_legal_actions(map_name, options):
    for money in (None, 0, 3):
        for gs in random_states(map_name, 15, seed=12, money=money):
            rep = GlobalRepresentation(gs.width, gs.height, **options)
            for p in (0, 1):
                assert np.array_equal(rep.flat_mask(gs, p), global_mask_from_legal_actions(rep, gs, p))


@pytest.mark.parametrize("options", [{"full_actions": True}, {"full_actions": True, "rotate": True}, {}])
def test_global_masks_through_whole_games_equal_the_legal_actions(options):
    """One representation and one game object cycle after cycle (melee and ranged attackers, producers,
    harvesters), every cycle checked for both players."""
    import random

    from beclone.engine.maps import load_map

    checked = 0
    for map_name in (MIXED8, MAP8):
        gs = load_map(map_name).new_game(seed=5)
        rep = GlobalRepresentation(gs.width, gs.height, **options)
        rng = random.Random(5)
        while gs.time < 300 and not gs.gameover():
            for p in (0, 1):
                checked += gs.idle_count(p)
                assert np.array_equal(rep.flat_mask(gs, p), global_mask_from_legal_actions(rep, gs, p))
                gs.issue(p, [(u.id, rng.choice(gs.legal_actions(u))) for u in gs.idle_units(p) if rng.random() < 0.3])
            gs.cycle()
    assert checked > 600


@pytest.mark.parametrize(
    "map_name,rep,options",
    [
        (MIXED8, "gridnet", {}),
        (MIXED8, "gridnet", {"rotate": True}),
        (MAP8, "gridnet", {"rotate": True}),
        (MAP8, "gridnet", {"v060_piles": True}),
        (MAP8, "gridnet", {"rotate": True, "money": True}),
        (MAP8, "gridnet", {"rotate": True, "money": True, "seat": True}),
        (MIXED8, "gridnet", {"seat": True}),
        (MIXED8, "global", {"full_actions": True, "n_classes": 10}),
        (MAP8, "global", {"full_actions": True}),
    ],
)
def test_incremental_rows_equal_rows_built_from_scratch(map_name, rep, options):
    # n_classes=10 has too many cell patterns for the pattern table: the plane-by-plane path is used
    v = VecEnv(map_name, num_envs=2, representation=rep, repr_options=options, opponent=None, max_cycles=120)
    rng = np.random.default_rng(2)
    obs, masks = v.reset(seed=2)
    for _ in range(250):
        obs, masks, *_ = v.step(sample_masked(rng, masks, v.action_nvec))
        for row in range(v.num_rows):
            gs = v.game_states()[int(v.env_index[row])]
            seat = int(v.seats[row])
            assert np.array_equal(obs[row], v.representation.observe(gs, seat))
            if rep == "gridnet":
                expect = gridnet_mask_from_legal_actions(v.representation, gs, seat)
            else:
                expect = global_mask_from_legal_actions(v.representation, gs, seat)
            assert np.array_equal(masks[row], expect)


def test_incremental_masks_stay_exact_when_the_pattern_table_restarts():
    """Pattern ids are renumbered whenever the table starts afresh: a cell shown under an old id is rewritten."""
    import functools

    v = VecEnv(MIXED8, num_envs=2, representation="gridnet", opponent=None, max_cycles=150)
    rep = v.representation
    rep.forget_mask_patterns = functools.partial(GridnetRepresentation.forget_mask_patterns, rep, 3)
    rng = np.random.default_rng(3)
    obs, masks = v.reset(seed=3)
    generations = rep._generation
    for _ in range(200):
        obs, masks, *_ = v.step(sample_masked(rng, masks, v.action_nvec))
        for row in range(v.num_rows):
            gs = v.game_states()[int(v.env_index[row])]
            assert np.array_equal(masks[row], gridnet_mask_from_legal_actions(rep, gs, int(v.seats[row])))
    assert rep._generation > generations + 10


def test_incremental_masks_stay_exact_when_the_seat_caches_start_afresh(monkeypatch):
    """A seat's cache of situations is emptied when it grows past its bound, the generation's mark kept."""
    import beclone.env.gridnet as gridnet

    monkeypatch.setattr(gridnet, "_MAX_CACHED", 4)
    v = VecEnv(MAP8, num_envs=2, representation="gridnet", opponent=None, max_cycles=150)
    rep = v.representation
    rng = np.random.default_rng(4)
    obs, masks = v.reset(seed=4)
    for _ in range(150):
        obs, masks, *_ = v.step(sample_masked(rng, masks, v.action_nvec))
        for row in range(v.num_rows):
            gs = v.game_states()[int(v.env_index[row])]
            assert np.array_equal(masks[row], gridnet_mask_from_legal_actions(rep, gs, int(v.seats[row])))
            assert len(v._seat_rows[row].cache) <= 4 + 2  # the bound, the mark and the entry that crossed it


def sample_by_blocks(rng, masks, period):
    """The sampler's contract, written block by block: one draw of a block's width per sampled block."""
    rows, size = masks.shape
    nvec_block = period
    width = sum(nvec_block)
    n_blocks = size // width
    out = np.zeros((rows, n_blocks, len(nvec_block)), dtype=np.int64)
    sampled = [
        (r, b) for r in range(rows) for b in range(n_blocks) if masks[r, b * width : b * width + nvec_block[0]].any()
    ]
    if n_blocks == 1:
        sampled = [(r, 0) for r in range(rows)]
    draws = rng.random((len(sampled), width))
    for (r, b), noise in zip(sampled, draws):
        allowed = masks[r, b * width : (b + 1) * width]
        start = 0
        for k, n in enumerate(nvec_block):
            part = allowed[start : start + n]
            out[r, b, k] = int(np.argmax(np.where(part, noise[start : start + n] + 1.0, 0.0)))
            start += n
    return out.reshape(rows, -1)


@pytest.mark.parametrize("block,repeats", [((6, 4, 4, 4, 4, 7, 49), 5), ((3, 9), 4), ((5, 3, 4, 2), 1), ((9, 2), 3)])
def test_sample_masked_matches_the_block_by_block_contract(block, repeats):
    nvec = np.tile(np.array(block), repeats)
    gen = np.random.default_rng(4)
    for trial in range(40):
        masks = gen.random((3, int(nvec.sum()))) < gen.random() * 0.4
        if trial % 3 == 0:
            masks = np.asfortranarray(masks)
        got = sample_masked(np.random.default_rng(trial), masks, nvec)
        assert np.array_equal(got, sample_by_blocks(np.random.default_rng(trial), np.asarray(masks), block))


def test_rewards_follow_weights_changed_in_place():
    v = VecEnv(MAP8, num_envs=2, representation="gridnet", opponent=None, max_cycles=300)
    rng = np.random.default_rng(0)
    obs, masks = v.reset(seed=0)
    seen = 0
    for step in range(200):
        if step == 100:
            v.weights[:] = np.arange(1, R.N_COMPONENTS + 1, dtype=np.float32)
        obs, masks, rewards, dones, info = v.step(sample_masked(rng, masks, v.action_nvec))
        expect = [float(c @ v.weights) for c in info["reward_components"]]
        assert np.array_equal(rewards, np.array(expect, dtype=np.float32))
        seen += bool(rewards.any())
    assert seen > 0


def _game_snapshot(gs):
    units = [(u.id, u.type.name, u.player, u.x, u.y, u.hp, u.resources) for u in gs.units]
    pending = sorted((uid, str(a.action), a.time, a.finish) for uid, a in gs.pending.items())
    return gs.time, list(gs.res), units, pending, [vars(s) for s in gs.stats]


@pytest.mark.parametrize("rep,opponent", [("gridnet", None), ("gridnet", "WorkerRush"), ("global", None)])
def test_skipping_one_cycle_waits_leaves_the_same_games(rep, opponent):
    runs = []
    for skip in (True, False):
        v = VecEnv(MAP8, num_envs=2, representation=rep, opponent=opponent, max_cycles=200, seed=9)
        if not skip:  # the representations' runner path then issues one-cycle waits as decode_counted lists them
            if rep == "gridnet":
                assert v.representation._skip_waits
                v.representation._skip_waits = False
            else:
                assert v.representation._skip_wait
                v.representation._skip_wait = False
        rng = np.random.default_rng(9)
        obs, masks = v.reset(seed=9)
        trace = []
        for _ in range(300):
            obs, masks, rewards, dones, info = v.step(sample_masked(rng, masks, v.action_nvec))
            trace.append((obs.tobytes(), masks.tobytes(), rewards.tolist(), info["invalid"].tolist()))
            trace.append([_game_snapshot(gs) for gs in v.game_states()])
        runs.append(trace)
    assert runs[0] == runs[1]
