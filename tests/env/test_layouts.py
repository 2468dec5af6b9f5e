"""Mask layouts of the parallel env, the sampler that reads both, and the gym-microrts preset."""

import numpy as np
import pytest
from gymnasium import spaces

import beclone.env as benv
from beclone.env import rewards as R
from beclone.env.sampling import MaskedMultiDiscrete, flat_mask_of, sample_action, sample_masked

MAP8 = "8x8/basesWorkers8x8.xml"


def _play(env, steps, seed=0):
    """Step with random legal actions; keep every observation handed out, and a copy of it taken at once."""
    obs, _ = env.reset(seed=seed)
    kept = [obs]
    copies = [_copy(obs)]
    rng = np.random.default_rng(seed)
    for _ in range(steps):
        if not env.agents:
            break
        nvec = env.action_space(env.agents[0]).nvec
        acts = {a: sample_action(rng, obs[a]["action_mask"], nvec) for a in env.agents}
        obs, *_ = env.step(acts)
        kept.append(obs)
        copies.append(_copy(obs))
    return kept, copies


def _copy(obs):
    out = {}
    for a, o in obs.items():
        m = o["action_mask"]
        out[a] = (o["observation"].copy(), tuple(x.copy() for x in m) if isinstance(m, tuple) else m.copy())
    return out


def _same(a, b) -> bool:
    if isinstance(a, tuple):
        return len(a) == len(b) and all(np.array_equal(x, y) for x, y in zip(a, b))
    return np.array_equal(a, b)


@pytest.mark.parametrize("rep", ["gridnet", "global"])
@pytest.mark.parametrize("layout", ["flat", "tuple"])
def test_masks_are_the_representations_and_never_rewritten_by_later_steps(rep, layout):
    env = benv.parallel_env(map=MAP8, representation=rep, mask_layout=layout, max_cycles=200)
    kept, copies = _play(env, 150, seed=1)
    for obs, snap in zip(kept, copies):
        for a in obs:
            assert np.array_equal(obs[a]["observation"], snap[a][0])
            assert _same(obs[a]["action_mask"], snap[a][1])
    # the last ones are what the representation computes from the game
    gs = env.gs
    r = env.representation
    for a, o in kept[-1].items():
        seat = int(a[-1])
        assert np.array_equal(o["observation"], r.observe(gs, seat))
        m = o["action_mask"]
        if layout == "flat":
            assert m.dtype == np.int8 and m.shape == (r.mask_size,)
            assert np.array_equal(m.astype(bool), r.flat_mask(gs, seat))
        else:
            assert isinstance(m, tuple) and len(m) == len(r.action_nvec) and all(x.dtype == np.int8 for x in m)
            assert [len(x) for x in m] == [int(n) for n in r.action_nvec]
            assert _same(m, r.masks(gs, seat))
            assert len({id(x.base) for x in m}) == 1  # views of one buffer, made for this observation
        assert env.observation_space(a).contains(o)


def test_the_sampler_takes_either_layout_and_draws_only_legal_entries():
    env = benv.parallel_env(map=MAP8, representation="gridnet", mask_layout="tuple")
    obs, _ = env.reset(seed=0)
    nvec = env.action_space("player_0").nvec
    tup = obs["player_0"]["action_mask"]
    flat = flat_mask_of(tup, nvec)
    assert np.array_equal(flat, np.concatenate(tup))
    a = sample_action(np.random.default_rng(5), tup, nvec)
    b = sample_action(np.random.default_rng(5), flat, nvec)
    assert np.array_equal(a, b)
    assert np.array_equal(sample_masked(np.random.default_rng(5), flat[None], nvec)[0], a)
    offsets = np.concatenate([[0], np.cumsum(nvec)[:-1]])
    live = flat.reshape(-1, 78).any(axis=1)
    for s in range(30):
        act = sample_action(np.random.default_rng(s), flat, nvec).reshape(-1, 7)
        entries = act + offsets.reshape(-1, 7)
        cells = flat.reshape(-1, 78)
        for c in np.flatnonzero(live):  # a cell holding an own idle unit: each component drawn from its mask
            assert all(
                cells[c, entries[c, k] - 78 * c] for k in range(7) if cells[c, offsets[k] : offsets[k] + nvec[k]].any()
            )
        assert not act[~live].any()  # elsewhere 0
    with pytest.raises(ValueError, match="entries"):
        flat_mask_of(flat[:-1], nvec)
    with pytest.raises(ValueError, match="one array per component"):
        flat_mask_of(tup[:-1], nvec)


def test_the_sampler_is_uniform_over_the_allowed_entries():
    nvec = np.array([4, 3])
    mask = np.array([0, 1, 0, 1, 1, 1, 1], dtype=np.int8)
    rng = np.random.default_rng(0)
    draws = np.array([sample_action(rng, mask, nvec) for _ in range(4000)])
    first = np.bincount(draws[:, 0], minlength=4) / len(draws)
    second = np.bincount(draws[:, 1], minlength=3) / len(draws)
    assert first[0] == first[2] == 0 and abs(first[1] - 0.5) < 0.03
    assert np.all(np.abs(second - 1 / 3) < 0.03)
    none = sample_action(rng, np.array([0, 0, 0, 0, 0, 1, 0], dtype=np.int8), nvec)
    assert none.tolist() == [0, 1]  # a component that allows nothing gives 0, the others still draw
    block = np.tile(nvec, 2)
    two = sample_action(rng, np.tile(np.array([0, 0, 0, 0, 0, 1, 0], dtype=np.int8), 2), block)
    assert two.tolist() == [0, 0, 0, 0]  # a repeated block whose first component allows nothing is not drawn


def test_the_action_space_samples_both_layouts_reproducibly():
    space = MaskedMultiDiscrete(np.array([6, 4, 4, 4, 4, 7, 49] * 16))
    assert isinstance(space, spaces.MultiDiscrete) and space == spaces.MultiDiscrete(space.nvec)
    env = benv.parallel_env(map="4x4/basesWorkers4x4.xml", representation="gridnet")
    obs, _ = env.reset(seed=0)
    flat = obs["player_0"]["action_mask"]
    tup = tuple(np.split(flat, np.cumsum(space.nvec)[:-1]))
    space.seed(3)
    a = space.sample(mask=flat)
    space.seed(3)
    b = space.sample(mask=tup)
    assert np.array_equal(a, b) and a.dtype == space.dtype and space.contains(a)
    space.seed(3)
    assert space.contains(space.sample())  # without a mask: gymnasium's own draw


def test_bad_mask_layout_is_refused():
    with pytest.raises(ValueError, match="mask_layout"):
        benv.parallel_env(map=MAP8, mask_layout="nested")


def test_gym_microrts_preset_sets_what_its_models_read():
    env = benv.parallel_env(map="16x16/basesWorkers16x16.xml", compat="gym-microrts-0.6.0")
    rep = env.representation
    assert rep.name == "gridnet" and rep.v060_piles and rep.egocentric and not rep.rotate
    assert env.utt == 1 and env.conflicts == "cancel-both" and env.max_cycles == 2000 and not env.partial
    assert env.gs is None
    assert np.array_equal(env.weights, R.weight_vector(R.GYM_MICRORTS_WEIGHTS))
    obs, _ = env.reset(seed=0)
    assert obs["player_0"]["observation"].shape == (16, 16, 27)
    assert obs["player_0"]["action_mask"].shape == (16 * 16 * 78,)
    # player 1's view marks resource piles as "self" (gym-microrts 0.6.0's encoding)
    gs = env.gs
    pile = next(u for u in gs.units if u.type.is_resource)
    planes = obs["player_1"]["observation"][pile.y, pile.x]
    assert planes[10:13].tolist() == [0, 1, 0]
    assert obs["player_0"]["observation"][pile.y, pile.x][10:13].tolist() == [1, 0, 0]
    assert gs.utt.version == 1
    # options that agree with the preset are accepted, others refused
    benv.parallel_env(map=MAP8, compat="gym-microrts-0.6.0", utt=1, repr_options={"v060_piles": True})
    with pytest.raises(ValueError, match="sets utt=1"):
        benv.parallel_env(map=MAP8, compat="gym-microrts-0.6.0", utt=2)
    with pytest.raises(ValueError, match="v060_piles"):
        benv.parallel_env(map=MAP8, compat="gym-microrts-0.6.0", repr_options={"v060_piles": False})
    with pytest.raises(ValueError, match="representation"):
        benv.parallel_env(map=MAP8, compat="gym-microrts-0.6.0", representation="global")
    with pytest.raises(ValueError, match="compat must be one of"):
        benv.parallel_env(map=MAP8, compat="gym-microrts-0.7")
