"""The most any env can reach through SuperSuit's vector path: SuperSuit over a game that does no work.

``benchmarks/env.py``'s ``supersuit-8`` row steps 8 self-play games on
16x16 with GridNet through SuperSuit's ``pettingzoo_env_to_vec_env_v1`` and
``concat_vec_envs_v1(num_cpus=0)``, sampling random legal actions from the
flat masks. This script puts, beside that row and gym-microrts's 8 self-play
envs in the same run, the same SuperSuit path over :class:`FrozenGame`: a
PettingZoo parallel env with exactly our GridNet spaces whose ``step`` does
nothing but hand each agent a fresh copy of one fixed observation and mask
(taken from a real game after some random play), as any correct env must
(SuperSuit keeps what it is handed). Its rows/s is therefore an upper bound
for any env on this path on this machine: SuperSuit's own stacking and
bookkeeping plus the sampling, with a step that costs two copies per agent.
``--no-copy`` also times the frozen game handing out the same arrays every
step (not a correct env: a lower bound on SuperSuit's own share alone).

Usage::

    python benchmarks/supersuit_floor.py [--steps 2000] [--rounds 3] [--gym-microrts-python PATH] [--no-copy]

Each round runs, in turn: the frozen game (and ``--no-copy``'s), our real
``supersuit-8`` row, and gym-microrts's row (when its Python is given). The
``vs gm`` column divides each row's rows/s by gym-microrts's of the same
round; ``rows/cpu-s`` uses this process's CPU time.
"""

from __future__ import annotations

import argparse
import functools
import importlib.util
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

HERE = Path(__file__).resolve().parent
if __package__ in (None, ""):
    sys.path.insert(0, str(HERE.parent))

MAP16 = "16x16/basesWorkers16x16.xml"
GAMES = 8


def _env_module():
    spec = importlib.util.spec_from_file_location("beclone_env_benchmark", HERE / "env.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def frozen_state(seed: int, warm_steps: int = 300) -> tuple[Any, Any, dict[str, dict[str, np.ndarray]]]:
    """Our GridNet env's spaces and its observations after ``warm_steps`` of random legal play."""
    import beclone.env as benv

    env = benv.parallel_env(map=MAP16, representation="gridnet", max_cycles=2000)
    obs, _ = env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    agent = env.possible_agents[0]
    nvec = env.action_space(agent).nvec
    for _ in range(warm_steps):
        actions = {a: benv.sample_masked(rng, obs[a]["action_mask"][None], nvec)[0] for a in env.agents}
        obs, *_ = env.step(actions)
    spaces = (env.observation_space(agent), env.action_space(agent))
    frozen = {a: {k: np.array(v) for k, v in o.items()} for a, o in obs.items()}
    env.close()
    return spaces[0], spaces[1], frozen


def frozen_game_class():
    """:class:`FrozenGame`, built on first use (PettingZoo is imported only here)."""
    from pettingzoo import ParallelEnv

    class FrozenGame(ParallelEnv):
        """Two agents, our GridNet spaces, a step that only hands out one fixed observation per agent."""

        metadata = {"name": "frozen_gridnet_v0", "render_modes": []}

        def __init__(self, observation_space, action_space, observations, copy: bool = True):
            self.possible_agents = list(observations)
            self.agents = list(self.possible_agents)
            self._obs_space = observation_space
            self._act_space = action_space
            self._frozen = observations
            self._copy = copy
            self.render_mode = None

        def observation_space(self, agent):
            return self._obs_space

        def action_space(self, agent):
            return self._act_space

        def _observations(self):
            if not self._copy:
                return self._frozen
            return {a: {k: v.copy() for k, v in o.items()} for a, o in self._frozen.items()}

        def reset(self, seed=None, options=None):
            self.agents = list(self.possible_agents)
            return self._observations(), {a: {} for a in self.agents}

        def step(self, actions):
            zeros = {a: 0.0 for a in self.agents}
            false = {a: False for a in self.agents}
            return self._observations(), zeros, false, dict(false), {a: {} for a in self.agents}

    return FrozenGame


def run_frozen(spaces_and_obs, steps: int, seed: int, copy: bool) -> dict:
    """rows/s and rows/cpu-s of the SuperSuit recipe over :class:`FrozenGame`, sampling as the real row does."""
    import supersuit as ss

    from beclone.env import sample_masked

    obs_space, act_space, frozen = spaces_and_obs
    FrozenGame = frozen_game_class()
    venv = ss.pettingzoo_env_to_vec_env_v1(FrozenGame(obs_space, act_space, frozen, copy=copy))
    venv = ss.concat_vec_envs_v1(venv, GAMES, num_cpus=0, base_class="gymnasium")
    nvec = venv.action_space.nvec
    rng = np.random.default_rng(seed)
    obs, _ = venv.reset(seed=seed)
    for _ in range(10):
        obs, *_ = venv.step(sample_masked(rng, obs["action_mask"], nvec))
    t0, c0 = time.perf_counter(), time.process_time()
    for _ in range(steps):
        obs, *_ = venv.step(sample_masked(rng, obs["action_mask"], nvec))
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    venv.close()
    rows = venv.num_envs
    return {"rows": rows, "rows/s": rows * steps / wall, "rows/cpu-s": rows * steps / cpu}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--steps", type=int, default=2000, help="vector steps per row (default 2000)")
    parser.add_argument("--rounds", type=int, default=3, help="rounds of all rows (default 3)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--gym-microrts-python", help="a Python with gym-microrts 0.6.0, for its row")
    parser.add_argument("--no-copy", action="store_true", help="also time the frozen game without its copies")
    args = parser.parse_args(argv)
    bench = _env_module()
    state = frozen_state(args.seed)
    print(f"load average at start (1/5/15 min): {bench._load()} on {bench.os.cpu_count()} cores; steps {args.steps}")
    print(f"{'round':>5} {'row':<28} {'rows':>5} {'rows/s':>9} {'rows/cpu-s':>11} {'vs gm':>6}")
    run_real = functools.partial(bench.run_supersuit, "supersuit-8", "gridnet", args.steps, args.seed, False, None)
    for r in range(1, args.rounds + 1):
        rows = [("frozen game, fresh copies", run_frozen(state, args.steps, args.seed, True))]
        if args.no_copy:
            rows.append(("frozen game, no copies", run_frozen(state, args.steps, args.seed, False)))
        rows.append(("ours, supersuit-8", run_real()))
        gm = (
            bench.gym_microrts(args.gym_microrts_python, "supersuit-8", args.steps, args.seed)
            if args.gym_microrts_python
            else None
        )
        if gm is not None:
            rows.append(
                (f"gym-microrts ({gm.get('env', '?')})", {**gm, "rows/cpu-s": gm.get("rows/cpu-s", float("nan"))})
            )
        for label, fig in rows:
            ratio = f"{fig['rows/s'] / gm['rows/s']:.2f}" if gm else "-"
            print(
                f"{r:>5} {label:<28} {fig['rows']:>5} {fig['rows/s']:>9.0f} {fig['rows/cpu-s']:>11.0f} {ratio:>6}",
                flush=True,
            )
    print(f"load average at end (1/5/15 min): {bench._load()}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
