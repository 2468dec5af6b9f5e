import os
import shutil
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_env_instructions_says_when_valgrind_is_missing(tmp_path):
    # a PATH with git and bash but no valgrind
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    for tool in ("git", "bash", "mktemp", "rm", "sed", "tr", "dirname"):
        found = shutil.which(tool)
        if found:
            (bin_dir / tool).symlink_to(found)
    done = subprocess.run(
        [shutil.which("bash"), str(ROOT / "benchmarks" / "env_instructions.sh"), "HEAD", "100", "600", "parallel-8"],
        capture_output=True,
        text=True,
        cwd=ROOT,
        env={**os.environ, "PATH": str(bin_dir)},
        timeout=60,
    )
    assert done.returncode == 2
    assert "valgrind is not installed" in done.stderr
