"""League plans: a TOML file read into typed, frozen settings.

A plan names everything a league does; the league folder keeps a copy of it so
that a run can always be traced back to its plan. Unknown tables or keys, wrong
types and impossible values stop with one :class:`PlanError` that names the
file, the field and what was expected.

========================  ==========================================================================
 table                     keys (defaults)
========================  ==========================================================================
 ``[league]``              ``name`` (required), ``maps`` (required, list of map paths or
                           ``{ path = "...", max_cycles = N }`` tables: a map with its own
                           cycle limit), ``seed`` (0), ``utt`` (2),
                           ``conflicts`` ("cancel-both"), ``max_cycles`` (2000), ``generations`` (3;
                           0: no A2C, the league ends with its BC and DAgger members),
                           ``time_limit_s`` (0 = none), ``total_steps`` (0 = none),
                           ``payoff_decay`` (0.99)
 ``[demos]``               ``experts`` (required), ``opponents`` (["Idle"]), ``games`` (20 per expert, opponent and map),
                           ``opponent_games`` ({}: {opponent = games} for opponents that play their
                           own count of games instead of ``games``), ``options`` (table passed to
                           the demo recorder), ``dataset`` ("" = record into the league folder; a
                           path = reuse that dataset when it matches), ``extra`` ([]: more datasets,
                           each a table of ``seed`` (required), ``opponents``, ``games`` (both
                           defaulting to this table's), ``opponent_games`` ({}) and ``options``
                           (merged over this table's), recorded into ``DIR/demos-<k>``; BC trains on
                           them all, e.g. the same experts with their commands withheld at random)
 ``[bc]``                  ``options`` (table passed to behaviour cloning), ``dagger_rounds`` (0:
                           after BC, each round lets the last network play the demos' games while
                           the experts label what it meets, and retrains on all the data from its
                           weights; DAgger; every round's network joins the pool as ``bc-d<k>``
                           and the learners start from the best one), ``dagger_games`` (2 per
                           expert, opponent, seat and map), ``dagger_greedy_games`` (0: of those,
                           how many the network plays with its likeliest actions, as greedy
                           evaluation does; it samples in the rest), ``dagger_max_cycles`` (0 =
                           none: a cap on the length of every DAgger game, below its map's
                           limit), ``dagger_epochs`` (0 = ``options.epochs``: the epochs of
                           each round's retraining from the driver's weights), ``seeds`` ([]: one
                           BC member ``bc`` with ``league.seed``; a list: one member ``bc-s<seed>``
                           per seed, each with a gauntlet, the learners starting from the best of
                           them; not with ``dagger_rounds``), ``workers`` (1: how many of those BC
                           runs train at once, each in its own process)
 ``[a2c]``                 ``representation`` ("global" | "gridnet"), ``repr_options`` ({}),
                           ``num_envs`` (8), ``chunk_steps`` (4096), ``reward_weights`` ({}),
                           ``seat_swap`` (true: half the envs put the learner in seat 1;
                           false: always seat 0), ``maps`` ([] = all of ``league.maps``: the
                           league maps the training games are played on; demonstrations and
                           gauntlets keep every league map), ``options`` (table passed to the
                           A2C trainer)
 ``[pool]``                ``scripted`` (required: fixed members), ``max_snapshots`` (0 = all)
 ``[mix]``                 ``self_play`` (0.35), ``pfsp`` (0.5), ``scripted`` (0.15), ``weighting``
                           ("hard" | "var" | "linear" | "linear_capped"), ``hard_power`` (2.0),
                           ``pfsp_scripted`` (true), ``scripted_weights`` ({name = weight})
 ``[snapshots]``           ``every_steps`` (0 = off), ``win_rate`` (0 = off), ``window`` (100),
                           ``min_steps`` (0), ``max_steps`` (0 = none)
 ``[evaluation]``          ``games`` (20 per opponent, even: seats swapped), ``max_cycles``
                           (0 = the league's; the limit of maps without their own), ``opponents`` ([] = the whole pool), ``bc`` (true:
                           rate the BC start as a member), ``workers`` (1 game
                           process; 0 = in this process), ``greedy`` (false: learned
                           members sample their actions; true: they play the most likely one),
                           ``opening`` (0: cycles of seeded random play that open every
                           evaluation game, so that evaluation games start apart from the
                           training games and deterministic players play one game per seed;
                           needed with greedy evaluation and DAgger's greedy games),
                           ``unseen_maps`` ([]: maps of the league's board size the agents never
                           train on; the evaluation protocol reports them apart; entries as
                           ``league.maps``'s)
 ``[exploiter]``           ``enabled`` (false), ``steps`` (per generation), ``vs_main`` (0.5),
                           ``weighting`` ("var")
========================  ==========================================================================

**Cycle limits.** A map given as ``{ path = "...", max_cycles = N }`` plays every game
to its own limit: demonstrations, DAgger games, the A2C envs on it, gauntlets and the
evaluation protocol (:meth:`Plan.map_max_cycles`, :meth:`Plan.eval_map_max_cycles`);
a map given as a path plays to ``league.max_cycles`` (in evaluation games to
``evaluation.max_cycles`` when that is set). The limits are part of the plan's identity.

**Maps of several board sizes** (``league.maps``) need a network that reads any
board: ``[bc] options.encoder = "fcn"`` with ``a2c.representation = "gridnet"``, and
at least one env per size (the plan check refuses anything else, naming the field).
The demonstrations are then kept apart by size, BC batches within a size, and the
A2C envs are shared between the sizes (:func:`beclone.league.stages.make_league_venv`).

A ``pool.scripted`` entry may give the bot keyword arguments with literal values,
``"NaiveMCTS(iterations=20, time_budget=0)"`` (the whole string is the member's name;
:func:`beclone.policy.split_spec`).

Step counts are the A2C trainer's: game cycles summed over all envs of the
vector env (8 envs stepped once = 8 steps). The shares of ``[mix]`` are normalised; a branch without
candidates (no snapshot yet, for example) hands its share to the others.
"""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import MISSING, asdict, dataclass, field, fields, replace
from pathlib import Path
from typing import Any

from beclone.config import ConfigError, MapProblem, load_toml, parse_map_list
from beclone.engine.game import CONFLICT_POLICIES
from beclone.learn.configs import bc_settings_problem

WEIGHTINGS = ("hard", "var", "linear", "linear_capped")
REPRESENTATIONS = ("global", "gridnet")


class PlanError(ConfigError):
    """A league plan that cannot be read or does not make sense."""


@dataclass(frozen=True)
class LeagueSettings:
    name: str
    maps: tuple[str, ...]
    #: per map of ``maps``, its own cycle limit (0: ``max_cycles``); empty: ``max_cycles`` for all
    map_cycles: tuple[int, ...] = ()
    seed: int = 0
    utt: int = 2
    conflicts: str = "cancel-both"
    max_cycles: int = 2000
    generations: int = 3
    time_limit_s: float = 0.0
    total_steps: int = 0
    payoff_decay: float = 0.99


@dataclass(frozen=True)
class DemoSettings:
    experts: tuple[str, ...]
    opponents: tuple[str, ...] = ("Idle",)
    games: int = 20
    #: opponents of ``opponents`` with their own count of games (e.g. more against the bots that draw
    #: random numbers); the rest play ``games``
    opponent_games: dict[str, int] = field(default_factory=dict)
    options: dict[str, Any] = field(default_factory=dict)
    dataset: str = ""
    #: more datasets: tables with the keys of :data:`DEMO_EXTRA_KEYS`, filled in by the plan check
    extra: tuple[dict[str, Any], ...] = ()


@dataclass(frozen=True)
class BCSettings:
    options: dict[str, Any] = field(default_factory=dict)
    dagger_rounds: int = 0
    dagger_games: int = 2
    dagger_greedy_games: int = 0
    dagger_max_cycles: int = 0
    dagger_epochs: int = 0
    seeds: tuple[int, ...] = ()
    workers: int = 1


@dataclass(frozen=True)
class A2CSettings:
    representation: str = "global"
    repr_options: dict[str, Any] = field(default_factory=dict)
    num_envs: int = 8
    chunk_steps: int = 4096
    reward_weights: dict[str, float] = field(default_factory=dict)
    seat_swap: bool = True
    maps: tuple[str, ...] = ()
    options: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class PoolSettings:
    scripted: tuple[str, ...]
    max_snapshots: int = 0


@dataclass(frozen=True)
class MixSettings:
    self_play: float = 0.35
    pfsp: float = 0.5
    scripted: float = 0.15
    weighting: str = "hard"
    hard_power: float = 2.0
    pfsp_scripted: bool = True
    scripted_weights: dict[str, float] = field(default_factory=dict)


@dataclass(frozen=True)
class SnapshotSettings:
    every_steps: int = 0
    win_rate: float = 0.0
    window: int = 100
    min_steps: int = 0
    max_steps: int = 0


@dataclass(frozen=True)
class EvaluationSettings:
    games: int = 20
    max_cycles: int = 0
    opponents: tuple[str, ...] = ()
    bc: bool = True
    workers: int = 1
    greedy: bool = False
    opening: int = 0
    unseen_maps: tuple[str, ...] = ()
    #: per map of ``unseen_maps``, its own cycle limit (0: the evaluation's); empty: none has one
    unseen_cycles: tuple[int, ...] = ()


@dataclass(frozen=True)
class ExploiterSettings:
    enabled: bool = False
    steps: int = 0
    vs_main: float = 0.5
    weighting: str = "var"


@dataclass(frozen=True)
class Plan:
    """A whole league plan; ``source`` is the file it came from."""

    league: LeagueSettings
    demos: DemoSettings
    bc: BCSettings
    a2c: A2CSettings
    pool: PoolSettings
    mix: MixSettings
    snapshots: SnapshotSettings
    evaluation: EvaluationSettings
    exploiter: ExploiterSettings
    source: str = ""

    def bc_runs(self) -> list[tuple[str, int]]:
        """The BC members a league trains, with their seeds: ``bc`` (``league.seed``) or ``bc-s<seed>`` per seed."""
        if not self.bc.seeds:
            return [("bc", self.league.seed)]
        return [(f"bc-s{seed}", seed) for seed in self.bc.seeds]

    def to_dict(self) -> dict[str, Any]:
        """The plan as its TOML would say it (a map with its own limit as a ``{path, max_cycles}`` table)."""
        d = asdict(self)
        d.pop("source")
        for section, key, limits in (("league", "maps", "map_cycles"), ("evaluation", "unseen_maps", "unseen_cycles")):
            own = d[section].pop(limits)
            if any(own):
                d[section][key] = [{"path": m, "max_cycles": c} if c else m for m, c in zip(d[section][key], own)]
        return json.loads(json.dumps(d))  # tuples -> lists

    def identity(self) -> str:
        """A hash of everything that shapes the league except how long it runs."""
        d = self.to_dict()
        for key in ("generations", "time_limit_s", "total_steps"):
            d["league"].pop(key)
        for key in ("dagger_max_cycles", "dagger_epochs", "seeds"):
            if not d["bc"][key]:
                d["bc"].pop(key)  # at their default: the identity of plans written before these keys
        d["bc"].pop("workers")  # how many BC runs train at once: not what they train
        if not d["demos"]["extra"]:
            d["demos"].pop("extra")
        if not d["demos"]["opponent_games"]:
            d["demos"].pop("opponent_games")
        if not d["a2c"]["maps"]:
            d["a2c"].pop("maps")  # every league map: the identity of plans written before this key
        return hashlib.sha256(json.dumps(d, sort_keys=True).encode()).hexdigest()[:16]

    @property
    def eval_max_cycles(self) -> int:
        """The evaluation's cycle limit of a map without its own: ``evaluation.max_cycles`` or the league's."""
        return self.evaluation.max_cycles or self.league.max_cycles

    def map_max_cycles(self, map: str) -> int:
        """The cycle limit of a league map's training games (demonstrations, DAgger, A2C): its own or the league's."""
        lg = self.league
        own = dict(zip(lg.maps, lg.map_cycles))
        if map not in lg.maps:
            raise KeyError(f"{map!r} is not one of league.maps")
        return own.get(map) or lg.max_cycles

    def a2c_maps(self) -> tuple[str, ...]:
        """The league maps of the A2C training games: ``a2c.maps``, or every league map when it is empty."""
        return self.a2c.maps or self.league.maps

    def maps_max_cycles(self) -> tuple[int, ...]:
        """The cycle limit of each league map, in the order of ``league.maps``."""
        return tuple(self.map_max_cycles(m) for m in self.league.maps)

    def dagger_maps_max_cycles(self) -> tuple[int, ...]:
        """The cycle limit of each league map's DAgger games: its own limit, capped by ``bc.dagger_max_cycles``."""
        cap = self.bc.dagger_max_cycles
        return tuple(min(c, cap) if cap else c for c in self.maps_max_cycles())

    def eval_map_max_cycles(self, map: str) -> int:
        """The cycle limit of an evaluation game on ``map`` (a league or an unseen map).

        A map's own limit (its ``{ path, max_cycles }`` table), else ``evaluation.max_cycles``,
        else the league's ``max_cycles``: as a tournament's ``[[maps]]`` limit beats its
        top-level one.
        """
        lg, ev = self.league, self.evaluation
        own = dict(zip(lg.maps, lg.map_cycles)) | dict(zip(ev.unseen_maps, ev.unseen_cycles))
        return own.get(map) or self.eval_max_cycles


_SECTIONS: dict[str, type] = {
    "league": LeagueSettings,
    "demos": DemoSettings,
    "bc": BCSettings,
    "a2c": A2CSettings,
    "pool": PoolSettings,
    "mix": MixSettings,
    "snapshots": SnapshotSettings,
    "evaluation": EvaluationSettings,
    "exploiter": ExploiterSettings,
}
_REQUIRED_SECTIONS = ("league", "demos", "pool")


def _convert(value: Any, annotation: str, where: str) -> Any:
    """Check ``value`` against a field annotation (as written in this module)."""
    if annotation == "str":
        if not isinstance(value, str):
            raise PlanError(f"{where}: expected a string, got {value!r}")
        return value
    if annotation == "bool":
        if not isinstance(value, bool):
            raise PlanError(f"{where}: expected true or false, got {value!r}")
        return value
    if annotation == "int":
        if isinstance(value, bool) or not isinstance(value, int):
            raise PlanError(f"{where}: expected an integer, got {value!r}")
        return value
    if annotation == "float":
        if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
            raise PlanError(f"{where}: expected a number, got {value!r}")
        return float(value)
    if annotation == "tuple[str, ...]":
        if isinstance(value, str):
            value = [value]
        if not isinstance(value, list) or not all(isinstance(v, str) and v.strip() for v in value):
            raise PlanError(f"{where}: expected a list of non-empty strings, got {value!r}")
        return tuple(v.strip() for v in value)
    if annotation == "dict[str, float]":
        if not isinstance(value, dict):
            raise PlanError(f"{where}: expected a table of numbers, got {value!r}")
        return {k: _convert(v, "float", f"{where}.{k}") for k, v in value.items()}
    if annotation == "dict[str, int]":
        if not isinstance(value, dict):
            raise PlanError(f"{where}: expected a table of integers, got {value!r}")
        return {k: _convert(v, "int", f"{where}.{k}") for k, v in value.items()}
    if annotation == "dict[str, Any]":
        if not isinstance(value, dict):
            raise PlanError(f"{where}: expected a table, got {value!r}")
        return dict(value)
    if annotation == "tuple[int, ...]":
        if not isinstance(value, list):
            raise PlanError(f"{where}: expected a list of integers, got {value!r}")
        return tuple(_convert(v, "int", f"{where}[{i}]") for i, v in enumerate(value))
    if annotation == "tuple[dict[str, Any], ...]":
        if not isinstance(value, list):
            raise PlanError(f"{where}: expected a list of tables, got {value!r}")
        return tuple(_convert(v, "dict[str, Any]", f"{where}[{i}]") for i, v in enumerate(value))
    raise AssertionError(f"unhandled annotation {annotation}")  # pragma: no cover


# the list keys whose entries may be a map path or a ``{ path, max_cycles }`` table, and the
# hidden field that keeps each entry's own limit
_MAP_LISTS = {("league", "maps"): "map_cycles", ("evaluation", "unseen_maps"): "unseen_cycles"}


def _map_list(value: Any, where: str, default: str) -> tuple[tuple[str, ...], tuple[int, ...]]:
    """A list of maps, each a path or a ``{ path = ..., max_cycles = ... }`` table: ``(paths, own limits)``.

    Paths stay as written; a map without its own limit keeps 0 (it plays to ``default``).
    """

    def fail(problem: MapProblem, at: str, got: Any) -> PlanError:
        text = {
            "list": "expected a list of map paths or "
            f'{{ path = "...", max_cycles = N }} tables (a path plays to {default}), got {got!r}',
            "entry": f"expected a map path or a {{ path, max_cycles }} table, got {got!r}",
            "key": "unknown key; a map table has only path and max_cycles",
            "path": f"expected a map name or file path, got {got!r}",
            "cycles": f"expected a positive number of cycles, got {got!r}",
            "twice": f"{got!r} is listed twice; name each map once",
        }[problem]
        return PlanError(f"{where}{at}: {text}")

    entries = parse_map_list(value, fail, one_table=True, allow_empty=True, repeats="entry")
    limits = tuple(m.max_cycles for m in entries)
    return tuple(m.path for m in entries), limits if any(limits) else ()


def _demo_set_problem(where: str, opponents: tuple[str, ...], games: int, opponent_games: dict[str, int]) -> str:
    """What is wrong with one set of demonstrations' opponents and games (``where``: its table), or ""."""
    from beclone.learn.demos import opponent_games_problem

    if not opponents:
        return f"{where}.opponents must name at least one bot"
    if games < 1:
        return f"{where}.games must be at least 1, got {games}"
    problem = opponent_games_problem(opponent_games, opponents)
    return f"{where}.opponent_games {problem}" if problem else ""


#: the keys of a ``demos.extra`` table; ``seed`` is required
DEMO_EXTRA_KEYS = ("seed", "opponents", "games", "opponent_games", "options")


def _demo_extra(demos: DemoSettings, source: str) -> tuple[dict[str, Any], ...]:
    """``demos.extra`` checked, each table with every key of :data:`DEMO_EXTRA_KEYS` filled in."""
    out = []
    for i, table in enumerate(demos.extra):
        where = f"{source}: demos.extra[{i}]"
        unknown = sorted(set(table) - set(DEMO_EXTRA_KEYS))
        if unknown:
            raise PlanError(f"{where} has unknown key {unknown[0]!r}; expected one of {', '.join(DEMO_EXTRA_KEYS)}")
        if "seed" not in table:
            raise PlanError(f"{where} needs 'seed' (the first game seed of its games; other than the other sets')")
        entry = {
            "seed": _convert(table["seed"], "int", f"{where}.seed"),
            "opponents": list(
                _convert(table.get("opponents", list(demos.opponents)), "tuple[str, ...]", f"{where}.opponents")
            ),
            "games": _convert(table.get("games", demos.games), "int", f"{where}.games"),
            "opponent_games": _convert(table.get("opponent_games", {}), "dict[str, int]", f"{where}.opponent_games"),
            "options": _convert(table.get("options", {}), "dict[str, Any]", f"{where}.options"),
        }
        if entry["seed"] < 0:
            raise PlanError(f"{where}.seed must be 0 or more, got {entry['seed']}")
        problem = _demo_set_problem(
            f"demos.extra[{i}]", tuple(entry["opponents"]), entry["games"], entry["opponent_games"]
        )
        if problem:
            raise PlanError(f"{source}: {problem}")
        out.append(entry)
    return tuple(out)


def _section(cls: type, data: Any, source: str, name: str) -> Any:
    if not isinstance(data, dict):
        raise PlanError(f"{source}: [{name}] must be a table")
    hidden = {v for (sec, _), v in _MAP_LISTS.items() if sec == name}
    known = {f.name: f for f in fields(cls) if f.name not in hidden}
    unknown = sorted(set(data) - set(known))
    if unknown:
        raise PlanError(f"{source}: [{name}] has unknown key {unknown[0]!r}; expected one of {', '.join(known)}")
    kwargs = {}
    for f in fields(cls):
        limits = _MAP_LISTS.get((name, f.name))
        if limits is not None and f.name in data:
            default = "the league's max_cycles" if name == "league" else "the evaluation's limit"
            kwargs[f.name], kwargs[limits] = _map_list(data[f.name], f"{source}: {name}.{f.name}", default)
        elif f.name in hidden:
            continue
        elif f.name in data:
            kwargs[f.name] = _convert(data[f.name], str(f.type), f"{source}: {name}.{f.name}")
        elif f.default is MISSING and f.default_factory is MISSING:
            raise PlanError(f"{source}: [{name}] needs {f.name!r}")
    return cls(**kwargs)


def _check(plan: Plan) -> None:
    s = plan.source
    lg = plan.league
    if not lg.name.strip() or any(c in lg.name for c in "/\\"):
        raise PlanError(f"{s}: league.name must be a non-empty name without slashes, got {lg.name!r}")
    if not lg.maps:
        raise PlanError(f"{s}: league.maps must name at least one map")
    if lg.utt not in (1, 2, 3):
        raise PlanError(f"{s}: league.utt must be 1, 2 or 3, got {lg.utt}")
    if lg.conflicts not in CONFLICT_POLICIES:
        raise PlanError(f"{s}: league.conflicts must be one of {', '.join(CONFLICT_POLICIES)}, got {lg.conflicts!r}")
    if lg.max_cycles < 1:
        raise PlanError(f"{s}: league.max_cycles must be at least 1, got {lg.max_cycles}")
    if lg.generations < 0:
        raise PlanError(
            f"{s}: league.generations must be 0 (no A2C: the league ends with its BC members) or more, "
            f"got {lg.generations}"
        )
    if lg.time_limit_s < 0 or lg.total_steps < 0:
        raise PlanError(f"{s}: league.time_limit_s and league.total_steps must be 0 (none) or positive")
    if not 0.0 < lg.payoff_decay <= 1.0:
        raise PlanError(f"{s}: league.payoff_decay must be in (0, 1], got {lg.payoff_decay}")
    if not plan.demos.experts:
        raise PlanError(f"{s}: demos.experts must name at least one bot")
    d = plan.demos
    problem = _demo_set_problem("demos", d.opponents, d.games, d.opponent_games)
    if problem:
        raise PlanError(f"{s}: {problem}")
    if plan.bc.dagger_rounds < 0 or plan.bc.dagger_games < 1:
        raise PlanError(
            f"{s}: bc.dagger_rounds must be 0 or more and bc.dagger_games at least 1, "
            f"got {plan.bc.dagger_rounds} and {plan.bc.dagger_games}"
        )
    if not 0 <= plan.bc.dagger_greedy_games <= plan.bc.dagger_games:
        raise PlanError(
            f"{s}: bc.dagger_greedy_games must be between 0 and bc.dagger_games ({plan.bc.dagger_games}), "
            f"got {plan.bc.dagger_greedy_games}"
        )
    seeds = plan.bc.seeds
    if any(v < 0 for v in seeds) or len(set(seeds)) != len(seeds):
        raise PlanError(f"{s}: bc.seeds must be different seeds, each 0 or more, got {list(seeds)}")
    if seeds and plan.bc.dagger_rounds:
        raise PlanError(
            f"{s}: bc.seeds trains several BC members and bc.dagger_rounds follows one; set one of them, "
            f"not both (got {len(seeds)} seeds and {plan.bc.dagger_rounds} rounds)"
        )
    if plan.bc.workers < 1:
        raise PlanError(f"{s}: bc.workers must be at least 1 (BC runs at once), got {plan.bc.workers}")
    for key in ("dagger_max_cycles", "dagger_epochs"):
        if getattr(plan.bc, key) < 0:
            raise PlanError(f"{s}: bc.{key} must be 0 (none) or positive, got {getattr(plan.bc, key)}")
    problem = bc_settings_problem(plan.bc.options)
    if problem:
        raise PlanError(f"{s}: bc.options: {problem}")
    a = plan.a2c
    if a.representation not in REPRESENTATIONS:
        raise PlanError(
            f"{s}: a2c.representation must be one of {', '.join(REPRESENTATIONS)}, got {a.representation!r}"
        )
    if a.num_envs < 1 or a.chunk_steps < 1:
        raise PlanError(f"{s}: a2c.num_envs and a2c.chunk_steps must be at least 1")
    for i, m in enumerate(a.maps):
        if m not in lg.maps:
            raise PlanError(f"{s}: a2c.maps[{i}]: {m!r} is not one of league.maps {list(lg.maps)}")
    if len(set(a.maps)) != len(a.maps):
        raise PlanError(f"{s}: a2c.maps names a map twice")
    if not plan.pool.scripted:
        raise PlanError(f"{s}: pool.scripted must name at least one fixed member")
    if len(set(plan.pool.scripted)) != len(plan.pool.scripted):
        raise PlanError(f"{s}: pool.scripted names a bot twice")
    if plan.pool.max_snapshots < 0:
        raise PlanError(f"{s}: pool.max_snapshots must be 0 (all) or positive")
    m = plan.mix
    shares = {"self_play": m.self_play, "pfsp": m.pfsp, "scripted": m.scripted}
    for k, v in shares.items():
        if v < 0:
            raise PlanError(f"{s}: mix.{k} must be 0 or more, got {v}")
    if sum(shares.values()) <= 0:
        raise PlanError(f"{s}: mix.self_play, mix.pfsp and mix.scripted must not all be 0")
    for key, w in (("mix.weighting", m.weighting), ("exploiter.weighting", plan.exploiter.weighting)):
        if w not in WEIGHTINGS:
            raise PlanError(f"{s}: {key} must be one of {', '.join(WEIGHTINGS)}, got {w!r}")
    if m.hard_power <= 0:
        raise PlanError(f"{s}: mix.hard_power must be positive, got {m.hard_power}")
    for k, v in m.scripted_weights.items():
        if k not in plan.pool.scripted:
            raise PlanError(f"{s}: mix.scripted_weights names {k!r}, which is not in pool.scripted")
        if v < 0:
            raise PlanError(f"{s}: mix.scripted_weights.{k} must be 0 or more, got {v}")
    sn = plan.snapshots
    if sn.every_steps < 0 or sn.min_steps < 0 or sn.max_steps < 0:
        raise PlanError(f"{s}: snapshots.every_steps, min_steps and max_steps must be 0 or more")
    if not 0.0 <= sn.win_rate <= 1.0:
        raise PlanError(f"{s}: snapshots.win_rate must be in [0, 1] (0 = off), got {sn.win_rate}")
    if sn.window < 1:
        raise PlanError(f"{s}: snapshots.window must be at least 1, got {sn.window}")
    if lg.generations and sn.every_steps == 0 and sn.win_rate == 0 and sn.max_steps == 0:
        raise PlanError(f"{s}: [snapshots] needs every_steps, win_rate or max_steps, or no snapshot is ever taken")
    if sn.max_steps and sn.max_steps < sn.min_steps:
        raise PlanError(f"{s}: snapshots.max_steps ({sn.max_steps}) is below snapshots.min_steps ({sn.min_steps})")
    ev = plan.evaluation
    if ev.opening < 0:
        raise PlanError(f"{s}: evaluation.opening must be 0 or more cycles of random play, got {ev.opening}")
    trained = set(lg.maps)
    for i, m in enumerate(ev.unseen_maps):
        if m in trained:
            raise PlanError(f"{s}: evaluation.unseen_maps[{i}]: {m!r} is one of league.maps, which the agents train on")
    if ev.games < 0 or ev.games % 2:
        raise PlanError(f"{s}: evaluation.games must be an even number (seats are swapped), got {ev.games}")
    if ev.workers < 0:
        raise PlanError(f"{s}: evaluation.workers must be 0 (in this process) or more, got {ev.workers}")
    if ev.max_cycles < 0:
        raise PlanError(f"{s}: evaluation.max_cycles must be 0 (the league's) or positive")
    ex = plan.exploiter
    if ex.enabled and ex.steps < 1:
        raise PlanError(f"{s}: exploiter.steps must be at least 1 when the exploiter is enabled")
    if not 0.0 <= ex.vs_main <= 1.0:
        raise PlanError(f"{s}: exploiter.vs_main must be in [0, 1], got {ex.vs_main}")


def parse_plan(data: dict[str, Any], source: str = "<plan>") -> Plan:
    """Build a :class:`Plan` from parsed TOML (a dict)."""
    unknown = sorted(set(data) - set(_SECTIONS))
    if unknown:
        raise PlanError(f"{source}: unknown table [{unknown[0]}]; expected {', '.join(_SECTIONS)}")
    for name in _REQUIRED_SECTIONS:
        if name not in data:
            raise PlanError(f"{source}: missing table [{name}]")
    parts = {name: _section(cls, data.get(name, {}), source, name) for name, cls in _SECTIONS.items()}
    parts["demos"] = replace(parts["demos"], extra=_demo_extra(parts["demos"], source))
    plan = Plan(**parts, source=source)
    _check(plan)
    return plan


def load_plan(path: str | Path) -> Plan:
    """Read and check a league plan file (a path, or the name of a shipped plan: :mod:`beclone.plans`)."""
    from beclone.plans import resolve_plan_path, shipped_plans

    p = resolve_plan_path(path)
    if not p.is_file():
        raise PlanError(f"{p}: no such league plan (the shipped plans: {', '.join(shipped_plans())})")
    try:
        data = load_toml(p, "league plan")
    except ConfigError as e:
        raise PlanError(str(e)) from None
    return parse_plan(data, str(p))


def plan_from_dict(d: dict[str, Any], source: str) -> Plan:
    """Rebuild a plan from :meth:`Plan.to_dict` output (as stored in a league folder)."""
    return parse_plan(d, source)
