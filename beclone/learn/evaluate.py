"""The paper's metrics, the ceiling of the harvest benchmark, and the scores of scripted experts.

Metrics of one policy over a fixed set of evaluation episodes (fixed seeds):

=====================  ===================================================================
 metric                 meaning
=====================  ===================================================================
 ``t_first_harvest``    mean cycle of the first completed harvest, over the episodes that
                        had one (``None``, shown ``-``, when no episode had one)
 ``t_first_return``     the same for the first completed return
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
harvester, :class:`CeilingHarvester`, then plays the map on the engine; when its
score equals the bound, the bound is the exact optimum. :func:`ceiling` reports both
(for the three paper maps they agree: 132, 56 and 36 resources in 2000 cycles).
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import asdict, dataclass
from functools import lru_cache
from typing import Any

from beclone.engine.actions import DX, DY, HARVEST, MOVE, NONE, RETURN, UnitAction
from beclone.engine.game import GameState
from beclone.engine.maps import load_map
from beclone.engine.view import View
from beclone.policy import Policy

PAPER_TABLE3 = {
    # map -> method -> (t_first_harvest, t_first_return, r); None where the paper has "-"
    "4x4": {"ha": (99.0, 167.33, 13.13), "beclone": (233.33, 470.67, 25.98)},
    "6x6": {"ha": (533.33, 1931.20, 0.07), "beclone": (155.71, 834.00, 0.1)},
    "8x8": {"ha": (1464.53, None, 0.00), "beclone": (656.00, None, 0.00)},
}
PAPER_MAPS = {
    "4x4": "4x4/baseTwoWorkersMaxResources4x4.xml",
    "6x6": "6x6/baseTwoWorkersMaxResources6x6.xml",
    "8x8": "8x8/baseTwoWorkersMaxResources8x8.xml",
}


def map_path(name: str) -> str:
    """A paper map's short name (``4x4``) to its file name; other names pass through."""
    return PAPER_MAPS.get(name, name)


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


def _bfs(blocked: list[bool], w: int, h: int, goals: set[int]) -> list[int]:
    """Distance of every cell to the nearest goal (-1 where unreachable)."""
    dist = [-1] * (w * h)
    q = deque()
    for c in goals:
        dist[c] = 0
        q.append(c)
    while q:
        c = q.popleft()
        x, y = c % w, c // w
        for d in range(4):
            nx, ny = x + DX[d], y + DY[d]
            if 0 <= nx < w and 0 <= ny < h:
                n = nx + ny * w
                if dist[n] < 0 and not blocked[n]:
                    dist[n] = dist[c] + 1
                    q.append(n)
    return dist


def _shortest_paths(
    blocked: list[bool], w: int, h: int, a: int, b: int, dist_a: list[int], limit: int
) -> list[list[int]]:
    """Up to ``limit`` shortest paths from ``a`` to ``b`` (cells, both ends included)."""
    out: list[list[int]] = []

    def walk(c: int, path: list[int]) -> None:
        if len(out) >= limit:
            return
        if c == a:
            out.append(path[::-1])
            return
        x, y = c % w, c // w
        for d in range(4):
            nx, ny = x + DX[d], y + DY[d]
            if 0 <= nx < w and 0 <= ny < h:
                n = nx + ny * w
                if dist_a[n] == dist_a[c] - 1 and not blocked[n]:
                    walk(n, path + [n])

    walk(b, [b])
    return out


def _best_disjoint(cands: list[list[tuple]], taken: set[int]) -> list[tuple | None]:
    """One candidate per worker, loops pairwise disjoint, maximising the total score.

    Exhaustive for two workers (the benchmark), greedy after the first two.
    """
    if not cands:
        return []
    if len(cands) == 1:
        ok = [c for c in cands[0] if not (c[2] & taken)]
        return [ok[0] if ok else (cands[0][0] if cands[0] else None)]
    best, best_key = None, None
    for c0 in cands[0]:
        if c0[2] & taken:
            continue
        for c1 in cands[1]:
            if c1[2] & (taken | c0[2]):
                continue
            key = (c0[0] + c1[0], c0[1] + c1[1])
            if best_key is None or key > best_key:
                best, best_key = [c0, c1], key
            break  # candidates are sorted: the first disjoint one is the best partner
    if best is None:
        best = [cands[0][0] if cands[0] else None, cands[1][0] if cands[1] else None]
    used = set(taken)
    for c in best:
        if c is not None:
            used |= c[2]
    for rest in cands[2:]:
        ok = [c for c in rest if not (c[2] & used)]
        pick = ok[0] if ok else None
        best.append(pick)
        if pick is not None:
            used |= pick[2]
    return best


class CeilingHarvester(Policy):
    """A scripted harvester that plays the benchmark as well as the rules allow on these maps.

    Each worker gets its own pair of cells (one next to a pile, one next to an own
    base) chosen to make its loop shortest while the two loops share no cell where
    possible; it then walks shortest paths between them, harvesting and returning.
    Other own units wait. It is also available as an expert for demonstrations
    (``beclone.learn.evaluate:CeilingHarvester``).
    """

    name = "CeilingHarvester"
    acts_only_when_idle = True

    def __init__(self, seed: int | None = None, horizon: int = 2000):
        super().__init__(seed)
        self.horizon = horizon

    def reset(self, player: int, view: View) -> None:
        super().reset(player, view)
        self._plan: dict[int, tuple[int, int]] = {}
        self._corridor: dict[int, frozenset[int]] = {}
        self._cells: set[int] = set()

    def _assign(self, view: View) -> None:
        w, h = view.width, view.height
        blocked = [view.is_wall(c % w, c // w) for c in range(w * h)]
        for u in view.units:
            if not u.type.can_move:
                blocked[u.x + u.y * w] = True
        res_cells = [c for c in range(w * h) if not blocked[c] and self._near(view, c, lambda o: o.type.is_resource)]
        base_cells = [
            c
            for c in range(w * h)
            if not blocked[c] and self._near(view, c, lambda o: o.type.is_stockpile and o.player == self.player)
        ]
        ut = None
        workers = sorted(
            (u for u in view.my_units() if u.type.can_harvest and u.id not in self._plan), key=lambda u: u.id
        )
        taken: set[int] = set(self._cells)
        # candidates per worker: (estimated score, -first, cells of the loop, r, b)
        cands: list[list[tuple[int, int, frozenset[int], int, int]]] = []
        for u in workers:
            ut = u.type
            here = u.x + u.y * w
            dist_here = _bfs(blocked, w, h, {here})
            mine = []
            for r in res_cells:
                dr = _bfs(blocked, w, h, {r})
                for b in base_cells:
                    if dr[b] < 0 or dist_here[r] < 0:
                        continue
                    loop = 2 * dr[b] * ut.move_time + ut.harvest_time + ut.return_time
                    first = (dist_here[r] if u.resources == 0 else 0) * ut.move_time + loop - dr[b] * ut.move_time
                    horizon = self.horizon - view.time
                    score = 0 if first > horizon else 1 + (horizon - first) // loop
                    for path in _shortest_paths(blocked, w, h, r, b, dr, limit=24):
                        mine.append((score, -first, frozenset(path), r, b))
            mine.sort(key=lambda c: (-c[0], -c[1]))
            cands.append(mine[:64])
        chosen = _best_disjoint(cands, taken)
        for u, c in zip(workers, chosen):
            if c is None:
                continue
            self._plan[u.id] = (c[3], c[4])
            self._corridor[u.id] = c[2]
            self._cells |= c[2]

    @staticmethod
    def _near(view: View, cell: int, pred) -> bool:
        w, h = view.width, view.height
        x, y = cell % w, cell // w
        for d in range(4):
            nx, ny = x + DX[d], y + DY[d]
            if 0 <= nx < w and 0 <= ny < h:
                o = view.unit_at(nx, ny)
                if o is not None and pred(o):
                    return True
        return False

    def act(self, view: View) -> list[tuple[int, UnitAction]]:
        if any(u.type.can_harvest and u.id not in self._plan for u in view.my_units()):
            self._assign(view)
        w, h = view.width, view.height
        out = []
        for u in view.my_units():
            if not view.is_idle(u):
                continue
            if u.id not in self._plan:
                out.append((u.id, UnitAction(NONE, 10)))
                continue
            out.append((u.id, self._step(view, u, w, h)))
        return out

    def _step(self, view: View, u, w: int, h: int) -> UnitAction:
        r_cell, b_cell = self._plan[u.id]
        legal = view.legal_actions(u)
        for a in legal:
            if u.resources == 0 and a.type == HARVEST:
                return a
            if u.resources > 0 and a.type == RETURN:
                return a
        goal = b_cell if u.resources > 0 else r_cell
        blocked = [view.is_wall(c % w, c // w) for c in range(w * h)]
        for o in view.units:
            if o.id != u.id:
                blocked[o.x + o.y * w] = True
        others = set()
        for uid, cells in self._corridor.items():
            if uid != u.id:
                others |= cells
        soft = [b or (c in others) for c, b in enumerate(blocked)]
        dist = _bfs(soft, w, h, {goal})
        if dist[u.x + u.y * w] < 0:
            dist = _bfs(blocked, w, h, {goal})
        best = None
        for a in legal:
            if a.type != MOVE:
                continue
            n = u.x + DX[a.parameter] + (u.y + DY[a.parameter]) * w
            if dist[n] >= 0 and view.free(n % w, n // w) and (best is None or dist[n] < best[0]):
                best = (dist[n], a)
        return best[1] if best is not None else UnitAction(NONE, 1)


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
    """One game of a scripted policy as player 0 with the benchmark's metrics.

    Returns ``{"returned", "harvested", "r", "first_harvest", "first_return", "winner", "cycles"}``,
    where ``r`` counts +1 per harvest and +1 per return issued and accepted by the
    engine (the ``resource_gather`` reward component); the others count completions.
    """
    from beclone.policy import make_policy

    gs = load_map(map_path(map_name)).new_game(utt, "cancel-both", seed)
    opponent = opponent if opponent is not None else make_policy("Idle")
    gs.events = []
    views = (View(gs, 0, False, seed * 2 + 1), View(gs, 1, False, seed * 2 + 2))
    policy.reset(0, views[0])
    opponent.reset(1, views[1])
    first = {"harvest": None, "return": None}
    harvests = returned = gathers = 0
    while True:
        a0 = policy.act(views[0])
        a1 = opponent.act(views[1])
        gs.issue(0, a0)
        gs.issue(1, a1)
        over = gs.cycle()
        for ev in gs.events:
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
        gs.events.clear()
        if over or gs.time >= max_cycles:
            break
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
        "t_first_return": _mean_or_none([e.get("first_return") for e in episodes]),
        "r": sum(e["r"] for e in episodes) / n if n else 0.0,
        "returned": sum(e["returned"] for e in episodes) / n if n else 0.0,
    }


def fmt(v: float | None, digits: int = 2) -> str:
    """A table cell: ``-`` for never."""
    return "-" if v is None else f"{v:.{digits}f}"
