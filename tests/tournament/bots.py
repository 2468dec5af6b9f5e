"""Misbehaving and slow policies for the tournament tests (loaded by file path: path/bots.py:Class)."""

from __future__ import annotations

import os
import time

from beclone.engine.actions import NONE, UnitAction
from beclone.policy import Policy


class Raiser(Policy):
    """Raises on its first decision."""

    def act(self, view):
        raise RuntimeError("boom")


class Quitter(Policy):
    """Calls sys.exit() in the middle of a game (in the tournament's own process with --workers 0)."""

    def act(self, view):
        if view.time >= 3:
            raise SystemExit(3)
        return []


class Sleeper(Policy):
    """Takes longer than any small per-cycle budget."""

    def act(self, view):
        time.sleep(0.15)
        return []


class Garbage(Policy):
    """Returns something that is not a list of (unit_id, UnitAction) pairs."""

    def act(self, view):
        return [("not a unit", "move(left)")]


class Hanger(Policy):
    """Never returns from act()."""

    def act(self, view):
        time.sleep(10_000)
        return []


class Stubborn(Policy):
    """Never returns, and swallows the in-process interruption: only killing the process stops it."""

    def act(self, view):
        while True:
            try:
                time.sleep(10_000)
            except BaseException:
                pass


class Exiter(Policy):
    """Kills its own process in the middle of a game."""

    def act(self, view):
        if view.time >= 5:
            os._exit(3)
        return []


class Napper(Policy):
    """Waits, slowly: a game against it takes a measurable time."""

    def act(self, view):
        time.sleep(0.01)
        me = view.player
        return [(u.id, UnitAction(NONE, 1)) for u in view.units if u.player == me and view.is_idle(u)]
