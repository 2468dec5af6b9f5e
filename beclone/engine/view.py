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

from beclone.engine.actions import DX, DY, MOVE, UnitAction
from beclone.engine.game import GameState
from beclone.engine.legal import ResourceUsage, UnitOptions
from beclone.engine.state import Unit
from beclone.engine.units import UnitTypeTable


class View:
    """What player ``player`` may see of ``gs``."""

    __slots__ = ("_gs", "_player", "_partial", "_seed", "_cache_t", "_cache", "_vis", "_ledger_key", "_ledger_cache")

    def __init__(self, gs: GameState, player: int, partial: bool = False, seed: int = 0):
        self._gs = gs
        self._player = player
        self._partial = partial
        self._seed = seed
        self._cache_t = -1
        self._cache: tuple[Unit, ...] = ()
        self._vis: bytearray | None = None
        self._ledger_key: tuple | None = None
        self._ledger_cache: ResourceUsage | None = None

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
        return self._gs.res[self._player]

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
        if not self._partial:
            self._cache = tuple(gs.units)
            return
        vis = self._visibility()
        w = gs.width
        me = self._player
        self._cache = tuple(u for u in gs.units if u._player == me or vis[u._x + u._y * w])

    def _visibility(self) -> bytearray:
        gs = self._gs
        w, h = gs.width, gs.height
        vis = bytearray(w * h)
        for u in gs.units:
            if u._player != self._player:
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

    def units_of(self, player: int) -> list[Unit]:
        """The (visible) units of ``player`` (-1: the resource piles) in unit-list order (a fresh list)."""
        got = self._gs.units_of(player)
        if not self._partial or player == self._player:
            return got
        self._refresh()
        vis = self._vis if self._vis is not None else self._visibility()
        w = self._gs.width
        return [u for u in got if vis[u._x + u._y * w]]

    def my_units(self) -> list[Unit]:
        return self.units_of(self._player)

    def enemy_units(self) -> list[Unit]:
        players = len(self._gs.res)
        if players == 2:
            return self.units_of(1 - self._player)
        me = self._player
        return [u for u in self.units if u._player >= 0 and u._player != me]

    def resource_units(self) -> list[Unit]:
        return [u for u in self.units_of(-1) if u._type.is_resource]

    def visible(self, x: int, y: int) -> bool:
        if not self._partial:
            return True
        self._refresh()
        vis = self._vis if self._vis is not None else self._visibility()
        return self._gs.in_bounds(x, y) and bool(vis[x + y * self._gs.width])

    def _seen(self, u: Unit | None) -> Unit | None:
        if u is None or not self._partial or u._player == self._player:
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
        if unit is None or (self._partial and self._seen(unit) is None):
            return None
        a = self._gs.pending.get(unit._id)
        return (a.action, a.time) if a is not None else None

    def idle_units(self) -> list[Unit]:
        """The player's own units that have no pending action, in unit-list order."""
        return self._gs.idle_units(self._player)

    def idle_ids(self) -> set[int]:
        """The IDs of :meth:`idle_units` (a fresh set)."""
        return self._gs.idle_ids(self._player)

    def idle_count(self) -> int:
        """How many of the player's own units have no pending action (O(1))."""
        return self._gs.idle_count(self._player)

    def legal_actions(self, unit: Unit, none_duration: int = 10) -> list[UnitAction]:
        """The unit's legal actions (:func:`beclone.engine.legal.legal_actions`).

        Legality reads only the unit's neighbouring cells and, for a ranged
        attacker, the enemies within its range: all within the unit's own sight
        for the unit-type tables of microRTS, so the answer is the same under
        partial observability.
        """
        return self._gs.legal_actions(unit, none_duration)

    def is_legal(self, unit: Unit, action: UnitAction) -> bool:
        return self._gs.is_legal(unit, action)

    def unit_options(self, unit: Unit) -> UnitOptions:
        """The unit's legal actions taken apart (:func:`beclone.engine.legal.unit_options`)."""
        return self._gs.unit_options(unit)

    def duration(self, unit: Unit, action: UnitAction) -> int:
        return self._gs.duration(unit, action)

    def usage(self, unit: Unit, action: UnitAction) -> tuple[int | None, int]:
        """``(cell or None, cost)`` the action would reserve (:func:`beclone.engine.legal.usage`)."""
        return self._gs.usage(unit, action)

    # ------------------------------------------------------ reservations
    def resource_usage(self) -> ResourceUsage:
        """The ledger of the pending actions this player can see (a fresh copy it may merge into).

        With full observability that is every pending action of both players;
        under partial observability only those of own and visible units count,
        as in microRTS's ``PartiallyObservableGameState``. Every reservation
        query of the view answers from this ledger.
        """
        if not self._partial:
            return self._gs.resource_usage()
        return self._ledger().copy()

    def _ledger(self) -> ResourceUsage:
        gs = self._gs
        key = (gs.time, gs._batch, len(gs.units))
        if self._ledger_key != key:
            self._ledger_key = key
            self._ledger_cache = ResourceUsage.of_pending(gs, self._seen_unit if self._partial else None)
        return self._ledger_cache

    def _seen_unit(self, u: Unit) -> bool:
        return self._seen(u) is not None

    def free(self, x: int, y: int) -> bool:
        """In the map, no wall, no (visible) unit, not the target of a (visible) pending move/produce."""
        gs = self._gs
        if not self._partial:
            return gs.free(x, y)
        if gs.is_wall(x, y) or self.unit_at(x, y) is not None:
            return False
        return x + y * gs.width not in self._ledger().cells

    def occupancy(self) -> bytearray:
        """Per cell, 1 where a wall or a (visible) unit is, else 0 (a fresh bytearray; microRTS's ``getAllFree`` negated)."""
        gs = self._gs
        if not self._partial:
            return gs.occupancy()
        occ = bytearray(gs.terrain)
        w = gs.width
        for u in self.units:
            occ[u._x + u._y * w] = 1
        return occ

    def reserved_cells(self) -> set[int]:
        """Cells targeted by the (visible) pending moves and produces (a fresh set)."""
        return set(self._ledger().cells)

    def reserved_money(self, player: int) -> int:
        """Money the (visible) pending productions of ``player`` reserve."""
        return self._ledger().money[player]

    def action_allowed(self, unit: Unit, action: UnitAction) -> bool:
        """microRTS's ``isUnitActionAllowed`` against what this player sees.

        A move's target must be in the map, free terrain and empty of visible
        units, and the action consistent with :meth:`resource_usage`
        (see :func:`beclone.engine.legal.action_allowed`).
        """
        gs = self._gs
        if not self._partial:
            return gs.action_allowed(unit, action)
        if action.type == MOVE:
            d = action.parameter
            nx, ny = unit._x + DX[d], unit._y + DY[d]
            if gs.is_wall(nx, ny) or self.unit_at(nx, ny) is not None:
                return False
        cell, cost = gs.usage(unit, action)
        return self._ledger().admits(cell, cost, unit._player, gs.res)

    # ------------------------------------------------------------ search
    def game_copy(self) -> GameState:
        """A deep copy of the game as this player may see it, for look-ahead searches to play on.

        The copy is the engine's own state: it can be issued to and cycled
        freely, and nothing done to it reaches the real game. Under partial
        observability it holds only what this player sees (the units out of
        sight are left out, with their pending actions), as microRTS's
        partially observable state does.
        """
        if not self._partial:
            return self._gs.clone()
        self._refresh()
        vis = self._vis if self._vis is not None else self._visibility()
        w = self._gs.width
        me = self._player
        return self._gs._copy(lambda u: u._player == me or vis[u._x + u._y * w])

    # -------------------------------------------------------------- result
    def gameover(self) -> bool:
        """Whether the game is over: the true result, also under partial observability.

        microRTS's ``PartiallyObservableGameState`` answers from what the
        player sees (game over as soon as no enemy unit is in sight); this view
        answers for the real game, so a policy is never told it has won while
        enemies are only out of sight.
        """
        return self._gs.gameover()

    def winner(self) -> int:
        """The real game's winner (-1 while undecided or on a draw), also under partial observability."""
        return self._gs.winner()

    def __repr__(self) -> str:
        return f"View(player={self.player}, t={self.time}, partial={self.partial})"
