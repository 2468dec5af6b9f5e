"""CoacAI, the winner of the 2020 microRTS competition, on the abstraction layer.

The bot decides from scratch every cycle (it is asked every cycle, as in
microRTS) and keeps three things between cycles: which workers harvest for
which base, whether one of its bases was ever found cut off from the enemy,
and whether it has switched to all-out attack. What it decides, in order:

==============  ============================================================
 step            decision
==============  ============================================================
 workers         all-out attack once money and resource piles are both gone;
                 else one barracks (see below), then per base one free
                 worker more to harvest (the one with the smallest distance
                 to base plus resource, at most two per base), then every
                 harvester harvests the closest pile into its base unless an
                 enemy is within 2, and every other free worker fights
 barracks        heavy units, ranged ones once more than 3 heavies exist (on
                 ``basesWorkers16x16A`` more than 0) or once a base was found
                 cut off
 bases           on maps up to 8 wide every base trains workers whenever it
                 can (booking the cost twice); then bases train workers
                 while there are fewer than 2 workers per base (those in
                 training counted) or at least 15 money to spare
 combat units    see "fighting" below
==============  ============================================================

**Fighting** (free combat units, and workers sent to fight): with no enemy
left to hit, stand (``wait(1)``). Enemies in range that will not have moved
away before the blow lands are hit, the one the blow would kill first (the
least overkill), else the closest. If every enemy in range is about to move,
wait for it (a ranged unit steps away instead when the enemy, after its
move, would still be out of its own reach).
Otherwise chase the enemy closest to where it will be after its move, when
we outnumber the enemy's army by more than 4 in cost or it is within 5;
else gather at the centroid of our fighters, and chase from within 3 of it
or after half of the bot's horizon (3000 cycles up to 8 wide, 4000 up to 16,
5000 up to 24, 6000 up to 32, 8000 up to 64, else 12000). Blows already
under way and those ordered this cycle are booked against their targets
(mean damage), so a target that will die is not attacked again.

**The barracks**: with none yet and its cost + 1 spare, for each base not
already building one, whose closest enemy is far enough (distance x worker
move time > barracks build time, or we have more than 10 money and at least
the enemy's), the worker closest to the base, if it is within 2 of the base
and no enemy is within 2 of it, builds on the free neighbour cell that has
no resource pile around it and is furthest from that enemy (closest, once a
base was found cut off).

**A base is cut off** on maps narrower than 10 when a flood fill from it
reaches no enemy unit; the fill does not expand out of walls and resource
piles (it enters them).

**Map switch**: the barracks rule above depends on the map being
``16x16/basesWorkers16x16A.xml``, recognised from Java's ``String.hashCode``
of microRTS's text of the initial state (players' money, every unit with
its ID), as the reference bot does; ``16x16/basesWorkers16x16.xml`` has the
same contents and the same hash. The reference decides it at the first
decision of its instance's life (its ``reset()`` keeps it); here it is
decided at the first decision of every game.

**Randomness**: an attacker with no path to its target tries the four moves
starting from a random direction (:meth:`CoacAI.random_direction`, drawn
from the policy's seeded ``rng``), and waits when none is possible.

Idle units that get no action wait 1 cycle (microRTS's
``AbstractionLayerAIWait1``), not 10.

Where the reference fails: with no enemy unit in sight it raises
``NullPointerException`` when a base or barracks scores where to train;
here such a unit trains toward the first free cell (up, down, left, right)
and the game goes on.
"""

from __future__ import annotations

from agents.abstraction import AbstractionLayerAI, Frame, MoveTo, Order
from beclone.engine.actions import ATTACK, DX, DY, HARVEST, MOVE, NONE, PRODUCE, RETURN, UnitAction
from beclone.engine.state import Unit
from beclone.engine.units import UnitType
from beclone.engine.view import View

WAIT1 = UnitAction(NONE, 1)
_MOVES = tuple(UnitAction(MOVE, d) for d in range(4))
_UP, _RIGHT, _DOWN, _LEFT = range(4)
#: Java's ``String.hashCode`` of microRTS's text of ``16x16/basesWorkers16x16A.xml`` at the start
HASH_16X16A = 1835166811
_NO_SCORE = -(2**31)
_NO_HARVEST = 2**31 - 1


def java_string_hash(text: str) -> int:
    """Java's ``String.hashCode`` (32-bit, signed) of a string of BMP characters."""
    h = 0
    for ch in text:
        h = (31 * h + ord(ch)) & 0xFFFFFFFF
    return h - (1 << 32) if h & 0x80000000 else h


def state_text(view: View) -> str:
    """microRTS's ``PhysicalGameState.toString()`` of what the view shows (money, then units in unit-list order)."""
    lines = ["PhysicalGameState:"]
    lines += [f"  player {p}({r})" for p, r in enumerate(view.resources)]
    lines += [f"  {u.type.name}({u.id})({u.player}, ({u.x},{u.y}), {u.hp}, {u.resources})" for u in view.units]
    return "\n".join(lines) + "\n"


def _dist(a, b) -> int:
    return abs(a.x - b.x) + abs(a.y - b.y)


def _dist_xy(u, x: int, y: int) -> int:
    return abs(u.x - x) + abs(u.y - y)


def _closest(u, candidates: list) -> Unit | None:
    """The candidate at the smallest Manhattan distance from ``u``; ties to the first."""
    best, best_d = None, 0
    x, y = u.x, u.y
    for o in candidates:
        d = abs(o.x - x) + abs(o.y - y)
        if best is None or d < best_d:
            best, best_d = o, d
    return best


def _in_reach(u: Unit, x: int, y: int) -> bool:
    """Whether the cell is within the unit's attack range (Euclidean)."""
    dx, dy = x - u.x, y - u.y
    r = u.type.attack_range
    return dx * dx + dy * dy <= r * r


def _adjacent(u: Unit, x: int, y: int) -> int:
    """Direction from the unit to the orthogonal neighbour (x, y), else -1."""
    for d in range(4):
        if u.x + DX[d] == x and u.y + DY[d] == y:
            return d
    return -1


def next_cell(view: View, u: Unit) -> tuple[int, int]:
    """Where a unit will stand after its pending move (its cell when it is not moving)."""
    a = view.action_of(u)
    if a is not None and a[0].type == MOVE and 0 <= a[0].parameter < 4:
        d = a[0].parameter
        return u.x + DX[d], u.y + DY[d]
    return u.x, u.y


# ------------------------------------------------------------------ orders
class Stand(Order):
    """Wait one cycle, every cycle; never done (the reference's ``TrueIdle``)."""

    __slots__ = ()

    def completed(self, fr: Frame) -> bool:
        return False

    def execute(self, fr: Frame) -> UnitAction:
        return WAIT1


class TrainToward(Order):
    """Produce ``utype`` toward a fixed direction, once; wait 1 when the ledger refuses it."""

    __slots__ = ("utype", "direction", "done")

    def __init__(self, unit: Unit, utype: UnitType, direction: int):
        super().__init__(unit)
        self.utype, self.direction, self.done = utype, direction, False

    def completed(self, fr: Frame) -> bool:
        return self.done

    def execute(self, fr: Frame) -> UnitAction:
        self.done = True
        a = UnitAction(PRODUCE, self.direction, -1, -1, self.utype.name)
        return a if fr.allowed(self.unit, a) else WAIT1


class Haul(Order):
    """Harvest ``target`` (the pile) and return to ``base``; done when the pile is gone and nothing is carried."""

    __slots__ = ("target", "base")

    def __init__(self, unit: Unit, target: Unit | None, base: Unit):
        super().__init__(unit)
        self.target, self.base = target, base

    def completed(self, fr: Frame) -> bool:
        return self.unit.resources == 0 and not fr.exists(self.target)

    def execute(self, fr: Frame) -> UnitAction | None:
        u = self.unit
        carrying = u.resources > 0
        goal = self.base if carrying else self.target
        d = fr.step(u, goal.x, goal.y, 1)
        if d >= 0:
            return fr.move_if_allowed(u, d)
        d = _adjacent(u, goal.x, goal.y)
        if d < 0:
            return None
        return UnitAction(RETURN if carrying else HARVEST, d)


class PlaceBuilding(Order):
    """Walk next to (x, y) and build ``utype`` there; wait 1 whenever that cannot be done this cycle."""

    __slots__ = ("utype", "x", "y")

    def __init__(self, unit: Unit, utype: UnitType, x: int, y: int):
        super().__init__(unit)
        self.utype, self.x, self.y = utype, x, y

    def completed(self, fr: Frame) -> bool:
        return fr.unit_at(self.x, self.y) is not None

    def execute(self, fr: Frame) -> UnitAction:
        u = self.unit
        d = fr.step(u, self.x, self.y, 1)
        if d >= 0:
            a = _MOVES[d]
            return a if fr.allowed(u, a) else WAIT1
        d = _adjacent(u, self.x, self.y)
        if d >= 0:
            a = UnitAction(PRODUCE, d, -1, -1, self.utype.name)
            if fr.allowed(u, a):
                return a
        return WAIT1


class Chase(Order):
    """Hit ``target`` when in range; wait for it when its move brings it in range; else close in.

    With no path to a firing position, the four moves are tried starting from
    a random direction drawn by the owning bot; wait 1 when none is possible.
    """

    __slots__ = ("target", "owner")

    def __init__(self, unit: Unit, target: Unit, owner: CoacAI):
        super().__init__(unit)
        self.target, self.owner = target, owner

    def completed(self, fr: Frame) -> bool:
        return not fr.exists(self.target)

    def execute(self, fr: Frame) -> UnitAction:
        u, t = self.unit, self.target
        if _in_reach(u, t.x, t.y):
            return UnitAction(ATTACK, -1, t.x, t.y)
        nx, ny = next_cell(fr.view, t)
        if _in_reach(u, nx, ny):
            return WAIT1
        d = fr.step(u, t.x, t.y, u.type.attack_range)
        if d >= 0 and fr.allowed(u, _MOVES[d]):
            return _MOVES[d]
        m = self.owner.random_direction(u)
        for k in range(4):
            a = _MOVES[(m + k) % 4]
            if fr.allowed(u, a):
                return a
        return WAIT1


# ------------------------------------------------------------------ the bot
class CoacAI(AbstractionLayerAI):
    """CoacAI (Coac's 2020 competition winner), as compiled in the ``Coac.jar`` gym-microrts plays against.

    ``seed`` seeds the one random choice (see the module docstring);
    ``pathfinding`` is ``"astar"`` (the reference's) or ``"bfs"``.
    """

    name = "CoacAI"
    # decisions read the clock and keep per-cycle bookkeeping: asked every cycle, as the reference is
    acts_only_when_idle = False
    idle_action = WAIT1

    def reset(self, player: int, view: View) -> None:
        super().reset(player, view)
        utt = view.utt
        self.worker_type: UnitType = utt["Worker"]
        self.base_type: UnitType = utt["Base"]
        self.barracks_type: UnitType = utt["Barracks"]
        self.ranged_type: UnitType = utt["Ranged"]
        self.heavy_type: UnitType = utt["Heavy"]
        self.harvesting: dict[int, int] = {}  # worker ID -> base ID
        self.attack_all = False
        self.was_separated = False
        self.map_16x16a: bool | None = None  # decided at the first decision of the game
        self._near_key: tuple | None = None
        self._near: list[Unit] = []

    def random_direction(self, unit: Unit) -> int:
        """The direction (0-3) an attacker without a path starts trying moves from."""
        return self.rng.randrange(4)

    # ---------------------------------------------------------- the cycle
    def decide(self, fr: Frame) -> None:
        if self.map_16x16a is None:
            self.map_16x16a = java_string_hash(state_text(fr.view)) == HASH_16X16A
        if not fr.idle:
            self._busy_cycle(fr)
            return
        self._survey(fr)
        me = self.player
        if fr.money[me] == 0 and not self.piles:
            self.attack_all = True
        theirs = sum(u.type.cost for u in self.enemy_army)
        ours = sum(u.type.cost for u in self.fighters) + sum(u.type.cost for u in self.busy_fighters)
        self.attack_with_army = ours - 4 > theirs
        self._workers(fr)
        self._barracks(fr)
        self._bases(fr)
        for u in self.fighters:
            self._fight(fr, u)

    def _busy_cycle(self, fr: Frame) -> None:
        """A cycle in which none of our units is idle: no order can change, only the two lasting flags.

        (The harvesters of dead workers or bases are forgotten at the next
        cycle with an idle unit instead: nothing reads them in between.)
        """
        if fr.money[self.player] == 0 and not fr.resources:
            self.attack_all = True
        if not self.was_separated and fr.width < 10:
            self._fill = None
            for b in fr.own:
                if b.type.is_stockpile and self._cut_off(fr, b):
                    break

    def _survey(self, fr: Frame) -> None:
        """This cycle's unit lists, bookings and base facts."""
        me = self.player
        view = fr.view
        idle = fr.idle
        barracks_type = self.barracks_type
        self.spent = 0
        self.piles = piles = []
        all_bases: list[Unit] = []
        self.bases = bases = []
        self.workers = workers = []
        self.busy_workers = busy_workers = []
        self.fighters = fighters = []
        self.busy_fighters = busy_fighters = []
        self.enemy_army = enemy_army = []
        self.my_barracks = my_barracks = []
        self.enemies = enemies = []
        self.worker_fighters = []
        for u in fr.units:
            t = u.type
            p = u.player
            mine = p == me
            if t.is_resource:
                piles.append(u)
            elif t.is_stockpile:
                if mine or p < 0:
                    bases.append(u)
                all_bases.append(u)
            elif t.can_harvest and mine:
                (workers if u.id in idle else busy_workers).append(u)
            elif not t.can_harvest and t.can_attack:
                if mine:
                    (fighters if u.id in idle else busy_fighters).append(u)
                else:
                    enemy_army.append(u)
            elif mine and t is barracks_type:
                my_barracks.append(u)
            if p >= 0 and not mine:
                enemies.append(u)
        self.targets = list(enemies)  # enemies not yet booked to die
        # piles and bases never move: which piles are nearest to one of our bases changes only with the sets
        key = (tuple(r.id for r in piles), tuple(b.id for b in all_bases))
        if self._near_key != key:
            self._near_key = key
            self._near = [r for r in piles if (b := _closest(r, all_bases)) is not None and b.player == me]
        self.near_piles = self._near
        # blows under way (busy fighters first, then busy workers) and barracks under construction
        self.booked: dict[int, int] = {}  # enemy ID -> damage of blows under way or ordered
        self.building_for: set[int] = set()  # base IDs with a barracks under construction
        action_of = view.action_of
        for u in busy_fighters:
            a = action_of(u)
            if a is not None and a[0].type == ATTACK:
                victim = view.unit_at(a[0].x, a[0].y)
                if victim is not None:
                    self._book(u, victim)
        for u in busy_workers:
            a = action_of(u)
            if a is None:
                continue
            a = a[0]
            if a.type == ATTACK:
                victim = view.unit_at(a.x, a.y)
                if victim is not None:
                    self._book(u, victim)
            elif a.type == PRODUCE and a.unit_type == barracks_type.name:
                b = _closest(u, bases)
                if b is not None:
                    self.building_for.add(b.id)
        if self.harvesting:
            alive = {u.id for u in workers}
            alive.update(u.id for u in busy_workers)
            base_ids = {b.id for b in bases}
            for wid in [w for w, b in self.harvesting.items() if w not in alive or b not in base_ids]:
                del self.harvesting[wid]
        self._fill: bytearray | None = None
        self.cut_off = {b.id: self._cut_off(fr, b) for b in bases} if fr.width < 10 else {}

    def _cut_off(self, fr: Frame, base: Unit) -> bool:
        """Flood fill from the base (maps narrower than 10): True when no enemy unit is reached."""
        if fr.width >= 10:
            return False
        w = fr.width
        if self._fill is None:  # per cell: 2 enemy unit, 1 wall or resource pile (entered, not left), 0 else
            me = self.player
            fill = bytearray(fr.view.terrain)
            for u in fr.units:
                if u.player >= 0 and u.player != me:
                    fill[u.x + u.y * w] = 2
                elif u.type.is_resource:
                    fill[u.x + u.y * w] = 1
            self._fill = fill
        fill = self._fill
        nbrs = fr.geo.nbrs
        start = base.x + base.y * w
        seen = bytearray(len(fill))
        seen[start] = 1
        todo = [start]
        while todo:
            c = todo.pop()
            k = fill[c]
            if k == 2:
                return False
            if k:
                continue
            for nb in nbrs[c]:
                if not seen[nb]:
                    seen[nb] = 1
                    todo.append(nb)
        self.was_separated = True
        return True

    def _book(self, u: Unit, victim: Unit) -> None:
        """Book a blow's mean damage against its victim; a victim booked to die leaves the targets."""
        total = self.booked.get(victim.id, 0) + (u.type.min_damage + u.type.max_damage) // 2
        self.booked[victim.id] = total
        if total >= victim.hp and victim in self.targets:
            self.targets.remove(victim)

    # ---------------------------------------------------------- training
    def _train(self, fr: Frame, u: Unit, utype: UnitType) -> None:
        """Book the cost and train toward the free neighbour closest to the nearest enemy (up, down, left, right)."""
        if u.id not in fr.idle or fr.money[self.player] - self.spent < utype.cost:
            return
        self.spent += utype.cost
        foe = _closest(u, self.enemies)
        best, best_score = -1, _NO_SCORE
        for d in (_UP, _DOWN, _LEFT, _RIGHT):
            x, y = u.x + DX[d], u.y + DY[d]
            if not fr.free(x, y):
                continue
            score = -_dist_xy(foe, x, y) if foe is not None else 0
            if best < 0 or score > best_score:
                best, best_score = d, score
        if best >= 0:
            self.orders[u.id] = TrainToward(u, utype, best)

    def _barracks(self, fr: Frame) -> None:
        heavy = self.heavy_type
        heavies = sum(1 for u in self.fighters if u.type is heavy) + sum(
            1 for u in self.busy_fighters if u.type is heavy
        )
        enough = 0 if self.map_16x16a else 3
        for b in self.my_barracks:
            if heavies > enough or self.was_separated:
                self._train(fr, b, self.ranged_type)
            else:
                self._train(fr, b, heavy)

    def _bases(self, fr: Frame) -> None:
        bases = self.bases
        if fr.width <= 8:
            for b in bases:
                if not self.cut_off.get(b.id, False):
                    self._train(fr, b, self.worker_type)
        producing = sum(1 for b in bases if b.id not in fr.idle)
        have = len(self.workers) + len(self.busy_workers) + producing
        money = fr.money[self.player]
        for b in bases:
            if have >= 2 * len(bases) and money - self.spent < 15:
                return
            self._train(fr, b, self.worker_type)
            have += 1

    # ---------------------------------------------------------- workers
    def _workers(self, fr: Frame) -> None:
        if self.attack_all:
            for w in self.workers:
                self._fight(fr, w)
            return
        self._build_barracks(fr)
        if self.workers and self.bases and self.piles:
            for _ in range(len(self.bases)):
                free = [w for w in self.workers if w.id not in self.harvesting]
                best, best_score = None, 0
                for w in free:
                    s = self._harvest_score(w)
                    if best is None or s < best_score:
                        best, best_score = w, s
                if best is None or best_score == _NO_HARVEST:
                    break
                pile, base = self._harvest_pair(best)
                self.harvesting[best.id] = base.id
                self.harvest(best, pile, base)
        for w in self.workers:
            foe = _closest(w, self.targets)
            if w.id in self.harvesting:
                if foe is not None and _dist(foe, w) <= 2:
                    del self.harvesting[w.id]
                    self.worker_fighters.append(w)
                    self._fight(fr, w)
                    continue
                base = fr.view.unit(self.harvesting[w.id])
                self.orders[w.id] = Haul(w, _closest(w, self.piles), base)
                continue
            self.worker_fighters.append(w)
            self._fight(fr, w)

    def _harvest_pair(self, w: Unit) -> tuple[Unit | None, Unit | None]:
        """The worker's closest pile nearest to one of our bases, and its closest base short of 2 harvesters."""
        counts: dict[int, int] = {}
        for b in self.harvesting.values():
            counts[b] = counts.get(b, 0) + 1
        open_bases = [b for b in self.bases if counts.get(b.id, 0) < 2]
        return _closest(w, self.near_piles), _closest(w, open_bases)

    def _harvest_score(self, w: Unit) -> int:
        pile, base = self._harvest_pair(w)
        if pile is None or base is None:
            return _NO_HARVEST
        return _dist(w, base) + _dist(w, pile)

    def _build_barracks(self, fr: Frame) -> None:
        me = self.player
        money = fr.money[me]
        cost = self.barracks_type.cost
        if self.my_barracks or money - self.spent < cost + 1:
            return
        for base in self.bases:
            if base.id in self.building_for:
                continue
            safe = True
            if not self.cut_off.get(base.id, False):
                foe = _closest(base, self.targets)
                if foe is not None:
                    safe = _dist(foe, base) * self.worker_type.move_time > self.barracks_type.produce_time
                if money > 10 and money >= fr.money[1 - me]:
                    safe = True
            if not safe:
                continue
            builder = _closest(base, self.workers)
            if builder is None:
                return
            foe = _closest(builder, self.targets)
            if foe is not None and _dist(builder, foe) <= 2:
                continue
            if _dist(builder, base) > 2:
                continue
            spot, spot_d = None, 9999999 if self.was_separated else 0
            for x, y in (
                (builder.x, builder.y + 1),
                (builder.x, builder.y - 1),
                (builder.x + 1, builder.y),
                (builder.x - 1, builder.y),
            ):
                if not (0 <= x < fr.width and 0 <= y < fr.height):
                    continue
                if any(abs(r.x - x) <= 1 and abs(r.y - y) <= 1 for r in self.piles):
                    continue
                if fr.unit_at(x, y) is not None:
                    continue
                if foe is None:
                    break
                d = _dist_xy(foe, x, y)
                if (d < spot_d) if self.was_separated else (d > spot_d):
                    spot, spot_d = (x, y), d
            if spot is None:
                continue
            self.orders[builder.id] = PlaceBuilding(builder, self.barracks_type, *spot)
            self.workers.remove(builder)
            self.busy_workers.append(builder)
            self.spent += cost

    # ---------------------------------------------------------- fighting
    def _fight(self, fr: Frame, u: Unit) -> None:
        targets = self.targets
        if not targets:
            self.orders[u.id] = Stand(u)
            return
        view = fr.view
        in_range = [e for e in targets if _in_reach(u, e.x, e.y)]
        hittable = [e for e in in_range if not self._leaving(view, u, e)]
        if hittable:
            self._attack(u, self._best_victim(u, hittable))
            return
        if in_range:
            if u.type.attack_range > 1:
                mover = self._closest_after_move(view, u, in_range)
                nx, ny = next_cell(view, mover)
                dx, dy = nx - u.x, ny - u.y
                r = mover.type.attack_range
                if dx * dx + dy * dy > r * r:
                    self._step_away(fr, u, mover)
                    return
                # the step the reference orders here is replaced by the wait below
            self.orders[u.id] = Stand(u)
            return
        foe = self._closest_after_move(view, u, targets)
        if self.attack_with_army or _dist(u, foe) <= 5:
            self._attack(u, foe)
            return
        army = self.fighters + self.busy_fighters + self.worker_fighters
        late = fr.view.time > self._horizon(fr) // 2
        if not army:
            if late:
                self._attack(u, foe)
            else:
                self.orders[u.id] = Stand(u)
            return
        cx = sum(o.x for o in army) // len(army)
        cy = sum(o.y for o in army) // len(army)
        if late or _dist_xy(u, cx, cy) <= 3:
            self._attack(u, foe)
        else:
            self.orders[u.id] = MoveTo(u, cx, cy)

    @staticmethod
    def _horizon(fr: Frame) -> int:
        w = fr.width
        for limit, cycles in ((8, 3000), (16, 4000), (24, 5000), (32, 6000), (64, 8000)):
            if w <= limit:
                return cycles
        return 12000

    def _attack(self, u: Unit, target: Unit) -> None:
        if _in_reach(u, target.x, target.y):
            self._book(u, target)
        self.orders[u.id] = Chase(u, target, self)

    def _leaving(self, view: View, u: Unit, e: Unit) -> bool:
        """Whether the enemy's pending move ends no later than our blow would land."""
        a = view.action_of(e)
        if a is None or a[0].type != MOVE:
            return False
        left = e.type.move_time - (view.time - a[1])
        return left <= u.type.attack_time

    def _best_victim(self, u: Unit, candidates: list[Unit]) -> Unit:
        """The candidate our blow would kill with the least overkill, else the closest (ties to the first)."""
        booked, hit = self.booked, u.type.min_damage

        def beats(a: Unit, b: Unit) -> bool:  # a is at least as good as b
            ra = a.hp - booked.get(a.id, 0) - hit
            rb = b.hp - booked.get(b.id, 0) - hit
            if ra <= 0 and rb <= 0:
                return ra >= rb
            if ra <= 0:
                return True
            if rb <= 0:
                return False
            return _dist(u, a) <= _dist(u, b)

        best = candidates[0]
        for c in candidates[1:]:
            if not beats(best, c):
                best = c
        return best

    @staticmethod
    def _closest_after_move(view: View, u: Unit, candidates: list[Unit]) -> Unit:
        best, best_d = None, 0
        for e in candidates:
            x, y = next_cell(view, e)
            d = _dist_xy(u, x, y)
            if best is None or d < best_d:
                best, best_d = e, d
        return best

    def _step_away(self, fr: Frame, u: Unit, mover: Unit) -> None:
        """Step to a free neighbour further from where the enemy will stand (up, down, right, left; along its line first)."""
        ex, ey = next_cell(fr.view, mover)
        here = _dist_xy(u, ex, ey)
        up, right, down, left = ((u.x + DX[d], u.y + DY[d]) for d in range(4))

        def ok(c: tuple[int, int]) -> bool:
            x, y = c
            return 0 <= x < fr.width and 0 <= y < fr.height and fr.all_free(x, y) and abs(ex - x) + abs(ey - y) > here

        choice = next((c for c in (up, down, right, left) if ok(c)), None)
        if choice is None:
            self.orders[u.id] = Stand(u)
            return
        if ex == u.x:
            choice = next((c for c in (up, down) if ok(c)), choice)
        elif ey == u.y:
            choice = next((c for c in (right, left) if ok(c)), choice)
        self.orders[u.id] = MoveTo(u, *choice)
