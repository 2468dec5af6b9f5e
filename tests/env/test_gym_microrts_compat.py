"""``compat="gym-microrts-0.6.0"``: a recorded gym-microrts 0.6.0 self-play game reads the same here.

The fixture (``tests/data/gym_microrts/``) was recorded with gym-microrts 0.6.0 itself, through its
public ``MicroRTSGridModeVecEnv`` (``benchmarks/gym_microrts_record.py`` made it): per step, both
players' observations and masks before the step, the actions sent and the six raw rewards after it.
Replaying those actions through our env with the preset gives, element for element, the same
observations, masks and reward components; with our own defaults the observations differ.
"""

from pathlib import Path

import numpy as np
import pytest

import beclone.env as benv
from beclone.env import rewards as R

FIXTURES = sorted((Path(__file__).resolve().parents[1] / "data" / "gym_microrts").glob("*.npz"))


def _load(path):
    data = np.load(path)
    map_name = str(data["map"]).removeprefix("maps/")
    obs = np.unpackbits(data["obs"], axis=-1)[..., :27]
    masks = np.unpackbits(data["masks"], axis=-1)[..., :79]
    return map_name, obs, masks, data["actions"].astype(np.int64), data["raw_rewards"]


@pytest.mark.parametrize("path", FIXTURES, ids=[p.stem for p in FIXTURES])
def test_a_gym_microrts_game_replays_element_for_element(path):
    map_name, obs, masks, actions, raw = _load(path)
    steps = len(actions)
    assert steps >= 100
    env = benv.parallel_env(map=map_name, compat="gym-microrts-0.6.0")
    ours, _ = env.reset(seed=0)
    agents = ("player_0", "player_1")
    cells = masks.shape[2]
    for t in range(steps):
        for p, a in enumerate(agents):
            np.testing.assert_array_equal(ours[a]["observation"], obs[t, p], err_msg=f"observation t={t} {a}")
            np.testing.assert_array_equal(
                ours[a]["action_mask"].reshape(cells, 78), masks[t, p, :, 1:], err_msg=f"mask t={t} {a}"
            )
        ours, rewards, terms, truncs, infos = env.step({a: actions[t, p] for p, a in enumerate(agents)})
        for p, a in enumerate(agents):
            comp = infos[a]["reward_components"]
            np.testing.assert_array_equal(comp[:6], raw[t, p], err_msg=f"raw rewards t={t} {a}")
            assert rewards[a] == pytest.approx(float(raw[t, p] @ R.weight_vector(R.GYM_MICRORTS_WEIGHTS)[:6]))
    assert raw[:, :, 1].sum() > 0  # the game harvested and returned: rewards were compared, not only zeros


@pytest.mark.parametrize("path", FIXTURES[:1], ids=[p.stem for p in FIXTURES[:1]])
def test_with_our_defaults_the_observations_differ(path):
    map_name, obs, *_ = _load(path)
    env = benv.parallel_env(map=map_name, representation="gridnet")
    ours, _ = env.reset(seed=0)
    assert not np.array_equal(ours["player_1"]["observation"], obs[0, 1])  # resource piles read "none"


def test_the_fixtures_are_there():
    assert FIXTURES, "tests/data/gym_microrts/ holds the recorded gym-microrts games"
