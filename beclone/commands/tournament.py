"""Run round robins and gauntlets between any policies, and build their reports.

  beclone tournament run FILE [options]   play the games of a tournament file that are not yet in
                                          OUT/results.jsonl, then write OUT/report.md, OUT/report.html
  beclone tournament report DIR           rebuild the reports of a run folder from its results
  beclone tournament games FILE           list the scheduled games (match id, map, seats, seed)
  beclone tournament game FILE MATCH_ID   replay one scheduled game alone and print its record

Options of `run` override the tournament file:

  --out DIR              run folder (default runs/tournaments/<name>)
  --workers N            worker processes (default: the number of CPUs; 0: in this process)
  --backend local|ray    local processes, or Ray core tasks (pip install 'beclone[ray]')
  --ray-address ADDR     the Ray cluster to join (default: start Ray locally)
  --maps A,B             only these maps (short names or paths)
  --participants A,B     only these participants (display names; an unknown name is taken as a spec)
  --games N              games per pairing per map (even)
  --max-cycles N         cycle limit of every map
  --seed N               base seed
  --time-budget-ms MS    per-cycle decision budget (0: none)
  --game-timeout S       wall-clock limit of one game
  --traces               keep every game's trace in OUT/traces/
  --anchor NAME          report ratings relative to NAME (default: mean 0)
  --quiet                no progress bar

An interrupted run resumes where it stopped when started again with the same options;
a finished one only rebuilds its reports.
"""

from __future__ import annotations

import argparse
import json
import shlex
import sys
from pathlib import Path

from beclone.config import split_list as _csv
from beclone.errors import BecloneError


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.formatter_class = argparse.RawDescriptionHelpFormatter
    sub = parser.add_subparsers(dest="action", metavar="ACTION")
    sub.required = True
    run = sub.add_parser("run", help="play a tournament file (resumes an interrupted run)")
    run.add_argument("file", help="tournament TOML file, e.g. tournaments/scripted.toml")
    _add_overrides(run)
    run.add_argument("--out", default=None, help="run folder (default runs/tournaments/<name>)")
    run.add_argument("--workers", type=int, default=None, help="worker processes (default: CPUs; 0: in this process)")
    run.add_argument("--backend", choices=("local", "ray"), default="local", help="local processes or Ray core tasks")
    run.add_argument("--ray-address", default=None, help="Ray cluster address (default: start Ray locally)")
    run.add_argument("--traces", action="store_true", default=None, help="keep every game's trace in OUT/traces/")
    run.add_argument("--anchor", default=None, help="report ratings relative to this participant")
    run.add_argument("--quiet", action="store_true", help="no progress bar")
    rep = sub.add_parser("report", help="rebuild report.md and report.html from a run folder")
    rep.add_argument("dir", help="run folder holding results.jsonl")
    rep.add_argument("--anchor", default=None, help="report ratings relative to this participant")
    games = sub.add_parser("games", help="list the scheduled games of a tournament file")
    games.add_argument("file")
    _add_overrides(games)
    one = sub.add_parser("game", help="replay one scheduled game alone and print its record as JSON")
    one.add_argument("file")
    one.add_argument("match_id")
    _add_overrides(one)
    one.add_argument("--trace", default=None, help="write the game's trace to this file (.jsonl or .jsonl.gz)")


def _add_overrides(p: argparse.ArgumentParser) -> None:
    p.add_argument("--maps", type=_csv, default=None, help="only these maps (comma-separated)")
    p.add_argument("--participants", type=_csv, default=None, help="only these participants (comma-separated)")
    p.add_argument("--games", type=int, default=None, help="games per pairing per map (even)")
    p.add_argument("--max-cycles", type=int, default=None, help="cycle limit of every map")
    p.add_argument("--seed", type=int, default=None, help="base seed")
    p.add_argument("--time-budget-ms", type=float, default=None, help="per-cycle decision budget in ms (0: none)")
    p.add_argument("--game-timeout", type=float, default=None, help="wall-clock limit of one game in seconds")
    p.add_argument(
        "--opening",
        type=int,
        default=None,
        help="cycles of seeded random play that open every game (0: none): deterministic bots then play "
        "one game per seed instead of one game whatever the seed",
    )


def _config(args: argparse.Namespace):
    import dataclasses

    from beclone.tournament.config import ConfigError, load_config, with_overrides

    cfg = load_config(args.file)
    if args.opening is not None:
        if args.opening < 0:
            raise ConfigError(f"--opening: expected 0 or more cycles of random play, got {args.opening}")
        cfg = dataclasses.replace(cfg, opening=args.opening)
    return with_overrides(
        cfg,
        maps=args.maps,
        participants=args.participants,
        games=args.games,
        max_cycles=args.max_cycles,
        seed=args.seed,
        time_budget_ms=args.time_budget_ms,
        game_timeout_s=args.game_timeout,
        traces=getattr(args, "traces", None),
    )


def run(args: argparse.Namespace) -> int:
    if args.action == "run":
        from beclone.tournament.runner import run_tournament

        cfg = _config(args)
        out = Path(args.out) if args.out else Path("runs") / "tournaments" / cfg.name
        command = (
            " ".join(["beclone", "tournament", *map(shlex.quote, sys.argv[2:])])
            if sys.argv[1:2] == ["tournament"]
            else ""
        )
        res = run_tournament(
            cfg,
            out,
            workers=args.workers,
            backend=args.backend,
            address=args.ray_address,
            progress=not args.quiet,
            anchor=args.anchor,
            command=command,
        )
        from beclone.tournament.results import distinct

        n_distinct, n_unknown = distinct(res.records)
        unknown = f" (+ {n_unknown} without a digest)" if n_unknown else ""
        print(
            f"{res.played} games played, {res.skipped} already done; {len(res.records)} results "
            f"({n_distinct} distinct games{unknown}) in {out / 'results.jsonl'}"
        )
        for p in res.reports:
            print(f"wrote {p}")
        return 0
    if args.action == "report":
        from beclone.tournament.report import write_reports

        for p in write_reports(args.dir, anchor=args.anchor):
            print(f"wrote {p}")
        return 0
    if args.action == "games":
        from beclone.tournament.schedule import build_schedule

        for g in build_schedule(_config(args)):
            print(f"{g.match_id}  {g.map_label}  round {g.round}  {g.p0.name} vs {g.p1.name}  seed {g.seed}")
        return 0
    if args.action == "game":
        from beclone.tournament.game import play_game
        from beclone.tournament.schedule import build_schedule

        cfg = _config(args)
        match = [g for g in build_schedule(cfg) if g.match_id == args.match_id]
        if not match:
            raise BecloneError(
                f"{args.file}: no scheduled game has match id {args.match_id!r} (see `beclone tournament games {args.file}`)"
            )
        game = match[0].with_trace(args.trace) if args.trace else match[0]
        print(json.dumps(play_game(game), indent=2, sort_keys=True))
        return 0
    raise BecloneError(f"unknown tournament action {args.action!r}")
