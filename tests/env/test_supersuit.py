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
