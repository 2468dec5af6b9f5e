"""Player actions: one action for every idle unit of a player, as microRTS's ``PlayerActionGenerator``.

A *player action* is a list of ``(unit_id, UnitAction)`` pairs, ready for
``GameState.issue`` or to be returned by a policy. :class:`PlayerActionGenerator`
takes a state and a player and holds:

``choices``
    for each idle unit of the player, in unit-list order, a :class:`UnitChoice`:
    the unit, its legal actions in microRTS's order
    (:func:`beclone.engine.legal.legal_actions`, ``wait(10)`` last) and what each
    reserves (:func:`beclone.engine.legal.usage`);
``base``
    the ledger (:class:`~beclone.engine.legal.ResourceUsage`) of every pending
    action of both players;
``size``
    the product of the choice counts (an exact Python integer: the reference
    caps it at ``Long.MAX_VALUE``).

A combination is *consistent* when, adding the units' actions to ``base`` one
by one (microRTS adds them from the last unit to the first), each fits the
ledger so far (``ResourceUsage.fits``: no cell reserved twice, no player's
reserved money above its money). Iterating the generator yields exactly the
consistent combinations, in the reference's order: the first unit's choice
changes fastest, and when a unit's action does not fit, every combination that
shares the choices from that unit to the last is skipped. Each yielded list
holds the pairs in the order they were added (last unit first), which is also
the order the reference issues them.

:meth:`PlayerActionGenerator.random` is the reference's ``getRandom``: unit by
unit in unit-list order, draw among the unit's actions uniformly without
replacement until one fits (``wait`` always fits).
"""

from __future__ import annotations

import random
from collections.abc import Iterator
from typing import NamedTuple

from beclone.engine.actions import UnitAction
from beclone.engine.game import GameState
from beclone.engine.legal import ResourceUsage
from beclone.engine.state import Unit

PlayerAction = list[tuple[int, UnitAction]]


class UnitChoice(NamedTuple):
    """One idle unit's options: its legal actions and what each reserves, ``(cell or None, cost)``."""

    unit: Unit
    actions: tuple[UnitAction, ...]
    usages: tuple[tuple[int | None, int], ...]


def unit_choices(gs: GameState, player: int) -> list[UnitChoice]:
    """The idle units of ``player`` in unit-list order, each with its legal actions and their usage."""
    usage = gs.usage
    out = []
    for u in gs.idle_units(player):
        acts = tuple(gs.legal_actions(u))
        out.append(UnitChoice(u, acts, tuple(usage(u, a) for a in acts)))
    return out


class PlayerActionGenerator:
    """The consistent player actions of ``player`` in ``gs`` (see the module docstring)."""

    def __init__(self, gs: GameState, player: int):
        self.player = player
        self.money = tuple(gs.res)
        self.base: ResourceUsage = gs.resource_usage()
        self.choices = unit_choices(gs, player)
        if not self.choices:
            raise ValueError(f"player {player} has no idle unit at cycle {gs.time}: there is no player action to make")
        size = 1
        for c in self.choices:
            size *= len(c.actions)
        self.size = size

    def __iter__(self) -> Iterator[PlayerAction]:
        choices = self.choices
        n = len(choices)
        sizes = [len(c.actions) for c in choices]
        cur = [0] * n
        base = self.base
        player = self.player
        money = self.money
        while True:
            ledger = base.copy()
            pa: PlayerAction = []
            i = n
            consistent = True
            while i > 0:
                i -= 1
                ch = choices[i]
                k = cur[i]
                cell, cost = ch.usages[k]
                if not ledger.try_fit(cell, cost, player, money):
                    consistent = False
                    break
                pa.append((ch.unit.id, ch.actions[k]))
            if consistent:
                yield pa
            # next combination that differs from this one at unit i or above
            for j in range(i):
                cur[j] = 0
            j = i
            while True:
                cur[j] += 1
                if cur[j] < sizes[j]:
                    break
                if j == n - 1:
                    return
                cur[j] = 0
                j += 1

    def shuffle(self, rng: random.Random) -> None:
        """Put each unit's actions in a random order (microRTS's ``randomizeOrder``): iteration follows it."""
        shuffled = []
        for ch in self.choices:
            left = list(range(len(ch.actions)))
            order = [left.pop(rng.randrange(len(left))) for _ in range(len(left))]
            shuffled.append(
                UnitChoice(ch.unit, tuple(ch.actions[k] for k in order), tuple(ch.usages[k] for k in order))
            )
        self.choices = shuffled

    def random(self, rng: random.Random) -> PlayerAction:
        """A random consistent player action (microRTS's ``getRandom``), in unit-list order."""
        ledger = self.base.copy()
        player = self.player
        money = self.money
        out: PlayerAction = []
        for ch in self.choices:
            left = list(range(len(ch.actions)))
            while True:
                k = left.pop(rng.randrange(len(left)))
                cell, cost = ch.usages[k]
                if ledger.try_fit(cell, cost, player, money):
                    out.append((ch.unit.id, ch.actions[k]))
                    break
        return out

    def index(self, pa: PlayerAction) -> int:
        """The combination's number: sum of each unit's action index times the product of the earlier units' counts.

        Raises ValueError for a unit or an action that is not among the choices.
        """
        where = {c.unit.id: i for i, c in enumerate(self.choices)}
        picks = [0] * len(self.choices)
        for uid, a in pa:
            i = where.get(uid)
            if i is None:
                raise ValueError(f"unit {uid} is not an idle unit of player {self.player}")
            try:
                picks[i] = self.choices[i].actions.index(a)
            except ValueError:
                raise ValueError(f"{a} is not a legal action of unit {uid}") from None
        index = 0
        multiplier = 1
        for k, c in zip(picks, self.choices):
            index += k * multiplier
            multiplier *= len(c.actions)
        return index
