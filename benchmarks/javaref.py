"""Run the reference Java microRTS beside BeClone: find its jars, compile our small harnesses, run them.

The jars are looked for in ``$BECLONE_MICRORTS_JAVA`` (a folder holding the
compiled microRTS jar and the jars it needs), else in ``../shared/java`` next to
the checkout. Harness sources live in ``benchmarks/java/``; they are compiled
once per content into a cache folder (``$BECLONE_JAVA_CACHE`` or the system's
temporary folder) and run with the harness classes and every jar of the folder
on the class path. Nothing here is needed unless a benchmark or test asks for Java.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import subprocess
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SOURCES = Path(__file__).resolve().parent / "java"


class JavaUnavailable(RuntimeError):
    """Java, javac or the microRTS jars are not there; the message says which."""


def java_dir() -> Path | None:
    """The folder with the microRTS jars, or None."""
    env = os.environ.get("BECLONE_MICRORTS_JAVA")
    candidates = [Path(env)] if env else []
    candidates.append(ROOT.parent / "shared" / "java")
    for c in candidates:
        if c.is_dir() and any(c.glob("microrts*.jar")):
            return c
    return None


def unavailable_reason() -> str | None:
    """Why Java cannot be used here, or None when it can."""
    for tool in ("java", "javac"):
        if shutil.which(tool) is None:
            return f"{tool} is not on PATH"
    if java_dir() is None:
        return "no microRTS jar found (set BECLONE_MICRORTS_JAVA to a folder holding microrts*.jar)"
    return None


def jars() -> list[Path]:
    d = java_dir()
    if d is None:
        raise JavaUnavailable(unavailable_reason() or "no microRTS jars")
    return sorted(d.glob("*.jar"))


def compile_harness(*names: str) -> Path:
    """Compile ``benchmarks/java/<name>.java`` (all given, and ``Harness.java``, which every harness
    uses) and return the folder with the classes."""
    reason = unavailable_reason()
    if reason:
        raise JavaUnavailable(reason)
    files = [SOURCES / f"{n}.java" for n in dict.fromkeys((*names, "Harness"))]
    digest = hashlib.sha256()
    for f in files:
        digest.update(f.name.encode() + b"\0" + f.read_bytes())
    for j in jars():
        digest.update(j.name.encode() + str(j.stat().st_size).encode())
    cache = Path(os.environ.get("BECLONE_JAVA_CACHE", Path(tempfile.gettempdir()) / "beclone-java"))
    out = cache / digest.hexdigest()[:16]
    if not (out / ".done").exists():
        tmp = Path(tempfile.mkdtemp(prefix="build-", dir=cache if cache.exists() else None))
        cp = os.pathsep.join(str(j) for j in jars())
        subprocess.run(
            ["javac", "-nowarn", "-cp", cp, "-d", str(tmp), *map(str, files)],
            check=True,
            capture_output=True,
            text=True,
        )
        (tmp / ".done").write_text("ok")
        out.parent.mkdir(parents=True, exist_ok=True)
        try:
            tmp.rename(out)
        except OSError:  # another process built it first
            shutil.rmtree(tmp, ignore_errors=True)
    return out


def classpath(classes: Path) -> str:
    return os.pathsep.join([str(classes), *(str(j) for j in jars())])


def java_command(
    main: str, *args: str, harness: tuple[str, ...] = ("GameRunner",), jvm: tuple[str, ...] = ()
) -> list[str]:
    """The command line that runs ``main`` with the harness classes and the microRTS jars."""
    classes = compile_harness(*harness)
    return ["java", *jvm, "-cp", classpath(classes), main, *map(str, args)]


def run_games(
    map_path: str | Path,
    ai0: str,
    ai1: str,
    *,
    games: int = 1,
    warmup: int = 0,
    max_cycles: int = 3000,
    utt: int = 2,
    conflict: int = 1,
    trace: str | Path | None = None,
    timeout: float | None = None,
) -> tuple[list[dict], dict]:
    """Play games on the Java engine with ``GameRunner``: (one dict per game, the summary dict)."""
    args = ["--map", str(map_path), "--ai0", ai0, "--ai1", ai1, "--games", str(games), "--warmup", str(warmup)]
    args += ["--max-cycles", str(max_cycles), "--utt", str(utt), "--conflict", str(conflict)]
    if trace is not None:
        args += ["--trace", str(trace)]
    cmd = java_command("GameRunner", *args)
    proc = subprocess.run(cmd, check=True, capture_output=True, text=True, timeout=timeout, cwd=ROOT)
    rows = [json.loads(line) for line in proc.stdout.splitlines() if line.startswith("{")]
    return [r for r in rows if not r.get("summary")], next(r for r in rows if r.get("summary"))


class JavaSession:
    """One warm JVM running a harness (``Bench`` by default): send it a command line, get its JSON answer.

    The JVM stays up between commands, so a benchmark can warm the JIT once
    and then alternate timed rounds with the Python side in one run. Use as a
    context manager, or call :meth:`close`.
    """

    def __init__(self, jvm: tuple[str, ...] = (), harness: str = "Bench"):
        self.harness = harness
        cmd = java_command(harness, harness=(harness,), jvm=jvm)
        self._proc = subprocess.Popen(
            cmd, cwd=ROOT, stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True
        )

    def request(self, *words: object) -> dict:
        """Send one command (its words joined by spaces); its answer, or RuntimeError with the harness's message."""
        proc = self._proc
        if proc.poll() is not None:
            raise RuntimeError(f"the Java {self.harness} harness exited with status {proc.returncode}")
        proc.stdin.write(" ".join(str(w) for w in words) + "\n")
        proc.stdin.flush()
        line = proc.stdout.readline()
        if not line:
            raise RuntimeError(f"the Java {self.harness} harness stopped answering (status {proc.poll()})")
        answer = json.loads(line)
        if "error" in answer:
            raise RuntimeError(f"Java {self.harness} harness: {answer['error']}")
        return answer

    def close(self) -> None:
        if self._proc.poll() is None:
            try:
                self._proc.stdin.write("quit\n")
                self._proc.stdin.flush()
                self._proc.wait(timeout=10)
            except (OSError, subprocess.TimeoutExpired):
                self._proc.kill()
                self._proc.wait()

    def __enter__(self) -> JavaSession:
        return self

    def __exit__(self, *exc) -> None:
        self.close()
