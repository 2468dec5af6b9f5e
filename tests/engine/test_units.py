"""Unit-type tables: every field of microRTS's versions 1, 2 and 3."""

import pytest

from beclone.engine.units import unit_type_table

# name: cost, hp, min dmg, max dmg, range, produce, move, attack, harvest, return, amount, sight
V2 = {
    "Resource": (1, 1, 1, 1, 1, 10, 10, 10, 10, 10, 1, 0),
    "Base": (10, 10, 1, 1, 1, 200, 10, 10, 10, 10, 1, 5),
    "Barracks": (5, 4, 1, 1, 1, 100, 10, 10, 10, 10, 1, 3),
    "Worker": (1, 1, 1, 1, 1, 50, 10, 5, 20, 10, 1, 3),
    "Light": (2, 4, 2, 2, 1, 80, 8, 5, 10, 10, 1, 2),
    "Heavy": (3, 8, 4, 4, 1, 120, 10, 5, 10, 10, 1, 2),
    "Ranged": (2, 1, 1, 1, 3, 100, 10, 5, 10, 10, 1, 3),
}
FIELDS = (
    "cost", "hp", "min_damage", "max_damage", "attack_range", "produce_time", "move_time",
    "attack_time", "harvest_time", "return_time", "harvest_amount", "sight_radius",
)  # fmt: skip
FLAGS = {  # is_resource, is_stockpile, can_harvest, can_move, can_attack
    "Resource": (True, False, False, False, False),
    "Base": (False, True, False, False, False),
    "Barracks": (False, False, False, False, False),
    "Worker": (False, False, True, True, True),
    "Light": (False, False, False, True, True),
    "Heavy": (False, False, False, True, True),
    "Ranged": (False, False, False, True, True),
}


def _row(version: int, name: str) -> dict:
    t = unit_type_table(version)[name]
    return {f: getattr(t, f) for f in FIELDS}


@pytest.mark.parametrize("name", sorted(V2))
def test_version_2_matches_the_reference_table(name):
    t = unit_type_table(2)[name]
    assert _row(2, name) == dict(zip(FIELDS, V2[name]))
    assert (t.is_resource, t.is_stockpile, t.can_harvest, t.can_move, t.can_attack) == FLAGS[name]


def test_type_ids_and_lookup():
    utt = unit_type_table()
    assert [t.name for t in utt] == ["Resource", "Base", "Barracks", "Worker", "Light", "Heavy", "Ranged"]
    assert [t.id for t in utt] == list(range(7)) and utt[3] is utt["Worker"]
    assert "Light" in utt and "Wizard" not in utt
    with pytest.raises(KeyError, match="Wizard"):
        utt["Wizard"]
    assert utt["Worker"].produces == ("Base", "Barracks") and utt["Barracks"].produced_by == ("Worker",)
    assert utt["Light"].produced_by == ("Barracks",) and utt["Base"].produces_ids == frozenset({3})


def test_version_1_differs_only_in_base_barracks_and_heavy():
    diffs = {
        (name, f): (getattr(unit_type_table(1)[name], f), getattr(unit_type_table(2)[name], f))
        for name in V2
        for f in FIELDS
        if getattr(unit_type_table(1)[name], f) != getattr(unit_type_table(2)[name], f)
    }
    assert diffs == {
        ("Base", "produce_time"): (250, 200),
        ("Barracks", "produce_time"): (200, 100),
        ("Heavy", "move_time"): (12, 10),
        ("Heavy", "hp"): (4, 8),
        ("Heavy", "cost"): (2, 3),
    }


def test_version_3_has_random_damage_and_the_base_produce_time_quirk():
    v3 = unit_type_table(3)
    damage = {n: (v3[n].min_damage, v3[n].max_damage) for n in ("Worker", "Light", "Heavy", "Ranged")}
    assert damage == {"Worker": (0, 2), "Light": (1, 3), "Heavy": (0, 6), "Ranged": (1, 2)}
    assert v3["Base"].produce_time == 10
    for name in V2:
        for f in FIELDS:
            if f not in ("min_damage", "max_damage") and (name, f) != ("Base", "produce_time"):
                assert getattr(v3[name], f) == getattr(unit_type_table(2)[name], f), (name, f)


def test_unknown_version_is_rejected():
    with pytest.raises(ValueError, match="1, 2 or 3"):
        unit_type_table(4)
