"""CeilingHarvester: a scripted harvester that plays the harvest benchmark as well as the rules allow.

Each worker gets its own pair of cells (one next to a resource pile, one next
to an own base) chosen to make its loop shortest while the workers' loops
share no cell where possible (exhaustive for two workers, greedy after); it
then walks shortest paths between them, harvesting and returning. Other own
units wait. On the BeClone paper's three maps it returns exactly the upper
bound that :func:`beclone.learn.evaluate.ceiling` computes (132, 56 and 36
resources in 2000 cycles), and it is the expert of the improved recipe's
demonstrations. Registered as ``CeilingHarvester``.
"""

from __future__ import annotations

from collections import deque

from beclone.engine.actions import DX, DY, HARVEST, MOVE, NONE, RETURN, UnitAction
from beclone.engine.view import View
from beclone.policy import Policy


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
    Other own units wait (see the module docstring).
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
