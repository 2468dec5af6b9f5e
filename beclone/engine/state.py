"""Units and pending-action assignments: the pieces a game state is made of.

Units are read-only to everyone but the engine. Their attributes (``id``,
``type``, ``player``, ``x``, ``y``, ``hp``, ``resources``, ``alive``) read at
the speed of plain slots, but setting one raises ``AttributeError``: a policy
that tries ``unit.hp = 10`` fails. The engine changes units only through the
functions of this module (:func:`move_unit`, :func:`set_hp`, ...), which
write the slots directly. The underscored names (``_x``, ...) are the same
slots under their storage names; only the engine reads them.
"""

from __future__ import annotations

from beclone.engine.actions import UnitAction
from beclone.engine.units import UnitType


class _UnitSlots:
    """The storage of a unit; :class:`Unit` adds the public names and refuses writes."""

    __slots__ = ("_id", "_type", "_player", "_x", "_y", "_hp", "_res", "_alive")


class _WritableUnit(_UnitSlots):
    """The same layout with ordinary writes: a unit is filled in as one of these, then becomes a :class:`Unit`."""

    __slots__ = ()


_S = _UnitSlots.__dict__


class Unit(_UnitSlots):
    """A unit on the board: a resource pile (player -1), a building or a mobile unit."""

    __slots__ = ()

    id = _S["_id"]
    type = _S["_type"]
    player = _S["_player"]
    x = _S["_x"]
    y = _S["_y"]
    hp = _S["_hp"]
    resources = _S["_res"]
    alive = _S["_alive"]

    def __new__(cls, uid: int, utype: UnitType, player: int, x: int, y: int, hp: int, res: int) -> Unit:
        u = _new(_WritableUnit)
        u._id = uid
        u._type = utype
        u._player = player
        u._x = x
        u._y = y
        u._hp = hp
        u._res = res
        u._alive = True
        u.__class__ = cls
        return u

    def __setattr__(self, name: str, value) -> None:
        raise AttributeError(f"units are read-only: cannot set {name!r} of {self!r}")

    def __delattr__(self, name: str) -> None:
        raise AttributeError(f"units are read-only: cannot delete {name!r} of {self!r}")

    def __reduce__(self):
        return _restore_unit, (self._id, self._type, self._player, self._x, self._y, self._hp, self._res, self._alive)

    def copy(self) -> Unit:
        return copy_unit(self)

    def __repr__(self) -> str:
        return (
            f"Unit({self._id}, {self._type.name}, player={self._player}, "
            f"pos=({self._x},{self._y}), hp={self._hp}, res={self._res})"
        )


_new = object.__new__
_set_x = _S["_x"].__set__
_set_y = _S["_y"].__set__
_set_hp = _S["_hp"].__set__
_set_res = _S["_res"].__set__
_set_alive = _S["_alive"].__set__


def _restore_unit(uid, utype, player, x, y, hp, res, alive) -> Unit:
    u = Unit(uid, utype, player, x, y, hp, res)
    if not alive:
        _set_alive(u, False)
    return u


def copy_unit(u: Unit) -> Unit:
    """A copy of a unit (the engine's fast path for copying states)."""
    v = _new(_WritableUnit)
    v._id = u._id
    v._type = u._type
    v._player = u._player
    v._x = u._x
    v._y = u._y
    v._hp = u._hp
    v._res = u._res
    v._alive = u._alive
    v.__class__ = Unit
    return v


# ----------------------------------------------------------- engine writes
def move_unit(u: Unit, x: int, y: int) -> None:
    _set_x(u, x)
    _set_y(u, y)


def set_hp(u: Unit, hp: int) -> None:
    _set_hp(u, hp)


def set_resources(u: Unit, amount: int) -> None:
    _set_res(u, amount)


def mark_removed(u: Unit) -> None:
    _set_alive(u, False)


class Assignment:
    """A unit's pending action: issued at ``time``, finishing at ``finish``.

    ``seq`` is the global issue order; actions finishing in the same cycle run
    in that order (microRTS's LinkedHashMap insertion order). An action that
    replaces a unit's pending one inherits its ``seq``. ``batch`` numbers the
    ``issue`` call that stored it.
    """

    __slots__ = ("unit", "action", "time", "seq", "finish", "live", "cell", "cost", "batch")

    def __init__(self, unit: Unit, action: UnitAction, time: int, seq: int, finish: int = 0, batch: int = 0):
        self.unit = unit
        self.action = action
        self.time = time
        self.seq = seq
        self.finish = finish
        self.live = True
        self.cell = -1  # reserved cell, -1 for none
        self.cost = 0  # reserved money
        self.batch = batch

    def __repr__(self) -> str:
        return f"Assignment(unit={self.unit.id}, {self.action}@{self.time})"
