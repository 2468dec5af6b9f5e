import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def _worktrees() -> list[str]:
    out = subprocess.run(["git", "-C", str(ROOT), "worktree", "list"], capture_output=True, text=True, check=True)
    return out.stdout.splitlines()


def test_env_history_runs_both_trees_round_by_round_and_removes_its_worktree():
    before = _worktrees()
    done = subprocess.run(
        ["bash", str(ROOT / "benchmarks" / "env_history.sh"), "HEAD", "1"]
        + ["--only", "parallel-8", "--repr", "gridnet", "--steps", "5", "--repeat", "1"],
        capture_output=True,
        text=True,
        cwd=ROOT,
        env={**os.environ, "PYTHON": sys.executable},
        timeout=300,
    )
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    assert lines[0].startswith("# HEAD is ")
    assert [ln for ln in lines if ln.startswith("## round")] == ["## round 1: HEAD", "## round 1: this tree"]
    assert sum(ln.startswith("parallel-8") for ln in lines) == 2
    assert _worktrees() == before


def test_env_history_stops_on_an_unknown_revision():
    done = subprocess.run(
        ["bash", str(ROOT / "benchmarks" / "env_history.sh"), "no-such-revision-xyz", "1"],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=60,
    )
    assert done.returncode != 0
    assert "no-such-revision-xyz" in done.stderr
