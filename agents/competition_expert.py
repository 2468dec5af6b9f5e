"""CompetitionExpert: a scripted bot for the 2023 competition's small maps, on the abstraction layer.

At reset it reads the map and picks its plan from what it sees (never from the map's name):

* **walled** when no enemy unit can be reached from our units over free ground, resource
  piles counted as obstacles (``NoWhereToRun9x8``: a wall of piles between the bases);
* **open** otherwise; with three bases or more it plans no barracks (it builds them only once
  money piles up, see ``rich`` and ``bold``) and one harvester per base, with fewer bases one
  barracks and two harvesters per base.

**Economy.** Bases train workers whenever money allows (open: up to ``max_workers``; walled:
``wall_workers_early`` before the barracks stands, ``wall_workers`` after). The harvesters
(``harvesters`` per base, the workers closest to it, kept while alive) gather from the closest
pile; behind a wall each takes its own pile next to our ground, skipping piles every access
cell of which an enemy ranged unit reaches (or reaches after one step), so the digging opens
the wall. A barracks is built once there are ``tech_at`` workers (walled: 2) and ``5 + spare``
money (``5 + spare_war`` while the enemy shows nothing but workers and bases; walled: 5) and no
armed enemy is within ``alarm + 1`` of one of our buildings; in a worker war that last rule
yields once money reaches ``bold``. More barracks, up to one per base, while money reaches
``rich``. The site: a free cell within 2 (Manhattan) of a base with at least two open sides
(walled: ``wall_room``, four, so that neither the base nor a corner can seal it), off the
harvest paths first, then farthest from the enemy's buildings, built by the nearest worker
that can walk next to it (a builder whose site can no longer be reached chooses again; walled
with ``wall_room=0``: the gatherer nearest the base, in the 5x5 square round it). Barracks train
``troop`` units (walled: ranged units; ``counter``: heavies while the enemy has light units),
never while every free cell next to the barracks is a dead end (a unit trained there would be
shut in), keeping the price of a worker while fewer than two are left; once a barracks stands and
there are ``save`` workers more than harvesters (open maps), the bases leave the money of one
troop per idle barracks untouched.

**Fighting**, every idle unit that can attack (army workers, combat units, and harvesters that
an enemy walks up to or that find a raider within ``alarm`` of a building):

1. An enemy within reach is hit at once: one that can hit back now first, then an armed one,
   then the one the blow kills; never one that the blows already under way will kill.
2. Otherwise an armed enemy within ``guard`` of one of our buildings is attacked.
3. Behind a wall (no enemy reachable): workers step out of the enemy ranged units' reach;
   ranged units take the cell of our ground from which they hit an enemy without being in
   reach of an enemy ranged unit (else the nearest to the enemy out of reach).
4. Otherwise, once the army counts ``wave`` units (and until it falls below ``regroup``;
   behind a wall combat units never wait), every army unit attacks: the closest armed enemy
   within ``chase``, else the closest enemy.
5. Otherwise it waits at a post: a free cell within 2 of our base, nearest the enemy first,
   none next to a pile nor in reach of an enemy ranged unit.

Idle units without an action wait one cycle (not ten), so a unit next to an arriving enemy
strikes the cycle it arrives. ``steady`` (on by default): behind a wall a ranged unit one step
from an enemy ranged unit's reach stands still, so the shooter has to walk into ours first.
``hold`` (keep a unit still when a melee enemy is stepping next to it) and ``homebound``
(workers stay home behind a wall) are off by default. The bot makes no random choice and reads
the clock nowhere; it is asked every cycle.
"""

from __future__ import annotations

from collections import deque

from agents.abstraction import AbstractionLayerAI, Attack, Build, Frame, Harvest, MoveTo
from beclone.engine.actions import ATTACK, DX, DY, MOVE, NONE, UnitAction
from beclone.engine.state import Unit
from beclone.engine.units import UnitType
from beclone.engine.view import View
from beclone.policy import PolicyError

WAIT1 = UnitAction(NONE, 1)


def _dist(a: Unit, b: Unit) -> int:
    return abs(a.x - b.x) + abs(a.y - b.y)


def _closest(u: Unit, candidates: list[Unit]) -> tuple[Unit | None, int]:
    """The candidate at the smallest Manhattan distance (ties to the first) and that distance."""
    best, best_d = None, 1 << 30
    for o in candidates:
        d = abs(o.x - u.x) + abs(o.y - u.y)
        if d < best_d:
            best, best_d = o, d
    return best, best_d


class CompetitionExpert(AbstractionLayerAI):
    """A worker war on open small maps, ranged units across a wall of resources (see the module doc)."""

    name = "CompetitionExpert"
    acts_only_when_idle = False
    idle_action = WAIT1

    def __init__(
        self,
        seed: int | None = None,
        pathfinding: str = "astar",
        harvesters: int | None = None,
        wave: int = 3,
        regroup: int = 1,
        guard: int = 4,
        chase: int = 6,
        max_workers: int = 30,
        barracks: int | None = None,
        troop: str = "Ranged",
        tech_at: int = 4,
        spare: int = 2,
        alarm: int = 2,
        hold: bool = False,
        rich: int = 7,
        homebound: bool = False,
        steady: bool = True,
        wall_workers: int = 3,
        wall_workers_early: int = 2,
        bold: int = 11,
        save: int | None = 1,
        counter: bool = False,
        spare_war: int | None = 0,
        wall_room: int = 4,
    ):
        super().__init__(seed, pathfinding)
        for field, value in (
            ("harvesters", 0 if harvesters is None else harvesters),
            ("wave", wave),
            ("regroup", regroup),
            ("guard", guard),
            ("chase", chase),
            ("max_workers", max_workers),
            ("barracks", 0 if barracks is None else barracks),
            ("wall_workers", wall_workers),
            ("wall_workers_early", wall_workers_early),
            ("tech_at", tech_at),
            ("spare", spare),
            ("alarm", alarm),
            ("rich", rich),
            ("bold", bold),
            ("save", 0 if save is None else save),
            ("spare_war", 0 if spare_war is None else spare_war),
            ("wall_room", wall_room),
        ):
            if isinstance(value, bool) or not isinstance(value, int) or value < 0:
                raise PolicyError(f"CompetitionExpert: argument {field} is {value!r}, expected an integer >= 0")
        self.harvesters = harvesters
        self.wave = wave
        self.regroup = regroup
        self.guard = guard
        self.chase = chase
        self.max_workers = max_workers
        self.barracks = barracks
        self.tech_at = tech_at
        self.spare = spare
        self.alarm = alarm
        self.hold = bool(hold)
        self.rich = rich
        self.homebound = bool(homebound)
        self.steady = bool(steady)
        self.wall_workers = wall_workers
        self.wall_workers_early = wall_workers_early
        self.bold = bold
        self.save = save
        self.counter = bool(counter)
        self.spare_war = spare_war
        self.wall_room = wall_room
        if troop not in ("Light", "Heavy", "Ranged"):
            raise PolicyError(f"CompetitionExpert: argument troop is {troop!r}, expected Light, Heavy or Ranged")
        self.troop = troop
        self.attacking = False
        self.walled = False
        self.gatherers: set[int] = set()

    # ------------------------------------------------------------ set-up
    def reset(self, player: int, view: View) -> None:
        super().reset(player, view)
        utt = view.utt
        self.worker_type: UnitType = utt["Worker"]
        self.base_type: UnitType = utt["Base"]
        self.barracks_type: UnitType = utt["Barracks"]
        self.ranged_type: UnitType = utt["Ranged"]
        self.heavy_type: UnitType = utt["Heavy"]
        self.troop_type: UnitType = utt[self.troop]
        self.attacking = False
        self.gatherers = set()
        self._room = 2
        self.walled = not self._reachable(view)
        nbases = sum(1 for u in view.units if u.player == player and u.type is self.base_type)
        self._nbarracks = self.barracks if self.barracks is not None else (0 if nbases >= 3 else 1)
        if self.walled:
            self._nbarracks = max(self._nbarracks, 1)
            self._room = self.wall_room
        self._per_base = self.harvesters if self.harvesters is not None else (2 if nbases <= 1 else 1)

    def _reachable(self, view: View) -> bool:
        """Whether a flood fill from our units over free ground (resources block) reaches an enemy unit."""
        w, h = view.width, view.height
        blocked = bytearray(w * h)
        for y in range(h):
            for x in range(w):
                if view.is_wall(x, y):
                    blocked[x + y * w] = 1
        enemy_cells = set()
        starts = []
        for u in view.units:
            if u.player < 0:
                blocked[u.x + u.y * w] = 1
            elif u.player == self.player:
                starts.append(u.x + u.y * w)
            else:
                enemy_cells.add(u.x + u.y * w)
        if not starts or not enemy_cells:
            return True
        seen = set(starts)
        todo = deque(starts)
        while todo:
            c = todo.popleft()
            x, y = c % w, c // w
            for nx, ny in ((x, y - 1), (x + 1, y), (x, y + 1), (x - 1, y)):
                if 0 <= nx < w and 0 <= ny < h:
                    n = nx + ny * w
                    if n in enemy_cells:
                        return True
                    if n not in seen and not blocked[n]:
                        seen.add(n)
                        todo.append(n)
        return False

    # ------------------------------------------------------------ the cycle
    def decide(self, fr: Frame) -> None:
        me = self.player
        view = fr.view
        own, enemies = fr.own, fr.enemies
        self._enemies = enemies
        self._armed = [e for e in enemies if e.type.can_attack]
        self._resources = fr.resources
        bases = [u for u in own if u.type is self.base_type]
        self._stockpiles = [u for u in own if u.type.is_stockpile]
        self._buildings = [u for u in own if not u.type.can_move]
        barracks = [u for u in own if u.type is self.barracks_type]
        workers = [u for u in own if u.type is self.worker_type]
        fighters = [u for u in own if u.type.can_attack and not u.type.can_harvest]
        money = fr.money[me]
        idle = fr.idle

        self._region = self._flood(fr) if self.walled else None
        self._cut = self._region is not None and not any(self._touches(fr, e.x, e.y) for e in enemies)

        # cells melee enemies are stepping into (a unit next to one must not start a long action)
        self._arriving: set[tuple[int, int]] = set()
        for e in self._armed:
            pa = view.action_of(e)
            if pa is not None and pa[0].type == MOVE and e.type.attack_range <= 1:
                d = pa[0].parameter
                self._arriving.add((e.x + DX[d], e.y + DY[d]))

        # cells enemy ranged units reach
        self._shot: set[tuple[int, int]] = set()
        self._shot_soon: set[tuple[int, int]] = set()  # one step of the shooter later
        for e in self._armed:
            r = e.type.attack_range
            if r > 1:
                r1 = r + 1
                for dy in range(-r1, r1 + 1):
                    for dx in range(-r1, r1 + 1):
                        d2 = dx * dx + dy * dy
                        if d2 <= r * r:
                            self._shot.add((e.x + dx, e.y + dy))
                        if d2 <= r1 * r1:
                            self._shot_soon.add((e.x + dx, e.y + dy))

        # damage already on its way to each enemy (blows under way)
        self._incoming: dict[int, int] = {}
        for u in own:
            pa = view.action_of(u)
            if pa is not None and pa[0].type == ATTACK:
                t = view.unit_at(pa[0].x, pa[0].y)
                if t is not None and t.player >= 0 and t.player != me:
                    self._incoming[t.id] = self._incoming.get(t.id, 0) + u.type.min_damage

        # who gathers: per base the workers closest to it, kept between cycles while alive
        per_base = self._per_base + (1 if self.walled else 0)
        alive = {u.id for u in workers}
        self.gatherers &= alive
        if not self._resources:
            self.gatherers = set()
        else:
            for b in bases:
                mine = [u for u in workers if u.id in self.gatherers and _closest(u, bases)[0] is b]
                free = sorted((u for u in workers if u.id not in self.gatherers), key=lambda u: _dist(u, b))
                while len(mine) < per_base and free:
                    u = free.pop(0)
                    self.gatherers.add(u.id)
                    mine.append(u)
        builders = [u for u in workers if u.id in self.gatherers]
        defenders = [u for u in workers if u.id not in self.gatherers]

        # build: a base if we have none, else barracks
        danger = any(_dist(e, b) <= self.alarm + 1 for e in self._armed for b in self._buildings)
        workers_only = all(e.type.can_harvest or e.type.is_stockpile for e in enemies)
        spare = self.spare_war if self.spare_war is not None and workers_only else self.spare
        if self.bold and money >= self.bold and not any(not e.type.can_harvest for e in self._armed):
            danger = False  # a worker war: build anyway
        reserve = 0
        building = []
        for u in workers:
            o = self.orders.get(u.id)
            if type(o) is Build:
                if abs(u.x - o.x) + abs(u.y - o.y) > 1 and fr.step(u, o.x, o.y, 1) < 0:
                    self.orders.pop(u.id)  # the site cannot be reached: choose again
                else:
                    building.append(u)
        if not bases and workers and money >= self.base_type.cost:
            builder = workers[0]
            self.build_if_not_already_building(fr, builder, self.base_type, [])
            reserve = self.base_type.cost
            building = [builder]
        elif (
            bases
            and (len(barracks) < self._nbarracks or (self.rich and money >= self.rich and len(barracks) < len(bases)))
            and workers
            and len(workers) >= (min(self.tech_at, self.wall_workers_early) if self.walled else self.tech_at)
            and not danger
        ):
            if building:
                reserve = self.barracks_type.cost
            elif money >= self.barracks_type.cost + (0 if self.walled else spare):
                if self.walled and self._room == 0:
                    builder = min(builders or defenders, key=lambda u: _dist(u, bases[0]))
                    self._build_barracks_old(fr, builder, bases[0])
                else:
                    builder = self._build_barracks(fr, builders or defenders, bases)
                if builder is not None:
                    building = [builder]
                    reserve = self.barracks_type.cost
        building_ids = {u.id for u in building}

        # production
        troop = self.ranged_type if self.walled else self.troop_type
        if self.counter and not self.walled and any(e.type.name == "Light" for e in enemies):
            troop = self.heavy_type  # ranged units die to one light's blow; a heavy kills it with one
        keep = 1 if len(workers) < 2 and self._resources else 0  # never spend the last worker's price
        for b in barracks:
            if b.id in idle and money - reserve - keep >= troop.cost and self._exit(fr, b):
                self.train(b, troop)
                money -= troop.cost
        nworkers = len(workers)
        cap = (self.wall_workers if barracks else self.wall_workers_early) if self.walled else self.max_workers
        # once barracks stand, workers beyond the harvesters (and ``save`` more) wait for the troops' money
        saving = 0
        if self.save is not None and not self.walled and barracks:
            if nworkers >= len(bases) * self._per_base + self.save:
                saving = troop.cost * sum(1 for b in barracks if b.id in idle)
        for b in bases:
            if b.id in idle and money - reserve - saving >= self.worker_type.cost and nworkers < cap:
                self.train(b, self.worker_type)
                money -= self.worker_type.cost
                nworkers += 1

        # gatherers
        self._dug: set[int] = set()
        self._keep_clear: set[tuple[int, int]] = set()
        raiders = [e for e in self._armed if any(_dist(e, b) <= self.alarm for b in self._buildings)]
        for u in builders:
            if u.id in building_ids:
                continue
            threat = self._threat_next_to(u)
            if threat is None and raiders:
                near, d = _closest(u, raiders)
                if d <= self.alarm + 1:
                    threat = near
            if threat is not None:
                self.attack(u, threat)
            elif u.id in idle and self._hold(u):
                self.orders.pop(u.id, None)
            elif not self._harvest_or_return(fr, u):
                defenders.append(u)

        # the army
        army = [u for u in defenders if u.id not in building_ids] + fighters
        if len(army) >= max(self.wave, 1):
            self.attacking = True
        elif len(army) < self.regroup:
            self.attacking = False
        spots = self._posts(fr, bases)
        for u in army:
            post = spots.pop(0) if spots and u.type.can_harvest else None
            self._fight(fr, u, post, self.attacking or (self.walled and not u.type.can_harvest))

    # ------------------------------------------------------------ pieces
    def _hold(self, u: Unit) -> bool:
        """Whether a melee enemy is stepping next to the unit: it should stay ready to strike, not walk or dig."""
        if not self.hold:
            return False
        arriving = self._arriving
        if not arriving:
            return False
        x, y = u.x, u.y
        return (x, y - 1) in arriving or (x + 1, y) in arriving or (x, y + 1) in arriving or (x - 1, y) in arriving

    def _flood(self, fr: Frame) -> bytearray:
        """Cells our units can walk to: free ground (mobile units do not block), from every own unit."""
        w, h = fr.width, fr.height
        view = fr.view
        block = bytearray(w * h)
        for y in range(h):
            for x in range(w):
                if view.is_wall(x, y):
                    block[x + y * w] = 1
        for u in fr.units:
            if not u.type.can_move:
                block[u.x + u.y * w] = 1
        seen = bytearray(w * h)
        todo = deque()
        for u in fr.own:
            for x, y in ((u.x, u.y), (u.x, u.y - 1), (u.x + 1, u.y), (u.x, u.y + 1), (u.x - 1, u.y)):
                if 0 <= x < w and 0 <= y < h and not block[x + y * w] and not seen[x + y * w]:
                    seen[x + y * w] = 1
                    todo.append((x, y))
        while todo:
            x, y = todo.popleft()
            for nx, ny in ((x, y - 1), (x + 1, y), (x, y + 1), (x - 1, y)):
                if 0 <= nx < w and 0 <= ny < h:
                    n = nx + ny * w
                    if not block[n] and not seen[n]:
                        seen[n] = 1
                        todo.append((nx, ny))
        return seen

    def _cover(self, fr: Frame, u: Unit) -> tuple[int, int] | None:
        """The nearest free cell out of reach of the enemy's ranged units, or None."""
        best, best_d = None, None
        for y in range(fr.height):
            for x in range(fr.width):
                if (x, y) in self._shot or not fr.free(x, y):
                    continue
                d = abs(x - u.x) + abs(y - u.y)
                if best_d is None or d < best_d:
                    best, best_d = (x, y), d
        return best

    def _exposed(self, fr: Frame, r: Unit) -> bool:
        """Whether every cell of our region next to the pile is within reach of an enemy ranged unit."""
        w, reg, shot = fr.width, self._region, self._shot_soon
        for x, y in ((r.x, r.y - 1), (r.x + 1, r.y), (r.x, r.y + 1), (r.x - 1, r.y)):
            if 0 <= x < w and 0 <= y < fr.height and reg[x + y * w] and (x, y) not in shot:
                return False
        return True

    def _touches(self, fr: Frame, x: int, y: int) -> bool:
        """Whether the cell is in our region or next to it."""
        w, reg = fr.width, self._region
        for nx, ny in ((x, y), (x, y - 1), (x + 1, y), (x, y + 1), (x - 1, y)):
            if 0 <= nx < w and 0 <= ny < fr.height and reg[nx + ny * w]:
                return True
        return False

    def _best_reach(self, fr: Frame, u: Unit) -> tuple[int, int] | None:
        """The cell of our region from which the unit gets closest to an enemy (straight line), nearest first."""
        w, reg = fr.width, self._region
        r2 = u.type.attack_range * u.type.attack_range
        best, best_s = None, None
        for c in range(len(reg)):
            if not reg[c]:
                continue
            x, y = c % w, c // w
            if (x, y) in self._keep_clear:
                continue
            d2 = min((e.x - x) ** 2 + (e.y - y) ** 2 for e in self._enemies)
            hits = d2 <= r2
            s = ((x, y) in self._shot and not hits, (x, y) in self._shot, not hits, d2, abs(x - u.x) + abs(y - u.y))
            if best_s is None or s < best_s:
                best, best_s = (x, y), s
        return best

    def _threat_next_to(self, u: Unit) -> Unit | None:
        for e in self._armed:
            dx, dy = e.x - u.x, e.y - u.y
            r = u.type.attack_range
            if dx * dx + dy * dy <= r * r and self._incoming.get(e.id, 0) < e.hp:
                return e
        return None

    def _harvest_or_return(self, fr: Frame, u: Unit) -> bool:
        base, _ = _closest(u, self._stockpiles)
        if base is None:
            return False
        o = self.orders.get(u.id)
        if u.resources > 0:
            if not isinstance(o, Harvest) or o.base is not base:
                self.harvest(u, None, base)
            return True
        if self._cut:
            piles = [r for r in self._resources if self._touches(fr, r.x, r.y) and r.id not in self._dug]
            if not piles:
                piles = [r for r in self._resources if self._touches(fr, r.x, r.y)]
            if self._shot:
                piles = [r for r in piles if not self._exposed(fr, r)]
            res = min(piles, key=lambda r: (_dist(r, u), min(_dist(r, e) for e in self._enemies)), default=None)
            if res is not None:
                self._dug.add(res.id)
                for dx, dy in ((0, -1), (1, 0), (0, 1), (-1, 0)):
                    self._keep_clear.add((res.x + dx, res.y + dy))
        else:
            res, _ = _closest(u, self._resources)
        if res is None:
            return False
        if not isinstance(o, Harvest) or o.target is not res or o.base is not base:
            self.harvest(u, res, base)
        return True

    def _build_barracks(self, fr: Frame, workers: list[Unit], bases: list[Unit]) -> Unit | None:
        """Send the best worker to build a barracks near a base; the builder, or None when no site can be reached.

        Sites: free cells within 2 of a base with at least two free neighbours (room to train and
        to walk round), off the harvest paths first, then farthest from the enemy's buildings; per
        site the nearest worker that stands next to it or has a path to it.
        """
        foes = [e for e in self._enemies if not e.type.can_move] or self._enemies
        w, h = fr.width, fr.height
        sites = set()
        for b in bases:
            for dy in range(-2, 3):
                for dx in range(-2, 3):
                    x, y = b.x + dx, b.y + dy
                    if 0 <= x < w and 0 <= y < h and abs(dx) + abs(dy) <= 2 and fr.all_free(x, y):
                        sites.add((x, y))
        best, best_s = None, None
        for x, y in sorted(sites, key=lambda c: (c[1], c[0])):
            room = 0
            for nx, ny in ((x, y - 1), (x + 1, y), (x, y + 1), (x - 1, y)):
                if 0 <= nx < w and 0 <= ny < h and not fr.view.is_wall(nx, ny):
                    o = fr.unit_at(nx, ny)
                    if o is None or o.type.can_move:
                        room += 1
            if room < self._room:
                continue
            near_res = min((abs(r.x - x) + abs(r.y - y) for r in self._resources), default=9)
            near_enemy = min((abs(e.x - x) + abs(e.y - y) for e in foes), default=99)
            key = (near_res >= 2, near_enemy)
            if best_s is not None and key < best_s[:2]:
                continue
            for u in sorted(workers, key=lambda u: abs(x - u.x) + abs(y - u.y)):
                d = abs(x - u.x) + abs(y - u.y)
                if best_s is not None and key + (-d,) <= best_s:
                    break
                if d <= 1 or fr.step(u, x, y, 1) >= 0:
                    best, best_s = (u, x, y), key + (-d,)
                    break
        if best is None:
            return None
        u, x, y = best
        self.build(u, self.barracks_type, x, y)
        return u

    def _open(self, fr: Frame, x: int, y: int) -> bool:
        """Whether a unit could ever stand on the cell: in the map, no wall, no building or pile on it."""
        if not (0 <= x < fr.width and 0 <= y < fr.height) or fr.view.is_wall(x, y):
            return False
        o = fr.unit_at(x, y)
        return o is None or o.type.can_move

    def _exit(self, fr: Frame, b: Unit) -> bool:
        """Whether the building has a free neighbour with another way out (a unit trained there is not shut in)."""
        x, y = b.x, b.y
        for nx, ny in ((x, y - 1), (x + 1, y), (x, y + 1), (x - 1, y)):
            if not fr.free(nx, ny):
                continue
            for mx, my in ((nx, ny - 1), (nx + 1, ny), (nx, ny + 1), (nx - 1, ny)):
                if (mx, my) != (x, y) and self._open(fr, mx, my):
                    return True
        return False

    def _build_barracks_old(self, fr: Frame, u: Unit, base: Unit) -> None:
        # the free cell within 2 of the base, off the harvest paths, farthest from the enemy's buildings
        foes = [e for e in self._enemies if not e.type.can_move] or self._enemies
        best, best_s = None, None
        for dy in range(-2, 3):
            for dx in range(-2, 3):
                x, y = base.x + dx, base.y + dy
                if not (0 <= x < fr.width and 0 <= y < fr.height) or (dx == 0 and dy == 0):
                    continue
                if not fr.all_free(x, y):
                    continue
                near_res = min((abs(r.x - x) + abs(r.y - y) for r in self._resources), default=9)
                near_enemy = min((abs(e.x - x) + abs(e.y - y) for e in foes), default=99)
                s = (near_res >= 2, near_enemy, -abs(x - u.x) - abs(y - u.y))
                if best_s is None or s > best_s:
                    best, best_s = (x, y), s
        if best is not None:
            self.build(u, self.barracks_type, best[0], best[1])

    def _posts(self, fr: Frame, bases: list[Unit]) -> list[tuple[int, int]]:
        """Where defenders wait: cells within 2 of our first base, those nearest the enemy first."""
        if not bases or not self._enemies:
            return []
        b = bases[0]
        e, _ = _closest(b, self._enemies)
        cells = []
        for dy in range(-2, 3):
            for dx in range(-2, 3):
                x, y = b.x + dx, b.y + dy
                if abs(dx) + abs(dy) > 2 or (dx == 0 and dy == 0):
                    continue
                if not (0 <= x < fr.width and 0 <= y < fr.height) or fr.view.is_wall(x, y):
                    continue
                occupant = fr.unit_at(x, y)
                if occupant is not None and not occupant.type.can_move:
                    continue
                if any(abs(r.x - x) + abs(r.y - y) <= 1 for r in self._resources) or (x, y) in self._shot:
                    continue
                cells.append((abs(e.x - x) + abs(e.y - y), abs(dx) + abs(dy), y, x))
        cells.sort()
        return [(x, y) for _, _, y, x in cells]

    def _pick_in_range(self, u: Unit) -> Unit | None:
        r2 = u.type.attack_range * u.type.attack_range
        best, best_s = None, None
        for e in self._enemies:
            dx, dy = e.x - u.x, e.y - u.y
            if dx * dx + dy * dy > r2:
                continue
            left = e.hp - self._incoming.get(e.id, 0)
            if left <= 0:
                continue
            er = e.type.attack_range
            threat = e.type.can_attack and dx * dx + dy * dy <= er * er
            s = (threat, e.type.can_attack, left <= u.type.min_damage, -left)
            if best_s is None or s > best_s:
                best, best_s = e, s
        return best

    def _fight(self, fr: Frame, u: Unit, post: tuple[int, int] | None, attacking: bool) -> None:
        if u.id not in fr.idle:
            return
        t = self._pick_in_range(u)
        if t is not None:
            self.orders[u.id] = Attack(u, t)
            self._incoming[t.id] = self._incoming.get(t.id, 0) + u.type.min_damage
            return
        if self._hold(u):
            self.orders.pop(u.id, None)
            return
        if self._shot and u.type.attack_range < 2 and (u.x, u.y) in self._shot and self._cut:
            cover = self._cover(fr, u)
            if cover is not None:
                self.move(u, cover[0], cover[1])
                return
        if self.walled and self.steady and u.type.attack_range > 1 and (u.x, u.y) in self._shot_soon:
            # a step would leave us open to a shot while walking: wait for the shooter to come into reach
            self.orders.pop(u.id, None)
            return
        g = self.guard
        near_home = [e for e in self._armed if any(_dist(e, b) <= g for b in self._buildings)]
        if near_home:
            target, _ = _closest(u, near_home)
            self.attack(u, target)
            return
        if self._cut and u.type.can_harvest and self.homebound:
            self._go(u, post)
            return
        if self._cut:
            self._go(u, self._best_reach(fr, u))
            return
        if attacking:
            target, d = _closest(u, self._armed)
            if target is None or d > self.chase:
                target, _ = _closest(u, self._enemies)
            if target is not None:
                self.attack(u, target)
                return
        self._go(u, post)

    def _go(self, u: Unit, cell: tuple[int, int] | None) -> None:
        """Walk ``u`` to ``cell`` (keeping a walk already under way there), or stand still there or when None."""
        if cell is not None and (u.x, u.y) != cell:
            o = self.orders.get(u.id)
            if not (isinstance(o, MoveTo) and (o.x, o.y) == cell):
                self.move(u, cell[0], cell[1])
            return
        self.orders.pop(u.id, None)
