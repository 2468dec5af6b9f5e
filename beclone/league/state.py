"""All of a league's state, in its folder, written atomically.

Layout of a league folder::

    DIR/
      league.json          this state (members, payoff, triggers, ratings, history, the stage reached)
      plan.toml            the plan the league was started from (a copy)
      plan.json            the same plan, resolved (every default written out)
      demos/               the demonstration dataset (unless the plan reuses one elsewhere)
      bc/                  the behaviour-cloning checkpoint
      bc-dagger-<k>/       DAgger round k: the games the previous round's network played ("demos/")
                           with the experts' labels, and the network trained on all the data so far ("bc/")
      learners/<role>/     the learners' working checkpoints, one file per chunk (the newest two kept)
      snapshots/           frozen members: main-g1.pt, exploiter-g1.pt, ...
      games/               the tournament results store of every evaluation game
      report/              what ``beclone league report`` writes

``league.json`` is replaced with ``os.replace`` after a complete write to a
temporary file beside it, and it only ever names files that were completely
written before it: a league killed at any moment resumes from the last state
written, losing at most the work since then, and its pool never names a
missing or half-written checkpoint.

Stages, in order (``stage`` is the next one to run; ``generation`` the
generation it belongs to)::

    demos -> bc -> bc_eval -> [dagger (one per round)] -> train -> snapshot -> evaluate -> [exploiter]
          -> train (next generation) ... -> done

The BC members (``bc`` and one ``bc-d<k>`` per DAgger round) are all in the
pool; ``start`` names the one every learner starts from (and the exploiter
returns to), and ``scores`` holds each evaluated member's gauntlet score
against each opponent.
"""

from __future__ import annotations

import json
import os
import shutil
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from beclone.errors import BecloneError
from beclone.fsutil import atomic_file, write_atomic

FORMAT = 1
STATE_FILE = "league.json"
STAGES = ("demos", "bc", "bc_eval", "dagger", "train", "snapshot", "evaluate", "exploiter", "done")


class LeagueStateError(BecloneError, ValueError):
    """A league folder whose state cannot be read, or that belongs to another plan."""


def write_json_atomic(path: Path, obj: Any) -> None:
    write_atomic(path, json.dumps(obj, indent=1, sort_keys=True) + "\n")


def copy_atomic(src: Path, dst: Path) -> None:
    """Copy a file so that ``dst`` is either absent/old or the complete copy."""
    with open(src, "rb") as f, atomic_file(dst) as out:
        shutil.copyfileobj(f, out)


@dataclass
class LearnerState:
    """A learning role: its current checkpoint (relative to the folder) and step counts."""

    checkpoint: str = ""
    steps: int = 0  # total env steps trained
    chunk: int = 0  # chunks trained (names the next checkpoint file)
    trigger: dict[str, Any] = field(default_factory=dict)
    generation_steps: int = 0  # steps in the current generation (the exploiter's budget)

    def to_dict(self) -> dict[str, Any]:
        return dict(self.__dict__)


@dataclass
class LeagueState:
    plan: dict[str, Any]
    identity: str
    stage: str = "demos"
    generation: int = 1
    dataset: str = ""
    bc_checkpoint: str = ""  # the checkpoint of the start member
    start: str = ""  # the BC member the learners start from
    dagger_round: int = 0  # DAgger rounds finished
    scores: dict[str, dict[str, float]] = field(default_factory=dict)  # member -> opponent -> gauntlet score
    learners: dict[str, LearnerState] = field(default_factory=dict)
    members: list[dict[str, Any]] = field(default_factory=list)
    payoff: dict[str, Any] = field(default_factory=dict)
    ratings: list[dict[str, Any]] = field(default_factory=list)
    mix: dict[str, Any] = field(default_factory=dict)  # role -> the opponent mix of its last chunk
    history: list[dict[str, Any]] = field(default_factory=list)
    elapsed_s: float = 0.0
    format: int = FORMAT

    def to_dict(self) -> dict[str, Any]:
        d = dict(self.__dict__)
        d["learners"] = {k: v.to_dict() for k, v in self.learners.items()}
        return d

    @classmethod
    def from_dict(cls, d: dict[str, Any], source: str) -> LeagueState:
        if d.get("format") != FORMAT:
            raise LeagueStateError(f"{source}: field 'format' is {d.get('format')!r}, expected {FORMAT}")
        if d.get("stage") not in STAGES:
            raise LeagueStateError(
                f"{source}: field 'stage' is {d.get('stage')!r}, expected one of {', '.join(STAGES)}"
            )
        try:
            d = dict(d)
            d["learners"] = {k: LearnerState(**v) for k, v in d.get("learners", {}).items()}
            return cls(**d)
        except TypeError as e:
            raise LeagueStateError(f"{source}: not a league state ({e})") from None

    def save(self, folder: Path) -> None:
        write_json_atomic(Path(folder) / STATE_FILE, self.to_dict())


def state_path(folder: Path) -> Path:
    return Path(folder) / STATE_FILE


def load_state(folder: Path) -> LeagueState:
    """The state of the league in ``folder``."""
    p = state_path(folder)
    if not p.is_file():
        raise LeagueStateError(f"{folder}: not a league folder (no {STATE_FILE})")
    try:
        d = json.loads(p.read_text(encoding="utf-8"))
    except (json.JSONDecodeError, UnicodeDecodeError) as e:
        raise LeagueStateError(f"{p}: not valid JSON ({e})") from None
    if not isinstance(d, dict):
        raise LeagueStateError(f"{p}: expected a JSON object")
    return LeagueState.from_dict(d, str(p))


class FolderLock:
    """One running league per folder: ``DIR/.lock`` holds the owner's process id."""

    def __init__(self, folder: Path):
        self.path = Path(folder) / ".lock"
        self.held = False

    def __enter__(self) -> FolderLock:
        self.path.parent.mkdir(parents=True, exist_ok=True)
        for _ in range(2):
            try:
                fd = os.open(self.path, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
            except FileExistsError:
                if _alive(self._owner()):
                    raise LeagueStateError(
                        f"{self.path.parent}: another league run (process {self._owner()}) is using this folder"
                    ) from None
                self.path.unlink(missing_ok=True)  # a stale lock from a killed run
                continue
            with os.fdopen(fd, "w") as f:
                f.write(str(os.getpid()))
            self.held = True
            return self
        raise LeagueStateError(f"{self.path}: cannot take the folder lock")

    def _owner(self) -> int:
        try:
            return int(self.path.read_text().strip() or 0)
        except (OSError, ValueError):
            return 0

    def __exit__(self, *exc: Any) -> None:
        if self.held:
            self.path.unlink(missing_ok=True)
            self.held = False


def _alive(pid: int) -> bool:
    if pid <= 0 or pid == os.getpid():
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True
