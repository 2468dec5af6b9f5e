"""Config files and options, one way for every command: dataclasses, TOML, validation, ``--help``.

A phase's settings are a frozen dataclass whose fields carry their documentation
as ``#:`` comments right above them (the way Sphinx reads attribute docs):

    @dataclass(frozen=True)
    class A2CConfig:
        #: Adam learning rate.
        lr: float = 7e-4

From such a class this module builds:

* the command-line options (:func:`add_config_arguments`): one ``--field-name``
  per field, typed from its default, its help the field's own doc, so ``--help``
  and the code never disagree (as CleanRL's ``Args`` dataclass with tyro);
  :func:`config_from_args` turns the parsed options back into the dataclass;
* a checked config from a TOML table (:func:`load_toml`, :func:`from_table`;
  ``--config FILE`` on the command line, :func:`add_config_file_argument`):
  unknown fields and values of the wrong kind are refused with one
  :class:`ConfigError` naming the file, the field and what was expected;
* a checked list of maps, each a path or a ``{ path, max_cycles }`` table
  (:func:`parse_map_list`, :class:`MapEntry`), as league plans and tournament
  files write them.

:class:`ConfigError` is the one error class for bad settings, whatever reads them.
"""

from __future__ import annotations

import ast
import dataclasses
import inspect
import os
import textwrap
import tomllib
import typing
from collections.abc import Callable
from dataclasses import dataclass
from functools import cache
from pathlib import Path
from typing import Any, Literal

from beclone.errors import BecloneError


class ConfigError(BecloneError, ValueError):
    """A setting (an option, a config file's field) with a value that cannot be used."""


# ------------------------------------------------------------------ field docs
@cache
def field_docs(cls: type) -> dict[str, str]:
    """``{field: doc}`` from the ``#:`` comment lines right above each field of a dataclass."""
    docs: dict[str, str] = {}
    for klass in reversed(cls.__mro__):
        if not dataclasses.is_dataclass(klass):
            continue
        try:
            source = textwrap.dedent(inspect.getsource(klass))
        except (OSError, TypeError):
            continue
        lines = source.splitlines()
        tree = ast.parse(source)
        body = tree.body[0].body if tree.body and isinstance(tree.body[0], ast.ClassDef) else []
        for node in body:
            if isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
                comment: list[str] = []
                i = node.lineno - 2
                while i >= 0 and lines[i].strip().startswith("#:"):
                    comment.insert(0, lines[i].strip()[2:].strip())
                    i -= 1
                if comment:
                    docs[node.target.id] = " ".join(comment)
    return docs


def _plain(doc: str) -> str:
    """A field doc as option help: reST literals unquoted, ``%`` escaped for argparse."""
    return doc.replace("``", "'").replace("%", "%%")


# ---------------------------------------------------------------- command line
def _parse_bool(text: str) -> bool:
    t = text.lower()
    if t in ("1", "true", "yes", "on", "mask", "masked"):
        return True
    if t in ("0", "false", "no", "off", "nomask", "unmasked"):
        return False
    raise ValueError(text)


def _arg_error(message: str):
    import argparse

    return argparse.ArgumentTypeError(message)


def _item_type(hint: Any) -> type:
    """The element type of a ``tuple[X, ...]`` field (``str`` when it is not int, float or bool)."""
    args = typing.get_args(hint) if typing.get_origin(hint) is tuple else ()
    return args[0] if args and args[0] in (int, float, bool) else str


def split_list(text: str) -> list[str]:
    """The items of a comma-separated list, stripped, empty ones left out. Commas inside brackets (and inside
    quotes within brackets) do not split, so a policy spec with several arguments is one item:
    ``"Idle, CompetitionExpert(alarm=1, hold=True)"`` gives ``["Idle", "CompetitionExpert(alarm=1, hold=True)"]``.
    """
    items, depth, quote, start = [], 0, "", 0
    for i, c in enumerate(text):
        if quote:
            if c == quote:
                quote = ""
        elif c in "'\"" and depth > 0:
            quote = c
        elif c in "([{":
            depth += 1
        elif c in ")]}":
            depth = max(depth - 1, 0)
        elif c == "," and depth == 0:
            items.append(text[start:i])
            start = i + 1
    items.append(text[start:])
    return [t.strip() for t in items if t.strip()]


def _parse_list(kind: type):
    def parse(text: str):
        items = split_list(text)
        try:
            if kind is bool:
                return tuple(_parse_bool(t) for t in items)
            return tuple(kind(t) for t in items)
        except ValueError:
            raise _arg_error(f"expected a comma-separated list of {kind.__name__}, got {text!r}") from None

    return parse


def _parse_weights(text: str) -> dict[str, float]:
    out = {}
    for part in text.split(","):
        if not part.strip():
            continue
        name, sep, value = part.partition("=")
        if not sep:
            raise _arg_error(f"expected name=value pairs separated by commas, got {part!r}")
        try:
            out[name.strip()] = float(value)
        except ValueError:
            raise _arg_error(f"weight of {name.strip()!r} must be a number, got {value!r}") from None
    return out


def _parse_options(text: str) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for part in text.split(","):
        if not part.strip():
            continue
        name, sep, value = part.partition("=")
        if not sep:
            raise _arg_error(f"expected name=value pairs separated by commas, got {part!r}")
        v = value.strip()
        try:
            out[name.strip()] = _parse_bool(v)
        except ValueError:
            try:
                out[name.strip()] = int(v)
            except ValueError:
                out[name.strip()] = v
    return out


def _shown(v: Any) -> str:
    """How a default reads in ``--help`` (booleans as off/on, as they are typed)."""
    return ("on" if v else "off") if isinstance(v, bool) else str(v)


def default_of(f: dataclasses.Field) -> Any:
    return f.default if f.default is not dataclasses.MISSING else f.default_factory()  # type: ignore[misc]


def add_config_arguments(
    parser,
    cls: type,
    skip: tuple[str, ...] = (),
    *,
    prefix: str = "",
    dest_prefix: str = "",
    helps: dict[str, str] | None = None,
    defaults: Any = None,
) -> None:
    """One ``--PREFIXfield-name`` option per field of a config dataclass, typed from its default.

    The help is the field's ``#:`` doc (``helps`` may add to or replace one); the
    default shown is the field's, or ``defaults``' (an instance) when given. Options
    not given parse as None, so :func:`config_from_args` keeps the defaults.
    Nested dataclass fields are skipped (the caller adds them with a prefix).
    """
    import argparse

    docs = field_docs(cls)
    try:
        hints = typing.get_type_hints(cls)
    except (NameError, TypeError):
        hints = {}
    for f in dataclasses.fields(cls):
        if f.name in skip:
            continue
        default = getattr(defaults, f.name) if defaults is not None else default_of(f)
        if dataclasses.is_dataclass(default):
            continue
        flag = "--" + prefix + f.name.replace("_", "-")
        help_ = _plain((helps or {}).get(f.name) or docs.get(f.name, ""))
        shown = ",".join(map(_shown, default)) if isinstance(default, tuple) else _shown(default)
        shown = shown or "none"
        help_ = f"{help_} (default: {shown})" if help_ else f"(default: {shown})"
        dest = dest_prefix + f.name
        if isinstance(default, bool):
            parser.add_argument(flag, dest=dest, action=argparse.BooleanOptionalAction, default=None, help=help_)
        elif isinstance(default, tuple):
            kind = type(default[0]) if default else _item_type(hints.get(f.name))
            parser.add_argument(flag, dest=dest, type=_parse_list(kind), default=None, metavar="A,B", help=help_)
        elif isinstance(default, dict):
            parse = _parse_weights if "weight" in f.name else _parse_options
            parser.add_argument(flag, dest=dest, type=parse, default=None, metavar="K=V,...", help=help_)
        else:
            parser.add_argument(flag, dest=dest, type=type(default), default=None, help=help_)


def explicit_args(cls: type, args, dest_prefix: str = "") -> dict[str, Any]:
    """The fields of ``cls`` given on the command line (options left out are absent)."""
    out = {}
    for f in dataclasses.fields(cls):
        v = getattr(args, dest_prefix + f.name, None)
        if v is not None:
            out[f.name] = v
    return out


def add_config_file_argument(parser) -> None:
    """``--config FILE``: a TOML file of the config's fields (the options given win over it)."""
    parser.add_argument(
        "--config",
        metavar="FILE",
        default=None,
        help="TOML file of settings, one 'field = value' per line (options given on the command line win)",
    )


def config_from_args(cls: type, args, **overrides: Any):
    """The config dataclass from parsed options (unset options keep the ``--config`` file's
    values, or the defaults)."""
    path = getattr(args, "config", None)
    base = from_table(cls, load_toml(path), str(path)) if path else cls()
    values = explicit_args(cls, args)
    values.update(overrides)
    try:
        return dataclasses.replace(base, **values)
    except (TypeError, ValueError) as e:
        raise ConfigError(f"{cls.__name__}: {e}") from None


# ---------------------------------------------------------------- TOML files
def load_toml(path: str | os.PathLike, what: str = "config") -> dict[str, Any]:
    """A TOML file as a table; a missing, unreadable or malformed file is one :class:`ConfigError`."""
    path = Path(path)
    try:
        raw = path.read_bytes()
    except FileNotFoundError:
        raise ConfigError(f"{path}: no such {what} file (expected a TOML file)") from None
    except IsADirectoryError:
        raise ConfigError(f"{path}: is a folder, expected a {what} file (TOML)") from None
    except OSError as e:
        raise ConfigError(f"{path}: cannot be read ({e.strerror or e})") from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        raise ConfigError(f"{path}: not a UTF-8 text file (expected TOML)") from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise ConfigError(f"{path}: not valid TOML: {e}") from None


def _kind_name(t: Any) -> str:
    origin = typing.get_origin(t)
    if origin in (tuple, list):
        args = [a for a in typing.get_args(t) if a is not Ellipsis]
        return f"a list of {_kind_name(args[0]) if args else 'values'}"
    if origin is dict:
        return "a table"
    if t is bool:
        return "true or false"
    if t is int:
        return "an integer"
    if t is float:
        return "a number"
    if t is str:
        return "a string"
    if typing.get_origin(t) is typing.Union:
        return " or ".join(_kind_name(a) for a in typing.get_args(t))
    return getattr(t, "__name__", str(t))


def _fits(value: Any, t: Any) -> bool:
    origin = typing.get_origin(t)
    if t is Any:
        return True
    if origin is typing.Union or (origin is not None and str(origin) == "<class 'types.UnionType'>"):
        return any(_fits(value, a) for a in typing.get_args(t))
    if origin in (tuple, list):
        args = [a for a in typing.get_args(t) if a is not Ellipsis]
        return isinstance(value, (list, tuple)) and all(_fits(v, args[0]) for v in value) if args else True
    if origin is dict:
        return isinstance(value, dict)
    if t is bool:
        return isinstance(value, bool)
    if t is int:
        return isinstance(value, int) and not isinstance(value, bool)
    if t is float:
        return isinstance(value, (int, float)) and not isinstance(value, bool)
    if t is str:
        return isinstance(value, str)
    if t is type(None):
        return value is None
    return True


def from_table(cls: type, table: dict[str, Any], where: str):
    """A config dataclass from a TOML table, each field checked against its type.

    ``where`` names the file (and table) in errors: ``"plan.toml [league]: field
    'games' is 'ten', expected an integer"``.
    """
    if not isinstance(table, dict):
        raise ConfigError(f"{where}: expected a table of settings, got {type(table).__name__}")
    hints = typing.get_type_hints(cls)
    known = {f.name: f for f in dataclasses.fields(cls)}
    unknown = sorted(set(table) - set(known))
    if unknown:
        raise ConfigError(f"{where}: field {unknown[0]!r} is unknown; expected one of {', '.join(sorted(known))}")
    values = {}
    for name, value in table.items():
        t = hints.get(name, Any)
        if dataclasses.is_dataclass(t):
            values[name] = from_table(t, value, f"{where} [{name}]")
            continue
        if not _fits(value, t):
            raise ConfigError(f"{where}: field {name!r} is {value!r}, expected {_kind_name(t)}")
        if typing.get_origin(t) is tuple:
            value = tuple(value)
        elif t is float and isinstance(value, int):
            value = float(value)
        values[name] = value
    try:
        return cls(**values)
    except (TypeError, ValueError) as e:
        raise ConfigError(f"{where}: {e}") from None


# ---------------------------------------------------------------- map lists
@dataclass(frozen=True)
class MapEntry:
    """One map of a list of maps and its cycle limit (``0``: none of its own)."""

    path: str
    max_cycles: int

    @property
    def label(self) -> str:
        """The short name shown in reports (the file name without ``.xml``)."""
        name = self.path.replace("\\", "/").rsplit("/", 1)[-1]
        return name[:-4] if name.endswith(".xml") else name


#: What :func:`parse_map_list` can find wrong, each handed to the file's own reporter with
#: the field below the list (``""``, ``"[2]"``, ``"[2].path"``, ...) and the value at fault:
#: ``"list"`` (not a list, or empty where a map is needed), ``"entry"`` (neither a path nor a
#: table), ``"key"`` (a table key other than path and max_cycles; the value is the key),
#: ``"path"`` (no path, or an empty one), ``"cycles"`` (max_cycles not a positive integer),
#: ``"twice"`` (a map listed twice; the value is its path).
MapProblem = Literal["list", "entry", "key", "path", "cycles", "twice"]


def parse_map_list(
    value: Any,
    fail: Callable[[MapProblem, str, Any], Exception],
    *,
    default_cycles: int = 0,
    base: Path | None = None,
    one_table: bool = False,
    allow_empty: bool = False,
    repeats: Literal["entry", "list"] = "list",
) -> tuple[MapEntry, ...]:
    """A list of maps, each a path or a ``{ path = "...", max_cycles = N }`` table.

    A single path stands for a list of one (with ``one_table``, a single table too).
    Paths are stripped; with ``base``, a relative path that names a file in ``base``
    becomes that file's path. A map without its own ``max_cycles`` gets
    ``default_cycles``. A map listed twice (after ``base``) is refused: with
    ``repeats="entry"`` at its second entry, as soon as it is read; with ``"list"``
    once every entry is read, naming the first repeated path in sorted order.

    Each problem is ``raise fail(problem, field, value)`` (:data:`MapProblem`): the
    file words its own errors and chooses their class.
    """
    if isinstance(value, str) or (one_table and isinstance(value, dict)):
        value = [value]
    if not isinstance(value, list) or not (value or allow_empty):
        raise fail("list", "", value)
    out: list[MapEntry] = []
    seen: set[str] = set()
    for i, item in enumerate(value):
        at = f"[{i}]"
        if isinstance(item, str):
            item = {"path": item}
        if not isinstance(item, dict):
            raise fail("entry", at, item)
        unknown = sorted(set(item) - {"path", "max_cycles"})
        if unknown:
            raise fail("key", f"{at}.{unknown[0]}", unknown[0])
        path = item.get("path")
        if not isinstance(path, str) or not path.strip():
            raise fail("path", f"{at}.path", path)
        path = path.strip()
        if base is not None and not Path(path).is_absolute() and (base / path).is_file():
            path = str(base / path)
        cycles = item.get("max_cycles", default_cycles)
        if "max_cycles" in item and (isinstance(cycles, bool) or not isinstance(cycles, int) or cycles < 1):
            raise fail("cycles", f"{at}.max_cycles", cycles)
        if repeats == "entry" and path in seen:
            raise fail("twice", f"{at}.path", path)
        seen.add(path)
        out.append(MapEntry(path, cycles))
    if len(seen) < len(out):
        paths = [m.path for m in out]
        raise fail("twice", "", min(p for p in seen if paths.count(p) > 1))
    return tuple(out)
