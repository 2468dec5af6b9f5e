"""One seat of a game as a Gymnasium env, the other seat played by a bot (for Stable-Baselines3-style code).

``SingleAgentEnv(map=..., opponent="WorkerRush", seat=0, representation="global", ...)``:

==================  ===========================================================
 observation         the representation's float32 Box (``observation_shape``)
 action              ``MultiDiscrete(action_nvec)``
 reward              the weighted reward components of the seat
 terminated          game over; ``truncated``: the cycle limit
 info                ``action_mask`` (flat bool, ``sum(action_nvec)``),
                     ``reward_components``, ``invalid``, ``cycle``
 action_masks()      the current flat bool mask (the method sb3-contrib's
                     ``MaskablePPO`` calls)
==================  ===========================================================

Other keyword options are those of :func:`beclone.env.parallel_env`.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from beclone.env.common import AGENTS
from beclone.env.parallel import MicroRTSParallelEnv
from beclone.env.sampling import flat_mask_of
from beclone.policy import PolicyLike


class SingleAgentEnv(gym.Env):
    """A Gymnasium env for seat ``seat`` against ``opponent``."""

    metadata = {"render_modes": ["ansi", "rgb_array", "human"], "render_fps": 10}

    def __init__(
        self,
        opponent: str | PolicyLike = "Idle",
        seat: int = 0,
        render_mode: str | None = None,
        **options: Any,
    ):
        if seat not in (0, 1):
            raise ValueError(f"SingleAgentEnv: seat must be 0 or 1, not {seat}")
        if opponent is None:
            raise ValueError("SingleAgentEnv: opponent must be a policy spec or object (the other seat's bot)")
        self.env = MicroRTSParallelEnv(opponent=opponent, opponent_seat=1 - seat, render_mode=render_mode, **options)
        self.agent = AGENTS[seat]
        self.seat = seat
        self.render_mode = render_mode
        rep = self.env.representation
        self.representation = rep
        self.observation_space = spaces.Box(0.0, 1.0, rep.observation_shape, np.float32)
        self.action_space = spaces.MultiDiscrete(rep.action_nvec)
        self._mask = np.zeros(rep.mask_size, dtype=bool)

    def _unpack(self, obs: dict) -> np.ndarray:
        self._mask = flat_mask_of(obs["action_mask"], self.representation.action_nvec).astype(bool)
        return obs["observation"]

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        obs, infos = self.env.reset(seed=seed)
        o = self._unpack(obs[self.agent])
        info = dict(infos[self.agent])
        info["action_mask"] = self._mask.copy()
        return o, info

    def step(self, action):
        obs, rew, term, trunc, infos = self.env.step({self.agent: action})
        o = self._unpack(obs[self.agent])
        info = dict(infos[self.agent])
        info["action_mask"] = self._mask.copy()
        return o, rew[self.agent], term[self.agent], trunc[self.agent], info

    def action_masks(self) -> np.ndarray:
        return self._mask.copy()

    def render(self):
        return self.env.render()

    def close(self) -> None:
        self.env.close()
