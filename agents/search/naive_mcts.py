"""NaiveMCTS (Ontañón 2013): Monte Carlo tree search with naive sampling of combinatorial player actions.

A player action gives one action to every idle unit, so the branching factor
is the product of the units' choice counts. Naive sampling treats the choice
as a combinatorial multi-armed bandit: a *global* bandit over the player
actions tried so far at a node, and one *local* bandit per unit over that
unit's legal actions, which assume that the units' contributions add up.

Per iteration, from the root:

1. at a node with children, with probability ``1 - epsilon_0`` exploit the
   global bandit: go to the child with the best mean value (highest for the
   searching player's nodes, lowest for the opponent's; ``epsilon_g``-greedy);
2. otherwise explore with the local bandits: for each idle unit (in random
   order) draw an action, ``epsilon_l``-greedy on the unit's mean values (with
   ``force_exploration``, only among the actions the unit never tried while it
   has some); a draw that clashes with the reservations so far (a cell taken,
   money short) is drawn again from the unit's other actions until one fits.
   A combination never seen at the node becomes a new child: the node's state
   with the action issued, run forward until a player has an idle unit. A
   combination seen before is descended into, and step 1 repeats there;
3. from the new (or a terminal, or a ``max_depth``-deep) node, play
   ``lookahead`` cycles with the playout policy for both players (default
   RandomBiased), score the end with the evaluation function (default
   SimpleSqrtEvaluationFunction3, for the searching player) times
   ``0.99 ** (cycles since the root / 10)``, and add the value to every node on
   the path and to the local bandit of every unit action on it.

The decision is the root child visited most often (the first such), or no
action when the search made none. Parameters and defaults are microRTS's:
``lookahead=100``, ``max_depth=10``, ``epsilon_l=0.3``, ``epsilon_g=0.0``,
``epsilon_0=0.4``, ``time_budget=0.1`` seconds, no iteration budget,
``force_exploration=True``. Nodes of the player to move first are the
searching player's when both have idle units. Budgets and the fog rule are
those of :class:`~agents.search.base.SearchPolicy`.

The tree holds the engine's own copies of the game, one per node; a new tree
is grown for every decision. Every draw comes from ``self.rng``.
"""

from __future__ import annotations

import random

from agents.search.actions import PlayerAction, unit_choices
from agents.search.base import SearchPolicy
from agents.search.evaluation import EvaluationFunction
from agents.search.forward import advance_to_decision, play_out
from agents.search.playout import PlayoutPolicy
from beclone.engine.actions import UnitAction
from beclone.engine.game import GameState
from beclone.engine.legal import ResourceUsage

DISCOUNT = 0.99  # per 10 cycles of look-ahead


class Node:
    """A tree node: a state in which ``player`` is to move (``player`` -1: the game is over).

    Per idle unit ``i`` of the player to move: ``uids[i]``, ``actions[i]`` and
    their ``usages[i]``, and the local bandit ``visits[i][k]``/``values[i][k]``
    of its action ``k``. ``code`` is the tuple of action indices that led here
    from ``parent``, ``pa`` the same player action as ``(unit_id, action)``
    pairs in issue order.
    """

    __slots__ = (
        "gs",
        "parent",
        "depth",
        "player",
        "maximizing",
        "uids",
        "actions",
        "usages",
        "visits",
        "values",
        "base",
        "money",
        "children",
        "by_code",
        "code",
        "pa",
        "count",
        "total",
    )

    def __init__(self, gs: GameState, parent: Node | None, max_player: int):
        self.gs = gs
        self.parent = parent
        self.depth = 0 if parent is None else parent.depth + 1
        self.children: list[Node] = []
        self.by_code: dict[tuple[int, ...], Node] = {}
        self.code: tuple[int, ...] = ()
        self.pa: PlayerAction = []
        self.count = 0
        self.total = 0.0
        if not advance_to_decision(gs):
            self.player = -1
            self.maximizing = True
            return
        p = max_player if gs.idle_count(max_player) else 1 - max_player
        self.player = p
        self.maximizing = p == max_player
        choices = unit_choices(gs, p)
        self.uids = [c.unit.id for c in choices]
        self.actions = [c.actions for c in choices]
        self.usages = [c.usages for c in choices]
        self.visits = [[0] * len(c.actions) for c in choices]
        self.values = [[0.0] * len(c.actions) for c in choices]
        self.base: ResourceUsage = gs.resource_usage()
        self.money = tuple(gs.res)

    @property
    def terminal(self) -> bool:
        return self.player < 0

    def mean(self) -> float:
        return self.total / self.count if self.count else 0.0


def _weighted(rng: random.Random, weights: list[float]) -> int:
    """An index drawn with the weights as relative probabilities; uniform when they sum to 0."""
    total = sum(weights)
    if total == 0:
        return rng.randrange(len(weights))
    x = rng.random() * total
    acc = 0.0
    for i, w in enumerate(weights):
        acc += w
        if acc >= x:
            return i
    return len(weights) - 1


class NaiveMCTS(SearchPolicy):
    """Monte Carlo tree search with naive sampling (see the module docstring)."""

    name = "NaiveMCTS"

    def __init__(
        self,
        time_budget: float | None = 0.1,
        iterations: int | None = None,
        lookahead: int = 100,
        max_depth: int = 10,
        epsilon_l: float = 0.3,
        epsilon_g: float = 0.0,
        epsilon_0: float = 0.4,
        playout: str | PlayoutPolicy = "RandomBiased",
        evaluation: str | EvaluationFunction = "SimpleSqrtEvaluationFunction3",
        force_exploration: bool = True,
        seed: int | None = None,
    ):
        super().__init__(time_budget, iterations, lookahead, playout, evaluation, seed)
        for key, eps in (("epsilon_l", epsilon_l), ("epsilon_g", epsilon_g), ("epsilon_0", epsilon_0)):
            if not (isinstance(eps, int | float) and 0 <= eps <= 1):
                raise ValueError(f"{key} must be a probability between 0 and 1, not {eps!r}")
        if not (isinstance(max_depth, int) and max_depth >= 0):
            raise ValueError(f"max_depth must be a non-negative integer, not {max_depth!r}")
        self.max_depth = max_depth
        self.epsilon_l = float(epsilon_l)
        self.epsilon_g = float(epsilon_g)
        self.epsilon_0 = float(epsilon_0)
        self.force_exploration = bool(force_exploration)
        self.tree: Node | None = None

    # ------------------------------------------------------------------ search
    def search(self, gs: GameState, player: int) -> PlayerAction:
        root = self.tree = Node(gs, None, player)
        if root.terminal:
            return []
        t0 = gs.time
        rng = self.rng
        playout = self.playout
        evaluate = self.evaluation.evaluate
        lookahead = self.lookahead
        opponent = 1 - player
        budget = self.budget
        deadline = budget.deadline
        while True:
            leaf = self._select(root, player)
            g = leaf.gs.clone()
            playout.begin(g, rng)
            until = g.time + lookahead
            if not play_out(g, playout, until, deadline) and g.time < until:
                break  # cut short by the time budget
            value = evaluate(player, opponent, g) * DISCOUNT ** ((g.time - t0) / 10.0)
            self._backup(leaf, value)
            if budget.spent():
                break
        return self.best(root)

    def clone(self) -> NaiveMCTS:
        """A fresh copy for another game (without the last decision's tree)."""
        tree, self.tree = self.tree, None
        try:
            return super().clone()
        finally:
            self.tree = tree

    @staticmethod
    def best(root: Node) -> PlayerAction:
        """The player action of the root's most visited child (the first of equals); [] without children."""
        best = None
        for c in root.children:
            if best is None or c.count > best.count:
                best = c
        return list(best.pa) if best is not None else []

    def _select(self, node: Node, max_player: int) -> Node:
        rng = self.rng
        while True:
            if node.player < 0 or node.depth >= self.max_depth:
                return node
            if node.children and rng.random() >= self.epsilon_0:
                node = self._exploit(node)
                continue
            code, pa = self._sample(node)
            child = node.by_code.get(code)
            if child is None:
                g = node.gs.clone()
                g.issue(node.player, pa)
                child = Node(g, node, max_player)
                child.code = code
                child.pa = pa
                node.children.append(child)
                node.by_code[code] = child
                return child
            node = child

    def _exploit(self, node: Node) -> Node:
        """The global bandit: the child with the best mean for the node's player, ``epsilon_g``-greedy."""
        children = node.children
        if self.epsilon_g > 0 and self.rng.random() < self.epsilon_g:
            return children[self.rng.randrange(len(children))]
        best = children[0]
        bm = best.total / best.count
        if node.maximizing:
            for c in children:
                m = c.total / c.count
                if m > bm:
                    best, bm = c, m
        else:
            for c in children:
                m = c.total / c.count
                if m < bm:
                    best, bm = c, m
        return best

    def _distribution(self, node: Node, i: int) -> list[float]:
        """Unit ``i``'s local bandit as draw weights: ``epsilon_l``-greedy, untried actions first."""
        visits = node.visits[i]
        n = len(visits)
        el = self.epsilon_l
        share = el / n
        if 0 in visits:
            if self.force_exploration:
                return [share if v == 0 else 0.0 for v in visits]
            return [share] * n
        values = node.values[i]
        best = 0
        bm = values[0] / visits[0]
        if node.maximizing:
            for k in range(1, n):
                m = values[k] / visits[k]
                if m > bm:
                    best, bm = k, m
        else:
            for k in range(1, n):
                m = values[k] / visits[k]
                if m < bm:
                    best, bm = k, m
        weights = [share] * n
        weights[best] = (1 - el) + share
        return weights

    def _sample(self, node: Node) -> tuple[tuple[int, ...], list[tuple[int, UnitAction]]]:
        """A player action from the local bandits, consistent with the node's reservations: (code, pairs)."""
        rng = self.rng
        n = len(node.uids)
        left = list(range(n))
        codes = [0] * n
        pa: list[tuple[int, UnitAction]] = []
        ledger = node.base.copy()
        money = node.money
        p = node.player
        while left:
            i = left.pop(rng.randrange(len(left)))
            weights = self._distribution(node, i)
            usages = node.usages[i]
            k = _weighted(rng, weights)
            cell, cost = usages[k]
            if not ledger.try_fit(cell, cost, p, money):
                # draw again among the unit's other actions until one fits (wait always does)
                ks = list(range(len(weights)))
                while True:
                    j = ks.index(k)
                    del ks[j]
                    del weights[j]
                    k = ks[_weighted(rng, weights)]
                    cell, cost = usages[k]
                    if ledger.try_fit(cell, cost, p, money):
                        break
            codes[i] = k
            pa.append((node.uids[i], node.actions[i][k]))
        return tuple(codes), pa

    @staticmethod
    def _backup(leaf: Node, value: float) -> None:
        node: Node | None = leaf
        child: Node | None = None
        while node is not None:
            node.total += value
            node.count += 1
            if child is not None:
                visits = node.visits
                values = node.values
                for i, k in enumerate(child.code):
                    visits[i][k] += 1
                    values[i][k] += value
            child = node
            node = node.parent
