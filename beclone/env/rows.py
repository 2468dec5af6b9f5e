"""The incremental observation and mask machinery that every env face shares: agent rows kept up to date.

A runner (``parallel_env``'s one game, ``VecEnv``'s N games) owns one
:class:`Rows`: a float32 observation buffer ``(rows, *observation_shape)`` and
a bool mask buffer ``(rows, mask_size)``, one row per learning seat, plus a
:class:`SeatRow` per row remembering what the row shows. After a cycle, the
runner passes the games in which something happened to :meth:`Rows.write`;
the rows of other games are left as they are, and stay exact (a game in which
nothing was issued and nothing finished looks exactly as before).

What a write costs is proportional to what changed:

* the unit table of a game (``(cell, hp, res, owner, type, action)`` per
  unit) and both players' idle units are read in one pass, shared by the
  game's rows (:func:`beclone.env.features.table_and_idle`);
* observations are updated cell by cell against the table each row showed
  (:meth:`~beclone.env.representations.BaseRepresentation.write_observations`);
* masks are written by the representation
  (:meth:`~beclone.env.representations.BaseRepresentation.write_masks`):
  GridNet's live only in the cells of idle units, each cell's 78 entries one
  row of a table of patterns met so far, remembered per unit with what they
  were read from; of the cells set last time those no longer set are cleared,
  and the cells whose pattern changed are copied in.
  GridNet also keeps each row's idle units and their cells in ``SeatRow.idle``,
  so that the next step reads the actions of those cells only
  (``read_actions``/``decode_prepared``).

``tests/env/test_rollout_digest.py`` pins fixed-seed rollouts recorded from
the straightforward implementation; ``tests/env/test_fast_paths.py`` checks
every row against observations and masks built afresh.
"""

from __future__ import annotations

import numpy as np

from beclone.engine.game import GameState
from beclone.env.features import table_and_idle, unit_table


class SeatRow:
    """One row of a runner: the seat it shows, and what the incremental writers remember of it.

    ``shown`` is the unit table the observation row shows (None: unknown);
    ``mask_at`` what a representation remembers of the mask cells it set
    last time (None: unknown); ``idle`` what the representation kept for decoding the next
    action (GridNet: the idle units and their cells); ``cache`` the
    representation's per-game memo (emptied with every new game).
    """

    __slots__ = ("row", "seat", "shown", "mask_at", "idle", "cache")

    def __init__(self, row: int, seat: int):
        self.row = row
        self.seat = seat
        self.forget()

    def forget(self) -> None:
        """Nothing is known of the row any more: it is written whole next time."""
        self.shown = None
        self.mask_at = None
        self.new_game()

    def new_game(self) -> None:
        """A new game starts in this row (the buffers still show the old one, and are updated from it)."""
        self.idle = None
        self.cache = {}


class Rows:
    """Observation and mask buffers of ``len(seats)`` agent rows, written incrementally (see the module doc)."""

    def __init__(self, representation, seats: list[SeatRow]):
        self.representation = representation
        self.seats = seats
        n = len(seats)
        self.obs = np.zeros((n, *representation.observation_shape), dtype=np.float32)
        self.masks = np.zeros((n, representation.mask_size), dtype=bool)

    def forget(self) -> None:
        """Every row is written whole next time."""
        for s in self.seats:
            s.forget()

    def write(self, games: list[tuple[GameState, list[SeatRow]]]) -> None:
        """Bring the rows of these games (each with its seat rows) up to date with the games."""
        if not games:
            return
        rep = self.representation
        partial = rep.partial
        idle_too = rep.wants_idle_units
        jobs = []
        for gs, seats in games:
            if not seats:
                continue
            if partial:
                jobs.append((gs, seats, None, None))
            elif idle_too:
                table, idle = table_and_idle(gs)
                jobs.append((gs, seats, table, idle))
            else:
                jobs.append((gs, seats, unit_table(gs), None))
        if jobs:
            rep.write_observations(self.obs, jobs)
            rep.write_masks(self.masks, jobs)
