"""A2C: synchronous advantage actor-critic (Mnih et al. 2016, as Huang & Ontañón), the paper's loss.

Read top to bottom: :class:`A2CConfig` (the paper's Table 2 as defaults), the
reward presets, :class:`A2CTrainer` (rollout, returns, loss, update, checkpoints)
and :func:`run` (a whole run in a run folder, resumable).

Each update collects ``n_steps`` steps of ``num_envs`` games (one step is one game
cycle), computes bootstrapped n-step returns
``G_t = r_t + gamma r_{t+1} + ... + gamma^k V(s_{t+k})`` (an episode end, at game
over or at the 2000-cycle limit, cuts the sum) and minimises, over the batch,

    - (G_t - V(s_t)) * sum_i log pi(a_i | s_t)         policy gradient (equations 1 and 3)
    + beta * 1/2 (G_t - V(s_t))^2                       value estimation
    - eta * sum_i H(pi_i(. | s_t))                      entropy regularisation (equation 2)
    + kappa * sum_i KL(pi_ref,i(. | s_t) || pi_i(. | s_t))  (``kl_coef``; 0 in the paper)

with Adam (lr 7e-4), gradients clipped to norm 0.5, gamma 0.99, beta 0.25, eta 0.1.

=======================  ==========  ======================================================
 option                   default     note
=======================  ==========  ======================================================
 ``steps``                2,000,000   env steps (game cycles) summed over all envs
 ``num_envs``             8           parallel games (one :class:`~beclone.env.vector.VecEnv`)
 ``n_steps``              5           rollout horizon per update (OpenAI baselines' A2C)
 ``masking``              off         the paper trains without masks; on = masked logits
 ``unit_masks``           off         masks conditioned on the chosen unit (unitmask.py)
 ``value_warmup``         0           first steps train only the critic (keeps BC weights;
                                      with fcn and conv only the value head)
 ``value_trunk``          on          off = the value loss stops at the layers the value
                                      shares with the policy (fcn and conv encoders)
 ``kl_coef``              0           KL to a frozen reference (``kl_ref``, default the init
                                      checkpoint), as AlphaStar's KL to its supervised policy
 ``init``                 (none)      scratch = the paper's "HA"; a BC checkpoint = BeClone,
                                      its weights transferred unchanged
 ``opponent``             Idle        a bot spec, ``checkpoint:PATH`` (frozen), or ``self``
                                      (the learner plays both seats)
 ``reward``               paper       ``paper``: resource_gather (+1 per harvest and return
                                      issued); ``completed``: harvest_completed +
                                      return_completed; ``shaped``: completed plus the
                                      paper's proposed shaping (empty-move penalty 1, harvest
                                      bonus 1)
=======================  ==========  ======================================================

The league reuses :class:`A2CTrainer`: ``trainer.train(k)`` trains ``k`` more steps
(opponents can be swapped per game with ``trainer.venv.set_opponent``) and
``trainer.save(path)`` writes a checkpoint.
"""

from __future__ import annotations

import math
import time
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
import torch
from torch import nn

from beclone.config import ConfigError
from beclone.engine.maps import map_path
from beclone.learn import unitmask
from beclone.learn.checkpoint import (
    CheckpointError,
    check_representation,
    load_model,
    read_checkpoint,
    save_checkpoint,
)
from beclone.learn.common import (
    MetricsLog,
    RunFolderError,
    read_json,
    start_run,
    torch_threads,
    write_json,
)
from beclone.learn.configs import PLAY_MODES, A2CConfig
from beclone.learn.evaluate import summarise
from beclone.learn.model import ActorCritic, MaskedCategorical, build_network

REWARD_PRESETS: dict[str, dict[str, float]] = {
    "paper": {"resource_gather": 1.0},
    "completed": {"harvest_completed": 1.0, "return_completed": 1.0},
    "shaped": {
        "harvest_completed": 1.0,
        "return_completed": 1.0,
        "shaping_empty_move": 1.0,
        "shaping_harvest_bonus": 1.0,
    },
}


def reward_weights(cfg: A2CConfig) -> dict[str, float]:
    from beclone.env.rewards import REWARD_NAMES

    if cfg.reward not in REWARD_PRESETS:
        raise ConfigError(f"a2c: field 'reward' is {cfg.reward!r}, expected one of {sorted(REWARD_PRESETS)}")
    weights = {n: 0.0 for n in REWARD_NAMES} | REWARD_PRESETS[cfg.reward]
    for k, v in cfg.reward_weights.items():
        if k not in weights:
            raise ConfigError(f"a2c: field 'reward_weights' names {k!r}; known components: {', '.join(REWARD_NAMES)}")
        weights[k] = float(v)
    return weights


def make_venv(cfg: A2CConfig, num_envs: int | None = None, seed: int | None = None, opponent: Any = "config"):
    """The config's games: a VecEnv, or with ``env_workers`` > 1 the same games over that many processes."""
    from beclone.env.workers import make_vec_env

    if opponent == "config":
        opponent = None if cfg.opponent == "self" else cfg.opponent
    workers = cfg.env_workers
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ConfigError(f"a2c: field 'env_workers' is {workers!r}, expected an integer of at least 1")
    n = num_envs or cfg.num_envs
    return make_vec_env(
        workers=min(workers, n),  # an evaluation of fewer games than workers uses fewer
        map=map_path(cfg.map),
        num_envs=n,
        representation=cfg.representation,
        repr_options=dict(cfg.repr_options),
        opponent=opponent,
        max_cycles=cfg.max_cycles,
        reward_weights=reward_weights(cfg),
        seed=cfg.seed if seed is None else seed,
    )


class BoardsVecEnv:
    """Vector envs of several board sizes side by side, their envs numbered as one (envs of ``boards[0]`` first).

    :class:`A2CTrainer` steps each board's env on its own (observations of different
    sizes do not stack) and makes every update of the rows of all of them; only a
    network that reads any board (the ``fcn`` encoder) can learn this way. Each of
    ``boards`` is a :class:`~beclone.env.vector.VecEnv` or a
    :class:`~beclone.env.seats.SeatSwappedVecEnv` of maps of one size; ``labels``
    name the sizes (``"9x8"``), and episode records gain ``board`` and env numbers
    across all boards.
    """

    def __init__(self, boards: list[Any], labels: list[str]):
        if not boards or len(boards) != len(labels):
            raise ValueError("BoardsVecEnv: needs one label per board, and at least one board")
        self.boards = list(boards)
        self.labels = list(labels)
        first = self.boards[0]
        self.representation = first.representation
        self.observation_shape = first.observation_shape
        self.action_nvec = first.action_nvec
        self.num_envs = sum(b.num_envs for b in self.boards)
        self.num_rows = sum(b.num_rows for b in self.boards)
        self.env0 = [int(x) for x in np.cumsum([0] + [b.num_envs for b in self.boards[:-1]])]

    def board_of(self, env_index: int) -> tuple[int, int]:
        """``(board, env within that board)`` of an env number."""
        for k in reversed(range(len(self.boards))):
            if env_index >= self.env0[k]:
                if env_index - self.env0[k] >= self.boards[k].num_envs:
                    break
                return k, env_index - self.env0[k]
        raise IndexError(env_index)

    def set_opponent(self, env_index: int, policy: Any) -> None:
        k, i = self.board_of(env_index)
        self.boards[k].set_opponent(i, policy)

    def game_states(self) -> list[Any]:
        return [gs for b in self.boards for gs in b.game_states()]

    def close(self) -> None:
        for b in self.boards:
            b.close()


class A2CTrainer:
    """The learner: a network, its optimizer and a VecEnv, trained ``k`` steps at a time.

    ``venv`` may be a :class:`BoardsVecEnv` (several board sizes, a network of the
    ``fcn`` encoder): each update then gathers ``n_steps`` steps of every board's envs.
    """

    def __init__(self, cfg: A2CConfig, model: ActorCritic | None = None, venv=None):
        if cfg.n_steps < 1 or cfg.num_envs < 1 or cfg.steps < 0:
            raise ConfigError("a2c: fields 'n_steps' and 'num_envs' must be positive and 'steps' not negative")
        self.cfg = cfg
        self.venv = venv if venv is not None else make_venv(cfg)
        self._boards = list(getattr(self.venv, "boards", [self.venv]))
        self._env0 = list(getattr(self.venv, "env0", [0]))
        self._labels = list(getattr(self.venv, "labels", [""]))
        rep = self.venv.representation
        self.rep_desc = rep.describe()
        if model is None:
            if cfg.init:
                model, _ = load_model(cfg.init, self.rep_desc)
            else:
                torch.manual_seed(cfg.seed)
                model = build_network(rep.observation_shape, rep.action_nvec, cfg.encoder, cfg.hidden)
        self.model = model
        self._nvecs = [tuple(int(n) for n in np.asarray(b.representation.action_nvec).ravel()) for b in self._boards]
        self.nvec = self._nvecs[0]
        if len(self._boards) > 1 and not model.reads_any_board:
            raise ConfigError(
                f"a2c: a {model.config.encoder} network reads one board size, not {', '.join(self._labels)}; "
                "train on several sizes with the fcn encoder"
            )
        self.reference: ActorCritic | None = None
        if cfg.kl_coef < 0 or not math.isfinite(cfg.kl_coef):
            raise ConfigError(f"a2c: field 'kl_coef' is {cfg.kl_coef}, expected a number >= 0")
        if cfg.kl_coef > 0:
            ref = cfg.kl_ref or cfg.init
            if not ref:
                raise ConfigError("a2c: field 'kl_coef' needs a reference network: set 'kl_ref' or 'init'")
            self.reference, _ = load_model(ref, self.rep_desc)
            self.reference.eval()
            for p in self.reference.parameters():
                p.requires_grad_(False)
        self.optimizer = torch.optim.Adam(model.parameters(), lr=cfg.lr, fused=True)
        self.global_step = 0
        self.updates = 0
        self.episodes: list[dict] = []  # finished training episodes (learner rows)
        self._gen = torch.Generator().manual_seed(cfg.seed)
        self._np_rng = np.random.default_rng(cfg.seed)
        self._obs = None
        self._masks = None

    # ----------------------------------------------------------- rollouts
    def _reset(self) -> None:
        self._obs, self._masks = [], []
        for k, board in enumerate(self._boards):
            obs, masks = board.reset(seed=self.cfg.seed * 1_000_003 + self.global_step + 104_729 * k)
            self._obs.append(torch.from_numpy(obs.copy()))
            self._masks.append(torch.from_numpy(masks.copy()))

    def _dist(self, logits: torch.Tensor, masks: torch.Tensor, k: int = 0) -> MaskedCategorical:
        return MaskedCategorical(logits, self._nvecs[k], masks if (self.cfg.masking or self.cfg.unit_masks) else None)

    def _act(self, logits: torch.Tensor, k: int) -> torch.Tensor:
        """Sample board ``k``'s rows' actions (unit masks replace the env's in ``self._masks[k]``)."""
        if not self.cfg.unit_masks:
            return self._dist(logits, self._masks[k], k).sample(self._gen)
        venv = self._boards[k]
        states = venv.game_states()
        acts, masks = unitmask.sample(
            venv.representation, [states[e] for e in venv.env_index], venv.seats, logits.numpy(), self._np_rng
        )
        self._masks[k] = torch.from_numpy(masks)
        return torch.from_numpy(acts)

    def train(self, steps: int, on_update=None) -> dict[str, float]:
        """Train for at least ``steps`` more env steps; returns the last update's losses."""
        if self._obs is None:
            self._reset()
        target = self.global_step + steps
        stats: dict[str, float] = {}
        while self.global_step < target:
            batches = [self._rollout(k) for k in range(len(self._boards))]
            stats = self._update(batches)
            self.updates += 1
            if on_update is not None:
                on_update(self, stats)
        return stats

    def _rollout(self, k: int) -> tuple:
        """``n_steps`` steps of board ``k``'s envs: observations, masks, actions, returns, learner rows."""
        cfg = self.cfg
        venv = self._boards[k]
        rows = venv.num_rows
        T = cfg.n_steps
        nvec = self._nvecs[k]
        b_obs = torch.zeros((T, rows, *venv.observation_shape))
        b_masks = torch.zeros((T, rows, int(sum(nvec))), dtype=torch.bool)
        b_actions = torch.zeros((T, rows, len(nvec)), dtype=torch.int64)
        b_rewards = torch.zeros((T, rows))
        b_dones = torch.zeros((T, rows))
        b_learn = torch.zeros((T, rows), dtype=torch.bool)
        several = len(self._boards) > 1
        with torch.no_grad():
            for t in range(T):
                b_obs[t] = self._obs[k]
                logits = self.model.logits(self._obs[k])
                action = self._act(logits, k)
                b_masks[t] = self._masks[k]
                b_actions[t] = action
                obs, masks, rewards, dones, infos = venv.step(action.numpy())
                b_rewards[t] = torch.from_numpy(rewards)
                b_dones[t] = torch.from_numpy(dones.astype(np.float32))
                b_learn[t] = torch.from_numpy(np.asarray(infos["learning"]))
                self._obs[k] = torch.from_numpy(obs.copy())
                self._masks[k] = torch.from_numpy(masks.copy())
                for ep in infos["episodes"]:
                    if ep.get("learner", True):
                        if several:
                            ep = ep | {"env": ep["env"] + self._env0[k], "board": self._labels[k]}
                        self.episodes.append(ep)
                self.global_step += venv.num_envs
            next_value = self.model.value(self._obs[k])
            returns = torch.zeros((T, rows))
            running = next_value
            for t in reversed(range(T)):
                running = b_rewards[t] + cfg.gamma * running * (1.0 - b_dones[t])
                returns[t] = running
        return b_obs, b_masks, b_actions, returns, b_learn

    def _update(self, batches: list[tuple]) -> dict[str, float]:
        """One gradient step on the learner rows of every board's rollout (each board's rows through the network
        apart, the loss a mean over all rows)."""
        cfg = self.cfg
        warmup = self.global_step <= cfg.value_warmup
        logps, ents, advs, values_all, kls = [], [], [], [], []
        for k, (b_obs, b_masks, b_actions, returns, b_learn) in enumerate(batches):
            keep = b_learn.reshape(-1)
            obs = b_obs.reshape(-1, *b_obs.shape[2:])[keep]
            if len(obs) == 0:
                continue
            masks = b_masks.reshape(-1, b_masks.shape[-1])[keep]
            actions = b_actions.reshape(-1, b_actions.shape[-1])[keep]
            ret = returns.reshape(-1)[keep]
            logits, values = self.model(obs, value_trunk=cfg.value_trunk and not warmup)
            dist = self._dist(logits, masks, k)
            logps.append(dist.log_prob(actions))
            ents.append(dist.entropy())
            advs.append(ret - values)
            values_all.append(values)
            if self.reference is not None:
                with torch.no_grad():
                    ref = self._dist(self.reference.logits(obs), masks, k)
                kls.append(dist.kl_from(ref))
        if not logps:
            return {}
        logp, advantages, values = torch.cat(logps), torch.cat(advs), torch.cat(values_all)
        entropy = torch.cat(ents).mean()
        pg_loss = -(advantages.detach() * logp).mean()
        v_loss = 0.5 * advantages.pow(2).mean()
        kl = torch.cat(kls).mean() if kls else None
        if warmup:
            loss = cfg.value_coef * v_loss
        else:
            loss = pg_loss + cfg.value_coef * v_loss - cfg.entropy_coef * entropy
            if kl is not None:
                loss = loss + cfg.kl_coef * kl
        self.optimizer.zero_grad()
        loss.backward()
        grad_norm = nn.utils.clip_grad_norm_(self.model.parameters(), cfg.max_grad_norm)
        self.optimizer.step()
        return {
            "pg_loss": pg_loss.item(),
            "value_loss": v_loss.item(),
            "entropy": entropy.item(),
            "grad_norm": float(grad_norm),
            "value_mean": values.mean().item(),
            **({"kl": kl.item()} if kl is not None else {}),
        }

    # -------------------------------------------------------- checkpoints
    def save(self, path: str | Path, optimizer: bool = True, extra_meta: dict | None = None) -> Path:
        meta = {
            "method": self.cfg.method,
            "map": self.cfg.map,
            "seed": self.cfg.seed,
            "masking": self.cfg.masking,
            "unit_masks": self.cfg.unit_masks,
            "global_step": self.global_step,
            "updates": self.updates,
            "episodes": len(self.episodes),
        } | dict(extra_meta or {})
        return save_checkpoint(
            path, self.model, self.rep_desc, optimizer=self.optimizer if optimizer else None, meta=meta
        )

    def load(self, path: str | Path) -> None:
        """Continue from a checkpoint written by :meth:`save` (weights, optimizer, step count)."""
        payload = read_checkpoint(path)
        check_representation(payload["representation"], self.rep_desc, f"checkpoint {path}")
        model, _ = load_model(path)
        self.model.load_state_dict(model.state_dict())
        if "optimizer" in payload:
            self.optimizer.load_state_dict(payload["optimizer"])
        self.global_step = int(payload["meta"].get("global_step", 0))
        self.updates = int(payload["meta"].get("updates", 0))
        self._gen = torch.Generator().manual_seed(self.cfg.seed * 7_919 + self.global_step)
        self._np_rng = np.random.default_rng([self.cfg.seed, self.global_step])
        self._obs = None


def _episode_metrics(episodes: list[dict]) -> list[dict]:
    out = []
    for e in episodes:
        fh, fr = e.get("first_harvest_cycle", -1), e.get("first_return_cycle", -1)
        out.append(
            {
                "first_harvest": fh if fh is not None and fh >= 0 else None,
                "first_return": fr if fr is not None and fr >= 0 else None,
                "r": e["reward_components"].get("resource_gather", 0.0),
                "returned": e.get("returned", 0),
                "return": e.get("return", 0.0),
            }
        )
    return out


def evaluate_model(
    model: ActorCritic,
    cfg: A2CConfig,
    episodes: int | None = None,
    seed: int | None = None,
    greedy: bool | None = None,
    masking: bool | None = None,
    unit_masks: bool | None = None,
) -> dict[str, Any]:
    """The paper's metrics of a network over fixed-seed evaluation episodes (one full episode per game)."""
    episodes = episodes or cfg.eval_episodes
    seed = cfg.eval_seed if seed is None else seed
    greedy = cfg.eval_greedy if greedy is None else greedy
    masking = cfg.masking if masking is None else masking
    unit_masks = cfg.unit_masks if unit_masks is None else unit_masks
    np_rng = np.random.default_rng(seed)
    opponent = None if cfg.opponent == "self" else cfg.opponent
    venv = make_venv(replace(cfg, opponent=cfg.opponent), num_envs=episodes, seed=seed, opponent=opponent)
    nvec = tuple(int(n) for n in np.asarray(venv.action_nvec).ravel())
    gen = torch.Generator().manual_seed(seed)
    obs, masks = venv.reset(seed=seed)
    done_env: dict[int, dict] = {}
    model.eval()
    with torch.no_grad():
        while len(done_env) < venv.num_envs:
            logits = model.logits(torch.from_numpy(obs))
            if unit_masks:
                states = venv.game_states()
                acts, _ = unitmask.sample(
                    venv.representation, [states[e] for e in venv.env_index], venv.seats, logits.numpy(), np_rng, greedy
                )
            else:
                dist = MaskedCategorical(logits, nvec, torch.from_numpy(masks) if masking else None)
                acts = (dist.mode() if greedy else dist.sample(gen)).numpy()
            obs, masks, _, _, infos = venv.step(acts)
            for ep in infos["episodes"]:
                if ep.get("learner", True) and ep["env"] not in done_env:
                    done_env[ep["env"]] = ep
    model.train()
    venv.close()
    eps = [done_env[i] for i in sorted(done_env)]
    summary = summarise(_episode_metrics(eps))
    summary["greedy"] = greedy
    summary["distinct_episodes"] = len({e.get("digest") for e in eps})  # a seed is not a game (beclone/match.py)
    summary["masking"] = masking
    summary["unit_masks"] = unit_masks
    summary["seed"] = seed
    return summary


def _mean(values: list[float]) -> float | None:
    return sum(values) / len(values) if values else None


#: What a run writes in its folder (removed when ``force`` redoes it with other settings).
RUN_OUTPUTS = ("checkpoints", "final.pt", "result.json", "metrics.csv", "tb", "eval-greedy.json", "eval-sampled.json")


def run_inputs(cfg: A2CConfig) -> dict[str, str]:
    """The digests of the checkpoints a run starts from (part of its settings)."""
    from beclone.fsutil import file_sha256

    out = {}
    for name in ("init", "kl_ref"):
        path = getattr(cfg, name)
        if path:
            if not Path(path).is_file():
                raise CheckpointError(f"checkpoint {path}: no such file (field {name!r})")
            out[name] = file_sha256(path)
    return out


def read_result(path: str | Path) -> dict[str, Any]:
    """A run's ``result.json``, checked for the fields the reports read."""
    r = read_json(path, "run result")
    if not isinstance(r, dict):
        raise RunFolderError(f"run result {path}: expected a JSON object")
    for key, kind in (("map", str), ("method", str), ("seed", int), ("steps", int), ("eval", dict)):
        if not isinstance(r.get(key), kind):
            raise RunFolderError(f"run result {path}: field {key!r} is missing or not a {kind.__name__}")
    for key in ("r", "returned", "episodes"):
        if not isinstance(r["eval"].get(key), (int, float)):
            raise RunFolderError(f"run result {path}: field 'eval.{key}' is missing or not a number")
    return r


def run(cfg: A2CConfig) -> dict[str, Any]:
    """A whole A2C run in ``cfg.out``: resumable, logged, checkpointed, evaluated at the end."""
    torch_threads(cfg.threads)
    folder, state = start_run(cfg.out, cfg, [cfg.seed], stage="a2c", inputs=run_inputs(cfg), outputs=RUN_OUTPUTS)
    last = folder / "checkpoints" / "last.pt"
    final = folder / "final.pt"
    result_path = folder / "result.json"
    if state == "same" and result_path.is_file():
        return read_result(result_path)
    trainer = A2CTrainer(cfg)
    resumed = False
    if cfg.resume and last.is_file():
        trainer.load(last)
        resumed = True
    log = MetricsLog(folder / "metrics.csv", resume=resumed)
    if resumed:
        log.truncate_after("step", trainer.global_step)
    if cfg.tensorboard and not log.enable_tensorboard(folder / "tb"):
        print("a2c: TensorBoard is not installed (pip install tensorboard); metrics go to metrics.csv only")
    t_start = time.perf_counter()
    step0 = trainer.global_step
    state = {"next_log": (trainer.global_step // cfg.log_every + 1) * cfg.log_every, "seen": len(trainer.episodes)}
    state["next_ckpt"] = (trainer.global_step // cfg.checkpoint_every + 1) * cfg.checkpoint_every
    bar = None
    if cfg.progress:
        from tqdm import tqdm

        bar = tqdm(total=cfg.steps, initial=min(trainer.global_step, cfg.steps), unit="step", desc=f"a2c {cfg.method}")

    def on_update(tr: A2CTrainer, stats: dict[str, float]) -> None:
        if bar is not None:
            bar.update(min(tr.global_step, cfg.steps) - bar.n)
        if tr.global_step >= state["next_log"] or tr.global_step >= cfg.steps:
            state["next_log"] = (tr.global_step // cfg.log_every + 1) * cfg.log_every
            new = _episode_metrics(tr.episodes[state["seen"] :])
            state["seen"] = len(tr.episodes)
            elapsed = time.perf_counter() - t_start
            row = {
                "step": tr.global_step,
                "updates": tr.updates,
                "episodes": len(tr.episodes),
                "r": _mean([e["r"] for e in new]),
                "returned": _mean([e["returned"] for e in new]),
                "episode_return": _mean([e["return"] for e in new]),
                "t_first_harvest": _mean([e["first_harvest"] for e in new if e["first_harvest"] is not None]),
                **{f"losses/{k}": v for k, v in stats.items()},
                "sps": (tr.global_step - step0) / elapsed if elapsed > 0 else 0.0,
                "elapsed_s": elapsed,
            }
            log.log(row)
            if bar is not None and row["r"] is not None:
                bar.set_postfix(r=f"{row['r']:.1f}", returned=f"{row['returned']:.1f}")
        if tr.global_step >= state["next_ckpt"]:
            state["next_ckpt"] = (tr.global_step // cfg.checkpoint_every + 1) * cfg.checkpoint_every
            tr.save(last)

    if trainer.global_step < cfg.steps:
        trainer.train(cfg.steps - trainer.global_step, on_update)
    if bar is not None:
        bar.close()
    log.close()
    trainer.save(last)
    trainer.save(final, optimizer=False)
    elapsed = time.perf_counter() - t_start
    t_eval = time.perf_counter()
    metrics = evaluate_model(trainer.model, cfg)
    result = {
        "map": cfg.map,
        "method": cfg.method,
        "seed": cfg.seed,
        "steps": trainer.global_step,
        "masking": cfg.masking,
        "unit_masks": cfg.unit_masks,
        "reward": cfg.reward,
        "eval": metrics,
        "train_seconds": elapsed,
        "eval_seconds": time.perf_counter() - t_eval,
        "steps_per_second": (trainer.global_step - step0) / elapsed
        if elapsed > 0 and trainer.global_step > step0
        else None,
        "resumed": resumed,
        "checkpoint": str(final),
    }
    write_json(result_path, result)
    trainer.venv.close()
    return result


def evaluate_mode(folder: str | Path, cfg: A2CConfig, mode: str, compute: bool = True) -> dict[str, Any] | None:
    """A finished run's final network evaluated in one play mode (``greedy`` or ``sampled``).

    The run's own mode (``cfg.eval_greedy``) is its ``result.json``'s evaluation; the
    other is played on the same episodes (same seeds) once and kept in
    ``eval-<mode>.json``, keyed on the final weights' digest and the evaluation
    settings, so that a changed network or setting is evaluated again, never reused.
    With ``compute`` false, a mode that has not been played is None.
    """
    from beclone.fsutil import file_sha256

    if mode not in PLAY_MODES:
        raise ConfigError(f"evaluation mode {mode!r}: expected one of {', '.join(PLAY_MODES)}")
    folder = Path(folder)
    greedy = mode == "greedy"
    if greedy == cfg.eval_greedy:
        return read_result(folder / "result.json")["eval"]
    final = folder / "final.pt"
    if not final.is_file():
        raise RunFolderError(f"run folder {folder}: has no final.pt to evaluate ({mode} play)")
    key = {
        "final_sha256": file_sha256(final),
        "episodes": cfg.eval_episodes,
        "seed": cfg.eval_seed,
        "greedy": greedy,
        "masking": cfg.masking,
        "unit_masks": cfg.unit_masks,
        "max_cycles": cfg.max_cycles,
        "opponent": cfg.opponent,
    }
    path = folder / f"eval-{mode}.json"
    if path.is_file():
        kept = read_json(path, "run evaluation")
        if isinstance(kept, dict) and kept.get("key") == key and isinstance(kept.get("eval"), dict):
            return kept["eval"]
    if not compute:
        return None
    venv = make_venv(cfg, num_envs=1)
    rep = venv.representation.describe()
    venv.close()
    model, _ = load_model(final, rep)
    metrics = evaluate_model(model, cfg, greedy=greedy)
    write_json(path, {"key": key, "eval": metrics})
    return metrics


def finite_or_none(v: float | None) -> float | None:
    return v if v is not None and math.isfinite(v) else None
