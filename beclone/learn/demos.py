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

A unit given two commands in one cycle (Mayari does this) is labelled with the later
one, which replaces the earlier in the engine; the manifest counts the earlier ones
under ``skipped.replaced``.

**Several board sizes.** With maps of several sizes, ``record`` writes one dataset
per size in ``out/<WxH>/`` and a manifest over them (:mod:`beclone.learn.datasets`).

**Won games only.** With ``keep_games="won"`` the samples of a game the expert's seat
did not win are dropped (its game index stays unused) and left out of
``samples_by_action_type`` and ``skipped``; ``expert_scores`` still counts every game
played and adds ``games_kept``. With a trained checkpoint as the expert
this records the network's own winning games, to train it again on them (self-imitation).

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

The dataset format (shards, manifest, loading and its checks) is
:mod:`beclone.learn.datasets`; the names callers used to find here
(``load_dataset``, ``read_manifest``, ``DatasetError``, ...) are still importable from
this module.

"""

from __future__ import annotations

import random
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from beclone.engine.maps import load_map, map_path
from beclone.env.gridnet import CELL_MASK, CELL_NVEC
from beclone.env.representations import make_representation
from beclone.fsutil import staged_dir
from beclone.learn.common import (
    check_folder,
    code_version,
    settings_of,
    write_json,
    write_settings,
)

# the dataset format lives in beclone.learn.datasets; these names are re-exported for this module's callers
from beclone.learn.datasets import (  # noqa: F401
    FORMAT,
    FORMAT_VERSION,
    GRIDNET_COMPONENTS,
    GRIDNET_TYPE_NAMES,
    Dataset,
    DatasetError,
    ShardWriter,
    action_type_names,
    gridnet_loss_weights,
    load_dataset,
    load_datasets,
    merge_datasets,
    read_manifest,
    representation_nvec,
)
from beclone.match import Fault, Match

UNIT_FILTERS = ("all", "harvesters")
GAME_FILTERS = ("all", "won")


@dataclass(frozen=True)
class DemoConfig:
    """How to record demonstrations (``beclone demos --help`` shows the same fields)."""

    #: Folder of the dataset to write.
    out: str = "runs/demos"
    #: Maps (paper short names 4x4/6x6/8x8 or map files). Maps of several board sizes give one
    #: dataset per size, in ``out/<WxH>/`` (see :func:`record`).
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
    #: Opponents (names of ``opponents``) that get their own count of games instead of ``games``,
    #: e.g. more games against the bots that draw random numbers; their games use seeds ``seed`` to
    #: ``seed + count - 1``. Empty: ``games`` against every opponent.
    opponent_games: dict[str, int] = field(default_factory=dict)
    #: Cycle limit of a game.
    max_cycles: int = 2000
    #: The cycle limit of each map of ``maps``, in order, where maps have limits of their own;
    #: empty: ``max_cycles`` on every map.
    map_cycles: tuple[int, ...] = ()
    #: Seed of game 0; game i uses seed + i.
    seed: int = 0
    #: Cycles of seeded random play that open each game, as evaluation games open (the match's
    #: openings, seeded by the game's seed): the expert (or the driver) plays from this cycle on and
    #: nothing is recorded before, so the data shows the expert from perturbed starts. 0: none.
    opening: int = 0
    #: Representation name and its options.
    representation: str = "global"
    #: Representation options, e.g. full_actions=true.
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
    #: ``all`` games, or only those the expert's seat ``won`` (with a checkpoint as the expert, its own
    #: won games: self-imitation; with a driver, the expert's labels of the games the driver won).
    keep_games: str = "all"
    #: Also store the observation at which each command finished.
    next_obs: bool = False
    #: Leave the action labels out (a state-only dataset for the inverse-dynamics option).
    state_only: bool = False
    #: Samples per shard file.
    shard_size: int = 20000
    #: Replace an existing dataset folder.
    force: bool = False
    #: Unit-type table version.
    utt: int = 2
    #: Conflict policy.
    conflicts: str = "cancel-both"


class _DemoGame:
    """What both recorders share of a game: a :class:`beclone.match.Match`, the seats, and the step.

    The opponent is the match's policy for its seat; the expert's seat is
    played by the driver when there is one (the expert then only labels),
    else by the expert's commands as the recorder passes them on.
    """

    def __init__(self, cfg: DemoConfig, gmap, expert, opponent, seed: int, me: int, driver, cycles: int):
        self.cfg, self.me, self.expert, self.opponent, self.driver = cfg, me, expert, opponent, driver
        policies: list = [None, None]
        policies[me] = driver if driver is not None else expert
        policies[1 - me] = opponent
        self.match = Match(
            gmap, policies, max_cycles=cycles, utt=cfg.utt, conflicts=cfg.conflicts, seed=seed, opening=cfg.opening
        )
        self._check()
        self.gs = self.match.gs
        self.views = self.match.views
        self.skip_rng = random.Random(seed * 7_919 + 13)
        if driver is not None:
            expert.reset(me, self.views[me])

    def _check(self) -> None:
        f = self.match.fault
        if f is not None:
            who = "the expert's seat" if f.player == self.me else "the opponent"
            raise DatasetError(f"demos: {who} ({self.match.names[f.player]}) failed ({f.reason}): {f.message}")

    def decide(self) -> list:
        """The expert's commands for this cycle (the opponent decides in the match's step); none while the
        opening's random players play."""
        me = self.me
        if self.gs.time < self.cfg.opening:
            return []
        if self.driver is not None:
            return self.expert.act(self.views[me]) or []
        try:
            return self.match.decide(me)
        except Fault as f:
            self.match.fault = f
            self._check()
            raise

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

    def step(self, played: list, a0: list) -> bool:
        """One cycle of the match: the seat plays the driver's commands, or the expert's (``played``, the kept
        ones, with ``restrict`` or ``skip_prob``; else all of ``a0``); the opponent plays its own.

        Returns whether the game is over (ended, or at the cycle limit).
        """
        cfg = self.cfg
        orders: list = [None, None]
        if self.driver is None and self.gs.time >= cfg.opening:
            orders[self.me] = played if (cfg.restrict or cfg.skip_prob > 0) else a0
        done = self.match.cycle_step(orders)
        self._check()
        return done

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
        a0 = game.decide()
        state = gs
        commands: list[tuple[int, Any]] = []
        accepted = []
        for uid, action in _last_per_unit(a0, skipped):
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
        done = game.step(commands, a0)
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


def _record_game_gridnet(cfg: DemoConfig, rep, game: _DemoGame, game_index: int, counts: dict, skipped: dict):
    """One game in GridNet: one sample per cycle in which the expert commanded a unit (see the module doc)."""
    gs, skip_rng, me = game.gs, game.skip_rng, game.me
    samples: list[dict[str, Any]] = []
    n_cells = rep.n_cells
    while True:
        a0 = game.decide()
        mask = None
        vec = np.zeros(n_cells * 7, dtype=np.int64)
        labelled: list[int] = []
        played: list[tuple[int, Any]] = []
        seen: set[int] = set()
        for uid, action in _last_per_unit(a0, skipped):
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
        if game.step(played, a0):
            break
    return samples, game.score()


def _last_per_unit(a0: list, skipped: dict) -> list:
    """An expert's commands with one per unit: the last one given, in the place of the first.

    A bot may give one unit two commands in a cycle (Mayari does: a ranged unit that
    finds no path steps aside, then toward its target); the engine lets the later one
    replace the earlier in its place of the issue order, so the later one is the
    command the unit carries out and the one its sample is labelled with. The
    earlier ones are counted as ``replaced``.
    """
    last = {}
    for uid, action in a0:
        last[uid] = action  # a dict keeps the first place and the last value
    if len(last) == len(a0):
        return a0
    skipped["replaced"] = skipped.get("replaced", 0) + len(a0) - len(last)
    return list(last.items())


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
    if cfg.keep_games not in GAME_FILTERS:
        raise DatasetError(f"demos: field 'keep_games' is {cfg.keep_games!r}, expected one of {GAME_FILTERS}")
    if cfg.games < 1 or not cfg.experts or not cfg.maps or not cfg.opponents:
        raise DatasetError("demos: fields 'games', 'experts', 'opponents' and 'maps' need at least one entry each")
    if not cfg.seats or any(s not in (0, 1) for s in cfg.seats) or len(set(cfg.seats)) != len(cfg.seats):
        raise DatasetError(f"demos: field 'seats' is {cfg.seats!r}, expected 0, 1 or 0,1")
    if cfg.driver_greedy_games < 0 or (cfg.driver_greedy_games and not cfg.driver):
        raise DatasetError(
            f"demos: field 'driver_greedy_games' is {cfg.driver_greedy_games}, expected 0 or more, and 0 without a driver"
        )
    if isinstance(cfg.opening, bool) or not isinstance(cfg.opening, int) or cfg.opening < 0:
        raise DatasetError(f"demos: field 'opening' is {cfg.opening!r}, expected 0 or more cycles of random play")
    games_of = opponent_game_counts(cfg)
    out = Path(cfg.out)
    if out.exists() and not cfg.force:
        raise DatasetError(f"demos: output folder {out} already exists (pass --force to replace it)")
    limits = map_limits(cfg)
    gmaps = [load_map(map_path(m)) for m in cfg.maps]
    groups = board_groups(cfg.maps, gmaps)
    if len(groups) > 1:
        return _record_boards(cfg, groups, progress)
    (w, h) = gmaps[0].width, gmaps[0].height
    rep = make_representation(cfg.representation, w, h, **cfg.repr_options)
    gridnet = rep.per_cell
    if gridnet:
        for name, bad in (
            ("keep_types", bool(cfg.keep_types)),
            ("units", cfg.units != "all"),
            ("next_obs", cfg.next_obs),
        ):
            if bad:
                raise DatasetError(
                    f"demos: field {name!r} is not supported with the {rep.name} representation (a sample is a "
                    "whole cycle of commands); leave it at its default"
                )
    elif len(rep.action_nvec) != 4 or not rep.action_type_names:
        raise DatasetError(
            f"demos: field 'representation' is {cfg.representation!r}, whose action vector is not "
            "[x, y, action type, direction] with named types; expected 'global', 'gridnet' or a layout like one of them"
        )
    names = action_type_names(rep)
    unknown = set(cfg.keep_types) - set(names)
    if unknown:
        raise DatasetError(
            f"demos: field 'keep_types' names {sorted(unknown)}; the {cfg.representation} representation has "
            f"{list(names)}"
        )
    record_game = _record_game_gridnet if gridnet else _record_game
    with staged_dir(out) as tmp:
        writer = ShardWriter(tmp, cfg.shard_size, not cfg.state_only, cfg.next_obs)
        counts: dict[str, int] = {}
        skipped: dict[str, int] = {}
        scores: dict[str, dict[str, list]] = {}
        jobs = [
            (mi, e, o, me) for mi in range(len(gmaps)) for e in cfg.experts for o in cfg.opponents for me in cfg.seats
        ]
        bar = _bar(progress, sum(games_of[o] for _, _, o, _ in jobs))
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
            for g in range(games_of[opp]):
                driver = greedy if g < cfg.driver_greedy_games else sampled
                game = _DemoGame(cfg, gmaps[mi], expert, opponent, cfg.seed + g, me, driver, limits[mi])
                # the game's own counts, added to the dataset's only if its samples are kept
                game_counts: dict[str, int] = {}
                game_skipped: dict[str, int] = {}
                samples, score = record_game(cfg, rep, game, game_index, game_counts, game_skipped)
                game_index += 1
                if cfg.keep_games == "won" and not score["won"]:
                    samples = []
                else:
                    for total, part in ((counts, game_counts), (skipped, game_skipped)):
                        for k, n in part.items():
                            total[k] = total.get(k, 0) + n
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
            **({"opponent_games": dict(cfg.opponent_games)} if cfg.opponent_games else {}),
            "max_cycles": cfg.max_cycles,
            **({"map_cycles": list(limits)} if cfg.map_cycles else {}),
            **({"opening": cfg.opening} if cfg.opening else {}),
            "keep_types": list(cfg.keep_types),
            "units": cfg.units,
            "restrict": cfg.restrict,
            "skip_prob": cfg.skip_prob,
            **({"keep_games": cfg.keep_games} if cfg.keep_games != "all" else {}),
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
                    **({"games_kept": sum(v["wins"])} if cfg.keep_games == "won" else {}),
                }
                for k, v in scores.items()
            },
            "code_version": code_version(),
        }
        write_json(tmp / "manifest.json", manifest)
        write_settings(tmp, "demos", _settings(cfg))
    return out


def opponent_games_problem(counts: Any, opponents: Sequence[str]) -> str | None:
    """What is wrong with an ``opponent_games`` table for these opponents (``None``: nothing), as the end of
    a sentence that begins with the field's name."""
    if not isinstance(counts, dict):
        return f"is {counts!r}, expected a table of opponent names and game counts"
    for name, n in counts.items():
        if name not in opponents:
            return f"names {name!r}, which is not one of the opponents {list(opponents)}"
        if isinstance(n, bool) or not isinstance(n, int) or n < 1:
            return f"gives {name!r} {n!r} games, expected 1 or more"
    return None


def opponent_game_counts(cfg: DemoConfig) -> dict[str, int]:
    """The games per expert, seat and map against each opponent of ``cfg.opponents``: ``cfg.games``, or the
    opponent's own count in ``cfg.opponent_games``."""
    problem = opponent_games_problem(cfg.opponent_games, cfg.opponents)
    if problem:
        raise DatasetError(f"demos: field 'opponent_games' {problem}")
    return {o: cfg.opponent_games.get(o, cfg.games) for o in cfg.opponents}


def map_limits(cfg: DemoConfig) -> tuple[int, ...]:
    """The cycle limit of each map of ``cfg.maps``: ``cfg.map_cycles``, or ``cfg.max_cycles`` for all."""
    if not cfg.map_cycles:
        return (cfg.max_cycles,) * len(cfg.maps)
    if len(cfg.map_cycles) != len(cfg.maps) or any(
        isinstance(c, bool) or not isinstance(c, int) or c < 1 for c in cfg.map_cycles
    ):
        raise DatasetError(
            f"demos: field 'map_cycles' is {list(cfg.map_cycles)!r}, expected one positive cycle limit per map "
            f"({len(cfg.maps)}), or none"
        )
    return tuple(cfg.map_cycles)


def _settings(cfg: DemoConfig) -> dict[str, Any]:
    """The dataset's settings; ``map_cycles`` only when maps have limits of their own and ``opening`` only when
    games open with random play (older folders lack both)."""
    out = settings_of(cfg)
    if not cfg.map_cycles:
        out.pop("map_cycles", None)
    if not cfg.opening:
        out.pop("opening", None)
    if cfg.keep_games == "all":
        out.pop("keep_games", None)
    if not cfg.opponent_games:
        out.pop("opponent_games", None)
    return out


def board_groups(maps: tuple[str, ...] | list[str], gmaps: list | None = None) -> dict[str, list[str]]:
    """The maps grouped by board size, ``"WxH" -> maps``, the sizes in the order they first appear."""
    gmaps = gmaps if gmaps is not None else [load_map(map_path(m)) for m in maps]
    groups: dict[str, list[str]] = {}
    for m, g in zip(maps, gmaps):
        groups.setdefault(board_label(g.width, g.height), []).append(m)
    return groups


def board_label(width: int, height: int) -> str:
    """A board size as dataset folders and reports name it: ``"9x8"`` is 9 wide and 8 high."""
    return f"{width}x{height}"


def _record_boards(cfg: DemoConfig, groups: dict[str, list[str]], progress: bool) -> Path:
    """Maps of several board sizes: one dataset per size in ``out/<WxH>/``, and a manifest over them.

    Each size's dataset is what :func:`record` writes for that size's maps alone
    (same experts, opponents, seats, games and seeds); the top ``manifest.json``
    lists them under ``boards`` and sums their counts, and its ``representation``
    is the first size's (the size of the first map).
    """
    out = Path(cfg.out)
    if out.exists() and not cfg.force:
        raise DatasetError(f"demos: output folder {out} already exists (pass --force to replace it)")
    with staged_dir(out) as tmp:
        boards, parts = [], []
        for label, maps in groups.items():
            own = dict(zip(cfg.maps, map_limits(cfg))) if cfg.map_cycles else {}
            sub_cfg = replace(
                cfg, out=str(tmp / label), maps=tuple(maps), map_cycles=tuple(own[m] for m in maps) if own else ()
            )
            sub = record(replace(sub_cfg, force=False), progress=progress)
            part = read_manifest(sub)
            parts.append(part)
            boards.append(
                {
                    "board": label,
                    "folder": label,
                    "maps": part["maps"],
                    "samples": part["samples"],
                    "representation": part["representation"],
                    "shards": part["shards"],
                }
            )
        manifest = dict(parts[0])
        manifest.update(
            {
                "maps": [map_path(m) for m in cfg.maps],
                **({"map_cycles": list(map_limits(cfg))} if cfg.map_cycles else {}),
                "samples": sum(p["samples"] for p in parts),
                "shards": [],
                "boards": boards,
                "samples_by_action_type": _sum_counts(p["samples_by_action_type"] for p in parts),
                "skipped": dict(sorted(_sum_counts(p["skipped"] for p in parts).items())),
                "expert_scores": {k: v for p in parts for k, v in p["expert_scores"].items()},
            }
        )
        write_json(tmp / "manifest.json", manifest)
        write_settings(tmp, "demos", _settings(cfg))
    return out


def _sum_counts(dicts) -> dict[str, int]:
    total: dict[str, int] = {}
    for d in dicts:
        for k, v in d.items():
            total[k] = total.get(k, 0) + int(v)
    return total


def ensure_dataset(cfg: DemoConfig, progress: bool = False) -> Path:
    """The dataset of ``cfg``: reused when ``cfg.out`` holds one recorded with the same settings,
    recorded when there is none; one of other settings is refused, or re-recorded with ``cfg.force``."""
    out = Path(cfg.out)
    outputs = tuple(p.name for p in out.iterdir()) if out.is_dir() else ()
    state = check_folder(out, "demos", _settings(cfg), force=cfg.force, outputs=outputs, remove=False)
    if state == "same" and (out / "manifest.json").is_file():
        read_manifest(out)
        return out
    return record(replace(cfg, force=True), progress=progress)


def _bar(enabled: bool, total: int):
    if not enabled:
        return None
    from tqdm import tqdm

    return tqdm(total=total, unit="game", desc="demos")
