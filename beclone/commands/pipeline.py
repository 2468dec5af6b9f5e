"""The BeClone pipeline on one map with built-in defaults: demos, BC, A2C, evaluation and a report.

``beclone pipeline`` (4x4 map, WorkerRush and WorkerDefense demonstrations, BC,
A2C from the BC weights and from scratch, 150k steps each) finishes in a few
minutes on 2 cores and writes ``runs/pipeline/report.md``.
"""

from __future__ import annotations

import argparse

from beclone.learn.common import add_config_arguments, config_from_args

HELP = {
    "map": "map: 4x4, 6x6, 8x8 or a map file",
    "out": "output folder",
    "experts": "demonstration experts",
    "demo_games": "demonstration games per expert",
    "bc_epochs": "BC epochs",
    "restrict_demos": "experts play only the commands the learner can give",
    "steps": "A2C env steps per method",
    "masking": "masked A2C",
    "reward": "reward preset: paper, completed or shaped",
    "baseline": "also train A2C from scratch",
    "seed": "seed",
    "num_envs": "parallel games",
    "hidden": "hidden layer widths",
    "eval_episodes": "evaluation episodes",
    "log_every": "steps between metric rows",
    "progress": "show progress bars",
}


def _cls():
    from beclone.learn.pipeline import PipelineConfig

    return PipelineConfig


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_config_arguments(parser, _cls(), HELP)


def run(args: argparse.Namespace) -> int:
    from beclone.learn.pipeline import report_path
    from beclone.learn.pipeline import run as pipeline_run

    if args.progress is None:
        args.progress = True
    cfg = config_from_args(_cls(), args)
    pipeline_run(cfg)
    path = report_path(cfg.out)
    print(path.read_text(encoding="utf-8"))
    print(f"wrote {path}")
    return 0
