"""The games of a tournament: who plays whom, where, from which seat, with which seed.

A *pairing* is an unordered pair of participants: every pair in a round robin,
the challenger against each other participant in a gauntlet (plus, with
``self_play``, each participant against itself). Each pairing plays
``games / 2`` *rounds* on every map; a round is two games with the seats
swapped and the same seed (a self-play pairing plays one game per round,
since swapping identical seats gives the same game).

Seeds and match ids are pure functions of what the game is, never of the order
games run in, so any game can be replayed alone and any number of workers
gives the same results:

==============  ==================================================================
 seed            first 31 bits of sha256("seed", base seed, the pairing's two
                 display names sorted, map path, round)
 match_id        first 16 hex digits of sha256 of everything that decides the
                 game: both seats' participants (name, spec, kwargs, and the
                 sha256 of the file a ``checkpoint:`` or ``file.py:`` spec
                 names, or of a packaged agent's weights), map, cycle limit, seed, round, unit-type version,
                 conflict policy, observability, time budget and random opening
==============  ==================================================================

A participant's spec may name the map, for networks that are trained per map:
``{map}`` becomes the map's short name (``baseTwoWorkersMaxResources4x4``) and
``{map_folder}`` the folder of its path (``4x4`` for ``4x4/baseTwo...4x4.xml``),
so ``checkpoint:runs/reproduce/runs/{map_folder}-beclone-s1/final.pt`` picks the
network of each map. The substituted spec is what the game and its match id use.

Games are listed round by round, so that early standings already cover every pairing.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from beclone.fsutil import file_sha256
from beclone.tournament.config import MapEntry, Participant, TournamentConfig


@dataclass(frozen=True)
class GameSpec:
    """Everything a worker needs to play one game; picklable and JSON-able."""

    match_id: str
    tournament: str
    round: int
    map_path: str
    map_label: str
    max_cycles: int
    seed: int
    p0: Participant
    p1: Participant
    utt: int = 2
    conflicts: str = "cancel-both"
    partial: bool = False
    time_budget_ms: float = 0.0
    timeout_s: float = 600.0
    trace: str = ""
    opening: int = 0

    @property
    def time_budget(self) -> float | None:
        return self.time_budget_ms / 1000.0 if self.time_budget_ms > 0 else None

    def with_trace(self, path: str) -> GameSpec:
        return dataclasses.replace(self, trace=path)


def spec_file(spec: str) -> str | None:
    """The file a ``checkpoint:PATH`` or ``path/file.py:Class`` spec names, or the weights of a packaged
    agent a spec names (``BeClone-8x8``), if any: new weights under the same name are another player."""
    if spec.startswith("checkpoint:"):
        return spec[len("checkpoint:") :]
    if ":" in spec:
        left = spec.rsplit(":", 1)[0]
        if left.endswith(".py") or "/" in left or "\\" in left:
            return left
        return None
    from beclone.trained import packaged_model

    model = packaged_model(spec.split("(", 1)[0].strip())
    return str(model) if model is not None else None


def file_hash(spec: str) -> str:
    """sha256 of the file a spec names ('' when it names none or the file is missing)."""
    path = spec_file(spec)
    if path and Path(path).is_file():
        return file_sha256(path)
    return ""


def derive_seed(base_seed: int, a: str, b: str, map_path: str, round_: int) -> int:
    """The seed of a pairing's round on a map; the same for both seat orders."""
    lo, hi = sorted((a, b))
    text = json.dumps(["seed", base_seed, lo, hi, map_path, round_])
    return int(hashlib.sha256(text.encode()).hexdigest()[:8], 16) & 0x7FFFFFFF


def match_id(fields: dict[str, Any]) -> str:
    text = json.dumps(fields, sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def pairings(cfg: TournamentConfig) -> list[tuple[Participant, Participant]]:
    """The unordered pairings of a tournament, in participant order."""
    ps = cfg.participants
    out: list[tuple[Participant, Participant]] = []
    if cfg.format == "gauntlet":
        champ = cfg.participant(cfg.gauntlet)
        out = [(champ, p) for p in ps if p.name != champ.name]
    else:
        out = [(ps[i], ps[j]) for i in range(len(ps)) for j in range(i + 1, len(ps))]
    if cfg.self_play:
        out += [(p, p) for p in ps if cfg.format != "gauntlet" or p.name == cfg.gauntlet]
    return out


def on_map(p: Participant, m: MapEntry) -> Participant:
    """The participant as it plays on map ``m`` (``{map}`` and ``{map_folder}`` in its spec replaced)."""
    if "{map" not in p.spec:
        return p
    parts = m.path.replace("\\", "/").split("/")
    folder = parts[-2] if len(parts) > 1 else ""
    return dataclasses.replace(p, spec=p.spec.replace("{map}", m.label).replace("{map_folder}", folder))


def build_schedule(cfg: TournamentConfig) -> list[GameSpec]:
    """All games of a tournament, round by round (see the module docstring)."""
    hashes: dict[str, str] = {}

    def ident(p: Participant) -> dict[str, Any]:
        if p.spec not in hashes:
            hashes[p.spec] = file_hash(p.spec)
        return {**p.identity(), "file_sha256": hashes[p.spec]}

    games: list[GameSpec] = []
    pairs = pairings(cfg)
    for r in range(cfg.rounds):
        for m in cfg.maps:
            for a, b in pairs:
                seed = derive_seed(cfg.seed, a.name, b.name, m.path, r)
                seats = [(a, b)] if a.name == b.name else [(a, b), (b, a)]
                for p0, p1 in seats:
                    games.append(_game(cfg, m, r, seed, on_map(p0, m), on_map(p1, m), ident))
    return games


def _game(cfg: TournamentConfig, m: MapEntry, r: int, seed: int, p0: Participant, p1: Participant, ident) -> GameSpec:
    fields = {
        "p0": ident(p0),
        "p1": ident(p1),
        "map": m.path,
        "max_cycles": m.max_cycles,
        "seed": seed,
        "round": r,
        "utt": cfg.utt,
        "conflicts": cfg.conflicts,
        "partial": cfg.partial,
        "time_budget_ms": cfg.time_budget_ms,
    }
    if cfg.opening:  # (absent when 0, so that the ids of games without an opening stay what they were)
        fields["opening"] = cfg.opening
    return GameSpec(
        match_id=match_id(fields),
        tournament=cfg.name,
        round=r,
        map_path=m.path,
        map_label=m.label,
        max_cycles=m.max_cycles,
        seed=seed,
        p0=p0,
        p1=p1,
        utt=cfg.utt,
        conflicts=cfg.conflicts,
        partial=cfg.partial,
        time_budget_ms=cfg.time_budget_ms,
        timeout_s=cfg.game_timeout_s,
        opening=cfg.opening,
    )
