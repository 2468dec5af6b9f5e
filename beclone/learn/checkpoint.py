"""Checkpoints: the weights plus the description of the network and of the representation.

A checkpoint is one ``torch.save`` file of plain containers and tensors, so it loads
with ``torch.load(weights_only=True)`` (no pickled classes):

==================  ==========================================================
 key                 content
==================  ==========================================================
 ``format``          ``"beclone-checkpoint"``
 ``format_version``  ``1``
 ``net``             :meth:`NetConfig.to_dict` (encoder, hidden, shapes)
 ``representation``  the representation's ``describe()`` (name, version, options)
 ``state_dict``      the :class:`ActorCritic` weights
 ``optimizer``       optional optimizer state (to resume training)
 ``meta``            JSON-able extras: method, step, seed, map, masking...
==================  ==========================================================

Writes are atomic (a temporary file in the same folder, then ``os.replace``). A
file that is not a checkpoint, is truncated, or whose weights do not fit its
network description is refused with a :class:`CheckpointError`.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import torch

from beclone.errors import BecloneError
from beclone.fsutil import atomic_file
from beclone.learn.model import ActorCritic, NetConfig

FORMAT = "beclone-checkpoint"
FORMAT_VERSION = 1


class CheckpointError(BecloneError, ValueError):
    """A checkpoint that is missing, corrupt, or does not match what it is used for."""


def save_checkpoint(
    path: str | os.PathLike,
    model: ActorCritic,
    representation: dict[str, Any],
    *,
    optimizer: torch.optim.Optimizer | None = None,
    meta: dict[str, Any] | None = None,
) -> Path:
    """Write ``model`` (and optionally its optimizer) atomically to ``path``."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    payload = {
        "format": FORMAT,
        "format_version": FORMAT_VERSION,
        "net": model.config.to_dict(),
        "representation": dict(representation),
        "state_dict": {k: v.detach().cpu().clone() for k, v in model.state_dict().items()},
        "meta": dict(meta or {}),
    }
    if optimizer is not None:
        payload["optimizer"] = optimizer.state_dict()
    with atomic_file(path) as f:
        torch.save(payload, f)
    return path


def read_checkpoint(path: str | os.PathLike) -> dict[str, Any]:
    """The checked contents of a checkpoint file (see the module table)."""
    path = Path(path)
    if not path.is_file():
        raise CheckpointError(f"checkpoint {path}: no such file")
    try:
        payload = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as e:
        raise CheckpointError(f"checkpoint {path}: {_why_unreadable(e)}") from None
    if not isinstance(payload, dict) or payload.get("format") != FORMAT:
        raise CheckpointError(
            f"checkpoint {path}: field 'format' should be {FORMAT!r}; this is not a BeClone checkpoint"
        )
    if payload.get("format_version") != FORMAT_VERSION:
        raise CheckpointError(
            f"checkpoint {path}: field 'format_version' is {payload.get('format_version')!r}, expected {FORMAT_VERSION}"
        )
    for key, kind in (("net", dict), ("representation", dict), ("state_dict", dict), ("meta", dict)):
        if not isinstance(payload.get(key), kind):
            raise CheckpointError(f"checkpoint {path}: field {key!r} is missing or not a {kind.__name__}")
    return payload


def _why_unreadable(e: Exception) -> str:
    """Why torch could not load a file, in our words (torch's advice to load untrusted pickles is not passed on)."""
    import pickle
    import re

    text = str(e)
    found = re.search(r"GLOBAL ([\w.]+)", text)
    if found:
        return (
            f"holds Python objects that a BeClone checkpoint never contains (a {found.group(1)}); "
            "this is not a BeClone checkpoint"
        )
    if isinstance(e, pickle.UnpicklingError) or "weights_only" in text or "Weights only" in text:
        return "cannot be read as a checkpoint (not a torch file); this is not a BeClone checkpoint"
    if "zip archive" in text or "central directory" in text or isinstance(e, EOFError):
        return "is truncated or damaged (not a complete torch file)"
    first = text.strip().splitlines()[0] if text.strip() else ""
    return f"cannot be read as a checkpoint ({type(e).__name__}{': ' + first[:200] if first else ''})"


def load_model(
    path: str | os.PathLike, expect_representation: dict[str, Any] | None = None
) -> tuple[ActorCritic, dict[str, Any]]:
    """Rebuild the network of a checkpoint; returns ``(model, payload)``.

    With ``expect_representation``, the checkpoint's representation must have
    the same name, version and shapes, or a :class:`CheckpointError` says which
    field differs.
    """
    payload = read_checkpoint(path)
    try:
        cfg = NetConfig.from_dict(payload["net"])
        model = ActorCritic(cfg)
    except (KeyError, TypeError, ValueError) as e:
        raise CheckpointError(f"checkpoint {path}: field 'net' is not a valid network description ({e})") from None
    try:
        model.load_state_dict(payload["state_dict"])
    except RuntimeError as e:
        first = str(e).strip().splitlines()[0] if str(e).strip() else type(e).__name__
        raise CheckpointError(
            f"checkpoint {path}: field 'state_dict' does not fit its network description ({first})"
        ) from None
    if expect_representation is not None:
        check_representation(payload["representation"], expect_representation, f"checkpoint {path}")
    return model, payload


def check_representation(found: dict[str, Any], expected: dict[str, Any], where: str) -> None:
    """Raise CheckpointError unless two representation descriptions agree on what matters."""
    for key in ("name", "version", "observation_shape", "action_nvec"):
        a, b = found.get(key), expected.get(key)
        if key in ("observation_shape", "action_nvec"):
            a = list(a) if a is not None else None
            b = list(b) if b is not None else None
        if a != b:
            raise CheckpointError(f"{where}: representation field {key!r} is {a!r}, expected {b!r}")
