"""A wheel of the project carries the maps, the plans and the trained agents, and finds them without a checkout."""

import json
import os
import subprocess
import sys
import sysconfig
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
AGENTS = sorted(p.parent.name for p in (ROOT / "beclone" / "trained").glob("*/agent.json"))


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("wheel")
    subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(out), str(ROOT)],
        check=True,
        capture_output=True,
        text=True,
    )
    (found,) = out.glob("beclone-*.whl")
    return found


def test_wheel_ships_maps_and_plans_and_loads_them_outside_the_checkout(wheel, tmp_path):
    names = set(zipfile.ZipFile(wheel).namelist())
    for required in (
        "beclone/maps/8x8/basesWorkers8x8.xml",
        "beclone/maps/4x4/baseTwoWorkersMaxResources4x4.xml",
        "beclone/maps/NoWhereToRun9x8.xml",
        "beclone/tournaments/scripted.toml",
        "beclone/tournaments/league-8x8.toml",
        "beclone/socket/client.py",
        "beclone/trained/__init__.py",
        "agents/rush.py",
        "agents/search/__init__.py",
        "beclone/engine/game.py",
    ):
        assert required in names, required
    assert sum(n.startswith("beclone/maps/") and n.endswith(".xml") for n in names) == 143
    plans = sorted(p.name for p in (ROOT / "tournaments").glob("*.toml"))
    assert sorted(n.split("/")[-1] for n in names if n.startswith("beclone/tournaments/")) == plans
    for agent in AGENTS:
        for f in ("agent.json", "model.pt", "plan.toml", "evaluation.txt"):
            assert f"beclone/trained/{agent}/{f}" in names, (agent, f)
    entry_points = next(n for n in names if n.endswith(".dist-info/entry_points.txt"))
    text = zipfile.ZipFile(wheel).read(entry_points).decode()
    assert "[beclone.policies]" in text and "[beclone.spec_prefixes]" in text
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


@pytest.mark.slow
def test_an_installed_wheel_lists_and_plays_the_trained_agents_and_loads_the_plans(wheel, tmp_path):
    """``pip install`` of the wheel into a fresh venv outside the checkout (the dependencies come from
    this interpreter's site-packages through a .pth file, so that nothing is downloaded)."""
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True)
    python = venv / "bin" / "python"
    site = Path(
        subprocess.run(
            [str(python), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
            check=True,
            capture_output=True,
            text=True,
        ).stdout.strip()
    )
    deps = [sysconfig.get_paths()["purelib"], sysconfig.get_paths()["platlib"]]
    (site / "deps.pth").write_text("\n".join(dict.fromkeys(deps)) + "\n")
    subprocess.run(
        [sys.executable, "-m", "pip", "--python", str(python), "install", "-q", "--no-deps", "--no-index", str(wheel)],
        check=True,
        capture_output=True,
        text=True,
    )
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}

    def run(*args):
        done = subprocess.run(list(args), cwd=elsewhere, env=env, capture_output=True, text=True)
        assert done.returncode == 0, done.stderr
        return done.stdout

    where = run(str(python), "-c", "import beclone, agents; print(beclone.__file__); print(agents.__file__)")
    assert all(Path(p).is_relative_to(site) for p in where.split()), where
    bots = run(str(venv / "bin" / "beclone"), "bots")
    listed = {line.split()[0] for line in bots.splitlines() if line.strip() and not line.startswith("also")}
    assert {"WorkerRush", "WorkerSwarm", "Idle", *AGENTS} <= listed
    assert "socket:HOST:PORT" in bots and "checkpoint:PATH" in bots
    # every shipped plan loads by its checkout path, from the installed package
    code = (
        "import json, sys; from beclone.league.plan import load_plan; from beclone.tournament.config import "
        "load_config; out = {}\n"
        "for name in sys.argv[1:]:\n"
        "    try:\n        p = load_plan(name); out[name] = ['league', p.source]\n"
        "    except Exception:\n        c = load_config(name); out[name] = ['tournament', c.source]\n"
        "print(json.dumps(out))"
    )
    plans = [f"tournaments/{p.name}" for p in sorted((ROOT / "tournaments").glob("*.toml"))]
    loaded = json.loads(run(str(python), "-c", code, *plans))
    assert sorted(loaded) == plans
    for name, (_, source) in loaded.items():
        assert Path(source).is_relative_to(site) and Path(source).name == Path(name).name
    assert loaded["tournaments/league-8x8.toml"][0] == "league"
    for agent in AGENTS:  # a packaged agent plays by name, with no file path
        game_map = json.loads((ROOT / "beclone" / "trained" / agent / "agent.json").read_text())["maps"][0]
        out = run(str(venv / "bin" / "beclone"), "play", game_map, "--p0", agent, "--p1", "WorkerRush", "--json")
        result = json.loads(out)
        assert result["fault"] == "" and result["players"][0]["name"] == agent
