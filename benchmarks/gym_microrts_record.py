"""Record a gym-microrts 0.6.0 self-play trajectory as a test fixture (observations, masks, actions, raw rewards).

Runs under the Python that has gym-microrts (see ``benchmarks/gym_microrts_env.py``
for how to install it)::

    gm/bin/python benchmarks/gym_microrts_record.py --map maps/8x8/basesWorkers8x8.xml --steps 300 \\
        --seed 1 --out tests/data/gym_microrts/basesWorkers8x8.seed1.npz

One game (``MicroRTSGridModeVecEnv(num_selfplay_envs=2)``, its public API),
random masked actions drawn as ``benchmarks/gym_microrts_env.py`` draws them,
until ``--steps`` or the first game end. The file holds, per step ``t`` and
player: ``obs`` (the 27 planes before the step, bit-packed), ``masks`` (the
``(h*w, 79)`` mask with the source-unit channel first, bit-packed), ``actions``
(the ``h*w*7`` action vector sent) and ``raw_rewards`` (the six reward
functions after the step). ``tests/env/test_gym_microrts_compat.py`` replays it
through ``parallel_env(compat="gym-microrts-0.6.0")``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--map", default="maps/8x8/basesWorkers8x8.xml")
    ap.add_argument("--steps", type=int, default=300)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--out", required=True)
    args = ap.parse_args()
    here = Path(__file__).resolve().parent
    sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != here]  # benchmarks/java/ shadows JPype's java
    sys.path.append(str(here))  # for the sampler of the benchmark driver
    from gym_microrts.envs.vec_env import MicroRTSGridModeVecEnv
    from gym_microrts_env import sample

    env = MicroRTSGridModeVecEnv(
        num_selfplay_envs=2,
        num_bot_envs=0,
        max_steps=2000,
        map_paths=[args.map],
        reward_weight=np.array([10.0, 1.0, 1.0, 0.2, 1.0, 4.0]),
    )
    rng = np.random.default_rng(args.seed)
    obs = env.reset()
    rec: dict[str, list] = {"obs": [], "masks": [], "actions": [], "raw_rewards": []}
    for _ in range(args.steps):
        masks = env.get_action_mask()
        full = np.concatenate([env.source_unit_mask[:, :, None], masks], axis=2)
        actions = sample(rng, masks)
        rec["obs"].append(np.packbits(np.asarray(obs, dtype=np.uint8), axis=-1))
        rec["masks"].append(np.packbits(full.astype(np.uint8), axis=-1))
        rec["actions"].append(actions.astype(np.int16))
        obs, rewards, dones, infos = env.step(actions)
        rec["raw_rewards"].append(np.array([i["raw_rewards"] for i in infos], dtype=np.float32))
        if dones.any():
            break
    np.savez_compressed(args.out, map=args.map, **{k: np.stack(v) for k, v in rec.items()})
    print(f"{args.out}: {len(rec['obs'])} steps")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
