"""Run a league: demos, BC, then A2C generations against a growing pool of opponents.

    beclone league run PLAN [--dir DIR]     run or resume (default DIR: runs/league/<league.name>)
    beclone league status DIR               members, ratings with intervals, games, the opponent mix
    beclone league report DIR               DIR/report/: report.md, ratings.png, payoff.png, training.png
    beclone league evaluate DIR [--member M] the evaluation protocol: greedy and sampled, both seats,
                                            trained and unseen maps, distinct games (DIR/evaluation/)
    beclone league export DIR --name NAME --commit SHA [--member M] [--out FOLDER]
                                            the champion (or M) as a packaged agent FOLDER/NAME
                                            (default FOLDER: beclone/trained; see beclone.league.export)

League plans are TOML files; tournaments/league-8x8.toml and
tournaments/league-harvest-4x4.toml ship with BeClone (the tournaments/ folder
holds every plan of games: tournaments and leagues). A killed league resumes
where it stopped when the same command is run again.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from beclone.config import split_list as _csv


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.formatter_class = argparse.RawDescriptionHelpFormatter  # keep the usage lines above as written
    sub = parser.add_subparsers(dest="league_command", metavar="ACTION", required=True)
    p = sub.add_parser("run", help="run or resume a league", description="Run or resume the league of a plan.")
    p.add_argument("plan", help="league plan (TOML), e.g. tournaments/league-harvest-4x4.toml")
    p.add_argument("--dir", default="", help="league folder (default runs/league/<league.name>)")
    p.add_argument("--quiet", action="store_true", help="print nothing but errors")
    p = sub.add_parser("status", help="print a league's members, ratings and opponent mix")
    p.add_argument("dir", help="league folder")
    p = sub.add_parser("report", help="write a league's report into DIR/report/")
    p.add_argument("dir", help="league folder")
    p = sub.add_parser(
        "export",
        help="write a finished league's champion as a packaged agent",
        description="Write a member of a finished league (default: its champion) as a packaged agent folder.",
    )
    p.add_argument("dir", help="league folder (stage done)")
    p.add_argument("--name", required=True, help="agent name, e.g. BeClone-8x8 (the name bots play it by)")
    p.add_argument("--commit", required=True, help="commit of the code that ran the league")
    p.add_argument("--member", default="champion", help="member to export (default: the champion)")
    p.add_argument("--out", default=None, help="folder of agents (default: the packaged beclone/trained)")
    p.add_argument("--summary", default="", help="one-line description (default: made from the league)")
    p.add_argument(
        "--precision",
        default="float16",
        choices=("float16", "float32"),
        help="how the weights are stored (default float16: half the size; they load as float32)",
    )
    p = sub.add_parser(
        "evaluate",
        help="play the evaluation protocol of a member against the scripted bots (see beclone/league/evaluation.py)",
    )
    p.add_argument("dir", help="league folder")
    add_protocol_arguments(p)


def add_protocol_arguments(p: argparse.ArgumentParser) -> None:
    """The options of the evaluation protocol (shared with benchmarks/league.py)."""
    p.add_argument(
        "--member",
        default="",
        help="member to evaluate (default: the newest main snapshot; 'champion': the one `league status` names)",
    )
    p.add_argument("--games", type=int, default=20, help="games per bot, mode and map, even (seats swapped)")
    p.add_argument("--workers", type=int, default=1, help="game processes (0: this process)")
    p.add_argument("--modes", type=_csv, default=["greedy", "sampled"], help="greedy, sampled or both (default)")
    p.add_argument(
        "--unseen-maps",
        type=_csv,
        default=None,
        help="maps never trained on (default: the plan's evaluation.unseen_maps)",
    )
    p.add_argument(
        "--opening", type=int, default=None, help="cycles of random opening (default: the plan's evaluation.opening)"
    )


def pick_member(folder: Path, name: str) -> str:
    """The member a protocol evaluation is about: a name, 'champion', or by default the newest main snapshot."""
    from beclone.errors import BecloneError
    from beclone.league.pool import Pool
    from beclone.league.state import load_state

    pool = Pool.from_list(load_state(folder).members)
    if name == "champion":
        from beclone.league.report import champion, member_rows

        best = champion(member_rows(folder)[0])
        if best is None:
            raise BecloneError(f"{folder}: --member champion: no learned member has played the scripted bots yet")
        return best["name"]
    if not name:
        latest = pool.latest("main")
        name = latest.name if latest else "bc"
    if name not in pool:
        raise BecloneError(f"{folder}: --member: expected one of {', '.join(m.name for m in pool)}, got {name!r}")
    return name


def evaluate(args: argparse.Namespace, progress: bool = True) -> tuple[str, dict]:
    """Play the protocol for ``args`` (see :func:`add_protocol_arguments`); the member and its records by mode."""
    from beclone.errors import BecloneError
    from beclone.league.evaluation import play_protocol
    from beclone.league.pool import Pool
    from beclone.league.run import derive_seed
    from beclone.league.state import load_state, stored_plan

    folder = Path(args.dir)
    plan = stored_plan(folder)
    pool = Pool.from_list(load_state(folder).members)
    member = pick_member(folder, args.member)
    if args.games < 2 or args.games % 2:
        raise BecloneError(f"--games: expected an even number of at least 2 (seats swapped), got {args.games}")
    if args.opening is not None and args.opening < 0:
        raise BecloneError(f"--opening: expected 0 or more cycles of random play, got {args.opening}")
    bots = [(b.name, b.policy_spec(folder)) for b in pool.scripted()]
    records = play_protocol(
        folder,
        plan,
        member,
        pool[member].policy_spec(folder),
        bots,
        games=args.games,
        workers=args.workers,
        seed=derive_seed(plan.league.seed, "protocol", member),
        modes=args.modes,
        unseen_maps=args.unseen_maps,
        opening=args.opening,
        progress=progress,
    )
    return member, records


def run(args: argparse.Namespace) -> int:
    from beclone.league.report import status_text, write_report

    if args.league_command == "run":
        from beclone.league.run import LeagueConfig
        from beclone.league.run import run as run_league

        state = run_league(LeagueConfig(plan=args.plan, dir=args.dir, verbose=not args.quiet))
        if not args.quiet:
            print(f"league: stage {state.stage}, generation {state.generation}, {len(state.members)} members")
        return 0
    if args.league_command == "export":
        from beclone.league.export import export_agent

        print(
            export_agent(
                args.dir,
                args.name,
                args.commit,
                out=args.out,
                member=args.member,
                summary=args.summary,
                precision=args.precision,
            )
        )
        return 0
    if args.league_command == "status":
        print(status_text(Path(args.dir)))
        return 0
    if args.league_command == "evaluate":
        from beclone.league.evaluation import protocol_lines
        from beclone.league.state import stored_plan

        member, records = evaluate(args)
        print("\n".join(protocol_lines(member, records, stored_plan(Path(args.dir)))))
        return 0
    for path in write_report(Path(args.dir)):
        print(path)
    return 0
