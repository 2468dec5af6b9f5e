"""Reproduce the paper's Table 3: HA and BeClone on the 4x4, 6x6 and 8x8 harvest maps.

Runs demonstrations and BC per map, then the A2C grid (maps x methods x seeds,
plus ``--masking off,on`` variants) in parallel processes or on Ray, keeps
finished runs and resumes interrupted ones, and writes table3.md, table3.csv and
curve-<map>.png in ``--out``. ``--report-only`` rebuilds the reports from the
run folders.

``--recipe paper`` (the default) is exactly the paper's setup; ``--recipe plus``
is the improved recipe: the CeilingHarvester expert, noise-injected demos
(``--skip-prob 0.3``), 20 demo games, masking on with unit-level masks, A2C
``--lr 1e-5``, ``--entropy 0.01`` and ``--value-warmup 8000`` critic-only steps.
Options given explicitly win over the recipe. The A2C settings forwarded to every
run: ``--num-envs``, ``--n-steps``, ``--lr``, ``--entropy`` (``--entropy-coef``),
``--value-coef``, ``--gamma``, ``--max-grad-norm``, ``--value-warmup``,
``--reward``, ``--hidden``.
"""

from __future__ import annotations

import argparse

from beclone.learn.common import add_config_arguments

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
    "lr": "A2C Adam learning rate",
    "entropy_coef": "A2C entropy weight (also --entropy)",
    "value_coef": "A2C value-loss weight",
    "gamma": "discount",
    "max_grad_norm": "gradient norm clip",
    "value_warmup": "first steps of each run that train only the critic",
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
    from beclone.learn.reproduce import RECIPES

    parser.add_argument(
        "--recipe",
        choices=sorted(RECIPES),
        default="paper",
        help="paper: the paper's setup (default); plus: CeilingHarvester expert, --skip-prob 0.3, --demo-games 20, "
        "--masking on, --unit-masks, --lr 1e-5, --entropy 0.01, --value-warmup 8000 (explicit options win)",
    )
    add_config_arguments(parser, _cls(), HELP, skip=("extra",))
    parser.add_argument("--entropy", dest="entropy_coef", type=float, default=None, help="same as --entropy-coef")
    parser.add_argument("--report-only", action="store_true", help="only rebuild the reports from OUT/runs")


def run(args: argparse.Namespace) -> int:
    from beclone.learn import reproduce

    if args.progress is None:
        args.progress = True
    fields = _cls().__dataclass_fields__
    explicit = {k: v for k, v in vars(args).items() if k in fields and v is not None}
    cfg = reproduce.recipe_config(args.recipe, **explicit)
    if args.report_only:
        out = reproduce.build_reports(cfg.out, cfg.maps)
    else:
        out = reproduce.run(cfg)
        print(f"{out['runs']} runs ({out['ran_now']} run now) in {out['wall_seconds'] / 60:.1f} min")
    print(f"wrote {out['table_md']}, {out['table_csv']} and {len(out['curves'])} curve(s)")
    return 0
