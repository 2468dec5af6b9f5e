"""Reproduce the paper's Table 3: HA and BeClone on the 4x4, 6x6 and 8x8 harvest maps.

Runs demonstrations and BC per map, then the A2C grid (maps x methods x seeds,
plus ``--masking off,on`` variants) in parallel processes or on Ray, keeps
finished runs and resumes interrupted ones, and writes table3.md, table3.csv and
curve-<map>.png in ``--out``. ``--report-only`` rebuilds the reports from the
run folders.
"""

from __future__ import annotations

import argparse

from beclone.learn.common import add_config_arguments, config_from_args

HELP = {
    "maps": "maps",
    "seeds": "seeds",
    "steps": "A2C env steps per run",
    "methods": "ha and/or beclone",
    "masking": "masking variants, off and/or on",
    "out": "output folder",
    "workers": "parallel runs (local backend)",
    "backend": "local or ray",
    "ray_address": "Ray cluster address",
    "experts": "demonstration experts",
    "demo_games": "demonstration games per expert",
    "keep_types": "demonstrated action types kept",
    "bc_epochs": "BC epochs",
    "skip_prob": "withhold each expert command with this probability while recording",
    "unit_masks": "unit-level masks in A2C and evaluation",
    "restrict_demos": "experts play only the commands the learner can give",
    "num_envs": "parallel games per run",
    "n_steps": "rollout horizon",
    "reward": "reward preset: paper, completed or shaped",
    "hidden": "hidden layer widths",
    "eval_episodes": "evaluation episodes per run",
    "log_every": "steps between metric rows",
    "checkpoint_every": "steps between checkpoints",
    "progress": "show a progress bar",
}


def _cls():
    from beclone.learn.reproduce import ReproduceConfig

    return ReproduceConfig


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_config_arguments(parser, _cls(), HELP, skip=("extra",))
    parser.add_argument("--report-only", action="store_true", help="only rebuild the reports from OUT/runs")


def run(args: argparse.Namespace) -> int:
    from beclone.learn import reproduce

    if args.progress is None:
        args.progress = True
    cfg = config_from_args(_cls(), args)
    if args.report_only:
        out = reproduce.build_reports(cfg.out, cfg.maps)
    else:
        out = reproduce.run(cfg)
        print(f"{out['runs']} runs ({out['ran_now']} run now) in {out['wall_seconds'] / 60:.1f} min")
    print(f"wrote {out['table_md']}, {out['table_csv']} and {len(out['curves'])} curve(s)")
    return 0
