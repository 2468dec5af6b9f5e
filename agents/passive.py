"""PassiveAI: gives ``wait(10)`` to every idle own unit, forever (the paper's "Idle")."""

from __future__ import annotations

from beclone.engine.actions import NONE, UnitAction
from beclone.engine.view import View
from beclone.policy import Policy

_WAIT10 = UnitAction(NONE, 10)


class PassiveAI(Policy):
    """Never harvests, trains or fights."""

    name = "PassiveAI"
    acts_only_when_idle = True

    def act(self, view: View) -> list[tuple[int, UnitAction]]:
        me = view.player
        return [(u.id, _WAIT10) for u in view.units if u.player == me and view.is_idle(u)]
