"""The two-player PettingZoo ``ParallelEnv`` on the BeClone engine.

``beclone.env.parallel_env(**options)`` builds one; every option has the
default of the paper's harvest benchmark setting where one exists:

==================  ==============================================  ==========================================
 option              default                                         meaning
==================  ==============================================  ==========================================
 map                 ``4x4/baseTwoWorkersMaxResources4x4.xml``       a map name or path
 representation      ``"global"``                                    ``"global"`` (the paper's), ``"gridnet"``
                                                                     (gym-microrts's layouts), a
                                                                     ``module:Class`` / ``file.py:Class`` spec,
                                                                     a class or an object (see
                                                                     :mod:`beclone.env.representations`)
 repr_options        ``{}``                                          keyword options of the representation
                                                                     (``rotate``, ``egocentric``,
                                                                     ``full_actions``, ...)
 mask_layout         ``"flat"``                                      ``"flat"``: one int8 array of
                                                                     ``sum(nvec)`` entries; ``"tuple"``: one
                                                                     int8 array per action component
 compat              None                                            ``"gym-microrts-0.6.0"``: the settings
                                                                     under which a model trained with
                                                                     gym-microrts 0.6.0 reads our
                                                                     observations exactly (see below)
 max_cycles          2000                                            truncation after this many cycles
 utt                 2                                               unit-type table version (1, 2, 3)
 conflicts           ``"cancel-both"``                               the engine's conflict policy
 partial             False                                           partial observability
 reward_weights      :data:`beclone.env.rewards.DEFAULT_WEIGHTS`     weights by component name
 opponent            None                                            a policy spec or object for one seat;
                                                                     only the other agent then acts
                                                                     (``"Idle"`` for the paper's harvest
                                                                     benchmark)
 opponent_seat       1                                               the seat the opponent plays
 render_mode         None                                            ``"ansi"`` (text), ``"rgb_array"`` (the
                                                                     engine's picture, 32 pixels a cell) or
                                                                     ``"human"`` (prints the coloured board)
==================  ==============================================  ==========================================

Agents are ``player_0`` and ``player_1`` (only the learner's when an
opponent is given). One ``step`` is one game cycle of a
:class:`beclone.match.Match`, the loop ``beclone play`` and every other face
play through: a bot acts on its view of the state before anything is issued,
then every agent's action is decoded by the representation for its idle units
(busy units keep their action), seat 0 decoded and issued first, then seat 1,
as in gym-microrts. A missing, malformed or illegal action never raises: it
becomes no command or the engine's wait, and is counted in
``infos[agent]["invalid"]``. ``reset(seed=s)`` plays the game seeded ``s``
(later resets without a seed play the following episodes' seeds,
:func:`beclone.env.common.episode_seed`); a bot's view is seeded by
:func:`beclone.match.player_seed`, so ``opponent="RandomBiased"`` plays here
exactly the game ``beclone play --seed s`` plays.

Observations are ``{"observation": float32 array, "action_mask": int8}``.
The mask is flat by default, ``(sum(nvec),)`` (GridNet: ``(h*w*78,)``, which
reshapes to gym-microrts's ``(h*w, 78)``), the layout of PettingZoo's classic
envs and the one that batches at no cost (SuperSuit, ``np.stack``). With
``mask_layout="tuple"`` it is one int8 array per action component, the layout
gymnasium's own ``MultiDiscrete.sample(mask=...)`` takes; the arrays are views
of one buffer made for that step. Either way, what an observation holds
is never written again by a later step. The action space
(:class:`beclone.env.sampling.MaskedMultiDiscrete`) samples from both layouts:
``env.action_space(agent).sample(mask=obs[agent]["action_mask"])``.

``infos[agent]`` holds ``reward_components`` (the vector of
:data:`beclone.env.rewards.REWARD_NAMES`), ``invalid`` and ``cycle``, and,
when a bot's fault ended the game, ``fault``. Game over terminates every
agent, the cycle limit truncates them; agents are then removed from
``agents``. ``state()`` is the full board in the GridNet planes with absolute
owners (player 0, player 1).

``compat="gym-microrts-0.6.0"`` sets ``representation="gridnet"`` with
``v060_piles=True`` (0.6.0's encoding of resource piles in player 1's view),
unit-type table 1 (the table gym-microrts's vec envs are built on),
cancel-both conflicts, 2000 cycles and gym-microrts's training reward weights
(:data:`beclone.env.rewards.GYM_MICRORTS_WEIGHTS`, ``[10, 1, 1, 0.2, 1, 4]``
on its six reward functions); an option that contradicts the preset is
refused. Our own defaults differ from gym-microrts's: see the README.
"""

from __future__ import annotations

import functools
import itertools
from typing import Any

import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv

from beclone.engine.maps import GameMap, load_map
from beclone.engine.render import ansi_frame, rgb_frame
from beclone.env import rewards as R
from beclone.env.common import AGENTS, as_policy, episode_seed
from beclone.env.gridnet import GridnetRepresentation
from beclone.env.representations import make_representation
from beclone.env.rows import Rows, SeatRow
from beclone.env.sampling import MaskedMultiDiscrete, _block_layout
from beclone.env.spaces import ObservationDict
from beclone.match import Match
from beclone.policy import PolicyLike

MASK_LAYOUTS = ("flat", "tuple")
#: Presets of ``compat``: option -> value (``repr_options`` are merged).
COMPAT_PRESETS: dict[str, dict[str, Any]] = {
    "gym-microrts-0.6.0": {
        "representation": "gridnet",
        "repr_options": {"v060_piles": True, "egocentric": True, "rotate": False, "noop_duration": 1},
        "utt": 1,
        "conflicts": "cancel-both",
        "max_cycles": 2000,
        "partial": False,
        "reward_weights": R.GYM_MICRORTS_WEIGHTS,
    }
}
_DEFAULTS = {
    "representation": "global",
    "utt": 2,
    "conflicts": "cancel-both",
    "max_cycles": 2000,
    "partial": False,
    "reward_weights": None,
}


def resolve_compat(compat: str | None, given: dict[str, Any]) -> dict[str, Any]:
    """The options of the env: ``given`` (None = not given) filled from the ``compat`` preset or the defaults."""
    out = {k: (v if v is not None else _DEFAULTS.get(k)) for k, v in given.items()}
    if compat is None:
        return out
    preset = COMPAT_PRESETS.get(compat)
    if preset is None:
        raise ValueError(f"compat must be one of {sorted(COMPAT_PRESETS)} or None, not {compat!r}")
    for key, value in preset.items():
        mine = given.get(key)
        if key == "repr_options":
            options = dict(mine or {})
            for k, v in value.items():
                if k in options and options[k] != v:
                    raise ValueError(f"compat={compat!r} sets repr_options[{k!r}]={v!r}; it was given {options[k]!r}")
                options[k] = v
            out[key] = options
        elif mine is not None and mine != value:
            raise ValueError(f"compat={compat!r} sets {key}={value!r}; it was given {mine!r}")
        else:
            out[key] = value
    return out


class MicroRTSParallelEnv(ParallelEnv):
    """A microRTS game as a PettingZoo parallel env (see the module docstring)."""

    metadata = {"name": "beclone_microrts_v0", "render_modes": ["ansi", "rgb_array", "human"], "render_fps": 10}

    def __init__(
        self,
        map: str | GameMap = "4x4/baseTwoWorkersMaxResources4x4.xml",
        representation: Any = None,
        repr_options: dict | None = None,
        max_cycles: int | None = None,
        utt: int | None = None,
        conflicts: str | None = None,
        partial: bool | None = None,
        reward_weights: dict[str, float] | None = None,
        opponent: str | PolicyLike | None = None,
        opponent_seat: int = 1,
        render_mode: str | None = None,
        mask_layout: str = "flat",
        compat: str | None = None,
    ):
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be one of {self.metadata['render_modes']} or None, not {render_mode!r}")
        if opponent_seat not in (0, 1):
            raise ValueError(f"opponent_seat must be 0 or 1, not {opponent_seat}")
        if mask_layout not in MASK_LAYOUTS:
            raise ValueError(f"mask_layout must be one of {MASK_LAYOUTS}, not {mask_layout!r}")
        opts = resolve_compat(
            compat,
            {
                "representation": representation,
                "repr_options": repr_options,
                "utt": utt,
                "conflicts": conflicts,
                "max_cycles": max_cycles,
                "partial": partial,
                "reward_weights": reward_weights,
            },
        )
        self.compat = compat
        self.map = map if isinstance(map, GameMap) else load_map(map)
        self.max_cycles = int(opts["max_cycles"])
        self.utt = opts["utt"]
        self.conflicts = opts["conflicts"]
        self.partial = bool(opts["partial"])
        self.render_mode = render_mode
        self.render_cell = 32
        self.mask_layout = mask_layout
        options = dict(opts["repr_options"] or {})
        if isinstance(opts["representation"], (str, type)):
            options.setdefault("partial", self.partial)
        self.representation = rep = make_representation(
            opts["representation"], self.map.width, self.map.height, **options
        )
        self._state_repr = GridnetRepresentation(self.map.width, self.map.height, egocentric=False)
        self.weights = R.weight_vector(opts["reward_weights"])
        self._zero_reward = float(np.zeros(R.N_COMPONENTS, dtype=np.float32) @ self.weights)
        self._dots: dict[tuple, float] = {}  # component values -> reward, for these weights
        self._dots_weights = b""
        self.opponent = None if opponent is None else as_policy(opponent)
        self.opponent_seat = opponent_seat if opponent is not None else -1
        self.possible_agents = [a for i, a in enumerate(AGENTS) if i != self.opponent_seat]
        self.agents: list[str] = []
        self._seat = {a: AGENTS.index(a) for a in self.possible_agents}
        self._seat_rows: list[SeatRow | None] = [None, None]
        live = []
        for a in self.possible_agents:
            s = SeatRow(len(live), self._seat[a])
            self._seat_rows[s.seat] = s
            live.append(s)
        self._live = live
        self._agent_rows = [(a, self._seat[a], self._seat_rows[self._seat[a]]) for a in self.possible_agents]
        self._where = {a: (seat, rec.row) for a, seat, rec in self._agent_rows}  # agent -> (seat, row)
        self._rows = Rows(rep, live)
        self.match: Match | None = None
        self._base_seed: int | None = None
        self._episode = 0
        nvec = np.asarray(rep.action_nvec)
        period, width, n_blocks, _, _ = _block_layout(nvec)
        self._tuple_block = (period, width, n_blocks, [int(n) for n in nvec[:period]]) if n_blocks > 1 else None
        self._splits = np.cumsum(nvec)[:-1]

    # ---------------------------------------------------------------- spaces
    @functools.cache  # noqa: B019 - one cached space object per agent, as PettingZoo requires
    def observation_space(self, agent: str) -> spaces.Dict:
        rep = self.representation
        if self.mask_layout == "flat":
            mask = spaces.Box(0, 1, (rep.mask_size,), np.int8)
        else:
            mask = spaces.Tuple(tuple(spaces.Box(0, 1, (int(n),), np.int8) for n in rep.action_nvec))
        # a gymnasium Dict whose batching (SuperSuit, gymnasium's vector utilities) skips the generic dispatch
        return ObservationDict(spaces.Box(0.0, 1.0, rep.observation_shape, np.float32), mask)

    @functools.cache  # noqa: B019
    def action_space(self, agent: str) -> MaskedMultiDiscrete:
        return MaskedMultiDiscrete(self.representation.action_nvec)

    @functools.cached_property
    def state_space(self) -> spaces.Box:
        return spaces.Box(0.0, 1.0, self._state_repr.observation_shape, np.float32)

    @property
    def gs(self):
        """The game being played (read-only use; None before the first reset)."""
        return None if self.match is None else self.match.gs

    # ----------------------------------------------------------------- reset
    def reset(self, seed: int | None = None, options: dict | None = None):
        if seed is not None:
            self._base_seed = int(seed)
            self._episode = 0
        elif self._base_seed is None:
            self._base_seed = int(np.random.SeedSequence().generate_state(1)[0] & 0x7FFFFFFF)
        game_seed = episode_seed(self._base_seed, 0, self._episode)
        self._episode += 1
        if self.match is not None:
            self.match.close()
        policies: list = [None, None]
        if self.opponent is not None:
            policies[self.opponent_seat] = self.opponent
        self.match = Match(
            self.map,
            policies,
            max_cycles=self.max_cycles,
            utt=self.utt,
            conflicts=self.conflicts,
            seed=game_seed,
            partial=self.partial,
            events=True,
        )
        self._rows.forget()
        self._rows.write([(self.match.gs, self._live)])
        self.agents = list(self.possible_agents)
        zeros = np.zeros(R.N_COMPONENTS, dtype=np.float32)
        infos = {a: {"reward_components": zeros.copy(), "invalid": 0, "cycle": 0} for a in self.agents}
        return {a: self._observe(a) for a in self.agents}, infos

    def _mask_out(self, row: int, masks: np.ndarray | None = None) -> Any:
        """Row ``row``'s mask in the env's layout, from ``masks`` (int8 copies of every row) or copied now."""
        flat = self._rows.masks[row].view(np.int8).copy() if masks is None else masks[row]
        if self.mask_layout == "flat":
            return flat
        block = self._tuple_block
        if block is None:
            return tuple(np.split(flat, self._splits))
        period, width, n_blocks, sizes = block
        cells = flat.reshape(n_blocks, width)
        cols = []
        start = 0
        for n in sizes:
            cols.append(cells[:, start : start + n])
            start += n
        # one view per component, cell after cell, made in C (no Python step per component)
        return tuple(itertools.chain.from_iterable(zip(*cols)))

    def _observe(self, agent: str) -> dict:
        row = self._seat_rows[self._seat[agent]].row
        return {"observation": self._rows.obs[row].copy(), "action_mask": self._mask_out(row)}

    def _reward(self, values: list[float]) -> float:
        """``values @ weights`` as a float32 vector product, remembered per vector (few distinct ones occur)."""
        wkey = self.weights.tobytes()
        dots = self._dots
        if len(dots) > 4096 or self._dots_weights != wkey:  # (weights changed in place)
            dots.clear()
            self._dots_weights = wkey
        key = tuple(values)
        r = dots.get(key)
        if r is None:
            r = dots[key] = float(np.array(values, dtype=np.float32) @ self.weights)
        return r

    # ------------------------------------------------------------------ step
    def step(self, actions: dict):
        if self.match is None:
            raise RuntimeError("step() called before reset()")
        if not self.agents:
            return {}, {}, {}, {}, {}
        m = self.match
        gs = m.gs
        rep = self.representation
        bad = [0, 0]
        orders: list = [None, None]
        get = actions.get if isinstance(actions, dict) else None
        for agent, seat, rec in self._agent_rows:
            act = get(agent) if get is not None else None
            if act is None:
                continue
            prepared = rep.read_action(act, rec)
            if prepared is not None and not len(prepared) and rec.idle is None:
                continue  # no idle unit: nothing to decode, nothing dropped

            def learner(seat: int, rec=rec, prepared=prepared) -> list:
                cmds, b = rep.decode_prepared(gs, seat, prepared, rec)
                bad[seat] = b
                return cmds

            orders[seat] = learner
        ended = m.cycle_step(orders)
        events = m.events
        if ended or not m.quiet:
            self._rows.write([(gs, self._live)])
        over = m.finished
        fault = m.fault
        truncated = ended and not over and fault is None
        term = bool(ended and not truncated)
        trunc = bool(truncated)
        fault_text = None if fault is None else f"player {fault.player} {fault.reason}: {fault.message}"
        obs, rewards, terms, truncs, infos = {}, {}, {}, {}, {}
        mine: tuple[list, list] = ([], [])
        for ev in events:
            if 0 <= ev[1] <= 1:
                mine[ev[1]].append(ev)
        reports = m.reports
        cycle = gs.time
        # every row copied at once; each agent gets views of these copies, which no later step writes
        rows = self._rows
        all_obs = rows.obs.copy()
        all_masks = rows.masks.view(np.int8).copy()
        agents = self.agents
        comps = np.zeros((len(agents), R.N_COMPONENTS), dtype=np.float32)
        where = self._where
        flat = self.mask_layout == "flat"
        for i, agent in enumerate(agents):
            seat, row = where[agent]
            values = R.components(mine[seat], seat, gs) if mine[seat] or over else None
            comp = comps[i]
            if values is not None and any(values):
                comp[:] = values
                reward = self._reward(values)
            else:  # nothing happened to this player: every component is 0
                reward = self._zero_reward
            report = reports[seat]
            rewards[agent] = reward
            terms[agent] = term
            truncs[agent] = trunc
            info = {
                "reward_components": comp,
                "invalid": int(bad[seat] + (report.invalid if report is not None else 0)),
                "cycle": cycle,
            }
            if fault_text is not None:
                info["fault"] = fault_text
            infos[agent] = info
            obs[agent] = {
                "observation": all_obs[row],
                "action_mask": all_masks[row] if flat else self._mask_out(row, all_masks),
            }
        if ended:
            self.agents = []
        if self.render_mode == "human":
            self.render()
        return obs, rewards, terms, truncs, infos

    # ---------------------------------------------------------------- extras
    def state(self) -> np.ndarray:
        """The full board, ``(h, w, 27)`` GridNet planes with absolute owners."""
        if self.match is None:
            raise RuntimeError("state() called before reset()")
        return self._state_repr.observe(self.match.gs, 0)

    def render(self) -> Any:
        if self.render_mode is None or self.match is None:
            return None
        gs = self.match.gs
        if self.render_mode == "rgb_array":
            return rgb_frame(gs, cell=self.render_cell)
        text = ansi_frame(gs, color=self.render_mode == "human")
        if self.render_mode == "human":
            print(text)
            return None
        return text

    def close(self) -> None:
        if self.match is not None:
            self.match.close()
