"""When each stage of a league run finished, from the modification times of the files it wrote.

    python results/league-competition-dagger/stage_times.py DIR

Minutes after DIR/plan.toml was written (the start). A gauntlet's end is its results.jsonl's last write.
"""

import datetime
import json
import sys
from pathlib import Path

root = Path(sys.argv[1])
t0 = (root / "plan.toml").stat().st_mtime
marks = [("start", root / "plan.toml"), ("demos recorded", root / "demos" / "manifest.json")]
marks.append(("bc trained", root / "bc" / "summary.json"))
state = json.loads((root / "league.json").read_text())
for m in state["members"]:
    name = m["name"]
    if m["kind"] == "bc" and name != "bc":
        k = name.removeprefix("bc-d")
        marks.append((f"DAgger round {k}: games recorded", root / f"bc-dagger-{k}" / "demos" / "manifest.json"))
        marks.append((f"DAgger round {k}: bc trained", root / f"bc-dagger-{k}" / "bc" / "summary.json"))
    if m["kind"] == "snapshot":
        marks.append((f"{name}: snapshot taken", root / m["checkpoint"]))
    if (root / "games" / name / "results.jsonl").is_file():
        marks.append((f"{name}: gauntlet played", root / "games" / name / "results.jsonl"))
for label, path in sorted(marks, key=lambda x: x[1].stat().st_mtime):
    t = path.stat().st_mtime
    when = datetime.datetime.fromtimestamp(t, datetime.UTC).strftime("%H:%M:%S UTC")
    print(f"{(t - t0) / 60:6.1f} min  {when}  {label}")
print(f"league.json elapsed_s: {state['elapsed_s']:.0f} s; stage {state['stage']}, generation {state['generation']}")
