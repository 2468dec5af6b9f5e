"""A fast batched runner: N games at once, rows of observations, masks and rewards, self-play or vs bots.

Each game contributes one row per learning seat: vs a bot (``opponent`` a
policy spec or object) one row, the learner's seat; in self-play
(``opponent=None``) two rows, seat 0 then seat 1. The seat and the game of
every row are recorded in :attr:`VecEnv.seats` and :attr:`VecEnv.env_index`;
nothing relies on a row's parity.

=================  ==================================  ============================================
 name               shape                               meaning
=================  ==================================  ============================================
 obs                ``(num_rows, *obs_shape)``          float32, the representation's observation
 masks              (num_rows, sum(action_nvec))        bool, the flat mask of every component
 actions            (num_rows, len(action_nvec))        int, one action vector per row
 rewards            (num_rows,)                         float32, weighted sum of the components
 dones              (num_rows,)                         bool, the row's game ended (and was reset)
 infos              dict                                ``reward_components`` (num_rows, n_components),
                                                        ``invalid`` (num_rows,) commands dropped or
                                                        illegal, ``truncated`` (num_rows,) ended by the
                                                        cycle limit, ``learning`` (num_rows,) rows
                                                        whose actions are used, ``episodes`` a list of
                                                        dicts for the games that ended this step
=================  ==================================  ============================================

One step is one game cycle, as in :func:`beclone.env.parallel_env`: the
learners' actions are decoded (gym-microrts order: seat 0 is decoded and
issued first, then seat 1 sees seat 0's reservations), a bot acts on its
:class:`~beclone.engine.view.View` of the same state before anything is
issued, player 0's actions are issued first, then the game cycles. A game
that ends (elimination or the cycle limit) is reset at once; the returned
observation is the new game's first one, and ``episodes`` holds the ended
game's record: ``row, env, seat, return, length, winner, harvested, returned,
first_harvest_cycle, first_return_cycle (-1 when none), reward_components``
(totals by name), plus ``truncated`` and ``invalid``.

``obs``, ``masks``, ``rewards``, ``dones`` and the arrays in ``infos`` are
the runner's own buffers, rewritten in place by the next step (the rows of a
game in which nothing was issued and nothing finished are left as they are:
they are still exact). Copy what you keep and do not write into them.

How a step stays cheap, with results identical to building everything
afresh (``tests/env/test_rollout_digest.py`` pins fixed-seed rollouts):

* observations are updated cell by cell: each row remembers the unit table
  it shows, and only the cells whose entry left or arrived are rewritten
  (:func:`beclone.env.features.update_observations`);
* GridNet masks live only in the cells of idle units: each cell's 78 entries
  are one row of a table of patterns met so far, remembered per unit with
  what they were read from (cell, carried resources, neighbouring units,
  money); the cells set last time are cleared, the new ones copied in;
* GridNet actions are read for all rows at once, only at the cells of the
  idle units found when the masks were written;
* a wait of at most one cycle (GridNet "none", the global representation's
  wait) reserves nothing, conflicts with nothing, earns nothing and is over
  before the next observation, so it is not issued at all;
* rewards, dones and counters are collected in Python and written once.

Game seeds: ``reset(seed)`` gives game ``i`` the seed ``seed + i`` for its
first episode and derives later episodes' seeds from ``(seed, i, episode)``,
so a run is reproducible from its seed.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from beclone.engine.game import EV_HARVEST, EV_RETURN, GameState
from beclone.engine.maps import GameMap, load_map
from beclone.engine.view import View
from beclone.env import rewards as R
from beclone.env.features import unit_table, update_observations
from beclone.policy import PolicyLike, check_policy, clone_policy, make_policy


def make_representation(name: str, width: int, height: int, **options: Any):
    """The representation called ``name`` ("global" or "gridnet") for a board of this size."""
    if name == "global":
        from beclone.env.global_repr import GlobalRepresentation

        return GlobalRepresentation(width, height, **options)
    if name == "gridnet":
        from beclone.env.gridnet import GridnetRepresentation

        return GridnetRepresentation(width, height, **options)
    raise ValueError(f"representation must be 'global' or 'gridnet', not {name!r}")


def _episode_seed(seed: int, env: int, episode: int) -> int:
    if episode == 0:
        return (seed + env) & 0x7FFFFFFF
    return int(np.random.SeedSequence([seed & 0xFFFFFFFF, env, episode]).generate_state(1)[0]) & 0x7FFFFFFF


def _as_policy(opponent: str | PolicyLike) -> PolicyLike:
    if isinstance(opponent, str):
        return make_policy(opponent)
    check_policy(opponent)
    return clone_policy(opponent)


class _Game:
    __slots__ = (
        "index",
        "map",
        "gs",
        "episode",
        "seed",
        "controllers",
        "next_controllers",
        "views",
        "rows",
        "ret",
        "invalid",
        "first_harvest",
        "first_return",
        "idle",
        "mask_cache",
    )


class VecEnv:
    """N games stepped together (see the module docstring for the layouts)."""

    def __init__(
        self,
        map: str | GameMap | Sequence[str | GameMap] = "4x4/baseTwoWorkersMaxResources4x4.xml",
        num_envs: int = 8,
        representation: str = "global",
        repr_options: dict | None = None,
        opponent: str | PolicyLike | None = "Idle",
        max_cycles: int = 2000,
        reward_weights: dict[str, float] | None = None,
        utt: int = 2,
        conflicts: str = "cancel-both",
        partial: bool = False,
        seed: int = 0,
        learner_seat: int = 0,
    ):
        if num_envs < 1:
            raise ValueError(f"VecEnv: num_envs must be at least 1, not {num_envs}")
        if max_cycles < 1:
            raise ValueError(f"VecEnv: max_cycles must be at least 1, not {max_cycles}")
        if learner_seat not in (0, 1):
            raise ValueError(f"VecEnv: learner_seat must be 0 or 1, not {learner_seat}")
        maps = [map] if isinstance(map, (str, GameMap)) else list(map)
        if not maps:
            raise ValueError("VecEnv: map must name at least one map")
        self.maps = [m if isinstance(m, GameMap) else load_map(m) for m in maps]
        w, h = self.maps[0].width, self.maps[0].height
        for m in self.maps[1:]:
            if (m.width, m.height) != (w, h):
                raise ValueError(
                    f"VecEnv: map {m.name!r} is {m.width}x{m.height} but {self.maps[0].name!r} is {w}x{h}; "
                    "all maps of one VecEnv must have the same size"
                )
        self.width, self.height = w, h
        self.num_envs = int(num_envs)
        self.max_cycles = int(max_cycles)
        self.utt = utt
        self.conflicts = conflicts
        self.partial = bool(partial)
        self.self_play = opponent is None
        self.learner_seat = learner_seat
        options = dict(repr_options or {})
        options.setdefault("partial", self.partial)
        self.representation = make_representation(representation, w, h, **options)
        self._gridnet = hasattr(self.representation, "mask_patterns")
        # A wait of at most one cycle reserves nothing, never conflicts, earns no reward and is over before
        # anything is observed: issuing it or not leaves the same game, so GridNet's "none" cells are not issued.
        self._skip_waits = self._gridnet and self.representation.noop_duration <= 1
        wait = getattr(self.representation, "_wait", None)  # the global representation's wait
        self._skip_wait = wait if wait is not None and wait.parameter <= 1 else None
        self.observation_shape = tuple(self.representation.observation_shape)
        self.action_nvec = np.array(self.representation.action_nvec)
        self.action_nvec.flags.writeable = False
        self.weights = R.weight_vector(reward_weights)
        self._zero_reward = 0.0
        self._dots: dict[bytes, float] = {}
        self._dots_weights = b""
        self.reward_names = R.REWARD_NAMES
        seats, env_index = [], []
        self.games: list[_Game] = []
        for i in range(self.num_envs):
            g = _Game()
            g.index = i
            g.map = self.maps[i % len(self.maps)]
            g.gs = None
            g.episode = 0
            g.seed = 0
            if self.self_play:
                g.controllers = [None, None]
                g.rows = [len(seats), len(seats) + 1]
                seats += [0, 1]
                env_index += [i, i]
            else:
                ctl: list[PolicyLike | None] = [None, None]
                ctl[1 - learner_seat] = _as_policy(opponent)
                g.controllers = ctl
                g.rows = [-1, -1]
                g.rows[learner_seat] = len(seats)
                seats.append(learner_seat)
                env_index.append(i)
            g.next_controllers = None
            self.games.append(g)
        self.seats = np.array(seats, dtype=np.int64)
        self.env_index = np.array(env_index, dtype=np.int64)
        self.num_rows = len(seats)
        n = self.num_rows
        self._obs = np.zeros((n, *self.observation_shape), dtype=np.float32)
        self._shown: list[list | None] = [None] * n  # per row, the unit table its observation shows
        self._mask_at: list[list | None] = [None] * n  # per row (GridNet), the mask cells it has set
        self._masks = np.zeros((n, self.representation.mask_size), dtype=bool)
        self._rewards = np.zeros(n, dtype=np.float32)
        self._dones = np.zeros(n, dtype=bool)
        self._trunc = np.zeros(n, dtype=bool)
        self._comp = np.zeros((n, R.N_COMPONENTS), dtype=np.float32)
        self._invalid = np.zeros(n, dtype=np.int64)
        self._acc = np.zeros((n, R.N_COMPONENTS), dtype=np.float64)  # per row, the episode's component totals
        self._learning: np.ndarray | None = None  # cached :attr:`learning`, None when controllers changed
        self._learning_buf = np.zeros(n, dtype=bool)
        self._seed = int(seed)
        self._started = False

    # ------------------------------------------------------------- control
    @property
    def learning(self) -> np.ndarray:
        """Per row: whether the row's seat is currently played by the learner (its actions are used)."""
        out = np.zeros(self.num_rows, dtype=bool)
        for g in self.games:
            for seat, row in enumerate(g.rows):
                if row >= 0:
                    out[row] = g.controllers[seat] is None
        return out

    def _learning_now(self) -> np.ndarray:
        if self._learning is None:
            self._learning = self.learning
        self._learning_buf[:] = self._learning
        return self._learning_buf

    def set_opponent(self, env_index: int, policy: str | PolicyLike | None) -> None:
        """Change who plays game ``env_index``'s non-learner seat from its next reset on.

        ``None`` (self-play VecEnv only) gives the seat back to the learner.
        In a self-play VecEnv the bot takes seat 1 and that row's actions are
        ignored (see :attr:`learning`).
        """
        if not 0 <= env_index < self.num_envs:
            raise IndexError(f"set_opponent: env_index {env_index} out of range 0..{self.num_envs - 1}")
        g = self.games[env_index]
        if self.self_play:
            g.next_controllers = [None, None if policy is None else _as_policy(policy)]
        else:
            if policy is None:
                raise ValueError(
                    "set_opponent: this VecEnv plays against bots (one row per game); None (self-play) "
                    "needs a VecEnv made with opponent=None"
                )
            ctl: list[PolicyLike | None] = [None, None]
            ctl[1 - self.learner_seat] = _as_policy(policy)
            g.next_controllers = ctl

    def _new_game(self, g: _Game) -> None:
        g.seed = _episode_seed(self._seed, g.index, g.episode)
        if g.next_controllers is not None:
            g.controllers = g.next_controllers
            g.next_controllers = None
            self._learning = None
        g.gs = gs = g.map.new_game(self.utt, self.conflicts, seed=g.seed)
        g.views = [None, None]
        for seat in (0, 1):
            pol = g.controllers[seat]
            if pol is not None:
                v = View(gs, seat, self.partial, seed=(g.seed * 2 + seat) & 0x7FFFFFFF)
                g.views[seat] = v
                pol.reset(seat, v)
        g.ret = [0.0, 0.0]
        g.invalid = [0, 0]
        g.first_harvest = [-1, -1]
        g.first_return = [-1, -1]
        g.idle = [None, None]
        g.mask_cache = ({}, {})

    def _write_rows(self, games: list[_Game]) -> None:
        """The observations and masks of these games' rows, in a few numpy operations for all of them.

        With GridNet, each learner seat's idle units (and the cells their
        actions are read from) are kept in ``g.idle`` for the next step's
        decoding: they stay exact as long as the game does not change.
        """
        rep = self.representation
        rows: list[int] = []
        tables: list[list] = []
        seats: list[int] = []
        gridnet = self._gridnet
        partial = self.partial
        midx: list[int] = []
        msize = rep.mask_size
        cell_rows: list[int] = []
        patterns: list[int] = []
        mask_at = self._mask_at
        whole: list[int] = []
        clear: list[int] = []
        if gridnet:
            if rep.forget_mask_patterns():
                for other in self.games:
                    other.mask_cache = ({}, {})
            hw = rep.n_cells
        for g in games:
            gs = g.gs
            if partial:
                shared = None
                idle = None
            elif gridnet:
                shared, idle = _table_and_idle(gs)
            else:
                shared = unit_table(gs)
            for seat, row in enumerate(g.rows):
                if row < 0:
                    continue
                rows.append(row)
                seats.append(seat)
                tables.append(shared if shared is not None else unit_table(gs, seat, True))
                if gridnet:
                    if idle is None:
                        units = rep.idle_units(gs, seat)
                        cells = rep.unit_cells(gs, seat, units)
                    else:  # (cell, unit) pairs: sorted by the observer's cell order, as idle_units does
                        pairs = idle[seat]
                        if rep._flipped(seat):
                            pairs.sort(reverse=True)
                            cells = [hw - 1 - c for c, _ in pairs]
                        else:
                            pairs.sort()
                            cells = [c for c, _ in pairs]
                        units = [u for _, u in pairs]
                    was = mask_at[row]
                    if was is None:
                        whole.append(row)
                    else:
                        clear += was
                    if units:
                        rb = row * hw
                        at = [rb + c for c in cells]
                        g.idle[seat] = (units, at)
                        mask_at[row] = at
                        cell_rows += at
                        patterns += rep.mask_patterns(gs, seat, units, g.mask_cache[seat])
                    else:
                        g.idle[seat] = None
                        mask_at[row] = []
                else:
                    rep.mask_indices(gs, seat, row * msize, midx)
        if not rows:
            return
        update_observations(rep, self._obs, rows, tables, seats, self._shown)
        if not gridnet:
            if len(rows) == self.num_rows:
                self._masks.fill(False)
            else:
                self._masks[rows] = False
            if midx:
                self._masks.reshape(-1)[midx] = True
            return
        # GridNet: only the cells of idle units hold mask entries; clear those set last time, set the new ones
        cells2d = self._masks.reshape(-1, msize // hw)
        if whole:
            self._masks[whole] = False
        if clear:
            cells2d[clear] = False
        if cell_rows:
            cells2d[cell_rows] = rep.mask_pattern_table[patterns]

    def _gridnet_entries(self, actions: np.ndarray) -> dict | None:
        """Per (game, seat) of a learner with idle units, the 7 action entries of each idle unit's cell.

        ``g.idle[seat]`` holds the units and the cells they are read from,
        counted over all rows (``row * n_cells + cell``).

        One fancy index over all rows; None when the actions are not integers
        (each row is then decoded on its own, as the representation does).
        """
        rep = self.representation
        if actions.dtype != np.int64:
            try:
                actions = actions.astype(np.int64)
            except (TypeError, ValueError):
                return None
        ci: list[int] = []
        spans = {}
        for g in self.games:
            ctl = g.controllers
            for seat in (0, 1):
                idle = g.idle[seat]
                if idle is not None and ctl[seat] is None:
                    cells = idle[1]
                    spans[g.index, seat] = (len(ci), len(ci) + len(cells))
                    ci += cells
        if not ci:
            return {}
        flat = actions.reshape(self.num_rows * rep.n_cells, 7)[ci].tolist()
        return {k: flat[a:b] for k, (a, b) in spans.items()}

    def reset(self, seed: int | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Start every game afresh; returns ``(obs, masks)`` (views of internal buffers, copy to keep)."""
        if seed is not None:
            self._seed = int(seed)
        for g in self.games:
            g.episode = 0
            self._new_game(g)
        self._shown = [None] * self.num_rows
        self._mask_at = [None] * self.num_rows
        self._acc.fill(0)
        self._write_rows(self.games)
        self._started = True
        return self._obs, self._masks

    # ---------------------------------------------------------------- step
    def step(self, actions: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict]:
        """Advance every game one cycle with one action vector per row."""
        if not self._started:
            raise RuntimeError("VecEnv.step called before reset()")
        actions = np.asarray(actions)
        if actions.shape != (self.num_rows, len(self.action_nvec)):
            raise ValueError(
                f"VecEnv.step: actions must have shape {(self.num_rows, len(self.action_nvec))}, not {actions.shape}"
            )
        rep = self.representation
        rewards, dones, trunc, comp, invalid = self._rewards, self._dones, self._trunc, self._comp, self._invalid
        comp.fill(0)
        n = self.num_rows
        rew_l = [0.0] * n
        done_l = [False] * n
        trunc_l = [False] * n
        inv_l = [0] * n
        ended_rows: list[int] = []
        episodes: list[dict] = []
        weights = self.weights
        changed: list[_Game] = []
        entries = self._gridnet_entries(actions) if self._gridnet else None
        values = None
        if entries is None and hasattr(rep, "decode_values"):
            try:
                values = actions.tolist()
            except (TypeError, ValueError):
                values = None
        dots = self._dots  # component vector -> reward: few distinct vectors occur
        wkey = weights.tobytes()
        if len(dots) > 4096 or self._dots_weights != wkey:  # (weights changed in place)
            dots.clear()
            self._dots_weights = wkey
            self._zero_reward = float(np.zeros(R.N_COMPONENTS, dtype=np.float32) @ weights)
        zero_reward = self._zero_reward
        skip_wait = self._skip_wait
        for g in self.games:
            gs = g.gs
            gs.events = events = []
            ctl = g.controllers
            bot_cmds: list = [None, None]
            for seat in (0, 1):
                pol = ctl[seat]
                if pol is not None:
                    if getattr(pol, "acts_only_when_idle", False) and not _has_idle(gs, seat):
                        bot_cmds[seat] = ()
                    else:
                        bot_cmds[seat] = pol.act(g.views[seat])
            for seat in (0, 1):
                row = g.rows[seat]
                if ctl[seat] is None:
                    if values is not None:
                        cmds, bad = rep.decode_values(gs, seat, values[row][:4])
                        if skip_wait is not None and cmds and cmds[0][1] is skip_wait:
                            cmds = []
                    elif entries is None:
                        cmds, bad = rep.decode_counted(gs, seat, actions[row])
                    elif g.idle[seat] is not None:
                        cmds, bad = rep.decode_units(
                            gs, seat, g.idle[seat][0], entries[g.index, seat], skip_waits=self._skip_waits
                        )
                    else:
                        cmds, bad = [], 0
                    if cmds:
                        bad += gs.issue(seat, cmds).invalid
                    if row >= 0:
                        inv_l[row] = bad
                    g.invalid[seat] += bad
                else:
                    if bot_cmds[seat]:
                        gs.issue(seat, bot_cmds[seat])
            nxt = gs.next_completion()
            completes = nxt is not None and nxt <= gs.time + 1
            gs.cycle()
            gs.events = None
            t = gs.time
            over = gs.gameover()
            ended = over or t >= self.max_cycles
            mine: tuple[list, list] = ([], [])
            for ev in events:
                if 0 <= ev[1] <= 1:
                    mine[ev[1]].append(ev)
            for seat in (0, 1):
                row = g.rows[seat]
                if row < 0:
                    continue  # a bot seat without a row: its rewards are never reported
                evs = mine[seat]
                done_l[row] = ended
                if not evs and not over:
                    rew_l[row] = zero_reward
                    g.ret[seat] += zero_reward
                    trunc_l[row] = ended
                    continue
                fh, fr = g.first_harvest, g.first_return
                if fh[seat] < 0 or fr[seat] < 0:
                    for ev in evs:
                        if ev[0] == EV_HARVEST and fh[seat] < 0:
                            fh[seat] = t
                        elif ev[0] == EV_RETURN and fr[seat] < 0:
                            fr[seat] = t
                c = R.compute(evs, seat, gs, comp[row])
                key = c.tobytes()
                r = dots.get(key)
                if r is None:
                    r = dots[key] = float(c @ weights)
                g.ret[seat] += r
                rew_l[row] = r
                trunc_l[row] = ended and not over
            if ended:
                winner = gs.winner() if over else -1
                for seat in (0, 1):
                    row = g.rows[seat]
                    if row < 0:
                        continue
                    st = gs.stats[seat]
                    ended_rows.append(row)
                    totals = self._acc[row] + comp[row]
                    episodes.append(
                        {
                            "row": row,
                            "env": g.index,
                            "seat": seat,
                            "return": float(g.ret[seat]),
                            "length": t,
                            "winner": winner,
                            "harvested": st.harvested,
                            "returned": st.returned,
                            "first_harvest_cycle": g.first_harvest[seat],
                            "first_return_cycle": g.first_return[seat],
                            "reward_components": {k: float(v) for k, v in zip(R.REWARD_NAMES, totals)},
                            "truncated": not over,
                            "invalid": g.invalid[seat],
                            "map": g.map.name,
                            "seed": g.seed,
                            "learner": g.controllers[seat] is None,
                        }
                    )
                g.episode += 1
                self._new_game(g)
            if ended or completes or events:
                changed.append(g)
        rewards[:] = rew_l
        dones[:] = done_l
        trunc[:] = trunc_l
        invalid[:] = inv_l
        self._acc += comp
        if ended_rows:
            self._acc[ended_rows] = 0
        # a game in which nothing was issued and nothing finished looks exactly as before: its rows stay
        self._write_rows(changed)
        infos = {
            "reward_components": comp,
            "invalid": invalid,
            "truncated": trunc,
            "learning": self._learning_now(),
            "episodes": episodes,
        }
        return self._obs, self._masks, rewards, dones, infos

    def game_states(self) -> list[GameState]:
        """The current game of every env (read-only use)."""
        return [g.gs for g in self.games]

    def close(self) -> None:
        self.games = []
        self._started = False


def _table_and_idle(gs: GameState) -> tuple[list[tuple[int, int, int, int, int, int]], tuple[list, list]]:
    """:func:`~beclone.env.features.unit_table` of the whole board, and each player's idle units as
    ``(cell, unit)`` pairs (cells are unique, so sorting the pairs never compares units), in one pass."""
    w = gs.width
    get = gs.pending.get
    table = []
    add = table.append
    idle: tuple[list, list] = ([], [])
    for u in gs.units:
        a = get(u.id)
        p = u.player
        c = u.x + u.y * w
        if a is None:
            add((c, u.hp, u.resources, p, u.type.id, 0))
            if p == 0 or p == 1:
                idle[p].append((c, u))
        else:
            add((c, u.hp, u.resources, p, u.type.id, a.action.type))
    return table, idle


def _has_idle(gs: GameState, player: int) -> bool:
    return gs.idle_count(player) > 0


_BLOCK_LAYOUTS: dict[bytes, tuple[int, int, int, np.ndarray, np.uint64 | None]] = {}
_LAST_LAYOUT: list = [None]


def _block_layout(nvec: np.ndarray) -> tuple[int, int, int, np.ndarray, np.uint64 | None]:
    """``(period, block width, number of blocks, gather table, first-component bytes)`` of ``nvec``, cached.

    The gather table, ``(period, largest component)``, holds for each
    component the columns of its entries within a block, padded with the
    index of an extra always-zero column. The last item, when the first
    component has at most 8 entries and a block at least 8, is the 8-byte
    word that keeps the first component's bytes of a block's first 8.
    """
    last = _LAST_LAYOUT[0]
    if last is not None and last[0] is nvec and not nvec.flags.writeable and nvec.base is None:
        return last[1]  # the same frozen array as last time (VecEnv.action_nvec): skip hashing it
    key = nvec.dtype.str.encode() + nvec.tobytes()
    lay = _BLOCK_LAYOUTS.get(key)
    if lay is None:
        period = len(nvec)
        for p in range(1, len(nvec)):
            if len(nvec) % p == 0 and np.array_equal(np.tile(nvec[:p], len(nvec) // p), nvec):
                period = p
                break
        block = [int(n) for n in nvec[:period]]
        width = sum(block)
        gather = np.full((period, max(block)), width, dtype=np.intp)
        start = 0
        for k, n in enumerate(block):
            gather[k, :n] = np.arange(start, start + n)
            start += n
        keep = None
        if block[0] <= 8 <= width:
            keep = np.array([1] * block[0] + [0] * (8 - block[0]), dtype=bool).view(np.uint8) * np.uint8(255)
            keep = keep.view(np.uint64)[0]
        lay = _BLOCK_LAYOUTS[key] = (period, width, len(nvec) // period, gather, keep)
    _LAST_LAYOUT[0] = (nvec, lay)
    return lay


def sample_masked(rng: np.random.Generator, masks: np.ndarray, nvec: np.ndarray) -> np.ndarray:
    """Uniformly random actions allowed by flat ``masks`` (rows, sum(nvec)); 0 where a component allows nothing.

    When ``nvec`` repeats a block (GridNet's seven components per cell), only
    the blocks whose first component allows something are sampled. The
    sampled blocks draw ``rng.random`` over their whole width at once, and
    each component takes its allowed entry with the largest draw (the first
    entry when none is allowed).
    """
    masks = np.asarray(masks, dtype=bool)
    nvec = np.asarray(nvec)
    rows = masks.shape[0]
    period, width, n_blocks, gather, keep = _block_layout(nvec)
    m = np.ascontiguousarray(masks).reshape(rows * n_blocks, width)
    out = np.zeros((rows * n_blocks, period), dtype=np.int64)
    if n_blocks > 1:
        if keep is not None:  # a block's first 8 bytes as one word, masked to the first component
            active = np.flatnonzero(m.view(np.uint8)[:, :8].view(np.uint64)[:, 0] & keep)
        else:
            first = m[:, 0].copy()
            for k in range(1, int(nvec[0])):
                first |= m[:, k]
            active = np.flatnonzero(first)
        sub = m[active]
    else:
        active = None
        sub = m
    if len(sub):
        noise = np.zeros((len(sub), width + 1))
        drawn = noise[:, :width]
        drawn[:] = rng.random(sub.shape)
        drawn += 1.0
        drawn *= sub
        picks = noise[:, gather].argmax(axis=2)
        if active is None:
            out[:] = picks
        else:
            out[active] = picks
    return out.reshape(rows, len(nvec))


def supersuit_vec_env(num_envs: int = 8, *, num_cpus: int = 0, base_class: str = "gymnasium", **env_options: Any):
    """``num_envs`` copies of :func:`beclone.env.parallel_env` through SuperSuit's vector constructors.

    ``pettingzoo_env_to_vec_env_v1`` then ``concat_vec_envs_v1``: rows are
    the agents of copy 0, then of copy 1, ...; the returned object carries
    ``seats`` and ``env_index`` arrays saying which seat and copy each row
    is. Known SuperSuit 3.11 pitfalls, and how this helper meets them:

    * ``infos`` is a list of per-row dicts, not gymnasium's dict of arrays
      (``gymnasium.wrappers.vector.RecordEpisodeStatistics`` refuses it);
    * with ``num_cpus > 1`` the copies' seeds overlap (process ``i`` gives
      its copies ``seed + i + j``), so identical games appear: this helper
      refuses ``num_cpus > 1`` -- use :class:`VecEnv`, which seeds each game
      itself and is faster in one process;
    * ``black_death_v3`` fails on Dict observations; it is not needed here,
      because both agents of a game always end in the same step;
    * masks travel inside the observation dict (a tuple of batched int8
      arrays); SuperSuit applies none of them.
    """
    import supersuit as ss

    from beclone.env.parallel import MicroRTSParallelEnv

    if num_cpus > 1:
        raise ValueError(
            "supersuit_vec_env: num_cpus > 1 gives copies overlapping seeds in SuperSuit 3.11; use num_cpus=0 "
            "or beclone.env.vector.VecEnv"
        )
    env = MicroRTSParallelEnv(**env_options)
    agents = list(env.possible_agents)
    venv = ss.pettingzoo_env_to_vec_env_v1(env)
    venv = ss.concat_vec_envs_v1(venv, num_envs, num_cpus=num_cpus, base_class=base_class)
    seats = [int(a.rsplit("_", 1)[1]) for a in agents]
    venv.seats = np.array(seats * num_envs, dtype=np.int64)
    venv.env_index = np.repeat(np.arange(num_envs), len(agents))
    return venv


class SuperSuitStyleVecEnv:
    """:class:`VecEnv` behind the interface of SuperSuit's ``concat_vec_envs_v1`` (gymnasium base class).

    For code written against SuperSuit's vector env (CleanRL's PettingZoo
    scripts, for instance): ``reset(seed) -> (obs, infos)`` and
    ``step(actions) -> (obs, rewards, terminations, truncations, infos)``,
    ``obs`` a dict ``{"observation": (rows, ...), "action_mask": tuple of
    (rows, n_i) int8 arrays}``, ``infos`` a list of per-row dicts. What it
    adds to SuperSuit: one process at SuperSuit's speed or better, seeds that
    never overlap, ``seats``/``env_index`` bookkeeping, per-row
    ``reward_components`` and ``invalid``, and an ``episode`` record in the
    info of a row whose game just ended. What it lacks: the ended game's last
    observation (``terminal_observation``); the row's observation is already
    the next game's first one.
    """

    def __init__(self, venv: VecEnv):
        from gymnasium import spaces

        self.venv = venv
        self.num_envs = venv.num_rows
        self.seats = venv.seats
        self.env_index = venv.env_index
        rep = venv.representation
        self.observation_space = spaces.Dict(
            {
                "observation": spaces.Box(0.0, 1.0, rep.observation_shape, np.float32),
                "action_mask": spaces.Tuple(tuple(spaces.Box(0, 1, (int(n),), np.int8) for n in rep.action_nvec)),
            }
        )
        self.action_space = spaces.MultiDiscrete(rep.action_nvec)
        self.single_observation_space = self.observation_space
        self.single_action_space = self.action_space
        self._splits = np.cumsum(rep.action_nvec)[:-1]

    def _obs(self, obs: np.ndarray, masks: np.ndarray) -> dict:
        return {
            "observation": obs.copy(),
            "action_mask": tuple(np.split(masks.astype(np.int8), self._splits, axis=1)),
        }

    def reset(self, seed: int | None = None, options: dict | None = None):
        obs, masks = self.venv.reset(seed=seed)
        return self._obs(obs, masks), [{} for _ in range(self.num_envs)]

    def step(self, actions):
        obs, masks, rewards, dones, info = self.venv.step(np.asarray(actions).reshape(self.num_envs, -1))
        trunc = info["truncated"]
        infos = [
            {"reward_components": info["reward_components"][r].copy(), "invalid": int(info["invalid"][r])}
            for r in range(self.num_envs)
        ]
        for ep in info["episodes"]:
            infos[ep["row"]]["episode"] = ep
        return self._obs(obs, masks), rewards.copy(), dones & ~trunc, trunc.copy(), infos

    def close(self) -> None:
        self.venv.close()
