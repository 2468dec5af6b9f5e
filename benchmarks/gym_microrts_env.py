"""gym-microrts 0.6.0's side of ``benchmarks/env.py``: its GridNet vec envs stepped with random masked actions.

This script runs under the Python that has gym-microrts, not BeClone's:
gym-microrts 0.6.0 supports Python 3.7 to 3.9 only and needs Java 8 or newer
on the ``PATH``. One way to get it::

    python3.9 -m venv gm && . gm/bin/activate
    pip install "setuptools==65.5.0" "wheel<0.40"    # gym 0.21's setup.py needs these
    pip install gym-microrts==0.6.0 "numpy<1.24" pillow
    python benchmarks/env.py --gym-microrts-python gm/bin/python

On Python 3.9.18 with Java 17 this resolves JPype1 1.8.1 (gym-microrts pins
``>=1.3.0,<2.0.0``), gym 0.21.0 and numpy 1.23.5.

``benchmarks/env.py`` calls this script once per workload, in a subprocess
(a JVM started by JPype cannot be restarted), and prints its figures beside
ours. It uses gym-microrts's public API only, as a user would:

* ``MicroRTSGridModeVecEnv`` (``--env plain``): actions go to Java as JPype
  arrays, observations come back as Java arrays and are one-hot encoded in
  Python;
* ``MicroRTSGridModeSharedMemVecEnv`` (``--env shared``): observations, masks
  and actions live in buffers shared with the JVM.

Every step calls ``get_action_mask()`` and reads the observation ``step``
returns; the actions are uniformly random among those the mask allows, drawn
per cell as ``beclone.env.sampling`` does (cells without an own idle unit are
left at 0). ``--selfplay-envs 2`` is one self-play game (2 agent rows),
``8`` is four games; ``--bot-envs 8 --bot workerRushAI`` plays eight games
against gym-microrts's WorkerRush. Prints one JSON line: rows per second (``rows/s``,
sampling included), per CPU-second of this process, and of the time spent
inside ``step`` and ``get_action_mask`` (``env rows/s``).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

CELL_NVEC = (6, 4, 4, 4, 4, 7, 49)


def sample(rng: np.random.Generator, masks: np.ndarray) -> np.ndarray:
    """Per cell, a uniformly random allowed entry of each component; cells whose type allows nothing give 0."""
    n_envs, n_cells, width = masks.shape
    m = masks.reshape(n_envs * n_cells, width).astype(bool)
    out = np.zeros((n_envs * n_cells, len(CELL_NVEC)), dtype=np.int32)
    active = np.flatnonzero(m[:, :6].any(axis=1))
    if len(active):
        noise = rng.random((len(active), width)) + 1.0
        noise *= m[active]
        start = 0
        for k, n in enumerate(CELL_NVEC):
            out[active, k] = noise[:, start : start + n].argmax(axis=1)
            start += n
    return out.reshape(n_envs, n_cells * len(CELL_NVEC))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--map", default="maps/16x16/basesWorkers16x16.xml", help="map path under gym-microrts's microrts")
    ap.add_argument("--selfplay-envs", type=int, default=2)
    ap.add_argument("--bot-envs", type=int, default=0, help="envs against --bot (the learner is player 0)")
    ap.add_argument("--bot", default="workerRushAI", help="a function of gym_microrts.microrts_ai")
    ap.add_argument("--env", choices=("plain", "shared"), default="plain")
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--warmup", type=int, default=300)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()

    # benchmarks/java/ (our Java harnesses) would shadow JPype's ``java`` package: leave this folder off the path
    here = Path(__file__).resolve().parent
    sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != here]
    from gym_microrts import microrts_ai
    from gym_microrts.envs.vec_env import MicroRTSGridModeSharedMemVecEnv, MicroRTSGridModeVecEnv

    cls = MicroRTSGridModeVecEnv if args.env == "plain" else MicroRTSGridModeSharedMemVecEnv
    env = cls(
        num_selfplay_envs=args.selfplay_envs,
        num_bot_envs=args.bot_envs,
        ai2s=[getattr(microrts_ai, args.bot)] * args.bot_envs,
        max_steps=2000,
        map_paths=[args.map],
        reward_weight=np.array([10.0, 1.0, 1.0, 0.2, 1.0, 4.0]),
    )
    rng = np.random.default_rng(args.seed)
    obs = env.reset()
    for _ in range(args.warmup):  # the JIT warms up
        masks = env.get_action_mask()
        obs, rewards, dones, infos = env.step(sample(rng, masks))
    env_time = 0.0
    episodes = 0
    checksum = 0.0
    t0 = time.perf_counter()
    c0 = time.process_time()
    for _ in range(args.steps):
        s = time.perf_counter()
        masks = env.get_action_mask()
        env_time += time.perf_counter() - s
        actions = sample(rng, masks)
        s = time.perf_counter()
        obs, rewards, dones, infos = env.step(actions)
        env_time += time.perf_counter() - s
        checksum += float(obs[:, 0, 0, 0].sum())  # the observation is read
        episodes += int(np.sum(dones))
    wall = time.perf_counter() - t0
    cpu = time.process_time() - c0
    rows = env.num_envs * args.steps
    print(
        json.dumps(
            {
                "env": cls.__name__,
                "map": args.map,
                "rows": env.num_envs,
                "steps": args.steps,
                "rows/s": rows / wall,
                "rows/cpu-s": rows / cpu,
                "env rows/s": rows / env_time,
                "episodes": episodes,
                "checksum": checksum,
            }
        )
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
