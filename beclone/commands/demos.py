"""Record expert demonstrations as a dataset (shards + manifest.json) in the learner's representation.

By default WorkerRush and WorkerDefense each play 100 games against Idle on the
4x4 harvest map, cycle limit 2000, and every command they give is kept. The
paper's data keeps only the harvesting workers' moves, harvests and returns:
``--keep-types move,harvest,return --units harvesters``. Several maps of one
size go into one dataset with ``--maps``; maps of several board sizes give one
dataset per size, in ``OUT/<WxH>/`` under one manifest (``beclone bc`` trains
an ``fcn`` network on all of them).
"""

from __future__ import annotations

import argparse

from beclone.config import add_config_arguments, add_config_file_argument, config_from_args


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_config_file_argument(parser)
    add_config_arguments(parser, _config_class())


def _config_class():
    from beclone.learn.demos import DemoConfig

    return DemoConfig


def run(args: argparse.Namespace) -> int:
    from beclone.learn.demos import read_manifest, record

    cfg = config_from_args(_config_class(), args)
    out = record(cfg, progress=True)
    m = read_manifest(out)
    print(
        f"wrote {out} ({m['representation']['name']} representation): {m['samples']} samples {m['samples_by_action_type']}; skipped {m['skipped']}"
    )
    for key, s in m["expert_scores"].items():
        print(f"  {key}: mean returned {s['mean_returned']:.1f}, win rate {s['win_rate']:.2f} over {s['games']} games")
    return 0
