"""microRTS's random players, drawing from the policy's own seeded generator.

Both act only for idle own units, in unit-list order, choosing among the
unit's legal actions (microRTS's ``getUnitActions`` list, with ``wait(10)``),
and keep the chosen actions consistent with every reservation: those of all
pending actions of both players plus the ones chosen earlier in the same call.

===============  ==========================================================
 bot              choice per idle unit
===============  ==========================================================
 Random           draw uniformly *without replacement* until an action fits
                  the reservations (``wait`` always fits); microRTS's
                  RandomAI / ``PlayerActionGenerator.getRandom``
 RandomBiased     one weighted draw: attack, harvest, return weigh 5; move,
                  produce, wait weigh 1; if the drawn action does not fit,
                  ``wait(10)``; microRTS's RandomBiasedAI
===============  ==========================================================

The reference creates unseeded generators, so its games cannot be replayed;
here every draw comes from ``self.rng``, which :class:`~beclone.policy.Policy`
re-seeds in ``reset`` from the ``seed`` argument or the game's per-player seed,
so the same game seed gives the same game. With no idle unit they return
nothing and draw nothing, so skipping such cycles is exact.
"""

from __future__ import annotations

from beclone.engine.actions import ATTACK, DX, DY, HARVEST, MOVE, NONE, PRODUCE, RETURN, UnitAction
from beclone.engine.state import Unit
from beclone.engine.view import View
from beclone.policy import Policy

BIASED_WEIGHT = 5.0
REGULAR_WEIGHT = 1.0
_BIASED_TYPES = (ATTACK, HARVEST, RETURN)


class _Reservations:
    """Cells and per-player money reserved by pending actions plus this call's choices (microRTS's ResourceUsage)."""

    __slots__ = ("cells", "money_used", "money", "width", "utt")

    def __init__(self, view: View):
        self.cells = view.reserved_cells()
        self.money = view.resources
        self.money_used = [view.reserved_money(p) for p in range(len(self.money))]
        self.width = view.width
        self.utt = view.utt

    def usage(self, u: Unit, a: UnitAction) -> tuple[int, int]:
        t = a.type
        if t == MOVE or t == PRODUCE:
            d = a.parameter
            cell = u._x + DX[d] + (u._y + DY[d]) * self.width
            return cell, self.utt[a.unit_type].cost if t == PRODUCE else 0
        return -1, 0

    def fits(self, u: Unit, a: UnitAction) -> bool:
        """Whether the action's reservation is consistent with everything reserved so far."""
        cell, cost = self.usage(u, a)
        if cell >= 0 and cell in self.cells:
            return False
        p = u._player
        return not (cost and self.money_used[p] + cost > self.money[p])

    def take(self, u: Unit, a: UnitAction) -> None:
        cell, cost = self.usage(u, a)
        if cell >= 0:
            self.cells.add(cell)
        self.money_used[u._player] += cost


class _RandomPlayer(Policy):
    """Each idle own unit, in unit-list order, gets one legal action drawn by :meth:`choose`."""

    acts_only_when_idle = True

    def act(self, view: View) -> list[tuple[int, UnitAction]]:
        me = view.player
        idle = [u for u in view.units if u._player == me and view.is_idle(u)]
        if not idle:
            return []
        res = _Reservations(view)
        return [(u._id, self.choose(u, view.legal_actions(u), res)) for u in idle]

    def choose(self, u: Unit, choices: list[UnitAction], res: _Reservations) -> UnitAction:
        raise NotImplementedError


class RandomAI(_RandomPlayer):
    """Uniformly random legal actions, kept consistent with all reservations."""

    name = "Random"

    def choose(self, u: Unit, choices: list[UnitAction], res: _Reservations) -> UnitAction:
        rng = self.rng
        while True:  # without replacement until one fits; wait always fits
            a = choices.pop(rng.randrange(len(choices)))
            if res.fits(u, a):
                res.take(u, a)
                return a


class RandomBiasedAI(_RandomPlayer):
    """Random legal actions weighted toward attacking, harvesting and returning."""

    name = "RandomBiased"

    def choose(self, u: Unit, choices: list[UnitAction], res: _Reservations) -> UnitAction:
        weights = [BIASED_WEIGHT if a.type in _BIASED_TYPES else REGULAR_WEIGHT for a in choices]
        x = self.rng.random() * sum(weights)
        acc = 0.0
        pick = choices[-1]
        for a, wt in zip(choices, weights):
            acc += wt
            if acc >= x:
                pick = a
                break
        if res.fits(u, pick):
            res.take(u, pick)
            return pick
        return next(a for a in choices if a.type == NONE)
