"""SuperSuit glue: the parallel env through SuperSuit's vector constructors, and ``VecEnv`` behind their interface.

The recipe (the README's), on the PettingZoo env as it is::

    import supersuit as ss
    import beclone.env

    env = beclone.env.parallel_env(map="16x16/basesWorkers16x16.xml", representation="gridnet")
    venv = ss.pettingzoo_env_to_vec_env_v1(env)
    venv = ss.concat_vec_envs_v1(venv, 8, num_cpus=0, base_class="gymnasium")
    obs, infos = venv.reset(seed=0)      # obs["action_mask"]: (16, h*w*78) int8, one row per agent
    actions = beclone.env.sample_masked(rng, obs["action_mask"], venv.action_space.nvec)

Rows are the agents of copy 0, then of copy 1, ...; copy ``j`` plays the
games seeded ``seed + j``. With the default flat mask, SuperSuit stacks each
agent's observation and mask as two arrays, which costs next to nothing; the
tuple layout makes it stack one array per action component (1,792 of them
per agent on 16x16 with GridNet), which is what made SuperSuit crawl: keep the
flat layout for vectorising. Known SuperSuit 3.11 pitfalls, and how
:func:`supersuit_vec_env` meets them:

* ``infos`` is a list of per-row dicts, not gymnasium's dict of arrays
  (``gymnasium.wrappers.vector.RecordEpisodeStatistics`` refuses it);
* with ``num_cpus > 1`` the copies' seeds overlap (process ``i`` gives its
  copies ``seed + i + j``), so identical games appear: the helper refuses
  ``num_cpus > 1``; :class:`beclone.env.vector.VecEnv` seeds each game itself
  and is faster in one process;
* ``black_death_v3`` fails on Dict observations; it is not needed here,
  because both agents of a game always end in the same step;
* nothing in SuperSuit applies the masks: the policy must.

:class:`SuperSuitStyleVecEnv` gives code written against SuperSuit's vector
env (CleanRL's PettingZoo scripts, for instance) our own runner instead.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from beclone.env.vector import VecEnv


def supersuit_vec_env(num_envs: int = 8, *, num_cpus: int = 0, base_class: str = "gymnasium", **env_options: Any):
    """``num_envs`` copies of :func:`beclone.env.parallel_env` through SuperSuit's vector constructors.

    ``pettingzoo_env_to_vec_env_v1`` then ``concat_vec_envs_v1`` (see the
    module docstring); the returned object also carries ``seats`` and
    ``env_index`` arrays saying which seat and copy each row is.
    """
    import supersuit as ss

    from beclone.env.parallel import MicroRTSParallelEnv

    if num_cpus > 1:
        raise ValueError(
            "supersuit_vec_env: num_cpus > 1 gives copies overlapping seeds in SuperSuit 3.11; use num_cpus=0 "
            "or beclone.env.vector.VecEnv"
        )
    env = MicroRTSParallelEnv(**env_options)
    agents = list(env.possible_agents)
    venv = ss.pettingzoo_env_to_vec_env_v1(env)
    venv = ss.concat_vec_envs_v1(venv, num_envs, num_cpus=num_cpus, base_class=base_class)
    seats = [int(a.rsplit("_", 1)[1]) for a in agents]
    venv.seats = np.array(seats * num_envs, dtype=np.int64)
    venv.env_index = np.repeat(np.arange(num_envs), len(agents))
    return venv


class SuperSuitStyleVecEnv:
    """:class:`VecEnv` behind the interface of SuperSuit's ``concat_vec_envs_v1`` (gymnasium base class).

    ``reset(seed) -> (obs, infos)`` and ``step(actions) -> (obs, rewards,
    terminations, truncations, infos)``, ``obs`` a dict ``{"observation":
    (rows, ...), "action_mask": (rows, sum(nvec)) int8}`` (with
    ``mask_layout="tuple"``, a tuple of ``(rows, n_i)`` int8 arrays, as
    SuperSuit batches the tuple layout), ``infos`` a list of per-row dicts.
    What it adds to SuperSuit: seeds that never overlap, ``seats``/``env_index``
    bookkeeping, per-row ``reward_components`` and ``invalid``, and an
    ``episode`` record in the info of a row whose game just ended. What it
    lacks: the ended game's last observation (``terminal_observation``); the
    row's observation is already the next game's first one.
    """

    def __init__(self, venv: VecEnv, mask_layout: str = "flat"):
        from gymnasium import spaces

        from beclone.env.sampling import MaskedMultiDiscrete

        if mask_layout not in ("flat", "tuple"):
            raise ValueError(f"mask_layout must be 'flat' or 'tuple', not {mask_layout!r}")
        self.venv = venv
        self.mask_layout = mask_layout
        self.num_envs = venv.num_rows
        self.seats = venv.seats
        self.env_index = venv.env_index
        rep = venv.representation
        if mask_layout == "flat":
            mask = spaces.Box(0, 1, (rep.mask_size,), np.int8)
        else:
            mask = spaces.Tuple(tuple(spaces.Box(0, 1, (int(n),), np.int8) for n in rep.action_nvec))
        self.observation_space = spaces.Dict(
            {"observation": spaces.Box(0.0, 1.0, rep.observation_shape, np.float32), "action_mask": mask}
        )
        self.action_space = MaskedMultiDiscrete(rep.action_nvec)
        self.single_observation_space = self.observation_space
        self.single_action_space = self.action_space
        self._splits = np.cumsum(rep.action_nvec)[:-1]

    def _obs(self, obs: np.ndarray, masks: np.ndarray) -> dict:
        m = masks.view(np.int8).copy()
        if self.mask_layout == "tuple":
            m = tuple(np.split(m, self._splits, axis=1))
        return {"observation": obs.copy(), "action_mask": m}

    def reset(self, seed: int | None = None, options: dict | None = None):
        obs, masks = self.venv.reset(seed=seed)
        return self._obs(obs, masks), [{} for _ in range(self.num_envs)]

    def step(self, actions):
        obs, masks, rewards, dones, info = self.venv.step(np.asarray(actions).reshape(self.num_envs, -1))
        trunc = info["truncated"]
        infos = [
            {"reward_components": info["reward_components"][r].copy(), "invalid": int(info["invalid"][r])}
            for r in range(self.num_envs)
        ]
        for ep in info["episodes"]:
            infos[ep["row"]]["episode"] = ep
        return self._obs(obs, masks), rewards.copy(), dones & ~trunc, trunc.copy(), infos

    def close(self) -> None:
        self.venv.close()
