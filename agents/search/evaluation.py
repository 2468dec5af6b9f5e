"""Evaluation functions of microRTS's searches: a number for how good a state is for ``max_player``.

An evaluation function is any object with::

    evaluate(max_player, min_player, gs) -> float
    upper_bound(gs) -> float        # the largest value evaluate may return on gs

All four of microRTS's "simple" functions score a player as

    20 * money + sum over the player's units of (10 * carried resources + 40 * unit value)

and differ in the unit value and in how the two scores make the result:

==================================  =============================  ==========================================
 class                               unit value                     result
==================================  =============================  ==========================================
 SimpleEvaluationFunction            cost * hp / max_hp              s_max - s_min
 SimpleSqrtEvaluationFunction        cost * sqrt(hp // max_hp)       s_max - s_min
 SimpleSqrtEvaluationFunction2       cost * sqrt(hp) / max_hp        +-10000 when one side has no unit,
                                                                     else s_max - s_min
 SimpleSqrtEvaluationFunction3       cost * sqrt(hp // max_hp)       2 * s_max / (s_max + s_min) - 1, in
                                                                     [-1, 1]; 0.5 when both scores are 0
==================================  =============================  ==========================================

``hp // max_hp`` is the reference's integer division: a unit counts its full
cost while unhurt and nothing once damaged (SimpleSqrt and SimpleSqrt3 alike).
In SimpleSqrt2 and SimpleSqrt3 a player with no unit scores 0, money or not.
The reference computes in single precision (Java ``float``); so do these, by
rounding each step to the nearest ``float32``, so that the values are the
reference's bit for bit. SimpleSqrtEvaluationFunction3 is the default of
NaiveMCTS and MonteCarlo.

``evaluation_function(name_or_object)`` turns a class name (with or without
the ``EvaluationFunction`` suffix, e.g. ``"SimpleSqrt3"``) into an instance
and passes an object with ``evaluate`` through.
"""

from __future__ import annotations

import math
import struct
from typing import Protocol, runtime_checkable

from beclone.engine.game import GameState

RESOURCE = 20.0
RESOURCE_IN_WORKER = 10.0
UNIT_BONUS_MULTIPLIER = 40.0
VICTORY = 10000.0

_F32 = struct.Struct("f")


def f32(x: float) -> float:
    """``x`` rounded to the nearest single-precision float (Java's ``(float)``)."""
    return _F32.unpack(_F32.pack(x))[0]


@runtime_checkable
class EvaluationFunction(Protocol):
    def evaluate(self, max_player: int, min_player: int, gs: GameState) -> float: ...

    def upper_bound(self, gs: GameState) -> float: ...


def _free_and_owned(gs: GameState) -> float:
    """The bound shared by the difference functions: 40 * (resources in piles + the richer player's worth)."""
    free = 0
    worth = list(gs.res[:2])
    for u in gs.units:
        p = u.player
        if p < 0:
            free += u.resources
        elif p < 2:
            worth[p] += u.resources + u.type.cost
    return f32((free + max(worth)) * UNIT_BONUS_MULTIPLIER)


class SimpleEvaluationFunction:
    """Score difference with units valued ``cost * hp / max_hp``."""

    name = "SimpleEvaluationFunction"

    def base_score(self, player: int, gs: GameState) -> float:
        score = f32(gs.res[player] * RESOURCE)
        for u in gs.units:
            if u.player == player:
                t = u.type
                score = f32(score + f32(u.resources * RESOURCE_IN_WORKER))
                score = f32(score + f32(f32(UNIT_BONUS_MULTIPLIER * (t.cost * u.hp)) / t.hp))
        return score

    def evaluate(self, max_player: int, min_player: int, gs: GameState) -> float:
        return f32(self.base_score(max_player, gs) - self.base_score(min_player, gs))

    def upper_bound(self, gs: GameState) -> float:
        return _free_and_owned(gs)

    def __repr__(self) -> str:
        return self.name


class SimpleSqrtEvaluationFunction(SimpleEvaluationFunction):
    """Score difference with units valued ``cost * sqrt(hp // max_hp)`` (full cost while unhurt, else 0)."""

    name = "SimpleSqrtEvaluationFunction"

    def base_score(self, player: int, gs: GameState) -> float:
        score = f32(gs.res[player] * RESOURCE)
        for u in gs.units:
            if u.player == player:
                t = u.type
                score = f32(score + f32(u.resources * RESOURCE_IN_WORKER))
                score = f32(score + UNIT_BONUS_MULTIPLIER * (t.cost * math.sqrt(u.hp // t.hp)))
        return score


class SimpleSqrtEvaluationFunction2(SimpleEvaluationFunction):
    """Score difference with units valued ``cost * sqrt(hp) / max_hp``; +-10000 once one side has no unit."""

    name = "SimpleSqrtEvaluationFunction2"

    def base_score(self, player: int, gs: GameState) -> float:
        score = f32(gs.res[player] * RESOURCE)
        any_unit = False
        for u in gs.units:
            if u.player == player:
                any_unit = True
                t = u.type
                score = f32(score + f32(u.resources * RESOURCE_IN_WORKER))
                score = f32(score + UNIT_BONUS_MULTIPLIER * (t.cost * math.sqrt(u.hp) / t.hp))
        return score if any_unit else 0.0

    def evaluate(self, max_player: int, min_player: int, gs: GameState) -> float:
        s1 = self.base_score(max_player, gs)
        s2 = self.base_score(min_player, gs)
        if s1 == 0 and s2 != 0:
            return -VICTORY
        if s1 != 0 and s2 == 0:
            return VICTORY
        return f32(s1 - s2)


class SimpleSqrtEvaluationFunction3:
    """``2 * s_max / (s_max + s_min) - 1`` with SimpleSqrt's scores: bounded by [-1, 1]."""

    name = "SimpleSqrtEvaluationFunction3"

    def base_score(self, player: int, gs: GameState) -> float:
        # every term is a whole number far below 2**24, so the float sums are exact
        score = gs.res[player] * 20
        any_unit = False
        for u in gs.units:
            if u.player == player:
                any_unit = True
                t = u.type
                score += u.resources * 10
                if u.hp >= t.hp:  # sqrt(hp // max_hp) is 1 for an unhurt unit, else 0
                    score += 40 * t.cost
        return float(score) if any_unit else 0.0

    def evaluate(self, max_player: int, min_player: int, gs: GameState) -> float:
        s1 = self.base_score(max_player, gs)
        s2 = self.base_score(min_player, gs)
        if s1 + s2 == 0:
            return 0.5
        return f32(f32(2 * s1 / (s1 + s2)) - 1.0)

    def upper_bound(self, gs: GameState) -> float:
        return 1.0

    def __repr__(self) -> str:
        return self.name


EVALUATIONS: dict[str, type] = {
    cls.name: cls
    for cls in (
        SimpleEvaluationFunction,
        SimpleSqrtEvaluationFunction,
        SimpleSqrtEvaluationFunction2,
        SimpleSqrtEvaluationFunction3,
    )
}


def evaluation_function(spec: str | EvaluationFunction) -> EvaluationFunction:
    """An evaluation function from its class name or as given.

    Names are the class names above; the ``EvaluationFunction`` part may be
    left out (``"SimpleSqrt3"`` is ``SimpleSqrtEvaluationFunction3``).
    """
    if not isinstance(spec, str):
        if not callable(getattr(spec, "evaluate", None)):
            raise ValueError(f"evaluation {spec!r}: expected a name or an object with evaluate(max, min, gs)")
        return spec
    stem = spec.rstrip("0123456789")
    digits = spec[len(stem) :]
    if not stem.endswith("EvaluationFunction"):
        stem += "EvaluationFunction"
    cls = EVALUATIONS.get(stem + digits)
    if cls is None:
        raise ValueError(f"evaluation {spec!r}: unknown; known: {', '.join(EVALUATIONS)}")
    return cls()
