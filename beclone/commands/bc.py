"""Train the actor-critic's policy by behaviour cloning on a demonstration dataset.

Cross-entropy summed over the action components, masks applied to the logits,
Adam, held-out validation games, early stopping; per-epoch losses and
per-component accuracies go to ``OUT/metrics.csv`` and the best weights to
``OUT/final.pt``. ``--inverse-dynamics --idm-data LABELLED`` first trains an
inverse-dynamics model on a labelled dataset recorded with ``--next-obs`` and
trains on the labels it infers for ``--data`` (which may be state-only).
"""

from __future__ import annotations

import argparse
import json

from beclone.config import add_config_arguments, add_config_file_argument, config_from_args


def _cls():
    from beclone.learn.configs import BCConfig

    return BCConfig


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_config_file_argument(parser)
    add_config_arguments(parser, _cls())


def run(args: argparse.Namespace) -> int:
    from beclone.learn.bc import run as bc_run

    if args.progress is None:
        args.progress = True
    summary = bc_run(config_from_args(_cls(), args))
    best = summary["best"]
    print(f"wrote {summary['checkpoint']} ({summary['train']} train / {summary['val']} validation samples)")
    print("best epoch: " + json.dumps({k: round(v, 4) if isinstance(v, float) else v for k, v in best.items()}))
    if "idm" in summary and "recovered_actions" in summary["idm"]:
        print(f"inverse dynamics recovered {100 * summary['idm']['recovered_actions']:.1f}% of the recorded actions")
    return 0
