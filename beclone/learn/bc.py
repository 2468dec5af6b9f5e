"""Behaviour cloning: the actor-critic's policy network trained as a classifier on demonstrations.

The loss of a sample is the cross-entropy summed over the action components
(``-sum_i log pi(a_i | s)``, the paper's equation 1), with the sample's recorded
mask applied to the logits (``mask_logits``, on by default; off trains the raw
logits, which is what an unmasked A2C run samples from). Adam, mini-batches, a
validation split made of whole held-out games (so no game is in both), and per
epoch: training loss, validation loss, per-component and whole-action accuracy.
Training stops early when the validation loss has not improved for ``patience``
epochs; the best weights are kept. The value network is left as initialised.

**Inverse dynamics** (behavioural cloning from observation, Torabi et al. 2018):
with ``inverse_dynamics``, an :class:`~beclone.learn.model.InverseDynamics` model
is first trained on ``idm_data`` (a labelled dataset recorded with next
observations) to predict the action from ``(state, state when it finished)``;
it then labels the demonstrations of ``data``, which need only observations,
next observations and masks (a ``state_only`` dataset, or a labelled one whose
labels are ignored and only used to report how many were recovered), and BC
trains on those inferred labels.

Run folder (see :mod:`beclone.learn.common`): ``config.json``, ``run.json``,
``metrics.csv`` (one row per epoch, ``phase`` ``idm`` or ``bc``),
``checkpoints/last.pt`` (resumable), ``final.pt`` (best weights).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import torch

from beclone.learn.checkpoint import load_model, read_checkpoint, save_checkpoint
from beclone.learn.common import ConfigError, MetricsLog, start_run, torch_threads, write_json
from beclone.learn.demos import Dataset, DatasetError, load_dataset
from beclone.learn.model import ActorCritic, InverseDynamics, MaskedCategorical, NetConfig, build_network


@dataclass(frozen=True)
class BCConfig:
    """Behaviour cloning settings (``beclone bc --help`` shows the same fields)."""

    #: Dataset folder (from ``beclone demos``).
    data: str = "runs/demos"
    #: Run folder to write.
    out: str = "runs/bc"
    epochs: int = 30
    batch_size: int = 256
    lr: float = 1e-3
    #: Fraction of the games held out for validation.
    val_fraction: float = 0.1
    #: Stop after this many epochs without a better validation loss.
    patience: int = 5
    seed: int = 0
    #: Network: ``mlp`` (the paper's) or ``conv``; hidden widths.
    encoder: str = "mlp"
    hidden: tuple[int, ...] = (256, 256)
    #: Apply the recorded masks to the logits in the loss.
    mask_logits: bool = True
    #: Start from this checkpoint's weights instead of a fresh network.
    init: str = ""
    #: Infer the labels with an inverse-dynamics model instead of using the recorded ones.
    inverse_dynamics: bool = False
    #: Labelled dataset (with next observations) that trains the inverse-dynamics model.
    idm_data: str = ""
    idm_epochs: int = 30
    #: Continue from ``out/checkpoints/last.pt`` when it exists.
    resume: bool = True
    threads: int = 1
    progress: bool = False


def _split(ds: Dataset, frac: float, seed: int) -> tuple[np.ndarray, np.ndarray]:
    n = len(ds)
    rng = np.random.default_rng(seed)
    games = np.unique(ds.game)
    if len(games) >= 2 and frac > 0:
        n_val = max(1, int(math.ceil(frac * len(games))))
        n_val = min(n_val, len(games) - 1)
        val_games = rng.permutation(games)[:n_val]
        val = np.isin(ds.game, val_games)
    else:
        val = np.zeros(n, bool)
        if frac > 0 and n >= 2:
            val[rng.permutation(n)[: max(1, int(frac * n))]] = True
    return np.flatnonzero(~val), np.flatnonzero(val)


def _evaluate(forward, nvec, tensors, idx: np.ndarray, mask_logits: bool, batch: int) -> dict[str, float]:
    """Mean loss and accuracies of ``forward`` on the rows ``idx``."""
    if len(idx) == 0:
        return {}
    n_comp = len(nvec)
    loss_sum, correct, exact = 0.0, np.zeros(n_comp), 0
    with torch.no_grad():
        for s in range(0, len(idx), batch):
            b = torch.as_tensor(idx[s : s + batch])
            logits = forward(tensors, b)
            dist = MaskedCategorical(logits, nvec, tensors["masks"][b] if mask_logits else None)
            acts = tensors["actions"][b]
            loss_sum += float(-dist.component_log_probs(acts).sum(dim=1).sum())
            hit = dist.mode() == acts
            correct += hit.sum(dim=0).numpy()
            exact += int(hit.all(dim=1).sum())
    n = len(idx)
    out = {"loss": loss_sum / n, "acc": exact / n}
    for i in range(n_comp):
        out[f"acc_{i}"] = float(correct[i] / n)
    return out


def _fit(
    module: torch.nn.Module,
    forward,
    tensors: dict[str, torch.Tensor],
    train_idx: np.ndarray,
    val_idx: np.ndarray,
    cfg: BCConfig,
    epochs: int,
    phase: str,
    log: MetricsLog,
    names: list[str],
    on_epoch=None,
    start_epoch: int = 0,
    optimizer: torch.optim.Optimizer | None = None,
    best: tuple[float, dict] | None = None,
) -> dict[str, Any]:
    """Mini-batch Adam with early stopping on the validation loss; returns the best epoch's figures."""
    nvec = module.nvec
    opt = optimizer or torch.optim.Adam(module.parameters(), lr=cfg.lr)
    gen = torch.Generator().manual_seed(cfg.seed + 7919 * (phase == "idm"))
    best_loss, best_state = best if best is not None else (math.inf, None)
    best_row: dict[str, Any] = {}
    stale = 0
    bar = None
    if cfg.progress:
        from tqdm import tqdm

        bar = tqdm(total=epochs, initial=start_epoch, desc=phase, unit="epoch")
    train_t = torch.as_tensor(train_idx)
    for epoch in range(start_epoch, epochs):
        t0 = time.perf_counter()
        module.train()
        perm = train_t[torch.randperm(len(train_t), generator=gen)]
        total, seen = 0.0, 0
        for s in range(0, len(perm), cfg.batch_size):
            b = perm[s : s + cfg.batch_size]
            logits = forward(tensors, b)
            dist = MaskedCategorical(logits, nvec, tensors["masks"][b] if cfg.mask_logits else None)
            loss = -dist.component_log_probs(tensors["actions"][b]).sum(dim=1).mean()
            opt.zero_grad()
            loss.backward()
            opt.step()
            total += loss.item() * len(b)
            seen += len(b)
        module.eval()
        tr = _evaluate(forward, nvec, tensors, train_idx, cfg.mask_logits, 4096)
        va = _evaluate(forward, nvec, tensors, val_idx, cfg.mask_logits, 4096) or tr
        row = {"phase": phase, "epoch": epoch + 1, "train_loss": total / max(seen, 1), "val_loss": va["loss"]}
        row["val_acc"] = va["acc"]
        for i, name in enumerate(names):
            row[f"val_acc_{name}"] = va[f"acc_{i}"]
        row["train_acc"] = tr["acc"]
        row["seconds"] = time.perf_counter() - t0
        log.log(row, step_key="epoch")
        improved = va["loss"] < best_loss - 1e-6
        if improved:
            best_loss = va["loss"]
            best_state = {k: v.detach().clone() for k, v in module.state_dict().items()}
            best_row = dict(row)
            stale = 0
        else:
            stale += 1
        if on_epoch is not None:
            on_epoch(epoch + 1, opt, (best_loss, best_state))
        if bar is not None:
            bar.update(1)
            bar.set_postfix(val_loss=f"{va['loss']:.3f}", val_acc=f"{va['acc']:.3f}")
        if stale >= cfg.patience:
            break
    if bar is not None:
        bar.close()
    if best_state is not None:
        module.load_state_dict(best_state)
    return best_row


def _tensors(ds: Dataset, actions: np.ndarray | None) -> dict[str, torch.Tensor]:
    t = {"obs": torch.as_tensor(ds.obs), "masks": torch.as_tensor(ds.masks)}
    if actions is not None:
        t["actions"] = torch.as_tensor(actions, dtype=torch.int64)
    if ds.next_obs is not None:
        t["next_obs"] = torch.as_tensor(ds.next_obs)
    return t


def infer_actions(idm: InverseDynamics, ds: Dataset, batch: int = 4096) -> np.ndarray:
    """The inverse-dynamics model's labels (most likely allowed action) for a dataset with next_obs."""
    if ds.next_obs is None:
        raise DatasetError(
            f"dataset {ds.manifest.get('maps')}: inverse dynamics needs next observations (demos --next-obs)"
        )
    out = []
    with torch.no_grad():
        for s in range(0, len(ds), batch):
            o = torch.as_tensor(ds.obs[s : s + batch])
            n = torch.as_tensor(ds.next_obs[s : s + batch])
            m = torch.as_tensor(ds.masks[s : s + batch])
            out.append(MaskedCategorical(idm(o, n), idm.nvec, m).mode().numpy())
    return np.concatenate(out) if out else np.zeros((0, len(idm.nvec)), np.int64)


def train_inverse_dynamics(
    cfg: BCConfig, ds: Dataset, log: MetricsLog, names: list[str]
) -> tuple[InverseDynamics, dict]:
    """Fit an inverse-dynamics model on a labelled dataset with next observations."""
    if ds.actions is None or ds.next_obs is None:
        raise DatasetError(
            f"inverse dynamics: dataset {cfg.idm_data or cfg.data} needs actions and next observations "
            "(record it with demos --next-obs and without --state-only)"
        )
    rep = ds.manifest["representation"]
    net_cfg = NetConfig("mlp", tuple(cfg.hidden), tuple(rep["observation_shape"]), tuple(rep["action_nvec"]))
    torch.manual_seed(cfg.seed + 1)
    idm = InverseDynamics(net_cfg)
    tensors = _tensors(ds, ds.actions)
    train_idx, val_idx = _split(ds, cfg.val_fraction, cfg.seed)

    def forward(t, b):
        return idm(t["obs"][b], t["next_obs"][b])

    best = _fit(idm, forward, tensors, train_idx, val_idx, cfg, cfg.idm_epochs, "idm", log, names)
    idm.eval()
    return idm, best


def run(cfg: BCConfig) -> dict[str, Any]:
    """Train by behaviour cloning; returns a summary (also written to ``out/summary.json``)."""
    if cfg.epochs < 1 or cfg.batch_size < 1 or not (0 <= cfg.val_fraction < 1):
        raise ConfigError("bc: fields 'epochs' and 'batch_size' must be positive and 'val_fraction' in [0, 1)")
    torch_threads(cfg.threads)
    torch.manual_seed(cfg.seed)
    ds = load_dataset(cfg.data)
    if len(ds) == 0:
        raise DatasetError(f"dataset {cfg.data}: holds no samples; record more games or keep more action types")
    rep = ds.manifest["representation"]
    names = (
        ["x", "y", "action", "parameter"]
        if rep.get("name") == "global"
        else [str(i) for i in range(len(rep["action_nvec"]))]
    )
    if len(names) > 8:
        names = [str(i) for i in range(len(rep["action_nvec"]))]
    folder = start_run(cfg.out, cfg, [cfg.seed])
    last = folder / "checkpoints" / "last.pt"
    resume_state = read_checkpoint(last) if (cfg.resume and last.is_file()) else None
    log = MetricsLog(folder / "metrics.csv", resume=resume_state is not None)
    summary: dict[str, Any] = {"samples": len(ds), "data": cfg.data}
    labels = ds.actions
    if cfg.inverse_dynamics:
        idm_ds = load_dataset(cfg.idm_data, rep) if cfg.idm_data else ds
        idm, idm_best = train_inverse_dynamics(cfg, idm_ds, log, names)
        labels = infer_actions(idm, ds)
        summary["idm"] = {"best_epoch": idm_best, "trained_on": cfg.idm_data or cfg.data}
        if ds.actions is not None:
            hit = labels == ds.actions
            summary["idm"]["recovered_actions"] = float(hit.all(axis=1).mean())
            summary["idm"]["recovered_by_component"] = {n: float(hit[:, i].mean()) for i, n in enumerate(names)}
    if labels is None:
        raise DatasetError(f"dataset {cfg.data}: has no action labels; use --inverse-dynamics with --idm-data")
    if cfg.init:
        model, _ = load_model(cfg.init, rep)
    else:
        model = build_network(rep["observation_shape"], rep["action_nvec"], cfg.encoder, cfg.hidden)
    tensors = _tensors(ds, labels)
    train_idx, val_idx = _split(ds, cfg.val_fraction, cfg.seed)
    optimizer = torch.optim.Adam(model.parameters(), lr=cfg.lr)
    start_epoch, best = 0, None
    if resume_state is not None and resume_state["meta"].get("phase") == "bc":
        model.load_state_dict(resume_state["state_dict"])
        if "optimizer" in resume_state:
            optimizer.load_state_dict(resume_state["optimizer"])
        start_epoch = int(resume_state["meta"].get("epoch", 0))
        log.rows = [r for r in log.rows if r.get("phase") != "bc" or int(r.get("epoch", 0)) <= start_epoch]
        if resume_state["meta"].get("best_loss") is not None:
            best = (float(resume_state["meta"]["best_loss"]), None)

    def forward(t, b):
        return model.logits(t["obs"][b])

    def on_epoch(epoch: int, opt, best_now) -> None:
        meta = {"phase": "bc", "epoch": epoch, "best_loss": best_now[0] if math.isfinite(best_now[0]) else None}
        save_checkpoint(last, model, rep, optimizer=opt, meta=meta)

    best_row = _fit(
        model,
        forward,
        tensors,
        train_idx,
        val_idx,
        cfg,
        cfg.epochs,
        "bc",
        log,
        names,
        on_epoch,
        start_epoch,
        optimizer,
        best,
    )
    log.close()
    final = save_checkpoint(
        folder / "final.pt",
        model,
        rep,
        meta={"method": "bc", "data": cfg.data, "seed": cfg.seed, "mask_logits": cfg.mask_logits, "best": best_row},
    )
    summary.update({"best": best_row, "checkpoint": str(final), "train": len(train_idx), "val": len(val_idx)})
    write_json(Path(folder) / "summary.json", summary)
    return summary


def model_for(path: str) -> ActorCritic:
    """The network of a BC (or any) checkpoint."""
    return load_model(path)[0]
