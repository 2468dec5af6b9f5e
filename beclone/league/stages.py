"""The league's work, done for real: demos, BC and A2C from ``beclone.learn``, games from ``beclone.tournament``.

:class:`LocalBackend` is what :func:`beclone.league.run.run` uses unless told
otherwise; each method is one stage's work, and each maps the plan onto the
config of the phase it calls:

=================  =====================================================================
 method             calls
=================  =====================================================================
 collect_demos      :func:`beclone.learn.demos.record` with the league's maps, cycle limits,
                    rules and representation, plus ``[demos].options``; part k of
                    ``demos.extra`` with its own seed, opponents, games and options
 dataset_matches    :func:`beclone.learn.demos.read_manifest`: a dataset is reused when its
                    manifest records the same representation, maps, experts, opponent,
                    games, cycle limits (each map's), action types and unit filter
 train_bc           :func:`beclone.learn.bc.run` into ``DIR/bc`` (resumable by epoch), plus
                    ``[bc].options``, on the demonstrations and every ``demos.extra``
                    dataset; with ``bc.seeds`` one run per seed into ``DIR/bc-s<seed>``,
                    ``bc.workers`` of them at once in their own processes
 train_dagger       a DAgger round: :func:`beclone.learn.demos.record` with the previous
                    BC member as the driver into ``DIR/bc-dagger-<k>/demos``, then
                    :func:`beclone.learn.bc.run` on all the data so far from its weights
                    into ``DIR/bc-dagger-<k>/bc``
 train              the A2C trainer of ``beclone.learn.a2c`` for one chunk, each env's
                    opponent set from the mix with ``VecEnv.set_opponent``; with
                    ``a2c.seat_swap`` the learner plays seat 1 in half of the envs
 evaluate           :func:`beclone.tournament.runner.run_tournament`: a gauntlet of the
                    challenger against the opponents, ``evaluation.games`` per opponent
                    and map, seats swapped, every game opened by ``evaluation.opening``
                    cycles of random play, into ``DIR/games/<challenger>/results.jsonl``
                    (resumable game by game); returns the challenger's score per opponent
 ratings            :func:`beclone.tournament.ratings.fit_ratings` over every distinct
                    stored game, anchored at the first scripted member (rating 0)
=================  =====================================================================

With maps of several board sizes (an fcn GridNet plan, see :func:`check_board_sizes`)
the demonstrations hold one dataset per size, BC and each DAgger round train on all
of them in batches of one size, and the A2C chunk's vector env is a
:class:`~beclone.learn.a2c.BoardsVecEnv` of one seat-swapped env per size, the
envs shared between the sizes (:func:`split_envs`); the chunk's stats count its
games and score on each size (``games_<WxH>``, ``score_<WxH>``).

Between chunks of one role the trainer (network, optimizer, vector env) stays
alive, so games in progress carry over a chunk boundary and a new opponent
takes an env over at that env's next game; the games that finish are credited
to the opponent they were played against. A resumed league rebuilds the
trainer from the last chunk's checkpoint (weights, optimizer, step count) and
starts fresh games: the games in progress at the kill are the work it loses.

Keys of the ``options`` tables that the league sets itself (the maps, the
representation, the folders, the seeds) are refused with an error naming the key.
"""

from __future__ import annotations

import dataclasses
import json
import shutil
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from beclone.errors import BecloneError
from beclone.league.backend import GameOutcome, TrainRequest, TrainResult
from beclone.league.evaluation import (
    check_unseen_maps,
    gauntlet_participants,
    gauntlet_scores,
    league_ratings,
    opening_problem,
)
from beclone.league.plan import Plan, PlanError
from beclone.league.state import LeagueStateError

if TYPE_CHECKING:
    from beclone.env.seats import SeatSwappedVecEnv
    from beclone.learn.a2c import BoardsVecEnv

# keys of the phase configs that the league fills in from the plan
_DEMO_OWNED = {"out", "maps", "experts", "opponents", "games", "max_cycles", "seed", "representation", "repr_options"}
_DEMO_OWNED |= {"utt", "conflicts", "force", "map_cycles", "opponent_games"}
_BC_OWNED = {"data", "out", "seed", "resume", "init"}
_A2C_OWNED = {"map", "out", "steps", "num_envs", "seed", "init", "opponent", "max_cycles", "representation"}
_A2C_OWNED |= {"repr_options", "reward_weights", "resume", "progress", "tensorboard", "log_every", "checkpoint_every"}
_A2C_OWNED |= {"kl_ref"}


def _options(cls: type, options: dict[str, Any], owned: set[str], where: str, source: str) -> dict[str, Any]:
    """Check an ``options`` table against a phase's config dataclass."""
    known = {f.name: f for f in dataclasses.fields(cls)}
    out = {}
    for k, v in options.items():
        if k in owned:
            raise PlanError(f"{source}: {where}.{k} is set by the league itself; remove it from {where}")
        if k not in known:
            allowed = ", ".join(sorted(set(known) - owned))
            raise PlanError(f"{source}: {where}.{k} is not a setting of {cls.__name__}; expected one of {allowed}")
        default = known[k].default
        out[k] = tuple(v) if isinstance(default, tuple) and isinstance(v, list) else v
    return out


def demo_config(plan: Plan, out: Path, part: int = 0):
    """The :class:`~beclone.learn.demos.DemoConfig` of a plan's demonstrations (``part`` k: ``demos.extra[k-1]``)."""
    from beclone.learn.demos import DemoConfig

    d = plan.demos
    extra = _options(DemoConfig, d.options, _DEMO_OWNED, "demos.options", plan.source)
    opponents, games, opponent_games, seed = d.opponents, d.games, dict(d.opponent_games), plan.league.seed
    if part:
        table = d.extra[part - 1]
        where = f"demos.extra[{part - 1}].options"
        extra |= _options(DemoConfig, table["options"], _DEMO_OWNED, where, plan.source)
        opponents, games, opponent_games, seed = (
            tuple(table["opponents"]),
            table["games"],
            dict(table["opponent_games"]),
            table["seed"],
        )
    return DemoConfig(
        out=str(out),
        maps=plan.league.maps,
        experts=d.experts,
        opponents=opponents,
        games=games,
        opponent_games=opponent_games,
        max_cycles=plan.league.max_cycles,
        map_cycles=plan.maps_max_cycles() if plan.league.map_cycles else (),
        seed=seed,
        representation=plan.a2c.representation,
        repr_options=dict(plan.a2c.repr_options),
        utt=plan.league.utt,
        conflicts=plan.league.conflicts,
        force=True,
        **extra,
    )


def bc_config(plan: Plan, datasets: Sequence[Path], out: Path, seed: int | None = None):
    """The BC config of a league's BC run on ``datasets`` (the demonstrations first), with ``seed`` or the league's."""
    from beclone.learn.bc import BCConfig

    extra = _options(BCConfig, plan.bc.options, _BC_OWNED, "bc.options", plan.source)
    first, *more = [str(d) for d in datasets]
    seed = plan.league.seed if seed is None else seed
    return BCConfig(data=first, extra_data=tuple(more), out=str(out), seed=seed, resume=True, **extra)


def _expected_manifest(plan: Plan, part: int = 0) -> dict[str, Any]:
    from beclone.engine.maps import load_map, map_path
    from beclone.env.representations import make_representation

    cfg = demo_config(plan, Path("unused"), part)
    gm = load_map(map_path(cfg.maps[0]))
    rep = make_representation(cfg.representation, gm.width, gm.height, **cfg.repr_options)
    return {
        "representation": rep.describe(),
        "maps": [map_path(m) for m in cfg.maps],
        "experts": list(cfg.experts),
        "opponents": list(cfg.opponents),
        "games_per_expert": cfg.games,
        "max_cycles": cfg.max_cycles,
        "map_cycles": list(cfg.map_cycles) if cfg.map_cycles else None,
        "keep_types": list(cfg.keep_types),
        "units": cfg.units,
        "seeds": {"first": cfg.seed, "count": cfg.games},
        "opponent_games": dict(cfg.opponent_games) if cfg.opponent_games else None,
        "has_actions": not cfg.state_only,
        "seats": list(cfg.seats),
        "skip_prob": cfg.skip_prob,
        "keep_games": cfg.keep_games,
    }


#: what a manifest written before a field was recorded says of it
_MANIFEST_DEFAULTS = {"seats": [0], "skip_prob": 0.0, "keep_games": "all"}


def a2c_config(plan: Plan, init: Path, seed: int, reference: Path | None = None):
    """The A2C config of a learner's chunk; ``reference`` (the league's start) is the KL reference of ``kl_coef``."""
    from beclone.learn.a2c import A2CConfig

    extra = _options(A2CConfig, plan.a2c.options, _A2C_OWNED, "a2c.options", plan.source)
    return A2CConfig(
        map=plan.a2c_maps()[0],
        num_envs=plan.a2c.num_envs,
        seed=seed,
        init=str(init),
        kl_ref=str(reference) if reference is not None else "",
        max_cycles=plan.map_max_cycles(plan.a2c_maps()[0]),  # the first map's; the league's envs have their own
        representation=plan.a2c.representation,
        repr_options=dict(plan.a2c.repr_options),
        reward_weights=dict(plan.a2c.reward_weights),
        **extra,
    )


def league_boards(plan: Plan) -> dict[str, list[str]]:
    """The maps of the league's A2C games (:meth:`Plan.a2c_maps`) by board size (``"WxH" -> maps``), in the
    order the sizes first appear."""
    from beclone.learn.demos import board_groups

    return board_groups(plan.a2c_maps())


def split_envs(n: int, boards: int) -> list[int]:
    """``n`` envs shared between ``boards`` board sizes as evenly as they go, the first sizes taking the rest."""
    return [n // boards + (k < n % boards) for k in range(boards)]


def make_league_venv(plan: Plan, seed: int, swap: bool = True) -> SeatSwappedVecEnv | BoardsVecEnv:
    """The league's vector env: ``a2c.num_envs`` games on the A2C maps (``a2c.maps``, else every league map),
    half of them from each seat.

    Maps of several board sizes (an fcn network) give a :class:`~beclone.learn.a2c.BoardsVecEnv`:
    the envs shared between the sizes (:func:`split_envs`), each size's envs on its maps, half
    of them from each seat.
    """
    from beclone.learn.a2c import BoardsVecEnv

    boards = league_boards(plan)
    if len(boards) == 1:
        return _seat_swapped(plan, list(plan.a2c_maps()), plan.a2c.num_envs, seed, swap)
    counts = split_envs(plan.a2c.num_envs, len(boards))
    parts = [
        _seat_swapped(plan, maps, n, seed + 2 * k, swap) for k, (maps, n) in enumerate(zip(boards.values(), counts))
    ]
    return BoardsVecEnv(parts, list(boards))


def _seat_swapped(plan: Plan, maps: list[str], n: int, seed: int, swap: bool) -> SeatSwappedVecEnv:
    from beclone.env.seats import SeatSwappedVecEnv
    from beclone.env.vector import VecEnv
    from beclone.learn.a2c import reward_weights

    n1 = n // 2 if swap else 0
    weights = reward_weights(a2c_config(plan, Path(""), seed))

    def half(count: int, seat: int, k: int):
        if count == 0:
            return None
        return VecEnv(
            map=maps,
            num_envs=count,
            representation=plan.a2c.representation,
            repr_options=dict(plan.a2c.repr_options),
            opponent="Idle",  # replaced per env by set_opponent before the first game
            max_cycles=plan.league.max_cycles,
            map_cycles=[plan.map_max_cycles(m) for m in maps],
            reward_weights=weights,
            utt=plan.league.utt,
            conflicts=plan.league.conflicts,
            seed=seed + k,
            learner_seat=seat,
        )

    return SeatSwappedVecEnv([half(n - n1, 0, 0), half(n1, 1, 1)])


@dataclass
class _Live:
    """A trainer kept between chunks of one role, so that games carry on across chunk boundaries."""

    trainer: Any
    last_out: Path
    current: list[str]  # the opponent of each env's game in progress


def outcome_of(episode: dict[str, Any]) -> float:
    w = episode["winner"]
    return 0.5 if w == -1 else (1.0 if w == episode["seat"] else 0.0)


def check_board_sizes(plan: Plan, sizes: set[tuple[int, int]]) -> None:
    """Maps of several board sizes need a network that reads any board: the fcn encoder on GridNet."""
    labels = ", ".join(f"{w}x{h}" for w, h in sorted(sizes))
    encoder = plan.bc.options.get("encoder", "mlp")
    fix = 'set bc.options.encoder = "fcn" with a2c.representation = "gridnet", or keep league.maps to one size'
    if encoder != "fcn":
        raise PlanError(
            f"{plan.source}: league.maps mixes board sizes ({labels}), but bc.options.encoder is {encoder!r}, "
            f"a network that reads one board size; {fix}"
        )
    if plan.a2c.representation != "gridnet":
        raise PlanError(
            f"{plan.source}: league.maps mixes board sizes ({labels}), but a2c.representation is "
            f"{plan.a2c.representation!r}, whose action layout depends on the board size; {fix}"
        )
    if plan.a2c.num_envs < len(sizes):
        raise PlanError(
            f"{plan.source}: a2c.num_envs is {plan.a2c.num_envs}, fewer than the {len(sizes)} board sizes of "
            "league.maps; every size needs at least one env"
        )


class LocalBackend:
    """Runs every stage in this process (evaluation games in ``evaluation.workers`` processes)."""

    def __init__(self, verbose: bool = True):
        self.verbose = verbose
        self._live: dict[str, _Live] = {}

    def check_plan(self, plan: Plan) -> None:
        """Refuse unknown phase options, maps that do not load and bots that cannot be built.

        Every bot is built once, as tournaments build their participants: a
        ``socket:HOST:PORT`` member connects here, so a server that is not
        there stops the league before any work.
        """
        from beclone.engine.maps import load_map, map_path
        from beclone.policy import make_policy

        for part in range(len(plan.demos.extra) + 1):
            demo_config(plan, Path("unused"), part)
        bc_config(plan, [Path("unused")], Path("unused"))
        a2c_config(plan, Path("unused"), 0)
        sizes = set()
        for i, m in enumerate(plan.league.maps):
            try:
                gm = load_map(map_path(m))
            except BecloneError as e:
                raise PlanError(f"{plan.source}: league.maps[{i}]: {e}") from None
            sizes.add((gm.width, gm.height))
        if len(sizes) > 1:
            check_board_sizes(plan, sizes)
        check_unseen_maps(plan, plan.evaluation.unseen_maps)
        problem = opening_problem(plan)
        if problem:
            raise PlanError(problem)
        for where, specs in (
            ("demos.experts", plan.demos.experts),
            ("demos.opponents", plan.demos.opponents),
            *((f"demos.extra[{k}].opponents", t["opponents"]) for k, t in enumerate(plan.demos.extra)),
            ("pool.scripted", plan.pool.scripted),
        ):
            for i, spec in enumerate(specs):
                try:
                    bot = make_policy(spec)
                except BecloneError as e:
                    raise PlanError(f"{plan.source}: {where}[{i}]: {e}") from None
                except Exception as e:
                    raise PlanError(
                        f"{plan.source}: {where}[{i}]: building {spec!r} raised {type(e).__name__}: {e}"
                    ) from None
                close = getattr(bot, "close", None)
                if callable(close):
                    close()

    # ---------------------------------------------------------------- demonstrations and BC

    def dataset_matches(self, plan: Plan, path: Path, part: int = 0) -> bool:
        from beclone.learn.demos import DatasetError, read_manifest

        try:
            manifest = read_manifest(path)
        except DatasetError:
            return False
        want = _expected_manifest(plan, part)
        return all(manifest.get(k, _MANIFEST_DEFAULTS.get(k)) == v for k, v in want.items())

    def collect_demos(self, plan: Plan, out: Path, part: int = 0) -> None:
        from beclone.learn.demos import record

        record(demo_config(plan, out, part), progress=self.verbose)

    def train_bc(self, plan: Plan, datasets: Sequence[Path], runs: Sequence[tuple[int, Path]]) -> list[Path]:
        """BC on ``datasets`` once per ``(seed, out)`` of ``runs``; returns their checkpoints.

        A finished run is reused. With ``bc.workers`` above 1 and more than one run to
        do, the runs train at once, each in a process of its own (spawned, so that
        each sets its own torch threads); the first error stops the stage.
        """
        cfgs = [bc_config(plan, datasets, out, seed) for seed, out in runs]
        todo = [c for c in cfgs if not (Path(c.out) / "summary.json").is_file()]
        workers = min(plan.bc.workers, len(todo))
        if workers > 1:
            import multiprocessing as mp
            from concurrent.futures import ProcessPoolExecutor

            with ProcessPoolExecutor(max_workers=workers, mp_context=mp.get_context("spawn")) as ex:
                list(ex.map(_bc_once, todo))
        return [_bc_once(c) for c in cfgs]

    def train_dagger(self, plan: Plan, datasets: Sequence[Path], round: int, driver: Path, out: Path) -> Path:
        """DAgger round ``round``: the ``driver`` network plays, the experts label; returns the new checkpoint.

        Records ``bc.dagger_games`` games per expert, opponent, seat and map in which
        ``driver`` plays the expert's seat (``<out>-dagger-<round>/demos``; each game to
        :meth:`Plan.dagger_maps_max_cycles`), then trains on the demonstrations and the
        data of rounds 1 to ``round`` together, starting from the driver's weights, for
        ``bc.dagger_epochs`` epochs where set (``<out>-dagger-<round>/bc``). A finished step (its
        ``manifest.json`` or ``summary.json`` written) is not redone when a killed
        league resumes.
        """
        from beclone.learn.common import torch_threads
        from beclone.learn.demos import record

        out = Path(out)
        rounds = [out.with_name(f"{out.name}-dagger-{k}") / "demos" for k in range(1, round + 1)]
        data = rounds[-1]
        bc_cfg = bc_config(plan, datasets, data.parent / "bc")
        # the driver's forward passes take BC's threads (one by default), not torch's default of one per
        # core: a league resumed at a DAgger round has not trained BC in this process, and a second thread
        # on a busy machine makes a game many times slower
        torch_threads(bc_cfg.threads)
        for k, d in enumerate(rounds[:-1], start=1):
            if not (d / "manifest.json").is_file():
                raise LeagueStateError(f"{d}: DAgger round {k}'s data is missing; round {round} trains on it")
        if not (data / "manifest.json").is_file():
            if data.exists():
                shutil.rmtree(data)  # an incomplete recording from a killed run
            cfg = dataclasses.replace(
                demo_config(plan, data),
                driver=f"checkpoint:{Path(driver).resolve()}",
                games=plan.bc.dagger_games,
                opponent_games={},  # a DAgger round plays bc.dagger_games against every opponent
                driver_greedy_games=plan.bc.dagger_greedy_games,
                seed=plan.league.seed + 1_000_003 * round,
            )
            if plan.bc.dagger_max_cycles:
                cfg = dataclasses.replace(cfg, map_cycles=plan.dagger_maps_max_cycles())
            record(cfg, progress=self.verbose)
        cfg = dataclasses.replace(
            bc_cfg,
            extra_data=bc_cfg.extra_data + tuple(str(d) for d in rounds),
            init=str(driver),
            epochs=plan.bc.dagger_epochs or bc_cfg.epochs,
        )
        return _bc_once(cfg)

    # ---------------------------------------------------------------- A2C

    def train(self, plan: Plan, request: TrainRequest) -> TrainResult:
        from beclone.learn.a2c import A2CTrainer
        from beclone.learn.common import torch_threads
        from beclone.policy import make_policy

        live = self._live.get(request.role)
        if live is None or live.last_out != Path(request.init):
            if live is not None:
                live.trainer.venv.close()
            cfg = a2c_config(plan, request.init, request.seed, request.reference)
            torch_threads(cfg.threads)
            trainer = A2CTrainer(cfg, venv=make_league_venv(plan, request.seed, swap=plan.a2c.seat_swap))
            trainer.load(request.init)  # weights, and the optimizer and step count of an A2C chunk
            live = _Live(trainer, Path(request.init), list(request.opponents))
            self._live[request.role] = live
        trainer = live.trainer
        policies = {}
        for name, spec in request.specs.items():
            policies[name] = make_policy(spec)
        for i, name in enumerate(request.opponents):
            trainer.venv.set_opponent(i, policies[name])  # from each env's next game on
        seen = len(trainer.episodes)
        step0 = trainer.global_step
        t0 = time.perf_counter()
        losses = trainer.train(request.steps)
        games = []
        for ep in trainer.episodes[seen:]:
            env = int(ep["env"])
            games.append(
                GameOutcome(
                    live.current[env],
                    outcome_of(ep),
                    int(ep["seat"]),
                    int(ep["length"]),
                    float(ep["return"]),
                    str(ep.get("digest", "")),
                )
            )
            live.current[env] = request.opponents[env]
        del trainer.episodes[:seen]  # keep memory flat over a long league
        trainer.save(request.out)
        live.last_out = Path(request.out)
        eps = trainer.episodes
        stats = {f"losses/{k}": float(v) for k, v in losses.items()}
        seconds = time.perf_counter() - t0
        stats["seconds"] = seconds
        stats["steps_per_second"] = (trainer.global_step - step0) / seconds if seconds > 0 else 0.0
        if eps:
            stats["episode_return"] = float(np.mean([e["return"] for e in eps]))
            stats["returned"] = float(np.mean([e["returned"] for e in eps]))
            stats["episode_length"] = float(np.mean([e["length"] for e in eps]))
            for seat in (0, 1):
                mine = [e["returned"] for e in eps if e["seat"] == seat]
                if mine:
                    stats[f"returned_seat{seat}"] = float(np.mean(mine))
        for label in getattr(trainer.venv, "labels", []):  # several board sizes: the chunk's games on each
            mine = [e for e in eps if e.get("board") == label]
            stats[f"games_{label}"] = float(len(mine))
            if mine:
                stats[f"score_{label}"] = float(np.mean([outcome_of(e) for e in mine]))
        return TrainResult(steps=trainer.global_step - step0, games=games, stats=stats)

    # ---------------------------------------------------------------- evaluation and ratings

    def evaluate(
        self, plan: Plan, challenger: tuple[str, str], opponents: list[tuple[str, str]], games_dir: Path, seed: int
    ) -> dict[str, float]:
        from beclone.tournament.config import MapEntry, TournamentConfig, validate
        from beclone.tournament.runner import run_tournament

        name, _ = challenger
        cfg = TournamentConfig(
            name=f"{plan.league.name}:{name}",
            participants=gauntlet_participants(plan, challenger, opponents),
            maps=tuple(MapEntry(m, plan.eval_map_max_cycles(m)) for m in plan.league.maps),
            format="gauntlet",
            gauntlet=name,
            games=plan.evaluation.games,
            seed=seed,
            utt=plan.league.utt,
            conflicts=plan.league.conflicts,
            source=plan.source,
            opening=plan.evaluation.opening,
        )
        validate(cfg)
        folder = Path(games_dir) / name
        run_tournament(
            cfg,
            folder,
            workers=plan.evaluation.workers,
            progress=self.verbose,
            report=False,
            command=f"beclone league run {plan.source}",
        )
        from beclone.tournament.results import read_results

        return gauntlet_scores(read_results(folder / "results.jsonl"), name)

    def ratings(self, plan: Plan, games_dir: Path) -> dict[str, dict[str, float]]:
        return league_ratings(plan, games_dir)


def _bc_once(cfg) -> Path:
    """Run behaviour cloning unless ``cfg.out`` holds a finished run; the checkpoint either way."""
    from beclone.learn.bc import run as run_bc

    done = Path(cfg.out) / "summary.json"
    if done.is_file():  # named inside cfg.out, so that a league folder can move
        return Path(cfg.out) / Path(json.loads(done.read_text())["checkpoint"]).name
    return Path(run_bc(cfg)["checkpoint"])
