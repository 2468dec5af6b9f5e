"""The abstraction layer of microRTS's scripted bots: high-level orders turned into unit actions.

A bot built on :class:`AbstractionLayerAI` gives its units *orders* (move to a
cell, harvest, attack a unit, train a type, build a type at a cell, stand idle)
and the layer turns them, every cycle, into unit actions that are consistent
with every reservation in the game, the way microRTS's ``AbstractionLayerAI``
does:

1. Orders are kept in a dict from unit ID to order, in insertion order; giving a
   unit a new order replaces the old one in place (the position is kept), and
   an order that is dropped and given again goes to the end.
2. ``translate``: walk the orders in that order; drop those whose unit is gone
   or that are completed; for each unit that is idle in the engine, ask its
   order for an action. ``claimed`` collects the cells (and money) the actions
   asked for so far reserve, and the pathfinder treats claimed cells as blocked.
3. Start from the reservations of all pending actions of both players and
   accept each wanted action in order only when its cell is not reserved yet
   and its cost fits the player's money; accepted ones reserve as they go.
4. Every idle own unit without an accepted action gets ``wait(10)``.

Returned list: accepted actions in order-dict order, then the waits in
unit-list order (that is the order the reference bots list them in).

============  ==============================================================
 order         action produced for an idle unit
============  ==============================================================
 MoveTo        first A* step to the cell; done when the unit stands on it
 Harvest       empty: step next to the resource, then harvest it;
               carrying: step next to the base, then return; done when the
               needed target is gone
 Attack        attack when the target is within attack range (Euclidean),
               else step toward a cell in range; done when the target is gone
 Train         produce toward the free neighbour with the best score (minus
               the Manhattan distance to the nearest resource for harvesters,
               to the nearest enemy otherwise; ties: up, right, down, left);
               one shot
 Build         step next to the cell, then produce toward it; done when any
               unit stands on the cell
 IdleOrder     attack the first enemy in range, else nothing; never done
============  ==============================================================

Every move is checked like microRTS's ``isUnitActionAllowed``: the cell must be
in the map, free terrain and empty, it must not be reserved by a pending
action, and for every player with money reserved, that reservation plus the
action's cost must fit the player's money.
"""

from __future__ import annotations

from agents.pathfinding import Geometry, geometry, pathfinder
from beclone.engine.actions import ATTACK, DX, DY, HARVEST, MOVE, NONE, PRODUCE, RETURN, UnitAction
from beclone.engine.state import Unit
from beclone.engine.units import UnitType
from beclone.engine.view import View
from beclone.policy import Policy, PolicyError

WAIT10 = UnitAction(NONE, 10)
_MOVES = tuple(UnitAction(MOVE, d) for d in range(4))
_HARVESTS = tuple(UnitAction(HARVEST, d) for d in range(4))
_RETURNS = tuple(UnitAction(RETURN, d) for d in range(4))


def _adjacent_direction(ux: int, uy: int, x: int, y: int) -> int:
    """Direction from (ux, uy) to the orthogonal neighbour (x, y), tested up, right, down, left; else -1."""
    if x == ux and y == uy - 1:
        return 0
    if x == ux + 1 and y == uy:
        return 1
    if x == ux and y == uy + 1:
        return 2
    if x == ux - 1 and y == uy:
        return 3
    return -1


def java_cell(pos: int, width: int) -> tuple[int, int]:
    """``(pos % w, pos / w)`` with Java's truncating division (so -1 gives (-1, 0))."""
    y = int(pos / width)
    return pos - y * width, y


class Frame:
    """What the orders of one ``act`` call need: the view, the units sorted by role, and occupancy tables.

    Unit lists keep unit-list order. ``idle`` holds the IDs of own idle units.
    The occupancy tables are built on first use (a call in which no own unit
    is idle never needs them): ``state_blocked[c]`` is 1 where microRTS's
    ``free`` is false (wall, unit, target of a pending move or produce);
    ``path_blocked`` adds the cells claimed by actions wanted earlier in the
    same frame, and is what the pathfinder reads.
    """

    __slots__ = (
        "view",
        "player",
        "width",
        "height",
        "units",
        "partial",
        "money",
        "own",
        "idle",
        "enemies",
        "resources",
        "search",
        "_geo",
        "_pending_cells",
        "_pending_money",
        "_state_blocked",
        "_path_blocked",
        "_occupied",
    )

    def __init__(self, view: View, search):
        self.view = view
        self.player = me = view.player
        self.width = view.width
        self.height = view.height
        self.units = units = view.units
        self.partial = view.partial
        self.money = view.resources
        self.search = search
        own: list[Unit] = []
        enemies: list[Unit] = []
        resources: list[Unit] = []
        idle: set[int] = set()
        is_idle = view.is_idle
        for u in units:
            p = u._player
            if p == me:
                own.append(u)
                if is_idle(u):
                    idle.add(u._id)
            elif p >= 0:
                enemies.append(u)
            elif u._type.is_resource:
                resources.append(u)
        self.own, self.idle, self.enemies, self.resources = own, idle, enemies, resources
        self._geo = None
        self._pending_cells = None
        self._pending_money = None
        self._state_blocked = None
        self._path_blocked = None
        self._occupied = None

    # ------------------------------------------------------- lazy tables
    def _build_grids(self) -> None:
        w = self.width
        occ = bytearray(self.view.terrain)
        for u in self.units:
            occ[u._x + u._y * w] = 1
        self._occupied = bytes(occ)  # walls and units: microRTS's getAllFree, negated
        n = len(occ)
        for c in self.pending_cells:
            if 0 <= c < n:
                occ[c] = 1
        self._state_blocked = bytes(occ)
        self._path_blocked = occ

    @property
    def geo(self) -> Geometry:
        if self._geo is None:
            self._geo = geometry(self.width, self.height)
        return self._geo

    @property
    def pending_cells(self) -> set[int]:
        """Cells reserved by pending moves and produces of both players."""
        if self._pending_cells is None:
            self._pending_cells = self.view.reserved_cells()
        return self._pending_cells

    @property
    def pending_money(self) -> list[int]:
        """Money reserved by pending produces, per player."""
        if self._pending_money is None:
            self._pending_money = [self.view.reserved_money(p) for p in range(len(self.money))]
        return self._pending_money

    @property
    def path_blocked(self) -> bytearray:
        if self._path_blocked is None:
            self._build_grids()
        return self._path_blocked

    # ------------------------------------------------------------ queries
    def exists(self, u: Unit | None) -> bool:
        """Whether the unit is still in the game (and in sight)."""
        if u is None or not u._alive:
            return False
        return not self.partial or self.view.unit(u._id) is u

    def free(self, x: int, y: int) -> bool:
        """microRTS's ``GameState.free`` (no claims of this frame)."""
        if not (0 <= x < self.width and 0 <= y < self.height):
            return False
        if self._state_blocked is None:
            self._build_grids()
        return not self._state_blocked[x + y * self.width]

    def all_free(self, x: int, y: int) -> bool:
        """microRTS's ``getAllFree``: no wall and no unit (reservations ignored)."""
        if self._occupied is None:
            self._build_grids()
        return not self._occupied[x + y * self.width]

    def unit_at(self, x: int, y: int) -> Unit | None:
        return self.view.unit_at(x, y)

    def usage(self, u: Unit, a: UnitAction) -> tuple[int, int]:
        """(cell or -1, cost) an action reserves, with microRTS's raw cell arithmetic."""
        t = a.type
        if t == MOVE:
            d = a.parameter
            return u._x + u._y * self.width + DX[d] + DY[d] * self.width, 0
        if t == PRODUCE:
            d = a.parameter
            return u._x + u._y * self.width + DX[d] + DY[d] * self.width, self.view.utt[a.unit_type].cost
        return -1, 0

    def allowed(self, u: Unit, a: UnitAction) -> bool:
        """microRTS's ``isUnitActionAllowed`` against the pending actions of both players."""
        if a.type == MOVE:
            d = a.parameter
            x2, y2 = u._x + DX[d], u._y + DY[d]
            if not (0 <= x2 < self.width and 0 <= y2 < self.height):
                return False
            if self.view.terrain[x2 + y2 * self.width] or self.view.unit_at(x2, y2) is not None:
                return False
        cell, cost = self.usage(u, a)
        if cell >= 0 and cell in self.pending_cells:
            return False
        money = self.money
        for p, reserved in enumerate(self.pending_money):
            if reserved:
                add = cost if p == u._player else 0
                if add + reserved > money[p]:
                    return False
        return True

    def claim(self, u: Unit, a: UnitAction) -> None:
        """Merge a wanted action's reservation into this frame's claims (blocks its cell for later searches)."""
        cell, _ = self.usage(u, a)
        blocked = self.path_blocked
        if 0 <= cell < len(blocked):
            blocked[cell] = 1

    def step(self, u: Unit, tx: int, ty: int, rng: int) -> int:
        """First step toward a cell within ``rng`` of (tx, ty), or -1."""
        return self.search(self.geo, self.path_blocked, u._x + u._y * self.width, tx, ty, rng * rng)

    def move_if_allowed(self, u: Unit, d: int) -> UnitAction | None:
        a = _MOVES[d]
        return a if self.allowed(u, a) else None


# ------------------------------------------------------------------ orders
class Order:
    """A high-level order for one unit."""

    __slots__ = ("unit",)

    def __init__(self, unit: Unit):
        self.unit = unit

    def completed(self, fr: Frame) -> bool:
        raise NotImplementedError

    def execute(self, fr: Frame) -> UnitAction | None:
        raise NotImplementedError

    def __repr__(self) -> str:
        return f"{type(self).__name__}(unit={self.unit._id})"


class MoveTo(Order):
    __slots__ = ("x", "y")

    def __init__(self, unit: Unit, x: int, y: int):
        super().__init__(unit)
        self.x, self.y = x, y

    def completed(self, fr: Frame) -> bool:
        return self.unit._x == self.x and self.unit._y == self.y

    def execute(self, fr: Frame) -> UnitAction | None:
        d = fr.step(self.unit, self.x, self.y, 0)
        return fr.move_if_allowed(self.unit, d) if d >= 0 else None


class Harvest(Order):
    """Harvest ``target`` and bring it to ``base``; a None target is allowed while carrying."""

    __slots__ = ("target", "base")

    def __init__(self, unit: Unit, target: Unit | None, base: Unit | None):
        super().__init__(unit)
        self.target, self.base = target, base

    def completed(self, fr: Frame) -> bool:
        if self.unit._res > 0:
            return not fr.exists(self.base)
        return not fr.exists(self.target)

    def execute(self, fr: Frame) -> UnitAction | None:
        u = self.unit
        goal = self.target if u._res == 0 else self.base
        if goal is None:
            return None
        d = fr.step(u, goal._x, goal._y, 1)
        if d >= 0:
            return fr.move_if_allowed(u, d)
        d = _adjacent_direction(u._x, u._y, goal._x, goal._y)
        if d < 0:
            return None
        return _HARVESTS[d] if u._res == 0 else _RETURNS[d]


class Attack(Order):
    """Attack ``target`` until it is gone; a None target completes at once."""

    __slots__ = ("target",)

    def __init__(self, unit: Unit, target: Unit | None):
        super().__init__(unit)
        self.target = target

    def completed(self, fr: Frame) -> bool:
        return not fr.exists(self.target)

    def execute(self, fr: Frame) -> UnitAction | None:
        u, t = self.unit, self.target
        dx, dy = t._x - u._x, t._y - u._y
        r = u._type.attack_range
        if dx * dx + dy * dy <= r * r:
            return UnitAction(ATTACK, -1, t._x, t._y)
        d = fr.step(u, t._x, t._y, r)
        return fr.move_if_allowed(u, d) if d >= 0 else None


class Train(Order):
    """Produce one unit of ``utype`` toward the best free neighbour (one shot)."""

    __slots__ = ("utype", "done")

    def __init__(self, unit: Unit, utype: UnitType):
        super().__init__(unit)
        self.utype = utype
        self.done = False

    def completed(self, fr: Frame) -> bool:
        return self.done

    def _score(self, fr: Frame, x: int, y: int) -> int:
        best = None
        if self.utype.can_harvest:
            for o in fr.units:
                if o._type.is_resource:
                    d = abs(o._x - x) + abs(o._y - y)
                    if best is None or d < best:
                        best = d
        else:
            me = self.unit._player
            for o in fr.units:
                if o._player >= 0 and o._player != me:
                    d = abs(o._x - x) + abs(o._y - y)
                    if best is None or d < best:
                        best = d
        return -(best or 0)

    def execute(self, fr: Frame) -> UnitAction | None:
        u = self.unit
        x, y = u._x, u._y
        best_d, best_score = -1, -1
        for d, (cx, cy) in enumerate(((x, y - 1), (x + 1, y), (x, y + 1), (x - 1, y))):
            if fr.free(cx, cy):
                s = self._score(fr, cx, cy)
                if best_d == -1 or s > best_score:
                    best_d, best_score = d, s
        self.done = True
        if best_d == -1:
            return None
        a = UnitAction(PRODUCE, best_d, -1, -1, self.utype.name)
        return a if fr.allowed(u, a) else None


class Build(Order):
    """Walk next to (x, y) and produce ``utype`` there; done once any unit stands on the cell."""

    __slots__ = ("utype", "x", "y")

    def __init__(self, unit: Unit, utype: UnitType, x: int, y: int):
        super().__init__(unit)
        self.utype, self.x, self.y = utype, x, y

    def completed(self, fr: Frame) -> bool:
        return fr.unit_at(self.x, self.y) is not None

    def execute(self, fr: Frame) -> UnitAction | None:
        u = self.unit
        d = fr.step(u, self.x, self.y, 1)
        if d >= 0:
            return fr.move_if_allowed(u, d)
        d = _adjacent_direction(u._x, u._y, self.x, self.y)
        if d < 0:
            return None
        a = UnitAction(PRODUCE, d, -1, -1, self.utype.name)
        return a if fr.allowed(u, a) else None


class IdleOrder(Order):
    """Stand still and attack the first enemy (unit-list order) within range."""

    __slots__ = ()

    def completed(self, fr: Frame) -> bool:
        return False

    def execute(self, fr: Frame) -> UnitAction | None:
        u = self.unit
        if not u._type.can_attack:
            return None
        r2 = u._type.attack_range * u._type.attack_range
        for t in fr.units:
            if t._player != -1 and t._player != u._player:
                dx, dy = t._x - u._x, t._y - u._y
                if dx * dx + dy * dy <= r2:
                    return UnitAction(ATTACK, -1, t._x, t._y)
        return None


# ------------------------------------------------------------------ the layer
class AbstractionLayerAI(Policy):
    """Base class of the scripted bots: subclasses implement :meth:`decide`, giving orders.

    ``pathfinding`` is ``"astar"`` (microRTS's default) or ``"bfs"``.

    Skipping calls in cycles where no unit of either player is idle is exact
    for these bots: in such cycles the game does not change, the bots never
    read the clock, and a second call on an unchanged state leaves the orders
    exactly as the first call left them (new orders for units already holding
    an equal one keep their place; completed ones are dropped again).
    """

    acts_only_when_idle = True

    def __init__(self, seed: int | None = None, pathfinding: str = "astar"):
        super().__init__(seed)
        try:
            self._search = pathfinder(pathfinding)
        except ValueError as e:
            raise PolicyError(f"{type(self).__name__}: argument pathfinding: {e}") from None
        self.pathfinding = pathfinding
        self.orders: dict[int, Order] = {}

    def reset(self, player: int, view: View) -> None:
        super().reset(player, view)
        self.orders = {}

    # ---------------------------------------------------------- order helpers
    def move(self, u: Unit, x: int, y: int) -> None:
        self.orders[u._id] = MoveTo(u, x, y)

    def train(self, u: Unit, utype: UnitType) -> None:
        self.orders[u._id] = Train(u, utype)

    def build(self, u: Unit, utype: UnitType, x: int, y: int) -> None:
        self.orders[u._id] = Build(u, utype, x, y)

    def harvest(self, u: Unit, target: Unit | None, base: Unit | None) -> None:
        self.orders[u._id] = Harvest(u, target, base)

    def attack(self, u: Unit, target: Unit | None) -> None:
        self.orders[u._id] = Attack(u, target)

    def idle(self, u: Unit) -> None:
        self.orders[u._id] = IdleOrder(u)

    def order_of(self, u: Unit) -> Order | None:
        return self.orders.get(u._id)

    def find_building_position(self, fr: Frame, reserved: list[int], x0: int, y0: int) -> int:
        """First cell with no wall and no unit, not in ``reserved``, on square rings around (x0, y0); -1 if none.

        Each ring (radius 1 up to max(width, height) - 1) is scanned top row
        left to right, right column top to bottom, bottom row left to right,
        left column top to bottom.
        """
        w, h = fr.width, fr.height
        for r in range(1, max(w, h)):
            cells: list[tuple[int, int]] = []
            if y0 - r >= 0:
                cells += [(x0 + dx, y0 - r) for dx in range(-r, r + 1)]
            if x0 + r < w:
                cells += [(x0 + r, y0 + dy) for dy in range(-r, r + 1)]
            if y0 + r < h:
                cells += [(x0 + dx, y0 + r) for dx in range(-r, r + 1)]
            if x0 - r >= 0:
                cells += [(x0 - r, y0 + dy) for dy in range(-r, r + 1)]
            for x, y in cells:
                if 0 <= x < w and 0 <= y < h:
                    pos = x + y * w
                    if pos not in reserved and fr.all_free(x, y):
                        return pos
        return -1

    def build_if_not_already_building(self, fr: Frame, u: Unit, utype: UnitType, reserved: list[int]) -> bool:
        """Order a build of ``utype`` near the unit unless it already has one; reserve the chosen cell."""
        o = self.orders.get(u._id)
        if isinstance(o, Build) and o.utype is utype:
            return False
        pos = self.find_building_position(fr, reserved, u._x, u._y)
        x, y = java_cell(pos, fr.width)
        self.build(u, utype, x, y)
        reserved.append(pos)
        return True

    # ---------------------------------------------------------- the cycle
    def decide(self, fr: Frame) -> None:
        """Give orders for this cycle (subclasses)."""
        raise NotImplementedError

    def act(self, view: View) -> list[tuple[int, UnitAction]]:
        fr = Frame(view, self._search)
        self.decide(fr)
        return self.translate(fr)

    def translate(self, fr: Frame) -> list[tuple[int, UnitAction]]:
        """Turn the orders into this cycle's actions (see the module docstring)."""
        idle = fr.idle
        wanted: list[tuple[Unit, UnitAction]] = []
        gone: list[int] = []
        for uid, order in self.orders.items():
            u = order.unit
            if not fr.exists(u) or order.completed(fr):
                gone.append(uid)
            elif uid in idle:
                a = order.execute(fr)
                if a is not None:
                    wanted.append((u, a))
                    if a.type == MOVE or a.type == PRODUCE:
                        fr.claim(u, a)
        for uid in gone:
            del self.orders[uid]
        if not idle:
            return []
        out: list[tuple[int, UnitAction]] = []
        given: set[int] = set()
        if wanted:
            cells = set(fr.pending_cells)
            money_used = list(fr.pending_money)
            money = fr.money
            for u, a in wanted:
                cell, cost = fr.usage(u, a)
                if cell >= 0 and cell in cells:
                    continue
                p = u._player
                if cost and money_used[p] + cost > money[p]:
                    continue
                if cell >= 0:
                    cells.add(cell)
                money_used[p] += cost
                out.append((u._id, a))
                given.add(u._id)
        for u in fr.own:
            uid = u._id
            if uid in idle and uid not in given:
                out.append((uid, WAIT10))
        return out
