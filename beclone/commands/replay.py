"""Re-simulate a recorded game and check every recorded state.

``beclone replay TRACE --map MAP`` reads a trace in the JSON-lines schema
(``.jsonl`` or ``.jsonl.gz``), issues its recorded actions on a fresh game of
MAP, runs each cycle and compares the engine's state with every recorded one.
It prints ``identical`` and exits 0, or prints the first differing cycle and
unit and exits 1. ``--gif out.gif`` also renders the replay as an animated GIF
(``--every``, ``--cell`` and ``--fps`` set its frames). A malformed trace or
map is reported in one sentence with exit status 2.
"""

from __future__ import annotations

import argparse
import sys

from beclone.engine.game import CONFLICT_POLICIES
from beclone.engine.maps import load_map


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("trace", help="trace file (.jsonl or .jsonl.gz)")
    parser.add_argument("--map", required=True, help="map name under maps/ (8x8/basesWorkers8x8.xml) or a file path")
    parser.add_argument("--utt", type=int, choices=(1, 2, 3), default=2, help="unit-type table version (default 2)")
    parser.add_argument(
        "--conflicts", choices=sorted(CONFLICT_POLICIES), default="cancel-both", help="move-conflict policy"
    )
    parser.add_argument("--seed", type=int, default=0, help="seed of the game's generator (v3 damage, cancel-random)")
    parser.add_argument("--gif", help="also write the replay as an animated GIF to this path")
    parser.add_argument("--every", type=int, default=1, help="GIF: one frame every N cycles (default 1)")
    parser.add_argument("--cell", type=int, default=24, help="GIF: pixels per cell (default 24)")
    parser.add_argument("--fps", type=float, default=20.0, help="GIF: frames per second (default 20)")


def run(args: argparse.Namespace) -> int:
    from beclone.engine.trace import replay

    gs = load_map(args.map).new_game(utt=args.utt, conflict_policy=args.conflicts, seed=args.seed)
    if args.gif:
        from beclone.engine.render import replay_frames, save_gif

        if args.every < 1 or args.cell < 8 or args.fps <= 0:
            print("beclone replay: error: --every must be >= 1, --cell >= 8 and --fps > 0", file=sys.stderr)
            return 2
        frames, result = replay_frames(args.trace, gs, every=args.every, cell=args.cell)
    else:
        result = replay(args.trace, gs)
    if result.identical:
        print("identical")
        win = gs.winner()
        outcome = f"player {win} wins" if gs.gameover() and win >= 0 else "draw" if gs.gameover() else "no winner yet"
        print(f"{result.cycles} cycles checked, final t={gs.time}, {outcome}")
    else:
        where = f"cycle {result.time}" + (f", unit {result.unit_id}" if result.unit_id is not None else "")
        print(f"differs at {where}: {result.message}")
    if args.gif:
        save_gif(frames, args.gif, fps=args.fps)
        print(f"wrote {args.gif} ({len(frames)} frames)")
    return 0 if result.identical else 1
