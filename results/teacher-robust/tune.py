"""CompetitionExpert's wins against CoacAI and Mayari with a few of its commands withheld, per setting.

    python results/teacher-robust/tune.py [--skip P] [--games N] [--seed S] [--workers W] WORK SPEC [SPEC ...]

Each SPEC is a CompetitionExpert spec (e.g. ``"CompetitionExpert(wave=4)"``). For each, ``beclone demos``'s
recorder plays it from the three goal maps' exact starts against CoacAI and Mayari, N games per seat and map
(game seeds S to S+N-1; ``--maps`` for fewer maps), each command withheld with chance P (as results/teacher-margin/ does), into
``WORK/<k>/`` (k: the spec's place in the list; an existing folder is replaced). Prints per spec the wins per
map, opponent and seat, the worst of the six map-opponent pairs, the wins in all and the distinct games.
"""

import argparse
import json
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "teacher-margin"))
from margin import distinct_games  # noqa: E402

MAPS = ("8x8/basesWorkers8x8A.xml", "8x8/FourBasesWorkers8x8.xml", "NoWhereToRun9x8.xml")
CYCLES = (3000, 3000, 4000)


def record_one(spec: str, out: str, skip: float, games: int, seed: int, maps: tuple[str, ...]) -> str:
    from beclone.learn.demos import DemoConfig, record

    cfg = DemoConfig(
        out=out,
        maps=maps,
        map_cycles=tuple(CYCLES[MAPS.index(m)] for m in maps),
        max_cycles=3000,
        experts=(spec,),
        opponents=("CoacAI", "Mayari"),
        seats=(0, 1),
        games=games,
        seed=seed,
        representation="gridnet",
        repr_options={"rotate": True, "money": True},
        skip_prob=skip,
        force=True,
    )
    record(cfg, progress=False)
    return out


def summary(spec: str, folder: Path) -> list[str]:
    scores: dict[str, dict] = {}
    for m in sorted(folder.glob("*/manifest.json")) or [folder / "manifest.json"]:
        scores.update(json.loads(m.read_text())["expert_scores"])
    pairs: dict[tuple[str, str], list[int]] = {}
    lines = [f"{spec}  ({folder})"]
    won = games = 0
    for key in sorted(scores):
        s = scores[key]
        wins = round(s["win_rate"] * s["games"])
        mp, _expert, opp, seat = key.split("|")
        opp = opp.removeprefix("vs ")
        p = pairs.setdefault((Path(mp).stem, opp), [0, 0])
        p[0] += wins
        p[1] += s["games"]
        won += wins
        games += s["games"]
        lines.append(f"  {Path(mp).stem:<22} {opp:<8} {seat}: {wins}/{s['games']}")
    worst = min(pairs.items(), key=lambda kv: kv[1][0] / kv[1][1])
    n, distinct = distinct_games(folder)
    assert n == games, f"{folder}: {n} games recorded, the manifests count {games}"
    lines.append(
        f"  worst pair: {worst[0][0]} vs {worst[0][1]} {worst[1][0]}/{worst[1][1]};"
        f" all: {won}/{games} won, {distinct} distinct games"
    )
    return lines


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--skip", type=float, default=0.02)
    ap.add_argument("--games", type=int, default=10)
    ap.add_argument("--seed", type=int, default=6000)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--maps", default=",".join(MAPS), help="some of the three maps, comma-separated")
    ap.add_argument("work")
    ap.add_argument("specs", nargs="+")
    a = ap.parse_args(argv)
    work = Path(a.work)
    outs = [str(work / str(k)) for k in range(len(a.specs))]
    maps = tuple(a.maps.split(","))
    if not set(maps) <= set(MAPS):
        ap.error(f"--maps: {a.maps!r}, expected some of {','.join(MAPS)}")
    print(f"# commands withheld with chance {a.skip}; {a.games} games per seat, map and opponent from seed {a.seed}")
    with ProcessPoolExecutor(a.workers) as pool:
        futures = [pool.submit(record_one, s, o, a.skip, a.games, a.seed, maps) for s, o in zip(a.specs, outs)]
        for spec, f in zip(a.specs, futures):
            print("\n".join(summary(spec, Path(f.result()))), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
