"""Policies that misbehave, for the server tests (loaded as tests.socket.bots:Class)."""

from __future__ import annotations

from beclone.engine.actions import move, produce, wait
from beclone.policy import Policy


class CrashAt3(Policy):
    """Plays nothing, then raises at t=3."""

    def act(self, view):
        if view.time >= 3:
            raise RuntimeError("boom")
        return []


class Garbage(Policy):
    """Returns something that is not a list of (unit_id, UnitAction) pairs."""

    def act(self, view):
        return [("not a unit", "move(left)")]


class Trespasser(Policy):
    """Orders the enemy's units, a unit that does not exist and an unknown type, besides its own units."""

    def act(self, view):
        out = [(u.id, wait(7)) for u in view.my_units() if view.is_idle(u)]
        out += [(u.id, move(0)) for u in view.enemy_units()]
        out += [(12345, move(1))]
        out += [(u.id, produce(0, "Dragon")) for u in view.my_units()[:1]]
        return out


class Counter(Policy):
    """Counts its own resets and decisions (to tell instances apart)."""

    def __init__(self):
        super().__init__()
        self.resets = 0
        self.decisions = 0

    def reset(self, player, view):
        super().reset(player, view)
        self.resets += 1

    def act(self, view):
        self.decisions += 1
        return [(u.id, wait(self.resets * 100 + self.decisions)) for u in view.my_units() if view.is_idle(u)]
