"""The rules of microRTS: unit types, actions, the game state, maps, traces and rendering.

This package imports neither torch nor pettingzoo.
"""

from beclone.engine.actions import (
    ATTACK,
    DOWN,
    HARVEST,
    LEFT,
    MOVE,
    NONE,
    PRODUCE,
    RETURN,
    RIGHT,
    UP,
    UnitAction,
    attack,
    harvest,
    move,
    parse_action,
    produce,
    return_,
    wait,
)
from beclone.engine.game import GameState, IssueReport, PlayerStats, conflict_policy_id
from beclone.engine.maps import GameMap, MapError, list_maps, load_map, parse_map, save_map
from beclone.engine.state import Unit
from beclone.engine.units import UnitType, UnitTypeTable, unit_type_table
from beclone.engine.view import View

__all__ = [
    "ATTACK",
    "DOWN",
    "HARVEST",
    "LEFT",
    "MOVE",
    "NONE",
    "PRODUCE",
    "RETURN",
    "RIGHT",
    "UP",
    "GameMap",
    "GameState",
    "IssueReport",
    "MapError",
    "PlayerStats",
    "Unit",
    "UnitAction",
    "UnitType",
    "UnitTypeTable",
    "View",
    "attack",
    "conflict_policy_id",
    "harvest",
    "list_maps",
    "load_map",
    "move",
    "parse_action",
    "parse_map",
    "produce",
    "return_",
    "save_map",
    "unit_type_table",
    "wait",
]
