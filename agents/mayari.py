"""Mayari, the winner of the 2021 microRTS competition (``mayariBot.mayari``), as a policy.

Mayari is a scripted bot that gives every unit its own action each cycle (it
does not use the abstraction layer's orders). One decision, in this order:

1. **Fight what is near** (every own unit that can attack and is idle): pick
   the enemy with the best score (an attack that lands and is not dodged by a
   unit walking away 1000, a kill 100, ten times the target's damage plus one
   for a ranged unit shooting a worker, one when the target threatens back;
   targets already doomed by pending attacks or farther than 6 cells are
   worst); attack it when in range, wait one cycle when it walks into range,
   step toward it when it can hit us; else try the next (at most 24).
2. **Barracks**: while one is missing near a base (fewer barracks than bases,
   none within a quarter of the map's width) and the money keeps one spare,
   score every cell within distance 2 of a base (blocking resources and bases
   costs, a site far from the other barracks pays, danger from the nearest
   enemy costs, the walk of the best worker costs) and send the best worker
   there; it builds when adjacent.
3. **A new base** when none is left, by the idle worker nearest a resource.
4. **Barracks train** ranged units when the base is cut off from every enemy,
   else heavies, else ranged units when the enemy cannot afford heavies soon
   (or when there is nothing left to harvest), toward the enemy.
5. **Bases train workers**, toward a resource while workers are few, else
   toward the enemy, up to a per-base count that depends on the map's size and
   on the enemy's workers (15 on maps narrower than 9 cells).
6. **Harvesting**: up to two remembered harvesters per base (one on crowded
   small maps) walk to the nearest resource, harvest, carry back.
7. **Attack**: on maps up to 12 wide workers join the fight; every idle unit
   that can attack walks toward the best-scored enemy (the nearest, ranged
   units prefer ranged targets on maps wider than 9, heavies and ranged units
   prefer barracks on maps 16 wide or more). Elsewhere idle workers next to
   something step aside.
8. Every own idle unit still without an action waits one cycle.

Steps use microRTS's A* to a cell next to the target, refined by a flood fill
from the target (radius 64, 42 with more than 32 units) that prefers the
neighbour with the lowest distance and then the shortest straight line. Cells
claimed by this cycle's moves and productions are kept in a list of taken
cells that every later step avoids.

What the reference does and this port keeps:

* the output is a list in the order the decisions were taken; one unit can
  appear twice (a ranged unit that found no path steps aside and then toward
  its target), and the engine lets the second action replace the first after
  its conflict checks, as microRTS's ``GameState.issue`` does;
* its integer arithmetic is Java's 32-bit arithmetic where a score can
  overflow (a worker's ``Integer.MIN_VALUE`` inside a barracks site's score);
* the random choices are the order in which a unit tries the four directions
  when it steps aside or edges toward a target (the reference shuffles them
  with an unseeded generator); here they come from the policy's seeded
  ``rng``, so the same seed plays the same game;
* the reference stops refining paths (and, for each kind of unit, trying
  more targets) when a cycle has used most of its 100 ms, but only on maps
  at least 24 wide with at least 24 units; this port never stops early, so
  that its games do not depend on the machine's speed.

Where the reference itself fails, so does this port, with a clear message
instead of Java's exception (or, in one place, its endless loop): a decision
that needs the nearest enemy unit when there is none raises
:class:`MayariError` (the match loop records a crash of this player). That
happens on a map without enemy units once there is money for barracks, and
under partial observability as soon as no enemy is in sight: Mayari is a bot
for fully observable games.
"""

from __future__ import annotations

from functools import lru_cache
from math import isqrt

from agents.pathfinding import Geometry, astar, geometry
from beclone.engine.actions import ATTACK, MOVE, PRODUCE, UnitAction, attack, harvest, move, produce, return_, wait
from beclone.engine.state import Unit
from beclone.engine.view import View
from beclone.errors import BecloneError
from beclone.policy import Policy

UP, RIGHT, DOWN, LEFT = 0, 1, 2, 3
#: the order Mayari tries directions in when it is not shuffling them
DIRS = (UP, DOWN, LEFT, RIGHT)
#: the reference's "no direction" (a move that reserves the unit's own cell)
STAY = 100
INT_MAX = 2**31 - 1
INT_MIN = -(2**31)
WAIT1 = wait(1)


def i32(v: int) -> int:
    """``v`` as Java's 32-bit ``int`` arithmetic leaves it (two's complement wrap-around)."""
    return (v + 2**31) % 2**32 - 2**31


def ring(x: int, y: int, r: int) -> list[tuple[int, int]]:
    """The cells at Manhattan distance ``r`` from (x, y), in Mayari's order (left to right, below before above)."""
    out = []
    for dx in range(-r, r + 1):
        dy = r - abs(dx)
        out.append((x + dx, y + dy))
        if dy:
            out.append((x + dx, y - dy))
    return out


def disk(x: int, y: int, r: int) -> list[tuple[int, int]]:
    """The cells within Manhattan distance ``r``, ring after ring."""
    return [c for k in range(r + 1) for c in ring(x, y, k)]


def manhattan(a: tuple[int, int] | None, b: tuple[int, int] | None) -> int:
    if a is None or b is None:
        return INT_MAX
    return abs(a[0] - b[0]) + abs(a[1] - b[1])


def heading(src: tuple[int, int], dst: tuple[int, int]) -> int:
    """The direction of the larger offset from ``src`` to ``dst`` (vertical on ties)."""
    dx, dy = dst[0] - src[0], dst[1] - src[1]
    if abs(dx) > abs(dy):
        return RIGHT if dx > 0 else LEFT
    return DOWN if dy > 0 else UP


@lru_cache(maxsize=64)
def masks(width: int, height: int) -> tuple[int, int, int]:
    """Byte-per-cell masks of a board: every cell, every cell but the first column, every cell but the last."""
    n = width * height
    one = int.from_bytes(b"\x01" * n, "little")
    not_first = int.from_bytes(bytes(0 if c % width == 0 else 1 for c in range(n)), "little")
    not_last = int.from_bytes(bytes(0 if c % width == width - 1 else 1 for c in range(n)), "little")
    return one, not_first, not_last


def at(u: Unit) -> tuple[int, int]:
    return (u.x, u.y)


def first_min(items, key):
    """The first item with the smallest key (Java's ``Stream.min``), or None."""
    best = None
    best_k = None
    for it in items:
        k = key(it)
        if best_k is None or k < best_k:
            best, best_k = it, k
    return best


def first_max(items, key):
    """The first item with the largest key (Java's ``Stream.max``), or None."""
    best = None
    best_k = None
    for it in items:
        k = key(it)
        if best_k is None or k > best_k:
            best, best_k = it, k
    return best


class MayariError(BecloneError, RuntimeError):
    """A game state Mayari cannot decide on (the reference raises an exception there)."""


class Mayari(Policy):
    """The 2021 microRTS competition winner (see the module docstring); ``seed`` seeds its direction shuffles."""

    name = "Mayari"

    def __init__(self, seed: int | None = None):
        super().__init__(seed)
        self.harvesters: list[int] = []  # IDs of the workers assigned to harvesting, in assignment order
        self.random_cycles: list[int] = []  # the cycles of the random draws of this game, one entry per draw

    def reset(self, player: int, view: View) -> None:
        super().reset(player, view)
        self.harvesters = []
        self.random_cycles = []

    def pick(self, time: int, unit_id: int, directions: list[int]) -> int:
        """One of several equally good directions for a unit's step, drawn from ``self.rng``.

        These draws are Mayari's only random choices; the cycles they happen
        in are listed in :attr:`random_cycles`.
        """
        self.random_cycles.append(time)
        return directions[self.rng.randrange(len(directions))]

    def act(self, view: View) -> list[tuple[int, UnitAction]]:
        if not view.idle_units():
            # every decision starts from an idle own unit: with none, only the memory is kept up to date
            self.forget(view)
            return []
        return _Turn(self, view).decide()

    def forget(self, view: View) -> None:
        """Drop the harvesters that are gone, and all of them while no own base stands."""
        if not any(u.type.name == "Base" for u in view.my_units()):
            self.harvesters.clear()
        self.harvesters[:] = [i for i in self.harvesters if view.unit(i) is not None]


class _Turn:
    """One cycle's decision: the board sorted by role, the actions chosen so far and the cells they claim."""

    def __init__(self, bot: Mayari, view: View):
        self.bot = bot
        self.view = view
        self.me = me = view.player
        self.w = w = view.width
        self.h = view.height
        self.terrain = view.terrain
        self.time = view.time
        self.money = view.my_resources
        self.enemy_money = view.resources[1 - me] if len(view.resources) == 2 else 0
        utt = view.utt
        self.utt = utt
        units = list(view.units)
        self.n_units = len(units)
        self.grid: dict[int, Unit] = {u.x + u.y * w: u for u in units}
        self.pending: dict[int, tuple[UnitAction, int]] = {}
        self.actions: list[tuple[Unit, UnitAction]] = []
        self.chosen: set[int] = set()  # units with an action this cycle
        self.taken: set[int] = set()  # cells claimed this cycle (and by pending productions)
        self._taken_version = 0
        self.spent = 0
        self.damage: dict[int, int] = {}  # unit ID -> damage expected from attacks
        self._astar_cache: dict[tuple, int] = {}
        self._cut_cache: dict[tuple, bool] = {}
        self._occupied: bytearray | None = None
        self._closed: tuple[int, bytearray] | None = None
        self._blocked_base: bytearray | None = None
        self._blocked: tuple[int, bytearray] | None = None
        self._geo: Geometry | None = None

        by_role: dict[tuple[bool, str], list[Unit]] = {}
        self.resources: list[Unit] = []
        self.own: list[Unit] = []
        self.enemies: list[Unit] = []
        self.own_fighters: list[Unit] = []
        self.enemy_fighters: list[Unit] = []
        # what pending actions already commit: production sites, money, future units, damage
        self.future_barracks: list[tuple[int, int]] = []
        self.future_heavies = 0
        self.enemy_future_heavies = 0
        pending = self.pending
        action_of = view.action_of
        for u in units:
            t = u.type
            if t.is_resource:
                self.resources.append(u)
                continue
            enemy = u.player >= 0 and u.player != me
            role = by_role.get((enemy, t.name))
            if role is None:
                by_role[enemy, t.name] = [u]
            else:
                role.append(u)
            (self.enemies if enemy else self.own).append(u)
            if t.can_attack:
                (self.enemy_fighters if enemy else self.own_fighters).append(u)
            a = action_of(u)
            if a is None:
                continue
            pending[u.id] = a
            act = a[0]
            if act.type == PRODUCE:
                self.lock(u.x, u.y, act.parameter)
                if not enemy:
                    self.spent += utt[act.unit_type].cost
                    if act.unit_type == "Barracks":
                        self.future_barracks.append(self.step_of(u.x, u.y, act.parameter))
                    elif act.unit_type == "Heavy":
                        self.future_heavies += 1
                elif act.unit_type == "Heavy":
                    self.enemy_future_heavies += 1
            elif act.type == ATTACK:
                target = self.unit_at(act.x, act.y)
                if target is not None:
                    self.damage[target.id] = self.damage.get(target.id, 0) + t.max_damage
        self.bases = by_role.get((False, "Base"), [])
        self.barracks = by_role.get((False, "Barracks"), [])
        self.workers = by_role.get((False, "Worker"), [])
        self.heavies = by_role.get((False, "Heavy"), [])
        self.archers = by_role.get((False, "Ranged"), [])
        self.lights = by_role.get((False, "Light"), [])
        self.enemy_bases = by_role.get((True, "Base"), [])
        self.enemy_barracks = by_role.get((True, "Barracks"), [])
        self.enemy_workers = by_role.get((True, "Worker"), [])
        self.enemy_heavies = by_role.get((True, "Heavy"), [])
        self.enemy_archers = by_role.get((True, "Ranged"), [])
        bot.forget(view)

    # ------------------------------------------------------------ the cycle
    def decide(self) -> list[tuple[int, UnitAction]]:
        self.fight_nearby()
        self.build_barracks()
        self.build_base()
        self.train_at_barracks()
        self.train_at_bases()
        self.harvest()
        if self.workers_attack():
            self.advance(self.workers)
        else:
            self.unblock(self.workers)
        self.advance(self.heavies)
        self.advance(self.archers)
        self.advance(self.lights)
        for u in self.own:
            if u.id not in self.pending and u.id not in self.chosen:
                self.actions.append((u, WAIT1))
        return [(u.id, a) for u, a in self.actions]

    # ------------------------------------------------------------ the board
    def inside(self, x: int, y: int) -> bool:
        return 0 <= x < self.w and 0 <= y < self.h

    def wall(self, x: int, y: int) -> bool:
        return self.terrain[x + y * self.w] != 0

    def unit_at(self, x: int, y: int) -> Unit | None:
        if not self.inside(x, y):
            return None
        return self.grid.get(x + y * self.w)

    def step_of(self, x: int, y: int, d: int) -> tuple[int, int]:
        """The cell one step in direction ``d``, staying put at the map's edge (and for :data:`STAY`)."""
        if d == DOWN:
            return (x, y if y == self.h - 1 else y + 1)
        if d == UP:
            return (x, y if y == 0 else y - 1)
        if d == RIGHT:
            return (x if x == self.w - 1 else x + 1, y)
        if d == LEFT:
            return (x if x == 0 else x - 1, y)
        return (x, y)

    def where_next(self, u: Unit) -> tuple[int, int]:
        """Where the unit will stand when its pending action is done (a move's target, else its cell)."""
        a = self.pending.get(u.id)
        if a is not None and a[0].type == MOVE:
            return self.step_of(u.x, u.y, a[0].parameter)
        return (u.x, u.y)

    def open_after(self, x: int, y: int, d: int) -> bool:
        """Whether the cell one step in ``d`` is not claimed this cycle, holds no unit and no wall."""
        fx, fy = self.step_of(x, y, d)
        if fx + fy * self.w in self.taken:
            return False
        return self.unit_at(fx, fy) is None and not self.wall(fx, fy)

    def lock(self, x: int, y: int, d: int) -> None:
        fx, fy = self.step_of(x, y, d)
        c = fx + fy * self.w
        if c not in self.taken:
            self.taken.add(c)
            self._taken_version += 1

    def busy(self, u: Unit) -> bool:
        return u.id in self.chosen or u.id in self.pending

    def doomed(self, u: Unit) -> bool:
        return u.hp <= self.damage.get(u.id, 0)

    def allowed(self, u: Unit, a: UnitAction) -> bool:
        return self.view.action_allowed(u, a)

    def give(self, u: Unit, a: UnitAction) -> None:
        self.actions.append((u, a))
        self.chosen.add(u.id)

    @staticmethod
    def in_range(attacker: Unit, target_xy: tuple[int, int]) -> bool:
        dx, dy = attacker.x - target_xy[0], attacker.y - target_xy[1]
        r = attacker.type.attack_range
        return dx * dx + dy * dy <= r * r

    def dodges(self, attacker: Unit, runner: Unit) -> bool:
        """Whether the runner's pending move ends before the attacker's attack would land."""
        a = self.pending.get(runner.id)
        if a is None or a[0].type != MOVE:
            return False
        eta = runner.type.move_time - (self.time - a[1])
        return eta <= attacker.type.attack_time

    def nearest(self, xy: tuple[int, int], units: list[Unit]) -> Unit | None:
        """``first_min(units, key=manhattan(xy, at(u)))``, written out."""
        if xy is None:  # every key INT_MAX: the first unit
            return next(iter(units), None)
        x, y = xy
        best, best_d = None, 0
        for u in units:
            dx = u.x - x
            dy = u.y - y
            d = (dx if dx >= 0 else -dx) + (dy if dy >= 0 else -dy)
            if best is None or d < best_d:
                best, best_d = u, d
        return best

    @staticmethod
    def min_distance(xy: tuple[int, int], cells) -> int:
        """``min(manhattan(xy, c) for c in cells)``, INT_MAX for none, written out."""
        best = INT_MAX
        if xy is None:
            return best
        x, y = xy
        for c in cells:
            if c is not None:
                dx = c[0] - x
                dy = c[1] - y
                d = (dx if dx >= 0 else -dx) + (dy if dy >= 0 else -dy)
                if d < best:
                    best = d
        return best

    def nearest_enemy(self, xy: tuple[int, int]) -> Unit:
        e = self.nearest(xy, self.enemies)
        if e is None:
            raise MayariError(
                f"Mayari (player {self.me}, t={self.time}) rates a barracks site by its distance to the nearest "
                "enemy unit, and there is no enemy unit"
            )
        return e

    # ------------------------------------------------------------ paths
    @property
    def geo(self) -> Geometry:
        if self._geo is None:
            self._geo = geometry(self.w, self.h)
        return self._geo

    def blocked(self) -> bytearray:
        """Walls, units, pending reservations of both players and the cells taken this cycle."""
        if self._blocked is not None and self._blocked[0] == self._taken_version:
            return self._blocked[1]
        if self._blocked_base is None:
            if self._occupied is None:
                self._occupied = self.view.occupancy()
            base = bytearray(self._occupied)
            n = len(base)
            for c in self.view.reserved_cells():
                if 0 <= c < n:
                    base[c] = 1
            self._blocked_base = base
        grid = bytearray(self._blocked_base)
        n = len(grid)
        for c in self.taken:
            if 0 <= c < n:
                grid[c] = 1
        self._blocked = (self._taken_version, grid)
        return grid

    def astar_next_to(self, u: Unit, tx: int, ty: int) -> int:
        """microRTS's A* first step toward a cell next to (tx, ty), avoiding every claimed cell; -1 if none."""
        key = (u.x + u.y * self.w, tx, ty, self._taken_version)
        d = self._astar_cache.get(key)
        if d is None:
            d = self._astar_cache[key] = astar(self.geo, self.blocked(), key[0], tx, ty, 1)
        return d

    def closed(self) -> bytearray:
        """Walls, units and the cells taken this cycle (pending moves of others do not count here)."""
        if self._closed is not None and self._closed[0] == self._taken_version:
            return self._closed[1]
        if self._occupied is None:
            self._occupied = self.view.occupancy()
        grid = bytearray(self._occupied)
        for c in self.taken:
            if 0 <= c < len(grid):
                grid[c] = 1
        self._closed = (self._taken_version, grid)
        return grid

    def flood_step(self, u: Unit, dst: tuple[int, int], radius: int) -> int:
        """The step of a flood fill from ``dst`` (through cells with no unit, wall or claim): -1 if none.

        Among the unit's free neighbours reached within ``radius``, the one with
        the lowest flood distance, then the shortest straight line to ``dst``,
        then left, down, up, right.
        """
        w, h = self.w, self.h
        closed = self.closed()
        terrain, grid = self.terrain, self.grid
        nbrs = self.geo.nbrs
        # candidate steps: in the map, no wall, no unit (a claimed cell only when it is ``dst`` itself)
        options = [
            (x, y)
            for x, y in ring(u.x, u.y, 1)
            if 0 <= x < w and 0 <= y < h and terrain[x + y * w] == 0 and x + y * w not in grid
        ]
        start = u.x + u.y * w
        goal = dst[0] + dst[1] * w
        dist = [-1] * (w * h)
        dist[goal] = 0
        want = {x + y * w for x, y in options if not closed[x + y * w]} - {goal}
        frontier = [goal]
        d = 0
        while frontier and want and d < radius:
            d += 1
            nxt = []
            for c in frontier:
                for nb in nbrs[c]:
                    if dist[nb] < 0 and not closed[nb]:
                        dist[nb] = d
                        want.discard(nb)
                        nxt.append(nb)
            frontier = nxt
            if dist[start] >= 0:  # only when the unit stands on ``dst``: the reference stops after one ring
                break
        best, best_fit = None, None
        for x, y in options:
            dc = dist[x + y * w]
            if dc < 0:
                continue
            dx, dy = x - dst[0], y - dst[1]
            fit = -1000 * dc - isqrt(dx * dx + dy * dy)
            if best_fit is None or fit > best_fit:
                best, best_fit = (x, y), fit
        if best is None:
            return -1
        return heading((u.x, u.y), best)

    def path_step(self, u: Unit, tx: int, ty: int) -> int:
        """Mayari's step toward a cell next to (tx, ty): A* decides whether there is a way, the flood fill which."""
        d = self.astar_next_to(u, tx, ty)
        if d < 0:
            return -1
        radius = 42 if self.n_units > 32 else 64
        f = self.flood_step(u, (tx, ty), radius)
        return f if f >= 0 else d

    def is_cut_off(self, u: Unit, targets: list[Unit]) -> bool:
        """Whether A* finds no step from ``u`` toward any target (a target already adjacent counts as none).

        A* finds a step exactly when the unit does not stand next to (or on)
        the target and some cell it can reach through unclaimed cells is the
        target's or next to it; one flood from the unit answers for every target.
        """
        key = (u.id, self._taken_version)
        got = self._cut_cache.get(key)
        if got is not None:
            return got
        w = self.w
        nbrs = self.geo.nbrs
        goals = set()
        for t in targets:
            if abs(t.x - u.x) + abs(t.y - u.y) > 1:
                c = t.x + t.y * w
                goals.add(c)
                goals.update(nbrs[c])
        cut = True
        if goals:
            # flood on byte-per-cell bit masks: one big-integer step grows the reached set by one cell each way
            n = w * self.h
            one, not_first, not_last = masks(w, self.h)
            free = one & ~int.from_bytes(self.blocked(), "little")
            marks = bytearray(n)
            for c in goals:
                marks[c] = 1
            goal = int.from_bytes(marks, "little") & free
            reached = 1 << (8 * (u.x + u.y * w))
            row = 8 * w
            while True:
                grown = reached | (
                    (((reached << 8) & not_first) | ((reached >> 8) & not_last) | (reached << row) | (reached >> row))
                    & free
                )
                if grown & goal:
                    cut = False
                    break
                if grown == reached:
                    break
                reached = grown
        self._cut_cache[key] = cut
        return cut

    # ------------------------------------------------------------ unit actions
    def step_toward(self, u: Unit, xy: tuple[int, int]) -> bool:
        d = self.path_step(u, xy[0], xy[1])
        if d < 0:
            return False
        a = move(d)
        if not self.allowed(u, a):
            return False
        fx, fy = self.step_of(u.x, u.y, d)
        c = fx + fy * self.w
        if c in self.taken:
            return False
        self.give(u, a)
        self.lock(fx, fy, STAY)
        return True

    def step_at_random(self, u: Unit, target: Unit | None) -> bool:
        """A step to an open neighbouring cell (nearer the target, when one is given), drawn at random.

        The reference shuffles the four directions and takes the first that
        qualifies, so each qualifying direction is as likely; here the
        qualifying ones are listed and the policy draws among them only when
        there are several (:meth:`Mayari.pick`).
        """
        here = at(u)
        start = manhattan(here, at(target)) if target is not None else 0
        options = []
        for d in DIRS:
            x, y = self.step_of(u.x, u.y, d)
            if target is None:
                if (x, y) == here:
                    continue
            elif manhattan((x, y), at(target)) >= start:
                continue
            if self.open_after(x, y, STAY) and self.allowed(u, move(d)):
                options.append(d)
        if not options:
            return False
        d = options[0] if len(options) == 1 else self.bot.pick(self.time, u.id, options)
        self.give(u, move(d))
        self.lock(*self.step_of(u.x, u.y, d), STAY)
        return True

    def step_aside(self, u: Unit) -> bool:
        """A step to any open neighbouring cell (at random among them)."""
        return self.step_at_random(u, None)

    def edge_toward(self, u: Unit, target: Unit) -> bool:
        """A step to any open neighbouring cell nearer (Manhattan) the target (at random among them)."""
        return self.step_at_random(u, target)

    def train(self, u: Unit, d: int, type_name: str) -> bool:
        if self.busy(u):
            return False
        cost = self.utt[type_name].cost
        if self.money - self.spent < cost:
            return False
        if not self.open_after(u.x, u.y, d):
            return False
        a = produce(d, type_name)
        if not self.allowed(u, a):
            return False
        self.give(u, a)
        self.lock(u.x, u.y, d)
        if type_name == "Barracks":
            self.future_barracks.append(self.step_of(u.x, u.y, d))
        elif type_name == "Heavy":
            self.future_heavies += 1
        self.spent += cost
        return True

    def train_anywhere(self, u: Unit, type_name: str) -> bool:
        return any(self.train(u, d, type_name) for d in DIRS)

    def gather(self, worker: Unit, pile: Unit) -> bool:
        if self.busy(worker) or manhattan(at(worker), at(pile)) != 1:
            return False
        a = harvest(heading(at(worker), at(pile)))
        if not self.allowed(worker, a):
            return False
        self.give(worker, a)
        return True

    def deliver(self, worker: Unit, base: Unit) -> bool:
        if self.busy(worker) or manhattan(at(worker), at(base)) != 1:
            return False
        a = return_(heading(at(worker), at(base)))
        if not self.allowed(worker, a):
            return False
        self.give(worker, a)
        return True

    # ------------------------------------------------------------ 1. fight what is near
    def nearby_score(self, u: Unit, e: Unit) -> int:
        if self.doomed(e):
            return INT_MIN
        dx, dy = u.x - e.x, u.y - e.y
        reach = self.utt["Ranged"].attack_range + 3
        if dx * dx + dy * dy > reach * reach:
            return INT_MIN
        hits = self.in_range(u, at(e)) and not self.dodges(u, e)
        threatened = self.in_range(e, at(u))
        kills = u.type.max_damage > e.hp
        archer_on_worker = u.type.name == "Ranged" and e.type.name == "Worker"
        return 1000 * hits + 100 * kills + (archer_on_worker + e.type.max_damage) * 10 + threatened

    def engage(self, u: Unit, e: Unit) -> bool:
        if self.in_range(u, at(e)) and not self.dodges(u, e):
            a = attack(e.x, e.y)
            if not self.allowed(u, a):
                return False
            self.give(u, a)
            # the reference books the attacker's hit points as the damage it deals
            self.damage[e.id] = self.damage.get(e.id, 0) + u.type.hp
            return True
        if self.in_range(u, self.where_next(e)):
            self.give(u, WAIT1)
            return True
        if self.in_range(e, at(u)):
            return self.step_toward(u, at(e))
        return False

    def fight_nearby(self) -> None:
        """Each idle fighter tries the enemies best score first (ties in list order), at most ``cutoff`` of them.

        The reference picks the best remaining enemy again after each failed
        try; the scores do not change until a try succeeds, so one stable sort
        gives the same order. Enemies scored as out of reach cannot be engaged
        (too far to hit, to come into range or to threaten): they count as
        tries without being tried.
        """
        cutoff = 12 if len(self.enemy_fighters) > 24 else 24
        # beyond this (squared) distance a unit can neither hit, nor wait for, nor be threatened by an enemy
        longest = max(t.attack_range for t in self.utt.types) + 1
        reach = max(self.utt["Ranged"].attack_range + 3, longest)
        reach2 = reach * reach
        for u in self.own:
            if self.busy(u) or not u.type.can_attack:
                continue
            scores = [self.nearby_score(u, e) for e in self.enemies]
            order = sorted(range(len(scores)), key=lambda i: -scores[i])
            for i in order[:cutoff]:
                e = self.enemies[i]
                dx, dy = u.x - e.x, u.y - e.y
                if dx * dx + dy * dy > reach2:
                    continue
                if self.engage(u, e):
                    break

    # ------------------------------------------------------------ 2. barracks
    def barracks_missing(self) -> bool:
        if len(self.barracks) + len(self.future_barracks) >= len(self.bases):
            return False
        near = self.w // 4
        for b in self.bases:
            if self.min_distance(at(b), self.future_barracks) <= near:
                continue
            brx = self.nearest(at(b), self.barracks)
            if brx is not None and manhattan(at(brx), at(b)) < near:
                continue
            return True
        return False

    @staticmethod
    def between(a: tuple[int, int], b: tuple[int, int], c: tuple[int, int]) -> bool:
        """Whether ``b`` lies between ``a`` and ``c`` on both axes (not strictly on one side of both)."""
        for i in (0, 1):
            if (a[i] < b[i] and c[i] < b[i]) or (a[i] > b[i] and c[i] > b[i]):
                return False
        return True

    def builder_score(self, site: tuple[int, int], w: Unit) -> int:
        if self.busy(w):
            return INT_MIN
        move_time = self.utt["Worker"].move_time
        danger = self.utt["Barracks"].produce_time // move_time + self.utt["Heavy"].produce_time // move_time
        e = self.nearest_enemy(site)
        edist = max(manhattan(site, at(e)), 1)
        penalty = 0
        if edist < danger:
            penalty = (2 * danger) // edist
            if self.between(at(w), site, at(e)):
                penalty -= 3  # the site stands between the builder and the enemy
        return -penalty - manhattan(at(w), site) // 2

    def crowding(self, site: tuple[int, int], diagonals: bool) -> float:
        """How much a building at ``site`` would hem in resources, bases and the map's edge."""
        score = 0.0
        for x, y in disk(site[0], site[1], 2):
            d = manhattan((x, y), site)
            if d == 0 or (d == 2 and not diagonals):
                continue
            if not self.inside(x, y) or self.wall(x, y):
                score += 0 if d > 1 else 0.2
            u = self.unit_at(x, y)
            if u is not None and (u.type.is_resource or u.type.name == "Base"):
                score += 1 if d > 1 else 4
        return score

    def buildable(self, x: int, y: int) -> bool:
        if not self.inside(x, y) or self.wall(x, y):
            return False
        u = self.unit_at(x, y)
        return u is None or u.type.name not in ("Base", "Barracks")

    def site_score(self, site: tuple[int, int]) -> int:
        if not self.buildable(*site) or not self.workers:
            return INT_MIN
        base = self.nearest(site, self.bases)
        if self.is_cut_off(base, self.enemies):
            return -int(self.crowding(site, True)) * 10
        others = [at(b) for b in self.barracks] + self.future_barracks
        remote = self.min_distance(at(base), others) // 2 if others else 0
        crowd = int(self.crowding(site, False))
        builder = first_max(self.workers, lambda k: self.builder_score(site, k))
        return i32(10 * i32(remote - crowd + self.builder_score(site, builder)))

    def build_barracks(self) -> None:
        if self.money - self.spent - 1 < self.utt["Barracks"].cost:
            return
        if not self.barracks_missing() or not self.bases or not self.workers:
            return
        sites = [c for b in self.bases for c in disk(b.x, b.y, 2)]
        for _ in range(2):
            if not sites:
                return
            site = first_max(sites, self.site_score)
            if self.site_score(site) == INT_MIN:
                return
            builder = first_max(self.workers, lambda k, site=site: self.builder_score(site, k))
            if self.builder_score(site, builder) == INT_MIN:
                return
            if manhattan(at(builder), site) != 1:
                done = self.step_toward(builder, site)
            else:
                done = self.train(builder, heading(at(builder), site), "Barracks")
            if done:
                return
            sites.remove(site)

    # ------------------------------------------------------------ 3. a new base
    def build_base(self) -> None:
        if not self.workers or self.bases or not self.resources:
            return
        if self.money - self.spent < self.utt["Base"].cost:
            return
        piles = [at(r) for r in self.resources]
        worker = first_min(self.workers, lambda k: INT_MAX if self.busy(k) else self.min_distance(at(k), piles))
        if self.busy(worker):
            return
        for d in DIRS:
            x, y = self.step_of(worker.x, worker.y, d)
            if self.buildable(x, y) and self.train(worker, d, "Base"):
                return

    # ------------------------------------------------------------ 4. barracks train
    def enemy_heavies_weak(self) -> bool:
        """Whether the enemy has no heavy worth fearing and cannot afford one soon."""
        if self.enemy_future_heavies > 0 or len(self.enemy_heavies) > 1:
            return False
        if self.enemy_heavies and self.enemy_heavies[0].hp > 3:
            return False
        money = self.enemy_money
        bases = [at(b) for b in self.enemy_bases]
        piles = [at(r) for r in self.resources]
        for u in self.enemy_workers:
            to_base = self.min_distance(at(u), bases)
            to_pile = 0 if u.resources > 0 else self.min_distance(at(u), piles)
            if i32(to_base + to_pile) < self.w // 2:
                money += 1
        return money < self.utt["Heavy"].cost

    def train_toward_enemy(self, barrack: Unit, type_name: str) -> bool:
        enemies = [at(e) for e in self.enemies]
        left = list(DIRS)
        while left:
            best_d, best = None, None
            for d in left:
                score = -self.min_distance(self.step_of(barrack.x, barrack.y, d), enemies)
                if best is None or score > best:
                    best_d, best = d, score
            if not enemies:
                # the reference never finds a direction here and loops forever
                raise MayariError(
                    f"Mayari (player {self.me}, t={self.time}) trains toward the nearest enemy unit, "
                    "and there is no enemy unit"
                )
            if self.train(barrack, best_d, type_name):
                return True
            left.remove(best_d)
        return False

    def train_at_barracks(self) -> None:
        for b in self.barracks:
            if self.busy(b):
                continue
            if self.is_cut_off(b, self.enemies) and self.train_toward_enemy(b, "Ranged"):
                continue
            if self.train_toward_enemy(b, "Heavy"):
                continue
            if self.enemy_heavies_weak() and self.train_toward_enemy(b, "Ranged"):
                continue
            if not self.resources and self.money - self.spent < self.utt["Heavy"].cost:
                self.train_toward_enemy(b, "Ranged")

    # ------------------------------------------------------------ 5. bases train
    def workers_wanted(self, base: Unit) -> int:
        if self.w < 9:
            return 15
        if self.w > 16:
            return 2
        if self.time > 1000 or self.is_cut_off(base, self.enemies):
            return 2
        return max(len(self.enemy_workers) // max(len(self.enemy_bases), 1), 2)

    def worker_exit(self, base: Unit) -> int:
        best_d, best = UP, -INT_MAX
        for d in DIRS:
            x, y = self.step_of(base.x, base.y, d)
            if not self.inside(x, y) or self.wall(x, y) or self.unit_at(x, y) is not None:
                continue
            if not self.open_after(x, y, d):  # the reference looks one more step ahead here
                continue
            e = self.nearest(at(base), self.enemies)
            r = self.nearest(at(base), self.resources)
            if e is None:
                continue
            if r is None or len(self.workers) >= 2 * len(self.bases):
                score = -manhattan((x, y), at(e))
            else:
                score = -manhattan((x, y), at(r))
            if score > best:
                best_d, best = d, score
        return best_d

    def train_at_bases(self) -> None:
        trained = 0
        producing = sum(1 for b in self.bases if b.id in self.pending)
        for base in self.bases:
            if self.busy(base):
                continue
            if not self.resources and self.money - self.spent == 1:
                self.train_anywhere(base, "Worker")
                continue
            if self.w >= 9 and len(self.workers) + trained + producing >= self.workers_wanted(base) * len(self.bases):
                continue
            ok = self.train(base, self.worker_exit(base), "Worker") or self.train_anywhere(base, "Worker")
            trained += ok

    # ------------------------------------------------------------ 6. harvesting
    def harvesters_per_base(self) -> int:
        crowd = (
            len(self.workers)
            + len(self.enemy_workers)
            + len(self.own_fighters)
            + len(self.enemy_fighters)
            + len(self.bases)
            + len(self.enemy_bases)
            + len(self.barracks)
            + len(self.enemy_barracks)
            + len(self.resources)
        )
        if self.w <= 12 and crowd > int(self.w * self.h / 2.9):
            return 1
        return 2

    def harvest_cost(self, worker: Unit, bases: list[Unit]) -> int:
        if self.busy(worker) or worker.resources > 0:
            return INT_MAX
        pile = self.nearest(at(worker), self.resources)
        base = self.nearest(at(worker), bases)
        if pile is None or base is None:
            return INT_MAX
        return manhattan(at(worker), at(base)) + manhattan(at(worker), at(pile))

    def go_harvest(self, worker: Unit) -> None:
        pile = self.nearest(at(worker), self.resources)
        if pile is None:
            return
        if manhattan(at(worker), at(pile)) == 1:
            self.gather(worker, pile)
        elif not self.step_toward(worker, at(pile)):
            self.step_aside(worker)

    def harvest(self) -> None:
        idle_workers = list(self.workers)
        open_bases = list(self.bases)
        per_base = self.harvesters_per_base()
        count: dict[int | None, int] = {}
        for hid in self.bot.harvesters:
            h = self.view.unit(hid)
            b = self.nearest(at(h), open_bases)
            if not self.busy(h) and h.resources == 0:
                self.go_harvest(h)
            if h in idle_workers:
                idle_workers.remove(h)
            key = b.id if b is not None else None
            count[key] = count.get(key, 0) + 1
        open_bases = [b for b in open_bases if count.get(b.id, 0) < per_base]
        while open_bases and idle_workers:
            w = first_min(idle_workers, lambda k: self.harvest_cost(k, open_bases))
            if self.harvest_cost(w, open_bases) == INT_MAX:
                break
            b = self.nearest(at(w), open_bases)
            self.go_harvest(w)
            self.bot.harvesters.append(w.id)
            idle_workers.remove(w)
            count.setdefault(b.id, 1)  # the reference counts a base's first new harvester only
            if count[b.id] >= per_base:
                open_bases.remove(b)
        for w in self.workers:
            if self.busy(w) or w.resources <= 0:
                continue
            base = self.nearest(at(w), self.bases)
            if base is None:
                return
            if manhattan(at(w), at(base)) <= 1:
                self.deliver(w, base)
            else:
                self.step_toward(w, at(base))

    # ------------------------------------------------------------ 7. attack
    def workers_attack(self) -> bool:
        if self.w <= 12:
            return True
        return (
            self.enemy_heavies_weak()
            and not self.enemy_archers
            and not self.heavies
            and self.future_heavies == 0
            and not self.archers
        )

    def target_score(self, u: Unit, e: Unit) -> int:
        score = -manhattan(at(u), at(e))
        if u.type.name == "Ranged" and e.type.name == "Ranged" and self.w > 9:
            score += 2
        if self.w >= 16 and u.type.name in ("Heavy", "Ranged") and e.type.name == "Barracks":
            score += self.w
        return score

    def advance(self, units: list[Unit]) -> None:
        cutoff = 12 if len(self.enemy_fighters) > 24 else 24
        for u in units:
            if self.busy(u) or not u.type.can_attack:
                continue
            targets = sorted(self.enemies, key=lambda e, u=u: -self.target_score(u, e))
            tried = 0
            while tried < len(targets) and tried < cutoff:
                if self.step_toward(u, self.where_next(targets[tried])):
                    break
                tried += 1
            if tried < len(targets) or u.type.name != "Ranged":
                continue
            if not targets:
                raise MayariError(
                    f"Mayari (player {self.me}, t={self.time}) moves its ranged units toward an enemy unit, "
                    "and there is no enemy unit"
                )
            if self.overpowering():
                self.step_aside(u)  # make way; the step below may replace this one
            self.edge_toward(u, targets[0])

    def overpowering(self) -> bool:
        mine = sum(u.type.max_damage for u in self.own_fighters)
        theirs = sum(u.type.max_damage for u in self.enemy_fighters)
        return mine - theirs > 0

    def unblock(self, units: list[Unit]) -> None:
        for u in units:
            if self.busy(u):
                continue
            grid = self.grid
            if any(c in grid for c in self.geo.nbrs[u.x + u.y * self.w]):
                self.step_aside(u)
