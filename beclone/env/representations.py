"""The representation protocol, its base class and the one factory every face builds representations with.

A representation turns a game into what a learner sees (observation planes and
action masks) and turns the learner's action vectors back into unit commands.
Every face (``parallel_env``, ``VecEnv``, demonstrations, checkpoints) asks its
representation through the same methods, :class:`Representation`:

======================================  ==========================================================
 member                                  what
======================================  ==========================================================
 ``name``, ``version``                   identify the layout (stored with datasets and checkpoints)
 ``width``, ``height``, ``partial``      the board it was built for; partial observability
 ``observation_shape``                   shape of one observation (float32 planes)
 ``action_nvec``                         the ``MultiDiscrete`` of one action vector
 ``mask_size``                           entries of the flat mask, ``sum(action_nvec)``
 ``per_cell``                            True when an action vector holds a block of entries per
                                         board cell (GridNet); False when it commands one unit
 ``action_type_names``                   the names of the action types a command can have
 ``wants_idle_units``                    whether ``write_masks`` reads the players' idle units
 ``describe()``                          a JSON-able description (name, version, sizes, options)
 ``observe(gs, player, out=None)``       one observation
 ``flat_mask(gs, player, out=None)``     one flat bool mask (every component's entries, joined)
 ``masks(gs, player)``                   the same as a tuple of int8 arrays, one per component
 ``encode(gs, player, unit_id, action)`` the action vector commanding a unit, or None
 ``decode_counted(gs, player, action)``  the ``(unit_id, UnitAction)`` commands of an action vector
                                         and how many of its parts were dropped as invalid
 ``decode(gs, player, action)``          the commands alone
 ``write_observations(obs, jobs)``       the runners' batched, incremental side (see
 ``write_masks(masks, jobs)``            :mod:`beclone.env.rows`); :class:`BaseRepresentation`
 ``read_actions(actions, seats)``        implements them with the per-row methods above, the
 ``read_action(action, seat)``           built-in layouts with faster versions that give the same
 ``decode_prepared(gs, player, p, seat)`` results
======================================  ==========================================================

:class:`BaseRepresentation` holds what the layouts share: board-size checks,
the seat flip of ``rotate``, observations as one-hot planes of the five unit
features (:mod:`beclone.env.features`), the flat mask from ``mask_indices``,
the tuple mask and ``decode``. A layout of your own subclasses it (or
implements the protocol from scratch) and plugs in the way a bot does:

==========================  =============================================================
 spec                        what :func:`make_representation` builds
==========================  =============================================================
 ``"global"``                :class:`~beclone.env.global_repr.GlobalRepresentation`
 ``"gridnet"``               :class:`~beclone.env.gridnet.GridnetRepresentation`
 ``"pkg.module:Class"``      ``Class(width, height, **options)`` from an importable module
 ``"path/to/file.py:Class"`` the same from a Python file
 a class                     ``cls(width, height, **options)``
 an object                   used as it is (it must fit the board; no options)
==========================  =============================================================
"""

from __future__ import annotations

from typing import Any, Protocol, runtime_checkable

import numpy as np

from beclone.config import ConfigError
from beclone.engine.game import GameState
from beclone.env.features import empty_template, update_observations, write_observation

BUILTIN = {
    "global": "beclone.env.global_repr:GlobalRepresentation",
    "gridnet": "beclone.env.gridnet:GridnetRepresentation",
}

#: What :func:`make_representation` checks an object for (the members of :class:`Representation`).
MEMBERS = (
    "name",
    "version",
    "width",
    "height",
    "partial",
    "observation_shape",
    "action_nvec",
    "mask_size",
    "per_cell",
    "action_type_names",
    "wants_idle_units",
    "describe",
    "observe",
    "flat_mask",
    "masks",
    "encode",
    "decode_counted",
    "decode",
    "write_observations",
    "write_masks",
    "read_actions",
    "read_action",
    "decode_prepared",
)


class RepresentationError(ConfigError):
    """A representation spec that does not resolve, or an object that is not a representation (a bad setting)."""


@runtime_checkable
class Representation(Protocol):
    """The methods every representation has (see the module docstring)."""

    name: str
    version: int
    width: int
    height: int
    partial: bool
    observation_shape: tuple[int, ...]
    action_nvec: np.ndarray
    mask_size: int
    per_cell: bool
    action_type_names: tuple[str, ...]
    wants_idle_units: bool

    def describe(self) -> dict: ...

    def observe(self, gs: GameState, player: int, out: np.ndarray | None = None) -> np.ndarray: ...

    def flat_mask(self, gs: GameState, player: int, out: np.ndarray | None = None) -> np.ndarray: ...

    def masks(self, gs: GameState, player: int) -> tuple[np.ndarray, ...]: ...

    def encode(self, gs: GameState, player: int, unit_id: int, action) -> np.ndarray | None: ...

    def decode_counted(self, gs: GameState, player: int, action) -> tuple[list, int]: ...

    def decode(self, gs: GameState, player: int, action) -> list: ...

    def write_observations(self, obs: np.ndarray, jobs: list) -> None: ...

    def write_masks(self, masks: np.ndarray, jobs: list) -> None: ...

    def read_actions(self, actions: np.ndarray, seats: list) -> list: ...

    def read_action(self, action: Any, seat) -> Any: ...

    def decode_prepared(self, gs: GameState, player: int, prepared: Any, seat) -> tuple[list, int]: ...


class BaseRepresentation:
    """What the representations share (see the module docstring); subclasses set the layout in ``__init__``.

    A subclass calls ``super().__init__(width, height, ...)``, sets
    ``action_nvec`` (and with it :attr:`mask_size`), calls :meth:`_set_planes`
    for one-hot feature planes (or overrides :meth:`observe` and leaves
    ``observation_shape`` its own), and implements ``mask_indices`` (or
    :meth:`flat_mask`), ``encode``, ``decode_counted`` and ``describe``.
    """

    name = ""
    version = 1
    #: True when an action vector holds a block per board cell (GridNet); False when it commands one unit
    per_cell = False
    #: the names of the action types a command can have
    action_type_names: tuple[str, ...] = ()
    #: whether :meth:`write_masks` reads each player's idle units from the jobs (else they are ``None``)
    wants_idle_units = False
    #: the seat whose egocentric view shows resource piles as "self" (gym-microrts 0.6.0's GridNet), or -1
    pile_self_seat = -1

    def __init__(
        self, width: int, height: int, *, egocentric: bool = True, rotate: bool = False, partial: bool = False
    ):
        if width < 1 or height < 1:
            raise ValueError(
                f"{self.name or type(self).__name__} representation: width and height must be positive, "
                f"not {width}x{height}"
            )
        self.width, self.height = int(width), int(height)
        self.n_cells = self.width * self.height
        self.egocentric = bool(egocentric)
        self.rotate = bool(rotate)
        self.partial = bool(partial)
        self._template: np.ndarray | None = None
        self.observation_shape: tuple[int, ...] = ()
        self.action_nvec = np.zeros(0, dtype=np.int64)

    @property
    def mask_size(self) -> int:
        """Entries of the flat mask, ``sum(action_nvec)``."""
        return int(self.action_nvec.sum())

    def _set_planes(self, offsets, tops, n_planes: int) -> None:
        """Observations as one-hot planes of the five unit features: group ``g`` starts at ``offsets[g]``
        and its values are clipped at ``tops[g]`` (an empty cell sets each group's first plane)."""
        self._offsets = np.asarray(offsets, dtype=np.int64)
        self._tops = np.asarray(tops, dtype=np.int64)
        self._template = empty_template(self.n_cells, n_planes, [int(o) for o in self._offsets])
        self.observation_shape = (self.height, self.width, int(n_planes))

    def _flipped(self, player: int) -> bool:
        """Whether ``player`` sees the board turned 180 degrees (``rotate`` and seat 1)."""
        return self.rotate and player == 1

    # ---------------------------------------------------------- one row at a time
    def observe(self, gs: GameState, player: int, out: np.ndarray | None = None) -> np.ndarray:
        """The observation of ``player`` (written into ``out``, C-contiguous, when given)."""
        return write_observation(self, gs, player, out)

    def mask_indices(self, gs: GameState, player: int, base: int = 0, out: list | None = None) -> list[int]:
        """The set entries of :meth:`flat_mask`, offset by ``base``, appended to ``out``."""
        raise NotImplementedError(f"{type(self).__name__} implements neither mask_indices nor flat_mask")

    def flat_mask(self, gs: GameState, player: int, out: np.ndarray | None = None) -> np.ndarray:
        """``(mask_size,)`` bool: every component's mask, joined."""
        if out is None:
            out = np.zeros(self.mask_size, dtype=bool)
        else:
            out.fill(0)
        idx = self.mask_indices(gs, player)
        if idx:
            out[idx] = True
        return out

    def masks(self, gs: GameState, player: int) -> tuple[np.ndarray, ...]:
        """One int8 array per action component (the layout gymnasium's ``MultiDiscrete.sample(mask=)`` takes)."""
        return tuple(np.split(self.flat_mask(gs, player).astype(np.int8), np.cumsum(self.action_nvec)[:-1]))

    def decode(self, gs: GameState, player: int, action) -> list:
        """The ``(unit_id, UnitAction)`` commands an action vector stands for."""
        return self.decode_counted(gs, player, action)[0]

    # ---------------------------------------------------------- the runners' side
    def write_observations(self, obs: np.ndarray, jobs: list) -> None:
        """Bring the rows of ``jobs`` up to date in ``obs`` (see :meth:`beclone.env.rows.Rows.write`).

        With feature planes, cell by cell from the unit table each row showed
        (:func:`beclone.env.features.update_observations`); otherwise each row
        afresh with :meth:`observe`.
        """
        if self._template is None:
            for gs, seats, _table, _idle in jobs:
                for s in seats:
                    self.observe(gs, s.seat, obs[s.row])
            return
        rows = []
        for gs, seats, table, _idle in jobs:
            for s in seats:
                rows.append((s, table if table is not None else _seat_table(gs, s.seat, self.partial)))
        update_observations(self, obs, rows)

    def write_masks(self, masks: np.ndarray, jobs: list) -> None:
        """Write the flat masks of the rows of ``jobs`` into ``masks`` (each row afresh)."""
        for gs, seats, _table, _idle in jobs:
            for s in seats:
                self.flat_mask(gs, s.seat, masks[s.row])

    def read_actions(self, actions: np.ndarray, seats: list) -> list:
        """Per seat row, what :meth:`decode_prepared` takes of that row of ``actions`` ``(rows, len(nvec))``."""
        return [self.read_action(actions[s.row], s) for s in seats]

    def read_action(self, action: Any, seat) -> Any:
        """What :meth:`decode_prepared` takes of one agent's action (anything: a bad action is counted there)."""
        return action

    def decode_prepared(self, gs: GameState, player: int, prepared: Any, seat) -> tuple[list, int]:
        """:meth:`decode_counted` of what :meth:`read_action` kept, for a row whose masks are up to date.

        A runner that reads the game only after the cycle may be given fewer
        commands than ``decode_counted`` lists (the built-in layouts leave out
        waits of one cycle, which change nothing); the counts are the same.
        """
        return self.decode_counted(gs, player, prepared)


def _seat_table(gs: GameState, seat: int, partial: bool) -> list:
    from beclone.env.features import unit_table

    return unit_table(gs, seat, partial)


def check_representation(obj: Any, spec: str = "") -> None:
    """Raise :class:`RepresentationError` unless ``obj`` has every member of :class:`Representation`."""
    missing = [m for m in MEMBERS if getattr(obj, m, None) is None]
    if missing:
        raise RepresentationError(
            f"representation {spec or type(obj).__name__!r} lacks {', '.join(missing)} (a representation has the "
            "members of beclone.env.representations.Representation; subclass BaseRepresentation to get most of them)"
        )


def resolve(spec: str) -> type:
    """The class a representation spec names (a built-in name, ``module:Class`` or ``file.py:Class``)."""
    from beclone.policy import PolicyError
    from beclone.policy import resolve as resolve_spec

    if not isinstance(spec, str) or not spec.strip():
        raise RepresentationError(f"representation spec must be a non-empty string, got {spec!r}")
    spec = spec.strip()
    target = BUILTIN.get(spec, spec)
    if ":" not in target or target.startswith("checkpoint:"):
        raise RepresentationError(
            f"representation must be one of {sorted(BUILTIN)}, a 'module:Class' or 'path/to/file.py:Class' spec, "
            f"a class or an object, not {spec!r}"
        )
    try:
        # the same loader as a bot's spec: module:Class or path/to/file.py:Class, nothing evaluated
        return resolve_spec(target)
    except PolicyError as e:
        raise RepresentationError("representation" + str(e).removeprefix("policy")) from None


def make_representation(spec: Any, width: int, height: int, **options: Any):
    """The representation a spec names, for a ``width`` x ``height`` board (see the module docstring)."""
    if isinstance(spec, str):
        cls = resolve(spec)
        label = spec
    elif isinstance(spec, type):
        cls, label = spec, spec.__name__
    else:
        check_representation(spec)
        if options:
            raise RepresentationError(
                f"representation {type(spec).__name__!r} is an object already; options {sorted(options)} cannot "
                "be applied to it (pass its class or a spec instead)"
            )
        if (spec.width, spec.height) != (width, height):
            raise RepresentationError(
                f"representation {type(spec).__name__!r} was built for {spec.width}x{spec.height}, the board is "
                f"{width}x{height}"
            )
        return spec
    try:
        rep = cls(width, height, **options)
    except TypeError as e:
        raise RepresentationError(f"representation {label!r}: bad options {options} ({e})") from None
    check_representation(rep, label)
    return rep
