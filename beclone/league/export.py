"""Export a finished league's champion as a packaged agent (``beclone league export``).

    beclone league export runs/league/8x8 --name BeClone-8x8 --commit SHA [--member NAME] [--out DIR]
                                            [--precision float16|float32]

writes ``DIR/NAME/`` (default ``DIR``: the packaged agents' folder,
``beclone/trained``), the folder :mod:`beclone.trained` registers by name:

* ``model.pt``: the member's network, re-saved without optimizer state (a
  BeClone checkpoint, read back with ``torch.load(weights_only=True)`` and
  checked equal to the league's before the folder is moved into place). By
  default its floating-point weights are stored in float16, half the size;
  loading widens them back to float32, so the packaged agent plays the
  rounded weights, and its evaluation is measured on exactly those;
* ``plan.toml``: the league's copy of its plan;
* ``agent.json``: the manifest (name, summary, the member and its league, the
  maps and rules it played, the commit of the code that ran the league, the
  weights' SHA-256).

The member is the league's champion by default (the rule of ``league
status``: the best lowest score against a scripted bot, then the rating). The
league must be finished (stage ``done``). The evaluation table that ships
beside the agent is measured afterwards on the packaged agent itself, by
name: ``python benchmarks/agent.py NAME --out DIR/NAME/evaluation.txt``.
A folder already there is replaced whole, so an old evaluation never sits
beside new weights.
"""

from __future__ import annotations

import json
import re
import shutil
from pathlib import Path
from typing import Any

from beclone.errors import BecloneError
from beclone.fsutil import staged_dir

COMMIT_RE = re.compile(r"^[0-9a-f]{7,40}$")
#: How the packaged weights may be stored.
PRECISIONS = ("float16", "float32")


class ExportError(BecloneError, ValueError):
    """A league folder, member or name that cannot be exported."""


def export_agent(
    run_dir: str | Path,
    name: str,
    commit: str,
    *,
    out: str | Path | None = None,
    member: str = "champion",
    summary: str = "",
    precision: str = "float16",
) -> Path:
    """Write the packaged agent ``name`` from a member of the finished league in ``run_dir``; its folder."""
    import torch

    from beclone.league.pool import Pool
    from beclone.league.report import champion, member_rows, worst_scripted_score
    from beclone.league.run import stored_plan
    from beclone.league.state import LeagueStateError, load_state
    from beclone.learn.checkpoint import CheckpointError, load_model, read_checkpoint, save_checkpoint
    from beclone.trained import FORMAT, FORMAT_VERSION, MANIFEST, MODEL, NAME_RE, agents_dir
    from beclone.trained.policy import file_sha256

    folder = Path(run_dir)
    if precision not in PRECISIONS:
        raise ExportError(f"--precision {precision!r}: expected one of {', '.join(PRECISIONS)}")
    if not NAME_RE.match(name or ""):
        raise ExportError(f"--name {name!r}: expected letters, digits, '-' or '_', starting with a letter")
    if not COMMIT_RE.match(commit or ""):
        raise ExportError(
            f"--commit {commit!r}: expected the hexadecimal commit (7 to 40 digits) of the code that ran the league"
        )
    try:
        state = load_state(folder)
    except LeagueStateError as e:
        raise ExportError(str(e)) from None
    if state.stage != "done":
        raise ExportError(f"{folder}: the league is at stage {state.stage!r}; only a finished league (done) exports")
    plan = stored_plan(folder)
    pool = Pool.from_list(state.members)
    rows = {r["name"]: r for r in member_rows(folder)[0]}
    if member == "champion":
        best = champion(list(rows.values()))
        if best is None:
            raise ExportError(f"{folder}: no learned member has played the scripted bots, so there is no champion")
        member = best["name"]
        chosen_by = "champion"
    else:
        chosen_by = "named"
    if member not in pool:
        raise ExportError(f"--member {member!r}: not a member of {folder} ({', '.join(m.name for m in pool)})")
    m = pool[member]
    if not m.checkpoint:
        raise ExportError(f"--member {member!r}: a {m.kind} member has no network to export")
    source = folder / m.checkpoint
    try:
        model, payload = load_model(source)
    except CheckpointError as e:
        raise ExportError(str(e)) from None
    row = rows.get(member, {})
    worst = worst_scripted_score(row) if row else None
    rep = payload["representation"]
    board = [rep.get("width"), rep.get("height")]
    maps = list(plan.league.maps)
    summary = summary or (
        f"The {plan.league.name} league's {'champion' if chosen_by == 'champion' else 'member'} {member} "
        f"({m.kind}) on {', '.join(maps)}; plays its likeliest actions."
    )
    manifest: dict[str, Any] = {
        "format": FORMAT,
        "format_version": FORMAT_VERSION,
        "name": name,
        "summary": summary,
        "member": member,
        "chosen_by": chosen_by,
        "kind": m.kind,
        "role": m.role,
        "generation": m.generation,
        "step": m.step,
        "parent": m.parent,
        "league": {
            "name": plan.league.name,
            "plan": "plan.toml",
            "identity": plan.identity(),
            "stage": state.stage,
            "generation": state.generation,
            "elapsed_s": round(float(state.elapsed_s), 1),
            "members": [x.name for x in pool],
        },
        "league_evaluation": {
            "rating": row.get("rating"),
            "worst_scripted_score": worst,
            "vs_scripted": row.get("vs_scripted", {}),
        },
        "maps": maps,
        "max_cycles": plan.eval_max_cycles,
        **({"map_max_cycles": {m: plan.eval_map_max_cycles(m) for m in maps}} if plan.league.map_cycles else {}),
        "utt": plan.league.utt,
        "conflicts": plan.league.conflicts,
        "board": board,
        "representation": rep.get("name"),
        "greedy": True,
        "commit": commit,
        "weights_dtype": precision,
    }
    root = Path(out) if out is not None else agents_dir()
    dst = root / name
    # filled beside the agent's folder, which it replaces only once complete (an error leaves the old one)
    with staged_dir(dst) as tmp:
        meta = {**payload["meta"], "agent": name, "league_member": member}
        dtype = getattr(torch, precision)
        save_checkpoint(tmp / MODEL, model.to(dtype), rep, meta=meta | {"weights_dtype": precision})
        back = read_checkpoint(tmp / MODEL)  # torch.load(weights_only=True)
        original = {k: v.to(dtype) if v.is_floating_point() else v for k, v in payload["state_dict"].items()}
        if set(back["state_dict"]) != set(original) or not all(
            torch.equal(back["state_dict"][k], original[k]) for k in original
        ):
            raise ExportError(f"{tmp / MODEL}: the weights read back differ from {source}")
        if "optimizer" in back:
            raise ExportError(f"{tmp / MODEL}: optimizer state was written")
        manifest["model_sha256"] = file_sha256(tmp / MODEL)
        manifest["model_bytes"] = (tmp / MODEL).stat().st_size
        plan_copy = folder / "plan.toml"
        if not plan_copy.is_file():
            raise ExportError(f"{plan_copy}: missing (a league folder holds the copy of its plan)")
        shutil.copyfile(plan_copy, tmp / "plan.toml")
        (tmp / MANIFEST).write_text(json.dumps(manifest, indent=2, sort_keys=False) + "\n", encoding="utf-8")
        tmp.chmod(0o755)
        for f in tmp.iterdir():
            f.chmod(0o644)
    return dst
