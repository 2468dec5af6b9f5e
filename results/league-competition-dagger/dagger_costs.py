"""What a DAgger game costs in the competition league: one greedy game each, the clone driving, CompetitionExpert labelling.

    python results/league-competition-dagger/dagger_costs.py CHECKPOINT

CHECKPOINT: the BC network of tournaments/league-competition-expert.toml (its run's bc/final.pt).
One torch thread, as in the league. Also prints the game lengths of CompetitionExpert's wins on NoWhereToRun9x8 (results/experts-competition-v2/).
"""

import json
import sys
import tempfile
import time
from pathlib import Path

from beclone.learn.common import torch_threads
from beclone.learn.demos import DemoConfig, record

torch_threads(1)  # as in the league, where BC has set one thread before the DAgger rounds
ck = f"checkpoint:{Path(sys.argv[1]).resolve()}"
with tempfile.TemporaryDirectory() as tmp:
    for m, opp, cyc in (
        ("NoWhereToRun9x8.xml", "WorkerRush", 1500),
        ("8x8/basesWorkers8x8A.xml", "LightRush", 3000),
        ("8x8/basesWorkers8x8A.xml", "CoacAI", 3000),
    ):
        t = time.perf_counter()
        cfg = DemoConfig(
            out=f"{tmp}/{opp}",
            maps=(m,),
            experts=("CompetitionExpert",),
            opponents=(opp,),
            seats=(0,),
            driver=ck,
            driver_greedy_games=1,
            games=1,
            max_cycles=cyc,
            representation="gridnet",
            repr_options={"rotate": True},
        )
        man = json.loads((record(cfg) / "manifest.json").read_text())
        (score,) = man["expert_scores"].values()
        print(
            f"{m} vs {opp}, cap {cyc}: {time.perf_counter() - t:.1f} s, {man['samples']} samples, "
            f"harvested {score['mean_harvested']:.0f}, won {score['win_rate']:.0f}",
            flush=True,
        )
wins = sorted(
    r["cycles"]
    for r in map(json.loads, open("results/experts-competition-v2/results.jsonl"))
    if r["map"] == "NoWhereToRun9x8" and r["winner"] >= 0 and r[f"p{r['winner']}"] == "CompetitionExpert"
)
print(
    f"CompetitionExpert's wins on NoWhereToRun9x8: {len(wins)}, 90% of them by cycle {wins[int(0.9 * len(wins)) - 1]}"
)
