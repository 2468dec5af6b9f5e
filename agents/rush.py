"""microRTS's rush and defense scripts on the abstraction layer.

Every bot below gives orders each cycle in the same three steps (idle bases,
then idle barracks, then idle combat units, then all workers, busy or not),
and :class:`~agents.abstraction.AbstractionLayerAI` turns the orders into
actions. "Closest" is by Manhattan distance, ties to the first unit in
unit-list order; enemies are all units of the other player, buildings included.

=====================  ===========================================================
 bot                    behaviour
=====================  ===========================================================
 WorkerRush             bases train workers while money allows; one harvester;
                        every other worker and combat unit attacks the closest
                        enemy; builds a base when it has none
 WorkerRushPlusPlus     as WorkerRush, but the harvester stays one while resources
                        exist and joins the attack only when no resource is left,
                        money is 0 and no other worker is free
 WorkerDefense          as WorkerRush, but units attack only an enemy closer than
                        H/2 or while they are closer than H/2 to their base
                        (H = map height, integer division), else they wait
 LightRush              one worker at a time from the base, a barracks, light
                        units whenever money allows; all free workers harvest
                        (return when carrying; attack when nothing to harvest);
                        combat units attack the closest enemy
 HeavyRush, RangedRush  LightRush with heavy or ranged units
 LightDefense           LightRush's economy; every free worker harvests; combat
 (Heavy-, Ranged-)      units follow WorkerDefense's H/2 rule
=====================  ===========================================================

For the defense rule, the distance to one's base is to the *last* own Base in
unit-list order (0 when there is none, so the unit always engages).
"""

from __future__ import annotations

from agents.abstraction import AbstractionLayerAI, Frame, Harvest
from beclone.engine.state import Unit
from beclone.engine.units import UnitType
from beclone.engine.view import View


def _closest(u: Unit, candidates: list[Unit]) -> tuple[Unit | None, int]:
    """The candidate at the smallest Manhattan distance and that distance; ties to the first; (None, 0) if none."""
    if not candidates:
        return None, 0
    x, y = u.x, u.y
    best, best_d = None, 1 << 62
    for o in candidates:
        dx = o.x - x
        dy = o.y - y
        d = (dx if dx >= 0 else -dx) + (dy if dy >= 0 else -dy)
        if d < best_d:
            best, best_d = o, d
    return best, best_d


class _Script(AbstractionLayerAI):
    """Shared pieces: type lookups, unit lists of the frame, and the common behaviours."""

    troop = "Light"  # what barracks train (LightRush family)

    def reset(self, player: int, view: View) -> None:
        super().reset(player, view)
        utt = view.utt
        self.worker_type: UnitType = utt["Worker"]
        self.base_type: UnitType = utt["Base"]
        self.barracks_type: UnitType = utt["Barracks"]
        self.troop_type: UnitType = utt[self.troop]

    def _lists(self, fr: Frame) -> None:
        """The frame's unit lists this script needs, in unit-list order, and own counts (one pass)."""
        base_type, worker_type, barracks_type = self.base_type, self.worker_type, self.barracks_type
        self._enemies = fr.enemies
        self._resources = fr.resources
        self._stockpiles = stockpiles = []
        self._bases = bases = []
        self._harvesters = harvesters = []  # own units that can harvest
        nworkers = 0
        has_barracks = False
        for o in fr.own:
            t = o.type
            if t.is_stockpile:
                stockpiles.append(o)
            if t is base_type:
                bases.append(o)
            if t.can_harvest:
                harvesters.append(o)
            if t is worker_type:
                nworkers += 1
            elif t is barracks_type:
                has_barracks = True
        self._nworkers = nworkers
        self._has_barracks = has_barracks

    def _rush(self, u: Unit) -> None:
        """Attack the closest enemy (no order when there is none)."""
        target, _ = _closest(u, self._enemies)
        if target is not None:
            self.attack(u, target)

    def _defend(self, fr: Frame, u: Unit) -> None:
        """Attack the closest enemy if it is within H/2 or the unit is within H/2 of its base."""
        target, d = _closest(u, self._enemies)
        home = 0
        if self._bases:
            b = self._bases[-1]
            home = abs(b.x - u.x) + abs(b.y - u.y)
        half = fr.height // 2
        if target is not None and (d < half or home < half):
            self.attack(u, target)
        else:
            self.attack(u, None)

    def _harvest_or_return(self, u: Unit) -> bool:
        """Return when carrying, else harvest the closest resource; False when neither is possible."""
        res, _ = _closest(u, self._resources)
        base, _ = _closest(u, self._stockpiles)
        o = self.orders.get(u.id)
        if u.resources > 0:
            if base is None:
                return False
            if not isinstance(o, Harvest) or o.base is not base:
                self.harvest(u, None, base)
            return True
        if res is None or base is None:
            return False
        if not isinstance(o, Harvest) or o.target is not res or o.base is not base:
            self.harvest(u, res, base)
        return True

    def _harvest(self, u: Unit) -> bool:
        """Harvest the closest resource into the closest base (no special case for carrying)."""
        res, _ = _closest(u, self._resources)
        base, _ = _closest(u, self._stockpiles)
        if res is None or base is None:
            return False
        o = self.orders.get(u.id)
        if not isinstance(o, Harvest) or o.target is not res or o.base is not base:
            self.harvest(u, res, base)
        return True

    def _own_idle(self, fr: Frame) -> list[Unit]:
        idle = fr.idle
        return [u for u in fr.own if u.id in idle] if idle else []


class _WorkerScript(_Script):
    """WorkerRush and its variants: bases train workers, workers do everything."""

    def combat(self, fr: Frame, u: Unit) -> None:
        self._rush(u)

    def decide(self, fr: Frame) -> None:
        self._lists(fr)
        money = fr.money[self.player]
        idle = self._own_idle(fr)
        for u in idle:
            if u.type is self.base_type and money >= self.worker_type.cost:
                self.train(u, self.worker_type)
        for u in idle:
            if u.type.can_attack and not u.type.can_harvest:
                self.combat(fr, u)
        workers = self._harvesters
        if workers:
            self.workers(fr, workers, money)

    def _build_base_first(self, fr: Frame, free: list[Unit], money: int) -> None:
        if not self._bases and free and money >= self.base_type.cost:
            u = free.pop(0)
            self.build_if_not_already_building(fr, u, self.base_type, [])

    def workers(self, fr: Frame, workers: list[Unit], money: int) -> None:
        free = list(workers)
        self._build_base_first(fr, free, money)
        if free:
            harvester = free.pop(0)
            if not self._harvest_or_return(harvester):
                free.append(harvester)
        for u in free:
            self.combat(fr, u)


class WorkerRush(_WorkerScript):
    """microRTS's WorkerRush: one harvester, nonstop workers, everyone else rushes the closest enemy."""

    name = "WorkerRush"


class WorkerDefense(_WorkerScript):
    """microRTS's WorkerDefense: WorkerRush's economy with a defense line at H/2."""

    name = "WorkerDefense"

    def combat(self, fr: Frame, u: Unit) -> None:
        self._defend(fr, u)

    def workers(self, fr: Frame, workers: list[Unit], money: int) -> None:
        free = list(workers)
        self._build_base_first(fr, free, money)
        if free:
            self._harvest(free.pop(0))
        for u in free:
            self.combat(fr, u)


class WorkerRushPlusPlus(_WorkerScript):
    """microRTS's WorkerRushPlusPlus: the harvester is freed only when resources, money and free workers run out.

    Once freed, base building and harvesting stay off for the rest of the game
    (reset between games).
    """

    name = "WorkerRushPlusPlus"

    def reset(self, player: int, view: View) -> None:
        super().reset(player, view)
        self.economy = True

    def combat(self, fr: Frame, u: Unit) -> None:
        target, _ = _closest(u, self._enemies)
        self.attack(u, target)

    def workers(self, fr: Frame, workers: list[Unit], money: int) -> None:
        free = list(workers)
        if self.economy:
            self._build_base_first(fr, free, money)
        harvester = free.pop(0) if free and self.economy else None
        if harvester is not None:
            res, _ = _closest(harvester, self._resources)
            base, _ = _closest(harvester, self._stockpiles)
            if res is not None and base is not None:
                self._harvest(harvester)
            elif res is None and money == 0 and not free:
                free.append(harvester)
                self.economy = False
        for u in free:
            self.combat(fr, u)


class _BarracksScript(_Script):
    """LightRush and its variants: a barracks trains ``troop`` units, one worker at a time from the base."""

    defensive = False

    def combat(self, fr: Frame, u: Unit) -> None:
        if self.defensive:
            self._defend(fr, u)
        else:
            self._rush(u)

    def decide(self, fr: Frame) -> None:
        self._lists(fr)
        money = fr.money[self.player]
        idle = self._own_idle(fr)
        if idle:
            worker_type = self.worker_type
            nworkers = self._nworkers
            for u in idle:
                if u.type is self.base_type and nworkers < 1 and money >= worker_type.cost:
                    self.train(u, worker_type)
            for u in idle:
                if u.type is self.barracks_type and money >= self.troop_type.cost:
                    self.train(u, self.troop_type)
            for u in idle:
                if u.type.can_attack and not u.type.can_harvest:
                    self.combat(fr, u)
        workers = self._harvesters
        if workers:
            self.workers(fr, workers, money)

    def workers(self, fr: Frame, workers: list[Unit], money: int) -> None:
        free = list(workers)
        has_barracks = self._has_barracks
        reserved: list[int] = []
        used = 0
        if not self._bases and free and money >= self.base_type.cost + used:
            u = free.pop(0)
            self.build_if_not_already_building(fr, u, self.base_type, reserved)
            used += self.base_type.cost
        if not has_barracks and money >= self.barracks_type.cost + used and free:
            u = free.pop(0)
            self.build_if_not_already_building(fr, u, self.barracks_type, reserved)
            used += self.barracks_type.cost
        if self.defensive:
            for u in free:
                self._harvest(u)
            return
        still_free = [u for u in free if not self._harvest_or_return(u)]
        for u in still_free:
            self._rush(u)


class LightRush(_BarracksScript):
    """microRTS's LightRush."""

    name = "LightRush"
    troop = "Light"


class HeavyRush(_BarracksScript):
    """microRTS's HeavyRush."""

    name = "HeavyRush"
    troop = "Heavy"


class RangedRush(_BarracksScript):
    """microRTS's RangedRush."""

    name = "RangedRush"
    troop = "Ranged"


class LightDefense(_BarracksScript):
    """microRTS's LightDefense."""

    name = "LightDefense"
    troop = "Light"
    defensive = True


class HeavyDefense(_BarracksScript):
    """microRTS's HeavyDefense."""

    name = "HeavyDefense"
    troop = "Heavy"
    defensive = True


class RangedDefense(_BarracksScript):
    """microRTS's RangedDefense."""

    name = "RangedDefense"
    troop = "Ranged"
    defensive = True
