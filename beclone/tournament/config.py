"""Tournament files: TOML in, a typed frozen :class:`TournamentConfig` out.

A tournament file names the participants, the maps and the rules of every game.
All keys but ``participants`` and ``maps`` are optional::

    name = "scripted"              # used for the default output folder runs/tournaments/<name>
    format = "round-robin"         # or "gauntlet": `gauntlet` plays everyone else, nobody else meets
    gauntlet = "WorkerRush"        # display name of the gauntlet's challenger (format = "gauntlet" only)
    games = 2                      # games per pairing per map; even: each seed is played from both seats
    seed = 0                       # base seed; every game's seed derives from it (see schedule.py)
    utt = 2                        # unit-type table version: 1, 2 or 3
    conflicts = "cancel-both"      # conflict policy: cancel-both, cancel-random or alternating
    partial = false                # true: partial observability (fog of war)
    max_cycles = 3000              # default cycle limit of a map; a draw when it is reached
    time_budget_ms = 100           # per-cycle decision budget of a policy (absent or 0: none); over it = loss
    game_timeout_s = 600           # wall-clock limit of one game; a game that runs longer is stopped
    opening = 0                    # cycles of seeded random play that open every game (see beclone/match.py)
    traces = false                 # true: keep a trace of every game in <out>/traces/<match_id>.jsonl.gz
    self_play = false              # true: a round robin also pits every participant against itself

    [[participants]]
    name = "LightRush"             # display name; unique; defaults to the spec
    spec = "LightRush"             # registry name, pkg.module:Class, path/file.py:Class or checkpoint:PATH
    kwargs = {}                    # keyword arguments of the policy's constructor

    [[maps]]
    path = "8x8/basesWorkers8x8.xml"   # a shipped map name or a file path
    max_cycles = 3000                  # optional, overrides the top-level max_cycles

A participant may also be a bare string (``participants = ["WorkerRush", "LightRush"]``)
and a map a bare path. Relative paths of ``path.py:Class`` specs, ``checkpoint:`` specs
and map files are taken relative to the tournament file's folder when such a file exists
there, else relative to the current folder.

Every error names the file, the field and what was expected (:class:`ConfigError`).
:func:`with_overrides` applies the command line's overrides to a parsed config.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

# the one config error, TOML loader and map-list parser
from beclone.config import ConfigError, MapEntry, MapProblem, load_toml, parse_map_list
from beclone.engine.game import CONFLICT_POLICIES

FORMATS = ("round-robin", "gauntlet")
UTT_VERSIONS = (1, 2, 3)

_TOP_KEYS = {
    "name",
    "format",
    "gauntlet",
    "games",
    "seed",
    "utt",
    "conflicts",
    "partial",
    "max_cycles",
    "time_budget_ms",
    "game_timeout_s",
    "opening",
    "traces",
    "self_play",
    "participants",
    "maps",
    "description",
}


@dataclass(frozen=True)
class Participant:
    """One entrant: a display name, a policy spec and the keyword arguments of its constructor."""

    name: str
    spec: str
    kwargs: dict[str, Any] = field(default_factory=dict, hash=False)

    def identity(self) -> dict[str, Any]:
        return {"name": self.name, "spec": self.spec, "kwargs": self.kwargs}


@dataclass(frozen=True)
class TournamentConfig:
    """A parsed tournament; see the module docstring for the meaning of each field."""

    name: str
    participants: tuple[Participant, ...]
    maps: tuple[MapEntry, ...]
    format: str = "round-robin"
    gauntlet: str = ""
    games: int = 2
    seed: int = 0
    utt: int = 2
    conflicts: str = "cancel-both"
    partial: bool = False
    time_budget_ms: float = 0.0
    game_timeout_s: float = 600.0
    traces: bool = False
    self_play: bool = False
    source: str = ""
    opening: int = 0

    @property
    def rounds(self) -> int:
        """Seeds per pairing per map; each is played once from each seat."""
        return self.games // 2

    @property
    def time_budget(self) -> float | None:
        return self.time_budget_ms / 1000.0 if self.time_budget_ms > 0 else None

    def participant(self, name: str) -> Participant:
        for p in self.participants:
            if p.name == name:
                return p
        raise KeyError(name)

    def to_dict(self) -> dict[str, Any]:
        return dataclasses.asdict(self)

    @staticmethod
    def from_dict(d: dict[str, Any]) -> TournamentConfig:
        """The inverse of :meth:`to_dict` (used for the copy saved with the results)."""
        d = dict(d)
        d["participants"] = tuple(Participant(**p) for p in d["participants"])
        d["maps"] = tuple(MapEntry(**m) for m in d["maps"])
        return TournamentConfig(**d)


def _fail(source: str, fieldname: str, expected: str, got: Any = None) -> ConfigError:
    where = f"{source}: " if source else ""
    tail = f", got {got!r}" if got is not None else ""
    return ConfigError(f"{where}field {fieldname!r}: expected {expected}{tail}")


def _int(raw: dict, key: str, default: int, source: str, minimum: int | None = None) -> int:
    v = raw.get(key, default)
    if isinstance(v, bool) or not isinstance(v, int):
        raise _fail(source, key, "an integer", v)
    if minimum is not None and v < minimum:
        raise _fail(source, key, f"an integer >= {minimum}", v)
    return v


def _num(raw: dict, key: str, default: float, source: str) -> float:
    v = raw.get(key, default)
    if isinstance(v, bool) or not isinstance(v, (int, float)) or v < 0:
        raise _fail(source, key, "a number >= 0", v)
    return float(v)


def _bool(raw: dict, key: str, default: bool, source: str) -> bool:
    v = raw.get(key, default)
    if not isinstance(v, bool):
        raise _fail(source, key, "true or false", v)
    return v


def _str(raw: dict, key: str, default: str, source: str) -> str:
    v = raw.get(key, default)
    if not isinstance(v, str):
        raise _fail(source, key, "a string", v)
    return v


def _relocate_spec(spec: str, base: Path | None) -> str:
    """Make a file-based spec relative to the tournament file's folder when the file lies there."""
    if base is None:
        return spec
    if spec.startswith("checkpoint:"):
        path = spec[len("checkpoint:") :]
        if path and not Path(path).is_absolute() and (base / path).exists():
            return "checkpoint:" + str(base / path)
        return spec
    if ":" in spec:
        left, attr = spec.rsplit(":", 1)
        if left.endswith(".py") and not Path(left).is_absolute() and (base / left).is_file():
            return f"{base / left}:{attr}"
    return spec


def _participants(raw: Any, source: str, base: Path | None) -> tuple[Participant, ...]:
    if not isinstance(raw, list) or not raw:
        raise _fail(source, "participants", "a non-empty list of [[participants]] tables or spec strings", raw)
    out: list[Participant] = []
    for i, item in enumerate(raw):
        where = f"participants[{i}]"
        if isinstance(item, str):
            item = {"spec": item}
        if not isinstance(item, dict):
            raise _fail(source, where, "a table with spec (and optional name, kwargs) or a spec string", item)
        unknown = set(item) - {"name", "spec", "kwargs"}
        if unknown:
            raise _fail(source, f"{where}.{sorted(unknown)[0]}", "only the keys name, spec and kwargs")
        spec = item.get("spec")
        if not isinstance(spec, str) or not spec.strip():
            raise _fail(
                source,
                f"{where}.spec",
                "a policy spec string (name, module:Class, file.py:Class, checkpoint:PATH)",
                spec,
            )
        name = item.get("name", spec.strip())
        if not isinstance(name, str) or not name.strip():
            raise _fail(source, f"{where}.name", "a non-empty string", name)
        kwargs = item.get("kwargs", {})
        if not isinstance(kwargs, dict):
            raise _fail(source, f"{where}.kwargs", "a table of keyword arguments", kwargs)
        out.append(Participant(name.strip(), _relocate_spec(spec.strip(), base), dict(kwargs)))
    names = [p.name for p in out]
    dupes = sorted({n for n in names if names.count(n) > 1})
    if dupes:
        raise _fail(
            source, "participants", f"unique display names (set name = ... to tell them apart); {dupes[0]!r} repeats"
        )
    return tuple(out)


def _maps(raw: Any, default_cycles: int, source: str, base: Path | None) -> tuple[MapEntry, ...]:
    def fail(problem: MapProblem, at: str, got: Any) -> ConfigError:
        if problem == "list":
            return _fail(source, "maps", "a non-empty list of map paths or [[maps]] tables", got)
        if problem == "entry":
            return _fail(source, f"maps{at}", "a map path or a table with path (and optional max_cycles)", got)
        if problem == "key":
            return _fail(source, f"maps{at}", "only the keys path and max_cycles")
        if problem == "path":
            return _fail(source, f"maps{at}", "a map name or file path", got)
        if problem == "cycles":
            whole = isinstance(got, int) and not isinstance(got, bool)
            return _fail(source, f"maps{at}", "an integer >= 1" if whole else "an integer", got)
        return _fail(source, "maps", f"each map once; {got!r} repeats")

    return parse_map_list(raw, fail, default_cycles=default_cycles, base=base)


def parse_config(raw: dict[str, Any], source: str = "", base: Path | None = None) -> TournamentConfig:
    """A config from an already-parsed TOML table (``source`` names the file in errors)."""
    if not isinstance(raw, dict):
        raise _fail(source, "(top level)", "a table")
    unknown = set(raw) - _TOP_KEYS
    if unknown:
        raise _fail(source, sorted(unknown)[0], f"one of the known keys ({', '.join(sorted(_TOP_KEYS))})")
    default_name = Path(source).stem if source else "tournament"
    name = _str(raw, "name", default_name, source).strip() or default_name
    fmt = _str(raw, "format", "round-robin", source)
    if fmt not in FORMATS:
        raise _fail(source, "format", f"one of {', '.join(FORMATS)}", fmt)
    games = _int(raw, "games", 2, source, minimum=2)
    if games % 2:
        raise _fail(source, "games", "an even number (each seed is played once from each seat)", games)
    utt = _int(raw, "utt", 2, source)
    if utt not in UTT_VERSIONS:
        raise _fail(source, "utt", f"one of {UTT_VERSIONS}", utt)
    conflicts = _str(raw, "conflicts", "cancel-both", source)
    if conflicts not in CONFLICT_POLICIES:
        raise _fail(source, "conflicts", f"one of {', '.join(CONFLICT_POLICIES)}", conflicts)
    max_cycles = _int(raw, "max_cycles", 3000, source, minimum=1)
    participants = _participants(raw.get("participants"), source, base)
    maps = _maps(raw.get("maps"), max_cycles, source, base)
    gauntlet = _str(raw, "gauntlet", "", source)
    timeout = _num(raw, "game_timeout_s", 600.0, source)
    if timeout <= 0:
        raise _fail(source, "game_timeout_s", "a number of seconds > 0", timeout)
    cfg = TournamentConfig(
        name=name,
        participants=participants,
        maps=maps,
        format=fmt,
        gauntlet=gauntlet,
        games=games,
        seed=_int(raw, "seed", 0, source, minimum=0),
        utt=utt,
        conflicts=conflicts,
        partial=_bool(raw, "partial", False, source),
        time_budget_ms=_num(raw, "time_budget_ms", 0.0, source),
        game_timeout_s=timeout,
        traces=_bool(raw, "traces", False, source),
        self_play=_bool(raw, "self_play", False, source),
        source=source,
        opening=_int(raw, "opening", 0, source, minimum=0),
    )
    validate(cfg)
    return cfg


def validate(cfg: TournamentConfig) -> None:
    """Checks that span fields (enough participants, a known gauntlet challenger)."""
    src = cfg.source
    if cfg.format == "gauntlet":
        names = [p.name for p in cfg.participants]
        if not cfg.gauntlet:
            raise _fail(src, "gauntlet", "the display name of the challenger when format = 'gauntlet'")
        if cfg.gauntlet not in names:
            raise _fail(src, "gauntlet", f"one of the participants' names ({', '.join(names)})", cfg.gauntlet)
        if len(cfg.participants) < 2:
            raise _fail(src, "participants", "at least two participants for a gauntlet")
    elif cfg.gauntlet:
        raise _fail(src, "gauntlet", "no gauntlet challenger unless format = 'gauntlet'", cfg.gauntlet)
    elif len(cfg.participants) < 2 and not cfg.self_play:
        raise _fail(src, "participants", "at least two participants (or self_play = true)")


def load_config(path: str | Path) -> TournamentConfig:
    """Read and check a tournament file (a path, or the name of a shipped plan: :mod:`beclone.plans`)."""
    from beclone.plans import resolve_plan_path

    p = resolve_plan_path(path)
    if not p.is_file():
        raise ConfigError(f"{path}: no such tournament file (expected a TOML file, e.g. tournaments/scripted.toml)")
    raw = load_toml(p, "tournament")
    return parse_config(raw, str(p), p.resolve().parent)


def with_overrides(
    cfg: TournamentConfig,
    *,
    maps: list[str] | None = None,
    participants: list[str] | None = None,
    games: int | None = None,
    max_cycles: int | None = None,
    seed: int | None = None,
    time_budget_ms: float | None = None,
    game_timeout_s: float | None = None,
    traces: bool | None = None,
) -> TournamentConfig:
    """The config with command-line overrides applied (``None`` keeps the file's value).

    ``maps`` replaces the maps (each keeps its file's cycle limit when it was listed there);
    ``participants`` keeps only the named participants (display names) or, for a name the
    file does not list, adds it as a spec; ``max_cycles`` sets the limit of every map.
    """
    src = "command line"
    changes: dict[str, Any] = {}
    if maps is not None:
        known = {m.path: m for m in cfg.maps} | {m.label: m for m in cfg.maps}
        default = cfg.maps[0].max_cycles
        entries = []
        for m in maps:
            m = m.strip()
            if not m:
                continue
            entries.append(known[m] if m in known else MapEntry(m, default))
        if not entries:
            raise _fail(src, "--maps", "a comma-separated list of maps")
        changes["maps"] = tuple(entries)
    if participants is not None:
        byname = {p.name: p for p in cfg.participants}
        chosen = []
        for n in participants:
            n = n.strip()
            if n:
                chosen.append(byname.get(n) or Participant(n, n, {}))
        if not chosen:
            raise _fail(src, "--participants", "a comma-separated list of participant names or specs")
        changes["participants"] = tuple(chosen)
    if games is not None:
        if games < 2 or games % 2:
            raise _fail(src, "--games", "an even number >= 2 (each seed is played once from each seat)", games)
        changes["games"] = games
    if max_cycles is not None:
        if max_cycles < 1:
            raise _fail(src, "--max-cycles", "a positive number of cycles", max_cycles)
        changes["maps"] = tuple(MapEntry(m.path, max_cycles) for m in changes.get("maps", cfg.maps))
    if seed is not None:
        if seed < 0:
            raise _fail(src, "--seed", "an integer >= 0", seed)
        changes["seed"] = seed
    if time_budget_ms is not None:
        if time_budget_ms < 0:
            raise _fail(src, "--time-budget-ms", "a number >= 0 (0: no budget)", time_budget_ms)
        changes["time_budget_ms"] = float(time_budget_ms)
    if game_timeout_s is not None:
        if game_timeout_s <= 0:
            raise _fail(src, "--game-timeout", "a number of seconds > 0", game_timeout_s)
        changes["game_timeout_s"] = float(game_timeout_s)
    if traces is not None:
        changes["traces"] = traces
    if not changes:
        return cfg
    out = dataclasses.replace(cfg, **changes)
    validate(out)
    return out
