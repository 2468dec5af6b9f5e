"""Record expert demonstrations as a dataset (shards + manifest.json) in the learner's representation.

By default WorkerRush and WorkerDefense each play 100 games against Idle on the
4x4 harvest map, cycle limit 2000, and every command they give is kept. The
paper's data keeps only the harvesting workers' moves, harvests and returns:
``--keep-types move,harvest,return --units harvesters``. Several maps of one
size go into one dataset with ``--maps``.
"""

from __future__ import annotations

import argparse

from beclone.learn.common import add_config_arguments, config_from_args

HELP = {
    "out": "dataset folder to write",
    "maps": "maps: paper names 4x4,6x6,8x8 or map files, all of one size",
    "experts": "expert policy specs",
    "opponents": "opponent policy specs (each expert plays --games games against each)",
    "seats": "seats the expert plays from: 0, 1 or 0,1",
    "driver": "DAgger: a policy (e.g. checkpoint:runs/bc/final.pt) plays the expert's seat; the expert only labels",
    "driver_greedy_games": "of the games per expert, opponent, seat and map, how many the driver plays with its likeliest actions",
    "games": "games per expert, opponent and map",
    "max_cycles": "cycle limit of a game",
    "seed": "seed of game 0 (game i uses seed + i)",
    "representation": "representation: global or gridnet",
    "repr_options": "representation options, e.g. full_actions=true",
    "keep_types": "action types to keep (empty keeps all)",
    "units": "all units, or only harvesters",
    "restrict": "play only the kept commands (the learner's own action set)",
    "skip_prob": "withhold each expert command with this probability (noise injection)",
    "next_obs": "also store the observation at which each command finished",
    "state_only": "leave out the action labels (for --inverse-dynamics)",
    "shard_size": "samples per shard",
    "force": "replace an existing dataset",
    "utt": "unit-type table version",
    "conflicts": "conflict policy",
}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_config_arguments(parser, _config_class(), HELP)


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
