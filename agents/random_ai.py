"""microRTS's random players, drawing from the policy's own seeded generator.

Both act only for idle own units, in unit-list order, choosing among the
unit's legal actions (microRTS's ``getUnitActions`` list, with ``wait(10)``),
and keep the chosen actions consistent with every reservation: the ledger
(:class:`~beclone.engine.legal.ResourceUsage`) of all pending actions of both
players plus the ones chosen earlier in the same call.

===============  ==========================================================
 bot              choice per idle unit
===============  ==========================================================
 Random           draw uniformly *without replacement* until the ledger
                  fits an action (``ResourceUsage.fits``; ``wait`` always
                  fits); microRTS's RandomAI / ``PlayerActionGenerator.getRandom``
 RandomBiased     one weighted draw: attack, harvest, return weigh 5; move,
                  produce, wait weigh 1; if the ledger does not admit it
                  (``ResourceUsage.admits``: the money test covers every
                  player with money reserved), ``wait(10)``; microRTS's
                  RandomBiasedAI
===============  ==========================================================

The reference creates unseeded generators, so its games cannot be replayed;
here every draw comes from ``self.rng``, which :class:`~beclone.policy.Policy`
re-seeds in ``reset`` from the ``seed`` argument or the game's per-player seed,
so the same game seed gives the same game. With no idle unit they return
nothing and draw nothing, so skipping such cycles is exact.
"""

from __future__ import annotations

from beclone.engine.actions import ATTACK, HARVEST, NONE, RETURN, UnitAction
from beclone.engine.legal import ResourceUsage
from beclone.engine.state import Unit
from beclone.engine.view import View
from beclone.policy import Policy

BIASED_WEIGHT = 5.0
REGULAR_WEIGHT = 1.0
_BIASED_TYPES = (ATTACK, HARVEST, RETURN)


class _RandomPlayer(Policy):
    """Each idle own unit, in unit-list order, gets one legal action drawn by :meth:`choose`.

    ``ledger`` starts as the view's ledger of pending actions (both players)
    and takes on each chosen action's reservation.
    """

    acts_only_when_idle = True

    def act(self, view: View) -> list[tuple[int, UnitAction]]:
        idle = view.idle_units()
        if not idle:
            return []
        ledger = view.resource_usage()
        money = view.resources
        out = []
        for u in idle:
            a = self.choose(u, view.legal_actions(u), ledger, money, view)
            ledger.add(*view.usage(u, a), u.player)
            out.append((u.id, a))
        return out

    def choose(
        self, u: Unit, choices: list[UnitAction], ledger: ResourceUsage, money: tuple[int, ...], view: View
    ) -> UnitAction:
        raise NotImplementedError


class RandomAI(_RandomPlayer):
    """Uniformly random legal actions, kept consistent with all reservations."""

    name = "Random"

    def choose(
        self, u: Unit, choices: list[UnitAction], ledger: ResourceUsage, money: tuple[int, ...], view: View
    ) -> UnitAction:
        rng = self.rng
        p = u.player
        while True:  # without replacement until one fits; wait always fits
            a = choices.pop(rng.randrange(len(choices)))
            if ledger.fits(*view.usage(u, a), p, money):
                return a


class RandomBiasedAI(_RandomPlayer):
    """Random legal actions weighted toward attacking, harvesting and returning."""

    name = "RandomBiased"

    def choose(
        self, u: Unit, choices: list[UnitAction], ledger: ResourceUsage, money: tuple[int, ...], view: View
    ) -> UnitAction:
        weights = [BIASED_WEIGHT if a.type in _BIASED_TYPES else REGULAR_WEIGHT for a in choices]
        x = self.rng.random() * sum(weights)
        acc = 0.0
        pick = choices[-1]
        for a, wt in zip(choices, weights):
            acc += wt
            if acc >= x:
                pick = a
                break
        if ledger.admits(*view.usage(u, pick), u.player, money):
            return pick
        return next(a for a in choices if a.type == NONE)
