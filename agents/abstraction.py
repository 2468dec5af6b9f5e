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
3. Start from the ledger of all pending actions of both players
   (``View.resource_usage``) and accept each wanted action in order only when
   the ledger fits it (:meth:`ResourceUsage.fits`: its cell is not reserved
   yet and its cost fits the player's money); accepted ones are merged into
   the ledger as they go.
4. Every idle own unit without an accepted action gets
   :attr:`AbstractionLayerAI.idle_action` (``wait(10)``).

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
in the map, free terrain and empty, and the action must be admitted by the
ledger of the pending actions (:meth:`ResourceUsage.admits`: the cell is not
reserved, and for every player with money reserved, that reservation plus the
action's cost fits the player's money).

Extending the layer (as microRTS's ``AbstractionLayerAIWait1`` does): subclass
:class:`AbstractionLayerAI`, implement :meth:`~AbstractionLayerAI.decide`, give
orders with the helpers or put any :class:`Order` subclass into ``orders``;
set ``idle_action`` for what idle units without an action get; override
:meth:`~AbstractionLayerAI.translate` to change the whole cycle. An order's
``execute`` reads the game through its :class:`Frame` (``fr.view`` is the
player's :class:`~beclone.engine.view.View`).
"""

from __future__ import annotations

from functools import lru_cache
from operator import itemgetter

from agents.pathfinding import READS, Geometry, geometry, pathfinder
from beclone.engine.actions import ATTACK, DX, DY, HARVEST, MOVE, NONE, PRODUCE, RETURN, UnitAction
from beclone.engine.legal import ResourceUsage, usage_of
from beclone.engine.state import Unit
from beclone.engine.units import UnitType
from beclone.engine.view import View
from beclone.policy import Policy, PolicyError

WAIT10 = UnitAction(NONE, 10)


@lru_cache(maxsize=256)
def _produce_action(d: int, type_name: str) -> UnitAction:
    """The (shared, immutable) action producing ``type_name`` toward direction ``d``."""
    return UnitAction(PRODUCE, d, -1, -1, type_name)


def _read_nothing(blocked) -> None:
    """What a search that read no cell read."""
    return None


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

    ``memo`` (a :class:`StepMemo` the policy keeps for a game, or None)
    remembers the first steps the pathfinder found with the cells each search
    read; a repeated search whose board agrees on those cells is answered from
    it (exact).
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
        "memo",
        "utt",
        "_geo",
        "_ledger",
        "_state_blocked",
        "_path_blocked",
        "_occupied",
    )

    def __init__(self, view: View, search, memo: StepMemo | None = None):
        self.view = view
        self.player = me = view.player
        self.width = view.width
        self.height = view.height
        self.units = units = view.units
        self.partial = view.partial
        self.money = view.resources
        self.utt = view.utt
        self.search = search
        self.memo = memo
        own: list[Unit] = []
        enemies: list[Unit] = []
        resources: list[Unit] = []
        add_own, add_enemy = own.append, enemies.append
        for u in units:
            p = u.player
            if p == me:
                add_own(u)
            elif p >= 0:
                add_enemy(u)
            elif u.type.is_resource:
                resources.append(u)
        self.own, self.enemies, self.resources = own, enemies, resources
        self.idle = view.idle_ids()
        self._geo = None
        self._ledger = None
        self._state_blocked = None
        self._path_blocked = None
        self._occupied = None

    # ------------------------------------------------------- lazy tables
    def _build_grids(self) -> None:
        occ = self.view.occupancy()
        self._occupied = bytes(occ)  # walls and units: microRTS's getAllFree, negated
        n = len(occ)
        for c in self.ledger.cells:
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
    def ledger(self) -> ResourceUsage:
        """What the pending actions of both players reserve, as the player sees them (do not modify)."""
        if self._ledger is None:
            self._ledger = self.view.resource_usage()
        return self._ledger

    @property
    def pending_cells(self) -> set[int]:
        """Cells reserved by pending moves and produces of both players."""
        return self.ledger.cells

    @property
    def pending_money(self) -> list[int]:
        """Money reserved by pending produces, per player."""
        return self.ledger.money

    @property
    def path_blocked(self) -> bytearray:
        if self._path_blocked is None:
            self._build_grids()
        return self._path_blocked

    # ------------------------------------------------------------ queries
    def exists(self, u: Unit | None) -> bool:
        """Whether the unit is still in the game (and in sight)."""
        if u is None or not u.alive:
            return False
        return not self.partial or self.view.unit(u.id) is u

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

    def usage(self, u: Unit, a: UnitAction) -> tuple[int | None, int]:
        """(cell or None, cost) an action reserves (:func:`beclone.engine.legal.usage`)."""
        return usage_of(u, a, self.width, self.utt)

    def allowed(self, u: Unit, a: UnitAction) -> bool:
        """microRTS's ``isUnitActionAllowed`` against the pending actions of both players (as the player sees them)."""
        if a.type == MOVE:
            d = a.parameter
            x2, y2 = u.x + DX[d], u.y + DY[d]
            if not (0 <= x2 < self.width and 0 <= y2 < self.height) or not self.all_free(x2, y2):
                return False
        cell, cost = usage_of(u, a, self.width, self.utt)
        return self.ledger.admits(cell, cost, u.player, self.money)

    def claim(self, u: Unit, a: UnitAction) -> None:
        """Merge a wanted action's reservation into this frame's claims (blocks its cell for later searches)."""
        cell, _ = usage_of(u, a, self.width, self.utt)
        blocked = self.path_blocked
        if cell is not None and 0 <= cell < len(blocked):
            blocked[cell] = 1

    def step(self, u: Unit, tx: int, ty: int, rng: int) -> int:
        """First step toward a cell within ``rng`` of (tx, ty), or -1."""
        blocked = self._path_blocked
        if blocked is None:
            self._build_grids()
            blocked = self._path_blocked
        start = u.x + u.y * self.width
        memo = self.memo
        traced = READS.get(self.search) if memo is not None else None
        if traced is None:
            return self.search(self.geo, blocked, start, tx, ty, rng * rng)
        memo.asked += 1
        key = (self.width, self.height, start, tx, ty, rng)
        entries = memo.table.get(key)
        if entries is not None:
            for read, values, d in entries:
                if read(blocked) == values:
                    memo.hits += 1
                    return d
        d, cells = traced(self.geo, blocked, start, tx, ty, rng * rng)
        read = itemgetter(*cells) if cells else _read_nothing
        entry = (read, read(blocked), d)
        if entries is None:
            memo.table[key] = [entry]
        else:
            entries.insert(0, entry)
            del entries[StepMemo.per_key :]
        return d

    def move_if_allowed(self, u: Unit, d: int) -> UnitAction | None:
        """The move in direction ``d`` if :meth:`allowed`, else None (the move's case of it, written out)."""
        x2, y2 = u.x + DX[d], u.y + DY[d]
        w = self.width
        if not (0 <= x2 < w and 0 <= y2 < self.height):
            return None
        if self._occupied is None:
            self._build_grids()
        c = x2 + y2 * w
        if self._occupied[c]:
            return None
        ledger = self.ledger
        if c in ledger.cells:
            return None
        if any(ledger.money) and not ledger.admits(c, 0, u.player, self.money):
            return None
        return _MOVES[d]


class StepMemo:
    """The pathfinding first steps a policy found in one game (see :class:`Frame`).

    A search's answer depends on the board size, the start, the target, the
    range and the blocked state of the cells the search read, nothing else
    (:func:`agents.pathfinding.astar_reads`). Each answer is kept under its
    (size, start, target, range) with the cells read and what they held; a
    later search with the same key whose board agrees on those cells is
    answered from it (exact: the search would run the same way). The last
    ``per_key`` answers of a key are kept.

    It is consulted only while it pays: after ``trial`` searches with fewer
    than ``min_hit_rate`` of them answered from it, the policy stops using it
    for the rest of the game. The table starts afresh past ``size`` keys.
    """

    __slots__ = ("table", "asked", "hits")
    size = 4096
    per_key = 4
    trial = 400
    min_hit_rate = 0.1

    def __init__(self) -> None:
        self.table: dict = {}
        self.asked = 0
        self.hits = 0

    def useful(self) -> bool:
        if len(self.table) > self.size:
            self.table = {}
        return self.asked < self.trial or self.hits >= self.min_hit_rate * self.asked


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
        return f"{type(self).__name__}(unit={self.unit.id})"


class MoveTo(Order):
    __slots__ = ("x", "y")

    def __init__(self, unit: Unit, x: int, y: int):
        super().__init__(unit)
        self.x, self.y = x, y

    def completed(self, fr: Frame) -> bool:
        return self.unit.x == self.x and self.unit.y == self.y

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
        if self.unit.resources > 0:
            return not fr.exists(self.base)
        return not fr.exists(self.target)

    def execute(self, fr: Frame) -> UnitAction | None:
        u = self.unit
        goal = self.target if u.resources == 0 else self.base
        if goal is None:
            return None
        d = fr.step(u, goal.x, goal.y, 1)
        if d >= 0:
            return fr.move_if_allowed(u, d)
        d = _adjacent_direction(u.x, u.y, goal.x, goal.y)
        if d < 0:
            return None
        return _HARVESTS[d] if u.resources == 0 else _RETURNS[d]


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
        dx, dy = t.x - u.x, t.y - u.y
        r = u.type.attack_range
        if dx * dx + dy * dy <= r * r:
            return UnitAction(ATTACK, -1, t.x, t.y)
        d = fr.step(u, t.x, t.y, r)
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

    def _targets(self, fr: Frame) -> list[Unit]:
        """What the score measures distances to: resource piles for a harvester type, else enemy units."""
        if self.utype.can_harvest:
            return [o for o in fr.units if o.type.is_resource]
        me = self.unit.player
        return [o for o in fr.units if o.player >= 0 and o.player != me]

    def _score(self, fr: Frame, x: int, y: int, targets: list[Unit] | None = None) -> int:
        """Minus the Manhattan distance from (x, y) to the nearest target (0 without targets)."""
        if targets is None:
            targets = self._targets(fr)
        if not targets:
            return 0
        return -min([(o.x - x if o.x > x else x - o.x) + (o.y - y if o.y > y else y - o.y) for o in targets])

    def execute(self, fr: Frame) -> UnitAction | None:
        u = self.unit
        x, y = u.x, u.y
        best_d, best_score = -1, -1
        targets = None
        for d, (cx, cy) in enumerate(((x, y - 1), (x + 1, y), (x, y + 1), (x - 1, y))):
            if fr.free(cx, cy):
                if targets is None:
                    targets = self._targets(fr)
                s = self._score(fr, cx, cy, targets)
                if best_d == -1 or s > best_score:
                    best_d, best_score = d, s
        self.done = True
        if best_d == -1:
            return None
        a = _produce_action(best_d, self.utype.name)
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
        d = _adjacent_direction(u.x, u.y, self.x, self.y)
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
        if not u.type.can_attack:
            return None
        r2 = u.type.attack_range * u.type.attack_range
        for t in fr.units:
            if t.player != -1 and t.player != u.player:
                dx, dy = t.x - u.x, t.y - u.y
                if dx * dx + dy * dy <= r2:
                    return UnitAction(ATTACK, -1, t.x, t.y)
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
    #: what an idle own unit without an accepted action is given (microRTS's ``fillWithNones``)
    idle_action = WAIT10

    def __init__(self, seed: int | None = None, pathfinding: str = "astar"):
        super().__init__(seed)
        try:
            self._search = pathfinder(pathfinding)
        except ValueError as e:
            raise PolicyError(f"{type(self).__name__}: argument pathfinding: {e}") from None
        self.pathfinding = pathfinding
        self.orders: dict[int, Order] = {}
        self._memo = StepMemo()

    def reset(self, player: int, view: View) -> None:
        super().reset(player, view)
        self.orders = {}
        self._memo = StepMemo()

    # ---------------------------------------------------------- order helpers
    def move(self, u: Unit, x: int, y: int) -> None:
        self.orders[u.id] = MoveTo(u, x, y)

    def train(self, u: Unit, utype: UnitType) -> None:
        self.orders[u.id] = Train(u, utype)

    def build(self, u: Unit, utype: UnitType, x: int, y: int) -> None:
        self.orders[u.id] = Build(u, utype, x, y)

    def harvest(self, u: Unit, target: Unit | None, base: Unit | None) -> None:
        self.orders[u.id] = Harvest(u, target, base)

    def attack(self, u: Unit, target: Unit | None) -> None:
        o = self.orders.get(u.id)
        if type(o) is Attack and o.target is target and o.unit is u:
            return  # the same order (an Attack holds nothing else): replacing it in place would change nothing
        self.orders[u.id] = Attack(u, target)

    def idle(self, u: Unit) -> None:
        self.orders[u.id] = IdleOrder(u)

    def order_of(self, u: Unit) -> Order | None:
        return self.orders.get(u.id)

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
        o = self.orders.get(u.id)
        if isinstance(o, Build) and o.utype is utype:
            return False
        pos = self.find_building_position(fr, reserved, u.x, u.y)
        x, y = java_cell(pos, fr.width)
        self.build(u, utype, x, y)
        reserved.append(pos)
        return True

    # ---------------------------------------------------------- the cycle
    def decide(self, fr: Frame) -> None:
        """Give orders for this cycle (subclasses)."""
        raise NotImplementedError

    def act(self, view: View) -> list[tuple[int, UnitAction]]:
        memo = self._memo
        fr = Frame(view, self._search, memo if memo.useful() else None)
        self.decide(fr)
        return self.translate(fr)

    def translate(self, fr: Frame) -> list[tuple[int, UnitAction]]:
        """Turn the orders into this cycle's actions (see the module docstring)."""
        idle = fr.idle
        wanted: list[tuple[Unit, UnitAction]] = []
        gone: list[int] = []
        exists = fr.exists
        partial = fr.partial
        width = fr.width
        for uid, order in self.orders.items():
            u = order.unit
            if ((u is None or not u.alive) if not partial else not exists(u)) or order.completed(fr):
                gone.append(uid)
            elif uid in idle:
                a = order.execute(fr)
                if a is not None:
                    wanted.append((u, a))
                    if a.type == MOVE or a.type == PRODUCE:  # fr.claim(u, a), written out
                        d = a.parameter
                        cell = u.x + DX[d] + (u.y + DY[d]) * width
                        blocked = fr.path_blocked
                        if 0 <= cell < len(blocked):
                            blocked[cell] = 1
        for uid in gone:
            del self.orders[uid]
        if not idle:
            return []
        out: list[tuple[int, UnitAction]] = []
        given: set[int] = set()
        if wanted:
            ledger = fr.ledger.copy()
            try_fit = ledger.try_fit
            money = fr.money
            w, utt = fr.width, fr.utt
            cells = ledger.cells
            for u, a in wanted:
                if a.type == MOVE:  # try_fit(usage_of(u, a)), a move's case written out: a cell, no money
                    d = a.parameter
                    cell = u.x + DX[d] + (u.y + DY[d]) * w
                    if cell in cells:
                        continue
                    cells.add(cell)
                else:
                    cell, cost = usage_of(u, a, w, utt)
                    if not try_fit(cell, cost, u.player, money):
                        continue
                uid = u.id
                out.append((uid, a))
                given.add(uid)
        wait = self.idle_action
        for u in fr.own:
            uid = u.id
            if uid in idle and uid not in given:
                out.append((uid, wait))
        return out
