"""The BeClone pipeline on one map with built-in defaults: demos, BC, A2C, evaluation and a report.

``beclone pipeline`` (4x4 map, WorkerRush and WorkerDefense demonstrations, BC,
A2C from the BC weights and from scratch, 150k steps each) finishes in a few
minutes on 2 cores and writes ``runs/pipeline/report.md``.
"""

from __future__ import annotations

import argparse

from beclone.config import add_config_arguments, add_config_file_argument, config_from_args


def _cls():
    from beclone.learn.pipeline import PipelineConfig

    return PipelineConfig


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_config_file_argument(parser)
    add_config_arguments(parser, _cls())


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
