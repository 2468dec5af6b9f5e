"""Play one game between two bots and print its result.

    beclone play MAP --p0 BOT --p1 BOT [--p0-arg KEY=VALUE ...] [--p1-arg KEY=VALUE ...]
                 [--max-cycles N] [--seed S] [--utt 1|2|3]
                 [--conflicts cancel-both|cancel-random|alternating] [--partial]
                 [--trace FILE] [--gif FILE] [--ansi] [--json]

``BOT`` is a registered name (``beclone bots`` lists them), ``package.module:Class``,
``path/to/file.py:Class`` or ``checkpoint:PATH``. ``--p0-arg``/``--p1-arg`` pass
keyword arguments to the bot's class, one ``KEY=VALUE`` each (repeatable);
values that read as integers, floats, ``true``/``false`` or ``none`` are
converted, anything else is a string: ``--p1-arg seed=3 --p0-arg pathfinding=bfs``.

Defaults are microRTS's: unit-type table version 2, cancel-both conflicts,
3000 cycles. The result lists the winner (-1 for a draw), the final cycle, the
reason the game ended (elimination, time_limit, or a fault of one player:
crash, invalid, timeout) and, per player, resources harvested and returned,
units produced (by type), lost and killed, and actions the engine did not
carry out as asked (illegal, or for dead, busy or foreign units).

``--trace FILE`` (``.jsonl`` or ``.jsonl.gz``) records the game in the golden
schema so ``beclone replay`` can re-simulate it; ``--gif FILE`` renders an
animated GIF (one frame every ``--gif-every`` cycles); ``--ansi`` draws the
board in the terminal as the game runs.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from typing import Any

from beclone.errors import BecloneError
from beclone.match import MatchResult, play_match
from beclone.policy import PolicyError, make_policy


class PlayError(BecloneError, ValueError):
    """A bad ``beclone play`` argument."""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("map", help="map name (like 8x8/basesWorkers8x8.xml) or path to a microRTS map file")
    parser.add_argument("--p0", required=True, metavar="BOT", help="player 0's bot spec")
    parser.add_argument("--p1", required=True, metavar="BOT", help="player 1's bot spec")
    parser.add_argument("--p0-arg", action="append", default=[], metavar="KEY=VALUE", help="keyword argument for p0")
    parser.add_argument("--p1-arg", action="append", default=[], metavar="KEY=VALUE", help="keyword argument for p1")
    parser.add_argument("--max-cycles", type=int, default=3000, metavar="N", help="cycle limit (default 3000)")
    parser.add_argument("--seed", type=int, default=0, help="game seed (random damage, cancel-random, random bots)")
    parser.add_argument("--utt", type=int, choices=(1, 2, 3), default=2, help="unit-type table version (default 2)")
    parser.add_argument(
        "--conflicts",
        choices=("cancel-both", "cancel-random", "alternating"),
        default="cancel-both",
        help="how same-cycle reservation conflicts are resolved (default cancel-both)",
    )
    parser.add_argument("--partial", action="store_true", help="bots see only what their units see")
    parser.add_argument("--trace", metavar="FILE", help="write the game trace (golden schema) to FILE")
    parser.add_argument("--gif", metavar="FILE", help="write an animated GIF of the game to FILE")
    parser.add_argument("--gif-every", type=int, default=5, metavar="N", help="one GIF frame every N cycles (5)")
    parser.add_argument("--ansi", action="store_true", help="show the game live in the terminal")
    parser.add_argument("--delay", type=float, default=0.03, metavar="S", help="seconds per --ansi frame (0.03)")
    parser.add_argument("--json", action="store_true", help="print the result as one JSON object")


def parse_value(text: str) -> Any:
    """An argument value: int, float, bool, None, or the text itself."""
    low = text.lower()
    if low in ("true", "false"):
        return low == "true"
    if low in ("none", "null"):
        return None
    for conv in (int, float):
        try:
            return conv(text)
        except ValueError:
            pass
    return text


def parse_bot_args(items: list[str], option: str) -> dict[str, Any]:
    """``["k=v", ...]`` as keyword arguments; raises PlayError on an item without ``=``."""
    out: dict[str, Any] = {}
    for item in items:
        key, sep, value = item.partition("=")
        key = key.strip()
        if not sep or not key.isidentifier():
            raise PlayError(f"{option} {item!r}: expected KEY=VALUE with KEY a Python identifier")
        out[key] = parse_value(value.strip())
    return out


def format_result(r: MatchResult) -> str:
    """The human-readable result table."""
    names = [p.name for p in r.players]
    if r.winner >= 0:
        head = f"winner: player {r.winner} ({names[r.winner]}) at cycle {r.cycles} ({r.reason})"
    else:
        head = f"draw at cycle {r.cycles} ({r.reason})"
    lines = [f"map {r.map}  seed {r.seed}", head]
    if r.fault:
        lines.append(f"fault: player {r.fault_player} ({names[r.fault_player]}): {r.fault}")
    cols = ("player", "bot", "harvested", "returned", "produced", "lost", "killed", "invalid", "produced by type")
    rows = []
    for i, p in enumerate(r.players):
        by_type = ", ".join(f"{k} {v}" for k, v in sorted(p.produced_by_type.items())) or "-"
        rows.append(
            (
                str(i),
                p.name,
                str(p.harvested),
                str(p.returned),
                str(p.produced),
                str(p.lost),
                str(p.killed),
                str(p.invalid),
                by_type,
            )
        )
    widths = [max(len(row[c]) for row in [cols, *rows]) for c in range(len(cols))]
    for row in [cols, *rows]:
        lines.append("  ".join(cell.ljust(w) for cell, w in zip(row, widths)).rstrip())
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    if args.max_cycles < 1:
        raise PlayError(f"--max-cycles {args.max_cycles}: expected a positive number of cycles")
    if args.gif_every < 1:
        raise PlayError(f"--gif-every {args.gif_every}: expected a positive number of cycles")
    kw0 = parse_bot_args(args.p0_arg, "--p0-arg")
    kw1 = parse_bot_args(args.p1_arg, "--p1-arg")
    try:
        p0 = make_policy(args.p0, **kw0)
        p1 = make_policy(args.p1, **kw1)
    except PolicyError:
        raise
    except BecloneError:
        raise
    except Exception as e:  # a bot constructor that fails on its own arguments
        raise PolicyError(f"bot could not be created: {type(e).__name__}: {e}") from None

    from beclone.engine.maps import load_map

    game_map = load_map(args.map)
    hooks = []
    recorder = None
    if args.gif:
        from beclone.engine.render import FrameRecorder

        recorder = FrameRecorder(every=args.gif_every)
        hooks.append(recorder)
    if args.ansi:
        from beclone.engine.render import ansi_frame

        color = sys.stdout.isatty()

        def show(gs) -> None:
            sys.stdout.write(("\x1b[H\x1b[2J" if color else "") + ansi_frame(gs, color=color))
            sys.stdout.flush()
            if args.delay > 0:
                time.sleep(args.delay)

        hooks.append(show)

    def on_cycle(gs) -> None:
        for h in hooks:
            h(gs)

    if recorder is not None:
        recorder(game_map.new_game(args.utt, args.conflicts, args.seed))  # the t=0 frame
    result = play_match(
        game_map,
        p0,
        p1,
        max_cycles=args.max_cycles,
        utt=args.utt,
        conflicts=args.conflicts,
        seed=args.seed,
        partial=args.partial,
        trace=args.trace,
        on_cycle=on_cycle if hooks else None,
    )
    if recorder is not None:
        from beclone.engine.render import save_gif

        save_gif(recorder.frames, args.gif)
    if args.json:
        print(json.dumps(result.to_dict()))
    else:
        print(format_result(result))
        if args.trace:
            print(f"trace: {args.trace}")
        if args.gif:
            print(f"gif: {args.gif} ({len(recorder.frames)} frames)")
    return 0
