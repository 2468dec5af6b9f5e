"""WorkerSwarm: a worker script that out-harvests the rushes, holds its base, then attacks in waves.

The bases train workers whenever money allows. The first ``harvesters`` workers
gather (return when carrying). Every other worker is in the army:

- an enemy within ``guard`` (Manhattan) of one of our stockpiles is attacked
  first, by every army worker (the closest such enemy to each);
- otherwise, once the army counts ``wave`` workers, the whole army attacks the
  closest enemy, and keeps attacking until it falls below ``regroup`` workers;
- otherwise army workers wait where they are.

With the defaults it beats every bot of the 8x8 league's scripted pool (Idle,
Random, WorkerRush, WorkerDefense, LightRush) on ``basesWorkers8x8`` from both
seats, which makes it the expert of ``tournaments/league-8x8.toml``.
"""

from __future__ import annotations

from agents.abstraction import Frame
from agents.rush import _closest, _WorkerScript
from beclone.engine.state import Unit
from beclone.engine.view import View
from beclone.policy import PolicyError


class WorkerSwarm(_WorkerScript):
    """Two harvesters, a base guard, and worker waves of ``wave`` units."""

    name = "WorkerSwarm"

    def __init__(
        self,
        seed: int | None = None,
        pathfinding: str = "astar",
        harvesters: int = 1,
        wave: int = 3,
        regroup: int = 0,
        guard: int = 6,
        returns: bool = True,
    ):
        super().__init__(seed, pathfinding)
        for field, value in (("harvesters", harvesters), ("wave", wave), ("regroup", regroup), ("guard", guard)):
            if not isinstance(value, int) or value < 0:
                raise PolicyError(f"WorkerSwarm: argument {field} is {value!r}, expected an integer >= 0")
        self.harvesters = harvesters
        self.wave = wave
        self.regroup = regroup
        self.guard = guard
        self.returns = bool(returns)
        self.attacking = False

    def reset(self, player: int, view: View) -> None:
        super().reset(player, view)
        self.attacking = False

    def combat(self, fr: Frame, u: Unit) -> None:
        self._army_order(u)

    def _army_order(self, u: Unit) -> None:
        near = self._near_home
        if near:
            target, _ = _closest(u, near)
            self.attack(u, target)
        elif self.attacking:
            self._rush(u)
        else:
            self.attack(u, None)

    def workers(self, fr: Frame, workers: list[Unit], money: int) -> None:
        free = list(workers)
        self._build_base_first(fr, free, money)
        gatherers, army = free[: self.harvesters], free[self.harvesters :]
        for u in gatherers:
            if not (self._harvest_or_return(u) if self.returns else self._harvest(u)):
                army.append(u)
        fighters = army + [u for u in fr.own if u.type.can_attack and not u.type.can_harvest]
        if len(fighters) >= max(self.wave, 1):
            self.attacking = True
        elif len(fighters) < self.regroup:
            self.attacking = False
        for u in army:
            self._army_order(u)

    def decide(self, fr: Frame) -> None:
        self._lists(fr)
        g = self.guard
        homes = self._stockpiles
        self._near_home = [e for e in self._enemies if any(abs(e.x - b.x) + abs(e.y - b.y) <= g for b in homes)]
        super().decide(fr)
