"""`beclone bots` lists every registered bot."""

from beclone.cli import main


def test_bots_lists_the_builtin_names(capsys):
    assert main(["bots", "--check"]) == 0
    out = capsys.readouterr().out
    for name in ("WorkerRush", "LightDefense", "RangedRush", "Idle", "PassiveAI", "RandomBiased", "ExampleBot"):
        assert any(line.split()[0] == name for line in out.splitlines() if line.strip())
    assert "agents.rush:WorkerRush" in out and "path/to/file.py:Class" in out
