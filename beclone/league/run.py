"""The league scheduler: demos, BC, then A2C generations with snapshots, gauntlets and ratings.

The scheduler reads top to bottom as a stage machine over :class:`LeagueState`
(see :mod:`beclone.league.state` for the folder layout and the stage list).
Each stage does one piece of work through a :class:`Backend`, then writes the
state; a killed league resumes at the stage it was in.

==============  ==========================================================================
 stage           what it does
==============  ==========================================================================
 ``demos``       reuses the plan's dataset, or one already in ``DIR/demos``, when it matches
                 the plan's demo settings; otherwise records one into ``DIR/demos``; then
                 each ``demos.extra`` dataset k the same way in ``DIR/demos-<k>``
 ``bc``          trains the BC network on them all; it becomes the pool member ``bc`` (with
                 ``bc.seeds``: one network per seed, the members ``bc-s<seed>``)
 ``bc_eval``     a gauntlet of each BC member against the pool (``evaluation.bc``), then
                 ratings; the learners start from the best of several by the champion's rule
 ``dagger``      (``bc.dagger_rounds``, one stage per round) DAgger round k: the previous BC
                 member plays while the experts label the states it reaches, a network is
                 trained on all the data so far from its weights, joins the pool as
                 ``bc-d<k>`` and plays its gauntlet. After the last BC member, the learners
                 start from the best of them by the champion's rule: the highest lowest
                 score against a scripted bot, then the higher rating, then the later one
                 (the last one when they are not evaluated)
 ``train``       one chunk of A2C for the main agent (``a2c.chunk_steps`` env steps): each
                 env's opponent is drawn from the mix, the chunk's games update the decayed
                 payoff and the snapshot trigger; ends the generation when the trigger fires
                 or the league's time or step budget is spent
 ``snapshot``    freezes the main agent as ``main-g<N>``
 ``evaluate``    a gauntlet of the new snapshot against the pool, then ratings over all
                 distinct games
 ``exploiter``   (``exploiter.enabled``) trains the main exploiter for ``exploiter.steps``
                 against main snapshots, freezes it as ``exploiter-g<N>``, plays its gauntlet
                 and resets it to the BC weights
 ``done``        nothing left: the plan's generations, time or steps are used up (with
                 ``league.generations = 0``, right after the last BC member: no A2C)
==============  ==========================================================================

Every random choice (the opponents of a chunk, the training seed of a chunk,
the seeds of evaluation games) derives from ``league.seed`` and the position
in the league (role, chunk, generation), so a resumed league draws what an
uninterrupted one would have drawn.
"""

from __future__ import annotations

import hashlib
import random
import shutil
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from beclone.league.backend import SELF, Backend, GameOutcome, TrainRequest, TrainResult
from beclone.league.evaluation import best_start
from beclone.league.payoff import Payoff
from beclone.league.plan import Plan, PlanError, load_plan, plan_from_dict
from beclone.league.pool import Member, Pool
from beclone.league.sampling import Mix, exploiter_mix, main_mix
from beclone.league.snapshots import SnapshotTrigger
from beclone.league.state import (
    FolderLock,
    LeagueState,
    LeagueStateError,
    LearnerState,
    copy_atomic,
    load_state,
    state_path,
    stored_plan,
    write_atomic,
    write_json_atomic,
)

ROLES = ("main", "exploiter")
KEEP_CHUNKS = 2


# ------------------------------------------------------------------ configuration


@dataclass(frozen=True)
class LeagueConfig:
    """What ``beclone league run`` needs."""

    #: The league plan (TOML).
    plan: str
    #: The league folder; default ``runs/league/<league.name>``.
    dir: str = ""
    #: Print one line per stage and chunk.
    verbose: bool = True


def default_dir(plan: Plan) -> Path:
    return Path("runs") / "league" / plan.league.name


def derive_seed(*parts: Any) -> int:
    h = hashlib.sha256(repr(parts).encode()).digest()
    return int.from_bytes(h[:4], "little") & 0x7FFFFFFF


# ------------------------------------------------------------------ the scheduler


class League:
    """A league folder being run: the plan, the state and the backend."""

    def __init__(self, plan: Plan, folder: Path, backend: Backend, log: Callable[[str], None] | None = None):
        self.plan = plan
        self.dir = Path(folder)
        self.backend = backend
        self.log = log or (lambda s: None)
        if state_path(self.dir).is_file():
            self.state = load_state(self.dir)
            # compare the plans as this code reads them, so that a setting added since (with its default) matches
            stored = plan_from_dict(self.state.plan, str(state_path(self.dir)))
            if stored.identity() != plan.identity():
                raise LeagueStateError(
                    f"{self.dir}: holds a league of another plan (plan identity {stored.identity()}, "
                    f"{plan.source} has {plan.identity()}); only league.generations, time_limit_s and "
                    "total_steps may change between runs: use another --dir"
                )
            self.state.identity = plan.identity()
            self.state.plan = plan.to_dict()  # a longer budget may extend a league
        else:
            self.state = LeagueState(plan=plan.to_dict(), identity=plan.identity())
            for name in plan.pool.scripted:
                if name == SELF:
                    raise PlanError(f"{plan.source}: pool.scripted: {SELF!r} is reserved for self-play")
        self.pool = Pool.from_list(self.state.members, str(state_path(self.dir)))
        for name in plan.pool.scripted:
            if name not in self.pool:
                self.pool.add(Member(name=name, kind="scripted", spec=name, role="fixed"))
        self.payoff = Payoff.from_dict(self.state.payoff) if self.state.payoff else Payoff(plan.league.payoff_decay)
        self.payoff.decay = plan.league.payoff_decay
        self._t0 = time.monotonic()
        self._elapsed0 = self.state.elapsed_s

    # -------------------------------------------------------------- bookkeeping

    def save(self) -> None:
        self.state.members = self.pool.to_list()
        self.state.payoff = self.payoff.to_dict()
        self.state.elapsed_s = self._elapsed0 + (time.monotonic() - self._t0)
        self.state.save(self.dir)

    def rel(self, p: Path) -> str:
        return str(Path(p).relative_to(self.dir))

    def path(self, rel: str) -> Path:
        p = Path(rel)
        return p if p.is_absolute() else self.dir / p

    def spec_of(self, name: str) -> str:
        return self.pool[name].policy_spec(self.dir)

    def start_name(self) -> str:
        return self.state.start or "bc"  # folders from before DAgger members start from bc

    def learner(self, role: str) -> LearnerState:
        return self.state.learners[role]

    def trigger(self, role: str) -> SnapshotTrigger:
        return SnapshotTrigger.from_dict(self.plan.snapshots, self.learner(role).trigger)

    def budget_spent(self) -> str:
        lg = self.plan.league
        elapsed = self._elapsed0 + (time.monotonic() - self._t0)
        if lg.time_limit_s and elapsed >= lg.time_limit_s:
            return f"time limit ({elapsed:.0f} s >= {lg.time_limit_s:.0f} s)"
        if lg.total_steps and "main" in self.state.learners and self.learner("main").steps >= lg.total_steps:
            return f"step budget ({self.learner('main').steps} >= {lg.total_steps})"
        return ""

    def mix(self, role: str) -> Mix:
        if role == "main":
            return main_mix(
                self.plan.mix, "main", self.pool, self.payoff, latest=SELF, max_snapshots=self.plan.pool.max_snapshots
            )
        return exploiter_mix(self.plan.exploiter, "exploiter", self.pool, self.payoff)

    # -------------------------------------------------------------- the loop

    def run(self) -> LeagueState:
        st = self.state
        if st.stage == "done" and "main" in st.learners and st.generation < self.plan.league.generations:
            if not self.budget_spent():  # the plan now allows more: a finished league goes on
                st.generation += 1
                st.stage = "train"
        check = getattr(self.backend, "check_plan", None)
        if check is not None and self.state.stage != "done":
            check(self.plan)  # bad settings stop here, before any work
        with FolderLock(self.dir):
            self._write_plan_copy()
            while True:
                stage = self.state.stage
                if stage == "done":
                    break
                getattr(self, f"stage_{stage}")()
                self.save()
        return self.state

    def _write_plan_copy(self) -> None:
        self.dir.mkdir(parents=True, exist_ok=True)
        src = Path(self.plan.source)
        if src.is_file():
            write_atomic(self.dir / "plan.toml", src.read_bytes())
        write_json_atomic(self.dir / "plan.json", self.plan.to_dict())

    # -------------------------------------------------------------- stages

    def stage_demos(self) -> None:
        plan = self.plan
        candidates = [Path(plan.demos.dataset)] if plan.demos.dataset else []
        candidates.append(self.dir / "demos")
        for c in candidates:
            if c.exists() and self.backend.dataset_matches(plan, c):
                self.log(f"demos: reusing the matching dataset {c}")
                self.state.dataset = str(c.resolve()) if c != self.dir / "demos" else "demos"
                break
        else:
            if plan.demos.dataset and not Path(plan.demos.dataset).exists():
                self.log(f"demos: {plan.demos.dataset} does not exist; recording into {self.dir / 'demos'}")
            self._record_demos(self.dir / "demos", 0)
            self.state.dataset = "demos"
        for k in range(1, len(plan.demos.extra) + 1):
            out = self.extra_dataset(k)
            if out.exists() and self.backend.dataset_matches(plan, out, k):
                self.log(f"demos: reusing the matching dataset {out} (demos.extra[{k - 1}])")
            else:
                self._record_demos(out, k)
        self.state.stage = "bc"

    def _record_demos(self, out: Path, part: int) -> None:
        """Record demonstration set ``part`` (0: ``[demos]``; k: ``demos.extra[k-1]``) into ``out``, and check it."""
        d = self.plan.demos
        what, games, own_games = (
            ("[demos]", d.games, d.opponent_games)
            if not part
            else (f"demos.extra[{part - 1}]", d.extra[part - 1]["games"], d.extra[part - 1]["opponent_games"])
        )
        if out.exists():
            shutil.rmtree(out)  # an incomplete recording from a killed run, or one of another plan
        own = "".join(f", {n} against {o}" for o, n in own_games.items())
        self.log(f"demos: recording {what}, {games} games per expert, opponent and map{own}")
        self.backend.collect_demos(self.plan, out, part)
        if not self.backend.dataset_matches(self.plan, out, part):
            raise LeagueStateError(f"{out}: the recorded dataset does not match the plan's {what} settings")

    def extra_dataset(self, k: int) -> Path:
        """The folder of the dataset of ``demos.extra[k-1]``."""
        return self.dir / f"demos-{k}"

    def datasets(self) -> list[Path]:
        """Every dataset BC trains on: the demonstrations, then each ``demos.extra`` dataset."""
        extra = [self.extra_dataset(k) for k in range(1, len(self.plan.demos.extra) + 1)]
        return [self.path(self.state.dataset), *extra]

    def stage_bc(self) -> None:
        runs = self.plan.bc_runs()
        todo = [(name, seed) for name, seed in runs if name not in self.pool]
        if todo:
            many = f", seeds {', '.join(str(seed) for _, seed in todo)}" if self.plan.bc.seeds else ""
            self.log(f"bc: training the behaviour-cloning start{many}")
            outs = self.backend.train_bc(self.plan, self.datasets(), [(seed, self.dir / name) for name, seed in todo])
            for (name, _), out in zip(todo, outs):
                out = Path(out)
                if not out.is_file():
                    raise LeagueStateError(f"{out}: behaviour cloning wrote no checkpoint")
                self.pool.add(Member(name=name, kind="bc", checkpoint=self.rel(out), role="bc"))
        self.state.stage = "bc_eval"

    def stage_bc_eval(self) -> None:
        if self.plan.evaluation.bc and self.plan.evaluation.games:
            for name, _ in self.plan.bc_runs():
                if name in self.state.scores:
                    continue  # played, rated and saved before a kill: its ratings are of the games before the next
                self._gauntlet(name, generation=0)
                self.save()
        self._after_bc_member()

    def stage_dagger(self) -> None:
        k = self.state.dagger_round + 1
        name = f"bc-d{k}"
        if name not in self.pool:
            driver = self.pool["bc" if k == 1 else f"bc-d{k - 1}"]
            self.log(f"dagger: round {k} of {self.plan.bc.dagger_rounds}, {driver.name} playing")
            out = Path(
                self.backend.train_dagger(self.plan, self.datasets(), k, self.path(driver.checkpoint), self.dir / "bc")
            )
            if not out.is_file():
                raise LeagueStateError(f"{out}: DAgger round {k} wrote no checkpoint")
            self.pool.add(Member(name=name, kind="bc", checkpoint=self.rel(out), role="bc", parent=driver.name))
            self.save()
        if self.plan.evaluation.bc and self.plan.evaluation.games:
            self._gauntlet(name, generation=0)
        self.state.dagger_round = k
        self._after_bc_member()

    def _after_bc_member(self) -> None:
        """Another DAgger round, or the learners' start."""
        if self.state.dagger_round < self.plan.bc.dagger_rounds:
            self.state.stage = "dagger"
            return
        bcs = [m.name for m in self.pool if m.kind == "bc"]
        scripted = [m.name for m in self.pool.scripted()]
        ratings = self.state.ratings[-1]["ratings"] if self.state.ratings else {}
        start = best_start(bcs, self.state.scores, scripted, {n: v["rating"] for n, v in ratings.items()})
        self.state.start = start
        self.state.bc_checkpoint = self.pool[start].checkpoint
        roles = ["main"] + (["exploiter"] if self.plan.exploiter.enabled else [])
        for role in roles:
            self.state.learners[role] = LearnerState(checkpoint=self.state.bc_checkpoint)
        if len(bcs) > 1:
            self.log(f"start: the learners start from {start}")
        if self.plan.league.generations == 0:
            self.log("done: the plan has no A2C generations; the league ends with its BC members")
            self.state.generation = 0  # none trained: a plan with generations later goes on with the first
            self.state.stage = "done"
            return
        self.state.stage = "train"

    def stage_train(self) -> None:
        reason = self.budget_spent()
        trig = self.trigger("main")
        if reason:
            self.log(f"train: {reason}")
            self.state.stage = "snapshot" if trig.steps > 0 else "done"
            return
        trig_reason = self._train_chunk("main", trig)
        if trig_reason:
            self.log(f"generation {self.state.generation}: snapshot due: {trig_reason}")
            self.state.stage = "snapshot"

    def stage_snapshot(self) -> None:
        g = self.state.generation
        name = f"main-g{g}"
        learner = self.learner("main")
        dst = self.dir / "snapshots" / f"{name}.pt"
        copy_atomic(self.path(learner.checkpoint), dst)
        if name not in self.pool:
            parent = self.pool.latest("main")
            self.pool.add(
                Member(
                    name=name,
                    kind="snapshot",
                    checkpoint=self.rel(dst),
                    role="main",
                    generation=g,
                    parent=parent.name if parent else self.start_name(),
                    step=learner.steps,
                )
            )
        learner.trigger = {}
        self.log(f"snapshot: {name} at step {learner.steps}")
        self.state.stage = "evaluate"

    def stage_evaluate(self) -> None:
        g = self.state.generation
        self._gauntlet(f"main-g{g}", generation=g)
        if self.plan.exploiter.enabled and not self.budget_spent():
            self.state.stage = "exploiter"
        else:
            self._next_generation()

    def stage_exploiter(self) -> None:
        g = self.state.generation
        name = f"exploiter-g{g}"
        learner = self.learner("exploiter")
        if name not in self.pool:
            if learner.generation_steps < self.plan.exploiter.steps:
                self._train_chunk("exploiter", None)
                return  # the state is saved after each chunk
            dst = self.dir / "snapshots" / f"{name}.pt"
            copy_atomic(self.path(learner.checkpoint), dst)
            self.pool.add(
                Member(
                    name=name,
                    kind="snapshot",
                    checkpoint=self.rel(dst),
                    role="exploiter",
                    generation=g,
                    parent=self.start_name(),
                    step=learner.steps,
                )
            )
            self.log(f"snapshot: {name} at step {learner.steps}")
            self.save()
        mains = [m.name for m in self.pool.snapshots("main")]
        self._gauntlet(name, generation=g, opponents=mains)
        # AlphaStar's main exploiter starts again from the supervised weights after every snapshot
        learner.checkpoint = self.state.bc_checkpoint
        learner.generation_steps = 0
        self._next_generation()

    # -------------------------------------------------------------- pieces

    def _next_generation(self) -> None:
        g = self.state.generation
        if g >= self.plan.league.generations or self.budget_spent():
            self.state.stage = "done"
        else:
            self.state.generation = g + 1
            self.state.stage = "train"

    def _train_chunk(self, role: str, trig: SnapshotTrigger | None) -> str:
        """Train one chunk of ``role``; return why a snapshot is due ("" if none)."""
        plan = self.plan
        learner = self.learner(role)
        chunk = learner.chunk
        mix = self.mix(role)
        rng = random.Random(derive_seed(plan.league.seed, "opponents", role, chunk))
        opponents = mix.sample(rng, plan.a2c.num_envs)
        steps = plan.a2c.chunk_steps
        if role == "exploiter":
            steps = min(steps, plan.exploiter.steps - learner.generation_steps)
        current = f"checkpoint:{self.path(learner.checkpoint).resolve()}"
        specs = {n: current if n == SELF else self.spec_of(n) for n in set(opponents)}
        out = self.dir / "learners" / role / f"chunk-{chunk + 1:06d}.pt"
        request = TrainRequest(
            role=role,
            init=self.path(learner.checkpoint),
            out=out,
            opponents=opponents,
            specs=specs,
            steps=steps,
            seed=derive_seed(plan.league.seed, "train", role, chunk),
            reference=self.path(self.state.bc_checkpoint) if self.state.bc_checkpoint else None,
        )
        result = self.backend.train(plan, request)
        if not out.is_file():
            raise LeagueStateError(f"{out}: the trainer wrote no checkpoint")
        # fold the chunk's games into the payoff and the trigger (self-play games say nothing about the pool)
        if trig is None:
            trig = SnapshotTrigger.from_dict(plan.snapshots, learner.trigger)
        scores: dict[str, list[float]] = {}
        for game in result.games:
            scores.setdefault(game.opponent, []).append(game.score)
            if game.opponent != SELF:
                self.payoff.update(role, game.opponent, game.score)
                trig.record_game(game.score)
        trig.record_steps(result.steps)
        previous = learner.checkpoint
        learner.checkpoint = self.rel(out)
        learner.steps += result.steps
        learner.chunk = chunk + 1
        learner.generation_steps += result.steps
        learner.trigger = trig.to_dict()
        self.state.mix[role] = mix.to_dict()
        entry = {
            "role": role,
            "generation": self.state.generation,
            "chunk": chunk + 1,
            "steps": learner.steps,
            "games": len(result.games),
            # distinct training games (None when the backend gives no digests)
            "distinct_games": len({g.digest for g in result.games}) if all(g.digest for g in result.games) else None,
            "win_rate": {k: sum(v) / len(v) for k, v in sorted(scores.items())},
            "opponents": {k: opponents.count(k) for k in sorted(set(opponents))},
            "trigger_win_rate": trig.win_rate,
            **{k: float(v) for k, v in result.stats.items()},
        }
        self.state.history.append(entry)
        wr = sum(g.score for g in result.games) / len(result.games) if result.games else float("nan")
        self.log(
            f"{role} g{self.state.generation} chunk {chunk + 1}: {learner.steps} steps, "
            f"{len(result.games)} games, score {wr:.2f}"
        )
        self.save()
        self._prune(role, keep={learner.checkpoint, previous})
        return trig.reason() if role == "main" else ""

    def _prune(self, role: str, keep: set[str]) -> None:
        folder = self.dir / "learners" / role
        files = sorted(folder.glob("chunk-*.pt"))
        for f in files[:-KEEP_CHUNKS]:
            if self.rel(f) not in keep:
                f.unlink(missing_ok=True)

    def _gauntlet(self, name: str, generation: int, opponents: list[str] | None = None) -> None:
        plan = self.plan
        if opponents is None:
            if plan.evaluation.opponents:
                opponents = [n for n in plan.evaluation.opponents if n in self.pool and n != name]
            else:
                opponents = [m.name for m in self.pool if m.name != name and m.role != "exploiter"]
        if plan.evaluation.games and opponents:
            self.log(f"evaluate: {name} against {', '.join(opponents)} ({plan.evaluation.games} games each)")
            scores = self.backend.evaluate(
                plan,
                (name, self.spec_of(name)),
                [(n, self.spec_of(n)) for n in opponents],
                self.dir / "games",
                derive_seed(plan.league.seed, "evaluate", name),
            )
            self.state.scores[name] = {k: float(v) for k, v in sorted(scores.items())}
        ratings = self.backend.ratings(plan, self.dir / "games")
        self.state.ratings = [r for r in self.state.ratings if r.get("after") != name]
        self.state.ratings.append({"generation": generation, "after": name, "ratings": ratings})


def open_league(config: LeagueConfig, backend: Backend | None = None) -> League:
    plan = load_plan(config.plan)
    folder = Path(config.dir) if config.dir else default_dir(plan)
    if backend is None:
        from beclone.league.stages import LocalBackend

        backend = LocalBackend(verbose=config.verbose)
    return League(plan, folder, backend, log=print if config.verbose else None)


def run(config: LeagueConfig, backend: Backend | None = None) -> LeagueState:
    """Run (or resume) the league of ``config`` until its plan is used up."""
    return open_league(config, backend).run()


__all__ = [
    "SELF",
    "Backend",
    "GameOutcome",
    "League",
    "LeagueConfig",
    "TrainRequest",
    "TrainResult",
    "best_start",
    "derive_seed",
    "open_league",
    "run",
    "stored_plan",
]
