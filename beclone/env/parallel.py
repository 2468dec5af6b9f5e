"""The two-player PettingZoo ``ParallelEnv`` on the BeClone engine.

``beclone.env.parallel_env(**options)`` builds one; every option has the
default of the paper's harvest benchmark setting where one exists:

==================  ==============================================  ==========================================
 option              default                                         meaning
==================  ==============================================  ==========================================
 map                 ``4x4/baseTwoWorkersMaxResources4x4.xml``       a map name or path
 representation      ``"global"``                                    ``"global"`` (the paper's) or
                                                                     ``"gridnet"`` (gym-microrts's layouts)
 repr_options        ``{}``                                          keyword options of the representation
                                                                     (``rotate``, ``egocentric``,
                                                                     ``full_actions``, ...)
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
opponent is given). One ``step`` is one game cycle: every agent's action is
decoded by the representation for its idle units (busy units keep their
action); seat 0 is decoded and issued first, then seat 1, as in
gym-microrts; a bot acts on its view of the state before anything is
issued. A missing, malformed or illegal action never raises: it becomes no
command or the engine's wait, and is counted in ``infos[agent]["invalid"]``.

Observations are ``{"observation": float32 array, "action_mask": tuple of int8
arrays}`` (one mask per action component, the layout
``MultiDiscrete.sample(mask=...)`` takes). ``infos[agent]`` holds
``reward_components`` (the vector of :data:`beclone.env.rewards.REWARD_NAMES`),
``invalid`` and ``cycle``. Game over terminates every agent, the cycle limit
truncates them; agents are then removed from ``agents``. ``state()`` is the
full board in the GridNet planes with absolute owners (player 0, player 1).
"""

from __future__ import annotations

import functools
from typing import Any

import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv

from beclone.engine.maps import GameMap, load_map
from beclone.engine.render import ansi_frame, rgb_frame
from beclone.engine.view import View
from beclone.env import rewards as R
from beclone.env.gridnet import GridnetRepresentation
from beclone.env.vector import _as_policy, _episode_seed, _has_idle, make_representation
from beclone.policy import PolicyLike

AGENTS = ("player_0", "player_1")


class MicroRTSParallelEnv(ParallelEnv):
    """A microRTS game as a PettingZoo parallel env (see the module docstring)."""

    metadata = {"name": "beclone_microrts_v0", "render_modes": ["ansi", "rgb_array", "human"], "render_fps": 10}

    def __init__(
        self,
        map: str | GameMap = "4x4/baseTwoWorkersMaxResources4x4.xml",
        representation: str = "global",
        repr_options: dict | None = None,
        max_cycles: int = 2000,
        utt: int = 2,
        conflicts: str = "cancel-both",
        partial: bool = False,
        reward_weights: dict[str, float] | None = None,
        opponent: str | PolicyLike | None = None,
        opponent_seat: int = 1,
        render_mode: str | None = None,
    ):
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be one of {self.metadata['render_modes']} or None, not {render_mode!r}")
        if opponent_seat not in (0, 1):
            raise ValueError(f"opponent_seat must be 0 or 1, not {opponent_seat}")
        self.map = map if isinstance(map, GameMap) else load_map(map)
        self.max_cycles = int(max_cycles)
        self.utt = utt
        self.conflicts = conflicts
        self.partial = bool(partial)
        self.render_mode = render_mode
        self.render_cell = 32
        options = dict(repr_options or {})
        options.setdefault("partial", self.partial)
        self.representation = make_representation(representation, self.map.width, self.map.height, **options)
        self._state_repr = GridnetRepresentation(self.map.width, self.map.height, egocentric=False)
        self.weights = R.weight_vector(reward_weights)
        self.opponent = None if opponent is None else _as_policy(opponent)
        self.opponent_seat = opponent_seat if opponent is not None else -1
        self.possible_agents = [a for i, a in enumerate(AGENTS) if i != self.opponent_seat]
        self.agents: list[str] = []
        self._seat = {a: AGENTS.index(a) for a in self.possible_agents}
        self.gs = None
        self._view = None
        self._base_seed: int | None = None
        self._episode = 0
        self._splits = np.cumsum(self.representation.action_nvec)[:-1]

    # ---------------------------------------------------------------- spaces
    @functools.cache  # noqa: B019 - one cached space object per agent, as PettingZoo requires
    def observation_space(self, agent: str) -> spaces.Dict:
        rep = self.representation
        return spaces.Dict(
            {
                "observation": spaces.Box(0.0, 1.0, rep.observation_shape, np.float32),
                "action_mask": spaces.Tuple(tuple(spaces.Box(0, 1, (int(n),), np.int8) for n in rep.action_nvec)),
            }
        )

    @functools.cache  # noqa: B019
    def action_space(self, agent: str) -> spaces.MultiDiscrete:
        return spaces.MultiDiscrete(self.representation.action_nvec)

    @functools.cached_property
    def state_space(self) -> spaces.Box:
        return spaces.Box(0.0, 1.0, self._state_repr.observation_shape, np.float32)

    # ----------------------------------------------------------------- reset
    def reset(self, seed: int | None = None, options: dict | None = None):
        if seed is not None:
            self._base_seed = int(seed)
            self._episode = 0
        elif self._base_seed is None:
            self._base_seed = int(np.random.SeedSequence().generate_state(1)[0] & 0x7FFFFFFF)
        game_seed = _episode_seed(self._base_seed, 0, self._episode)
        self._episode += 1
        self.gs = gs = self.map.new_game(self.utt, self.conflicts, seed=game_seed)
        self._view = None
        if self.opponent is not None:
            self._view = View(
                gs, self.opponent_seat, self.partial, seed=(game_seed * 2 + self.opponent_seat) & 0x7FFFFFFF
            )
            self.opponent.reset(self.opponent_seat, self._view)
        self.agents = list(self.possible_agents)
        zeros = np.zeros(R.N_COMPONENTS, dtype=np.float32)
        infos = {a: {"reward_components": zeros.copy(), "invalid": 0, "cycle": 0} for a in self.agents}
        return {a: self._observe(a) for a in self.agents}, infos

    def _observe(self, agent: str) -> dict:
        seat = self._seat[agent]
        rep = self.representation
        obs = rep.observe(self.gs, seat)
        mask = rep.flat_mask(self.gs, seat).astype(np.int8)
        return {"observation": obs, "action_mask": tuple(np.split(mask, self._splits))}

    # ------------------------------------------------------------------ step
    def step(self, actions: dict):
        if self.gs is None:
            raise RuntimeError("step() called before reset()")
        if not self.agents:
            return {}, {}, {}, {}, {}
        gs = self.gs
        rep = self.representation
        gs.events = events = []
        bot_cmds = None
        if self.opponent is not None:
            if getattr(self.opponent, "acts_only_when_idle", False) and not _has_idle(gs, self.opponent_seat):
                bot_cmds = []
            else:
                bot_cmds = self.opponent.act(self._view)
        invalid = {}
        for seat in (0, 1):
            if seat == self.opponent_seat:
                if bot_cmds:
                    gs.issue(seat, bot_cmds)
                continue
            agent = AGENTS[seat]
            act = actions.get(agent) if isinstance(actions, dict) else None
            if act is None:
                cmds, bad = [], 0
            else:
                cmds, bad = rep.decode_counted(gs, seat, act)
            report = gs.issue(seat, cmds)
            invalid[agent] = bad + report.invalid
        gs.cycle()
        gs.events = None
        over = gs.gameover()
        truncated = not over and gs.time >= self.max_cycles
        obs, rewards, terms, truncs, infos = {}, {}, {}, {}, {}
        for agent in self.agents:
            seat = self._seat[agent]
            comp = R.compute(events, seat, gs)
            rewards[agent] = float(comp @ self.weights)
            terms[agent] = bool(over)
            truncs[agent] = bool(truncated)
            infos[agent] = {"reward_components": comp, "invalid": int(invalid.get(agent, 0)), "cycle": gs.time}
            obs[agent] = self._observe(agent)
        if over or truncated:
            self.agents = []
        if self.render_mode == "human":
            self.render()
        return obs, rewards, terms, truncs, infos

    # ---------------------------------------------------------------- extras
    def state(self) -> np.ndarray:
        """The full board, ``(h, w, 27)`` GridNet planes with absolute owners."""
        if self.gs is None:
            raise RuntimeError("state() called before reset()")
        return self._state_repr.observe(self.gs, 0)

    def render(self) -> Any:
        if self.render_mode is None or self.gs is None:
            return None
        if self.render_mode == "rgb_array":
            return rgb_frame(self.gs, cell=self.render_cell)
        text = ansi_frame(self.gs, color=self.render_mode == "human")
        if self.render_mode == "human":
            print(text)
            return None
        return text

    def close(self) -> None:
        pass
