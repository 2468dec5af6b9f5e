"""Reproduce the paper's Table 3: HA and BeClone on the 4x4, 6x6 and 8x8 harvest maps.

Runs demonstrations and BC per map, then the A2C grid (maps x methods x seeds,
plus ``--masking off,on`` variants) in parallel processes or on Ray, keeps
finished runs and resumes interrupted ones, and writes table3.md, table3.csv and
curve-<map>.png in ``--out``. ``--report-only`` rebuilds the reports from the
run folders.

``--recipe paper`` (the default) is exactly the paper's setup; ``--recipe plus``
is the improved recipe: the CeilingHarvester expert, noise-injected demos
(``--skip-prob 0.3``), 20 demo games, masking on with unit-level masks, and for
BeClone fine-tuning settings (``--beclone-lr 1e-5``, ``--beclone-entropy-coef
0.01``, ``--beclone-value-warmup 8000`` critic-only steps) while HA keeps the
paper's from-scratch settings. Options given explicitly win over the recipe.

Every A2C option (``--steps``, ``--lr``, ``--entropy-coef``...) sets that field for
both methods; ``--ha-FIELD`` and ``--beclone-FIELD`` set it for one (and win over
the shared one). ``--config FILE.toml`` reads the same settings from a file (top-level
grid and shared A2C fields, tables ``[ha]`` and ``[beclone]``, ``recipe``); options given
win over it, and per-method settings over shared ones. The table lists the settings of
every row. A folder that holds
runs of other settings is refused unless ``--force``; ``--report-only`` rebuilds
the reports of the grid the folder was made with.
"""

from __future__ import annotations

import argparse

from beclone.config import add_config_arguments, add_config_file_argument, explicit_args, load_toml


def _classes():
    from beclone.learn.configs import A2CConfig
    from beclone.learn.reproduce import ReproduceConfig

    return ReproduceConfig, A2CConfig


def add_arguments(parser: argparse.ArgumentParser) -> None:
    from beclone.learn.reproduce import GRID_SET, RECIPES

    grid, a2c = _classes()
    add_config_file_argument(parser)
    parser.add_argument(
        "--recipe",
        choices=sorted(RECIPES),
        default=None,
        help="paper: the paper's setup (default); plus: CeilingHarvester expert, --skip-prob 0.3, --demo-games 20, "
        "--masking on, --unit-masks, and for BeClone --beclone-lr 1e-5, --beclone-entropy-coef 0.01, "
        "--beclone-value-warmup 8000 (explicit options win)",
    )
    add_config_arguments(parser, grid)
    parser.add_argument("--report-only", action="store_true", help="only rebuild the reports of the grid in OUT")
    shared = parser.add_argument_group("A2C settings of both methods")
    add_config_arguments(shared, a2c, skip=GRID_SET)
    shared.add_argument("--entropy", dest="entropy_coef", type=float, default=None, help="same as --entropy-coef")
    for method, title in (("ha", "HA (from scratch)"), ("beclone", "BeClone (from the BC weights)")):
        g = parser.add_argument_group(f"A2C settings of {title} only (win over the shared ones)")
        add_config_arguments(g, a2c, skip=GRID_SET, prefix=f"{method}-", dest_prefix=f"{method}.")


def run(args: argparse.Namespace) -> int:
    from beclone.learn import reproduce
    from beclone.learn.reproduce import GRID_SET

    grid, a2c = _classes()
    if args.report_only:
        out = reproduce.build_reports(args.out or grid.out, args.maps)
        print(f"{out['results']} runs in the table")
    else:
        if args.progress is None:
            args.progress = True
        explicit = explicit_args(grid, args) | explicit_args(a2c, args)
        for method in ("ha", "beclone"):
            explicit |= {f"{method}.{k}": v for k, v in explicit_args(a2c, args, f"{method}.").items()}
        for k in GRID_SET:
            if k not in {f for f in grid.__dataclass_fields__}:
                explicit.pop(k, None)
        from_file = {}
        if args.config:
            from_file = reproduce.overrides_from_table(load_toml(args.config, "reproduce config"), args.config)
        recipe = args.recipe or from_file.pop("recipe", "paper")
        from_file.pop("recipe", None)
        cfg = reproduce.recipe_config(recipe, **(from_file | explicit))
        out = reproduce.run(cfg)
        print(f"{out['runs']} runs ({out['ran_now']} run now) in {out['wall_seconds'] / 60:.1f} min")
    if out["missing"] or out["stale"]:
        print(f"not in the table: {len(out['missing'])} unfinished, {len(out['stale'])} made with other settings")
    print(f"wrote {out['table_md']}, {out['table_csv']} and {len(out['curves'])} curve(s)")
    return 0
