"""A deterministic stand-in for the real league backend, with kill points."""

from __future__ import annotations

import json
import random
from pathlib import Path

from beclone.league.backend import SELF, GameOutcome, TrainRequest, TrainResult


class Killed(BaseException):
    """Stands for the process being killed (not an Exception, so nothing catches it by accident)."""


def _strength(path: Path) -> float:
    return json.loads(Path(path).read_text())["strength"]


def _write(path: Path, strength: float) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps({"strength": strength}))


BOT_STRENGTH = {"Idle": 0.0, "WorkerRush": 1.0}


class FakeBackend:
    def __init__(
        self,
        kill_at: tuple[str, int, str] | None = None,
        dagger_strengths: tuple[float, ...] = (),
        bc_strengths: dict[int, float] | None = None,
    ):
        # kill_at = (method, n-th call, "before" | "after" its work)
        self.kill_at = kill_at
        self.dagger_strengths = dagger_strengths  # the strength of each DAgger round's network (default: +0.1 a round)
        self.bc_strengths = bc_strengths or {}  # the strength of each BC seed's network (default 0.5)
        self.calls: dict[str, int] = {}

    def _maybe_kill(self, method: str, when: str) -> None:
        if self.kill_at and self.kill_at[0] == method and self.kill_at[2] == when:
            if self.calls.get(method, 0) == self.kill_at[1]:
                raise Killed(f"{method} #{self.kill_at[1]} {when}")

    def _enter(self, method: str) -> None:
        self.calls[method] = self.calls.get(method, 0) + 1
        self._maybe_kill(method, "before")

    @staticmethod
    def _manifest(plan, part):
        games = plan.demos.extra[part - 1]["games"] if part else plan.demos.games
        return {"experts": list(plan.demos.experts), "games": games, "part": part}

    def dataset_matches(self, plan, path, part=0):
        m = Path(path) / "manifest.json"
        return m.is_file() and json.loads(m.read_text()) == self._manifest(plan, part)

    def collect_demos(self, plan, out, part=0):
        self._enter("collect_demos")
        out.mkdir(parents=True)
        (out / "shard-0.bin").write_bytes(b"x" * 10)
        self._maybe_kill("collect_demos", "after")  # killed before the manifest: an incomplete dataset
        (out / "manifest.json").write_text(json.dumps(self._manifest(plan, part)))

    def train_bc(self, plan, datasets, runs):
        self._enter("train_bc")
        self.bc_datasets = [Path(d) for d in datasets]
        for d in datasets:
            assert (Path(d) / "manifest.json").is_file()
        outs = []
        for seed, out in runs:
            _write(out / "final.pt", self.bc_strengths.get(seed, 0.5))
            outs.append(out / "final.pt")
            self._maybe_kill("train_bc", "after")
        return outs

    def train_dagger(self, plan, datasets, round, driver, out):
        self._enter("train_dagger")
        for d in datasets:
            assert (Path(d) / "manifest.json").is_file()
        s = self.dagger_strengths[round - 1] if self.dagger_strengths else _strength(driver) + 0.1
        ckpt = Path(out).with_name(f"{Path(out).name}-dagger-{round}") / "bc" / "final.pt"
        _write(ckpt, s)
        self._maybe_kill("train_dagger", "after")
        return ckpt

    def _opp_strength(self, spec: str) -> float:
        if spec.startswith("checkpoint:"):
            return _strength(Path(spec[len("checkpoint:") :]))
        return BOT_STRENGTH[spec]

    def train(self, plan, request: TrainRequest) -> TrainResult:
        self._enter("train")
        s = _strength(request.init)
        rng = random.Random(request.seed)
        games = []
        for opp in request.opponents:
            if opp == SELF:
                games.append(GameOutcome(SELF, 0.5))
                continue
            p = min(1.0, max(0.0, 0.5 + s - self._opp_strength(request.specs[opp])))
            games.append(GameOutcome(opp, 1.0 if rng.random() < p else 0.0))
        _write(request.out, s + request.steps / 1000.0)
        self._maybe_kill("train", "after")
        return TrainResult(steps=request.steps, games=games, stats={"mean_return": s})

    def evaluate(self, plan, challenger, opponents, games_dir, seed):
        self._enter("evaluate")
        games_dir.mkdir(parents=True, exist_ok=True)
        store = games_dir / "results.jsonl"
        done = set()
        if store.exists():
            done = {json.loads(line)["id"] for line in store.read_text().splitlines()}
        name, spec = challenger
        rng = random.Random(seed)
        for i, (opp, ospec) in enumerate(opponents):
            for g in range(plan.evaluation.games):
                gid = f"{name}|{opp}|{g}"
                score = 1.0 if rng.random() < 0.5 + self._opp_strength(spec) - self._opp_strength(ospec) else 0.0
                if gid in done:
                    continue
                with store.open("a") as f:
                    f.write(json.dumps({"id": gid, "a": name, "b": opp, "score": score}) + "\n")
                if i == len(opponents) - 1 and g == 1:
                    self._maybe_kill("evaluate", "after")  # mid-gauntlet
        scores: dict[str, list[float]] = {}
        for line in store.read_text().splitlines():
            r = json.loads(line)
            if r["a"] == name:
                scores.setdefault(r["b"], []).append(r["score"])
        return {k: sum(v) / len(v) for k, v in scores.items()}

    def ratings(self, plan, games_dir):
        store = games_dir / "results.jsonl"
        tally: dict[str, list[float]] = {}
        if store.exists():
            for line in store.read_text().splitlines():
                r = json.loads(line)
                tally.setdefault(r["a"], []).append(r["score"])
                tally.setdefault(r["b"], []).append(1 - r["score"])
        return {
            k: {"rating": 400 * (sum(v) / len(v) - 0.5), "ci95": 100.0, "games": len(v)}
            for k, v in sorted(tally.items())
        }
