"""The README's section on microRTS's socket protocol: its commands parse, its files exist, its Java compiles."""

import re
import shlex
import subprocess
from pathlib import Path

from beclone.cli import build_parser

ROOT = Path(__file__).resolve().parents[2]
README = (ROOT / "README.md").read_text()
SECTION = README.split("### Java tournaments and Java bots", 1)[1].split("\n### ", 1)[0]
LINES = [
    line.split(" &")[0].strip()
    for block in re.findall(r"```bash\n(.*?)```", SECTION, re.S)
    for line in block.splitlines()
    if line.strip()
]


def _words(line: str) -> list[str]:
    return shlex.split(line, comments=True)


def test_the_section_shows_serving_and_playing_commands():
    starts = {_words(line)[0] for line in LINES}
    assert {"beclone", "java", "javac"} <= starts
    assert any(line.startswith("beclone serve") for line in LINES)
    assert any("socket:127.0.0.1:" in line for line in LINES if line.startswith("beclone play"))


def test_its_beclone_commands_parse():
    parser = build_parser()
    for line in LINES:
        words = _words(line)
        if words[0] == "beclone":
            args = parser.parse_args(words[1:])
            assert args.command in ("serve", "play"), line


def test_its_files_exist_and_its_benchmark_command_parses():
    from benchmarks.socket_protocol import build_parser as bench_parser

    for line in LINES:
        for w in _words(line):
            if w.startswith("benchmarks/"):
                assert (ROOT / w).is_file(), line
    for cmd in re.findall(r"`python (benchmarks/socket_protocol\.py [^`]*)`", README):
        bench_parser().parse_args(shlex.split(cmd)[1:])


def test_its_java_expression_compiles(java, tmp_path):
    (expr,) = re.findall(r"`(new SocketAI\(.*?\))`", SECTION)
    src = tmp_path / "ReadmeSocketAI.java"
    src.write_text(
        "import ai.socket.SocketAI;\nimport rts.units.UnitTypeTable;\n"
        "public class ReadmeSocketAI {\n"
        f"    static Object make(UnitTypeTable utt) {{ return {expr}; }}\n"
        "}\n"
    )
    cp = ":".join(str(j) for j in java.jars())
    subprocess.run(["javac", "-cp", cp, "-d", str(tmp_path), str(src)], check=True, capture_output=True, timeout=120)
