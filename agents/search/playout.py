"""Playout policies: who plays both sides when a search plays a state forward.

A playout policy is any object with::

    begin(gs, rng) -> None                 a playout starts on the copy gs; rng is the search's generator
    actions(gs, player) -> [(unit_id, UnitAction), ...]   the player's actions this cycle

``actions`` is called only for a player with an idle unit and works on the
search's own copy ``gs`` (never the real game). Every random draw must come
from the ``rng`` given to ``begin``, so that a seeded search is deterministic.

==========================  ====================================================
 class                       plays
==========================  ====================================================
 RandomBiasedPlayout         microRTS's RandomBiasedAI, the default of NaiveMCTS
                             and MonteCarlo: the same draws, in the same order,
                             as :class:`agents.random_ai.RandomBiasedAI`
 RandomPlayout               microRTS's RandomAI (as :class:`agents.random_ai.RandomAI`)
 PolicyPlayout(policy)       any policy (``act(view)``), a fresh copy per player
                             and playout, reset on a full-observability view of
                             the copy with a seed drawn from ``rng``
==========================  ====================================================

:func:`playout_policy` turns ``"RandomBiased"``, ``"Random"`` or any other
policy spec (:func:`beclone.policy.make_policy`) into one of these.
"""

from __future__ import annotations

import math
import random
from typing import Protocol, runtime_checkable

from agents.random_ai import BIASED_WEIGHT, REGULAR_WEIGHT
from beclone.engine.actions import ATTACK, HARVEST, MOVE, PRODUCE, RETURN, UnitAction
from beclone.engine.game import GameState
from beclone.engine.legal import WAIT10
from beclone.engine.view import View
from beclone.policy import PolicyLike, clone_policy, make_policy


@runtime_checkable
class PlayoutPolicy(Protocol):
    def begin(self, gs: GameState, rng: random.Random) -> None: ...

    def actions(self, gs: GameState, player: int) -> list[tuple[int, UnitAction]]: ...


_BIASED = tuple(t in (ATTACK, HARVEST, RETURN) for t in range(6))  # by action type


class _RandomDraws:
    """What the random playouts share: the search's generator, and a cycle's frame for a player.

    :meth:`actions` hands :meth:`_choose` the player's idle units (none: no call),
    a fresh ledger of pending reservations and the game's money and usage functions.
    """

    name = ""

    def __init__(self) -> None:
        self.begin(None, random.Random(0))

    def begin(self, gs: GameState | None, rng: random.Random) -> None:
        self._rng = rng

    def actions(self, gs: GameState, player: int) -> list[tuple[int, UnitAction]]:
        idle = gs.idle_units(player)
        if not idle:
            return []
        return self._choose(gs, player, idle, gs.resource_usage(), gs.res, gs.usage)

    def _choose(self, gs: GameState, player: int, idle: list, ledger, money, usage) -> list[tuple[int, UnitAction]]:
        raise NotImplementedError

    def __repr__(self) -> str:
        return self.name


class RandomBiasedPlayout(_RandomDraws):
    """RandomBiasedAI on the search's copy: attack, harvest and return weigh 5, the rest 1.

    One weighted draw per idle unit in unit-list order; a draw the ledger of
    pending and already chosen actions does not admit becomes ``wait(10)``.
    """

    name = "RandomBiased"

    def _choose(self, gs: GameState, player: int, idle: list, ledger, money, usage) -> list[tuple[int, UnitAction]]:
        legal = gs.legal_actions
        draw = self._rng.random
        out = []
        for u in idle:
            choices = legal(u)
            n = len(choices)
            # the legal list puts attacks, harvests and returns (the biased ones) first
            b = 0
            while _BIASED[choices[b].type]:
                b += 1
            top = BIASED_WEIGHT * b
            x = draw() * (top + REGULAR_WEIGHT * (n - b))
            # the first index whose cumulative weight reaches x (RandomBiasedAI's scan, by arithmetic)
            if x <= top:
                i = max(math.ceil(x / BIASED_WEIGHT) - 1, 0)
                while BIASED_WEIGHT * (i + 1) < x:
                    i += 1
                while i > 0 and BIASED_WEIGHT * i >= x:
                    i -= 1
            else:
                i = min(b + max(math.ceil((x - top) / REGULAR_WEIGHT) - 1, 0), n - 1)
                while i < n - 1 and top + REGULAR_WEIGHT * (i + 1 - b) < x:
                    i += 1
                while i > b and top + REGULAR_WEIGHT * (i - b) >= x:
                    i -= 1
            pick = choices[i]
            t = pick.type
            if t == MOVE or t == PRODUCE:
                cell, cost = usage(u, pick)
            else:
                cell, cost = None, 0
            if ledger.try_admit(cell, cost, player, money):
                out.append((u.id, pick))
            else:
                out.append((u.id, WAIT10))
        return out


class RandomPlayout(_RandomDraws):
    """RandomAI on the search's copy: uniform draws without replacement until the ledger fits one."""

    name = "Random"

    def _choose(self, gs: GameState, player: int, idle: list, ledger, money, usage) -> list[tuple[int, UnitAction]]:
        randrange = self._rng.randrange
        out = []
        for u in idle:
            choices = gs.legal_actions(u)
            while True:
                a = choices.pop(randrange(len(choices)))
                if ledger.try_fit(*usage(u, a), player, money):
                    out.append((u.id, a))
                    break
        return out


class PolicyPlayout:
    """Any policy as a playout policy: per playout, a fresh copy for each player, reset on the copy."""

    def __init__(self, policy: PolicyLike):
        self.policy = policy
        self.name = getattr(policy, "name", "") or type(policy).__name__
        self._gs: GameState | None = None
        self._seats: tuple[PolicyLike, ...] = ()
        self._views: tuple[View, ...] = ()

    def begin(self, gs: GameState, rng: random.Random) -> None:
        views = tuple(View(gs, p, False, rng.getrandbits(31)) for p in (0, 1))
        seats = tuple(clone_policy(self.policy) for _ in (0, 1))
        for p in (0, 1):
            seats[p].reset(p, views[p])
        self._gs, self._views, self._seats = gs, views, seats

    def actions(self, gs: GameState, player: int) -> list[tuple[int, UnitAction]]:
        if gs is not self._gs:
            raise RuntimeError("PolicyPlayout.actions: call begin(gs, rng) on this copy first")
        return list(self._seats[player].act(self._views[player]) or [])

    def __repr__(self) -> str:
        return f"PolicyPlayout({self.name})"


def playout_policy(spec: str | PlayoutPolicy | PolicyLike) -> PlayoutPolicy:
    """A playout policy from a name or spec (``"RandomBiased"``, ``"Random"``, any policy spec), or as given."""
    if isinstance(spec, str):
        if spec in ("RandomBiased", "RandomBiasedAI"):
            return RandomBiasedPlayout()
        if spec in ("Random", "RandomAI"):
            return RandomPlayout()
        return PolicyPlayout(make_policy(spec))
    if callable(getattr(spec, "begin", None)) and callable(getattr(spec, "actions", None)):
        return spec
    if callable(getattr(spec, "act", None)) and callable(getattr(spec, "reset", None)):
        return PolicyPlayout(spec)
    raise ValueError(f"playout {spec!r}: expected a policy spec, a policy or an object with begin() and actions()")
