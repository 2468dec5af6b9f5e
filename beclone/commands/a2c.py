"""Train with A2C from scratch (the paper's HA baseline) or from a BC checkpoint (BeClone).

Defaults are the paper's Table 2: Adam lr 0.0007, gamma 0.99, value weight 0.25,
entropy weight 0.1, gradient-norm clip 0.5, 2000-cycle episodes, 2M steps; 8
parallel games and 5-step rollouts. ``--init BC.pt`` transfers the BC weights
unchanged; ``--masking`` samples from masked logits (the paper does not);
``--opponent`` is a bot, ``checkpoint:PATH`` or ``self``. The run folder gets the
resolved config, metrics.csv, checkpoints (resumed after a kill) and final.pt.
"""

from __future__ import annotations

import argparse

from beclone.learn.common import add_config_arguments, config_from_args

HELP = {
    "map": "map: 4x4, 6x6, 8x8 or a map file",
    "out": "run folder",
    "steps": "total env steps",
    "num_envs": "parallel games",
    "n_steps": "rollout horizon per update",
    "lr": "Adam learning rate",
    "gamma": "discount",
    "value_coef": "value-loss weight (beta)",
    "entropy_coef": "entropy weight (eta)",
    "max_grad_norm": "gradient-norm clip",
    "value_warmup": "first steps train only the value network",
    "kl_coef": "weight of the KL to a frozen reference network (AlphaStar's KL to the supervised policy)",
    "kl_ref": "reference checkpoint of kl_coef (empty: init)",
    "seed": "seed",
    "init": "BC checkpoint to start from (empty: from scratch)",
    "masking": "mask the logits",
    "opponent": "opponent: bot spec, checkpoint:PATH or self",
    "reward": "reward preset: paper, completed or shaped",
    "reward_weights": "override component weights, e.g. shaping_empty_move=0.5",
    "max_cycles": "episode length in cycles",
    "representation": "global or gridnet",
    "repr_options": "representation options",
    "encoder": "network: mlp, conv or fcn (fully convolutional, GridNet only)",
    "hidden": "hidden layer widths",
    "eval_episodes": "evaluation episodes of the final policy",
    "eval_seed": "seed of the evaluation episodes",
    "eval_greedy": "evaluate the most likely action",
    "log_every": "steps between metric rows",
    "checkpoint_every": "steps between checkpoints",
    "resume": "continue from OUT/checkpoints/last.pt",
    "threads": "torch threads",
    "progress": "show a progress bar",
    "tensorboard": "also write TensorBoard events",
}


def _cls():
    from beclone.learn.configs import A2CConfig

    return A2CConfig


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_config_arguments(parser, _cls(), HELP)


def run(args: argparse.Namespace) -> int:
    from beclone.learn.a2c import run as a2c_run
    from beclone.learn.evaluate import fmt

    if args.progress is None:
        args.progress = True
    r = a2c_run(config_from_args(_cls(), args))
    e = r["eval"]
    sps = r.get("steps_per_second")
    print(
        f"{r['method']} on {r['map']} seed {r['seed']}: {r['steps']} steps"
        + (f" at {sps:.0f} steps/s" if sps else "")
        + f"; eval over {e['episodes']} episodes: t_first_harvest {fmt(e['t_first_harvest'])}, "
        f"t_first_return {fmt(e['t_first_return'])}, r {e['r']:.2f}, returned {e['returned']:.2f}"
    )
    print(f"checkpoint: {r['checkpoint']}")
    return 0
