"""Unit-type tables of microRTS, as frozen data.

Three versions exist, as in microRTS's ``UnitTypeTable``:

====  ==========================  =============================================
 v    name                        differences
====  ==========================  =============================================
 1    ORIGINAL                    Base produceTime 250, Barracks 200,
                                  Heavy move 12 / hp 4 / cost 2
 2    ORIGINAL_FINETUNED          the default of microRTS's config
 3    NON_DETERMINISTIC           version 2 with random damage
                                  (Worker 0-2, Light 1-3, Heavy 0-6,
                                  Ranged 1-2) and, a quirk of the reference,
                                  Base produceTime 10 (the field default)
====  ==========================  =============================================

Type IDs follow insertion order: Resource 0, Base 1, Barracks 2, Worker 3,
Light 4, Heavy 5, Ranged 6. A field the table leaves unset keeps microRTS's
``UnitType`` default (cost 1, hp 1, damage 1, range 1, all times 10,
harvest amount 1, sight 4, can move, can attack).

``return_time`` is kept as data, but the engine never uses it: a RETURN
lasts the unit's ``move_time``, as in the reference engine.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cache

RESOURCE, BASE, BARRACKS, WORKER, LIGHT, HEAVY, RANGED = range(7)
TYPE_NAMES = ("Resource", "Base", "Barracks", "Worker", "Light", "Heavy", "Ranged")
VERSIONS = (1, 2, 3)


@dataclass(frozen=True, slots=True)
class UnitType:
    """One row of a unit-type table. Times are in game cycles."""

    id: int
    name: str
    cost: int = 1
    hp: int = 1
    min_damage: int = 1
    max_damage: int = 1
    attack_range: int = 1
    produce_time: int = 10
    move_time: int = 10
    attack_time: int = 10
    harvest_time: int = 10
    return_time: int = 10
    harvest_amount: int = 1
    sight_radius: int = 4
    is_resource: bool = False
    is_stockpile: bool = False
    can_harvest: bool = False
    can_move: bool = True
    can_attack: bool = True
    produces: tuple[str, ...] = ()
    produced_by: tuple[str, ...] = ()
    produces_ids: frozenset[int] = field(default=frozenset(), repr=False)

    @property
    def is_building(self) -> bool:
        """True for types that cannot move and are not resources (Base, Barracks)."""
        return not self.can_move and not self.is_resource


@dataclass(frozen=True, slots=True)
class UnitTypeTable:
    """The unit types of one table version, indexable by name or type ID."""

    version: int
    types: tuple[UnitType, ...]
    _by_name: dict = field(default_factory=dict, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        self._by_name.update((t.name, t) for t in self.types)

    def __getitem__(self, key: str | int) -> UnitType:
        if isinstance(key, int):
            return self.types[key]
        t = self._by_name.get(key)
        if t is None:
            raise KeyError(f"unknown unit type {key!r}; known: {', '.join(TYPE_NAMES)}")
        return t

    def __contains__(self, name: object) -> bool:
        return name in self._by_name

    def __iter__(self):
        return iter(self.types)

    def __len__(self) -> int:
        return len(self.types)


def _rows(version: int) -> list[dict]:
    v1, v3 = version == 1, version == 3
    base_prod = {1: 250, 2: 200}.get(version, 10)  # v3 has no case: field default
    return [
        dict(name="Resource", is_resource=True, can_move=False, can_attack=False, sight_radius=0),
        dict(
            name="Base",
            cost=10,
            hp=10,
            produce_time=base_prod,
            is_stockpile=True,
            can_move=False,
            can_attack=False,
            sight_radius=5,
            produces=("Worker",),
        ),
        dict(
            name="Barracks",
            cost=5,
            hp=4,
            produce_time=200 if v1 else 100,
            can_move=False,
            can_attack=False,
            sight_radius=3,
            produces=("Light", "Heavy", "Ranged"),
        ),
        dict(
            name="Worker",
            cost=1,
            hp=1,
            min_damage=0 if v3 else 1,
            max_damage=2 if v3 else 1,
            attack_range=1,
            produce_time=50,
            move_time=10,
            attack_time=5,
            harvest_time=20,
            return_time=10,
            can_harvest=True,
            sight_radius=3,
            produces=("Base", "Barracks"),
        ),
        dict(
            name="Light",
            cost=2,
            hp=4,
            min_damage=1 if v3 else 2,
            max_damage=3 if v3 else 2,
            attack_range=1,
            produce_time=80,
            move_time=8,
            attack_time=5,
            sight_radius=2,
        ),
        dict(
            name="Heavy",
            cost=2 if v1 else 3,
            hp=4 if v1 else 8,
            min_damage=0 if v3 else 4,
            max_damage=6 if v3 else 4,
            attack_range=1,
            produce_time=120,
            move_time=12 if v1 else 10,
            attack_time=5,
            sight_radius=2,
        ),
        dict(
            name="Ranged",
            cost=2,
            hp=1,
            min_damage=1,
            max_damage=2 if v3 else 1,
            attack_range=3,
            produce_time=100,
            move_time=10,
            attack_time=5,
            sight_radius=3,
        ),
    ]


@cache
def unit_type_table(version: int = 2) -> UnitTypeTable:
    """The table of microRTS version 1, 2 (default) or 3."""
    if version not in VERSIONS:
        raise ValueError(f"unit-type table version must be 1, 2 or 3, not {version!r}")
    rows = _rows(version)
    ids = {r["name"]: i for i, r in enumerate(rows)}
    types = []
    for i, r in enumerate(rows):
        produced_by = tuple(o["name"] for o in rows if r["name"] in o.get("produces", ()))
        produces = r.get("produces", ())
        types.append(
            UnitType(
                id=i,
                produced_by=produced_by,
                produces_ids=frozenset(ids[p] for p in produces),
                **r,
            )
        )
    return UnitTypeTable(version=version, types=tuple(types))
