import pickle

import numpy as np
import pytest
from gymnasium import spaces
from gymnasium.vector.utils import (
    concatenate,
    create_empty_array,
    create_shared_memory,
    iterate,
    read_from_shared_memory,
    write_to_shared_memory,
)

import beclone.env as benv
from beclone.env.sampling import MaskedMultiDiscrete
from beclone.env.spaces import ObservationDict


def _spaces(mask_layout="flat"):
    env = benv.parallel_env(map="4x4/basesWorkers4x4.xml", representation="gridnet", mask_layout=mask_layout)
    ours = env.observation_space("player_0")
    plain = spaces.Dict(dict(ours.spaces))  # the same subspaces, gymnasium's generic batching
    return env, ours, plain


def _observations(env, n):
    obs, _ = env.reset(seed=0)
    rng = np.random.default_rng(0)
    out = []
    for _ in range(n):
        o = obs["player_0"]
        out.append({"observation": o["observation"] * rng.random(), "action_mask": o["action_mask"].copy()})
        out[-1]["action_mask"][rng.integers(len(out[-1]["action_mask"]))] ^= 1
    return out


def test_the_env_space_is_an_observation_dict_equal_to_the_plain_dict():
    env, ours, plain = _spaces()
    assert type(ours) is ObservationDict and ours == plain and plain == ours
    assert env.observation_space("player_1") is env.observation_space("player_1")
    back = pickle.loads(pickle.dumps(ours))
    assert back == ours and type(back) is ObservationDict
    obs, _ = env.reset(seed=0)
    assert obs["player_0"] in ours


def test_batching_gives_what_gymnasiums_generic_batching_gives():
    env, ours, plain = _spaces()
    items = _observations(env, 5)
    a = create_empty_array(ours, n=5)
    b = create_empty_array(plain, n=5)
    assert a.keys() == b.keys() and all(a[k].shape == b[k].shape and a[k].dtype == b[k].dtype for k in a)
    assert all(not a[k].any() for k in a)  # np.zeros by default, as gymnasium's
    assert create_empty_array(ours, n=2, fn=np.ones)["action_mask"].all()
    got = concatenate(ours, items, a)
    want = concatenate(plain, items, b)
    for k in want:
        assert got[k] is a[k]  # filled in place
        assert np.array_equal(got[k], want[k]) and got[k].dtype == want[k].dtype
    rows = list(iterate(ours, got))
    assert len(rows) == 5
    for r, w in zip(rows, iterate(plain, want)):
        assert r.keys() == w.keys() and all(np.array_equal(r[k], w[k]) for k in r)
    # a generator of items works too
    again = concatenate(ours, (i for i in items), create_empty_array(ours, n=5))
    assert np.array_equal(again["observation"], want["observation"])


def test_shared_memory_writes_match_gymnasiums():
    env, ours, plain = _spaces()
    items = _observations(env, 3)
    mem = create_shared_memory(ours, n=3)
    for i, item in enumerate(items):
        write_to_shared_memory(ours, i, item, mem)
    got = read_from_shared_memory(ours, mem, n=3)
    want = concatenate(plain, items, create_empty_array(plain, n=3))
    assert all(np.array_equal(got[k], want[k]) for k in want)


def test_wrong_shapes_are_refused_not_broadcast():
    env, ours, _ = _spaces()
    items = _observations(env, 2)
    items[1] = {"observation": items[1]["observation"][:2], "action_mask": items[1]["action_mask"]}
    with pytest.raises(ValueError, match="observation 1 has shape"):
        concatenate(ours, items, create_empty_array(ours, n=2))
    with pytest.raises(ValueError, match="3 action_mask for a batch of 2"):
        concatenate(ours, _observations(env, 3), create_empty_array(ours, n=2))
    mem = create_shared_memory(ours, n=2)
    with pytest.raises(ValueError, match="observation has shape"):
        write_to_shared_memory(ours, 0, items[1], mem)
    nvec = MaskedMultiDiscrete([3, 4])
    with pytest.raises(ValueError, match="actions 0 has shape"):
        concatenate(nvec, [np.zeros(3, np.int64)], create_empty_array(nvec, n=1))


def test_tuple_masks_take_gymnasiums_generic_batching():
    env, ours, plain = _spaces("tuple")
    obs, _ = env.reset(seed=0)
    items = [obs["player_0"], obs["player_1"]]
    got = concatenate(ours, items, create_empty_array(ours, n=2))
    want = concatenate(plain, items, create_empty_array(plain, n=2))
    assert isinstance(got["action_mask"], tuple) and len(got["action_mask"]) == len(want["action_mask"])
    assert all(np.array_equal(x, y) for x, y in zip(got["action_mask"], want["action_mask"]))
    rows = list(iterate(ours, got))
    assert len(rows) == 2 and np.array_equal(rows[1]["observation"], obs["player_1"]["observation"])


def test_actions_concatenate_into_the_space_dtype():
    space = MaskedMultiDiscrete([3, 4, 5])
    out = create_empty_array(space, n=2)
    got = concatenate(space, [np.array([1, 2, 3], np.int8), np.array([2, 3, 4], np.int8)], out)
    assert got is out and got.dtype == space.dtype and got.tolist() == [[1, 2, 3], [2, 3, 4]]
    rows = np.array([[0, 1, 2], [2, 0, 1]], np.int8)  # the rows of an array, as SuperSuit's workers get them
    assert concatenate(space, rows, create_empty_array(space, n=2)).tolist() == rows.tolist()
