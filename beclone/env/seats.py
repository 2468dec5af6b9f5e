"""Seat bookkeeping: several vector envs side by side, numbered as one.

:class:`SeatSwappedVecEnv` puts two :class:`~beclone.env.vector.VecEnv` next
to each other, the learner in seat 0 in the first and in seat 1 in the
second, so that one trainer learns both seats (the league trains this way).
Rows, envs and the ``row``/``env`` fields of episode records are numbered
across the halves; ``seats`` says which seat each row plays.
"""

from __future__ import annotations

from typing import Any

import numpy as np


class SeatSwappedVecEnv:
    """Two vector envs side by side, the learner in seat 0 in the first and in seat 1 in the second.

    It offers what :class:`~beclone.learn.a2c.A2CTrainer` uses of a
    :class:`~beclone.env.vector.VecEnv` (rows, seats, reset, step, set_opponent),
    with rows, envs and the ``row``/``env`` fields of episode records numbered
    across both halves: envs ``0 .. n0-1`` are the first half, the rest the second.
    """

    def __init__(self, halves: list[Any]):
        self.halves = [h for h in halves if h is not None]
        first = self.halves[0]
        self.representation = first.representation
        self.observation_shape = first.observation_shape
        self.action_nvec = first.action_nvec
        self.num_envs = sum(h.num_envs for h in self.halves)
        self.num_rows = sum(h.num_rows for h in self.halves)
        self._row0, self._env0 = [], []
        r = e = 0
        for h in self.halves:
            self._row0.append(r)
            self._env0.append(e)
            r += h.num_rows
            e += h.num_envs
        self.seats = np.concatenate([h.seats for h in self.halves])
        self.env_index = np.concatenate([h.env_index + e0 for h, e0 in zip(self.halves, self._env0)])

    @property
    def learning(self) -> np.ndarray:
        return np.concatenate([h.learning for h in self.halves])

    def _half(self, env_index: int) -> tuple[Any, int]:
        for h, e0 in zip(reversed(self.halves), reversed(self._env0)):
            if env_index >= e0:
                return h, env_index - e0
        raise IndexError(env_index)

    def set_opponent(self, env_index: int, policy: Any) -> None:
        h, i = self._half(env_index)
        h.set_opponent(i, policy)

    def reset(self, seed: int | None = None) -> tuple[np.ndarray, np.ndarray]:
        outs = [h.reset(seed=None if seed is None else seed + 7_777 * k) for k, h in enumerate(self.halves)]
        return np.concatenate([o[0] for o in outs]), np.concatenate([o[1] for o in outs])

    def step(self, actions: np.ndarray):
        parts = []
        for h, r0 in zip(self.halves, self._row0):
            parts.append(h.step(actions[r0 : r0 + h.num_rows]))
        obs = np.concatenate([p[0] for p in parts])
        masks = np.concatenate([p[1] for p in parts])
        rewards = np.concatenate([p[2] for p in parts])
        dones = np.concatenate([p[3] for p in parts])
        infos: dict[str, Any] = {}
        for key in parts[0][4]:
            if key == "episodes":
                eps = []
                for p, r0, e0 in zip(parts, self._row0, self._env0):
                    for ep in p[4]["episodes"]:
                        eps.append(ep | {"row": ep["row"] + r0, "env": ep["env"] + e0})
                infos["episodes"] = eps
            else:
                infos[key] = np.concatenate([np.asarray(p[4][key]) for p in parts])
        return obs, masks, rewards, dones, infos

    def game_states(self) -> list[Any]:
        """The current game of every env, in env order across both halves (read-only use)."""
        return [gs for h in self.halves for gs in h.game_states()]

    def close(self) -> None:
        for h in self.halves:
            h.close()
