"""Reward components, computed from the engine's events of one env step.

Every step the env reports the whole component vector of each player in
``infos[agent]["reward_components"]``; the scalar reward is its dot product
with the weights. Components, in this order:

===  =======================  ===========  ===================================================
 i    name                     counted at   value for the player
===  =======================  ===========  ===================================================
 0    win_loss                 game over    +1 win, -1 loss; 0 for a draw or the cycle limit
 1    resource_gather          issue        +1 per harvest and +1 per return issued (legal ones)
 2    produce_worker           issue        +1 per Worker production issued
 3    produce_building         issue        +1 per Base or Barracks production issued
 4    attack                   issue        +1 per attack on an enemy unit issued
 5    produce_combat_unit      issue        +1 per Light, Heavy or Ranged production issued
 6    harvest_completed        completion   +1 per completed harvest
 7    return_completed         completion   + the resources delivered by a completed return
 8    shaping_empty_move       issue        -1 per return asked for by a unit carrying nothing,
                                            and -1 per move issued to a harvesting unit that
                                            carries nothing and does not get closer (Manhattan
                                            distance) to the nearest resource pile
 9    shaping_harvest_bonus    completion   +1 per completed harvest (weighted on top of
                                            harvest_completed, it makes harvesting worth more
                                            than returning)
===  =======================  ===========  ===================================================

Components 0-5 are gym-microrts's six reward functions, which count actions
when they are *issued*; we count only those the engine accepted as legal
(an illegal command became a wait and is not rewarded). Issue-time rewards
pay for a harvest that a later attack or a cancelled reservation undoes, so
the default weights (:data:`DEFAULT_WEIGHTS`) use the completion-time
components 6 and 7, which pay for resources that were really gathered and
delivered: the paper's benchmark reward (+1 per harvest, +1 per return) made
honest. :data:`GYM_MICRORTS_WEIGHTS` reproduces gym-microrts's training
weights ``[10, 1, 1, 0.2, 1, 4]``. The shaping components are the paper's
proposal for future work (a penalty for moving or returning without carrying,
more weight on harvesting than on returning); their default weight is 0.
"""

from __future__ import annotations

import numpy as np

from beclone.engine.actions import ATTACK, DX, DY, HARVEST, MOVE, PRODUCE, RETURN
from beclone.engine.game import GameState

REWARD_NAMES = (
    "win_loss",
    "resource_gather",
    "produce_worker",
    "produce_building",
    "attack",
    "produce_combat_unit",
    "harvest_completed",
    "return_completed",
    "shaping_empty_move",
    "shaping_harvest_bonus",
)
N_COMPONENTS = len(REWARD_NAMES)

DEFAULT_WEIGHTS: dict[str, float] = {name: 0.0 for name in REWARD_NAMES} | {
    "harvest_completed": 1.0,
    "return_completed": 1.0,
}
GYM_MICRORTS_WEIGHTS: dict[str, float] = {name: 0.0 for name in REWARD_NAMES} | {
    "win_loss": 10.0,
    "resource_gather": 1.0,
    "produce_worker": 1.0,
    "produce_building": 0.2,
    "attack": 1.0,
    "produce_combat_unit": 4.0,
}

_BUILDINGS = frozenset(("Base", "Barracks"))
_COMBAT = frozenset(("Light", "Heavy", "Ranged"))


def weight_vector(weights: dict[str, float] | None = None) -> np.ndarray:
    """The weights as a vector in :data:`REWARD_NAMES` order (missing names weigh 0; ``None`` = defaults)."""
    if weights is None:
        weights = DEFAULT_WEIGHTS
    unknown = sorted(set(weights) - set(REWARD_NAMES))
    if unknown:
        raise ValueError(f"reward weights: unknown component(s) {unknown}; expected names from {list(REWARD_NAMES)}")
    return np.array([float(weights.get(n, 0.0)) for n in REWARD_NAMES], dtype=np.float32)


def _nearest_resource(piles: list[tuple[int, int]], x: int, y: int) -> int:
    """Manhattan distance from ``(x, y)`` to the nearest of ``piles`` (-1 when there is none)."""
    best = -1
    for px, py in piles:
        d = (px - x if px >= x else x - px) + (py - y if py >= y else y - py)
        if best < 0 or d < best:
            best = d
    return best


def compute(events: list | None, player: int, gs: GameState, out: np.ndarray | None = None) -> np.ndarray:
    """The component vector of ``player`` for one step's events (read after the step's cycle)."""
    r = components(events, player, gs)
    if out is None:
        return np.array(r, dtype=np.float32)
    out[:] = r
    return out


def components(events: list | None, player: int, gs: GameState) -> list[float]:
    """:func:`compute` as a list of floats (summed in Python: small integers, exact either way)."""
    r = [0.0] * N_COMPONENTS
    if gs.gameover():
        w = gs.winner()
        if w >= 0:
            r[0] = 1.0 if w == player else -1.0
    if events:
        _add_events(r, events, player, gs)
    return r


def _add_events(r: list[float], events: list, player: int, gs: GameState) -> None:
    piles = None  # the resource piles' cells, read once when first needed
    for ev in events:
        if ev[1] != player:
            continue
        kind = ev[0]
        if kind == "issue":
            a, req = ev[3], ev[4]
            t = a.type
            if t == HARVEST or t == RETURN:
                r[1] += 1
            elif t == PRODUCE:
                name = a.unit_type
                if name == "Worker":
                    r[2] += 1
                elif name in _BUILDINGS:
                    r[3] += 1
                elif name in _COMBAT:
                    r[5] += 1
            elif t == ATTACK:
                r[4] += 1
            if req.type == RETURN and t != RETURN:
                u = gs.unit(ev[2])
                if u is None or u.resources == 0:
                    r[8] -= 1
            elif t == MOVE:
                u = gs.unit(ev[2])
                if u is not None and u.type.can_harvest and u.resources == 0:
                    d = a.parameter
                    asg = gs.pending.get(u.id)
                    if asg is not None and asg.time == gs.time - 1:
                        ox, oy = u.x, u.y  # issued this step and not finished: the unit has not moved
                    else:
                        ox, oy = u.x - DX[d], u.y - DY[d]
                    if piles is None:
                        piles = [(p.x, p.y) for p in gs.units_of(-1) if p.type.is_resource]  # (neutral units)
                    before = _nearest_resource(piles, ox, oy)
                    after = _nearest_resource(piles, ox + DX[d], oy + DY[d])
                    if before < 0 or after >= before:
                        r[8] -= 1
        elif kind == "harvest":
            r[6] += 1
            r[9] += 1
        elif kind == "return":
            r[7] += ev[3]
