"""SuperSuit glue: the parallel env through SuperSuit's vector constructors, and ``VecEnv`` behind their interface.

The recipe (the README's), in one process, on the PettingZoo env as it is::

    import supersuit as ss
    import beclone.env

    env = beclone.env.parallel_env(map="16x16/basesWorkers16x16.xml", representation="gridnet")
    venv = ss.pettingzoo_env_to_vec_env_v1(env)
    venv = ss.concat_vec_envs_v1(venv, 8, num_cpus=0, base_class="gymnasium")
    obs, infos = venv.reset(seed=0)      # obs["action_mask"]: (16, h*w*78) int8, one row per agent
    actions = beclone.env.sample_masked(rng, obs["action_mask"], venv.action_space.nvec)

and over worker processes (SuperSuit's ``ProcConcatVec``, copies split as
``concat_vec_envs_v1`` splits them)::

    venv = beclone.env.supersuit_vec_env(8, num_cpus=2, map="16x16/basesWorkers16x16.xml", representation="gridnet")

Rows are the agents of copy 0, then of copy 1, ...; copy ``j`` plays the
games seeded ``seed + j`` (its first episode; later ones follow
:func:`beclone.env.common.episode_seed` from there), the same games whatever
``num_cpus`` :func:`supersuit_vec_env` is given. The env's observation space
(:class:`beclone.env.spaces.ObservationDict`) batches through gymnasium's
vector utilities without their generic per-subspace dispatch. With the
default flat mask, SuperSuit stacks each agent's observation and mask as two
arrays; the tuple layout makes it stack one array per action component
(1,792 of them per agent on 16x16 with GridNet), which is what made SuperSuit
crawl: keep the flat layout for vectorising. Known SuperSuit 3.11 pitfalls,
and how :func:`supersuit_vec_env` meets them:

* with ``num_cpus > 1``, ``concat_vec_envs_v1`` gives process ``i``'s copy
  ``j`` the seed ``seed + i + j``: 8 copies on 2 processes play 5 distinct
  games. A copy cannot tell from what SuperSuit hands it which one it is
  (process 0's copy 1 and process 1's copy 0 get the same seed, options and
  pickled env), so the env cannot mend it: :func:`supersuit_vec_env` builds
  the same ``ProcConcatVec`` through :class:`SeededProcConcatVec`, which
  sends each process ``seed`` plus the index of its first copy;
* with ``num_cpus > 1``, SuperSuit's ``reset`` returns one compressed list
  of ``(row, info)`` pairs per process instead of one info per row, and its
  ``step`` deep-copies every info dict it has just unpickled:
  :class:`SeededProcConcatVec` returns one dict per row and skips the copy;
* with ``num_cpus > 1``, the actions go to the workers pickled through a
  pipe each step: :class:`SeededProcConcatVec` sends them as int8 when every
  value fits (the workers widen them again), other values unchanged;
* each worker process costs a fork (or, under the ``spawn`` and
  ``forkserver`` start methods, a fresh interpreter) and a copy of the env;
  the two sides then hand each step to each other through pipes, which
  costs CPU of its own: on two cores the main process's share of a step
  plus one worker's is about the whole single-process step, and on cores
  busy with other work the processes also wait on the scheduler; there one
  process (``num_cpus=0``) is as fast or faster;
* ``infos`` is a list of per-row dicts, not gymnasium's dict of arrays
  (``gymnasium.wrappers.vector.RecordEpisodeStatistics`` refuses it);
* ``black_death_v3`` fails on Dict observations; it is not needed here,
  because both agents of a game always end in the same step;
* nothing in SuperSuit applies the masks: the policy must.

:class:`SuperSuitStyleVecEnv` gives code written against SuperSuit's vector
env (CleanRL's PettingZoo scripts, for instance) our own runner instead
(:class:`beclone.env.vector.VecEnv`, which seeds each game itself).
"""

from __future__ import annotations

import functools
from typing import Any

import numpy as np

from beclone.env.vector import VecEnv


def supersuit_vec_env(num_envs: int = 8, *, num_cpus: int = 0, base_class: str = "gymnasium", **env_options: Any):
    """``num_envs`` copies of :func:`beclone.env.parallel_env` in SuperSuit's vector envs, copy ``j`` seeded ``seed + j``.

    ``num_cpus`` 0 or 1: ``pettingzoo_env_to_vec_env_v1`` then
    ``concat_vec_envs_v1`` (SuperSuit's ``ConcatVecEnv``), as the module
    docstring's recipe. ``num_cpus > 1``: the copies split into ``num_cpus``
    worker processes as ``concat_vec_envs_v1`` splits them (SuperSuit's
    ``ProcConcatVec`` running its ``ConcatVecEnv`` in each), through
    :class:`SeededProcConcatVec`, which seeds copy ``j`` with ``seed + j``
    whatever the process, so every ``num_cpus`` plays the same games, rows in
    the same order. The returned object also carries ``seats`` and
    ``env_index`` arrays saying which seat and copy each row is.
    """
    import supersuit as ss

    from beclone.env.parallel import MicroRTSParallelEnv

    if num_envs < 1:
        raise ValueError(f"supersuit_vec_env: num_envs must be at least 1, not {num_envs}")
    if base_class not in ("gymnasium", "stable_baselines", "stable_baselines3"):
        raise ValueError(
            f"supersuit_vec_env: base_class must be 'gymnasium', 'stable_baselines' or 'stable_baselines3', "
            f"not {base_class!r}"
        )
    env = MicroRTSParallelEnv(**env_options)
    agents = list(env.possible_agents)
    venv = ss.pettingzoo_env_to_vec_env_v1(env)
    num_cpus = min(int(num_cpus), num_envs)
    if num_cpus <= 1:
        venv = ss.concat_vec_envs_v1(venv, num_envs, num_cpus=0, base_class=base_class)
    else:
        venv = _process_class().build(venv, num_envs, num_cpus)
        if base_class == "stable_baselines3":
            from supersuit.vector.sb3_vector_wrapper import SB3VecEnvWrapper

            venv = SB3VecEnvWrapper(venv)
        elif base_class == "stable_baselines":
            from supersuit.vector.sb_vector_wrapper import SBVecEnvWrapper

            venv = SBVecEnvWrapper(venv)
    seats = [int(a.rsplit("_", 1)[1]) for a in agents]
    venv.seats = np.array(seats * num_envs, dtype=np.int64)
    venv.env_index = np.repeat(np.arange(num_envs), len(agents))
    return venv


@functools.cache
def _process_class():
    """:class:`SeededProcConcatVec`, built on first use (SuperSuit is imported only when used)."""
    from supersuit.vector import ConcatVecEnv, ProcConcatVec
    from supersuit.vector.constructors import call_wrap
    from supersuit.vector.multiproc_vec import numpy_deepcopy
    from supersuit.vector.vector_constructors import vec_env_args

    class SeededProcConcatVec(ProcConcatVec):
        """SuperSuit's ``ProcConcatVec`` whose copy ``j`` plays the game seeded ``seed + j``, whatever its process.

        SuperSuit 3.11 sends ``seed + i`` to process ``i``, whose
        ``ConcatVecEnv`` adds its own copy index: process ``i``'s copy ``j``
        plays ``seed + i + j`` and the processes' games overlap. This one
        sends each process ``seed`` plus the index of its first copy. Also:
        ``reset`` returns one info dict per row (SuperSuit's gives each
        process's compressed list), ``step`` hands out the infos as they came
        through the pipe (fresh objects, no ``deepcopy``), and actions whose
        values fit travel to the workers as int8 (SuperSuit pickles them
        through a pipe every step; the workers widen them to the action
        space's dtype).
        """

        @classmethod
        def build(cls, markov_env, num_envs: int, num_cpus: int) -> SeededProcConcatVec:
            """``num_envs`` copies of ``markov_env`` (a ``pettingzoo_env_to_vec_env_v1``) split as SuperSuit splits them."""
            env_fns, obs_space, act_space = vec_env_args(markov_env, num_envs)
            per = (num_envs + num_cpus - 1) // num_cpus  # concat_vec_envs_v1's split
            starts = list(range(0, num_envs, per))
            constrs = [call_wrap(ConcatVecEnv, env_fns[s : s + per]) for s in starts]
            return cls(constrs, obs_space, act_space, num_envs * markov_env.num_envs, markov_env.metadata, starts)

        def __init__(self, vec_env_constrs, observation_space, action_space, tot_num_envs, metadata, copy_starts):
            self.copy_starts = list(copy_starts)
            super().__init__(vec_env_constrs, observation_space, action_space, tot_num_envs, metadata)

        def _infos(self, compressed: list) -> list[dict]:
            infos: list[dict] = [{} for _ in range(self.num_envs)]
            for start, comp in zip(self.idx_starts, compressed):
                for i, info in comp:
                    infos[start + i] = info
            return infos

        def reset(self, seed: int | None = None, options: dict | None = None):
            for start, pipe in zip(self.copy_starts, self.pipes):
                pipe.send(("reset", (None if seed is None else int(seed) + start, options)))
            infos = self._infos(self._receive_info())
            return numpy_deepcopy(self.observations_buffers), infos

        def step_async(self, actions) -> None:
            arr = np.asarray(actions)
            if arr.ndim == 0 or arr.dtype.kind not in "iu":
                super().step_async(actions)
                return
            if arr.size and arr.dtype != np.int8 and arr.min() >= -128 and arr.max() <= 127:
                arr = arr.astype(np.int8)  # lossless: the workers widen it to the action space's dtype
            for i, pipe in enumerate(self.pipes):
                start, end = self.idx_starts[i : i + 2]
                pipe.send(("step", arr[start:end]))

        def step_wait(self):
            infos = self._infos(self._receive_info())
            return (
                numpy_deepcopy(self.observations_buffers),
                self.shared_rews.np_arr.copy(),
                self.shared_terms.np_arr.astype(bool),
                self.shared_truncs.np_arr.astype(bool),
                infos,
            )

    return SeededProcConcatVec


def __getattr__(name: str):
    if name == "SeededProcConcatVec":
        return _process_class()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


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
