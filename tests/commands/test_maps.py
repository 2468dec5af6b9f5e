"""``beclone maps``: the list of shipped maps and one map in detail."""

from beclone.cli import main


def test_maps_lists_the_shipped_maps(capsys):
    assert main(["maps"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[-1] == "143 maps"
    row = next(line for line in out if line.startswith("8x8/basesWorkers8x8.xml "))
    assert "8x8" in row and "2 (40)" in row and "P0 5$ 1B 1W" in row and "P1 5$ 1B 1W" in row


def test_maps_filter(capsys):
    assert main(["maps", "--filter", "MaxResources"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[-1] == "5 maps"
    assert any("P0 5$ 1B 2W" in line and "1 (230)" in line and "P1 5$ 1B" in line for line in out)


def test_maps_details(capsys):
    assert main(["maps", "--details", "8x8/basesWorkers8x8Obstacle.xml"]) == 0
    out = capsys.readouterr().out
    assert "8 wall cells" in out and "####" in out and "ID  14  Worker" in out


def test_maps_details_of_a_bad_map_exits_2(tmp_path, capsys):
    bad = tmp_path / "bad.xml"
    bad.write_text("not a map")
    assert main(["maps", "--details", str(bad)]) == 2
    err = capsys.readouterr().err
    assert "bad.xml" in err and "not a microRTS XML map" in err
