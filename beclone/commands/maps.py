"""List the shipped microRTS maps, or show one in detail.

``beclone maps`` prints one row per map under the packaged ``maps/`` folder:
its name (the name other commands accept), size, wall cells, resource piles
and each player's money and units (B Base, K Barracks, W Worker, L Light,
H Heavy, R Ranged). ``beclone maps --details NAME`` prints the board and the
unit list of one map (a shipped name or a file path); ``--filter TEXT`` keeps
the rows whose name contains TEXT.
"""

from __future__ import annotations

import argparse
import sys
from collections import Counter

from beclone.engine.maps import GameMap, list_maps, load_map

_ORDER = ("Base", "Barracks", "Worker", "Light", "Heavy", "Ranged")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--details", metavar="NAME", help="show the board and units of one map")
    parser.add_argument("--filter", metavar="TEXT", default="", help="only maps whose name contains TEXT")
    parser.add_argument("--utt", type=int, choices=(1, 2, 3), default=2, help="unit-type table for --details")


def player_summary(m: GameMap, player: int) -> str:
    """A short count of one player's units, like ``1B 1W``."""
    from beclone.engine.render import LETTERS

    counts = Counter(u.type for u in m.units if u.player == player)
    parts = [f"{counts[t]}{LETTERS[t]}" for t in _ORDER if counts[t]]
    return " ".join(parts) or "-"


def run(args: argparse.Namespace) -> int:
    if args.details:
        return _details(args.details, args.utt)
    names = [n for n in list_maps() if args.filter.lower() in n.lower()]
    rows = []
    for name in names:
        m = load_map(name)
        piles = [u.resources for u in m.units if u.type == "Resource"]
        players = "  ".join(f"P{p} {r}$ {player_summary(m, p)}" for p, r in enumerate(m.resources))
        rows.append((name, f"{m.width}x{m.height}", str(sum(m.terrain)), f"{len(piles)} ({sum(piles)})", players))
    header = ("map", "size", "walls", "piles (total)", "players: money, units")
    widths = [max(len(r[i]) for r in [header, *rows]) for i in range(4)]
    for r in [header, *rows]:
        print("  ".join(c.ljust(w) for c, w in zip(r[:4], widths)) + "  " + r[4])
    print(f"{len(rows)} maps")
    return 0


def _details(name: str, utt: int) -> int:
    from beclone.engine.render import ansi_frame

    m = load_map(name)
    gs = m.new_game(utt=utt)
    print(f"{m.name}: {m.width}x{m.height}, {sum(m.terrain)} wall cells, players' money {list(m.resources)}")
    print(ansi_frame(gs, color=sys.stdout.isatty()), end="")
    print("units (unit-list order):")
    for u in m.units:
        owner = "resource" if u.player < 0 else f"player {u.player}"
        extra = f"amount {u.resources}" if u.type == "Resource" else f"hp {u.hitpoints}, carrying {u.resources}"
        print(f"  ID {u.id:>3}  {u.type:<8} {owner:<9} at ({u.x},{u.y})  {extra}")
    return 0
