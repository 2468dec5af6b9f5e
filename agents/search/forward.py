"""The forward model of the searches: the copies they play on and how they play them forward.

A search never touches the real game. It starts from :func:`search_state`, a
copy of what the deciding player sees (``View.game_copy()``: the whole state
under full observability; only the own and visible units, with their pending
actions, under fog), and from then on works on ``GameState.clone()`` copies of
that copy. The engine's own ``issue`` and ``cycle`` play them forward, so a
look-ahead follows exactly the rules of a real game.

:func:`advance_to_decision` runs the clock until some player has an idle unit
(microRTS's search nodes do this on creation); :func:`play_out` plays both
players with a playout policy until a cycle limit or game over (microRTS's
``simulate``). Both skip the cycles in which nobody is idle and no action
finishes (``GameState.skip_quiet_cycles``), which leaves the same state as
cycling through them one by one.
"""

from __future__ import annotations

import time

from agents.search.playout import PlayoutPolicy
from beclone.engine.game import GameState
from beclone.engine.view import View

_FAR = 1 << 40


def search_state(view: View) -> GameState:
    """A copy of the game as the view's player sees it, for a search to own and change."""
    return view.game_copy()


def can_act(gs: GameState, player: int) -> bool:
    """Whether ``player`` has an idle unit (microRTS's ``canExecuteAnyAction``)."""
    return gs.idle_count(player) > 0


def advance_to_decision(gs: GameState) -> bool:
    """Cycle ``gs`` until a player has an idle unit; False when the game ends first (or is over already)."""
    while not gs.gameover():
        if gs.idle_count(0) or gs.idle_count(1):
            return True
        gs.skip_quiet_cycles(gs.time + _FAR)
        gs.cycle()
    return False


def play_out(gs: GameState, playout: PlayoutPolicy, until: int, deadline: float | None = None) -> bool:
    """Play ``gs`` forward with ``playout`` for both players until cycle ``until`` or game over; whether it is over.

    Each cycle, a player with an idle unit is asked for its actions (player 0
    first, then player 1, who sees player 0's new reservations), they are
    issued, and the cycle runs. At least one cycle runs, as in the reference.
    With ``deadline`` (a ``time.perf_counter()`` value) the playout also stops
    after the first cycle that ends past it; the caller sees that it was cut
    short by ``gs.time < until`` on a game that is not over.
    """
    clock = time.perf_counter
    issue = gs.issue
    idle = gs.idle_count
    actions = playout.actions
    stop = until - 1
    while True:
        if idle(0):
            pa = actions(gs, 0)
            if pa:
                issue(0, pa)
        if idle(1):
            pa = actions(gs, 1)
            if pa:
                issue(1, pa)
        if not (idle(0) or idle(1)) and gs.time < stop:
            gs.skip_quiet_cycles(stop)
        if gs.cycle() or gs.time >= until or (deadline is not None and clock() > deadline):
            return gs.gameover()
