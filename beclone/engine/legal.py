"""Legality and reservations: which actions a unit may take, and what pending and chosen actions reserve.

This module is the one home of these rules. The game state, the view, the
abstraction layer of the scripted bots, the random players and the env's
representations all ask it; nobody outside the engine rebuilds them.

Legal actions (microRTS's ``Unit.getUnitActions`` / ``canExecuteAction``)
--------------------------------------------------------------------------

``legal_actions(gs, unit, none_duration=10)``
    the unit's legal actions, in microRTS's order: attacks (every adjacent
    enemy, or every enemy within Euclidean range for a ranged unit, in
    unit-list order), harvests from adjacent piles (carrying nothing) or
    returns to adjacent own stockpiles (carrying), productions of each
    affordable type (in ``produces`` order) into each open neighbouring cell,
    moves into each open neighbouring cell, and ``wait(none_duration)``.
    Neighbours are visited up, right, down, left; a cell is open when it is in
    the map, not a wall and holds no unit (reservations do not matter here).
    The actions are shared immutable values.
``is_legal(gs, unit, action)``
    whether ``action`` is in that list (for a wait, any integer duration).
``unit_options(gs, unit) -> UnitOptions``
    the same list taken apart, for encoders that turn it into masks:
    ``attacks`` (target offsets ``(dx, dy)``), ``harvests`` and ``returns``
    (directions), ``produces`` (affordable :class:`UnitType` objects),
    ``moves`` (directions) and ``open`` (directions a production may go to).
    ``legal_actions`` is exactly: an attack per ``attacks``, a harvest per
    ``harvests``, a return per ``returns``, for each type in ``produces`` a
    produce per direction in ``open``, a move per ``moves``, then the wait.
``options_key(gs, unit)``
    a hashable value such that, for one unit, equal keys mean equal
    ``unit_options``: ``(cell, carried resources, the player's money when
    the unit produces else -1, neighbours)``, ``neighbours`` being what
    stands on the cell's in-map neighbours (a unit or None), in
    ``neighbour_table`` order. None for ranged attackers, whose options
    depend on every enemy.
``options_keys(gs, units)``
    ``[options_key(gs, u) for u in units]`` in one call, for encoders that
    remember each unit's options between cycles.

Reservations (microRTS's ``ResourceUsage``)
-------------------------------------------

``usage(gs, unit, action) -> (cell, cost)`` (``usage_of(unit, action, width, utt)`` without a game)
    what an action reserves: the target cell of a move or produce (microRTS's
    raw ``x + dx + (y + dy) * width``, so an off-board target of an illegal
    action still names some number) or None, and a production's cost.
:class:`ResourceUsage`
    a ledger of reserved cells and money per player with microRTS's
    ``consistentWith`` and ``merge``. ``ResourceUsage.of_pending(gs)`` is the
    ledger of every pending action; ``View.resource_usage()`` that of the
    pending actions the view's player can see.
``action_allowed(gs, unit, action, ledger=None)``
    microRTS's ``GameState.isUnitActionAllowed``: a move's target must be in
    the map, free terrain and empty, and the action must be consistent with
    the ledger (default: all pending actions).

``GameState`` has ``legal_actions``, ``is_legal``, ``unit_options``,
``options_key``, ``options_keys``, ``usage`` and ``action_allowed`` as methods (the same
functions), and ``resource_usage()``.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from functools import lru_cache
from numbers import Integral
from operator import itemgetter
from typing import TYPE_CHECKING, NamedTuple

from beclone.engine.actions import ATTACK, DX, DY, HARVEST, MOVE, NONE, PRODUCE, RETURN, UnitAction
from beclone.engine.state import Unit
from beclone.engine.units import UnitType, UnitTypeTable

if TYPE_CHECKING:
    from beclone.engine.game import GameState

MOVE_ACTIONS = tuple(UnitAction(MOVE, d) for d in range(4))
HARVEST_ACTIONS = tuple(UnitAction(HARVEST, d) for d in range(4))
RETURN_ACTIONS = tuple(UnitAction(RETURN, d) for d in range(4))
WAIT_ACTIONS = tuple(UnitAction(NONE, n) for n in range(256))
WAIT10 = WAIT_ACTIONS[10]
_BIT = (1, 2, 4, 8)
_OFFSETS = tuple((DX[d], DY[d]) for d in range(4))


def _by_mask(per_direction: Sequence[UnitAction]) -> tuple[tuple[UnitAction, ...], ...]:
    """For each set of directions (bit d for direction d), the actions of those directions in direction order."""
    return tuple(tuple(per_direction[d] for d in range(4) if mask & _BIT[d]) for mask in range(16))


MOVES_BY_MASK = _by_mask(MOVE_ACTIONS)
# per direction bit (1 up, 2 right, 4 down, 8 left), that direction's harvest / return
HARVEST_BY_BIT = tuple(HARVEST_ACTIONS[_BIT.index(b)] if b in _BIT else None for b in range(9))
RETURN_BY_BIT = tuple(RETURN_ACTIONS[_BIT.index(b)] if b in _BIT else None for b in range(9))


class UnitOptions(NamedTuple):
    """A unit's legal actions taken apart (see the module docstring); directions 0 up, 1 right, 2 down, 3 left."""

    attacks: tuple[tuple[int, int], ...]
    harvests: tuple[int, ...]
    returns: tuple[int, ...]
    produces: tuple[UnitType, ...]
    moves: tuple[int, ...]
    open: tuple[int, ...]


# ------------------------------------------------------------------ lookup tables
@lru_cache(maxsize=64)
def neighbour_table(width: int, height: int) -> tuple[tuple[tuple[int, int], ...], ...]:
    """Per cell, the ``(direction, cell)`` pairs of its in-map neighbours, in the order up, right, down, left."""
    table = []
    for c in range(width * height):
        x, y = c % width, c // width
        row = []
        for d in range(4):
            nx, ny = x + DX[d], y + DY[d]
            if 0 <= nx < width and 0 <= ny < height:
                row.append((d, nx + ny * width))
        table.append(tuple(row))
    return tuple(table)


@lru_cache(maxsize=64)
def neighbour_bits_table(width: int, height: int) -> tuple[tuple[tuple[int, int], ...], ...]:
    """:func:`neighbour_table` with each direction ``d`` given as its bit ``1 << d``: ``(cell, bit)`` pairs."""
    return tuple(tuple((c, _BIT[d]) for d, c in row) for row in neighbour_table(width, height))


@lru_cache(maxsize=64)
def attack_table(width: int, height: int) -> tuple[UnitAction, ...]:
    """Per cell, the attack action that targets it."""
    return tuple(UnitAction(ATTACK, -1, c % width, c // width) for c in range(width * height))


@lru_cache(maxsize=16)
def produce_table(utt: UnitTypeTable) -> tuple[tuple[tuple[int, UnitType, tuple], ...], ...]:
    """Per type ID, for each type it produces in ``produces`` order: (cost, type, the produce actions by direction set).

    The third item, indexed by a set of directions (bit d for direction d),
    gives the produce actions toward those directions in direction order.
    """
    return tuple(
        tuple(
            (utt[name].cost, utt[name], _by_mask([UnitAction(PRODUCE, d, -1, -1, name) for d in range(4)]))
            for name in ut.produces
        )
        for ut in utt.types
    )


@lru_cache(maxsize=16)
def cheapest_produce(utt: UnitTypeTable) -> tuple[int, ...]:
    """Per type ID, the lowest cost of the types it produces (0 for a type that produces nothing)."""
    return tuple(min((utt[name].cost for name in ut.produces), default=0) for ut in utt.types)


def _no_neighbours(grid) -> tuple:
    return ()


@lru_cache(maxsize=64)
def neighbour_getters(width: int, height: int) -> tuple[Callable, ...]:
    """Per cell, a function of the occupancy list returning what stands on the cell's neighbours."""
    out = []
    for row in neighbour_table(width, height):
        cells = [c for _, c in row]
        if not cells:
            out.append(_no_neighbours)
        elif len(cells) == 1:
            get = itemgetter(cells[0])
            out.append(lambda grid, get=get: (get(grid),))
        else:
            out.append(itemgetter(*cells))
    return tuple(out)


# ------------------------------------------------------------------ legal actions
def legal_actions(gs: GameState, unit: Unit, none_duration: int = 10) -> list[UnitAction]:
    """The unit's legal actions in microRTS's order (``Unit.getUnitActions``); see the module docstring."""
    ut = unit._type
    me = unit._player
    occ = gs._occ  # 0 exactly where neither a wall nor a unit is
    out: list[UnitAction] = []
    opened = 0  # bit d set: the neighbour in direction d is open
    gathered = None  # harvests or returns: listed after every attack
    melee = ut.can_attack and ut.attack_range == 1
    harvester = ut.can_harvest
    empty = unit._res == 0
    for c, bit in gs._nbr_bits[unit._x + unit._y * gs.width]:
        if not occ[c]:
            opened |= bit
            continue
        o = gs._grid[c]
        if o is None:  # a wall
            continue
        op = o._player
        if melee and op >= 0 and op != me:
            out.append(gs._attacks[c])
        if harvester:
            if empty:
                if o._type.is_resource:
                    if gathered is None:
                        gathered = [HARVEST_BY_BIT[bit]]
                    else:
                        gathered.append(HARVEST_BY_BIT[bit])
            elif op == me and o._type.is_stockpile:
                if gathered is None:
                    gathered = [RETURN_BY_BIT[bit]]
                else:
                    gathered.append(RETURN_BY_BIT[bit])
    if not melee and ut.can_attack:
        attacks = gs._attacks
        x, y = unit._x, unit._y
        r2 = ut.attack_range * ut.attack_range
        w = gs.width
        for o in gs.units:
            op = o._player
            if op < 0 or op == me:
                continue
            dx, dy = o._x - x, o._y - y
            if dx * dx + dy * dy <= r2:
                out.append(attacks[o._x + o._y * w])
    if gathered is not None:
        out += gathered
    if opened:
        if ut.produces:
            money = gs.res[me]
            if money >= gs._cheapest[ut.id]:
                for cost, _, by_mask in gs._produce[ut.id]:
                    if money >= cost:
                        out += by_mask[opened]
        if ut.can_move:
            out += MOVES_BY_MASK[opened]
    if none_duration == 10:
        out.append(WAIT10)
    elif type(none_duration) is int and 0 <= none_duration < 256:
        out.append(WAIT_ACTIONS[none_duration])
    else:
        out.append(UnitAction(NONE, none_duration))
    return out


def unit_options(gs: GameState, unit: Unit) -> UnitOptions:
    """The unit's legal actions taken apart (see :class:`UnitOptions` and the module docstring)."""
    ut = unit._type
    me = unit._player
    grid = gs._grid
    terrain = gs.terrain
    melee = ut.can_attack and ut.attack_range == 1
    harvester = ut.can_harvest
    empty = unit._res == 0
    attacks: list[tuple[int, int]] = []
    gathered: list[int] = []  # harvest directions (carrying nothing) or return directions (carrying)
    open_dirs: list[int] = []
    for d, c in gs._nbrs[unit._x + unit._y * gs.width]:
        o = grid[c]
        if o is None:
            if not terrain[c]:
                open_dirs.append(d)
            continue
        op = o._player
        if melee and op >= 0 and op != me:
            attacks.append(_OFFSETS[d])
        if harvester:
            if empty:
                if o._type.is_resource:
                    gathered.append(d)
            elif op == me and o._type.is_stockpile:
                gathered.append(d)
    if ut.can_attack and not melee:
        ux, uy = unit._x, unit._y
        r2 = ut.attack_range * ut.attack_range
        for o in gs.units:
            if o._player < 0 or o._player == me:
                continue
            dx, dy = o._x - ux, o._y - uy
            if dx * dx + dy * dy <= r2:
                attacks.append((dx, dy))
    produces: tuple[UnitType, ...] = ()
    moves: tuple[int, ...] = ()
    opened = tuple(open_dirs)
    if opened:
        if ut.produces:
            money = gs.res[me]
            produces = tuple(pt for cost, pt, _ in gs._produce[ut.id] if money >= cost)
        if ut.can_move:
            moves = opened
    gathered_t = tuple(gathered)
    return UnitOptions(
        tuple(attacks), gathered_t if empty else (), () if empty else gathered_t, produces, moves, opened
    )


def options_key(gs: GameState, unit: Unit) -> tuple | None:
    """A key such that equal keys of one unit mean equal :func:`unit_options` (None for ranged attackers)."""
    ut = unit._type
    if ut.can_attack and ut.attack_range != 1:
        return None
    c = unit._x + unit._y * gs.width
    return (c, unit._res, gs.res[unit._player] if ut.produces else -1, gs._around[c](gs._grid))


def options_keys(gs: GameState, units: Iterable[Unit]) -> list[tuple | None]:
    """:func:`options_key` of each of ``units``, in order."""
    around = gs._around
    grid = gs._grid
    w = gs.width
    money = gs.res
    out: list[tuple | None] = []
    add = out.append
    for u in units:
        ut = u._type
        if ut.can_attack and ut.attack_range != 1:
            add(None)
        else:
            c = u._x + u._y * w
            add((c, u._res, money[u._player] if ut.produces else -1, around[c](grid)))
    return out


def is_legal(gs: GameState, unit: Unit, action: UnitAction) -> bool:
    """Whether ``action`` is in the unit's legal list (microRTS's ``canExecuteAction``)."""
    t = action.type
    if t == NONE:
        return type(action.parameter) is int or isinstance(action.parameter, Integral)
    ut = unit._type
    w = gs.width
    x, y = unit._x, unit._y
    if t == ATTACK:
        if not ut.can_attack:
            return False
        tx, ty = action.x, action.y
        if not (0 <= tx < w and 0 <= ty < gs.height):
            return False
        target = gs._grid[tx + ty * w]
        if target is None or target._player < 0 or target._player == unit._player:
            return False
        dx, dy = tx - x, ty - y
        if ut.attack_range == 1:
            return abs(dx) + abs(dy) == 1
        return dx * dx + dy * dy <= ut.attack_range * ut.attack_range
    d = action.parameter
    if not ((type(d) is int or isinstance(d, Integral)) and 0 <= d < 4):
        return False
    nx, ny = x + DX[d], y + DY[d]
    if not (0 <= nx < w and 0 <= ny < gs.height):
        return False
    c = nx + ny * w
    if t == MOVE:
        return ut.can_move and not gs._occ[c]  # no wall, no unit
    if t == HARVEST:
        other = gs._grid[c]
        return ut.can_harvest and unit._res == 0 and other is not None and other._type.is_resource
    if t == RETURN:
        other = gs._grid[c]
        return (
            ut.can_harvest
            and unit._res > 0
            and other is not None
            and other._type.is_stockpile
            and other._player == unit._player
        )
    if t == PRODUCE:
        name = action.unit_type
        if name not in gs.utt:
            return False
        pt = gs.utt[name]
        return pt.id in ut.produces_ids and gs.res[unit._player] >= pt.cost and not gs._occ[c]
    return False


# ------------------------------------------------------------------ reservations
def usage(gs: GameState, unit: Unit, action: UnitAction) -> tuple[int | None, int]:
    """``(cell or None, cost)`` an action reserves, as microRTS's ``UnitAction.resourceUsage``."""
    t = action.type
    if t == MOVE:
        d = action.parameter
        return unit._x + DX[d] + (unit._y + DY[d]) * gs.width, 0
    if t == PRODUCE:
        d = action.parameter
        return unit._x + DX[d] + (unit._y + DY[d]) * gs.width, gs.utt[action.unit_type].cost
    return None, 0


def usage_of(unit: Unit, action: UnitAction, width: int, utt: UnitTypeTable) -> tuple[int | None, int]:
    """:func:`usage` on a board of ``width`` columns with the unit-type table ``utt`` (no game needed)."""
    t = action.type
    if t == MOVE:
        d = action.parameter
        return unit._x + DX[d] + (unit._y + DY[d]) * width, 0
    if t == PRODUCE:
        d = action.parameter
        return unit._x + DX[d] + (unit._y + DY[d]) * width, utt[action.unit_type].cost
    return None, 0


class ResourceUsage:
    """Reserved cells and money per player: microRTS's ``ResourceUsage``.

    ``cells`` is a set of cell indices, ``money`` a list indexed by player.
    microRTS's consistency test is not symmetric in the money: ``a`` is
    consistent with ``b`` when they share no cell and, for every player ``p``
    that ``b`` spends money of, ``a.money[p] + b.money[p]`` does not exceed
    that player's money. Both directions are used by the reference:

    * :meth:`fits` is ``self.consistentWith(action)`` (the money test only for
      the player the action spends for): ``PlayerAction.consistentWith``,
      RandomAI and the abstraction layer's ``translateActions``;
    * :meth:`admits` is ``action.consistentWith(self)`` (the money test for
      every player with money in the ledger): ``isUnitActionAllowed``,
      RandomBiasedAI and gym-microrts's ``fromVectorAction``.

    :meth:`try_fit` and :meth:`try_admit` test and, when the action passes,
    merge it in one call (the usual "if consistent, merge" of the reference).
    """

    __slots__ = ("cells", "money")

    def __init__(self, cells: Iterable[int] = (), money: Sequence[int] = (0, 0)):
        self.cells: set[int] = set(cells)
        self.money: list[int] = list(money)

    @classmethod
    def of_pending(cls, gs: GameState, seen: Callable[[Unit], bool] | None = None) -> ResourceUsage:
        """The ledger of every pending action (of the units ``seen`` accepts, when given)."""
        if seen is None:
            return gs.resource_usage()
        r = cls.__new__(cls)
        r.cells = {c for c, a in gs._reserved.items() if seen(a.unit)}
        r.money = [sum(a.cost for a in d.values() if seen(a.unit)) if d else 0 for d in gs._producing]
        return r

    def copy(self) -> ResourceUsage:
        r = ResourceUsage.__new__(ResourceUsage)
        r.cells = set(self.cells)
        r.money = list(self.money)
        return r

    def add(self, cell: int | None, cost: int, player: int) -> None:
        """Merge one action's usage (as returned by :func:`usage`)."""
        if cell is not None:
            self.cells.add(cell)
        if cost:
            self.money[player] += cost

    def merge(self, other: ResourceUsage) -> None:
        """microRTS's ``merge``: take on the other ledger's cells and money."""
        self.cells |= other.cells
        for p, m in enumerate(other.money):
            self.money[p] += m

    def consistent_with(self, other: ResourceUsage, money: Sequence[int]) -> bool:
        """microRTS's ``this.consistentWith(other, gs)``, ``money`` being the players' money."""
        if not self.cells.isdisjoint(other.cells):
            return False
        mine = self.money
        for p, m in enumerate(other.money):
            if m:
                total = mine[p] + m
                if total > 0 and total > money[p]:
                    return False
        return True

    def fits(self, cell: int | None, cost: int, player: int, money: Sequence[int]) -> bool:
        """Whether this ledger is consistent with an action's usage (``self.consistentWith(action)``)."""
        if cell is not None and cell in self.cells:
            return False
        if cost:
            total = self.money[player] + cost
            return not (total > 0 and total > money[player])
        return True

    def admits(self, cell: int | None, cost: int, player: int, money: Sequence[int]) -> bool:
        """Whether an action's usage is consistent with this ledger (``action.consistentWith(self)``)."""
        if cell is not None and cell in self.cells:
            return False
        if any(self.money):  # only players with money in the ledger are tested
            for p, m in enumerate(self.money):
                if m:
                    total = m + (cost if p == player else 0)
                    if total > 0 and total > money[p]:
                        return False
        return True

    def try_fit(self, cell: int | None, cost: int, player: int, money: Sequence[int]) -> bool:
        """:meth:`fits`, and if so :meth:`add` the action's usage (microRTS's "if consistent, merge")."""
        if cell is not None:
            if cell in self.cells:
                return False
            if cost:
                total = self.money[player] + cost
                if total > 0 and total > money[player]:
                    return False
                self.money[player] += cost
            self.cells.add(cell)
        elif cost:
            total = self.money[player] + cost
            if total > 0 and total > money[player]:
                return False
            self.money[player] += cost
        return True

    def try_admit(self, cell: int | None, cost: int, player: int, money: Sequence[int]) -> bool:
        """:meth:`admits`, and if so :meth:`add` the action's usage."""
        if cell is not None and cell in self.cells:
            return False
        used = self.money
        if any(used):  # only players with money in the ledger are tested
            for p, m in enumerate(used):
                if m:
                    total = m + (cost if p == player else 0)
                    if total > 0 and total > money[p]:
                        return False
        if cell is not None:
            self.cells.add(cell)
        if cost:
            used[player] += cost
        return True

    def __eq__(self, other: object) -> bool:
        return isinstance(other, ResourceUsage) and self.cells == other.cells and self.money == other.money

    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        return f"ResourceUsage(cells={sorted(self.cells)}, money={self.money})"


def action_allowed(gs: GameState, unit: Unit, action: UnitAction, ledger: ResourceUsage | None = None) -> bool:
    """microRTS's ``isUnitActionAllowed`` against ``ledger`` (default: every pending action of both players)."""
    t = action.type
    if t == MOVE:
        d = action.parameter
        nx, ny = unit._x + DX[d], unit._y + DY[d]
        if not (0 <= nx < gs.width and 0 <= ny < gs.height):
            return False
        c = nx + ny * gs.width
        if gs.terrain[c] != 0 or gs._grid[c] is not None:
            return False
    cell, cost = usage(gs, unit, action)
    if ledger is not None:
        return ledger.admits(cell, cost, unit._player, gs.res)
    if cell is not None and cell in gs._reserved:
        return False
    for p, producing in enumerate(gs._producing):
        if producing:
            reserved = sum(a.cost for a in producing.values())
            spend = cost if p == unit._player else 0
            total = reserved + spend
            if reserved != 0 and total > 0 and total > gs.res[p]:
                return False
    return True
