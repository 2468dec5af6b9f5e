"""A wheel of the project carries the maps and tournament plans, and finds them without a checkout."""

import os
import subprocess
import sys
import zipfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_wheel_ships_maps_and_plans_and_loads_them_outside_the_checkout(tmp_path):
    out = tmp_path / "wheel"
    subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(out), str(ROOT)],
        check=True,
        capture_output=True,
        text=True,
    )
    (wheel,) = out.glob("beclone-*.whl")
    names = set(zipfile.ZipFile(wheel).namelist())
    for required in (
        "beclone/maps/8x8/basesWorkers8x8.xml",
        "beclone/maps/4x4/baseTwoWorkersMaxResources4x4.xml",
        "beclone/maps/NoWhereToRun9x8.xml",
        "beclone/tournaments/scripted.toml",
        "agents/rush.py",
        "beclone/engine/game.py",
    ):
        assert required in names, required
    assert sum(n.startswith("beclone/maps/") and n.endswith(".xml") for n in names) == 143
    site = tmp_path / "site"
    zipfile.ZipFile(wheel).extractall(site)
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    code = (
        "from beclone.engine.maps import load_map, maps_dir; from beclone.policy import make_policy; "
        "m = load_map('8x8/basesWorkers8x8.xml'); make_policy('WorkerRush'); print(maps_dir(), len(m.units))"
    )
    env = {**os.environ, "PYTHONPATH": str(site)}
    done = subprocess.run(
        [sys.executable, "-c", code], cwd=elsewhere, env=env, check=True, capture_output=True, text=True
    )
    assert done.stdout.split()[0] == str(site / "beclone" / "maps")
    assert done.stdout.split()[1] == "6"
