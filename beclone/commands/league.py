"""Run a league: demos, BC, then A2C generations against a growing pool of opponents.

    beclone league run PLAN [--dir DIR]     run or resume (default DIR: runs/league/<league.name>)
    beclone league status DIR               members, ratings with intervals, games, the opponent mix
    beclone league report DIR               DIR/report/: report.md, ratings.png, payoff.png, training.png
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

        print(export_agent(args.dir, args.name, args.commit, out=args.out, member=args.member, summary=args.summary))
        return 0
    if args.league_command == "status":
        print(status_text(Path(args.dir)))
        return 0
    for path in write_report(Path(args.dir)):
        print(path)
    return 0
