"""What the teacher wins when a few of its commands come late: its games of `beclone demos --skip-prob P`.

    python results/teacher-margin/margin.py FOLDER [FOLDER ...]

Each FOLDER is a dataset of CompetitionExpert's games recorded with ``--skip-prob`` (each command withheld
with that chance, seeded per game: the unit stays idle and the teacher commands it again later). Prints
per folder the withheld chance, the teacher's wins per opponent, map and seat (from the manifest's
``expert_scores``), the wins in all, and the distinct games among them (two games are the same when they
recorded the same cycles and labels, game by game).
"""

import hashlib
import json
import sys
from collections import defaultdict
from pathlib import Path

import numpy as np


def distinct_games(folder: Path) -> tuple[int, int]:
    """Games and distinct games of a dataset folder (the `WxH` subfolders of a multi-size dataset read alike)."""
    digests: dict = defaultdict(lambda: hashlib.blake2b(digest_size=16))
    for shard in sorted(folder.glob("shard-*.npz")) or sorted(folder.glob("*/shard-*.npz")):
        z = np.load(shard)
        game, time, actions = z["game"], z["time"], z["actions"]
        for i, g in enumerate(game):
            h = digests[(shard.parent.name, int(g))]
            h.update(np.int64(time[i]).tobytes())
            h.update(actions[i].tobytes())
    return len(digests), len({(k[0], h.digest()) for k, h in digests.items()})


def main(argv: list[str]) -> int:
    for folder in map(Path, argv):
        manifests = [folder / "manifest.json"] if (folder / "manifest.json").is_file() else []
        manifests = sorted(folder.glob("*/manifest.json")) or manifests
        settings = json.loads(manifests[0].read_text())
        scores: dict[str, dict] = {}
        for m in manifests:
            scores.update(json.loads(m.read_text())["expert_scores"])
        won = games = 0
        print(f"{folder}: commands withheld with chance {settings['skip_prob']}")
        for key in sorted(scores):
            s = scores[key]
            wins = round(s["win_rate"] * s["games"])
            won += wins
            games += s["games"]
            mp, _expert, opp, seat = key.split("|")
            print(f"  {Path(mp).stem:<22} {opp:<10} {seat}: {wins}/{s['games']}")
        n, distinct = distinct_games(folder)
        assert n == games, f"{folder}: {n} games recorded, the manifest counts {games}"
        print(f"  all: {won}/{games} won ({100 * won / games:.0f}%), {distinct} distinct games")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
