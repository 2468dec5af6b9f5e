"""microRTS XML maps: load, validate, save, and find by name.

The format is microRTS's ``rts.PhysicalGameState`` element::

    <rts.PhysicalGameState width="5" height="4">
      <terrain>00000001000000000000</terrain>         row-major, 0 free, 1 wall
      <players>                                       (or run-length: A = 0, B = 1,
        <rts.Player ID="0" resources="5"/>             each followed by an optional
        <rts.Player ID="1" resources="5"/>             repeat count: "A6B4A10")
      </players>
      <units>
        <rts.units.Unit type="Worker" ID="2" player="0" x="0" y="1"
                        resources="0" hitpoints="1"/>
      </units>
    </rts.PhysicalGameState>

Element names of players and units are ignored, only attributes count, as in
the reference loader. Units keep the file's order, which is the unit-list
order of the game. Any problem raises :class:`MapError` naming the file, the
element and the field.

Maps are found by file path, or by their path under the packaged ``maps/``
folder (``8x8/basesWorkers8x8.xml``), with or without a leading ``maps/``.
"""

from __future__ import annotations

import os
import re
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

from beclone.engine.state import Unit
from beclone.engine.units import TYPE_NAMES, UnitTypeTable, unit_type_table
from beclone.errors import BecloneError
from beclone.fsutil import write_atomic


class MapError(BecloneError, ValueError):
    """A map file that cannot be loaded; the message names file, element and field."""


@dataclass(frozen=True)
class UnitSpec:
    """One unit as written in a map file."""

    type: str
    id: int
    player: int
    x: int
    y: int
    resources: int
    hitpoints: int


@dataclass(frozen=True)
class GameMap:
    """A parsed map: terrain, players' starting money and units in file order."""

    name: str
    width: int
    height: int
    terrain: bytes
    resources: tuple[int, ...]
    units: tuple[UnitSpec, ...]
    path: str = ""

    def new_game(
        self,
        utt: int | UnitTypeTable = 2,
        conflict_policy: str | int = "cancel-both",
        seed: int | None = 0,
        busy_units: str = "replace",
    ):
        """A fresh :class:`~beclone.engine.game.GameState` at time 0 on this map (``busy_units``: see there)."""
        from beclone.engine.game import GameState

        table = utt if isinstance(utt, UnitTypeTable) else unit_type_table(utt)
        units = [Unit(s.id, table[s.type], s.player, s.x, s.y, s.hitpoints, s.resources) for s in self.units]
        return GameState(
            self.width,
            self.height,
            self.terrain,
            list(self.resources),
            units,
            table,
            conflict_policy,
            seed,
            name=self.name,
            busy_units=busy_units,
        )

    def to_xml(self, compress_terrain: bool = False) -> str:
        """The map in microRTS's XML layout."""
        if compress_terrain:
            terrain = _compress(self.terrain)
        else:
            terrain = "".join("1" if c else "0" for c in self.terrain)
        lines = [
            f'<rts.PhysicalGameState width="{self.width}" height="{self.height}">',
            f"  <terrain>{terrain}</terrain>",
            "  <players>",
        ]
        for i, r in enumerate(self.resources):
            lines.append(f'    <rts.Player ID="{i}" resources="{r}">\n    </rts.Player>')
        lines.append("  </players>")
        lines.append("  <units>")
        for u in self.units:
            lines.append(
                f'    <rts.units.Unit type="{u.type}" ID="{u.id}" player="{u.player}" x="{u.x}" '
                f'y="{u.y}" resources="{u.resources}" hitpoints="{u.hitpoints}" >\n    </rts.units.Unit>'
            )
        lines.append("  </units>")
        lines.append("</rts.PhysicalGameState>")
        return "\n".join(lines) + "\n"


def map_from_state(gs, name: str = "") -> GameMap:
    """The map a game state would be saved as (pending actions are not part of a map)."""
    units = tuple(UnitSpec(u.type.name, u.id, u.player, u.x, u.y, u.resources, u.hp) for u in gs.units)
    return GameMap(name or gs.name, gs.width, gs.height, gs.terrain, tuple(gs.res), units)


def save_map(m: GameMap, path: str | os.PathLike, compress_terrain: bool = False) -> None:
    """Write a map atomically."""
    write_atomic(path, m.to_xml(compress_terrain))


def _compress(terrain: bytes) -> str:
    out = []
    i = 0
    while i < len(terrain):
        j = i
        while j < len(terrain) and terrain[j] == terrain[i]:
            j += 1
        n = j - i
        out.append(("B" if terrain[i] else "A") + (str(n) if n > 1 else ""))
        i = j
    return "".join(out)


_RLE = re.compile(r"([AB])(\d*)")


def _terrain(text: str, size: int, where: str) -> bytes:
    text = "".join(text.split())
    if "A" in text or "B" in text:
        pos = 0
        out = bytearray()
        for m in _RLE.finditer(text):
            if m.start() != pos:
                raise MapError(f"{where}: <terrain> run-length text has an unexpected {text[pos]!r} at {pos}")
            out.extend([1 if m.group(1) == "B" else 0] * (int(m.group(2)) if m.group(2) else 1))
            pos = m.end()
        if pos != len(text):
            raise MapError(f"{where}: <terrain> run-length text has an unexpected {text[pos]!r} at {pos}")
    else:
        bad = set(text) - {"0", "1"}
        if bad:
            raise MapError(f"{where}: <terrain> must hold only 0 and 1 (or A/B run-length), found {sorted(bad)[0]!r}")
        out = bytearray(1 if c == "1" else 0 for c in text)
    if len(out) != size:
        raise MapError(f"{where}: <terrain> has {len(out)} cells, expected width*height = {size}")
    return bytes(out)


def _int_attr(el: ET.Element, field: str, where: str) -> int:
    raw = el.get(field)
    if raw is None:
        raise MapError(f"{where}: missing attribute {field!r}")
    try:
        return int(raw.strip())
    except ValueError:
        raise MapError(f"{where}: attribute {field!r} must be an integer, got {raw!r}") from None


_WS_EQ = re.compile(r"\s+=\s*|=\s+")


def parse_map(text: str, source: str = "<string>", name: str = "") -> GameMap:
    """Parse map XML text; ``source`` names the file in error messages."""
    try:
        root = ET.fromstring(_WS_EQ.sub("=", text))
    except ET.ParseError as e:
        raise MapError(f"{source}: not a microRTS XML map ({e})") from None
    width = _int_attr(root, "width", f"{source}: <{root.tag}>")
    height = _int_attr(root, "height", f"{source}: <{root.tag}>")
    if width <= 0 or height <= 0:
        raise MapError(f"{source}: <{root.tag}> width and height must be positive, got {width}x{height}")
    sections = {}
    for tag in ("terrain", "players", "units"):
        el = root.find(tag)
        if el is None:
            raise MapError(f"{source}: missing element <{tag}>")
        sections[tag] = el
    terrain = _terrain(sections["terrain"].text or "", width * height, source)
    resources = []
    for i, pel in enumerate(sections["players"]):
        where = f"{source}: player #{i} <{pel.tag}>"
        pid = _int_attr(pel, "ID", where)
        if pid != i:
            raise MapError(f"{where}: attribute 'ID' must be {i} (players in order 0, 1, ...), got {pid}")
        resources.append(_int_attr(pel, "resources", where))
    units: list[UnitSpec] = []
    seen_ids: dict[int, int] = {}
    cells: dict[tuple[int, int], int] = {}
    for i, uel in enumerate(sections["units"]):
        where = f"{source}: unit #{i} <{uel.tag}>"
        tname = uel.get("type")
        if tname is None:
            hint = (
                " (legacy element-named format, which microRTS cannot load either)"
                if uel.tag.rsplit(".", 1)[-1] in TYPE_NAMES
                else ""
            )
            raise MapError(f"{where}: missing attribute 'type'{hint}")
        tname = tname.strip()
        if tname not in TYPE_NAMES:
            raise MapError(f"{where}: attribute 'type' must be one of {', '.join(TYPE_NAMES)}, got {tname!r}")
        uid = _int_attr(uel, "ID", where)
        where = f"{source}: unit ID {uid} ({tname})"
        player = _int_attr(uel, "player", where)
        x = _int_attr(uel, "x", where)
        y = _int_attr(uel, "y", where)
        res = _int_attr(uel, "resources", where)
        hp = _int_attr(uel, "hitpoints", where)
        if uid in seen_ids:
            raise MapError(f"{where}: attribute 'ID' repeats the ID of unit #{seen_ids[uid]}")
        if not (0 <= x < width and 0 <= y < height):
            raise MapError(f"{where}: position ({x},{y}) is off the {width}x{height} map (attributes 'x', 'y')")
        if (x, y) in cells:
            raise MapError(f"{where}: cell ({x},{y}) already holds unit ID {cells[(x, y)]} (attributes 'x', 'y')")
        if tname == "Resource":
            if player != -1:
                raise MapError(f"{where}: attribute 'player' of a Resource must be -1, got {player}")
        elif not (0 <= player < len(resources)):
            raise MapError(f"{where}: attribute 'player' must be a player ID 0..{len(resources) - 1}, got {player}")
        seen_ids[uid] = i
        cells[(x, y)] = uid
        units.append(UnitSpec(tname, uid, player, x, y, res, hp))
    return GameMap(name or source, width, height, terrain, tuple(resources), tuple(units), source)


def maps_dir() -> Path:
    """The folder of the maps shipped with BeClone."""
    return _maps_dir()


@lru_cache(maxsize=1)
def _maps_dir() -> Path:
    here = Path(__file__).resolve().parents[1]
    installed = here / "maps"  # a wheel ships maps/ inside the beclone package
    if installed.is_dir():
        return installed
    return here.parent / "maps"  # a checkout (or an editable install) has it at the top


#: The BeClone paper's short names for its three harvest-benchmark maps.
PAPER_MAPS = {
    "4x4": "4x4/baseTwoWorkersMaxResources4x4.xml",
    "6x6": "6x6/baseTwoWorkersMaxResources6x6.xml",
    "8x8": "8x8/baseTwoWorkersMaxResources8x8.xml",
}


def map_path(name: str) -> str:
    """A paper map's short name (``4x4``) to its map name; other names pass through unchanged."""
    return PAPER_MAPS.get(name, name)


def resolve_map_path(name: str | os.PathLike) -> Path:
    """Find a map by file path or by its path under the shipped maps folder."""
    p = Path(name)
    if p.is_file():
        return p
    rel = str(name).replace("\\", "/")
    if rel.startswith("maps/"):
        rel = rel[len("maps/") :]
    cand = maps_dir() / rel
    if cand.is_file():
        return cand
    if not rel.endswith(".xml") and (maps_dir() / (rel + ".xml")).is_file():
        return maps_dir() / (rel + ".xml")
    raise MapError(
        f"{name}: no such map file, and no map of that name under {maps_dir()} "
        f"(try a path like 8x8/basesWorkers8x8.xml; `beclone maps` lists them)"
    )


def map_name(path: Path) -> str:
    try:
        return path.resolve().relative_to(maps_dir().resolve()).as_posix()
    except ValueError:
        return str(path)


def load_map(name: str | os.PathLike) -> GameMap:
    """Load a map by file path or shipped name; raises :class:`MapError` on bad input."""
    path = resolve_map_path(name)
    try:
        text = path.read_text()
    except (OSError, UnicodeDecodeError) as e:
        raise MapError(f"{path}: cannot read map file ({e})") from None
    return parse_map(text, str(path), map_name(path))


def list_maps() -> list[str]:
    """Names of the shipped maps."""
    root = maps_dir()
    return sorted(p.relative_to(root).as_posix() for p in root.rglob("*.xml"))
