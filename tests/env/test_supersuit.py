import numpy as np
import pytest

from beclone.env.vector import supersuit_vec_env


def test_supersuit_vector_env_runs_episodes():
    v = supersuit_vec_env(3, map="4x4/basesWorkers4x4.xml", max_cycles=20)
    assert v.num_envs == 6
    assert v.seats.tolist() == [0, 1, 0, 1, 0, 1] and v.env_index.tolist() == [0, 0, 1, 1, 2, 2]
    obs, info = v.reset(seed=0)
    assert obs["observation"].shape == (6, 4, 4, 35)
    assert isinstance(obs["action_mask"], tuple) and obs["action_mask"][0].shape == (6, 4)
    for _ in range(20):
        a = np.stack([v.action_space.sample() for _ in range(v.num_envs)])
        obs, r, term, trunc, infos = v.step(a)
    assert trunc.all() and isinstance(infos, list) and "reward_components" in infos[0]
    v.close()


def test_supersuit_against_a_bot_and_refusals():
    v = supersuit_vec_env(2, map="4x4/basesWorkers4x4.xml", opponent="Idle")
    assert v.num_envs == 2 and v.seats.tolist() == [0, 0]
    with pytest.raises(ValueError, match="num_cpus"):
        supersuit_vec_env(4, num_cpus=2, map="4x4/basesWorkers4x4.xml")


def test_own_runner_with_supersuits_interface_gives_the_same_games():
    from beclone.env.vector import SuperSuitStyleVecEnv, VecEnv

    ours = SuperSuitStyleVecEnv(VecEnv("4x4/basesWorkers4x4.xml", num_envs=3, opponent=None, max_cycles=20))
    theirs = supersuit_vec_env(3, map="4x4/basesWorkers4x4.xml", max_cycles=20)
    o1, i1 = ours.reset(seed=0)
    o2, i2 = theirs.reset(seed=0)
    assert ours.num_envs == theirs.num_envs == 6 and ours.seats.tolist() == theirs.seats.tolist()
    assert o1["observation"].shape == o2["observation"].shape
    assert [m.shape for m in o1["action_mask"]] == [m.shape for m in o2["action_mask"]]
    assert ours.action_space == theirs.action_space
    assert isinstance(i1, list) and len(i1) == 6
    ours.action_space.seed(1)
    for t in range(20):
        # copy j of both runners plays the game seeded 0 + j: the same actions give the same games
        assert np.array_equal(o1["observation"], o2["observation"])
        assert all(np.array_equal(a, b) for a, b in zip(o1["action_mask"], o2["action_mask"]))
        a = np.stack([ours.action_space.sample(mask=tuple(m[r] for m in o1["action_mask"])) for r in range(6)])
        o1, r1, term1, trunc1, infos1 = ours.step(a)
        o2, r2, term2, trunc2, infos2 = theirs.step(a)
        assert np.array_equal(r1, r2)
        assert np.array_equal(term1, term2) and np.array_equal(trunc1, trunc2)
        # (on the step that ends a game SuperSuit hands out the next game's reset infos instead)
        for x, y in zip(infos1, infos2) if t < 19 else ():
            assert np.array_equal(x["reward_components"], y["reward_components"]) and x["invalid"] == y["invalid"]
    assert trunc1.all() and trunc2.all() and not term1.any()
    assert all("episode" in i for i in infos1)
