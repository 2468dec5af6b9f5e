"""Expert demonstrations: games of scripted experts recorded in the learner's representation.

:func:`record` plays every expert against the opponent (player 0 vs player 1) on
every map for ``games`` games each (game ``i`` uses seed ``seed + i``), until game
over or ``max_cycles``, and keeps every command an expert gives to one of its idle
units as one sample ``(observation, action, mask)``, all three in the
representation the learner uses (``rep.observe``, ``rep.encode``, ``rep.flat_mask``).

**Several commands in one cycle.** The global representation commands one unit per
step. When an expert commands ``k`` units in the same cycle, the samples are made
as if the learner had given those commands one after the other: sample ``j`` is
taken on a copy of the state in which commands ``1..j-1`` are already issued (so
those units show their new action and are no longer selectable in the mask). The
real game then issues all ``k`` together, as the expert did.

Commands that the representation cannot express (``encode`` returns ``None``: a
produce or an attack without ``full_actions``) and commands the engine would refuse
(illegal for the unit, or for a unit that is busy) are not samples; the manifest
counts them. With ``restrict`` such commands, and those of a type not kept, are
not played either (see :class:`DemoConfig`). ``keep_types`` keeps only some action
types; ``units="harvesters"``
keeps only the units that harvested or returned at least once in their game (the
paper keeps the harvesting worker's moves, harvests and returns). With
``next_obs``, each sample also stores the observation at the cycle the command
finished (the unit idle again, or dead, or the end of the game), the label-free
pair the inverse-dynamics model learns from.

**GridNet** (``representation="gridnet"``, gym-microrts's per-cell layout, see
:mod:`beclone.env.gridnet`): a sample is one cycle in which the expert commanded
at least one of its idle units: the observation at the start of the cycle, the
full action vector (``h*w*7`` entries; a commanded unit's cell holds its command,
every other cell the type "none") and the flat mask. Units the expert leaves idle
that cycle are thereby labelled "none" (in GridNet a unit given "none" waits a
cycle and is asked again, as the expert's idle unit is). The BC loss counts only
the cells holding an own idle unit and, there, only the components the cell's
type reads (:func:`gridnet_loss_weights`). With ``skip_prob`` a withheld command
keeps its label (the expert's intent) but is not played; with ``restrict`` the
commands that get no label (not expressible, or outside the mask) are not played. ``keep_types``,
``units="harvesters"`` and ``next_obs`` are refused for GridNet.
``samples_by_action_type`` counts, for GridNet, the labelled cells by type (the
idle units left uncommanded under "none"); ``unit`` is -1.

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

The folder is written under a temporary name next to the target and renamed at the
end, so an interrupted run leaves nothing that looks like a dataset. Loading checks
every shard's checksum and sample count, and the representation, against the manifest.
"""

from __future__ import annotations

import hashlib
import os
import random
import shutil
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from beclone.engine.maps import load_map
from beclone.engine.view import View
from beclone.env.gridnet import CELL_MASK, CELL_NVEC
from beclone.errors import BecloneError
from beclone.learn.common import code_version, make_representation, read_json, write_json
from beclone.learn.evaluate import map_path

FORMAT = "beclone-demos"
FORMAT_VERSION = 1
UNIT_FILTERS = ("all", "harvesters")


class DatasetError(BecloneError, ValueError):
    """A dataset folder that is missing, damaged, or recorded for another representation."""


@dataclass(frozen=True)
class DemoConfig:
    """How to record demonstrations (``beclone demos --help`` shows the same fields)."""

    #: Folder of the dataset to write.
    out: str = "runs/demos"
    #: Maps (paper short names 4x4/6x6/8x8 or map files); all of one size.
    maps: tuple[str, ...] = ("4x4",)
    #: Expert policy specs, each plays ``games`` games per map, opponent and seat.
    experts: tuple[str, ...] = ("WorkerRush", "WorkerDefense")
    #: Opponent specs: each expert plays ``games`` games against each, from every seat of ``seats``.
    opponents: tuple[str, ...] = ("Idle",)
    #: The seats the expert plays from (0, 1 or both); samples are seen from the expert's seat.
    seats: tuple[int, ...] = (0,)
    #: DAgger (Ross et al. 2011): a policy spec (e.g. ``checkpoint:bc/final.pt``) that plays the
    #: expert's seat while the expert only labels the states it reaches. Empty: the expert plays.
    driver: str = ""
    #: In the first this many games of each expert, opponent, seat and map the driver plays its
    #: most likely action (the games a greedy evaluation plays); in the rest it samples.
    driver_greedy_games: int = 0
    #: Games per expert, opponent, seat and map.
    games: int = 100
    #: Cycle limit of a game.
    max_cycles: int = 2000
    #: Seed of game 0; game i uses seed + i.
    seed: int = 0
    #: Representation name and its options.
    representation: str = "global"
    repr_options: dict[str, Any] = field(default_factory=dict)
    #: Action types to keep (names from the representation, e.g. move, harvest, return); empty keeps all.
    keep_types: tuple[str, ...] = ()
    #: ``all`` units, or only ``harvesters`` (units that harvested or returned in their game).
    units: str = "all"
    #: Play only the commands that are kept (expressible and of a kept type): the expert then
    #: acts with the learner's own action set, so the recorded states are the ones the learner
    #: meets (its base, for instance, is idle, not busy with waits the learner never gives).
    restrict: bool = False
    #: Withhold each expert command with this probability (seeded per game): the unit stays idle
    #: and the expert commands it again later, so the data covers the out-of-step situations a
    #: one-command-per-cycle learner runs into (noise injection in the demonstrator, as DART).
    #: Requires an expert that decides from the current state each cycle. Implies ``restrict``.
    skip_prob: float = 0.0
    #: Also store the observation at which each command finished.
    next_obs: bool = False
    #: Leave the action labels out (a state-only dataset for the inverse-dynamics option).
    state_only: bool = False
    #: Samples per shard file.
    shard_size: int = 20000
    #: Replace an existing dataset folder.
    force: bool = False
    utt: int = 2
    conflicts: str = "cancel-both"


class _ShardWriter:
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
        self.shards.append({"file": name, "samples": n, "sha256": sha256(path)})
        self.total += n
        for v in self.buf.values():
            v.clear()


def sha256(path: str | os.PathLike) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


class _DemoGame:
    """What both recorders share of a game: the board, the views, the seats and the step."""

    def __init__(self, cfg: DemoConfig, gmap, expert, opponent, seed: int, me: int, driver):
        self.cfg, self.me, self.expert, self.opponent, self.driver = cfg, me, expert, opponent, driver
        self.gs = gs = gmap.new_game(cfg.utt, cfg.conflicts, seed)
        self.skip_rng = random.Random(seed * 7_919 + 13)
        self.views = (View(gs, 0, False, seed * 2 + 1), View(gs, 1, False, seed * 2 + 2))
        expert.reset(me, self.views[me])
        opponent.reset(1 - me, self.views[1 - me])
        if driver is not None:
            driver.reset(me, self.views[me])

    def decide(self) -> tuple[list, list]:
        """The expert's and the opponent's commands for this cycle."""
        me = self.me
        return self.expert.act(self.views[me]) or [], self.opponent.act(self.views[1 - me]) or []

    def usable(self, uid: int, action, seen, skipped: dict) -> bool:
        """Whether an expert command is for an own idle unit not yet commanded, and legal (else counted)."""
        gs = self.gs
        u = gs.unit(uid)
        if u is None or u.player != self.me or not gs.is_idle(u) or uid in seen:
            skipped["busy_or_foreign"] = skipped.get("busy_or_foreign", 0) + 1
            return False
        if not gs.is_legal(u, action):
            skipped["illegal"] = skipped.get("illegal", 0) + 1
            return False
        return True

    def step(self, played: list, a0: list, a1: list) -> bool:
        """Issue the seat's commands (the driver's, or the expert's ``played`` ones) and the opponent's; one cycle.

        Returns whether the game is over (ended, or at the cycle limit).
        """
        cfg, gs, me = self.cfg, self.gs, self.me
        if self.driver is not None:
            gs.issue(me, self.driver.act(self.views[me]) or [])
        else:
            gs.issue(me, played if (cfg.restrict or cfg.skip_prob > 0) else a0)
        gs.issue(1 - me, a1)
        over = gs.cycle()
        return over or gs.time >= cfg.max_cycles

    def score(self) -> dict[str, Any]:
        gs, me = self.gs, self.me
        st = gs.stats[me]
        return {"returned": st.returned, "harvested": st.harvested, "won": gs.winner() == me, "cycles": gs.time}


def _record_game(cfg: DemoConfig, rep, game: _DemoGame, game_index: int, counts: dict, skipped: dict):
    """Play ``game`` (the expert in seat ``game.me``); return its samples (before the harvester filter) and score."""
    gs, skip_rng, me = game.gs, game.skip_rng, game.me
    samples: list[dict[str, Any]] = []
    waiting: list[tuple[int, int]] = []  # (sample index, unit id) whose next_obs is still unknown
    gatherers: set[int] = set()
    keep = set(cfg.keep_types)
    names = rep.action_type_names
    while True:
        a0, a1 = game.decide()
        state = gs
        commands: list[tuple[int, Any]] = []
        accepted = []
        for uid, action in a0:
            if not game.usable(uid, action, accepted, skipped):
                continue
            if cfg.skip_prob > 0 and skip_rng.random() < cfg.skip_prob:
                skipped["withheld"] = skipped.get("withheld", 0) + 1
            elif cfg.restrict and not _kept(rep, gs, me, uid, action, keep, names):
                skipped["not_played"] = skipped.get("not_played", 0) + 1
            else:
                accepted.append(uid)
                commands.append((uid, action))
        for j, (uid, action) in enumerate(commands):
            if j > 0:
                # the j-th command of this cycle is seen with the earlier ones already issued
                if state is gs:
                    state = gs.clone()
                state.issue(me, [commands[j - 1]])
            vec = rep.encode(state, me, uid, action)
            if vec is None:
                skipped["not_expressible"] = skipped.get("not_expressible", 0) + 1
                continue
            tname = names[int(vec[2])]
            if tname in ("harvest", "return"):
                gatherers.add(uid)
            if keep and tname not in keep:
                skipped["type_filtered"] = skipped.get("type_filtered", 0) + 1
                continue
            mask = rep.flat_mask(state, me)
            if rep.name == "global" and int(vec[2]) == 0:
                # a wait ignores its direction: label it with the first direction the mask allows
                od = int(np.sum(np.asarray(rep.action_nvec).ravel()[:3]))
                allowed_dirs = np.flatnonzero(mask[od : od + int(np.asarray(rep.action_nvec).ravel()[3])])
                if len(allowed_dirs):
                    vec = vec.copy()
                    vec[3] = allowed_dirs[0]
            if not _allowed(mask, vec, rep.action_nvec):
                skipped["not_in_mask"] = skipped.get("not_in_mask", 0) + 1
                continue
            samples.append(
                {
                    "obs": rep.observe(state, me).copy(),
                    "actions": vec,
                    "masks": mask.copy(),
                    "game": game_index,
                    "time": gs.time,
                    "unit": uid,
                    "_type": tname,
                }
            )
            if cfg.next_obs:
                waiting.append((len(samples) - 1, uid))
        done = game.step(commands, a0, a1)
        if waiting:
            still = []
            obs_now = None
            for idx, uid in waiting:
                u = gs.unit(uid)
                if u is None or gs.is_idle(u):
                    if obs_now is None:
                        obs_now = rep.observe(gs, me).copy()
                    samples[idx]["next_obs"] = obs_now
                else:
                    still.append((idx, uid))
            waiting = still
        if done:
            break
    if waiting:
        final = rep.observe(gs, me).copy()
        for idx, _ in waiting:
            samples[idx]["next_obs"] = final
    if cfg.units == "harvesters":
        kept = [s for s in samples if s["unit"] in gatherers]
        skipped["not_a_harvester"] = skipped.get("not_a_harvester", 0) + len(samples) - len(kept)
        samples = kept
    for s in samples:
        counts[s["_type"]] = counts.get(s["_type"], 0) + 1
    return samples, game.score()


GRIDNET_TYPE_NAMES = ("none", "move", "harvest", "return", "produce", "attack")
#: GridNet cell components, in a cell's order (see beclone/env/gridnet.py).
GRIDNET_COMPONENTS = ("type", "move", "harvest", "return", "produce", "produce_type", "attack")


def action_type_names(rep) -> tuple[str, ...]:
    """The action type names of a representation (GridNet's cell types when it has none of its own)."""
    names = getattr(rep, "action_type_names", None)
    return tuple(names) if names is not None else GRIDNET_TYPE_NAMES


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


def _record_game_gridnet(cfg: DemoConfig, rep, game: _DemoGame, game_index: int, counts: dict, skipped: dict):
    """One game in GridNet: one sample per cycle in which the expert commanded a unit (see the module doc)."""
    gs, skip_rng, me = game.gs, game.skip_rng, game.me
    samples: list[dict[str, Any]] = []
    n_cells = rep.n_cells
    while True:
        a0, a1 = game.decide()
        mask = None
        vec = np.zeros(n_cells * 7, dtype=np.int64)
        labelled: list[int] = []
        played: list[tuple[int, Any]] = []
        seen: set[int] = set()
        for uid, action in a0:
            if not game.usable(uid, action, seen, skipped):
                continue
            seen.add(uid)
            one = rep.encode(gs, me, uid, action)
            withheld = cfg.skip_prob > 0 and skip_rng.random() < cfg.skip_prob
            if one is None:
                skipped["not_expressible"] = skipped.get("not_expressible", 0) + 1
                if not cfg.restrict and not withheld:
                    played.append((uid, action))
                continue
            cell = rep.unit_cells(gs, me, [gs.unit(uid)])[0]
            if mask is None:
                mask = rep.flat_mask(gs, me)
            part = one[cell * 7 : cell * 7 + 7]
            if not _cell_allowed(mask[cell * CELL_MASK : (cell + 1) * CELL_MASK], part):
                skipped["not_in_mask"] = skipped.get("not_in_mask", 0) + 1
                if not cfg.restrict and not withheld:
                    played.append((uid, action))
                continue
            vec[cell * 7 : cell * 7 + 7] = part
            labelled.append(int(part[0]))
            if withheld:
                # labelled with what the expert meant, but not played: the unit stays idle
                skipped["withheld"] = skipped.get("withheld", 0) + 1
            else:
                played.append((uid, action))
        if labelled:
            live = mask.reshape(n_cells, CELL_MASK).any(axis=1)
            for t in labelled:
                counts[GRIDNET_TYPE_NAMES[t]] = counts.get(GRIDNET_TYPE_NAMES[t], 0) + 1
            idle_unlabelled = int(live.sum()) - len(labelled)
            if idle_unlabelled > 0:
                counts["none"] = counts.get("none", 0) + idle_unlabelled
            samples.append(
                {
                    "obs": rep.observe(gs, me).copy(),
                    "actions": vec,
                    "masks": mask,
                    "game": game_index,
                    "time": gs.time,
                    "unit": -1,
                }
            )
        if game.step(played, a0, a1):
            break
    return samples, game.score()


# the components a GridNet cell's type reads, by type: none, move, harvest, return, produce, attack
_CELL_READS = ((0,), (0, 1), (0, 2), (0, 3), (0, 4, 5), (0, 6))
_CELL_OFFSETS = tuple(int(v) for v in np.cumsum((0, *CELL_NVEC[:-1])))


def _cell_allowed(cell_mask: np.ndarray, part: np.ndarray) -> bool:
    """Whether a GridNet cell's mask allows its command (only the components its type reads)."""
    return all(cell_mask[_CELL_OFFSETS[k] + int(part[k])] for k in _CELL_READS[int(part[0])])


def _kept(rep, gs, player: int, uid: int, action, keep: set[str], names) -> bool:
    vec = rep.encode(gs, player, uid, action)
    return vec is not None and (not keep or names[int(vec[2])] in keep)


def _allowed(mask: np.ndarray, vec: np.ndarray, nvec) -> bool:
    off = 0
    for i, n in enumerate(np.asarray(nvec).ravel()):
        if not mask[off + int(vec[i])]:
            return False
        off += int(n)
    return True


def record(cfg: DemoConfig, progress: bool = False) -> Path:
    """Record a dataset as ``cfg`` says and return its folder (see the module doc)."""
    from beclone.policy import make_policy

    if cfg.units not in UNIT_FILTERS:
        raise DatasetError(f"demos: field 'units' is {cfg.units!r}, expected one of {UNIT_FILTERS}")
    if cfg.games < 1 or not cfg.experts or not cfg.maps or not cfg.opponents:
        raise DatasetError("demos: fields 'games', 'experts', 'opponents' and 'maps' need at least one entry each")
    if not cfg.seats or any(s not in (0, 1) for s in cfg.seats) or len(set(cfg.seats)) != len(cfg.seats):
        raise DatasetError(f"demos: field 'seats' is {cfg.seats!r}, expected 0, 1 or 0,1")
    if cfg.driver_greedy_games < 0 or (cfg.driver_greedy_games and not cfg.driver):
        raise DatasetError(
            f"demos: field 'driver_greedy_games' is {cfg.driver_greedy_games}, expected 0 or more, and 0 without a driver"
        )
    out = Path(cfg.out)
    if out.exists() and not cfg.force:
        raise DatasetError(f"demos: output folder {out} already exists (pass --force to replace it)")
    gmaps = [load_map(map_path(m)) for m in cfg.maps]
    sizes = {(g.width, g.height) for g in gmaps}
    if len(sizes) != 1:
        raise DatasetError(f"demos: field 'maps' mixes board sizes {sorted(sizes)}; one dataset needs one size")
    (w, h) = sizes.pop()
    rep = make_representation(cfg.representation, w, h, cfg.repr_options)
    gridnet = rep.name == "gridnet"
    if gridnet:
        for name, bad in (
            ("keep_types", bool(cfg.keep_types)),
            ("units", cfg.units != "all"),
            ("next_obs", cfg.next_obs),
        ):
            if bad:
                raise DatasetError(
                    f"demos: field {name!r} is not supported with the gridnet representation (a sample is a whole "
                    "cycle of commands); leave it at its default"
                )
    elif not hasattr(rep, "action_type_names") or len(rep.action_nvec) != 4:
        raise DatasetError(f"demos: field 'representation' is {cfg.representation!r}; expected 'global' or 'gridnet'")
    names = action_type_names(rep)
    unknown = set(cfg.keep_types) - set(names)
    if unknown:
        raise DatasetError(
            f"demos: field 'keep_types' names {sorted(unknown)}; the {cfg.representation} representation has "
            f"{list(names)}"
        )
    record_game = _record_game_gridnet if gridnet else _record_game
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.", suffix=".partial", dir=out.parent))
    try:
        writer = _ShardWriter(tmp, cfg.shard_size, not cfg.state_only, cfg.next_obs)
        counts: dict[str, int] = {}
        skipped: dict[str, int] = {}
        scores: dict[str, dict[str, list]] = {}
        jobs = [
            (mi, e, o, me) for mi in range(len(gmaps)) for e in cfg.experts for o in cfg.opponents for me in cfg.seats
        ]
        bar = _bar(progress, len(jobs) * cfg.games)
        game_index = 0
        for mi, spec, opp, me in jobs:
            opponent = make_policy(opp)
            expert = make_policy(spec)
            sampled = make_policy(cfg.driver) if cfg.driver else None
            greedy = make_policy(cfg.driver, greedy=True) if cfg.driver and cfg.driver_greedy_games else None
            key = f"{cfg.maps[mi]}|{spec}"
            if len(cfg.opponents) > 1:
                key += f"|vs {opp}"
            if cfg.seats != (0,):
                key += f"|seat {me}"
            for g in range(cfg.games):
                driver = greedy if g < cfg.driver_greedy_games else sampled
                game = _DemoGame(cfg, gmaps[mi], expert, opponent, cfg.seed + g, me, driver)
                samples, score = record_game(cfg, rep, game, game_index, counts, skipped)
                game_index += 1
                for s in samples:
                    s.pop("_type", None)
                    if cfg.state_only:
                        s.pop("actions")
                    writer.add(s)
                rec = scores.setdefault(key, {"returned": [], "harvested": [], "wins": []})
                rec["returned"].append(score["returned"])
                rec["harvested"].append(score["harvested"])
                rec["wins"].append(1 if score["won"] else 0)
                if bar is not None:
                    bar.update(1)
                    bar.set_postfix(samples=writer.total + len(writer.buf["obs"]))
        writer.flush()
        if bar is not None:
            bar.close()
        manifest = {
            "format": FORMAT,
            "format_version": FORMAT_VERSION,
            "representation": rep.describe(),
            "maps": [map_path(m) for m in cfg.maps],
            "experts": list(cfg.experts),
            "opponents": list(cfg.opponents),
            "seats": list(cfg.seats),
            "driver": cfg.driver,
            "driver_greedy_games": min(cfg.driver_greedy_games, cfg.games) if cfg.driver else 0,
            "games_per_expert": cfg.games,
            "seeds": {"first": cfg.seed, "count": cfg.games},
            "max_cycles": cfg.max_cycles,
            "keep_types": list(cfg.keep_types),
            "units": cfg.units,
            "restrict": cfg.restrict,
            "skip_prob": cfg.skip_prob,
            "has_actions": not cfg.state_only,
            "has_next_obs": cfg.next_obs,
            "samples": writer.total,
            "samples_by_action_type": {n: counts.get(n, 0) for n in names},
            "skipped": dict(sorted(skipped.items())),
            "shards": writer.shards,
            "expert_scores": {
                k: {
                    "games": len(v["returned"]),
                    "mean_returned": sum(v["returned"]) / len(v["returned"]),
                    "mean_harvested": sum(v["harvested"]) / len(v["harvested"]),
                    "win_rate": sum(v["wins"]) / len(v["wins"]),
                }
                for k, v in scores.items()
            },
            "code_version": code_version(),
        }
        write_json(tmp / "manifest.json", manifest)
        if out.exists():
            old = out.with_name(f".{out.name}.old-{os.getpid()}")
            os.replace(out, old)
            os.replace(tmp, out)
            shutil.rmtree(old, ignore_errors=True)
        else:
            os.replace(tmp, out)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return out


def _bar(enabled: bool, total: int):
    if not enabled:
        return None
    from tqdm import tqdm

    return tqdm(total=total, unit="game", desc="demos")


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


def load_dataset(folder: str | os.PathLike, representation: dict[str, Any] | None = None) -> Dataset:
    """Load and check a dataset; with ``representation``, refuse one recorded for another."""
    folder = Path(folder)
    manifest = read_manifest(folder)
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
        if sha256(path) != shard["sha256"]:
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
