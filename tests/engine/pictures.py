"""Build small game states from ASCII pictures, for scenario tests.

A picture is one text row per board row, cells separated by spaces::

    $20  .   B0
    W0   #   .

=========  ==================================================
 token      cell
=========  ==================================================
 ``.``      empty
 ``#``      wall
 ``$N``     resource pile holding N
 ``Xp``     unit of type letter X owned by player p, where X is
            B Base, K Barracks, W Worker, L Light, H Heavy,
            R Ranged; optional suffixes ``hN`` (hit points)
            and ``cN`` (carried resources): ``W0c1``, ``B1h1``
=========  ==================================================

Units get IDs 0, 1, ... in reading order (row by row, left to right), which is
also their unit-list order.
"""

from __future__ import annotations

import re

from beclone.engine.game import GameState
from beclone.engine.state import Unit
from beclone.engine.units import UnitTypeTable, unit_type_table

TYPES = {"B": "Base", "K": "Barracks", "W": "Worker", "L": "Light", "H": "Heavy", "R": "Ranged"}
_UNIT = re.compile(r"^([BKWLHR])(\d)(?:h(\d+))?(?:c(\d+))?$")


def game(
    picture: str,
    res: tuple[int, ...] = (5, 5),
    utt: int | UnitTypeTable = 2,
    conflicts: str = "cancel-both",
    seed: int = 0,
    busy_units: str = "replace",
) -> GameState:
    """A game at time 0 on the pictured board."""
    table = utt if isinstance(utt, UnitTypeTable) else unit_type_table(utt)
    rows = [line.split() for line in picture.strip("\n").splitlines() if line.strip()]
    width, height = len(rows[0]), len(rows)
    if any(len(r) != width for r in rows):
        raise ValueError("every picture row needs the same number of cells")
    terrain = bytearray(width * height)
    units = []
    for y, row in enumerate(rows):
        for x, tok in enumerate(row):
            if tok == ".":
                continue
            if tok == "#":
                terrain[x + y * width] = 1
                continue
            uid = len(units)
            if tok.startswith("$"):
                units.append(Unit(uid, table["Resource"], -1, x, y, 1, int(tok[1:])))
                continue
            m = _UNIT.match(tok)
            if not m:
                raise ValueError(f"unknown picture token {tok!r}")
            ut = table[TYPES[m.group(1)]]
            hp = int(m.group(3)) if m.group(3) else ut.hp
            carried = int(m.group(4)) if m.group(4) else 0
            units.append(Unit(uid, ut, int(m.group(2)), x, y, hp, carried))
    return GameState(width, height, terrain, list(res), units, table, conflicts, seed, busy_units=busy_units)


def at(gs: GameState, x: int, y: int) -> str:
    """The token of the unit at (x, y) as type letter + player, '$N' for piles, '.' when empty."""
    u = gs.unit_at(x, y)
    if u is None:
        return "."
    if u.type.is_resource:
        return f"${u.resources}"
    return {v: k for k, v in TYPES.items()}[u.type.name] + str(u.player)


def pending(gs: GameState, uid: int) -> str | None:
    """The pending action of a unit as ``action@issue_time``, or None when idle."""
    a = gs.pending.get(uid)
    return f"{a.action}@{a.time}" if a is not None else None


def run(gs: GameState, cycles: int) -> None:
    for _ in range(cycles):
        gs.cycle()


def run_to(gs: GameState, t: int) -> None:
    while gs.time < t:
        gs.cycle()
