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

Every game is a :class:`beclone.match.Match` stepped by its
``cycle_step``, the loop every face plays through. How a step stays cheap,
with results identical to building everything afresh
(``tests/env/test_rollout_digest.py`` pins fixed-seed rollouts):

* observations and masks are written by the machinery ``parallel_env``
  shares (:mod:`beclone.env.rows`): only for the games in which something
  was issued or finished, cell by cell, GridNet's masks only in the cells of
  idle units;
* actions are read for all rows at once (GridNet: only at the cells of the
  idle units found when the masks were written);
* a wait of at most one cycle (GridNet "none", the global representation's
  wait) reserves nothing, conflicts with nothing, earns nothing and is over
  before the next observation, so it is not issued at all;
* rewards, dones and counters are collected in Python and written once.

Game seeds: ``reset(seed)`` gives game ``i`` the seed ``seed + i`` for its
first episode and derives later episodes' seeds from ``(seed, i, episode)``
(:func:`beclone.env.common.episode_seed`); each player's view is seeded from
the game seed by :func:`beclone.match.player_seed`, as in ``beclone play``,
so a run is reproducible from its seed and a bot plays the same game here as
there. With ``first_env=k`` game ``i`` is seeded, and takes its map from a
list of maps, as game ``k + i`` (a worker process of :mod:`beclone.env.workers`
runs games ``k, k+1, ...`` of a larger batch; rows, ``env_index`` and the
records' ``row`` and ``env`` stay its own). ``map_cycles`` gives each map of the list its own
cycle limit (in the list's order; default ``max_cycles`` for every map). A bot that crashes (or returns garbage) ends its game as a fault, as
in a tournament: the episode record then has a ``fault`` entry.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from beclone.engine.game import EV_HARVEST, EV_RETURN, GameState
from beclone.engine.maps import GameMap, load_map
from beclone.env import rewards as R
from beclone.env.common import as_policy, episode_seed
from beclone.env.representations import make_representation
from beclone.env.rows import Rows, SeatRow
from beclone.match import Match
from beclone.policy import PolicyLike


class _Learner:
    """A learner seat's orders for one cycle: its prepared action, decoded at the seat's turn to issue."""

    __slots__ = ("decode", "gs", "rec", "prepared", "bad")

    def __init__(self, decode, gs: GameState, rec: SeatRow):
        self.decode, self.gs, self.rec = decode, gs, rec
        self.prepared = None
        self.bad = 0

    def __call__(self, seat: int) -> list:
        cmds, self.bad = self.decode(self.gs, seat, self.prepared, self.rec)
        return cmds


class _Game:
    __slots__ = (
        "learners",
        "index",
        "map",
        "max_cycles",
        "match",
        "episode",
        "seed",
        "controllers",
        "next_controllers",
        "rows",
        "seat_rows",
        "live_rows",
        "ret",
        "invalid",
        "first_harvest",
        "first_return",
    )


class VecEnv:
    """N games stepped together (see the module docstring for the layouts)."""

    def __init__(
        self,
        map: str | GameMap | Sequence[str | GameMap] = "4x4/baseTwoWorkersMaxResources4x4.xml",
        num_envs: int = 8,
        representation="global",
        repr_options: dict | None = None,
        opponent: str | PolicyLike | None = "Idle",
        max_cycles: int = 2000,
        reward_weights: dict[str, float] | None = None,
        utt: int = 2,
        conflicts: str = "cancel-both",
        partial: bool = False,
        seed: int = 0,
        learner_seat: int = 0,
        first_env: int = 0,
        map_cycles: Sequence[int] | None = None,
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
        # the cycle limit of each map (``map_cycles``: one per map of ``map``, in order)
        limits = [self.max_cycles] * len(self.maps) if map_cycles is None else [int(c) for c in map_cycles]
        if len(limits) != len(self.maps) or min(limits) < 1:
            raise ValueError(
                f"VecEnv: map_cycles must give one cycle limit of at least 1 per map ({len(self.maps)}), not {map_cycles}"
            )
        self.utt = utt
        self.conflicts = conflicts
        self.partial = bool(partial)
        self.self_play = opponent is None
        self.learner_seat = learner_seat
        self.first_env = int(first_env)  # seeds: game i is game first_env + i of a larger batch
        options = dict(repr_options or {})
        if isinstance(representation, (str, type)):
            options.setdefault("partial", self.partial)
        self.representation = make_representation(representation, w, h, **options)
        self.observation_shape = tuple(self.representation.observation_shape)
        self.action_nvec = np.array(self.representation.action_nvec)
        self.action_nvec.flags.writeable = False
        self.weights = R.weight_vector(reward_weights)
        self._zero_reward = 0.0
        self._dots: dict[bytes, float] = {}
        self._dots_weights = b""
        self.reward_names = R.REWARD_NAMES
        seats, env_index = [], []
        seat_rows: list[SeatRow] = []
        self.games: list[_Game] = []
        for i in range(self.num_envs):
            g = _Game()
            g.index = i
            g.map = self.maps[(self.first_env + i) % len(self.maps)]
            g.max_cycles = limits[(self.first_env + i) % len(self.maps)]
            g.match = None
            g.episode = 0
            g.seed = 0
            if self.self_play:
                g.controllers = [None, None]
                g.rows = [len(seats), len(seats) + 1]
                seats += [0, 1]
                env_index += [i, i]
            else:
                ctl: list[PolicyLike | None] = [None, None]
                ctl[1 - learner_seat] = as_policy(opponent)
                g.controllers = ctl
                g.rows = [-1, -1]
                g.rows[learner_seat] = len(seats)
                seats.append(learner_seat)
                env_index.append(i)
            g.seat_rows = [SeatRow(r, seat) if r >= 0 else None for seat, r in enumerate(g.rows)]
            g.live_rows = [s for s in g.seat_rows if s is not None]
            seat_rows += g.live_rows
            g.next_controllers = None
            self.games.append(g)
        self.seats = np.array(seats, dtype=np.int64)
        self.env_index = np.array(env_index, dtype=np.int64)
        self.num_rows = len(seats)
        n = self.num_rows
        self._rows = Rows(self.representation, seat_rows)
        self._obs = self._rows.obs
        self._masks = self._rows.masks
        self._seat_rows = seat_rows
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
            g.next_controllers = [None, None if policy is None else as_policy(policy)]
        else:
            if policy is None:
                raise ValueError(
                    "set_opponent: this VecEnv plays against bots (one row per game); None (self-play) "
                    "needs a VecEnv made with opponent=None"
                )
            ctl: list[PolicyLike | None] = [None, None]
            ctl[1 - self.learner_seat] = as_policy(policy)
            g.next_controllers = ctl

    def _new_game(self, g: _Game) -> None:
        g.seed = episode_seed(self._seed, self.first_env + g.index, g.episode)
        if g.next_controllers is not None:
            g.controllers = g.next_controllers
            g.next_controllers = None
            self._learning = None
        g.match = Match(
            g.map,
            g.controllers,
            max_cycles=g.max_cycles,
            utt=self.utt,
            conflicts=self.conflicts,
            seed=g.seed,
            partial=self.partial,
            events=True,
        )
        for s in g.live_rows:
            s.new_game()
        decode = self.representation.decode_prepared
        g.learners = [
            _Learner(decode, g.match.gs, g.seat_rows[seat]) if g.controllers[seat] is None else None for seat in (0, 1)
        ]
        g.ret = [0.0, 0.0]
        g.invalid = [0, 0]
        g.first_harvest = [-1, -1]
        g.first_return = [-1, -1]

    def _use_buffers(self, buffers: dict[str, np.ndarray]) -> None:
        """Write the step's outputs into these arrays (same shapes and dtypes) instead of the runner's own.

        Keys: ``obs``, ``masks``, ``rewards``, ``dones``, ``truncated``,
        ``reward_components``, ``invalid``, ``learning``; called before
        :meth:`reset` (:mod:`beclone.env.workers` hands each worker its rows
        of shared memory this way).
        """
        own = {
            "obs": self._rows.obs,
            "masks": self._rows.masks,
            "rewards": self._rewards,
            "dones": self._dones,
            "truncated": self._trunc,
            "reward_components": self._comp,
            "invalid": self._invalid,
            "learning": self._learning_buf,
        }
        for key, buf in buffers.items():
            if buf.shape != own[key].shape or buf.dtype != own[key].dtype:
                raise ValueError(
                    f"VecEnv: buffer {key!r} must be {own[key].dtype} {own[key].shape}, not {buf.dtype} {buf.shape}"
                )
        b = buffers
        self._rows.obs = self._obs = b.get("obs", self._rows.obs)
        self._rows.masks = self._masks = b.get("masks", self._rows.masks)
        self._rewards = b.get("rewards", self._rewards)
        self._dones = b.get("dones", self._dones)
        self._trunc = b.get("truncated", self._trunc)
        self._comp = b.get("reward_components", self._comp)
        self._invalid = b.get("invalid", self._invalid)
        self._learning_buf = b.get("learning", self._learning_buf)

    def _write_rows(self, games: list[_Game]) -> None:
        """The observations and masks of these games' rows (:meth:`beclone.env.rows.Rows.write`)."""
        self._rows.write([(g.match.gs, g.live_rows) for g in games])

    def reset(self, seed: int | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Start every game afresh; returns ``(obs, masks)`` (views of internal buffers, copy to keep)."""
        if seed is not None:
            self._seed = int(seed)
        for g in self.games:
            g.episode = 0
            if g.match is not None:
                g.match.close()
            self._new_game(g)
        self._rows.forget()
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
        prepared = rep.read_actions(actions, self._seat_rows)  # in row order
        dots = self._dots  # component vector -> reward: few distinct vectors occur
        wkey = weights.tobytes()
        if len(dots) > 4096 or self._dots_weights != wkey:  # (weights changed in place)
            dots.clear()
            self._dots_weights = wkey
            self._zero_reward = float(np.zeros(R.N_COMPONENTS, dtype=np.float32) @ weights)
        zero_reward = self._zero_reward
        for g in self.games:
            m = g.match
            gs = m.gs
            ctl = g.controllers
            learners = g.learners
            for lr in learners:
                if lr is not None:
                    lr.prepared = prepared[lr.rec.row]
                    lr.bad = 0
            ended = m.cycle_step(learners)
            for seat in (0, 1):
                if ctl[seat] is None:
                    b = learners[seat].bad
                    report = m.reports[seat]
                    if report is not None:
                        b += report.invalid
                    row = g.rows[seat]
                    if row >= 0:
                        inv_l[row] = b
                    g.invalid[seat] += b
            events = m.events
            t = gs.time
            over = m.finished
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
                    trunc_l[row] = ended and m.fault is None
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
                trunc_l[row] = ended and not over and m.fault is None
            if ended:
                fault = m.fault
                winner = gs.winner() if over else -1
                if fault is not None:
                    winner = 1 - fault.player
                for seat in (0, 1):
                    row = g.rows[seat]
                    if row < 0:
                        continue
                    st = gs.stats[seat]
                    ended_rows.append(row)
                    totals = self._acc[row] + comp[row]
                    ep = {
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
                        "truncated": not over and fault is None,
                        "invalid": g.invalid[seat],
                        "map": g.map.name,
                        "seed": g.seed,
                        "learner": g.controllers[seat] is None,
                        "digest": m.digest(),  # the game's digest (beclone/match.py): equal digests, the same game
                    }
                    if fault is not None:
                        ep["fault"] = f"player {fault.player} {fault.reason}: {fault.message}"
                    episodes.append(ep)
                g.episode += 1
                self._new_game(g)
            if ended or not m.quiet:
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
        return [g.match.gs for g in self.games]

    def close(self) -> None:
        for g in self.games:
            if g.match is not None:
                g.match.close()
        self.games = []
        self._started = False
