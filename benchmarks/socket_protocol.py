"""microRTS's socket protocol: round-trip latency of ``beclone serve``, and the recorded test transcripts.

    python benchmarks/socket_protocol.py latency [--games 3] [--map 16x16/basesWorkers16x16.xml] [--java]
    python benchmarks/socket_protocol.py record --out tests/data/socket        (needs Java)

``latency`` serves WorkerRush and a checkpoint policy with ``beclone serve`` and plays them, through
our ``socket:`` client, against WorkerRush on the map; it prints the round trip of one ``getAction``
(client side: the state written and sent, the answer read and parsed) over every cycle: mean,
median, 99th percentile and maximum, in milliseconds. The checkpoint is a GridNet network
(``--encoder``, default ``fcn``, the encoder that reads boards of any size, with ``--hidden``
channels) saved with its initial weights: its cost per decision is that of a trained one. Torch
runs on one thread in the server, as ``beclone serve`` sets by default. With ``--java`` (and Java
here) it also plays the same game with microRTS's own ``SocketAI`` as the client, against
``beclone serve`` and against microRTS's ``JSONSocketWrapperAI`` serving its WorkerRush, side by
side, and prints the mean ``getAction`` time Java measures around ``SocketAI.getAction``.

``record`` plays WorkerRush against WorkerRush on ``8x8/basesWorkers8x8.xml`` with microRTS's
``SocketAI`` as player 0, once per language, served by ``beclone serve WorkerRush`` and by
microRTS's reference server, through :class:`beclone.socket.transcript.RecordingProxy`, and writes
each conversation to ``OUT/<language>_<server>_WR_vs_WR_8x8.jsonl.gz``; the games served by
microRTS's servers get their trace beside them (``.trace.jsonl.gz``), those served by ``beclone
serve`` are checked against the golden trace of the in-process game. The XML games with microRTS's server stop at ``--xml-cycles`` (its server takes about 50 ms a
message).
"""

from __future__ import annotations

import argparse
import hashlib
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

MAP8 = "8x8/basesWorkers8x8.xml"


class _Timed:
    """Wraps a policy and keeps the wall time of every act() call."""

    def __init__(self, inner):
        self.inner = inner
        self.name = inner.name
        self.ms: list[float] = []

    def reset(self, player, view):
        self.inner.reset(player, view)

    def act(self, view):
        t0 = time.perf_counter()
        out = self.inner.act(view)
        self.ms.append((time.perf_counter() - t0) * 1000)
        return out


def _figures(ms: list[float]) -> str:
    q = statistics.quantiles(ms, n=100) if len(ms) > 1 else ms * 99
    return (
        f"{len(ms)} round trips: mean {statistics.fmean(ms):.2f} ms, median {statistics.median(ms):.2f}, "
        f"p99 {q[98]:.2f}, max {max(ms):.2f}"
    )


def _checkpoint(path: Path, width: int, height: int, hidden: int, encoder: str = "fcn") -> Path:
    from beclone.env.representations import make_representation
    from beclone.learn.checkpoint import save_checkpoint
    from beclone.learn.model import build_network

    rep = make_representation("gridnet", width, height)
    net = build_network(rep.observation_shape, rep.action_nvec, encoder, (hidden,))
    return save_checkpoint(path, net, rep.describe())


def latency(args: argparse.Namespace) -> int:
    from beclone.engine.maps import load_map
    from beclone.match import play_match
    from beclone.policy import make_policy
    from benchmarks import javasocket

    gmap = load_map(args.map)
    print(f"map {args.map}, {args.games} game(s) per row, opponent WorkerRush, cycle limit {args.max_cycles}")
    with tempfile.TemporaryDirectory() as tmp:
        ckpt = _checkpoint(Path(tmp) / "gridnet.pt", gmap.width, gmap.height, args.hidden, args.encoder)
        label = f"checkpoint (GridNet, {args.encoder} {args.hidden})"
        rows = [("WorkerRush", "WorkerRush"), (label, f"checkpoint:{ckpt}")]
        for label, spec in rows:
            with javasocket.beclone_server(spec, "json", "--quiet") as port:
                ms: list[float] = []
                results = []
                digests = set()
                for g in range(args.games):
                    client = _Timed(make_policy(f"socket:127.0.0.1:{port}"))
                    trace = Path(tmp) / f"{g}.jsonl"
                    r = play_match(
                        gmap, client, make_policy("WorkerRush"), max_cycles=args.max_cycles, seed=g, trace=str(trace)
                    )
                    client.inner.close()
                    digests.add(hashlib.sha256(trace.read_bytes()).hexdigest())
                    ms += client.ms
                    results.append(f"winner {r.winner} at {r.cycles} ({r.reason})")
            print(
                f"beclone serve {label}, socket: client: {_figures(ms)}; "
                f"{len(digests)} distinct game(s): {'; '.join(results)}"
            )
        if args.java:
            from benchmarks import javaref

            reason = javaref.unavailable_reason()
            if reason:
                print(f"Java rows skipped: {reason}")
                return 0
            path = str(ROOT / "maps" / args.map)
            for label, server in (("beclone serve WorkerRush", "beclone"), ("JSONSocketWrapperAI WorkerRush", "java")):
                ctx = javasocket.beclone_server("WorkerRush") if server == "beclone" else javasocket.java_server()
                with ctx as port:
                    for _ in range(args.games):
                        r = javasocket.socket_game(
                            path,
                            f"socket:127.0.0.1:{port}:json",
                            "ai.abstraction.WorkerRush",
                            max_cycles=args.max_cycles,
                        )
                        mean = r["decision_ns"][0] / r["decisions"][0] / 1e6
                        print(
                            f"{label}, Java SocketAI client: {r['decisions'][0]} getAction calls, mean {mean:.2f} ms, "
                            f"max {r['max_decision_ns'][0] / 1e6:.2f} ms; winner {r['winner']} at {r['cycles']}"
                        )
    return 0


def record(args: argparse.Namespace) -> int:
    import gzip

    from beclone.fsutil import write_atomic
    from beclone.socket.transcript import RecordingProxy, write_transcript
    from benchmarks import javasocket

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    path = str(ROOT / "maps" / MAP8)
    for language in ("json", "xml"):
        for server in ("beclone", "java"):
            name = f"{language}_{server}_WR_vs_WR_8x8"
            cycles = args.xml_cycles if (language, server) == ("xml", "java") else 3000
            pre_game = 100 if server == "beclone" else None  # microRTS's servers fail on it without a folder
            if server == "beclone":
                ctx = javasocket.beclone_server("WorkerRush", language)
            else:
                ctx = javasocket.java_server(language)
            with ctx as port, RecordingProxy(("127.0.0.1", port)) as proxy, tempfile.TemporaryDirectory() as tmp:
                trace = Path(tmp) / "trace.jsonl"
                r = javasocket.socket_game(
                    path,
                    f"socket:127.0.0.1:{proxy.address[1]}:{language}",
                    "ai.abstraction.WorkerRush",
                    max_cycles=cycles,
                    trace=trace,
                    pre_game=pre_game,
                )
                time.sleep(0.2)  # the last acknowledgement passes the proxy
                note = ""
                if server == "java":  # the game served by microRTS: kept beside its transcript
                    write_atomic(out / f"{name}.trace.jsonl.gz", gzip.compress(trace.read_bytes(), mtime=0))
                else:  # the game served by beclone serve: the golden game, checked here
                    with gzip.open(ROOT / "tests" / "data" / "golden" / "WR_vs_WR_8x8.jsonl.gz", "rb") as fh:
                        same = fh.read() == trace.read_bytes()
                    note = ", trace identical to the golden WR_vs_WR_8x8" if same else ", trace DIFFERS from the golden"
            (conversation,) = proxy.conversations
            write_transcript(out / f"{name}.jsonl.gz", conversation)
            mean = r["decision_ns"][0] / r["decisions"][0] / 1e6
            print(
                f"{name}: winner {r['winner']} at cycle {r['cycles']}, {len(conversation)} lines, "
                f"SocketAI's getAction {mean:.2f} ms on average{note}"
            )
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = parser.add_subparsers(dest="cmd", required=True)
    p = sub.add_parser("latency", help="round-trip time of getAction")
    p.add_argument("--map", default="16x16/basesWorkers16x16.xml")
    p.add_argument("--games", type=int, default=3)
    p.add_argument("--max-cycles", type=int, default=3000)
    p.add_argument("--encoder", choices=("fcn", "conv", "mlp"), default="fcn", help="the checkpoint's encoder (fcn)")
    p.add_argument("--hidden", type=int, default=64, help="width of the checkpoint's encoder (64)")
    p.add_argument("--java", action="store_true", help="also time microRTS's SocketAI client, both servers")
    p.set_defaults(run=latency)
    p = sub.add_parser("record", help="record the test transcripts (needs Java)")
    p.add_argument("--out", default=str(ROOT / "tests" / "data" / "socket"))
    p.add_argument("--xml-cycles", type=int, default=300)
    p.set_defaults(run=record)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    return args.run(args)


if __name__ == "__main__":
    sys.exit(main())
