"""What the pipeline phases share: run folders, saved configs, metrics logs, seeding.

Every run writes one folder:

====================  ==========================================================
 file                  content
====================  ==========================================================
 ``settings.json``     the stage, the settings that determine its output (the config
                       less :data:`NOT_SETTINGS`, plus the digests of the files it
                       reads) and their sha256: :func:`start_run` reuses a folder
                       only for the same settings (see :func:`check_folder`)
 ``config.json``       the resolved config (every field, defaults included) of what
                       is in the folder
 ``run.json``          the command line, code version (``beclone.__version__``
                       and ``git describe`` when available), seeds, start time;
                       ``reopened``: the later invocations that reused the folder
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
import hashlib
import io
import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

from beclone.errors import BecloneError
from beclone.fsutil import write_atomic


class RunFolderError(BecloneError, ValueError):
    """A run folder that holds the output of other settings, or that cannot be read."""


def write_json(path: str | os.PathLike, obj: Any) -> None:
    write_atomic(path, json.dumps(obj, indent=2, sort_keys=True, default=_jsonable) + "\n")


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
        raise RunFolderError(f"{what} {path}: no such file") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as e:
        raise RunFolderError(f"{what} {path}: not valid JSON ({e})") from None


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


#: Config fields that do not change what a stage writes (where it goes, how it is shown, how
#: many processes share the work); every other field is one of the stage's settings.
NOT_SETTINGS = frozenset(
    {
        "out",
        "progress",
        "threads",
        "tensorboard",
        "resume",
        "force",
        "workers",
        "env_workers",
        "backend",
        "ray_address",
    }
)
#: Fields that are settings only away from these values: added after runs were made with the
#: behaviour of the value, they leave those runs' settings (and so their folders) as they were.
SETTINGS_AT_DEFAULT_LEFT_OUT = {"type_balance": 0.0}
SETTINGS_FILE = "settings.json"


def settings_of(config: Any, inputs: dict[str, Any] | None = None) -> dict[str, Any]:
    """The settings that determine a stage's output: its config less :data:`NOT_SETTINGS`, plus
    the digests of the files it reads (``inputs``: a BC checkpoint, a dataset)."""
    d = config_dict(config) if dataclasses.is_dataclass(config) else dict(config)
    out = {
        k: v
        for k, v in d.items()
        if k not in NOT_SETTINGS and not (k in SETTINGS_AT_DEFAULT_LEFT_OUT and v == SETTINGS_AT_DEFAULT_LEFT_OUT[k])
    }
    for k, v in (inputs or {}).items():
        out[f"input:{k}"] = v
    return out


def settings_hash(settings: dict[str, Any]) -> str:
    text = json.dumps(settings, sort_keys=True, separators=(",", ":"), default=_jsonable)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def read_settings(folder: str | os.PathLike) -> dict[str, Any] | None:
    """The folder's settings record (``settings.json``), or None when it has none."""
    path = Path(folder) / SETTINGS_FILE
    if not path.is_file():
        return None
    try:
        rec = read_json(path, "settings record")
    except BecloneError as e:
        raise RunFolderError(
            f"{e}; the folder cannot be checked (delete {path} only if you know what made it)"
        ) from None
    if not isinstance(rec, dict) or not isinstance(rec.get("settings"), dict) or not isinstance(rec.get("stage"), str):
        raise RunFolderError(f"settings record {path}: expected an object with fields 'stage' and 'settings'")
    return rec


def _shown_value(v: Any) -> str:
    text = json.dumps(v, sort_keys=True, default=_jsonable)
    return text if len(text) <= 60 else text[:57] + "..."


def _flat(d: dict[str, Any], prefix: str = "") -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k, v in d.items():
        name = prefix + k.removeprefix("input:") + (" (file content)" if k.startswith("input:") else "")
        if isinstance(v, dict) and v and all(isinstance(x, str) for x in v) and not k.endswith(("weights", "options")):
            out.update(_flat(v, name + "."))
        else:
            out[name] = v
    return out


def differences(old: dict[str, Any], new: dict[str, Any]) -> list[str]:
    """``field: old there, new asked`` for every setting that differs (nested ones as ``a.b``)."""
    a, b = _flat(old), _flat(new)
    out = []
    for k in sorted(set(a) | set(b)):
        x, y = a.get(k, "(unset)"), b.get(k, "(unset)")
        if json.dumps(x, sort_keys=True, default=_jsonable) != json.dumps(y, sort_keys=True, default=_jsonable):
            out.append(f"{k} {_shown_value(x)} there, {_shown_value(y)} asked")
    return out


def check_folder(
    folder: str | os.PathLike,
    stage: str,
    settings: dict[str, Any],
    *,
    force: bool = False,
    outputs: tuple[str, ...] = (),
    remove: bool = True,
) -> str:
    """Whether a stage's folder can be used for ``settings``: ``"new"``, ``"same"`` or ``"redo"``.

    ``"same"``: the folder holds this stage's output (finished or not) of exactly these
    settings, so it is reused or resumed. A folder holding the output of other settings (or
    of a stage without a settings record) is refused with a :class:`RunFolderError` naming
    the settings that differ, unless ``force``: then the stage's ``outputs`` (paths relative
    to the folder) are removed (unless ``remove`` is off: the caller replaces them) and it is
    ``"redo"``ne. Nothing else in the folder is touched.
    """
    folder = Path(folder)
    rec = read_settings(folder)
    present = [o for o in outputs if (folder / o).exists()]
    if rec is None:
        if not present:
            return "new"
        why = f"holds {', '.join(present)} but no {SETTINGS_FILE}, so what made them is unknown"
    elif rec["stage"] != stage:
        why = f"holds a {rec['stage']!r} stage, not a {stage!r} one"
        present = present or ["(another stage)"]
    elif rec.get("sha256") == settings_hash(settings) and rec["settings"] == json.loads(
        json.dumps(settings, default=_jsonable)
    ):
        return "same"
    else:
        diff = differences(rec["settings"], settings)
        why = (
            "was made with other settings: "
            + "; ".join(diff[:4])
            + (f" (and {len(diff) - 4} more)" if len(diff) > 4 else "")
        )
    if not force:
        raise RunFolderError(
            f"{stage} folder {folder} {why}; pass --force to redo this stage there, or choose another --out"
        )
    if rec is not None and rec["stage"] != stage:
        raise RunFolderError(f"{stage} folder {folder} {why}; --force redoes a stage only in its own folder")
    for o in present if remove else ():
        p = folder / o
        if p.is_dir() and not p.is_symlink():
            shutil.rmtree(p)
        else:
            p.unlink()
    (folder / SETTINGS_FILE).unlink(missing_ok=True)
    return "redo"


def write_settings(folder: str | os.PathLike, stage: str, settings: dict[str, Any]) -> None:
    write_json(Path(folder) / SETTINGS_FILE, {"stage": stage, "sha256": settings_hash(settings), "settings": settings})


def start_run(
    out: str | os.PathLike,
    config: Any,
    seeds: list[int] | tuple[int, ...],
    *,
    stage: str,
    inputs: dict[str, Any] | None = None,
    outputs: tuple[str, ...] = (),
) -> tuple[Path, str]:
    """Create, reopen or (with the config's ``force``) redo a run folder; returns ``(folder, state)``.

    ``state`` is :func:`check_folder`'s. A new or redone folder gets ``settings.json``
    (the stage, the settings and their sha256), ``config.json`` (every field) and
    ``run.json``; a reopened one keeps them (they describe what is in it) and its
    ``run.json`` lists the later invocations.
    """
    folder = Path(out)
    settings = settings_of(config, inputs)
    state = check_folder(folder, stage, settings, force=bool(getattr(config, "force", False)), outputs=outputs)
    folder.mkdir(parents=True, exist_ok=True)
    invocation = {
        "command": [
            "beclone" if Path(sys.argv[0]).name == "__main__.py" else Path(sys.argv[0]).name,
            *sys.argv[1:],
        ],
        "code_version": code_version(),
        "started": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
        "python": sys.version.split()[0],
    }
    if state == "same" and (folder / "run.json").is_file():
        try:
            run = read_json(folder / "run.json", "run record")
        except BecloneError as e:
            raise RunFolderError(str(e)) from None
        if not isinstance(run, dict):
            raise RunFolderError(f"run record {folder / 'run.json'}: expected a JSON object")
        run.setdefault("reopened", []).append(invocation)
        write_json(folder / "run.json", run)
        return folder, state
    write_json(folder / "config.json", config_dict(config))
    write_json(folder / "run.json", invocation | {"seeds": list(seeds)})
    write_settings(folder, stage, settings)
    return folder, state


def read_metrics(path: str | os.PathLike) -> tuple[list[dict[str, str]], str | None]:
    """The rows of a metrics.csv, and a note when its last line was torn (cut: it is not returned).

    A last line without its newline or with fewer cells than the header is torn (the file
    was cut while being copied or written by something else); any other malformed line
    is a :class:`RunFolderError`.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as e:
        raise RunFolderError(f"metrics file {path}: cannot be read ({e})") from None
    lines = text.splitlines(keepends=True)
    if not lines:
        return [], None
    header = next(csv.reader([lines[0]]))
    torn = None
    last = lines[-1]
    if len(lines) > 1 and (not last.endswith("\n") or len(next(csv.reader([last]), [])) != len(header)):
        torn = f"its last line was torn ({len(last.rstrip())} characters: {last.rstrip()[:40]!r}); cut it"
        lines = lines[:-1]
    rows = []
    for n, row in enumerate(csv.reader(lines[1:]), start=2):
        if len(row) != len(header):
            raise RunFolderError(f"metrics file {path}: line {n} has {len(row)} cells, expected {len(header)}")
        rows.append(dict(zip(header, row)))
    return rows, torn


class MetricsLog:
    """Append-only metrics.csv (rewritten atomically at every row, so a kill never truncates it)."""

    def __init__(self, path: str | os.PathLike, resume: bool = False):
        self.path = Path(path)
        self.rows: list[dict[str, Any]] = []
        if resume and self.path.is_file():
            self.rows, torn = read_metrics(self.path)
            if torn:
                print(f"{self.path}: {torn}", file=sys.stderr)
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
        write_atomic(self.path, buf.getvalue())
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


def torch_threads(n: int = 1) -> None:
    import torch

    torch.set_num_threads(max(1, int(n)))
