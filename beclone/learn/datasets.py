"""The demonstration dataset format: shards, a manifest, and the checks that loading makes.

A dataset is a folder::

    manifest.json        see MANIFEST below
    shard-00000.npz      obs (N, h, w, planes) uint8, actions (N, n_components) int16 (absent in
                         a state-only dataset), masks (N, sum(nvec)) bool, [next_obs (N, h, w, planes)
                         uint8], game (N,) int32, time (N,) int32, unit (N,) int32
    ...

Manifest fields: ``format`` ("beclone-demos"), ``format_version``, ``representation``
(its ``describe()``), ``maps``, ``experts``, ``games_per_expert``, ``seeds``
(first and count), ``max_cycles``, ``keep_types``, ``units``, ``has_actions``,
``has_next_obs``, ``samples``, ``samples_by_action_type``, ``skipped`` (counts by
reason), ``shards`` (file, samples, sha256), ``expert_scores`` (with a ``driver``:
the driver's games), ``opponents``, ``seats``, ``driver``.

**Several board sizes.** Demonstrations recorded on maps of several sizes are kept
apart by size: the folder holds one dataset (as above) per size in a subfolder named
``WxH`` (``9x8`` is 9 wide, 8 high), and its own ``manifest.json`` lists them in
``boards`` (board, folder, maps, samples, representation, shards), sums the counts,
and has no shards of its own. :func:`load_datasets` returns one :class:`Dataset` per
size; :func:`load_dataset` loads one size and refuses such a folder. Keeping sizes
apart (rather than padding boards to the largest) lets every sample be seen on its
own board, as the fully convolutional (``fcn``) network that plays several sizes reads it.

The folder is written under a temporary name next to the target and renamed at the
end, so an interrupted run leaves nothing that looks like a dataset. Loading checks
every shard's checksum and sample count, and the representation, against the manifest.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from beclone.env.gridnet import CELL_MASK, CELL_TYPE_NAMES
from beclone.errors import BecloneError
from beclone.fsutil import file_sha256
from beclone.learn.common import read_json

FORMAT = "beclone-demos"
FORMAT_VERSION = 1


class DatasetError(BecloneError, ValueError):
    """A dataset folder that is missing, damaged, or recorded for another representation."""


class ShardWriter:
    """Collects samples and writes them as compressed ``.npz`` shards of ``size`` samples, checksummed."""

    def __init__(self, folder: Path, size: int, has_actions: bool, has_next: bool):
        self.folder, self.size = folder, size
        self.has_actions, self.has_next = has_actions, has_next
        self.buf: dict[str, list] = {k: [] for k in ("obs", "actions", "masks", "next_obs", "game", "time", "unit")}
        self.shards: list[dict[str, Any]] = []
        self.total = 0

    def add(self, sample: dict[str, Any]) -> None:
        for k, v in sample.items():
            self.buf[k].append(v)
        if len(self.buf["obs"]) >= self.size:
            self.flush()

    def flush(self) -> None:
        n = len(self.buf["obs"])
        if n == 0:
            return
        arrays = {
            "obs": np.stack(self.buf["obs"]).astype(np.uint8),
            "masks": np.stack(self.buf["masks"]).astype(bool),
            "game": np.asarray(self.buf["game"], dtype=np.int32),
            "time": np.asarray(self.buf["time"], dtype=np.int32),
            "unit": np.asarray(self.buf["unit"], dtype=np.int32),
        }
        if self.has_actions:
            arrays["actions"] = np.stack(self.buf["actions"]).astype(np.int16)
        if self.has_next:
            arrays["next_obs"] = np.stack(self.buf["next_obs"]).astype(np.uint8)
        name = f"shard-{len(self.shards):05d}.npz"
        path = self.folder / name
        np.savez_compressed(path, **arrays)
        self.shards.append({"file": name, "samples": n, "sha256": file_sha256(path)})
        self.total += n
        for v in self.buf.values():
            v.clear()


GRIDNET_TYPE_NAMES = CELL_TYPE_NAMES
#: GridNet cell components, in a cell's order (see beclone/env/gridnet.py).
GRIDNET_COMPONENTS = ("type", "move", "harvest", "return", "produce", "produce_type", "attack")


def action_type_names(rep) -> tuple[str, ...]:
    """The action type names of a representation (``rep.action_type_names``)."""
    return tuple(rep.action_type_names)


def representation_nvec(desc: dict[str, Any]) -> list[int]:
    """The action vector's ``nvec`` from a representation's ``describe()`` (GridNet: its cell layout per cell)."""
    if "action_nvec" in desc:
        return [int(n) for n in desc["action_nvec"]]
    if "cell_nvec" in desc and "n_cells" in desc:
        return [int(n) for n in desc["cell_nvec"]] * int(desc["n_cells"])
    raise DatasetError(f"representation {desc.get('name')!r}: description has neither 'action_nvec' nor 'cell_nvec'")


def gridnet_loss_weights(actions: np.ndarray, masks: np.ndarray, n_cells: int) -> np.ndarray:
    """``(N, n_cells * 7)`` float32: which components of GridNet samples the BC loss counts.

    A cell counts only where it holds an own idle unit (some entry of its mask is
    set); there the type always counts, plus the components the type reads: the
    direction of a move, harvest, return or produce, the unit type of a produce, the
    target of an attack. Everything else (empty cells, busy units, the unused
    components of a commanded cell) carries no label and weighs 0.
    """
    n = len(actions)
    acts = actions.reshape(n, n_cells, 7)
    live = masks.reshape(n, n_cells, CELL_MASK).any(axis=2)
    t = acts[:, :, 0]
    w = np.zeros((n, n_cells, 7), np.float32)
    w[:, :, 0] = live
    for k in (1, 2, 3, 4):
        w[:, :, k] = live & (t == k)
    w[:, :, 5] = live & (t == 4)
    w[:, :, 6] = live & (t == 5)
    return w.reshape(n, n_cells * 7)


def balance_loss_weights(weights: np.ndarray, actions: np.ndarray, n_cells: int, power: float) -> np.ndarray:
    """:func:`gridnet_loss_weights` with each labelled cell scaled by its action type's frequency ** -power.

    The frequencies are those of the labelled cells of ``actions`` (the cell's
    type, component 0); the scale applies to every component of the cell and is
    normalised so that its mean over the labelled cells is 1. ``power`` 0 leaves
    the weights as they are, 1 gives every action type the same total weight.
    """
    n = len(actions)
    w = weights.reshape(n, n_cells, 7).copy()
    types = actions.reshape(n, n_cells, 7)[:, :, 0].astype(np.int64)
    live = w[:, :, 0] > 0
    counts = np.bincount(types[live], minlength=len(CELL_TYPE_NAMES)).astype(np.float64)
    if power == 0 or counts.sum() == 0:
        return weights
    freq = counts / counts.sum()
    scale = np.where(counts > 0, np.maximum(freq, 1e-12) ** -float(power), 0.0)
    scale /= float((counts * scale).sum() / counts.sum())
    w *= scale.astype(np.float32)[types][:, :, None]
    return w.reshape(n, n_cells * 7)


@dataclass
class Dataset:
    """A loaded dataset: arrays concatenated over shards (obs as float32 one-hot)."""

    manifest: dict[str, Any]
    obs: np.ndarray
    masks: np.ndarray
    actions: np.ndarray | None
    next_obs: np.ndarray | None
    game: np.ndarray
    time: np.ndarray
    unit: np.ndarray

    def __len__(self) -> int:
        return len(self.obs)


def merge_datasets(first: Dataset, others: list[Dataset], names: list[str]) -> Dataset:
    """One dataset of several recorded for the same representation (DAgger's aggregation).

    Game numbers of each further dataset are shifted past the previous ones, so that
    validation splits still hold out whole games.
    """
    if not others:
        return first
    rep = first.manifest["representation"]
    parts = [first]
    for name, ds in zip(names, others):
        found = ds.manifest["representation"]
        for key in ("name", "version", "observation_shape", "action_nvec", "cell_nvec", "n_cells"):
            if found.get(key) != rep.get(key):
                raise DatasetError(
                    f"dataset {name}: recorded for representation {key}={found.get(key)!r}, "
                    f"but the first dataset has {rep.get(key)!r}"
                )
        if (ds.actions is None) != (first.actions is None):
            raise DatasetError(
                f"dataset {name}: {'has no' if ds.actions is None else 'has'} action labels, unlike the first"
            )
        parts.append(ds)
    offset, games = 0, []
    for ds in parts:
        games.append(ds.game + offset)
        offset += int(ds.game.max()) + 1 if len(ds.game) else 0

    def cat(attr: str):
        arrays = [getattr(ds, attr) for ds in parts]
        return None if any(a is None for a in arrays) else np.concatenate(arrays)

    manifest = dict(first.manifest)
    manifest["samples"] = sum(len(ds) for ds in parts)
    return Dataset(
        manifest=manifest,
        obs=cat("obs"),
        masks=cat("masks"),
        actions=cat("actions"),
        next_obs=cat("next_obs"),
        game=np.concatenate(games),
        time=cat("time"),
        unit=cat("unit"),
    )


def read_manifest(folder: str | os.PathLike) -> dict[str, Any]:
    folder = Path(folder)
    if not folder.is_dir():
        raise DatasetError(f"dataset {folder}: no such folder")
    try:
        manifest = read_json(folder / "manifest.json", "dataset manifest")
    except BecloneError as e:
        raise DatasetError(str(e)) from None
    if not isinstance(manifest, dict) or manifest.get("format") != FORMAT:
        raise DatasetError(f"dataset {folder}/manifest.json: field 'format' should be {FORMAT!r}")
    if manifest.get("format_version") != FORMAT_VERSION:
        raise DatasetError(
            f"dataset {folder}/manifest.json: field 'format_version' is {manifest.get('format_version')!r}, "
            f"expected {FORMAT_VERSION}"
        )
    for key in ("representation", "shards", "samples"):
        if key not in manifest:
            raise DatasetError(f"dataset {folder}/manifest.json: field {key!r} is missing")
    return manifest


def load_datasets(folder: str | os.PathLike) -> list[Dataset]:
    """The datasets of a folder, one per board size: a folder recorded on maps of one size gives one.

    A folder recorded on maps of several sizes (its manifest's ``boards``) holds one
    dataset per size in a subfolder; each is loaded and checked as :func:`load_dataset`
    does, against the representation the top manifest lists for it.
    """
    folder = Path(folder)
    manifest = read_manifest(folder)
    if "boards" not in manifest:
        return [load_dataset(folder)]
    out = []
    for i, b in enumerate(manifest["boards"]):
        if not isinstance(b, dict) or not all(k in b for k in ("board", "folder", "representation")):
            raise DatasetError(
                f"dataset {folder}/manifest.json: field 'boards[{i}]' needs board, folder, representation"
            )
        out.append(load_dataset(folder / b["folder"], b["representation"]))
    return out


def load_dataset(folder: str | os.PathLike, representation: dict[str, Any] | None = None) -> Dataset:
    """Load and check a dataset of one board size; with ``representation``, refuse one recorded for another."""
    folder = Path(folder)
    manifest = read_manifest(folder)
    if "boards" in manifest:
        sizes = ", ".join(str(b.get("board")) for b in manifest["boards"])
        raise DatasetError(
            f"dataset {folder}: holds one dataset per board size ({sizes}) in subfolders; "
            "load them with load_datasets, or name one subfolder"
        )
    if representation is not None:
        found = manifest["representation"]
        for key in ("name", "version", "observation_shape", "action_nvec"):
            if found.get(key) != representation.get(key):
                raise DatasetError(
                    f"dataset {folder}: recorded for representation {key}={found.get(key)!r}, "
                    f"but {representation.get(key)!r} is expected"
                )
    parts: dict[str, list[np.ndarray]] = {}
    total = 0
    for shard in manifest["shards"]:
        path = folder / shard["file"]
        if not path.is_file():
            raise DatasetError(f"dataset {folder}: shard {shard['file']} listed in manifest.json is missing")
        if file_sha256(path) != shard["sha256"]:
            raise DatasetError(f"dataset {folder}: shard {shard['file']} does not match its sha256 in manifest.json")
        try:
            with np.load(path) as z:
                arrays = {k: z[k] for k in z.files}
        except Exception as e:
            raise DatasetError(f"dataset {folder}: shard {shard['file']} cannot be read ({e})") from None
        n = len(arrays.get("obs", ()))
        if n != shard["samples"]:
            raise DatasetError(
                f"dataset {folder}: shard {shard['file']} holds {n} samples, manifest.json says {shard['samples']}"
            )
        total += n
        for k, v in arrays.items():
            parts.setdefault(k, []).append(v)
    if total != manifest["samples"]:
        raise DatasetError(
            f"dataset {folder}: shards hold {total} samples, manifest.json field 'samples' says {manifest['samples']}"
        )
    shape = tuple(manifest["representation"]["observation_shape"])
    nvec = representation_nvec(manifest["representation"])
    n_comp = len(nvec)
    mask_size = int(sum(nvec))

    def cat(k: str, dtype, empty_shape) -> np.ndarray | None:
        if k not in parts:
            return None
        return np.concatenate(parts[k]).astype(dtype) if parts[k] else np.zeros(empty_shape, dtype)

    obs = cat("obs", np.float32, (0, *shape))
    if obs is None:
        obs = np.zeros((0, *shape), np.float32)
    masks = cat("masks", bool, (0, mask_size))
    actions = cat("actions", np.int64, (0, n_comp))
    if actions is None and manifest.get("has_actions", True) and not manifest["shards"]:
        actions = np.zeros((0, n_comp), np.int64)
    return Dataset(
        manifest=manifest,
        obs=obs,
        masks=masks if masks is not None else np.ones((len(obs), mask_size), bool),
        actions=actions,
        next_obs=cat("next_obs", np.float32, (0, *shape)),
        game=cat("game", np.int64, (0,)) if "game" in parts else np.zeros(len(obs), np.int64),
        time=cat("time", np.int64, (0,)) if "time" in parts else np.zeros(len(obs), np.int64),
        unit=cat("unit", np.int64, (0,)) if "unit" in parts else np.zeros(len(obs), np.int64),
    )
