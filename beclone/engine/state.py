"""Units and pending-action assignments: the pieces a game state is made of.

Units are read-only to everyone but the engine: their public attributes are
properties, and only the engine writes the underscored slots. A policy that
tries ``unit.hp = 10`` gets an ``AttributeError``.
"""

from __future__ import annotations

from beclone.engine.actions import UnitAction
from beclone.engine.units import UnitType


class Unit:
    """A unit on the board: a resource pile (player -1), a building or a mobile unit."""

    __slots__ = ("_id", "_type", "_player", "_x", "_y", "_hp", "_res", "_alive")

    def __init__(self, uid: int, utype: UnitType, player: int, x: int, y: int, hp: int, res: int):
        self._id = uid
        self._type = utype
        self._player = player
        self._x = x
        self._y = y
        self._hp = hp
        self._res = res
        self._alive = True

    id = property(lambda self: self._id, doc="unit ID (unique within a game)")
    type = property(lambda self: self._type, doc="the UnitType")
    player = property(lambda self: self._player, doc="owner: 0, 1, or -1 for resources")
    x = property(lambda self: self._x)
    y = property(lambda self: self._y)
    hp = property(lambda self: self._hp, doc="hit points")
    resources = property(lambda self: self._res, doc="carried resources, or a pile's amount")
    alive = property(lambda self: self._alive, doc="False once removed from the board")

    def copy(self) -> Unit:
        u = Unit(self._id, self._type, self._player, self._x, self._y, self._hp, self._res)
        u._alive = self._alive
        return u

    def __repr__(self) -> str:
        return (
            f"Unit({self._id}, {self._type.name}, player={self._player}, "
            f"pos=({self._x},{self._y}), hp={self._hp}, res={self._res})"
        )


def copy_unit(u: Unit) -> Unit:
    """A copy of a unit (the engine's fast path for copying states)."""
    v = _new_unit(Unit)
    v._id = u._id
    v._type = u._type
    v._player = u._player
    v._x = u._x
    v._y = u._y
    v._hp = u._hp
    v._res = u._res
    v._alive = u._alive
    return v


_new_unit = object.__new__


class Assignment:
    """A unit's pending action: issued at ``time``, finishing at ``finish``.

    ``seq`` is the global issue order; actions finishing in the same cycle run
    in that order (microRTS's LinkedHashMap insertion order). An action that
    replaces a unit's pending one inherits its ``seq``. ``batch`` numbers the
    ``issue`` call that stored it.
    """

    __slots__ = ("unit", "action", "time", "seq", "finish", "live", "cell", "cost", "batch")

    def __init__(self, unit: Unit, action: UnitAction, time: int, seq: int):
        self.unit = unit
        self.action = action
        self.time = time
        self.seq = seq
        self.finish = 0
        self.live = True
        self.cell = -1  # reserved cell, -1 for none
        self.cost = 0  # reserved money
        self.batch = 0

    def __repr__(self) -> str:
        return f"Assignment(unit={self.unit.id}, {self.action}@{self.time})"
