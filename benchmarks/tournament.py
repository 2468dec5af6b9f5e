"""Games per minute of the scripted tournament with 1 and 2 worker processes.

    python3 benchmarks/tournament.py [--file tournaments/scripted.toml] [--maps basesWorkers8x8]
                                     [--participants A,B,...] [--games 2] [--workers 1,2]

Each run plays the whole tournament into a fresh temporary folder (start-up of the
worker processes included), checks that every worker count gave identical results
(game digests included), and prints one row per worker count with the number of
distinct games among the games played.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from beclone.tournament.config import load_config, with_overrides  # noqa: E402
from beclone.tournament.results import distinct  # noqa: E402
from beclone.tournament.runner import run_tournament  # noqa: E402

TIMING = ("wall_s", "mean_decision_ms", "max_decision_ms")


def _key(records: list[dict]) -> dict:
    out = {}
    for r in records:
        out[r["match_id"]] = (
            r["winner"],
            r["reason"],
            r["cycles"],
            r.get("digest"),
            [{k: v for k, v in p.items() if k not in TIMING} for p in r["players"]],
        )
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--file", default=str(Path(__file__).resolve().parents[1] / "tournaments" / "scripted.toml"))
    ap.add_argument("--maps", default=None, help="comma-separated maps (default: the file's)")
    ap.add_argument("--participants", default=None, help="comma-separated participants (default: the file's)")
    ap.add_argument("--games", type=int, default=None)
    ap.add_argument("--workers", default="1,2")
    args = ap.parse_args()
    cfg = load_config(args.file)
    cfg = with_overrides(
        cfg,
        maps=args.maps.split(",") if args.maps else None,
        participants=args.participants.split(",") if args.participants else None,
        games=args.games,
    )
    print(f"tournament {cfg.name}: {len(cfg.participants)} participants, maps {', '.join(m.label for m in cfg.maps)}")
    print(f"{'workers':>8} {'games':>6} {'distinct':>9} {'seconds':>9} {'games/min':>10} {'cycles/s':>10}")
    reference = None
    for w in [int(x) for x in args.workers.split(",")]:
        with tempfile.TemporaryDirectory() as tmp:
            t0 = time.perf_counter()
            res = run_tournament(cfg, tmp, workers=w, progress=False, report=False)
            dt = time.perf_counter() - t0
        cycles = sum(r["cycles"] for r in res.records)
        n_distinct, _ = distinct(res.records)
        print(
            f"{w:>8} {len(res.records):>6} {n_distinct:>9} {dt:>9.2f} {60 * len(res.records) / dt:>10.1f} "
            f"{cycles / dt:>10.0f}"
        )
        key = _key(res.records)
        if reference is None:
            reference = key
        elif key != reference:
            print("results differ between worker counts", file=sys.stderr)
            return 1
    print("results identical for every worker count")
    return 0


if __name__ == "__main__":
    sys.exit(main())
