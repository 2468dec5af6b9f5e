import numpy as np
import pytest
import supersuit as ss

import beclone.env as benv
from beclone.env.sampling import sample_masked
from beclone.env.supersuit import SuperSuitStyleVecEnv, supersuit_vec_env
from beclone.env.vector import VecEnv

MAP4 = "4x4/basesWorkers4x4.xml"
MAP8 = "8x8/basesWorkers8x8.xml"


def test_the_readme_recipe_batches_flat_masks_that_the_sampler_reads():
    env = benv.parallel_env(map=MAP8, representation="gridnet", max_cycles=40)
    venv = ss.pettingzoo_env_to_vec_env_v1(env)
    venv = ss.concat_vec_envs_v1(venv, 3, num_cpus=0, base_class="gymnasium")
    obs, infos = venv.reset(seed=5)
    assert venv.num_envs == 6 and isinstance(infos, list)
    assert obs["observation"].shape == (6, 8, 8, 27)
    assert obs["action_mask"].shape == (6, 8 * 8 * 78) and obs["action_mask"].dtype == np.int8
    # row 2j + s is seat s of copy j, which plays the game seeded 5 + j: the same as a lone env with that seed
    lone = benv.parallel_env(map=MAP8, representation="gridnet", max_cycles=40)
    lone_obs, _ = lone.reset(seed=6)
    assert np.array_equal(obs["observation"][2], lone_obs["player_0"]["observation"])
    assert np.array_equal(obs["action_mask"][3], lone_obs["player_1"]["action_mask"])
    rng = np.random.default_rng(0)
    nvec = venv.action_space.nvec
    ended = 0
    for _ in range(40):
        a = sample_masked(rng, obs["action_mask"], nvec)
        obs, rewards, terms, truncs, infos = venv.step(a)
        assert rewards.shape == (6,) and all("reward_components" in i for i in infos)
        ended += int((terms | truncs).sum())
    assert ended == 6  # every game reached its cycle limit once (and was reset)
    venv.close()


def test_the_tuple_layout_goes_through_supersuit_too():
    env = benv.parallel_env(map=MAP4, representation="gridnet", max_cycles=10, mask_layout="tuple")
    venv = ss.concat_vec_envs_v1(ss.pettingzoo_env_to_vec_env_v1(env), 2, num_cpus=0, base_class="gymnasium")
    obs, _ = venv.reset(seed=0)
    assert isinstance(obs["action_mask"], tuple) and len(obs["action_mask"]) == 16 * 7
    flat = np.concatenate(obs["action_mask"], axis=1)
    lone = benv.parallel_env(map=MAP4, representation="gridnet", max_cycles=10)
    lone_obs, _ = lone.reset(seed=0)
    assert np.array_equal(flat[0], lone_obs["player_0"]["action_mask"])
    for _ in range(10):
        obs, *_ = venv.step(
            sample_masked(np.random.default_rng(1), np.concatenate(obs["action_mask"], axis=1), venv.action_space.nvec)
        )
    venv.close()


def test_supersuit_helper_runs_episodes_and_keeps_seat_bookkeeping():
    v = supersuit_vec_env(3, map=MAP4, max_cycles=20)
    assert v.num_envs == 6
    assert v.seats.tolist() == [0, 1, 0, 1, 0, 1] and v.env_index.tolist() == [0, 0, 1, 1, 2, 2]
    obs, info = v.reset(seed=0)
    assert obs["observation"].shape == (6, 4, 4, 35)
    assert obs["action_mask"].shape == (6, 4 + 4 + 4 + 4)
    for _ in range(20):
        a = np.stack([v.action_space.sample() for _ in range(v.num_envs)])
        obs, r, term, trunc, infos = v.step(a)
    assert trunc.all() and isinstance(infos, list) and "reward_components" in infos[0]
    v.close()


def test_supersuit_against_a_bot_and_refusals():
    v = supersuit_vec_env(2, map=MAP4, opponent="Idle")
    assert v.num_envs == 2 and v.seats.tolist() == [0, 0]
    v.close()
    with pytest.raises(ValueError, match="num_envs"):
        supersuit_vec_env(0, map=MAP4)
    with pytest.raises(ValueError, match="base_class"):
        supersuit_vec_env(2, map=MAP4, base_class="rllib")
    with pytest.raises(ValueError, match="mask_layout"):
        SuperSuitStyleVecEnv(VecEnv(MAP4, num_envs=1), mask_layout="nested")


@pytest.mark.parametrize("layout", ["flat", "tuple"])
def test_own_runner_with_supersuits_interface_gives_the_same_games(layout):
    ours = SuperSuitStyleVecEnv(VecEnv(MAP4, num_envs=3, opponent=None, max_cycles=20), mask_layout=layout)
    theirs = supersuit_vec_env(3, map=MAP4, max_cycles=20, mask_layout=layout)
    o1, i1 = ours.reset(seed=0)
    o2, i2 = theirs.reset(seed=0)
    assert ours.num_envs == theirs.num_envs == 6 and ours.seats.tolist() == theirs.seats.tolist()
    assert o1["observation"].shape == o2["observation"].shape
    if layout == "tuple":
        assert [m.shape for m in o1["action_mask"]] == [m.shape for m in o2["action_mask"]]
    assert ours.action_space == theirs.action_space
    assert isinstance(i1, list) and len(i1) == 6

    def flat(m):
        return np.concatenate(m, axis=1) if isinstance(m, tuple) else m

    ours.action_space.seed(1)
    for t in range(20):
        # copy j of both runners plays the game seeded 0 + j: the same actions give the same games
        assert np.array_equal(o1["observation"], o2["observation"])
        assert np.array_equal(flat(o1["action_mask"]), flat(o2["action_mask"]))
        a = np.stack([ours.action_space.sample(mask=flat(o1["action_mask"])[r]) for r in range(6)])
        o1, r1, term1, trunc1, infos1 = ours.step(a)
        o2, r2, term2, trunc2, infos2 = theirs.step(a)
        assert np.array_equal(r1, r2)
        assert np.array_equal(term1, term2) and np.array_equal(trunc1, trunc2)
        # (on the step that ends a game SuperSuit hands out the next game's reset infos instead)
        for x, y in zip(infos1, infos2) if t < 19 else ():
            assert np.array_equal(x["reward_components"], y["reward_components"]) and x["invalid"] == y["invalid"]
    assert trunc1.all() and trunc2.all() and not term1.any()
    assert all("episode" in i for i in infos1)


def _trace(venv, steps: int) -> np.ndarray:
    """The observations of every row over ``steps`` steps of no-op actions (the bot's moves make the games)."""
    obs, _ = venv.reset(seed=3)
    out = [obs["observation"]]
    noop = np.zeros((venv.num_envs, len(venv.action_space.nvec)), dtype=np.int64)
    for _ in range(steps):
        obs, *_ = venv.step(noop)
        out.append(obs["observation"])
    venv.close()
    return np.stack(out, axis=1)  # (rows, steps + 1, ...)


def test_two_worker_processes_play_distinct_reproducible_games_in_the_documented_order():
    opts = dict(map=MAP8, representation="gridnet", opponent="RandomBiased", max_cycles=100)
    two = _trace(supersuit_vec_env(8, num_cpus=2, **opts), 25)
    again = _trace(supersuit_vec_env(8, num_cpus=2, **opts), 25)
    one = _trace(supersuit_vec_env(8, num_cpus=0, **opts), 25)
    assert two.shape[0] == 8
    assert len({two[k].tobytes() for k in range(8)}) == 8  # 8 copies, 8 distinct games
    assert np.array_equal(two, again)  # the same seed twice: the same games
    assert np.array_equal(two, one)  # row k is copy k, seeded 3 + k, whatever the number of processes
    lone = benv.parallel_env(**opts)
    o, _ = lone.reset(seed=3 + 5)
    assert np.array_equal(two[5, 0], o["player_0"]["observation"])


def test_supersuits_own_split_over_processes_repeats_games():
    # what supersuit_vec_env mends: process i's copy j plays seed + i + j, so 8 copies on 2 processes play 5 games
    env = benv.parallel_env(map=MAP8, representation="gridnet", opponent="RandomBiased", max_cycles=100)
    venv = ss.concat_vec_envs_v1(ss.pettingzoo_env_to_vec_env_v1(env), 8, num_cpus=2, base_class="gymnasium")
    trace = _trace(venv, 25)
    assert len({trace[k].tobytes() for k in range(8)}) == 5


def test_worker_processes_give_per_row_infos_and_copies_the_next_step_keeps():
    v = supersuit_vec_env(3, num_cpus=2, map=MAP4, max_cycles=6)
    assert v.num_envs == 6 and v.env_index.tolist() == [0, 0, 1, 1, 2, 2]
    obs, infos = v.reset(seed=0)
    assert isinstance(infos, list) and len(infos) == 6 and all("reward_components" in i for i in infos)
    first = obs["observation"].copy()
    rng = np.random.default_rng(0)
    ended = 0
    for _ in range(6):
        a = sample_masked(rng, obs["action_mask"], v.action_space.nvec)
        new, r, term, trunc, infos = v.step(a)
        assert len(infos) == 6 and r.shape == (6,) and term.dtype == bool
        ended += int((term | trunc).sum())
        obs = new
    assert ended == 6  # every copy reached its cycle limit once
    # the reset observation handed out before is not overwritten by the worker's later writes
    lone = benv.parallel_env(map=MAP4, max_cycles=6)
    assert np.array_equal(first[4], lone.reset(seed=2)[0]["player_0"]["observation"])
    v.close()


def test_out_of_range_actions_reach_the_workers_unchanged():
    # 257 would read 1 (a move) if narrowed to int8; it must stay out of range, as in one process
    bad = np.full((4, 4 * 4 * 7), 257, dtype=np.int64)
    invalid = []
    for cpus in (0, 2):
        v = supersuit_vec_env(2, num_cpus=cpus, map=MAP4, representation="gridnet", max_cycles=6)
        v.reset(seed=0)
        _, _, _, _, infos = v.step(bad)
        invalid.append([i["invalid"] for i in infos])
        v.close()
    assert invalid[0] == invalid[1] and min(invalid[0]) > 0
