"""What the pipeline phases share: run folders, saved configs, representations by name, seeding.

Every run writes one folder:

====================  ==========================================================
 file                  content
====================  ==========================================================
 ``config.json``       the resolved config (every field, defaults included)
 ``run.json``          the command line, code version (``beclone.__version__``
                       and ``git describe`` when available), seeds, start time
 ``metrics.csv``       one row per report (step or epoch), header from the first
 ``checkpoints/``      ``last.pt`` (for resuming) and periodic snapshots
 ``final.pt``          the trained network
 ``tb/``               TensorBoard events, when asked for and installed
====================  ==========================================================

JSON and CSV files are written atomically (temporary file, then ``os.replace``).
"""

from __future__ import annotations

import csv
import dataclasses
import io
import json
import os
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

from beclone.errors import BecloneError
from beclone.fsutil import write_atomic


class ConfigError(BecloneError, ValueError):
    """A config field with a value the phase cannot use."""


def atomic_write_text(path: str | os.PathLike, text: str) -> None:
    write_atomic(path, text)


def write_json(path: str | os.PathLike, obj: Any) -> None:
    atomic_write_text(path, json.dumps(obj, indent=2, sort_keys=True, default=_jsonable) + "\n")


def _jsonable(o: Any) -> Any:
    if dataclasses.is_dataclass(o):
        return dataclasses.asdict(o)
    if isinstance(o, (set, frozenset, tuple)):
        return list(o)
    if isinstance(o, Path):
        return str(o)
    if hasattr(o, "tolist"):
        return o.tolist()
    raise TypeError(f"not JSON serialisable: {type(o).__name__}")


def read_json(path: str | os.PathLike, what: str) -> Any:
    path = Path(path)
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise BecloneError(f"{what} {path}: no such file") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as e:
        raise BecloneError(f"{what} {path}: not valid JSON ({e})") from None


def code_version() -> str:
    """``beclone.__version__``, plus ``git describe`` of the checkout when there is one."""
    import beclone

    version = beclone.__version__
    root = Path(beclone.__file__).resolve().parent.parent
    try:
        out = subprocess.run(
            ["git", "-C", str(root), "describe", "--always", "--dirty", "--tags"],
            capture_output=True,
            text=True,
            timeout=5,
        )
        if out.returncode == 0 and out.stdout.strip():
            version += f"+git.{out.stdout.strip()}"
    except (OSError, subprocess.SubprocessError):
        pass
    return version


def config_dict(config: Any) -> dict[str, Any]:
    return json.loads(json.dumps(dataclasses.asdict(config), default=_jsonable))


def start_run(out: str | os.PathLike, config: Any, seeds: list[int] | tuple[int, ...]) -> Path:
    """Create (or reopen) a run folder and write its config.json and run.json."""
    folder = Path(out)
    (folder / "checkpoints").mkdir(parents=True, exist_ok=True)
    write_json(folder / "config.json", config_dict(config))
    write_json(
        folder / "run.json",
        {
            "command": [
                "beclone" if Path(sys.argv[0]).name == "__main__.py" else Path(sys.argv[0]).name,
                *sys.argv[1:],
            ],
            "code_version": code_version(),
            "seeds": list(seeds),
            "started": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
            "python": sys.version.split()[0],
        },
    )
    return folder


class MetricsLog:
    """Append-only metrics.csv (rewritten atomically at every row, so a kill never truncates it)."""

    def __init__(self, path: str | os.PathLike, resume: bool = False):
        self.path = Path(path)
        self.rows: list[dict[str, Any]] = []
        if resume and self.path.is_file():
            with open(self.path, newline="", encoding="utf-8") as f:
                self.rows = list(csv.DictReader(f))
        self._tb = None

    def enable_tensorboard(self, folder: str | os.PathLike) -> bool:
        try:
            from torch.utils.tensorboard import SummaryWriter
        except Exception:
            return False
        self._tb = SummaryWriter(str(folder))
        return True

    def truncate_after(self, key: str, value: float) -> None:
        """Drop rows logged after ``value`` of ``key`` (used when resuming from a checkpoint)."""
        self.rows = [r for r in self.rows if float(r.get(key, 0) or 0) <= value]

    def log(self, row: dict[str, Any], step_key: str = "step") -> None:
        self.rows.append(dict(row))
        fields: list[str] = []
        for r in self.rows:
            for k in r:
                if k not in fields:
                    fields.append(k)
        buf = io.StringIO()
        writer = csv.DictWriter(buf, fieldnames=fields, lineterminator="\n")
        writer.writeheader()
        for r in self.rows:
            writer.writerow({k: _cell(r.get(k, "")) for k in fields})
        atomic_write_text(self.path, buf.getvalue())
        if self._tb is not None:
            step = int(float(row.get(step_key, len(self.rows))))
            for k, v in row.items():
                if isinstance(v, (int, float)) and k != step_key:
                    self._tb.add_scalar(k, v, step)

    def close(self) -> None:
        if self._tb is not None:
            self._tb.close()
            self._tb = None


def _cell(v: Any) -> Any:
    if isinstance(v, float):
        return f"{v:.6g}"
    return "" if v is None else v


def make_representation(name: str, width: int, height: int, options: dict[str, Any] | None = None):
    """A representation object by name (``global`` or ``gridnet``) for a board size."""
    options = dict(options or {})
    import beclone.env as env

    factory = getattr(env, "representation", None)
    try:
        if factory is not None:
            return factory(name, width, height, **options)
        if name == "global":
            from beclone.env.global_repr import GlobalRepresentation

            return GlobalRepresentation(width, height, **options)
        if name == "gridnet":
            from beclone.env.gridnet import GridnetRepresentation

            return GridnetRepresentation(width, height, **options)
    except TypeError as e:
        raise ConfigError(f"representation {name!r}: bad options {options} ({e})") from None
    raise ConfigError(f"representation {name!r} is unknown; expected 'global' or 'gridnet'")


def torch_threads(n: int = 1) -> None:
    import torch

    torch.set_num_threads(max(1, int(n)))


# --------------------------------------------------------------- command line
def _parse_list(kind: type):
    def parse(text: str):
        items = [t.strip() for t in text.split(",") if t.strip()]
        try:
            if kind is bool:
                return tuple(_parse_bool(t) for t in items)
            return tuple(kind(t) for t in items)
        except ValueError:
            raise argparse_error(f"expected a comma-separated list of {kind.__name__}, got {text!r}") from None

    return parse


def _parse_bool(text: str) -> bool:
    t = text.lower()
    if t in ("1", "true", "yes", "on", "mask", "masked"):
        return True
    if t in ("0", "false", "no", "off", "nomask", "unmasked"):
        return False
    raise ValueError(text)


def argparse_error(message: str):
    import argparse

    return argparse.ArgumentTypeError(message)


def _parse_weights(text: str) -> dict[str, float]:
    out = {}
    for part in text.split(","):
        if not part.strip():
            continue
        name, sep, value = part.partition("=")
        if not sep:
            raise argparse_error(f"expected name=value pairs separated by commas, got {part!r}")
        try:
            out[name.strip()] = float(value)
        except ValueError:
            raise argparse_error(f"weight of {name.strip()!r} must be a number, got {value!r}") from None
    return out


def _parse_options(text: str) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for part in text.split(","):
        if not part.strip():
            continue
        name, sep, value = part.partition("=")
        if not sep:
            raise argparse_error(f"expected name=value pairs separated by commas, got {part!r}")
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
    """How a default list item reads in ``--help`` (booleans as off/on, as they are typed)."""
    return ("on" if v else "off") if isinstance(v, bool) else str(v)


def add_config_arguments(parser, cls, helps: dict[str, str], skip: tuple[str, ...] = ()) -> None:
    """One ``--field-name`` option per field of a config dataclass, typed from its default."""
    import argparse

    for f in dataclasses.fields(cls):
        if f.name in skip:
            continue
        default = f.default if f.default is not dataclasses.MISSING else f.default_factory()  # type: ignore[misc]
        flag = "--" + f.name.replace("_", "-")
        help_ = helps.get(f.name, "")
        shown = ",".join(map(_shown, default)) if isinstance(default, tuple) else default
        help_ = f"{help_} (default: {shown})" if help_ else f"(default: {shown})"
        if isinstance(default, bool):
            parser.add_argument(flag, dest=f.name, action=argparse.BooleanOptionalAction, default=None, help=help_)
        elif isinstance(default, tuple):
            kind = type(default[0]) if default else str
            parser.add_argument(flag, dest=f.name, type=_parse_list(kind), default=None, metavar="A,B", help=help_)
        elif isinstance(default, dict):
            parse = _parse_weights if "weight" in f.name else _parse_options
            parser.add_argument(flag, dest=f.name, type=parse, default=None, metavar="K=V,...", help=help_)
        else:
            parser.add_argument(flag, dest=f.name, type=type(default), default=None, help=help_)


def config_from_args(cls, args, **overrides):
    """The config dataclass from parsed options (unset options keep their defaults)."""
    values = {}
    for f in dataclasses.fields(cls):
        v = getattr(args, f.name, None)
        if v is not None:
            values[f.name] = v
    values.update(overrides)
    return cls(**values)
