"""Maps: every standard microRTS map loads with the file's unit order and IDs; bad maps fail clearly."""

import re
from pathlib import Path

import pytest

from beclone.engine.maps import GameMap, MapError, list_maps, load_map, maps_dir, parse_map, save_map
from tests.conftest import DATA

REPO = Path(__file__).resolve().parents[2]
REFERENCE = REPO.parent / "shared" / "microrts-maps"  # present next to a development checkout
LEGACY = "melee4x4Mixed2.xml"
REQUIRED = [
    "4x4/baseTwoWorkersMaxResources4x4.xml",
    "6x6/baseTwoWorkersMaxResources6x6.xml",
    "8x8/baseTwoWorkersMaxResources8x8.xml",
    "4x4/basesWorkers4x4.xml",
    "8x8/basesWorkers8x8.xml",
    "8x8/basesWorkers8x8Obstacle.xml",
    "8x8/FourBasesWorkers8x8.xml",
    "10x10/basesWorkers10x10.xml",
    "12x12/basesWorkers12x12.xml",
    "16x16/basesWorkers16x16.xml",
    "16x16/TwoBasesBarracks16x16.xml",
    "24x24/basesWorkers24x24.xml",
    "NoWhereToRun9x8.xml",
]
PAPER_MAPS = REQUIRED[:3]

_SECTION = re.compile(r"<units>(.*)</units>", re.S)
_ELEMENT = re.compile(r"<([\w.]+)((?:\s+\w+\s*=\s*\"[^\"]*\")*)\s*/?>")
_ATTR = re.compile(r"(\w+)\s*=\s*\"([^\"]*)\"")


def _file_units(text: str) -> list[tuple]:
    """(type, ID, player, x, y, resources, hitpoints) of each unit, read with regular expressions."""
    out = []
    for m in _ELEMENT.finditer(_SECTION.search(text).group(1)):
        a = dict(_ATTR.findall(m.group(2)))
        out.append((a["type"], *(int(a[k]) for k in ("ID", "player", "x", "y", "resources", "hitpoints"))))
    return out


def _shipped() -> list[Path]:
    return sorted(maps_dir().rglob("*.xml"))


def test_the_shipped_folder_holds_the_143_standard_maps_and_the_required_ones():
    names = list_maps()
    assert len(names) == 143
    assert set(REQUIRED) <= set(names)
    assert any(Path(n).name.startswith("melee") for n in names)
    assert LEGACY not in names
    if REFERENCE.is_dir():
        ref = {p.relative_to(REFERENCE).as_posix(): p for p in REFERENCE.rglob("*.xml")}
        assert set(ref) - {LEGACY} == set(names)
        for name in names:
            assert (maps_dir() / name).read_bytes() == ref[name].read_bytes(), name


@pytest.mark.parametrize("path", _shipped(), ids=lambda p: p.relative_to(maps_dir()).as_posix())
def test_every_map_loads_with_the_files_unit_order_and_ids(path):
    text = path.read_text()
    m = load_map(path)
    expected = _file_units(text)
    assert [(u.type, u.id, u.player, u.x, u.y, u.resources, u.hitpoints) for u in m.units] == expected
    w = int(re.search(r'width\s*=\s*"(\d+)"', text).group(1))
    h = int(re.search(r'height\s*=\s*"(\d+)"', text).group(1))
    assert (m.width, m.height, len(m.terrain)) == (w, h, w * h)
    gs = m.new_game()
    assert [u.id for u in gs.units] == [e[1] for e in expected]
    assert gs.next_id == max((e[1] for e in expected), default=-1) + 1


def test_reference_maps_next_to_the_checkout_load_when_present():
    folder = REFERENCE if REFERENCE.is_dir() else maps_dir()
    loaded = 0
    for path in sorted(folder.rglob("*.xml")):
        if path.name == LEGACY:
            continue
        assert [u.id for u in load_map(path).units] == [e[1] for e in _file_units(path.read_text())]
        loaded += 1
    assert loaded == 143


def test_the_legacy_element_named_map_gives_a_clear_error():
    with pytest.raises(MapError, match="legacy element-named format") as e:
        load_map(DATA / LEGACY)
    assert LEGACY in str(e.value) and "'type'" in str(e.value)


@pytest.mark.parametrize("name", PAPER_MAPS)
def test_paper_maps_have_one_pile_of_230_two_workers_and_a_lone_enemy_base(name):
    m = load_map(name)
    kinds = sorted((u.player, u.type) for u in m.units)
    assert kinds == [(-1, "Resource"), (0, "Base"), (0, "Worker"), (0, "Worker"), (1, "Base")]
    assert [u.resources for u in m.units if u.type == "Resource"] == [230]


@pytest.mark.parametrize("name", ["8x8/basesWorkers8x8.xml", "maps/8x8/basesWorkers8x8.xml", "8x8/basesWorkers8x8"])
def test_maps_are_found_by_name_under_maps(name):
    m = load_map(name)
    assert m.name == "8x8/basesWorkers8x8.xml" and (m.width, m.height) == (8, 8)
    assert [(u.id, u.type, u.x, u.y) for u in m.units] == [
        (4, "Resource", 0, 0),
        (5, "Resource", 7, 7),
        (6, "Base", 2, 1),
        (7, "Base", 5, 6),
        (8, "Worker", 1, 1),
        (9, "Worker", 6, 6),
    ]


def test_an_unknown_map_name_is_a_map_error():
    with pytest.raises(MapError, match="no such map"):
        load_map("8x8/noSuchMap.xml")


# ------------------------------------------------------------ bad maps
GOOD = """<rts.PhysicalGameState width="3" height="2">
  <terrain>000000</terrain>
  <players>
    <rts.Player ID="0" resources="5"/>
    <rts.Player ID="1" resources="5"/>
  </players>
  <units>
    <rts.units.Unit type="Resource" ID="0" player="-1" x="0" y="0" resources="20" hitpoints="1"/>
    <rts.units.Unit type="Worker" ID="1" player="0" x="1" y="0" resources="0" hitpoints="1"/>
    <rts.units.Unit type="Base" ID="2" player="1" x="2" y="1" resources="0" hitpoints="10"/>
  </units>
</rts.PhysicalGameState>
"""

BAD = {
    "missing attribute": (('ID="1" player="0" x="1"', 'ID="1" x="1"'), ["unit ID 1", "'player'"]),
    "unit off the map": (('x="2" y="1"', 'x="3" y="1"'), ["unit ID 2", "'x'", "off the 3x2 map"]),
    "two units on a cell": (('x="2" y="1"', 'x="1" y="0"'), ["unit ID 2", "'x'", "already holds unit ID 1"]),
    "unknown unit type": (('type="Worker"', 'type="Wizard"'), ["unit #1", "'type'", "Wizard"]),
    "terrain of the wrong length": (("<terrain>000000<", "<terrain>00000<"), ["<terrain>", "5 cells", "6"]),
    "repeated unit ID": (('ID="2" player="1"', 'ID="1" player="1"'), ["unit ID 1", "'ID'", "repeats"]),
    "player IDs out of order": (('<rts.Player ID="1"', '<rts.Player ID="3"'), ["player #1", "'ID'", "got 3"]),
    "not XML at all": ((GOOD, "width: 3\nheight: 2\n"), ["not a microRTS XML map"]),
    "non-integer field": (('hitpoints="10"', 'hitpoints="ten"'), ["unit ID 2", "'hitpoints'", "integer"]),
    "missing section": (("<terrain>000000</terrain>", ""), ["<terrain>"]),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_a_malformed_map_raises_one_map_error_naming_file_element_and_field(case, tmp_path):
    (old, new), words = BAD[case]
    assert old in GOOD
    path = tmp_path / "broken.xml"
    path.write_text(GOOD.replace(old, new))
    with pytest.raises(MapError) as e:
        load_map(path)
    msg = str(e.value)
    assert msg.startswith(str(path)) and "\n" not in msg
    for w in words:
        assert w in msg, (w, msg)


def test_the_good_template_loads(tmp_path):
    path = tmp_path / "good.xml"
    path.write_text(GOOD)
    m = load_map(path)
    assert [u.id for u in m.units] == [0, 1, 2] and m.resources == (5, 5)


# ------------------------------------------------------ save and parse
@pytest.mark.parametrize("compress", [False, True])
def test_save_and_load_round_trip(compress, tmp_path):
    m = load_map("8x8/basesWorkers8x8Obstacle.xml")
    assert sum(m.terrain) == 8
    path = tmp_path / "copy.xml"
    save_map(m, path, compress_terrain=compress)
    text = path.read_text()
    assert ("B" in text.split("<terrain>")[1].split("</terrain>")[0]) is compress
    again = load_map(path)
    assert (again.width, again.height, again.terrain, again.resources, again.units) == (
        m.width,
        m.height,
        m.terrain,
        m.resources,
        m.units,
    )
    assert not list(tmp_path.glob("*.tmp"))


def test_run_length_terrain_is_read():
    text = GOOD.replace("<terrain>000000</terrain>", "<terrain>A2BA2B</terrain>").replace('x="2" y="1"', 'x="1" y="1"')
    m = parse_map(text, "rle.xml")
    assert m.terrain == bytes([0, 0, 1, 0, 0, 1])


def test_bad_run_length_terrain_is_a_map_error():
    with pytest.raises(MapError, match="run-length"):
        parse_map(GOOD.replace("<terrain>000000</terrain>", "<terrain>A2CA3</terrain>"), "bad.xml")


def test_whitespace_around_equals_is_tolerated():
    text = GOOD.replace('width="3"', 'width = "3"').replace('type="Worker"', 'type ="Worker"')
    text = text.replace('ID="2"', 'ID=  "2"')
    m = parse_map(text, "spaced.xml")
    assert m.width == 3 and [u.type for u in m.units] == ["Resource", "Worker", "Base"]


def test_hitpoints_may_differ_from_the_type():
    m = parse_map(GOOD.replace('hitpoints="10"', 'hitpoints="3"'), "hp.xml")
    gs = m.new_game()
    assert gs.unit(2).hp == 3


def test_game_map_is_plain_data():
    m = load_map("4x4/basesWorkers4x4.xml")
    assert isinstance(m, GameMap) and isinstance(m.terrain, bytes)
    assert m.new_game().time == 0
