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

from beclone.config import add_config_arguments, add_config_file_argument, config_from_args


def _cls():
    from beclone.learn.configs import A2CConfig

    return A2CConfig


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_config_file_argument(parser)
    add_config_arguments(parser, _cls())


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
