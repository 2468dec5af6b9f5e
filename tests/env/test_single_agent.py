import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from beclone.env import SingleAgentEnv

MAP = "4x4/baseTwoWorkersMaxResources4x4.xml"


@pytest.mark.parametrize("rep", ["global", "gridnet"])
def test_gymnasium_env_checker(rep):
    env = SingleAgentEnv(opponent="Idle", map=MAP, representation=rep, max_cycles=100)
    check_env(env, skip_render_check=True)


def test_episode_with_masked_actions_and_harvest_reward():
    env = SingleAgentEnv(opponent="Idle", map=MAP, max_cycles=200)
    obs, info = env.reset(seed=3)
    assert obs.shape == env.observation_space.shape
    assert np.array_equal(info["action_mask"], env.action_masks())
    total, steps, done, from_components = 0.0, 0, False, 0.0
    rng = np.random.default_rng(0)
    while not done:
        mask = env.action_masks()
        parts = np.split(mask, np.cumsum(env.action_space.nvec)[:-1])
        a = [rng.choice(np.flatnonzero(p)) for p in parts]
        obs, r, term, trunc, info = env.step(a)
        total += r
        from_components += float(info["reward_components"] @ env.env.weights)
        steps += 1
        done = term or trunc
    assert trunc and steps == 200
    assert isinstance(r, float)
    assert total == pytest.approx(from_components)


def test_seat_one_and_render():
    env = SingleAgentEnv(opponent="Idle", seat=1, map=MAP, render_mode="ansi")
    obs, _ = env.reset(seed=0)
    assert env.agent == "player_1"
    assert isinstance(env.render(), str)
    with pytest.raises(ValueError):
        SingleAgentEnv(opponent=None, map=MAP)
