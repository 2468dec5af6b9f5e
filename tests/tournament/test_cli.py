import json
import sys
from pathlib import Path

from beclone.cli import main
from beclone.engine.maps import load_map
from beclone.engine.trace import replay

BOTS = Path(__file__).resolve().parent / "bots.py"


def _toml(tmp_path):
    f = tmp_path / "t.toml"
    f.write_text(
        'name = "cli"\ngames = 2\nmax_cycles = 400\nmaps = ["8x8/basesWorkers8x8.xml", "4x4/basesWorkers4x4.xml"]\n'
        'participants = ["WorkerRush", "Idle", "LightRush"]\n'
    )
    return f


def test_run_report_games_and_game(tmp_path, capsys):
    f = _toml(tmp_path)
    out = tmp_path / "out"
    assert (
        main(
            [
                "tournament",
                "run",
                str(f),
                "--out",
                str(out),
                "--workers",
                "0",
                "--maps",
                "basesWorkers8x8",
                "--quiet",
                "--traces",
            ]
        )
        == 0
    )
    lines = (out / "results.jsonl").read_text().splitlines()
    recs = [json.loads(x) for x in lines]
    assert len(recs) == 6 and {r["map"] for r in recs} == {"basesWorkers8x8"}
    for key in ("match_id", "map", "seed", "p0", "p1", "winner", "reason", "cycles"):
        assert all(key in r for r in recs)
    assert all(Path(r["trace"]).is_file() for r in recs)
    assert "6 games played" in capsys.readouterr().out
    (out / "report.html").unlink()
    assert main(["tournament", "report", str(out)]) == 0
    assert (out / "report.html").exists() and "report.html" in capsys.readouterr().out
    rec = next(r for r in recs if r["reason"] == "elimination")
    replayed = replay(rec["trace"], load_map(rec["map_path"]).new_game(2, "cancel-both", rec["seed"]))
    assert replayed.identical and replayed.cycles == rec["cycles"]
    assert main(["tournament", "games", str(f), "--maps", "basesWorkers8x8"]) == 0
    listing = capsys.readouterr().out.splitlines()
    ids = {r["match_id"] for r in recs}
    assert len(listing) == 6 and {line.split()[0] for line in listing} == ids
    first = recs[0]
    assert main(["tournament", "game", str(f), first["match_id"], "--maps", "basesWorkers8x8"]) == 0
    again = json.loads(capsys.readouterr().out)
    assert (again["winner"], again["cycles"], again["reason"]) == (first["winner"], first["cycles"], first["reason"])
    assert again["digest"] == first["digest"]  # the same game, replayed alone


def test_an_opening_gives_deterministic_bots_distinct_games(tmp_path, capsys):
    f = _toml(tmp_path)
    args = ["tournament", "run", str(f), "--workers", "0", "--maps", "basesWorkers8x8", "--quiet"]
    args += ["--participants", "WorkerRush,LightRush", "--games", "6", "--max-cycles", "500"]
    assert main([*args, "--out", str(tmp_path / "plain")]) == 0
    assert "6 results (2 distinct games)" in capsys.readouterr().out
    assert main([*args, "--out", str(tmp_path / "opened"), "--opening", "30"]) == 0
    assert "6 results (6 distinct games)" in capsys.readouterr().out
    md = (tmp_path / "opened" / "report.md").read_text()
    assert "30 cycles of seeded random play" in md and "Distinct games: 6 of 6." in md
    assert main([*args, "--out", str(tmp_path / "bad"), "--opening", "-1"]) == 2
    assert "--opening" in capsys.readouterr().err


def test_bad_input_exits_2_with_one_sentence(tmp_path, capsys, monkeypatch):
    f = _toml(tmp_path)
    assert main(["tournament", "run", str(f), "--games", "3", "--workers", "0", "--out", str(tmp_path / "o")]) == 2
    assert "--games" in capsys.readouterr().err
    assert (
        main(
            [
                "tournament",
                "run",
                str(f),
                "--participants",
                "Idle,NoSuchBot",
                "--workers",
                "0",
                "--out",
                str(tmp_path / "o"),
            ]
        )
        == 2
    )
    err = capsys.readouterr().err
    assert "participants[1]" in err and "NoSuchBot" in err and "Traceback" not in err
    monkeypatch.setitem(sys.modules, "ray", None)  # Ray is an optional extra
    assert main(["tournament", "run", str(f), "--backend", "ray", "--out", str(tmp_path / "ray"), "--quiet"]) == 2
    assert "pip install 'beclone[ray]'" in capsys.readouterr().err and not (tmp_path / "ray").exists()
    assert main(["tournament", "report", str(tmp_path / "nothing")]) == 2
    assert "no results file" in capsys.readouterr().err
    assert main(["tournament", "game", str(f), "ffff"]) == 2
