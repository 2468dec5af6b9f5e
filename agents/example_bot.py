"""A bot to copy: bases train workers, the first worker gathers, everyone else attacks.

Copy this file, rename the class, and play it with
``python3 -m beclone play 8x8/basesWorkers8x8.xml --p0 path/to/my_bot.py:MyBot --p1 WorkerRush``.
A policy only needs ``reset(player, view)`` and ``act(view)``; the base class
adds a name, ``clone()`` and a seeded ``self.rng``.
"""

from beclone.engine.actions import ATTACK, DX, DY, HARVEST, MOVE, PRODUCE, RETURN, wait
from beclone.policy import Policy


class ExampleBot(Policy):
    """Example: bases train workers, the first worker gathers, the rest attack the nearest enemy."""

    name = "ExampleBot"

    def act(self, view):
        actions = []
        mine = view.my_units()
        workers = [u.id for u in mine if u.type.can_harvest]
        for u in mine:
            if not view.is_idle(u):
                continue  # busy units keep doing what they do
            legal = view.legal_actions(u)  # what the rules allow right now; the last one is wait(10)
            if not u.type.can_move:  # a building: train a worker whenever it can
                choice = next((a for a in legal if a.type == PRODUCE and a.unit_type == "Worker"), None)
            elif u.id == workers[0]:  # the first worker: harvest or return when next to it, else walk there
                goals = [b for b in mine if b.type.is_stockpile] if u.resources else view.resource_units()
                choice = first(legal, RETURN, HARVEST) or step(u, goals, legal)
            else:  # everyone else: hit what is in range, else walk to the nearest enemy
                choice = first(legal, ATTACK) or step(u, view.enemy_units(), legal)
            actions.append((u.id, choice or wait(10)))
        return actions


def first(legal, *types):
    """The first legal action of one of these types, or None."""
    return next((a for a in legal if a.type in types), None)


def step(u, targets, legal):
    """The legal move that ends nearest (Manhattan) to the nearest target, or None."""
    if not targets:
        return None
    t = min(targets, key=lambda o: abs(o.x - u.x) + abs(o.y - u.y))
    moves = [a for a in legal if a.type == MOVE]
    return min(moves, key=lambda a: abs(u.x + DX[a.parameter] - t.x) + abs(u.y + DY[a.parameter] - t.y), default=None)
