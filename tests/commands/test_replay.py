"""``beclone replay``: identical traces exit 0, differing ones 1, malformed input 2."""

import gzip
import json

import pytest

from beclone.cli import main
from tests.conftest import GOLDEN, GOLDEN_GAMES


def _lines(name: str) -> list[str]:
    with gzip.open(GOLDEN / f"{name}.jsonl.gz", "rt") as fh:
        return fh.read().splitlines()


@pytest.mark.parametrize("name", sorted(GOLDEN_GAMES))
def test_every_golden_trace_replays_identically(name, capsys):
    map_name, _, _, _, winner, final = GOLDEN_GAMES[name]
    rc = main(["replay", str(GOLDEN / f"{name}.jsonl.gz"), "--map", map_name])
    out = capsys.readouterr().out
    assert rc == 0 and out.splitlines()[0] == "identical"
    assert f"{final} cycles checked" in out and f"player {winner} wins" in out


def test_a_plain_jsonl_trace_is_accepted(tmp_path, capsys):
    path = tmp_path / "wr.jsonl"
    path.write_text("\n".join(_lines("WR_vs_Passive_8x8")) + "\n")
    assert main(["replay", str(path), "--map", "8x8/basesWorkers8x8.xml"]) == 0
    assert capsys.readouterr().out.startswith("identical")


def test_a_changed_state_reports_the_first_differing_cycle_and_unit(tmp_path, capsys):
    lines = _lines("WR_vs_Passive_8x8")
    recs = [json.loads(x) for x in lines]
    idx = next(i for i, r in enumerate(recs) if r.get("tag") == "after_cycle" and r["t"] == 40)
    recs[idx]["units"][0][6] -= 1  # pile 4 holds one less in the trace
    path = tmp_path / "edited.jsonl"
    path.write_text("\n".join(json.dumps(r) for r in recs) + "\n")
    rc = main(["replay", str(path), "--map", "8x8/basesWorkers8x8.xml"])
    out = capsys.readouterr().out
    assert rc == 1 and "cycle 40" in out and "unit 4" in out


def test_the_wrong_map_differs_at_cycle_0(capsys):
    rc = main(["replay", str(GOLDEN / "WR_vs_WR_8x8.jsonl.gz"), "--map", "10x10/basesWorkers10x10.xml"])
    assert rc == 1 and "cycle 0" in capsys.readouterr().out


def test_a_malformed_trace_is_one_sentence_and_exit_2(tmp_path, capsys):
    path = tmp_path / "bad.jsonl"
    path.write_text(_lines("WR_vs_Passive_8x8")[0] + "\n{not json\n")
    rc = main(["replay", str(path), "--map", "8x8/basesWorkers8x8.xml"])
    err = capsys.readouterr().err
    assert rc == 2 and "bad.jsonl" in err and "line 2" in err and "Traceback" not in err
    path.write_text('{"t":0,"issue_player":0,"actions":[[1,"fly(up)"]]}\n')
    assert main(["replay", str(path), "--map", "8x8/basesWorkers8x8.xml"]) == 2
    assert "malformed actions" in capsys.readouterr().err


def test_a_missing_trace_or_map_exits_2(tmp_path, capsys):
    assert main(["replay", str(tmp_path / "none.jsonl"), "--map", "8x8/basesWorkers8x8.xml"]) == 2
    assert "cannot read trace" in capsys.readouterr().err
    assert main(["replay", str(GOLDEN / "WR_vs_WR_8x8.jsonl.gz"), "--map", "nowhere.xml"]) == 2
    assert "no such map" in capsys.readouterr().err


def test_gif_export(tmp_path, capsys):
    from PIL import Image

    gif = tmp_path / "out.gif"
    rc = main(
        ["replay", str(GOLDEN / "WR_vs_Passive_8x8.jsonl.gz"), "--map", "8x8/basesWorkers8x8.xml"]
        + ["--gif", str(gif), "--every", "10", "--cell", "12"]
    )
    assert rc == 0 and "wrote" in capsys.readouterr().out
    with Image.open(gif) as im:
        assert im.n_frames > 5 and im.size == (96, 96)


def test_bad_gif_options_exit_2(tmp_path, capsys):
    rc = main(
        ["replay", str(GOLDEN / "WR_vs_Passive_8x8.jsonl.gz"), "--map", "8x8/basesWorkers8x8.xml"]
        + ["--gif", str(tmp_path / "x.gif"), "--every", "0"]
    )
    assert rc == 2 and "--every" in capsys.readouterr().err and not (tmp_path / "x.gif").exists()
