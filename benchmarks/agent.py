"""Win rates of a packaged agent against its league's scripted bots: greedy and sampled, both seats, distinct games.

    python3 benchmarks/agent.py BeClone-8x8 [--games 100] [--workers 2] [--modes greedy,sampled]
                                            [--opening N] [--unseen-maps A,B|none] [--out FILE]
                                            [--records FILE]
    python3 benchmarks/agent.py BeClone-8x8 --from-records FILE [--out FILE]

The agent is played by name, as ``beclone play`` plays it, from the package
(``beclone/trained/<NAME>``): its plan gives the maps, the rules (cycle
limit, unit table, conflicts), the scripted bots (``pool.scripted``) and the
seed. Per mode (``greedy``: the agent's most likely actions; ``sampled``:
actions drawn from its policy), per bot and map, ``--games`` games are
played, the agent in seat 0 for the even ones and in seat 1 for the odd ones,
each game with its own seed. No decision time budget is enforced (a loaded
machine would otherwise forfeit games).

As the evaluation protocol asks (``beclone/league/evaluation.py``), the maps
the agent trained on are reported apart from maps it never saw (the plan's
``evaluation.unseen_maps``, or ``--unseen-maps``), and every game opens with the
plan's ``evaluation.opening`` cycles of seeded random play (or ``--opening``),
so that a greedy agent against a deterministic bot plays one game per seed
rather than one game per seat, and no game starts where its training games did.

Deterministic bots make many seeds one game, so every game is counted by the
digest that :class:`beclone.match.Match` keeps of it (every command that enters
the game and how it ends).
Each row counts the distinct digests behind its games. Each map group has a
table per bot and seat, then one per bot and map, with the lowest win rate
over bots and maps and the count of pairs won at least 90% of the time. The
output starts with the command line and names the agent's weights by their
SHA-256; with ``--out`` it is also written to FILE (the package's
``evaluation.txt``).

``--records FILE`` writes every game (bot, map, seat, seed, outcome, cycles,
digest) as JSON lines, the first line naming the command, the agent and its
weights. ``--from-records FILE`` prints the report of such a file again without
playing a game; it refuses a file made with other weights than the package's.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import shlex
import sys
import time
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from beclone.match import Match  # noqa: E402

MODES = ("greedy", "sampled")


_CACHE: dict[tuple[str, bool], Any] = {}


def _policy(spec: str, greedy: bool | None) -> Any:
    """A fresh policy of ``spec``; a league pool's spec may carry keyword arguments,
    ``NaiveMCTS(iterations=20, time_budget=0)``, as the league plays it."""
    from beclone.policy import clone_policy, make_policy

    key = (spec, bool(greedy))
    if key not in _CACHE:
        _CACHE[key] = make_policy(spec) if greedy is None else make_policy(spec, greedy=greedy)
    return clone_policy(_CACHE[key])


def play_one(task: dict[str, Any]) -> dict[str, Any]:
    """Play one benchmark game; its record (winner from the agent's side, digest, cycles)."""
    try:
        import torch

        torch.set_num_threads(1)
    except ImportError:
        pass
    if task.get("root"):
        from beclone.trained import agent_class

        agent = agent_class(task["agent"], task["root"])(greedy=task["mode"] == "greedy")
    else:
        agent = _policy(task["agent"], task["mode"] == "greedy")
    bot = _policy(task["bot"], None)
    seat = task["seat"]
    policies = (agent, bot) if seat == 0 else (bot, agent)
    m = Match(
        task["map"],
        policies,
        max_cycles=task["max_cycles"],
        utt=task["utt"],
        conflicts=task["conflicts"],
        seed=task["seed"],
        opening=task.get("opening", 0),
    )
    r = m.play()
    outcome = "draw" if r.winner == -1 else ("win" if r.winner == seat else "loss")
    return {**task, "outcome": outcome, "cycles": r.cycles, "reason": r.reason, "fault": r.fault, "digest": r.digest}


def tasks_for(
    name: str,
    games: int,
    modes: list[str],
    root: str = "",
    opening: int | None = None,
    unseen_maps: list[str] | None = None,
) -> tuple[list[dict[str, Any]], dict[str, Any]]:
    """The games of the benchmark, and what describes it (manifest, plan, bots, maps, opening).

    ``opening`` and ``unseen_maps`` default to the plan's evaluation settings.
    """
    from beclone.errors import BecloneError
    from beclone.league.evaluation import check_unseen_maps
    from beclone.league.plan import load_plan
    from beclone.league.run import derive_seed
    from beclone.trained import agent_folder, read_manifest

    folder = agent_folder(name, root or None)
    manifest = read_manifest(folder)
    plan = load_plan(folder / "plan.toml")
    bots = list(plan.pool.scripted)
    opening = plan.evaluation.opening if opening is None else opening
    unseen = list(check_unseen_maps(plan, plan.evaluation.unseen_maps if unseen_maps is None else unseen_maps))
    trained = list(manifest["maps"])
    limits = {m: plan.eval_map_max_cycles(m) for m in trained + unseen}
    for bot in bots:  # every bot is made once before any game is played: a bad spec stops nothing half-way
        try:
            _policy(bot, None)
        except BecloneError as e:
            raise BecloneError(f"{folder / 'plan.toml'}: pool.scripted entry {bot!r}: {e}") from None
    tasks = []
    for mode in modes:
        for game_map in trained + unseen:
            for bot in bots:
                for i in range(games):
                    tasks.append(
                        {
                            "agent": name,
                            "root": root,
                            "mode": mode,
                            "bot": bot,
                            "map": game_map,
                            "seat": i % 2,
                            "game": i,
                            "seed": derive_seed(plan.league.seed, "agent-benchmark", name, mode, game_map, bot, i),
                            "max_cycles": limits[game_map],
                            "utt": manifest["utt"],
                            "conflicts": manifest["conflicts"],
                            "opening": opening,
                            "trained": game_map in trained,
                        }
                    )
    info = {
        "manifest": manifest,
        "bots": bots,
        "folder": folder,
        "opening": opening,
        "unseen": unseen,
        "limits": limits,
    }
    return tasks, info


def run_tasks(tasks: list[dict[str, Any]], workers: int) -> list[dict[str, Any]]:
    if workers <= 0:
        return [play_one(t) for t in tasks]
    import multiprocessing as mp
    from concurrent.futures import ProcessPoolExecutor

    ctx = mp.get_context("fork" if "fork" in mp.get_all_start_methods() else "spawn")
    with ProcessPoolExecutor(max_workers=workers, mp_context=ctx) as ex:
        return list(ex.map(play_one, tasks, chunksize=4))


def cycle_limits(limits: dict[str, int]) -> str:
    """``max 3000 cycles``, or with the maps whose limit differs: ``max 3000 cycles (NoWhereToRun9x8.xml 4000)``."""
    if not limits:
        return "no maps"
    common = max(set(limits.values()), key=list(limits.values()).count)
    own = [f"{m} {c}" for m, c in limits.items() if c != common]
    return f"max {common} cycles" + (f" ({', '.join(own)})" if own else "")


def bot_label(bot: str) -> str:
    """A bot's spec as one word of the tables (``NaiveMCTS(iterations=20, time_budget=0)`` loses its spaces)."""
    return bot.replace(" ", "")


def wdl(records: list[dict[str, Any]]) -> tuple[int, int, int]:
    """Wins, draws and losses of the agent in these games."""
    w = sum(r["outcome"] == "win" for r in records)
    d = sum(r["outcome"] == "draw" for r in records)
    return w, d, len(records) - w - d


def table(records: list[dict[str, Any]], bots: list[str], mode: str) -> list[str]:
    """Rows per bot and seat, then per bot: games, W-D-L, win %, score %, distinct games."""
    width = max(15, *(len(bot_label(b)) + 1 for b in bots))
    lines = [
        f"{'bot':<{width}}{'seat':>5}{'games':>7}{'W':>5}{'D':>5}{'L':>5}{'win %':>8}{'score %':>9}{'distinct':>10}"
    ]
    for bot in bots:
        for seat in (0, 1, None):
            rs = [r for r in records if r["mode"] == mode and r["bot"] == bot and (seat is None or r["seat"] == seat)]
            if not rs:
                continue
            w, d, lost = wdl(rs)
            n = len(rs)
            distinct = len({r["digest"] for r in rs})
            label = "both" if seat is None else str(seat)
            lines.append(
                f"{bot_label(bot):<{width}}{label:>5}{n:>7}{w:>5}{d:>5}{lost:>5}{100 * w / n:>8.1f}"
                f"{100 * (w + 0.5 * d) / n:>9.1f}{distinct:>10}"
            )
    return lines


def map_label(game_map: str) -> str:
    """A map's column title: its file name without folder and ``.xml``."""
    return Path(game_map).name.removesuffix(".xml")


GOAL = 90.0  # the win rate a pair must reach to count as won, in the per-map summary


def per_map_table(records: list[dict[str, Any]], bots: list[str], maps: list[str], mode: str) -> list[str]:
    """One row per bot, one column per map: ``win % W-D-L``; then the lowest win rate over bots and maps
    and how many pairs are won at least ``GOAL`` % of the time."""
    cells: dict[tuple[str, str], tuple[float, str]] = {}
    for bot in bots:
        for game_map in maps:
            rs = [r for r in records if r["mode"] == mode and r["bot"] == bot and r["map"] == game_map]
            if not rs:
                continue
            w, d, lost = wdl(rs)
            cells[bot, game_map] = (100 * w / len(rs), f"{100 * w / len(rs):.0f}% {w}-{d}-{lost}")
    if not cells:
        return []
    width = max(15, *(len(bot_label(b)) + 1 for b in bots))
    cols = [max(13, len(map_label(m)) + 2, *(len(c[1]) + 2 for k, c in cells.items() if k[1] == m)) for m in maps]
    lines = [f"{'bot':<{width}}" + "".join(f"{map_label(m):>{c}}" for m, c in zip(maps, cols))]
    for bot in bots:
        lines.append(
            f"{bot_label(bot):<{width}}"
            + "".join(f"{cells.get((bot, m), (0.0, '-'))[1]:>{c}}" for m, c in zip(maps, cols))
        )
    low = min(cells.values(), key=lambda c: c[0])[0]
    worst = [f"{bot_label(b)} on {map_label(m)}" for (b, m), c in cells.items() if c[0] == low]
    won = sum(c[0] >= GOAL for c in cells.values())
    lines += [
        "",
        f"lowest win rate: {low:.0f}% ({', '.join(worst)}); "
        f"pairs of bot and map won in at least {GOAL:.0f}% of their games: {won} of {len(cells)}",
    ]
    return lines


RECORD_FIELDS = ("mode", "bot", "map", "seat", "game", "seed", "opening", "max_cycles", "outcome", "cycles")
RECORD_FIELDS += ("reason", "fault", "digest", "trained")


def records_text(
    records: list[dict[str, Any]], info: dict[str, Any], argv: list[str], seconds: dict[str, float]
) -> str:
    """The games as JSON lines: a first line naming the command, the agent, its weights and the settings."""
    head = {
        "command": ["python", "benchmarks/agent.py", *argv],
        "agent": info["manifest"]["name"],
        "model_sha256": info["manifest"]["model_sha256"],
        "opening": info["opening"],
        "unseen_maps": info["unseen"],
        "seconds": seconds,
        "machine": machine(),
        "games": len(records),
    }
    lines = [json.dumps(head)] + [json.dumps({k: r[k] for k in RECORD_FIELDS}) for r in records]
    return "\n".join(lines) + "\n"


def read_records(path: str, name: str, root: str = "") -> tuple[list[dict[str, Any]], dict[str, Any], dict[str, Any]]:
    """The games of a ``--records`` file, its first line, and the benchmark's description, checked against
    the package: the same agent and weights, and bots, maps and modes the package's plan plays."""
    from beclone.errors import BecloneError

    try:
        lines = Path(path).read_text().splitlines()
    except OSError as e:
        raise BecloneError(f"{path}: cannot read the records: {e.strerror}") from None
    rows = []
    for n, line in enumerate(lines, 1):
        try:
            rows.append(json.loads(line))
        except json.JSONDecodeError as e:
            raise BecloneError(f"{path}: line {n}: expected one JSON object, got {e.msg}") from None
    if not rows or not isinstance(rows[0], dict) or "command" not in rows[0]:
        raise BecloneError(f"{path}: line 1: expected the header of benchmarks/agent.py --records (field 'command')")
    head, records = rows[0], rows[1:]
    if head.get("agent") != name:
        raise BecloneError(f"{path}: line 1: field 'agent' is {head.get('agent')!r}, expected {name!r}")
    if head.get("games") != len(records):
        raise BecloneError(f"{path}: line 1: field 'games' is {head.get('games')!r}, but the file has {len(records)}")
    modes = [m for m in MODES if any(isinstance(r, dict) and r.get("mode") == m for r in records)]
    _, info = tasks_for(name, 2, modes or ["greedy"], root, head.get("opening"), head.get("unseen_maps"))
    if head.get("model_sha256") != info["manifest"]["model_sha256"]:
        raise BecloneError(
            f"{path}: line 1: field 'model_sha256' is {head.get('model_sha256')!r}, but {name}'s weights are "
            f"{info['manifest']['model_sha256']}: these records were played by other weights"
        )
    maps = set(info["limits"])
    for n, r in enumerate(records, 2):
        missing = [k for k in RECORD_FIELDS if not isinstance(r, dict) or k not in r]
        if missing:
            raise BecloneError(
                f"{path}: line {n}: expected the fields {', '.join(RECORD_FIELDS)}; missing {missing[0]!r}"
            )
        for field, ok, expected in (
            ("mode", r["mode"] in MODES, " or ".join(MODES)),
            ("bot", r["bot"] in info["bots"], "one of the plan's pool.scripted"),
            ("map", r["map"] in maps, "one of the maps the benchmark plays"),
            ("outcome", r["outcome"] in ("win", "draw", "loss"), "win, draw or loss"),
        ):
            if not ok:
                raise BecloneError(f"{path}: line {n}: field {field!r} is {r[field]!r}, expected {expected}")
    return records, head, info


def machine() -> str:
    """The machine and software the games are played with, as the report's ``machine:`` line gives them."""
    import beclone

    try:
        import torch

        torch_version = torch.__version__
    except ImportError:
        torch_version = "none"
    return (
        f"{platform.machine()} {os.cpu_count()} CPUs, Python {platform.python_version()}, "
        f"torch {torch_version}, beclone {beclone.__version__}"
    )


def report(
    records: list[dict[str, Any]],
    info: dict[str, Any],
    argv: list[str],
    seconds: dict[str, float],
    rebuilt: str = "",
    played_on: str | None = None,
) -> str:
    """The benchmark's text; ``played_on`` is the machine line of games played elsewhere (default: this one)."""
    man = info["manifest"]
    out = ["$ python benchmarks/agent.py " + " ".join(shlex.quote(a) for a in argv)]
    if rebuilt:
        out.append(f"(this report rebuilt from its games' records: $ python benchmarks/agent.py {rebuilt})")
    out += [
        "",
        f"agent {man['name']}: league {man['league']['name']} member {man['member']} ({man['kind']}, "
        f"step {man['step']}), trained at commit {man['commit']}",
        f"weights model.pt sha256 {man['model_sha256']}",
        f"maps {', '.join(man['maps'])}; {cycle_limits(info['limits'])}, unit table v{man['utt']}, "
        f"conflicts {man['conflicts']}; no decision time budget",
        f"maps it never trained on: {', '.join(info['unseen']) or 'none'}; every game opens with "
        f"{info['opening']} cycles of seeded random play",
        f"machine: {machine() if played_on is None else played_on}",
        "seat: the agent's seat (0 moves first). distinct: games with different digests (every command and the end).",
    ]
    faults = [r for r in records if r["fault"]]
    for mode in [m for m in MODES if any(r["mode"] == m for r in records)]:
        rs = [r for r in records if r["mode"] == mode]
        what = "its most likely actions" if mode == "greedy" else "actions sampled from its policy"
        out += [
            "",
            f"## {mode}: {what}; {len(rs)} games in {seconds[mode]:.0f} s, {len({r['digest'] for r in rs})} distinct",
        ]
        for trained, title in ((True, "maps it trained on"), (False, "maps it never trained on")):
            group = [r for r in rs if r.get("trained", True) == trained]
            if not group:
                continue
            maps = sorted({r["map"] for r in group}, key=[r["map"] for r in group].index)
            out += ["", f"### {title}: {', '.join(maps)}", ""]
            out += table(group, info["bots"], mode)
            out += ["", "#### per map: win % and W-D-L", ""]
            out += per_map_table(group, info["bots"], maps, mode)
    out += [
        "",
        f"faults: {len(faults)}"
        + "".join(f"\n  {r['mode']} {r['bot']} game {r['game']}: {r['fault']}" for r in faults),
    ]
    return "\n".join(out) + "\n"


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("agent", help="packaged agent name, e.g. BeClone-8x8 (`beclone bots` lists them)")
    ap.add_argument("--games", type=int, default=100, help="games per bot, map and mode; even (seats swapped)")
    ap.add_argument("--workers", type=int, default=2, help="game processes (0: this process)")
    ap.add_argument("--modes", default="greedy,sampled", help="comma-separated: greedy, sampled")
    ap.add_argument("--out", default="", help="also write the output to this file")
    ap.add_argument("--root", default="", help="folder of agents (default: the packaged ones)")
    ap.add_argument("--records", default="", help="also write every game to this file, as JSON lines")
    ap.add_argument("--from-records", default="", help="print the report of a --records file again, playing no game")
    ap.add_argument(
        "--opening", type=int, default=None, help="cycles of seeded random play opening each game (default: the plan's)"
    )
    ap.add_argument(
        "--unseen-maps",
        default=None,
        help="comma-separated maps the agent never trained on, or 'none' (default: the plan's evaluation.unseen_maps)",
    )
    args = ap.parse_args(argv)
    if args.opening is not None and args.opening < 0:
        ap.error(f"--opening: expected 0 or more cycles, got {args.opening}")
    unseen = None
    if args.unseen_maps is not None:
        unseen = [] if args.unseen_maps.strip() == "none" else [m for m in args.unseen_maps.split(",") if m.strip()]
    modes = [m.strip() for m in args.modes.split(",") if m.strip()]
    bad = [m for m in modes if m not in MODES]
    if bad or not modes:
        ap.error(f"--modes: expected a comma-separated list of {', '.join(MODES)}, got {args.modes!r}")
    if args.games < 2 or args.games % 2:
        ap.error(f"--games: expected an even number of at least 2 (seats swapped), got {args.games}")
    from beclone.errors import BecloneError
    from beclone.fsutil import write_atomic

    for flag, path in (("--out", args.out), ("--records", args.records)):
        if path and not Path(path).resolve().parent.is_dir():  # found now, not after the games are played
            ap.error(
                f"{flag}: expected a file in an existing folder, got {path!r} ({Path(path).parent} does not exist)"
            )
    if args.from_records:
        if args.records:
            ap.error("--records: cannot be given with --from-records")
        try:
            records, head, info = read_records(args.from_records, args.agent, args.root)
        except BecloneError as e:
            print(f"benchmarks/agent.py: error: {e}", file=sys.stderr)
            return 2
        again = " ".join(shlex.quote(a) for a in argv)
        played_on = head.get("machine", "not named by the records")
        text = report(records, info, head["command"][2:], head.get("seconds", {}), rebuilt=again, played_on=played_on)
        print(text, end="")
        if args.out:
            write_atomic(args.out, text)
        return 0
    try:
        tasks, info = tasks_for(args.agent, args.games, modes, args.root, args.opening, unseen)
    except BecloneError as e:
        print(f"benchmarks/agent.py: error: {e}", file=sys.stderr)
        return 2
    records: list[dict[str, Any]] = []
    seconds: dict[str, float] = {}
    for mode in modes:
        t0 = time.perf_counter()
        records += run_tasks([t for t in tasks if t["mode"] == mode], args.workers)
        seconds[mode] = time.perf_counter() - t0
    text = report(records, info, argv, seconds)
    print(text, end="")
    if args.records:
        write_atomic(args.records, records_text(records, info, argv, seconds))
    if args.out:
        write_atomic(args.out, text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
