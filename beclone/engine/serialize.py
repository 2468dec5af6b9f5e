"""microRTS's JSON and XML forms of the game state, the unit-type table and player actions.

These are the messages of microRTS's socket protocol (``ai.socket.SocketAI``),
written exactly as microRTS writes them (``toJSON``/``toxml`` of ``GameState``,
``UnitTypeTable`` and ``PlayerAction``: same keys, same order, same spacing),
and read as microRTS reads them, with the same defaults for the optional
fields but a :class:`MessageError` naming the field where microRTS would fail
later with a null pointer.

==================  ==========================================================
 writer              reader
==================  ==========================================================
 :func:`utt_json`    :func:`read_utt` -> (table, conflict policy)
 :func:`utt_xml`
 :func:`state_json`  :func:`read_state` -> :class:`StateMessage`
 :func:`state_xml`
 :func:`actions_json` :func:`read_actions` -> ``[(unit_id, UnitAction), ...]``
 :func:`actions_xml`
==================  ==========================================================

JSON state (one line; ``width``, ``height`` and ``terrain`` are left out when
the sender does not include constants)::

    {"time":12,"pgs":{"width":8,"height":8,"terrain":"00..0",
     "players":[{"ID":0, "resources":5},{"ID":1, "resources":5}],
     "units":[{"type":"Worker", "ID":8, "player":0, "x":1, "y":1, "resources":0, "hitpoints":1},...]},
     "actions":[{"ID":8, "time":10, "action":{"type":1, "parameter":3}},...]}

Player action: ``[{"unitID":8, "unitAction":{"type":2, "parameter":3}} ,...]``.
The XML forms are microRTS's elements (``rts.GameState``, ``rts.PhysicalGameState``,
``PlayerAction``, ``rts.units.UnitTypeTable``) on one line, tags separated by
spaces, as microRTS's ``XMLWriter`` writes them for sockets.

:class:`GameMirror` turns a sequence of state messages into one game: it keeps
one :class:`~beclone.engine.game.GameState` and updates it from each message,
so that a unit keeps its object from message to message (same ID, type and
owner) and units that are gone are marked dead, and it restores every pending
action with its issue time, in the message's order, with its reservations.
A policy that sees the mirror's view therefore sees the same game it would
see in-process. microRTS's own wrappers (``GameState.fromJSON``) build new
units every cycle, which makes its abstraction-layer bots forget their orders.
"""

from __future__ import annotations

import json
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from typing import Any

from beclone.engine.actions import ATTACK, DX, DY, MOVE, NONE, PRODUCE, UnitAction
from beclone.engine.game import CANCEL_BOTH, GameState, conflict_policy_id
from beclone.engine.maps import MapError, UnitSpec, _compress, _terrain
from beclone.engine.state import Assignment, Unit
from beclone.engine.units import VERSIONS, UnitType, UnitTypeTable, unit_type_table
from beclone.engine.view import View
from beclone.errors import BecloneError

LANGUAGES = ("json", "xml")

# UnitType field -> microRTS's attribute name, in microRTS's order
_TYPE_FIELDS = (
    ("cost", "cost"),
    ("hp", "hp"),
    ("min_damage", "minDamage"),
    ("max_damage", "maxDamage"),
    ("attack_range", "attackRange"),
    ("produce_time", "produceTime"),
    ("move_time", "moveTime"),
    ("attack_time", "attackTime"),
    ("harvest_time", "harvestTime"),
    ("return_time", "returnTime"),
    ("harvest_amount", "harvestAmount"),
    ("sight_radius", "sightRadius"),
)
_TYPE_FLAGS = (
    ("is_resource", "isResource"),
    ("is_stockpile", "isStockpile"),
    ("can_harvest", "canHarvest"),
    ("can_move", "canMove"),
    ("can_attack", "canAttack"),
)


class MessageError(BecloneError, ValueError):
    """A protocol message that does not say what microRTS's form says; names the part and the field."""


def _language(language: str) -> str:
    if language not in LANGUAGES:
        raise ValueError(f"language must be one of {', '.join(LANGUAGES)}, not {language!r}")
    return language


# ---------------------------------------------------------------- XML writing
class _XMLWriter:
    """microRTS's ``XMLWriter`` with the line separator ``" "`` that its sockets use."""

    __slots__ = ("parts", "spaces")

    def __init__(self) -> None:
        self.parts: list[str] = []
        self.spaces = 0

    def open(self, name: str, attributes: str | None = None) -> None:
        inner = name if attributes is None else f"{name} {attributes}"
        self.parts.append(f"{' ' * self.spaces}<{inner}> ")
        self.spaces += 2

    def close(self, name: str) -> None:
        self.spaces -= 2
        self.parts.append(f"{' ' * self.spaces}</{name}> ")

    def value(self, name: str, text: str) -> None:
        self.parts.append(f"{' ' * self.spaces}<{name}>{text}</{name}> ")

    def text(self) -> str:
        return "".join(self.parts)


def _bool(v: bool) -> str:
    return "true" if v else "false"


# ---------------------------------------------------------- unit-type tables
def conflict_policy_of(source: View | GameState) -> int:
    """The move-conflict policy (1, 2 or 3) of the game a view shows; microRTS sends it with the table."""
    return (source._gs if isinstance(source, View) else source).conflict_policy


def utt_json(utt: UnitTypeTable, conflict_policy: str | int = CANCEL_BOTH) -> str:
    """``UnitTypeTable.toJSON``: the table and its move-conflict policy."""
    types = []
    for t in utt.types:
        head = f'{{"ID":{t.id}, "name":{json.dumps(t.name)}, '
        nums = "".join(f'"{key}":{getattr(t, f)}, ' for f, key in _TYPE_FIELDS)
        flags = "".join(f'"{key}":{_bool(getattr(t, f))}, ' for f, key in _TYPE_FLAGS)
        produces = ", ".join(json.dumps(n) for n in t.produces)
        produced_by = ", ".join(json.dumps(n) for n in t.produced_by)
        types.append(f'{head}{nums}{flags}"produces":[{produces}], "producedBy":[{produced_by}]}}')
    policy = conflict_policy_id(conflict_policy)
    return f'{{"moveConflictResolutionStrategy":{policy},"unitTypes":[{", ".join(types)}]}}'


def utt_xml(utt: UnitTypeTable, conflict_policy: str | int = CANCEL_BOTH) -> str:
    """``UnitTypeTable.toxml`` on one line."""
    w = _XMLWriter()
    w.open("rts.units.UnitTypeTable", f'moveConflictResolutionStrategy="{conflict_policy_id(conflict_policy)}"')
    for t in utt.types:
        attrs = [f'ID="{t.id}"', f'name="{t.name}"']
        attrs += [f'{key}="{getattr(t, f)}"' for f, key in _TYPE_FIELDS]
        attrs += [f'{key}="{_bool(getattr(t, f))}"' for f, key in _TYPE_FLAGS]
        w.open("rts.units.UnitType", " ".join(attrs))
        for tag, names in (("produces", t.produces), ("producedBy", t.produced_by)):
            for n in names:
                w.open(tag, f'type="{n}"')
                w.close(tag)
        w.close("rts.units.UnitType")
    w.close("rts.units.UnitTypeTable")
    return w.text()


def _build_utt(rows: list[dict[str, Any]], part: str) -> UnitTypeTable:
    """A table from per-type dicts of UnitType fields; a shipped version when it is one exactly."""
    names = [r["name"] for r in rows]
    ids = {n: i for i, n in enumerate(names)}
    types = []
    for i, r in enumerate(rows):
        if r["id"] != i:
            raise MessageError(
                f"{part}: unit type #{i} ({r['name']}): ID must be {i} (types in ID order), got {r['id']}"
            )
        for key in ("produces", "produced_by"):
            for n in r[key]:
                if n not in ids:
                    raise MessageError(f"{part}: unit type {r['name']}: {key} names {n!r}, which is not in the table")
        types.append(UnitType(produces_ids=frozenset(ids[n] for n in r["produces"]), **r))
    if len(set(names)) != len(names):
        raise MessageError(f"{part}: unit type names must be unique, got {names}")
    for v in VERSIONS:
        if unit_type_table(v).types == tuple(types):
            return unit_type_table(v)
    return UnitTypeTable(version=0, types=tuple(types))


def read_utt(text: str, language: str = "json") -> tuple[UnitTypeTable, int]:
    """The table and the move-conflict policy (1, 2 or 3) of a ``utt`` message."""
    part = "unit-type table message"
    rows: list[dict[str, Any]] = []
    if _language(language) == "json":
        o = _json_object(text, part)
        policy = _opt_int(o, "moveConflictResolutionStrategy", CANCEL_BOTH, part)
        items = _req(o, "unitTypes", list, part)
        for i, t in enumerate(items):
            where = f"{part}: unitTypes[{i}]"
            if not isinstance(t, dict):
                raise MessageError(f"{where}: expected an object, got {t!r}")
            row: dict[str, Any] = {"id": _req(t, "ID", int, where), "name": _req(t, "name", str, where)}
            row.update({f: _req(t, key, int, where) for f, key in _TYPE_FIELDS})
            row.update({f: _req(t, key, bool, where) for f, key in _TYPE_FLAGS})
            row["produces"] = tuple(_str_list(t, "produces", where))
            row["produced_by"] = tuple(_str_list(t, "producedBy", where))
            rows.append(row)
    else:
        root = _xml_root(text, part, "rts.units.UnitTypeTable")
        policy = _xml_int(root, "moveConflictResolutionStrategy", part)
        for i, t in enumerate(root):
            where = f"{part}: unit type #{i} <{t.tag}>"
            row = {"id": _xml_int(t, "ID", where), "name": _xml_attr(t, "name", where)}
            row.update({f: _xml_int(t, key, where) for f, key in _TYPE_FIELDS})
            row.update({f: _xml_bool(t, key, where) for f, key in _TYPE_FLAGS})
            row["produces"] = tuple(_xml_attr(c, "type", where) for c in t.findall("produces"))
            row["produced_by"] = tuple(_xml_attr(c, "type", where) for c in t.findall("producedBy"))
            rows.append(row)
    if policy not in (1, 2, 3):
        raise MessageError(f"{part}: moveConflictResolutionStrategy must be 1, 2 or 3, got {policy}")
    if not rows:
        raise MessageError(f"{part}: the table has no unit types")
    return _build_utt(rows, part), policy


# -------------------------------------------------------------- unit actions
def _action_json(a: UnitAction) -> str:
    s = f'"type":{a.type}'
    if a.type == ATTACK:
        s += f', "x":{a.x},"y":{a.y}'
    else:
        if a.parameter != -1:
            s += f', "parameter":{a.parameter}'
        if a.unit_type is not None:
            s += f', "unitType":{json.dumps(a.unit_type)}'
    return "{" + s + "}"


def _action_xml(w: _XMLWriter, a: UnitAction) -> None:
    s = f'type="{a.type}" '
    if a.type == ATTACK:
        s += f'x="{a.x}" y="{a.y}"'
    else:
        if a.parameter != -1:
            s += f'parameter="{a.parameter}"' + (" " if a.unit_type is not None else "")
        if a.unit_type is not None:
            s += f'unitType="{a.unit_type}"'
    w.open("UnitAction", s)
    w.close("UnitAction")


def _make_action(t: int, parameter: int, x: int, y: int, unit_type: str | None, utt, where: str) -> UnitAction:
    """An action in the engine's canonical form from microRTS's fields (its defaults for absent ones)."""
    if t == NONE:
        return UnitAction(NONE, parameter)
    if t == ATTACK:
        return UnitAction(ATTACK, -1, x, y)
    if t == PRODUCE:
        if unit_type is None:
            raise MessageError(f"{where}: a produce action (type 4) needs unitType")
        if utt is not None and unit_type not in utt:
            known = ", ".join(u.name for u in utt.types)
            raise MessageError(f"{where}: unitType must be one of {known}, got {unit_type!r}")
        return UnitAction(PRODUCE, parameter, -1, -1, unit_type)
    if MOVE <= t < PRODUCE:
        return UnitAction(t, parameter)
    raise MessageError(
        f"{where}: type must be an action type 0..5 (wait, move, harvest, return, produce, attack), got {t}"
    )


def _json_action(o: Any, utt, where: str) -> UnitAction:
    if not isinstance(o, dict):
        raise MessageError(f"{where}: expected an action object, got {o!r}")
    return _make_action(
        _req(o, "type", int, where),
        _opt_int(o, "parameter", -1, where),
        _opt_int(o, "x", -1, where),
        _opt_int(o, "y", -1, where),
        _opt_str(o, "unitType", where),
        utt,
        where,
    )


def _xml_action(e: ET.Element | None, utt, where: str) -> UnitAction:
    if e is None:
        raise MessageError(f"{where}: missing element <UnitAction>")
    opt = {k: _xml_int(e, k, where) if e.get(k) is not None else -1 for k in ("parameter", "x", "y")}
    return _make_action(_xml_int(e, "type", where), opt["parameter"], opt["x"], opt["y"], e.get("unitType"), utt, where)


def actions_json(actions) -> str:
    """``PlayerAction.toJSON`` of ``(unit_id, UnitAction)`` pairs."""
    items = [f'{{"unitID":{uid}, "unitAction":{_action_json(a)}}}' for uid, a in actions]
    return "[" + " ,".join(items) + "]"


def actions_xml(actions) -> str:
    """``PlayerAction.toxml`` of ``(unit_id, UnitAction)`` pairs, on one line."""
    w = _XMLWriter()
    w.open("PlayerAction")
    for uid, a in actions:
        w.open("action", f'unitID="{uid}"')
        _action_xml(w, a)
        w.close("action")
    w.close("PlayerAction")
    return w.text()


def read_actions(text: str, language: str = "json", utt: UnitTypeTable | None = None) -> list[tuple[int, UnitAction]]:
    """The ``(unit_id, UnitAction)`` pairs of a player-action message, in order."""
    part = "player action message"
    out = []
    if _language(language) == "json":
        items = _json_value(text, part)
        if not isinstance(items, list):
            raise MessageError(f"{part}: expected a JSON array of {{unitID, unitAction}} objects, got {text[:60]!r}")
        for i, o in enumerate(items):
            where = f"{part}: [{i}]"
            if not isinstance(o, dict):
                raise MessageError(f"{where}: expected an object with unitID and unitAction, got {o!r}")
            uid = _req(o, "unitID", int, where)
            out.append((uid, _json_action(o.get("unitAction"), utt, f"{where}.unitAction")))
    else:
        root = _xml_root(text, part, "PlayerAction")
        for i, e in enumerate(root.findall("action")):
            where = f"{part}: action #{i}"
            out.append((_xml_int(e, "unitID", where), _xml_action(e.find("UnitAction"), utt, where)))
    return out


# --------------------------------------------------------------------- states
@dataclass(frozen=True)
class PendingRecord:
    """One pending action of a state message: the unit, the cycle it was issued in, the action."""

    unit_id: int
    time: int
    action: UnitAction


@dataclass(frozen=True)
class StateMessage:
    """A game state as a message carries it; ``width``, ``height`` and ``terrain`` are None when left out.

    Units are :class:`~beclone.engine.maps.UnitSpec` rows, as a map file holds them.
    """

    time: int
    width: int | None
    height: int | None
    terrain: bytes | None
    resources: tuple[int, ...]
    units: tuple[UnitSpec, ...]
    actions: tuple[PendingRecord, ...]


def _snapshot(source: View | GameState):
    """(state, units, pending assignments in issue order) as the source may see them."""
    if isinstance(source, View):
        gs = source._gs
        units = source.units
        if source.partial:
            seen = {id(u) for u in units}
            pending = [a for a in gs.pending.values() if id(a.unit) in seen]
        else:
            pending = list(gs.pending.values())
        return gs, units, pending
    return source, source.units, list(source.pending.values())


def _terrain_text(gs: GameState, compress: bool) -> str:
    return _compress(gs.terrain) if compress else "".join("1" if c else "0" for c in gs.terrain)


def state_json(source: View | GameState, include_constants: bool = True, compress_terrain: bool = False) -> str:
    """``GameState.toJSON``: what a view (or the whole state) shows, pending actions in issue order."""
    gs, units, pending = _snapshot(source)
    head = f'{{"time":{gs.time},"pgs":{{'
    if include_constants:
        head += f'"width":{gs.width},"height":{gs.height},"terrain":"{_terrain_text(gs, compress_terrain)}",'
    players = ",".join(f'{{"ID":{i}, "resources":{r}}}' for i, r in enumerate(gs.res))
    us = ",".join(
        f'{{"type":{json.dumps(u._type.name)}, "ID":{u._id}, "player":{u._player}, "x":{u._x}, "y":{u._y}, '
        f'"resources":{u._res}, "hitpoints":{u._hp}}}'
        for u in units
    )
    acts = ",".join(f'{{"ID":{a.unit._id}, "time":{a.time}, "action":{_action_json(a.action)}}}' for a in pending)
    return f'{head}"players":[{players}],"units":[{us}]}},"actions":[{acts}]}}'


def state_xml(source: View | GameState, include_constants: bool = True, compress_terrain: bool = False) -> str:
    """``GameState.toxml`` on one line."""
    gs, units, pending = _snapshot(source)
    w = _XMLWriter()
    w.open("rts.GameState", f'time="{gs.time}"')
    if include_constants:
        w.open("rts.PhysicalGameState", f'width="{gs.width}" height="{gs.height}"')
        w.value("terrain", _terrain_text(gs, compress_terrain))
    else:
        w.open("rts.PhysicalGameState")
    w.open("players")
    for i, r in enumerate(gs.res):
        w.open("rts.Player", f'ID="{i}" resources="{r}"')
        w.close("rts.Player")
    w.close("players")
    w.open("units")
    for u in units:
        w.open(
            "rts.units.Unit",
            f'type="{u._type.name}" ID="{u._id}" player="{u._player}" x="{u._x}" y="{u._y}" '
            f'resources="{u._res}" hitpoints="{u._hp}" ',
        )
        w.close("rts.units.Unit")
    w.close("units")
    w.close("rts.PhysicalGameState")
    w.open("actions")
    for a in pending:
        w.open("unitAction", f'ID="{a.unit._id}" time="{a.time}"')
        _action_xml(w, a.action)
        w.close("unitAction")
    w.close("actions")
    w.close("rts.GameState")
    return w.text()


def _terrain_bytes(text: str, width: int, height: int, where: str) -> bytes:
    try:
        return _terrain(text, width * height, where)
    except MapError as e:
        raise MessageError(str(e)) from None


def read_state(text: str, language: str = "json", utt: UnitTypeTable | None = None) -> StateMessage:
    """A state message's contents; ``utt`` (when given) checks unit types and produce actions."""
    part = "state message"
    units: list[UnitSpec] = []
    actions: list[PendingRecord] = []
    width = height = None
    terrain = None
    if _language(language) == "json":
        o = _json_object(text, part)
        time = _opt_int(o, "time", 0, part)
        pgs = _req(o, "pgs", dict, part)
        where = f"{part}: pgs"
        if "width" in pgs or "height" in pgs or "terrain" in pgs:
            width, height = _opt_int(pgs, "width", 8, where), _opt_int(pgs, "height", 8, where)
            _check_size(width, height, where)
            terrain = _terrain_bytes(_req(pgs, "terrain", str, where), width, height, f"{where}.terrain")
        players = _req(pgs, "players", list, where)
        resources = []
        for i, p in enumerate(players):
            pw = f"{where}.players[{i}]"
            if not isinstance(p, dict):
                raise MessageError(f"{pw}: expected an object with ID and resources, got {p!r}")
            _player_id(_opt_int(p, "ID", -1, pw), i, pw)
            resources.append(_opt_int(p, "resources", 0, pw))
        for i, u in enumerate(_req(pgs, "units", list, where)):
            uw = f"{where}.units[{i}]"
            if not isinstance(u, dict):
                raise MessageError(f"{uw}: expected a unit object, got {u!r}")
            units.append(
                UnitSpec(
                    _req(u, "type", str, uw),
                    _req(u, "ID", int, uw),
                    _req(u, "player", int, uw),
                    _req(u, "x", int, uw),
                    _req(u, "y", int, uw),
                    _opt_int(u, "resources", 0, uw),
                    _opt_int(u, "hitpoints", 1, uw),
                )
            )
        for i, a in enumerate(_req(o, "actions", list, part)):
            aw = f"{part}: actions[{i}]"
            if not isinstance(a, dict):
                raise MessageError(f"{aw}: expected an object with ID, time and action, got {a!r}")
            act = _json_action(a.get("action"), utt, f"{aw}.action")
            actions.append(PendingRecord(_req(a, "ID", int, aw), _opt_int(a, "time", 0, aw), act))
    else:
        root = _xml_root(text, part, "rts.GameState")
        time = _xml_int(root, "time", part)
        pgs = root.find("rts.PhysicalGameState")
        if pgs is None:
            raise MessageError(f"{part}: missing element <rts.PhysicalGameState>")
        where = f"{part}: <rts.PhysicalGameState>"
        if pgs.get("width") is not None or pgs.find("terrain") is not None:
            width, height = _xml_int(pgs, "width", where), _xml_int(pgs, "height", where)
            _check_size(width, height, where)
            t = pgs.find("terrain")
            if t is None:
                raise MessageError(f"{where}: missing element <terrain>")
            terrain = _terrain_bytes(t.text or "", width, height, f"{where} <terrain>")
        resources = []
        for i, p in enumerate(_xml_child(pgs, "players", where)):
            pw = f"{where} player #{i}"
            _player_id(_xml_int(p, "ID", pw), i, pw)
            resources.append(_xml_int(p, "resources", pw))
        for i, u in enumerate(_xml_child(pgs, "units", where)):
            uw = f"{where} unit #{i}"
            units.append(
                UnitSpec(
                    _xml_attr(u, "type", uw),
                    _xml_int(u, "ID", uw),
                    _xml_int(u, "player", uw),
                    _xml_int(u, "x", uw),
                    _xml_int(u, "y", uw),
                    _xml_int(u, "resources", uw),
                    _xml_int(u, "hitpoints", uw),
                )
            )
        for i, a in enumerate(_xml_child(root, "actions", part)):
            aw = f"{part}: unitAction #{i}"
            act = _xml_action(a.find("UnitAction"), utt, aw)
            actions.append(PendingRecord(_xml_int(a, "ID", aw), _xml_int(a, "time", aw), act))
    if not resources:
        raise MessageError(f"{part}: the state has no players")
    if utt is not None:
        for i, u in enumerate(units):
            if u.type not in utt:
                known = ", ".join(t.name for t in utt.types)
                raise MessageError(f"{part}: unit #{i} (ID {u.id}): type must be one of {known}, got {u.type!r}")
    return StateMessage(time, width, height, terrain, tuple(resources), tuple(units), tuple(actions))


def _check_size(width: int, height: int, where: str) -> None:
    if width <= 0 or height <= 0:
        raise MessageError(f"{where}: width and height must be positive, got {width}x{height}")


def _player_id(pid: int, i: int, where: str) -> None:
    if pid != i:
        raise MessageError(f"{where}: ID must be {i} (players in order 0, 1, ...), got {pid}")


# --------------------------------------------------------------- the mirror
class GameMirror:
    """One game rebuilt from the state messages a client sends, cycle after cycle.

    :meth:`update` applies a message to the mirror's state in place (the
    :class:`GameState` object and its views stay the same for the whole game)
    and says whether a new game began: the first message, a clock that went
    back, or another board. The state's generator is seeded from ``seed``.
    """

    def __init__(self, utt: UnitTypeTable, conflict_policy: str | int = CANCEL_BOTH, seed: int = 0):
        self.utt = utt
        self.conflict_policy = conflict_policy_id(conflict_policy)
        self.seed = seed
        self.gs: GameState | None = None
        self._views: dict[tuple[int, int], View] = {}

    def view(self, player: int, seed: int = 0) -> View:
        """The (full) view of the mirrored state for ``player``; the same object all game long."""
        if self.gs is None:
            raise RuntimeError("no state yet: call update() first")
        if not (0 <= player < len(self.gs.res)):
            raise MessageError(f"player must be one of 0..{len(self.gs.res) - 1}, got {player}")
        v = self._views.get((player, seed))
        if v is None:
            v = self._views[(player, seed)] = View(self.gs, player, False, seed)
        return v

    def update(self, msg: StateMessage) -> bool:
        """Make the mirrored state the message's; True when this message starts a new game."""
        old = self.gs
        part = "state message"
        if msg.width is None:
            if old is None:
                raise MessageError(
                    f"{part}: pgs has no width, height and terrain, and no earlier state gave them "
                    "(send the first state with its constants)"
                )
            width, height, terrain = old.width, old.height, old.terrain
        else:
            width, height, terrain = msg.width, msg.height, msg.terrain
        new_game = (
            old is None
            or msg.time < old.time
            or (width, height, terrain) != (old.width, old.height, old.terrain)
            or len(msg.resources) != len(old.res)
        )
        _check_state(msg, self.utt, width, height, part)  # before anything changes: a bad message changes nothing
        known = {} if new_game else old._by_id
        units: list[Unit] = []
        for r in msg.units:
            t = self.utt[r.type]
            u = known.get(r.id)
            if u is not None and u._type is t and u._player == r.player:
                _write_unit(u, _x=r.x, _y=r.y, _hp=r.hitpoints, _res=r.resources)
            else:
                u = Unit(r.id, t, r.player, r.x, r.y, r.hitpoints, r.resources)
            units.append(u)
        next_id = max((u._id for u in units), default=-1) + 1
        if not new_game:
            next_id = max(next_id, old.next_id)
        fresh = GameState(
            width,
            height,
            terrain,
            list(msg.resources),
            units,
            self.utt,
            self.conflict_policy,
            self.seed if new_game else None,
            next_id,
            old.name if old is not None and not new_game else "",
        )
        fresh.time = msg.time
        for seq, rec in enumerate(msg.actions):
            _restore(fresh, rec, seq)
        fresh._seq = len(msg.actions)
        if new_game:
            self.gs = fresh
            self._views.clear()
            return True
        alive = {id(u) for u in units}
        for u in old.units:
            if id(u) not in alive:
                _write_unit(u, _alive=False)
        # the state object stays; its board and pending actions become the fresh ones, its generator,
        # statistics and event list stay its own
        keep = ("rng", "_rng", "_rng_shared", "stats", "events", "_cancel_counter")
        vars(old).update({k: v for k, v in vars(fresh).items() if k not in keep})
        for v in self._views.values():
            View.__init__(v, old, v.player, v.partial, v.seed)  # the same view, its caches emptied
        return False


def _check_state(msg: StateMessage, utt: UnitTypeTable, width: int, height: int, part: str) -> None:
    """Everything that makes a message's units and pending actions a state the engine can hold."""
    n_players = len(msg.resources)
    cells: dict[int, int] = {}
    by_id: dict[int, UnitSpec] = {}
    for i, r in enumerate(msg.units):
        where = f"{part}: unit #{i} (ID {r.id})"
        if r.type not in utt:
            raise MessageError(f"{where}: type must be one of {', '.join(t.name for t in utt.types)}")
        if not (0 <= r.x < width and 0 <= r.y < height):
            raise MessageError(f"{where}: position ({r.x},{r.y}) is off the {width}x{height} map")
        if not (r.player == -1 or 0 <= r.player < n_players):
            raise MessageError(f"{where}: player must be -1 or a player ID 0..{n_players - 1}, got {r.player}")
        c = r.x + r.y * width
        if c in cells:
            raise MessageError(f"{where}: cell ({r.x},{r.y}) already holds unit ID {cells[c]}")
        if r.id in by_id:
            raise MessageError(f"{where}: unit IDs must be unique")
        cells[c] = r.id
        by_id[r.id] = r
    pending: set[int] = set()
    for i, rec in enumerate(msg.actions):
        where = f"{part}: actions[{i}] (unit ID {rec.unit_id})"
        u = by_id.get(rec.unit_id)
        if u is None:
            raise MessageError(f"{where}: no unit with that ID in the state's units")
        if rec.unit_id in pending:
            raise MessageError(f"{where}: the unit has two pending actions")
        if u.player < 0:
            raise MessageError(f"{where}: a {u.type} (player -1) has no actions")
        pending.add(rec.unit_id)
        if rec.time > msg.time:
            raise MessageError(f"{where}: issued at time {rec.time}, after the state's time {msg.time}")
        action = rec.action
        if MOVE <= action.type <= PRODUCE:
            d = action.parameter
            if not (0 <= d < 4 and 0 <= u.x + DX[d] < width and 0 <= u.y + DY[d] < height):
                raise MessageError(f"{where}: {action} points off the map from ({u.x},{u.y})")
        if action.type == PRODUCE and action.unit_type not in utt:
            raise MessageError(f"{where}: {action} names a unit type that is not in the table")


def _write_unit(u: Unit, **slots: object) -> None:
    """Set a unit's storage slots (``_x``, ``_alive``, ...), which units refuse to have set the ordinary way."""
    for name, value in slots.items():
        object.__setattr__(u, name, value)


def _restore(gs: GameState, rec: PendingRecord, seq: int) -> None:
    """Put a (checked) pending action back into a state: its assignment, reservations and finishing cycle."""
    u = gs.unit(rec.unit_id)
    action = rec.action
    a = Assignment(u, action, rec.time, seq)
    t = action.type
    if t == MOVE or t == PRODUCE:  # the target cell is reserved, and a produce's cost
        d = action.parameter
        a.cell = u.x + DX[d] + (u.y + DY[d]) * gs.width
        gs._reserved[a.cell] = a
        cost = gs.utt[action.unit_type].cost if t == PRODUCE else 0
        if cost:
            a.cost = cost
            gs._producing[u._player][seq] = a
    gs.pending[u._id] = a
    if u._player >= 0:
        gs._busy[u._player] += 1
    gs._schedule(a, max(rec.time + gs.duration(u, action), gs.time + 1))


# ----------------------------------------------------------- reading helpers
def _json_value(text: str, part: str) -> Any:
    try:
        return json.loads(text)
    except (json.JSONDecodeError, RecursionError) as e:
        raise MessageError(f"{part}: not JSON ({e}): {text[:60]!r}") from None


def _json_object(text: str, part: str) -> dict:
    o = _json_value(text, part)
    if not isinstance(o, dict):
        raise MessageError(f"{part}: expected a JSON object, got {text[:60]!r}")
    return o


_TYPE_WORDS = {int: "an integer", str: "a string", bool: "true or false", list: "an array", dict: "an object"}


def _check(v: Any, kind: type, key: str, where: str) -> Any:
    ok = isinstance(v, kind) and (kind is bool or not isinstance(v, bool))
    if not ok:
        raise MessageError(f"{where}: field {key!r} must be {_TYPE_WORDS[kind]}, got {v!r}")
    return v


def _req(o: dict, key: str, kind: type, where: str) -> Any:
    if key not in o:
        raise MessageError(f"{where}: missing field {key!r}")
    return _check(o[key], kind, key, where)


def _opt_int(o: dict, key: str, default: int, where: str) -> int:
    return _check(o[key], int, key, where) if key in o else default


def _opt_str(o: dict, key: str, where: str) -> str | None:
    return _check(o[key], str, key, where) if key in o else None


def _str_list(o: dict, key: str, where: str) -> list[str]:
    items = _req(o, key, list, where)
    for v in items:
        _check(v, str, key, where)
    return items


def _xml_root(text: str, part: str, tag: str) -> ET.Element:
    try:
        root = ET.fromstring(text)
    except ET.ParseError as e:
        raise MessageError(f"{part}: not XML ({e}): {text[:60]!r}") from None
    if root.tag != tag:
        raise MessageError(f"{part}: expected a <{tag}> element, got <{root.tag}>")
    return root


def _xml_child(e: ET.Element, tag: str, where: str) -> ET.Element:
    c = e.find(tag)
    if c is None:
        raise MessageError(f"{where}: missing element <{tag}>")
    return c


def _xml_attr(e: ET.Element, key: str, where: str) -> str:
    v = e.get(key)
    if v is None:
        raise MessageError(f"{where}: missing attribute {key!r}")
    return v


def _xml_int(e: ET.Element, key: str, where: str) -> int:
    v = _xml_attr(e, key, where)
    try:
        return int(v.strip())
    except ValueError:
        raise MessageError(f"{where}: attribute {key!r} must be an integer, got {v!r}") from None


def _xml_bool(e: ET.Element, key: str, where: str) -> bool:
    v = _xml_attr(e, key, where).strip().lower()
    if v not in ("true", "false"):
        raise MessageError(f"{where}: attribute {key!r} must be true or false, got {v!r}")
    return v == "true"
