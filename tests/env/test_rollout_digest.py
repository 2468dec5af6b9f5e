"""Fixed-seed rollouts of :class:`VecEnv` pinned by a digest of everything a learner sees.

The digests were recorded from the straightforward implementation (masks from
the engine's ``legal_actions`` per unit, observations from the unit list every
step, decoding every own idle unit's cell); the batched and incremental code
must reproduce them bit for bit: observations, masks, rewards, reward
components, dones, truncations, invalid counts and episode records.

A deliberate change of the game rules (engine) or of the layouts changes the
digests; ``python3 -m tests.env.test_rollout_digest`` prints the current ones.
"""

import hashlib

import numpy as np
import pytest

from beclone.env.sampling import sample_masked
from beclone.env.vector import VecEnv

MAP16 = "16x16/basesWorkers16x16.xml"
MAP8 = "8x8/basesWorkers8x8.xml"

# name: (VecEnv keyword arguments, steps, expected sha256 hex digest)
CASES = {
    "gridnet-selfplay-16": (
        dict(map=MAP16, num_envs=3, representation="gridnet", opponent=None, max_cycles=120),
        260,
        "c8455d7715f5f7f85a16d61b736b26482f9327642ad830155ba0758cd4a02a67",
    ),
    "gridnet-rotate-partial-8": (
        dict(
            map=MAP8,
            num_envs=2,
            representation="gridnet",
            opponent=None,
            max_cycles=90,
            partial=True,
            repr_options={"rotate": True, "egocentric": False, "noop_duration": 3},
        ),
        200,
        "38a4e7507ef2d5eb4b06750b1902512ea45f8c0c0435f81d90656f877eedc765",
    ),
    "gridnet-bots-8": (
        dict(map=MAP8, num_envs=3, representation="gridnet", opponent="WorkerRush", max_cycles=600),
        700,
        "e6d23365ea1590828771297d807b49a361a0f6e2b55ce4ad47cc5f94fcf40664",
    ),
    "global-selfplay-16": (
        dict(map=MAP16, num_envs=3, representation="global", opponent=None, max_cycles=120),
        260,
        "a55d2f4e313e1233841a61b093aa6851d306f84d9fb4627b441c35f51e9a027b",
    ),
    "global-full-rotate-bots-8": (
        dict(
            map=MAP8,
            num_envs=3,
            representation="global",
            opponent="WorkerRush",
            max_cycles=600,
            learner_seat=1,
            repr_options={"full_actions": True, "rotate": True},
        ),
        500,
        "b758640a94cffc48a8e3643991b625f0623341cd25a6cde5ecd7e466b0dfa2e4",
    ),
}


def rollout_digest(kwargs: dict, steps: int, seed: int = 3) -> str:
    venv = VecEnv(seed=seed, **kwargs)
    rng = np.random.default_rng(seed)
    h = hashlib.sha256()
    obs, masks = venv.reset(seed=seed)
    h.update(obs.tobytes())
    h.update(masks.tobytes())
    for _ in range(steps):
        a = sample_masked(rng, masks, venv.action_nvec)
        obs, masks, rewards, dones, infos = venv.step(a)
        for arr in (obs, masks, rewards, dones, infos["reward_components"], infos["invalid"], infos["truncated"]):
            h.update(np.ascontiguousarray(arr).tobytes())
        for ep in infos["episodes"]:
            # the game's digest (added to episode records after these were recorded) is checked apart
            assert len(ep.pop("digest")) == 32
            h.update(repr(sorted(ep.items())).encode())
    venv.close()
    return h.hexdigest()


@pytest.mark.parametrize("name", list(CASES))
def test_rollout_matches_recorded_digest(name):
    kwargs, steps, expected = CASES[name]
    assert rollout_digest(kwargs, steps) == expected


if __name__ == "__main__":
    for case, (kwargs, steps, _) in CASES.items():
        print(case, rollout_digest(kwargs, steps))
