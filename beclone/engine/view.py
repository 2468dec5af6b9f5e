"""The read-only view of a game that a policy receives each cycle.

A view answers questions about the game as one player may see it; it has no
method that changes the game, and the units it hands out are read-only. With
``partial=True`` it is microRTS's partially observable view: a cell is visible
when its Euclidean distance to some own unit is at most that unit's sight
radius, and every non-own unit outside vision (resources included) is left
out, together with its pending action and reservations.

``seed`` is a per-game, per-player seed for policies that draw random numbers.
"""

from __future__ import annotations

from beclone.engine.actions import UnitAction
from beclone.engine.game import GameState
from beclone.engine.state import Unit
from beclone.engine.units import UnitTypeTable


class View:
    """What player ``player`` may see of ``gs``."""

    __slots__ = ("_gs", "_player", "_partial", "_seed", "_cache_t", "_cache", "_vis")

    def __init__(self, gs: GameState, player: int, partial: bool = False, seed: int = 0):
        self._gs = gs
        self._player = player
        self._partial = partial
        self._seed = seed
        self._cache_t = -1
        self._cache: tuple[Unit, ...] = ()
        self._vis: bytearray | None = None

    player = property(lambda self: self._player, doc="the player this view belongs to")
    partial = property(lambda self: self._partial, doc="True for microRTS's partially observable view")
    seed = property(lambda self: self._seed, doc="per-game, per-player seed for random policies")

    # -------------------------------------------------------------- board
    @property
    def time(self) -> int:
        return self._gs.time

    @property
    def width(self) -> int:
        return self._gs.width

    @property
    def height(self) -> int:
        return self._gs.height

    @property
    def utt(self) -> UnitTypeTable:
        return self._gs.utt

    @property
    def terrain(self) -> bytes:
        """Row-major terrain, 1 = wall (immutable bytes)."""
        return self._gs.terrain

    @property
    def resources(self) -> tuple[int, ...]:
        """Every player's money."""
        return tuple(self._gs.res)

    @property
    def my_resources(self) -> int:
        return self._gs.res[self.player]

    def is_wall(self, x: int, y: int) -> bool:
        return self._gs.is_wall(x, y)

    def in_bounds(self, x: int, y: int) -> bool:
        return self._gs.in_bounds(x, y)

    # -------------------------------------------------------------- units
    def _refresh(self) -> None:
        gs = self._gs
        key = gs.time * 1_000_003 + len(gs.units)
        if key == self._cache_t:
            return
        self._cache_t = key
        if not self.partial:
            self._cache = tuple(gs.units)
            return
        vis = self._visibility()
        w = gs.width
        me = self.player
        self._cache = tuple(u for u in gs.units if u._player == me or vis[u._x + u._y * w])

    def _visibility(self) -> bytearray:
        gs = self._gs
        w, h = gs.width, gs.height
        vis = bytearray(w * h)
        for u in gs.units:
            if u._player != self.player:
                continue
            r = u._type.sight_radius
            r2 = r * r
            for y in range(max(0, u._y - r), min(h, u._y + r + 1)):
                dy2 = (y - u._y) ** 2
                for x in range(max(0, u._x - r), min(w, u._x + r + 1)):
                    if (x - u._x) ** 2 + dy2 <= r2:
                        vis[x + y * w] = 1
        self._vis = vis
        return vis

    @property
    def units(self) -> tuple[Unit, ...]:
        """Visible units in unit-list order."""
        self._refresh()
        return self._cache

    def my_units(self) -> list[Unit]:
        return [u for u in self.units if u._player == self.player]

    def enemy_units(self) -> list[Unit]:
        me = self.player
        return [u for u in self.units if u._player >= 0 and u._player != me]

    def resource_units(self) -> list[Unit]:
        return [u for u in self.units if u._type.is_resource]

    def visible(self, x: int, y: int) -> bool:
        if not self.partial:
            return True
        self._refresh()
        vis = self._vis if self._vis is not None else self._visibility()
        return self._gs.in_bounds(x, y) and bool(vis[x + y * self._gs.width])

    def _seen(self, u: Unit | None) -> Unit | None:
        if u is None or not self.partial or u._player == self.player:
            return u
        return u if self.visible(u._x, u._y) else None

    def unit_at(self, x: int, y: int) -> Unit | None:
        return self._seen(self._gs.unit_at(x, y))

    def unit(self, uid: int) -> Unit | None:
        return self._seen(self._gs.unit(uid))

    def is_idle(self, unit: Unit) -> bool:
        return unit._id not in self._gs.pending

    def action_of(self, unit: Unit) -> tuple[UnitAction, int] | None:
        """The unit's pending action and its issue time, or None when idle or unseen."""
        if self._seen(unit) is None:
            return None
        a = self._gs.pending.get(unit._id)
        return (a.action, a.time) if a is not None else None

    def legal_actions(self, unit: Unit, none_duration: int = 10) -> list[UnitAction]:
        return self._gs.legal_actions(unit, none_duration)

    def is_legal(self, unit: Unit, action: UnitAction) -> bool:
        return self._gs.is_legal(unit, action)

    def duration(self, unit: Unit, action: UnitAction) -> int:
        return self._gs.duration(unit, action)

    # ------------------------------------------------------ reservations
    def free(self, x: int, y: int) -> bool:
        """In the map, no wall, no (visible) unit, not the target of a (visible) pending move/produce."""
        gs = self._gs
        if not self.partial:
            return gs.free(x, y)
        if gs.is_wall(x, y) or self.unit_at(x, y) is not None:
            return False
        a = gs._reserved.get(x + y * gs.width)
        return a is None or self._seen(a.unit) is None

    def reserved_cells(self) -> set[int]:
        gs = self._gs
        if not self.partial:
            return set(gs._reserved)
        return {c for c, a in gs._reserved.items() if self._seen(a.unit) is not None}

    def reserved_money(self, player: int) -> int:
        return self._gs.reserved_money(player)

    def action_allowed(self, unit: Unit, action: UnitAction) -> bool:
        """Consistent with all (visible) reservations (microRTS's ``isUnitActionAllowed``)."""
        if not self.partial:
            return self._gs.action_allowed(unit, action)
        gs = self._gs
        if action.type == 1:  # move
            from beclone.engine.actions import DX, DY

            d = action.parameter
            nx, ny = unit._x + DX[d], unit._y + DY[d]
            if gs.is_wall(nx, ny) or self.unit_at(nx, ny) is not None:
                return False
        cell, cost = gs.usage(unit, action)
        if cell >= 0 and cell in self.reserved_cells():
            return False
        for p in range(len(gs.res)):
            reserved = gs.reserved_money(p)
            spend = cost if p == unit._player else 0
            if reserved != 0 and spend + reserved > gs.res[p]:
                return False
        return True

    # ------------------------------------------------------------ search
    def game_copy(self) -> GameState:
        """A deep copy of the game as this player may see it, for look-ahead searches to play on.

        The copy is the engine's own state: it can be issued to and cycled
        freely, and nothing done to it reaches the real game. Under partial
        observability it holds only what this player sees (the units out of
        sight are left out, with their pending actions), as microRTS's
        partially observable state does.
        """
        if not self.partial:
            return self._gs.clone()
        self._refresh()
        vis = self._vis if self._vis is not None else self._visibility()
        w = self._gs.width
        me = self._player
        return self._gs._copy(lambda u: u._player == me or vis[u._x + u._y * w])

    # -------------------------------------------------------------- result
    def gameover(self) -> bool:
        return self._gs.gameover()

    def winner(self) -> int:
        return self._gs.winner()

    def __repr__(self) -> str:
        return f"View(player={self.player}, t={self.time}, partial={self.partial})"
