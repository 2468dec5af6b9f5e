"""The paper's metrics, the ceiling of the harvest benchmark, and the scores of scripted experts.

Metrics of one policy over a fixed set of evaluation episodes (fixed seeds):

=====================  ===================================================================
 metric                 meaning
=====================  ===================================================================
 ``t_first_harvest``    mean cycle of the first completed harvest, over the episodes that
                        had one (``None``, shown ``-``, when no episode had one)
 ``harvest_episodes``   how many episodes had a completed harvest (the count behind the mean)
 ``t_first_return``     the same for the first completed return (``return_episodes``)
 ``r``                  mean per episode of the ``resource_gather`` reward component
                        (+1 per harvest, +1 per return: the paper's r), whatever reward
                        the policy was trained with
 ``returned``           mean resources returned to the base per episode
=====================  ===================================================================

**The ceiling.** For one worker alone on the board (the other mobile units removed,
bases and piles as obstacles) the most it can return in ``T`` cycles is an exact
dynamic programme over (cell, carrying) states on the time grid of the action
durations (move, harvest, return, wait): :func:`single_worker_bound`. Two workers
cannot do better than the sum of their single bounds (they only get in each other's
way) nor return more than the piles hold: that sum is an upper bound. A scripted
harvester, :class:`agents.ceiling.CeilingHarvester`, then plays the map on the engine;
when its score equals the bound, the bound is the exact optimum. :func:`ceiling` reports both
(for the three paper maps they agree: 132, 56 and 36 resources in 2000 cycles).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from functools import lru_cache
from typing import Any

from agents.ceiling import CeilingHarvester  # (the bot lives in agents/; its old spec here still resolves)
from beclone.engine.actions import DX, DY, HARVEST, RETURN
from beclone.engine.game import GameState
from beclone.engine.maps import load_map, map_path
from beclone.match import Match

PAPER_TABLE3 = {
    # map -> method -> (t_first_harvest, t_first_return, r); None where the paper has "-"
    "4x4": {"ha": (99.0, 167.33, 13.13), "beclone": (233.33, 470.67, 25.98)},
    "6x6": {"ha": (533.33, 1931.20, 0.07), "beclone": (155.71, 834.00, 0.1)},
    "8x8": {"ha": (1464.53, None, 0.00), "beclone": (656.00, None, 0.00)},
}


# ------------------------------------------------------------------ the ceiling
def _static_blocked(gs: GameState, keep: int) -> list[bool]:
    w, h = gs.width, gs.height
    blocked = [gs.terrain[c] == 1 for c in range(w * h)]
    for u in gs.units:
        if u.id != keep and not u.type.can_move:
            blocked[u.x + u.y * w] = True
    return blocked


def _adjacent_to(gs: GameState, cell: int, pred) -> bool:
    w, h = gs.width, gs.height
    x, y = cell % w, cell // w
    for d in range(4):
        nx, ny = x + DX[d], y + DY[d]
        if 0 <= nx < w and 0 <= ny < h:
            o = gs.unit_at(nx, ny)
            if o is not None and pred(o):
                return True
    return False


def single_worker_bound(gs: GameState, unit_id: int, max_cycles: int, objective: str = "returned") -> int:
    """The most one worker alone can score by ``max_cycles`` (exact DP; see the module doc).

    ``objective`` is ``returned`` (resources returned by completed returns) or
    ``gather`` (+1 per harvest and +1 per return issued, the paper's r).
    """
    u = gs.unit(unit_id)
    ut = u.type
    utt = gs.utt
    g = math.gcd(math.gcd(ut.move_time, ut.harvest_time), ut.return_time)
    w, h = gs.width, gs.height
    blocked = _static_blocked(gs, unit_id)
    near_res = [_adjacent_to(gs, c, lambda o: o.type.is_resource) for c in range(w * h)]
    near_base = [_adjacent_to(gs, c, lambda o: o.type.is_stockpile and o.player == u.player) for c in range(w * h)]
    amount = ut.harvest_amount
    del utt
    steps = max_cycles // g
    neg = -1
    # best[(cell, carrying)] = best score at the current time
    best = {(c, k): neg for c in range(w * h) for k in (0, 1)}
    start = (u.x + u.y * w, 1 if u.resources > 0 else 0)
    best[start] = 0
    # arrivals[t] = list of (state, score) that complete at step t
    arrivals: dict[int, list[tuple[tuple[int, int], int]]] = {}
    mv, hv, rt = ut.move_time // g, ut.harvest_time // g, ut.return_time // g
    gain_h = 1 if objective == "gather" else 0
    gain_r = (1 if objective == "gather" else 0) + (amount if objective == "returned" else 0)
    top = 0
    for t in range(steps + 1):
        for s, v in arrivals.pop(t, []):
            if v > best[s]:
                best[s] = v
        for (c, k), v in list(best.items()):
            if v < 0:
                continue
            top = max(top, v)
            if t == steps:
                continue
            x, y = c % w, c // w
            outs = []
            for d in range(4):
                nx, ny = x + DX[d], y + DY[d]
                if 0 <= nx < w and 0 <= ny < h and not blocked[nx + ny * w]:
                    outs.append(((nx + ny * w, k), v, mv))
            if k == 0 and near_res[c]:
                outs.append(((c, 1), v + gain_h, hv))
            if k == 1 and near_base[c]:
                outs.append(((c, 0), v + gain_r, rt))
            for s2, v2, dt in outs:
                if t + dt <= steps:
                    arrivals.setdefault(t + dt, []).append((s2, v2))
                elif gain_h:
                    top = max(top, v2)  # r counts an action when it is issued
            # waiting one grid step keeps the state for the next step (best persists)
    return top


@dataclass(frozen=True)
class Ceiling:
    """The most two workers can score on a map in ``max_cycles`` cycles."""

    map: str
    max_cycles: int
    returned: int  # what CeilingHarvester achieved on the engine
    r: int  # its resource_gather total (harvests + returns issued)
    bound_returned: int  # the upper bound (sum of exact single-worker optima, capped by the piles)
    bound_r: int
    exact: bool  # achieved == bound

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


@lru_cache(maxsize=32)
def ceiling(map_name: str, max_cycles: int = 2000, utt: int = 2) -> Ceiling:
    """The ceiling of the harvest benchmark on a map (see the module doc)."""
    gmap = load_map(map_path(map_name))
    gs = gmap.new_game(utt, "cancel-both", 0)
    workers = [u for u in gs.units if u.player == 0 and u.type.can_harvest]
    pile = sum(u.resources for u in gs.units if u.type.is_resource)
    bound_ret = min(pile, sum(single_worker_bound(gs, u.id, max_cycles, "returned") for u in workers))
    bound_r = min(2 * pile, sum(single_worker_bound(gs, u.id, max_cycles, "gather") for u in workers))
    score = play_scripted(map_name, CeilingHarvester(), max_cycles=max_cycles, utt=utt, seed=0)
    return Ceiling(
        map=map_name,
        max_cycles=max_cycles,
        returned=score["returned"],
        r=score["r"],
        bound_returned=bound_ret,
        bound_r=bound_r,
        exact=score["returned"] == bound_ret,
    )


def play_scripted(map_name: str, policy, opponent=None, *, max_cycles: int = 2000, utt: int = 2, seed: int = 0) -> dict:
    """One game of a scripted policy as player 0 with the benchmark's metrics (a :class:`beclone.match.Match`).

    Returns ``{"returned", "harvested", "r", "first_harvest", "first_return", "winner", "cycles"}``,
    where ``r`` counts +1 per harvest and +1 per return issued and accepted by the
    engine (the ``resource_gather`` reward component); the others count completions.
    """
    from beclone.policy import make_policy

    opponent = opponent if opponent is not None else make_policy("Idle")
    match = Match(
        load_map(map_path(map_name)), (policy, opponent), max_cycles=max_cycles, utt=utt, seed=seed, events=True
    )
    first = {"harvest": None, "return": None}
    harvests = returned = gathers = 0
    while True:
        ended = match.cycle_step()
        gs = match.gs
        for ev in match.events:
            if ev[1] != 0:
                continue
            kind = ev[0]
            if kind == "issue" and ev[3].type in (HARVEST, RETURN):
                gathers += 1
            elif kind in ("harvest", "return"):
                if first[kind] is None:
                    first[kind] = gs.time
                if kind == "harvest":
                    harvests += 1
                else:
                    returned += ev[3]
        if ended:
            break
    if match.fault is not None:
        f = match.fault
        raise RuntimeError(
            f"play_scripted: player {f.player} ({match.names[f.player]}) failed ({f.reason}): {f.message}"
        )
    return {
        "returned": returned,
        "harvested": harvests,
        "r": gathers,
        "first_harvest": first["harvest"],
        "first_return": first["return"],
        "winner": gs.winner(),
        "cycles": gs.time,
    }


def expert_scores(
    map_name: str, bots: tuple[str, ...], episodes: int = 3, max_cycles: int = 2000, seed: int = 0
) -> dict:
    """Mean benchmark metrics of scripted bots (against Idle) on a map: ``{bot: metrics}``."""
    from beclone.policy import make_policy

    out = {}
    for bot in bots:
        games = [
            play_scripted(map_name, make_policy(bot), max_cycles=max_cycles, seed=seed + i) for i in range(episodes)
        ]
        out[bot] = summarise(games)
    return out


def _mean_or_none(values: list) -> float | None:
    vals = [v for v in values if v is not None]
    return sum(vals) / len(vals) if vals else None


def summarise(episodes: list[dict]) -> dict:
    """The metrics table's row from per-episode dicts with first_harvest/first_return/r/returned."""
    n = len(episodes)
    return {
        "episodes": n,
        "t_first_harvest": _mean_or_none([e.get("first_harvest") for e in episodes]),
        "harvest_episodes": sum(e.get("first_harvest") is not None for e in episodes),
        "t_first_return": _mean_or_none([e.get("first_return") for e in episodes]),
        "return_episodes": sum(e.get("first_return") is not None for e in episodes),
        "r": sum(e["r"] for e in episodes) / n if n else 0.0,
        "returned": sum(e["returned"] for e in episodes) / n if n else 0.0,
    }


def fmt(v: float | None, digits: int = 2) -> str:
    """A table cell: ``-`` for never."""
    return "-" if v is None else f"{v:.{digits}f}"
