"""Unit actions: the six action types of microRTS, their parameters and text form.

An action is an immutable :class:`UnitAction` value. Fields that an action type
does not use hold fixed defaults, so plain tuple equality is microRTS's
``UnitAction.equals``: wait/move/harvest/return compare the parameter, attack
compares the target cell, produce compares direction and unit type.

==========  ===  ==========================  ===============================
 type        id   parameter                   duration (cycles)
==========  ===  ==========================  ===============================
 wait        0    number of cycles            the parameter
 move        1    direction                   unit's move_time
 harvest     2    direction of the resource   unit's harvest_time
 return      3    direction of the stockpile  unit's move_time (not return_time)
 produce     4    direction, unit type name   produced type's produce_time
 attack      5    absolute target (x, y)      unit's attack_time
==========  ===  ==========================  ===============================

Directions: up 0 (dy -1), right 1 (dx +1), down 2 (dy +1), left 3 (dx -1);
the origin is the top-left corner and a cell's index is ``x + y * width``.
"""

from __future__ import annotations

import re
from typing import NamedTuple

from beclone.engine.units import UnitType, UnitTypeTable

NONE, MOVE, HARVEST, RETURN, PRODUCE, ATTACK = range(6)
ACTION_NAMES = ("wait", "move", "harvest", "return", "produce", "attack_location")
UP, RIGHT, DOWN, LEFT = range(4)
NO_DIRECTION = -1
DIRECTION_NAMES = ("up", "right", "down", "left")
DX = (0, 1, 0, -1)
DY = (-1, 0, 1, 0)


class UnitAction(NamedTuple):
    """One unit's action. Build it with :func:`wait`, :func:`move`, ... ."""

    type: int
    parameter: int = NO_DIRECTION
    x: int = -1
    y: int = -1
    unit_type: str | None = None

    @property
    def direction(self) -> int:
        """The direction of a move/harvest/return/produce, else -1."""
        return self.parameter if MOVE <= self.type <= PRODUCE else NO_DIRECTION

    def duration(self, utype: UnitType, table: UnitTypeTable) -> int:
        """How many cycles this action takes for a unit of type ``utype``."""
        t = self.type
        if t == NONE:
            return self.parameter
        if t == MOVE or t == RETURN:
            return utype.move_time
        if t == HARVEST:
            return utype.harvest_time
        if t == ATTACK:
            return utype.attack_time
        if t == PRODUCE:
            return table[self.unit_type].produce_time
        return 0

    def __str__(self) -> str:
        t = self.type
        if t == NONE:
            return f"wait({self.parameter})"
        if t == ATTACK:
            return f"attack_location({self.x},{self.y})"
        d = DIRECTION_NAMES[self.parameter] if 0 <= self.parameter < 4 else str(self.parameter)
        if t == PRODUCE:
            return f"produce({d},{self.unit_type})"
        return f"{ACTION_NAMES[t]}({d})"


def wait(cycles: int = 10) -> UnitAction:
    """Do nothing for ``cycles`` cycles (microRTS's NONE)."""
    return UnitAction(NONE, cycles)


def move(direction: int) -> UnitAction:
    return UnitAction(MOVE, direction)


def harvest(direction: int) -> UnitAction:
    return UnitAction(HARVEST, direction)


def return_(direction: int) -> UnitAction:
    return UnitAction(RETURN, direction)


def produce(direction: int, unit_type: str) -> UnitAction:
    return UnitAction(PRODUCE, direction, -1, -1, unit_type)


def attack(x: int, y: int) -> UnitAction:
    return UnitAction(ATTACK, NO_DIRECTION, x, y)


_ACTION_RE = re.compile(r"^\s*([a-z_]+)\(([^)]*)\)\s*$")


def parse_action(text: str) -> UnitAction:
    """Parse the text form used in traces: ``move(left)``, ``produce(up,Worker)``, ..."""
    m = _ACTION_RE.match(text)
    if not m:
        raise ValueError(f"not an action: {text!r}")
    name, args = m.group(1), [a.strip() for a in m.group(2).split(",")] if m.group(2) else []
    try:
        if name in ("wait", "none"):
            return wait(int(args[0]))
        if name == "attack_location":
            return attack(int(args[0]), int(args[1]))
        # out-of-range directions are written as numbers; they read back unchanged
        direction = DIRECTION_NAMES.index(args[0]) if args[0] in DIRECTION_NAMES else int(args[0])
        if name == "move":
            return move(direction)
        if name == "harvest":
            return harvest(direction)
        if name == "return":
            return return_(direction)
        if name == "produce":
            return produce(direction, args[1])
    except (IndexError, ValueError):
        pass
    raise ValueError(f"not an action: {text!r}")
