"""``VecEnv`` over several worker processes: the same games and rows, spread over CPU cores.

:func:`make_vec_env` takes :class:`~beclone.env.vector.VecEnv`'s arguments
plus ``workers``: ``workers=1`` (the default) is a plain ``VecEnv`` in this
process; ``workers=N`` gives a :class:`WorkerVecEnv`, which splits the games
into N contiguous slices (as even as can be: 8 games over 3 workers are 3, 3
and 2), each stepped by its own ``VecEnv``: the first N-1 slices in worker
processes, the last in this process, which would otherwise only wait for
them (``in_process=False`` puts it in an Nth worker too, leaving this
process free). It has ``VecEnv``'s public face (``reset``, ``step``,
``set_opponent``, ``seats``, ``env_index``, ``learning``, ``num_envs``,
``num_rows``, ``representation``, ``observation_shape``, ``action_nvec``,
``weights``, ``close``, plus ``with`` blocks) and plays exactly the same
games: game ``i`` keeps its global index for its map and its seeds (``seed +
i``, then :func:`beclone.env.common.episode_seed`), so obs, masks, rewards,
dones, infos and episode records equal a single ``VecEnv``'s with the same
seed and actions (``tests/env/test_workers.py``); episode records carry the
global ``row`` and ``env``. ``worker_cpu_seconds()`` gives the workers' CPU
time (benchmarks add it to this process's).

It pays only where cores are spare, one per slice: a step waits for the
slowest slice, and the learner's own work (sampling, the network) runs in
this process while the workers wait. On a machine whose cores are already
busy it is slower than one process (pipe round trips, wake-ups, cold
caches).

How it works: obs, masks, rewards, dones, the arrays of ``infos`` and the
workers' actions live in one block of shared memory
(``multiprocessing.RawArray``); each slice's ``VecEnv`` writes its rows of it
in place. A step copies the workers' actions in, sends every worker one
small pipe message, steps this process's slice, and waits for each worker's
reply, the list of episodes that ended. As with ``VecEnv``, the arrays
returned are the runner's own buffers, rewritten in place by the next step:
copy what you keep and do not write into them. ``weights`` is shared too:
changing it in place (or assigning it) reaches every slice at the next step.

Errors: a worker that raises during ``reset``/``step`` or dies closes the
runner and raises one :class:`WorkerError` here, with the worker's traceback
as its cause; a bad argument found while the workers build their games (an
unknown opponent spec, say) or by ``set_opponent`` is raised here as the
worker raised it. ``close()`` (or leaving a ``with`` block, the runner being
garbage collected, or the interpreter exiting) ends every worker.
``game_states()`` returns copies of the games, for reading.

Start method: ``"forkserver"`` by default. Workers are forked from a clean
server process that multiprocessing starts from the interpreter, so nothing
of this process is inherited: not torch's thread pools (a learner imports
torch; forking a process whose threads hold locks can hang the child), not
its open files or GPU state; once the server runs, workers start quickly.
The env imports no torch (a worker imports it only to play a
``checkpoint:`` opponent). ``"spawn"`` is as safe and slower to start;
``"fork"`` starts fastest and needs no ``if __name__ == "__main__":`` guard
in a script, but is safe only while this process runs no other threads.
With ``"forkserver"`` and ``"spawn"``, as for any multiprocessing pool, a
script that makes a ``WorkerVecEnv`` at top level needs that guard. Whatever
the start method, an opponent, representation or map given as an object
must be picklable (a spec string always is): one that is not is refused
here with a ``TypeError`` naming the argument.
"""

from __future__ import annotations

import inspect
import multiprocessing as mp
import pickle
import signal
import time
import traceback
from multiprocessing import util as mp_util
from typing import Any

import numpy as np

from beclone.engine.game import GameState
from beclone.env import rewards as R
from beclone.env.vector import VecEnv
from beclone.policy import PolicyLike

START_METHODS = ("forkserver", "spawn", "fork")
_OUTPUTS = ("obs", "masks", "rewards", "dones", "truncated", "reward_components", "invalid", "learning")
_ALIGN = 64


class WorkerError(RuntimeError):
    """A worker process of a :class:`WorkerVecEnv` raised or died; the runner is closed."""


class RemoteTraceback(Exception):
    """The traceback of an error raised in a worker process (the cause of the error raised here)."""

    def __init__(self, text: str):
        super().__init__(text)
        self.text = text

    def __str__(self) -> str:
        return "\n" + self.text


def _layout(num_rows: int, obs_shape: tuple, mask_size: int, n_actions: int, weights: np.ndarray) -> tuple[dict, int]:
    """``(name -> (offset, shape, dtype), total bytes)`` of the shared block."""
    fields = {
        "actions": ((num_rows, n_actions), np.dtype(np.int64)),
        "obs": ((num_rows, *obs_shape), np.dtype(np.float32)),
        "masks": ((num_rows, mask_size), np.dtype(bool)),
        "rewards": ((num_rows,), np.dtype(np.float32)),
        "dones": ((num_rows,), np.dtype(bool)),
        "truncated": ((num_rows,), np.dtype(bool)),
        "reward_components": ((num_rows, R.N_COMPONENTS), np.dtype(np.float32)),
        "invalid": ((num_rows,), np.dtype(np.int64)),
        "learning": ((num_rows,), np.dtype(bool)),
        "weights": (weights.shape, weights.dtype),
    }
    out, offset = {}, 0
    for name, (shape, dtype) in fields.items():
        out[name] = (offset, tuple(int(s) for s in shape), dtype.str)
        size = int(np.prod(shape, dtype=np.int64)) * dtype.itemsize
        offset += -(-size // _ALIGN) * _ALIGN
    return out, max(offset, _ALIGN)


def _views(raw, layout: dict) -> dict[str, np.ndarray]:
    buf = np.frombuffer(raw, dtype=np.uint8)
    out = {}
    for name, (offset, shape, dtype) in layout.items():
        dt = np.dtype(dtype)
        n = int(np.prod(shape, dtype=np.int64))
        out[name] = buf[offset : offset + n * dt.itemsize].view(dt).reshape(shape)
    return out


def _portable(e: BaseException) -> BaseException:
    """``e`` if it survives pickling, else a RuntimeError with its type and message."""
    try:
        pickle.loads(pickle.dumps(e))
        return e
    except Exception:
        return RuntimeError(f"{type(e).__name__}: {e}")


class _Slice:
    """A VecEnv over games ``first_env ..`` writing rows ``r0:r1`` of the shared block, and its requests."""

    def __init__(self, raw, layout: dict, kwargs: dict, first_env: int, r0: int, r1: int, local: bool):
        arrays = _views(raw, layout)
        self.venv = VecEnv(**kwargs, first_env=first_env)
        self.venv.weights = arrays["weights"]
        self.venv._use_buffers({k: arrays[k][r0:r1] for k in _OUTPUTS})
        self.learning = arrays["learning"][r0:r1]
        self.learning[:] = self.venv.learning
        self.actions = arrays["actions"][r0:r1]
        self.first_env, self.r0, self.local = first_env, r0, local

    def handle(self, msg: tuple) -> tuple:
        """``("ok", result)`` or ``("raise", exception, traceback text)``."""
        op = msg[0]
        venv = self.venv
        out: Any = None
        try:
            if op == "step":
                out = venv.step(self.actions)[4]["episodes"]
                for ep in out:
                    ep["row"] += self.r0
                    ep["env"] += self.first_env
            elif op == "reset":
                venv.reset(msg[1])
                self.learning[:] = venv.learning
            elif op == "opponent":
                venv.set_opponent(msg[1], msg[2])
            elif op == "states":
                out = venv.game_states()
                if self.local:
                    out = [gs.clone() for gs in out]  # copies, as a worker's come pickled
            elif op == "cpu":
                out = time.process_time()
            elif op == "close":
                venv.close()
            else:
                raise ValueError(f"unknown request {op!r}")
        except Exception as e:
            return ("raise", _portable(e), traceback.format_exc())
        return ("ok", out)


def _serve(conn, raw, layout: dict, kwargs: dict, first_env: int, r0: int, r1: int) -> None:
    """A worker process's loop: one :class:`_Slice`, one reply per request, until "close" or the pipe ends."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the main process's to handle; it closes us
    try:
        part = _Slice(raw, layout, kwargs, first_env, r0, r1, local=False)
    except BaseException as e:
        conn.send(("raise", _portable(e), traceback.format_exc()))
        conn.close()
        return
    conn.send(("ok", None))
    while True:
        try:
            msg = conn.recv()
        except (EOFError, OSError):
            break  # the main process is gone
        conn.send(part.handle(msg))
        if msg[0] == "close":
            break
    conn.close()


def _shutdown(procs: list, conns: list, local: list) -> None:
    """Ask every worker to stop, then make sure it has (terminate, then kill, what lingers)."""
    for part in local:
        part.handle(("close",))
    local.clear()
    for c in conns:
        try:
            c.send(("close",))
        except (OSError, ValueError):
            pass
    deadline = time.monotonic() + 5.0
    for p in procs:
        p.join(max(0.0, deadline - time.monotonic()))
    for p in procs:
        if p.is_alive():
            p.terminate()
            p.join(1.0)
        if p.is_alive():
            p.kill()
            p.join(1.0)
    for c in conns:
        c.close()
    for p in procs:
        p.close()


def _check_picklable(name: str, value: Any) -> None:
    try:
        pickle.dumps(value)
    except Exception as e:
        raise TypeError(
            f"WorkerVecEnv: {name} {value!r} cannot be pickled to reach the worker processes ({e}); "
            "give a policy spec string (e.g. 'WorkerRush', 'module:Class'), a picklable object, or use workers=1"
        ) from None


#: ``VecEnv``'s public attributes that a ``WorkerVecEnv`` does not copy from its probe: the live
#: games (they are in the slices; :meth:`WorkerVecEnv.game_states` gives copies) and the reward
#: weights (a property over shared memory)
_NOT_LAYOUT = ("games", "weights")

#: ``VecEnv``'s parameters but ``first_env`` (a ``WorkerVecEnv`` gives every slice its own)
_VEC_ENV_SIGNATURE = inspect.signature(VecEnv.__init__).replace(
    parameters=[p for p in inspect.signature(VecEnv.__init__).parameters.values() if p.name != "first_env"]
)


def vec_env_arguments(*args: Any, **kwargs: Any) -> dict[str, Any]:
    """``VecEnv``'s arguments, as a ``WorkerVecEnv`` takes them (all but ``first_env``), by name with defaults.

    A wrong argument is the ``TypeError`` that calling ``VecEnv`` would raise.
    """
    try:
        bound = _VEC_ENV_SIGNATURE.bind(None, *args, **kwargs)
    except TypeError as e:
        raise TypeError(f"WorkerVecEnv: {e}") from None
    bound.apply_defaults()
    out = dict(bound.arguments)
    del out["self"]
    if out["map_cycles"] is not None:
        out["map_cycles"] = [int(c) for c in out["map_cycles"]]
    return out


class WorkerVecEnv:
    """A :class:`~beclone.env.vector.VecEnv` whose games run in ``workers`` processes (see the module docstring).

    Takes ``VecEnv``'s arguments (but ``first_env``; :func:`vec_env_arguments`), plus
    ``workers`` (1 to ``num_envs`` slices of games), ``start_method`` (``"forkserver"``,
    ``"spawn"`` or ``"fork"``) and ``in_process`` (True: the last slice is stepped in this
    process). Its layout attributes (``maps``, ``seats``, ``num_rows``, ...) are those of a
    ``VecEnv`` made with the same arguments: every public attribute a ``VecEnv`` sets.
    """

    def __init__(
        self,
        *args: Any,
        workers: int = 2,
        start_method: str = "forkserver",
        in_process: bool = True,
        **kwargs: Any,
    ):
        self._closed = True
        self._finalizer = None
        if start_method not in START_METHODS:
            raise ValueError(
                f"WorkerVecEnv: start_method must be one of {', '.join(START_METHODS)}, not {start_method!r}"
            )
        kwargs = vec_env_arguments(*args, **kwargs)
        opponent = kwargs["opponent"]
        # this process's VecEnv builds no game: it checks the arguments and gives the layout (rows, seats, spaces)
        layout_env = VecEnv(**(kwargs | {"opponent": None if opponent is None else "Idle"}))
        check_workers(workers, layout_env.num_envs)
        for name in ("opponent", "representation", "map"):
            if not isinstance(kwargs[name], str) and kwargs[name] is not None:
                _check_picklable(name, kwargs[name])
        self.workers = int(workers)
        self.start_method = start_method
        self.in_process = bool(in_process)
        # every public attribute of a VecEnv is fixed when it is made, but its games (they live in the
        # slices) and its weights (shared memory here): the layout is the probe's, whatever VecEnv grows
        for name, value in vars(layout_env).items():
            if not name.startswith("_") and name not in _NOT_LAYOUT:
                setattr(self, name, value)
        weights = layout_env.weights
        layout_env.close()

        n, w = self.num_envs, self.workers
        sizes = [n // w + (1 if k < n % w else 0) for k in range(w)]
        self._env0 = [sum(sizes[:k]) for k in range(w)]
        rows_per_game = 2 if self.self_play else 1
        self._slices = [(e0, e0 + s, e0 * rows_per_game, (e0 + s) * rows_per_game) for e0, s in zip(self._env0, sizes)]

        layout, total = _layout(
            self.num_rows, self.observation_shape, int(self.representation.mask_size), len(self.action_nvec), weights
        )
        ctx = mp.get_context(start_method)
        raw = ctx.RawArray("b", total)
        self._arrays = _views(raw, layout)
        self._arrays["weights"][:] = weights
        # slice k is worker process k; with in_process, the last slice (the smallest) is stepped here
        self._remote = list(range(w - 1 if self.in_process else w))
        self._procs: list = []
        self._conns: list = []
        self._local: list[_Slice] = []
        self._started = False
        self._finalizer = mp_util.Finalize(
            self, _shutdown, args=(self._procs, self._conns, self._local), exitpriority=100
        )
        daemon = not mp.current_process().daemon
        try:
            for k in self._remote:
                e0, e1, r0, r1 = self._slices[k]
                mine, theirs = ctx.Pipe()
                args = (theirs, raw, layout, kwargs | {"num_envs": e1 - e0}, e0, r0, r1)
                p = ctx.Process(target=_serve, args=args, name=f"beclone-vecenv-{k}", daemon=daemon)
                p.start()
                theirs.close()
                self._procs.append(p)
                self._conns.append(mine)
            if self.in_process:
                e0, e1, r0, r1 = self._slices[-1]
                self._local.append(_Slice(raw, layout, kwargs | {"num_envs": e1 - e0}, e0, r0, r1, local=True))
            self._closed = False
            self._exchange(None, "start", fatal=False)
        except BaseException:
            self.close()
            raise

    # ------------------------------------------------------------ plumbing
    def _describe(self, k: int) -> str:
        e0, e1 = self._slices[k][:2]
        if k >= len(self._remote):
            return f"WorkerVecEnv games {e0}..{e1 - 1} (stepped in this process)"
        return f"WorkerVecEnv worker {k} (games {e0}..{e1 - 1}, pid {self._procs[k].pid})"

    def _receive(self, k: int, what: str) -> tuple:
        try:
            return self._conns[k].recv()
        except (EOFError, OSError):
            p = self._procs[k]
            p.join(1.0)
            code = p.exitcode
            desc = self._describe(k)
            self.close()
            raise WorkerError(f"{desc} died during {what} (exit code {code})") from None

    def _exchange(self, msg: tuple | None, what: str, fatal: bool = True, only: int | None = None) -> list:
        """Send ``msg`` to every slice (or slice ``only``) and return their results, in slice order.

        The workers get it first, then the slice of this process handles it,
        then the workers' replies are read (``msg`` None: only read, the
        replies to starting). An error: ``fatal`` closes the runner and raises
        a WorkerError; else the worker's exception is raised as it was. An
        interruption (Ctrl-C) half-way closes the runner too: requests and
        replies would no longer pair up.
        """
        if self._closed:
            raise RuntimeError(f"WorkerVecEnv.{what}: the runner is closed")
        ks = list(range(len(self._slices))) if only is None else [only]
        nremote = len(self._remote)
        replies = {}
        try:
            if msg is not None:
                for k in ks:
                    if k < nremote:
                        try:
                            self._conns[k].send(msg)
                        except OSError:
                            self._receive(k, what)  # the worker is gone: raises
                            raise
            if self._local and ks[-1] >= nremote:
                replies[nremote] = ("ok", None) if msg is None else self._local[0].handle(msg)
            for k in ks:
                if k < nremote:
                    replies[k] = self._receive(k, what)
        except BaseException:
            self.close()
            raise
        out = []
        for k in ks:
            reply = replies[k]
            if reply[0] == "raise":
                exc, text = reply[1], reply[2]
                if fatal:
                    desc = self._describe(k)
                    self.close()
                    raise WorkerError(f"{desc} failed during {what}: {type(exc).__name__}: {exc}") from RemoteTraceback(
                        text
                    )
                if what == "start":
                    self.close()
                raise exc from RemoteTraceback(text)
            out.append(reply[1])
        return out

    # ------------------------------------------------------------- control
    @property
    def weights(self) -> np.ndarray:
        """The reward weights, shared with the workers: changes in place reach them at the next step."""
        return self._arrays["weights"]

    @weights.setter
    def weights(self, value) -> None:
        self._arrays["weights"][:] = value

    @property
    def learning(self) -> np.ndarray:
        """Per row: whether the row's seat is currently played by the learner (its actions are used)."""
        return self._arrays["learning"].copy()

    def set_opponent(self, env_index: int, policy: str | PolicyLike | None) -> None:
        """Change who plays game ``env_index``'s non-learner seat from its next reset on (as ``VecEnv``'s)."""
        if not 0 <= env_index < self.num_envs:
            raise IndexError(f"set_opponent: env_index {env_index} out of range 0..{self.num_envs - 1}")
        if policy is None and not self.self_play:
            raise ValueError(
                "set_opponent: this VecEnv plays against bots (one row per game); None (self-play) "
                "needs a VecEnv made with opponent=None"
            )
        if policy is not None and not isinstance(policy, str):
            _check_picklable("opponent", policy)
        k = max(j for j, e0 in enumerate(self._env0) if e0 <= env_index)
        self._exchange(("opponent", int(env_index) - self._env0[k], policy), "set_opponent", fatal=False, only=k)

    def reset(self, seed: int | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Start every game afresh; returns ``(obs, masks)`` (the shared buffers: copy to keep)."""
        self._exchange(("reset", None if seed is None else int(seed)), "reset")
        self._started = True
        return self._arrays["obs"], self._arrays["masks"]

    def step(self, actions: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict]:
        """Advance every game one cycle with one action vector per row (as ``VecEnv.step``)."""
        if self._closed:
            raise RuntimeError("WorkerVecEnv.step: the runner is closed")
        if not self._started:
            raise RuntimeError("VecEnv.step called before reset()")
        actions = np.asarray(actions)
        buf = self._arrays["actions"]
        if actions.shape != buf.shape:
            raise ValueError(f"VecEnv.step: actions must have shape {buf.shape}, not {actions.shape}")
        if actions.dtype.kind not in "iu":
            raise TypeError(f"VecEnv.step: actions must be integers, not {actions.dtype}")
        if self._remote:  # the workers' rows go through the shared block; this process's slice reads them here
            end = self._slices[self._remote[-1]][3]
            buf[:end] = actions[:end]
        if self._local:
            r0, r1 = self._slices[-1][2:]
            self._local[0].actions = actions[r0:r1]
        episodes = [ep for eps in self._exchange(("step",), "step") for ep in eps]
        a = self._arrays
        infos = {
            "reward_components": a["reward_components"],
            "invalid": a["invalid"],
            "truncated": a["truncated"],
            "learning": a["learning"],
            "episodes": episodes,
        }
        return a["obs"], a["masks"], a["rewards"], a["dones"], infos

    def game_states(self) -> list[GameState]:
        """Copies of the current game of every env (pickled from the workers; changing them changes nothing)."""
        return [gs for part in self._exchange(("states",), "game_states") for gs in part]

    def worker_cpu_seconds(self) -> list[float]:
        """Each worker process's CPU time so far (``time.process_time()`` there); this process's is not in it."""
        return [float(t) for t in self._exchange(("cpu",), "worker_cpu_seconds")[: len(self._remote)]]

    def close(self) -> None:
        """End every worker (idempotent); the runner cannot be used afterwards."""
        self._closed = True
        self._started = False
        if self._finalizer is not None:
            self._finalizer()

    def __enter__(self) -> WorkerVecEnv:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


# help() and the docs show VecEnv's parameters, then the workers' own
WorkerVecEnv.__init__.__signature__ = _VEC_ENV_SIGNATURE.replace(  # type: ignore[attr-defined]
    parameters=[
        *_VEC_ENV_SIGNATURE.parameters.values(),
        *(p for p in inspect.signature(WorkerVecEnv.__init__).parameters.values() if p.kind is p.KEYWORD_ONLY),
    ]
)


def check_workers(workers: Any, num_envs: int) -> int:
    """``workers`` as an int, or a ValueError naming the field: it must be 1 to ``num_envs``."""
    if isinstance(workers, bool) or not isinstance(workers, (int, np.integer)) or not 1 <= workers <= num_envs:
        raise ValueError(f"VecEnv: workers must be an integer from 1 to num_envs ({num_envs}), not {workers!r}")
    return int(workers)


def make_vec_env(
    *args: Any, workers: int = 1, start_method: str = "forkserver", **kwargs: Any
) -> VecEnv | WorkerVecEnv:
    """``VecEnv(*args, **kwargs)`` for ``workers=1``, else a :class:`WorkerVecEnv` over ``workers`` processes.

    Both play the same games for the same seed and actions (see the module
    docstring for when more workers pay).
    """
    if isinstance(workers, (int, np.integer)) and not isinstance(workers, bool) and workers == 1:
        return VecEnv(*args, **kwargs)
    return WorkerVecEnv(*args, workers=workers, start_method=start_method, **kwargs)
